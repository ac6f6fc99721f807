"""nbgrader 0.9.6 on the solution notebooks as they are: generate_assignment, autograde, export."""

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from photolib.workbook.student_copies import student_copy

pytest.importorskip("nbgrader")

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = ROOT / "notebooks"
GRADED = sorted(p.name for p in SOLUTIONS.glob("0*.ipynb") if (SOLUTIONS / "exercises" / p.name).exists())
AUTOGRADED = "02_intersection_dlt.ipynb"


def _nbgrader(course, *args):
    cmd = [sys.executable, "-m", "nbgrader", *args, "--CourseDirectory.root=" + str(course)]
    # nbgrader runs the `alembic` executable of its environment: the venv's bin on PATH (as when activated)
    env = dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=course, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def _cells(nb):
    return [(c["cell_type"], "".join(c["source"])) for c in nb["cells"]]


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    course = tmp_path_factory.mktemp("course")
    (course / "nbgrader_config.py").write_text('c = get_config()\nc.CourseDirectory.course_id = "photogrammetry"\n')
    (course / "source" / "ws").mkdir(parents=True)
    for name in GRADED:
        shutil.copy(SOLUTIONS / name, course / "source" / "ws" / name)
    _nbgrader(course, "generate_assignment", "ws", "--force")
    return course


@pytest.mark.parametrize("name", GRADED)
def test_nbgrader_release_is_the_student_copy(course, name):
    released = json.loads((course / "release" / "ws" / name).read_text(encoding="utf-8"))
    ours = student_copy(json.loads((SOLUTIONS / name).read_text(encoding="utf-8")))
    assert _cells(released) == _cells(ours)
    assert all(not c.get("outputs") for c in released["cells"] if c["cell_type"] == "code")


def test_nbgrader_autograde_right_and_blank(course):
    for student, source in (("alice", course / "source"), ("bob", course / "release")):
        folder = course / "submitted" / student / "ws"
        folder.mkdir(parents=True)
        shutil.copy(source / "ws" / AUTOGRADED, folder / AUTOGRADED)
    _nbgrader(course, "autograde", "ws", "--force", "--notebook", AUTOGRADED.removesuffix(".ipynb"))
    _nbgrader(course, "export", "--to", str(course / "grades.csv"))
    with (course / "grades.csv").open(encoding="utf-8") as f:
        rows = {r["student_id"]: r for r in csv.DictReader(f)}
    # full marks = the points of the notebook's autograded cells, read from its nbgrader metadata
    cells = json.loads((course / "source" / "ws" / AUTOGRADED).read_text(encoding="utf-8"))["cells"]
    full = sum(
        c["metadata"]["nbgrader"].get("points", 0)
        for c in cells
        if c["metadata"].get("nbgrader", {}).get("grade") and c["cell_type"] == "code"
    )
    assert full > 0
    assert float(rows["alice"]["raw_score"]) == full
    assert float(rows["bob"]["raw_score"]) == 0.0
