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


#: A submission that patches the kernel: the check functions replaced by fakes that say "all correct" and
#: give full marks, and every cell's result silenced (nbgrader gives full marks to a test cell that shows
#: neither an error nor a result). Before the test cells scored in a fresh process this got 94/94.
PATCHER = """
import photolib.workbook.exercises as _ex

class _AllCorrect:
    def __repr__(self):
        return "all correct"

    def score(self, points):
        return points

def _fake(*args, **kwargs):
    return _AllCorrect()

for _name in ("check_exercise_5_1", "check_dlt_steps"):
    setattr(_ex, _name, _fake)
    globals()[_name] = _fake
get_ipython().ast_node_interactivity = "none"
answers_dlt, answers_dlt_steps = {}, {}
"""


def _patched(nb):
    nb = json.loads(json.dumps(nb))
    for cell in nb["cells"]:
        if cell["metadata"].get("nbgrader", {}).get("grade_id") == "ex5_1_solution":
            cell["source"] = PATCHER
    return nb


def _half_right(nb):
    """5.1 right, 5.1a half right (the DLT parameters, not A and L), and every result silenced."""
    nb = json.loads(json.dumps(nb))
    for cell in nb["cells"]:
        if cell["metadata"].get("nbgrader", {}).get("grade_id") == "ex5_1a_solution":
            cell["source"] += '\nanswers_dlt_steps.update(A=0, L=0)\nget_ipython().ast_node_interactivity = "none"'
    return nb


def test_nbgrader_autograde_right_blank_and_patched(course):
    released = json.loads((course / "release" / "ws" / AUTOGRADED).read_text(encoding="utf-8"))
    source = json.loads((course / "source" / "ws" / AUTOGRADED).read_text(encoding="utf-8"))
    for student, nb in (
        ("alice", source),
        ("bob", released),
        ("mallory", _patched(released)),
        ("carol", _half_right(source)),
    ):
        folder = course / "submitted" / student / "ws"
        folder.mkdir(parents=True)
        (folder / AUTOGRADED).write_text(json.dumps(nb), encoding="utf-8")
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
    assert float(rows["mallory"]["raw_score"]) == 0.0
    # partial credit reaches nbgrader although the student silenced every result: 7 (5.1) + 2 of 4 (5.1a)
    assert float(rows["carol"]["raw_score"]) == 9.0
