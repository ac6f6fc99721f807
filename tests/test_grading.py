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
    """A notebook with an error cell is named on stderr, its items say the error, and the exit status is 1."""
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
    # the notebook went on past the error (as nbgrader does): its last cell emptied the answers, and the
    # items say which error cost them
    assert rows[0]["item"] == "point 2" and rows[0]["score"] == "0"
    assert {r["feedback"] for r in rows} == {"error in cell 2: RuntimeError: broken"}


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
    """A sanity check on the sources (the grade command traces what runs, tests/test_class_table.py)."""
    from photolib.workbook.grading import NOT_ALLOWED, names_used

    seen = set()
    for name in GRADED:
        for grade_id, cell in _solution_cells(json.loads((SOLUTIONS / name).read_text(encoding="utf-8"))).items():
            seen.add(grade_id)
            if grade_id in NOT_ALLOWED:
                used = names_used("".join(cell["source"]))
                names = [n for n in NOT_ALLOWED[grade_id][1] if n.startswith(".") or n in ("derive",)]
                assert not [n for n in NOT_ALLOWED[grade_id][1] if n in used and n not in names] or grade_id.startswith(
                    "ex1"
                ), (name, grade_id)
    assert set(NOT_ALLOWED) <= seen, "every listed solution cell exists"


def test_the_trace_names_what_ran_not_what_is_called_so():
    from photolib.workbook.grading_trace import attributes_used, forbidden_used

    calls = [
        "photolib.dlt:dlt_intersection",
        "photolib.rotation:rotation_matrix",
        "photolib.sensor:Sensor.photo_to_pixel",
    ]
    assert forbidden_used(calls, ("dlt_intersection", "collinearity_intersection")) == ["dlt_intersection"]
    assert forbidden_used(calls, ("R1", "R2", "R3", ".photo_to_pixel")) == ["photo_to_pixel"]
    assert forbidden_used(["photolib.derive:derive_collinearity"], ("derive",)) == ["derive"]
    assert forbidden_used(["photolib.dlt:_normal_equations"], ()) == ["photolib.dlt._normal_equations (private)"]
    # a student's own matrices named as the task names them are not photolib's functions
    assert attributes_used(["R1 = np.eye(3)\nR2 = R1 @ R1\nM = R3 = R2"], (".M", "R1")) == []
    assert attributes_used(["M = photo1.M"], (".M",)) == ["M"]
