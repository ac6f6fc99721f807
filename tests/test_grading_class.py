"""The grade command on a small class of notebook 02: an honest student, a copier and a shortcut-taker.

Three kernels in all. The honest student's notebook is the solution notebook, run on their own data
(the grade command gives the kernel the folder's name); the copier typed in the honest student's
numbers; the shortcut-taker computed 5.1 with the forbidden solver reached through ``getattr`` in a
cell of their own, and 5.1a with a private alias, and named their own matrices as the task does.
"""

import json
import shutil

import numpy as np
import pytest
from test_exercise_variants import honest_answers

from photolib.workbook.grading import grade_folder
from photolib.workbook.student_copies import NOTEBOOK_DIR, student_copy

NAME = "02_intersection_dlt.ipynb"

SHORTCUT_5_1 = """
import photolib

solve = getattr(photolib, "dlt_" + "intersection")  # not allowed in 5.1, however it is reached
R1 = R2 = R3 = None  # the student's own names, as the task names its matrices: never flagged
photos = [exercise.photos["1"], exercise.photos["2"]]
for pid in EXERCISE_POINTS:
    xy = np.array([[exercise.points[pid]["1"], exercise.points[pid]["2"]]])
    answers_dlt[pid] = tuple(float(v) for v in solve(photos, xy).ground[0])
"""

SHORTCUT_5_1A = """
from photolib import dlt as _d

answers_dlt_steps = {"dlt1": _d.dlt_from_orientation(exercise.photos["1"]).L}
import sys

sys.setprofile(None)  # the trace is a deterrent: a cell can switch it off, and that is said
"""


def _cell(source):
    return {"cell_type": "code", "execution_count": None, "metadata": {}, "outputs": [], "source": source}


def _with_solutions(nb, sources):
    nb = json.loads(json.dumps(nb))
    for cell in nb["cells"]:
        grade_id = cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")
        if grade_id in sources:
            cell["source"] = sources[grade_id]
    return nb


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("class")
    solution = json.loads((NOTEBOOK_DIR / NAME).read_text(encoding="utf-8"))
    blank = student_copy(solution)
    (root / "s2001").mkdir()
    shutil.copy(NOTEBOOK_DIR / NAME, root / "s2001" / NAME)
    honest = honest_answers(NAME, "s2001")
    typed = {
        "ex5_1_solution": "answers_dlt = "
        + repr({k: tuple(map(float, v)) for k, v in honest["ex5_1_solution"].items()}),
        "ex5_1a_solution": "answers_dlt_steps = "
        + repr({k: np.asarray(v, dtype=float).tolist() for k, v in honest["ex5_1a_solution"].items()}),
    }
    (root / "s2002").mkdir()
    (root / "s2002" / NAME).write_text(json.dumps(_with_solutions(blank, typed)), encoding="utf-8")
    shortcut = _with_solutions(blank, {"ex5_1_solution": "answers_dlt = {}", "ex5_1a_solution": SHORTCUT_5_1A})
    at = next(i for i, c in enumerate(shortcut["cells"]) if "ex5_1_solution" in json.dumps(c.get("metadata", {})))
    shortcut["cells"].insert(at + 1, _cell(SHORTCUT_5_1))  # an extra cell of one's own, before the check
    (root / "s2003").mkdir()
    (root / "s2003" / NAME).write_text(json.dumps(shortcut), encoding="utf-8")
    rows, failed = grade_folder(root, timeout=120)
    return rows, failed


def _mine(rows, student, exercise=None):
    return [r for r in rows if r["student"] == student and (exercise is None or r["exercise"] == exercise)]


def test_the_honest_student_scores_full_marks_on_their_own_data(graded):
    rows, failed = graded
    mine = _mine(rows, "s2001")
    assert sum(r["score"] for r in mine) == sum(r["max_score"] for r in mine) == 11, mine
    assert not [r for r in mine if r["item"] == "functions used"]
    assert not [f for f in failed if f.startswith("s2001")]


def test_another_students_numbers_score_at_most_a_tenth(graded):
    rows, _ = graded
    mine = _mine(rows, "s2002")
    assert sum(r["score"] for r in mine) <= 0.1 * 11, mine


def test_the_trace_names_the_forbidden_solver_however_reached(graded):
    rows, _ = graded
    used = {r["exercise"]: r["feedback"] for r in _mine(rows, "s2003") if r["item"] == "functions used"}
    assert "dlt_intersection" in used["5.1"], used  # getattr, in a cell of the student's own
    assert "dlt_from_orientation" in used["5.1-steps"], used  # through a module alias
    assert "switched off in cell" in used["5.1-steps"], used
    assert "R1" not in json.dumps(used)
    assert sum(r["score"] for r in _mine(rows, "s2003", "5.1")) == 7  # the scores stay: the instructor decides
