"""The score of a test cell from a fresh process: ``exercises check`` and ``graded_score`` by mode.

(nbgrader itself drives them in tests/test_nbgrader.py; here without a kernel, so nothing is published.)
"""

import importlib
import json
import subprocess
import sys

import pytest

from photolib.workbook.grading_cell import NotFullMarks, fresh_score, graded_score, plain_data

feedback = importlib.import_module("photolib.workbook.exercises.feedback")


def _right_5_1():
    from test_exercise_variants import honest_answers

    return plain_data(honest_answers("02_intersection_dlt.ipynb", None)["ex5_1_solution"])


@pytest.fixture(autouse=True)
def _clean(monkeypatch):
    for var in ("PHOTOLIB_FEEDBACK", "PHOTOLIB_STUDENT", "NBGRADER_EXECUTION"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setattr(feedback, "_MODE_AT_IMPORT", "self-study")


def test_the_check_command_scores_json_from_stdin():
    cmd = [sys.executable, "-m", "photolib.workbook.exercises", "check", "5.1", "--points", "7"]
    out = subprocess.run(cmd, input=json.dumps({"answers": _right_5_1()}), capture_output=True, text=True)
    result = json.loads(out.stdout)
    assert out.returncode == 0 and result["score"] == 7 and "7 of 7" in result["feedback"]
    assert "off by" not in result["feedback"]
    bad = subprocess.run(cmd[:4] + ["no-such"], input="{}", capture_output=True, text=True)
    assert bad.returncode == 2 and "known:" in bad.stderr


def test_graded_score_fails_unless_full_marks_and_says_what_the_mode_allows(monkeypatch, capsys):
    right = _right_5_1()
    half = dict(list(right.items())[:3])
    graded_score("5.1", right, 7)  # full marks: no error
    with pytest.raises(NotFullMarks, match="3 of 7 points"):
        graded_score("5.1", half, 7)  # self-study: the number
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "course")
    with pytest.raises(NotFullMarks, match="not all answers are right yet") as e:
        graded_score("5.1", half, 7)
    assert "3" not in str(e.value).split(":", 1)[1]  # no count of the right ones
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "exam")
    with pytest.raises(NotFullMarks, match="recorded"):
        graded_score("5.1", right, 7)  # the exam says nothing, not even full marks
    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    monkeypatch.chdir(_autograded(monkeypatch))
    with pytest.raises(NotFullMarks, match="0 of 7"):
        graded_score("5.1", right, 7)  # under autograde the student's own data: the lecture's answers are wrong
    assert "as graded" in capsys.readouterr().out


def _autograded(monkeypatch):
    import tempfile
    from pathlib import Path

    folder = Path(tempfile.mkdtemp()) / "autograded" / "s4001" / "ws"
    folder.mkdir(parents=True)
    return folder


def test_a_score_that_cannot_be_had_costs_the_points(monkeypatch):
    monkeypatch.setattr(sys, "executable", "/nonexistent/python")
    with pytest.raises(NotFullMarks, match="could not score"):
        fresh_score("5.1", {}, 7)
