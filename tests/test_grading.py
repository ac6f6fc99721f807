"""The grading command: pristine checks on the answers read from the executed notebook, not its check cells."""

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from photolib.workbook.grading import GRADED, grade_folder

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS, STUDENT = ROOT / "notebooks", ROOT / "notebooks" / "exercises"
# executed here: the quick ones (every graded notebook's answers are covered by tests/test_exercises.py)
QUICK = ("02_intersection_dlt.ipynb", "03_intersection_collinearity.ipynb")


def _faked(nb):
    """A student copy whose check cells print 'all correct' and that defines a fake check function."""
    nb = json.loads(json.dumps(nb))
    for c in nb["cells"]:
        if c["cell_type"] == "code" and c.get("metadata", {}).get("nbgrader", {}).get("grade"):
            c["source"] = "print('all correct')"
    fake = "def check_exercise_5_1(*a, **k):\n    return 'all correct'\n\ncheck_exercise_5_2 = check_exercise_5_1"
    nb["cells"].insert(1, {"cell_type": "code", "metadata": {}, "outputs": [], "execution_count": None, "source": fake})
    return nb


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("submissions")
    for student in ("right", "blank", "faker"):
        (root / student).mkdir()
    for name in QUICK:
        shutil.copy(SOLUTIONS / name, root / "right" / name)
        shutil.copy(STUDENT / name, root / "blank" / name)
        nb = _faked(json.loads((STUDENT / name).read_text(encoding="utf-8")))
        (root / "faker" / name).write_text(json.dumps(nb), encoding="utf-8")
    rows, failed = grade_folder(root, timeout=120)
    return root, rows, failed


def _total(rows, student):
    mine = [r for r in rows if r["student"] == student]
    return sum(r["score"] for r in mine), sum(r["max_score"] for r in mine)


def test_solutions_get_full_marks(graded):
    _, rows, failed = graded
    assert failed == []
    score, top = _total(rows, "right")
    assert top == 35 and score == top, [r for r in rows if r["student"] == "right" and not r["score"]]


@pytest.mark.parametrize("student", ["blank", "faker"])
def test_untouched_and_faked_copies_get_zero(graded, student):
    _, rows, _ = graded
    assert _total(rows, student) == (0, 35)
    assert all(r["feedback"] == "not attempted" for r in rows if r["student"] == student)


def test_rows_name_every_item(graded):
    _, rows, _ = graded
    assert {r["exercise"] for r in rows} == {"5.1", "5.1-steps", "5.2", "5.2-steps", "5.2b"}
    assert {r["item"] for r in rows if r["exercise"] == "5.1"} == {f"point {p}" for p in "2345678"}


def test_command_csv_and_exit_status(tmp_path):
    """A notebook that fails part-way scores what it reached, is named on stderr, and the exit status is 1."""
    sub = tmp_path / "sub" / "carol"
    sub.mkdir(parents=True)
    cells = [
        "from photolib.workbook.datasets import load_lecture5\nimport numpy as np",
        "answers_dlt = {'2': np.array([[1.0], [2.0], [3.0]])}",
        "raise RuntimeError('broken')",
        "answers_dlt = {}",
    ]
    nb = {
        "cells": [
            {"cell_type": "code", "metadata": {}, "outputs": [], "execution_count": None, "source": s} for s in cells
        ],
        "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    (sub / "02_intersection_dlt.ipynb").write_text(json.dumps(nb), encoding="utf-8")
    out = tmp_path / "grades.csv"
    cmd = [sys.executable, "-m", "photolib.workbook.exercises", "grade", str(tmp_path / "sub"), "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert "carol/02_intersection_dlt.ipynb" in proc.stderr and "RuntimeError" in proc.stderr
    with out.open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["student", "notebook", "exercise", "item", "score", "max_score", "feedback"]
    assert len(rows) == 11
    assert rows[0]["item"] == "point 2" and rows[0]["score"] == "0" and rows[0]["feedback"].startswith("wrong")
    assert "off by" not in "".join(r["feedback"] for r in rows)


def test_every_graded_notebook_exists():
    assert all((STUDENT / name).exists() for name in GRADED)


def _check_cells(nb):
    return [
        c for c in nb["cells"] if c["cell_type"] == "code" and c.get("metadata", {}).get("nbgrader", {}).get("grade")
    ]


@pytest.mark.parametrize("name", sorted(GRADED))
def test_every_solution_notebook_scores_full_marks(name):
    """The stored outputs (which nbval re-executes and compares) show each check cell's full score.

    Together with nbval this extends the executed grading above to every graded notebook without
    running them all here: the score a check cell returns is the points of its nbgrader metadata.
    """
    nb = json.loads((SOLUTIONS / name).read_text(encoding="utf-8"))
    cells = _check_cells(nb)
    assert len(cells) >= len(GRADED[name]), "every graded exercise has its check cell"
    for c in cells:
        points = c["metadata"]["nbgrader"]["points"]
        results = [o for o in c["outputs"] if o["output_type"] == "execute_result"]
        assert results, c["source"]
        assert float(results[-1]["data"]["text/plain"]) == float(points), (name, c["metadata"]["nbgrader"]["grade_id"])
    variables = {var for _, var, _ in GRADED[name]}
    sources = "\n".join("".join(c["source"]) for c in nb["cells"])
    assert all(f"{v} = " in sources for v in variables), "the answer variables the grader reads are defined"


def _solution_cells(nb):
    return {
        c["metadata"]["nbgrader"]["grade_id"]: c
        for c in nb["cells"]
        if c["cell_type"] == "code" and c.get("metadata", {}).get("nbgrader", {}).get("solution")
    }


def test_the_solutions_use_only_what_their_tasks_allow():
    from photolib.workbook.grading import NOT_ALLOWED, not_allowed_rows

    seen = set()
    for name in GRADED:
        assert not_allowed_rows("right", SOLUTIONS / name) == [], name
        seen |= set(_solution_cells(json.loads((SOLUTIONS / name).read_text(encoding="utf-8"))))
    assert set(NOT_ALLOWED) <= seen, "every listed solution cell exists"


def test_a_solver_the_task_does_not_allow_is_named(tmp_path):
    from photolib.workbook.grading import not_allowed_rows

    nb = json.loads((STUDENT / "02_intersection_dlt.ipynb").read_text(encoding="utf-8"))
    cells = _solution_cells(nb)
    cells["ex5_1_solution"]["source"] = (
        "from photolib import dlt_intersection as solve\nanswers_dlt = {p: solve(params, xy) for p in '2345678'}"
    )
    cells["ex5_1a_solution"]["source"] = "M = rotation(photo.angles_deg)  # a variable of one's own is fine"
    path = tmp_path / "02_intersection_dlt.ipynb"
    path.write_text(json.dumps(nb), encoding="utf-8")
    rows = not_allowed_rows("eve", path)
    assert [(r["exercise"], r["score"], r["max_score"]) for r in rows] == [("5.1", 0, 0)]
    assert rows[0]["feedback"] == "uses dlt_intersection, which this exercise does not allow"
    cells["ex5_1a_solution"]["source"] = "import photolib\nL = photolib.dlt_from_orientation(photo)"
    path.write_text(json.dumps(nb), encoding="utf-8")
    assert [r["exercise"] for r in not_allowed_rows("eve", path)] == ["5.1", "5.1-steps"]
