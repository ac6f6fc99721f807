"""The three feedback modes: self-study, course (alias "graded") and exam, fixed by the instructor's variable.

A student's ``set_feedback_mode`` or ``tolerance=`` cannot loosen the instructor's mode; a count or a
choice gets no right/wrong in the course mode until the steps it follows from are right; the
course mode never says how far off; the exam mode says only "recorded".
"""

import importlib

import numpy as np
import pytest

from photolib.workbook.exercises import check_collinearity_steps, check_exercise_5_1, set_feedback_mode
from photolib.workbook.exercises.feedback import (
    ExerciseReport,
    PointFeedback,
    feedback_mode,
    scoring,
    without_distance,
)

feedback = importlib.import_module("photolib.workbook.exercises.feedback")


@pytest.fixture(autouse=True)
def _no_mode(monkeypatch):
    monkeypatch.delenv("PHOTOLIB_FEEDBACK", raising=False)
    monkeypatch.setattr(feedback, "_MODE_AT_IMPORT", "self-study")
    set_feedback_mode(None)
    yield
    set_feedback_mode(None)


def _right_5_1():
    from photolib import dlt_intersection
    from photolib.workbook.datasets import load_lecture5
    from photolib.workbook.exercises import EXERCISE_POINTS

    project = load_lecture5()
    photos = [project.photos["1"], project.photos["2"]]
    xy = np.array([[project.points[p]["1"], project.points[p]["2"]] for p in EXERCISE_POINTS])
    return {pid: g for pid, g in zip(EXERCISE_POINTS, dlt_intersection(photos, xy).ground)}


def test_graded_is_the_course_mode():
    set_feedback_mode("graded")
    assert feedback_mode() == "course"


def test_the_instructors_mode_cannot_be_loosened(monkeypatch):
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "course")
    set_feedback_mode("self-study")
    assert feedback_mode() == "course"
    set_feedback_mode("exam")
    assert feedback_mode() == "exam"
    # a student who changes os.environ after photolib was imported in the course mode
    monkeypatch.setattr(feedback, "_MODE_AT_IMPORT", "course")
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "self-study")
    set_feedback_mode(None)
    assert feedback_mode() == "course"
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "anything-else")
    assert feedback_mode() == "course"


def test_tolerance_counts_only_in_self_study(monkeypatch):
    right = _right_5_1()
    near = {k: np.asarray(v) + [0.05, 0, 0] for k, v in right.items()}  # 5 cm off
    assert check_exercise_5_1(near, tolerance=0.1).all_correct
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "course")
    report = check_exercise_5_1(near, tolerance=0.1)
    assert not any(p.status == "correct" for p in report.points)
    assert "tolerance ignored" in repr(report)
    report = check_exercise_5_1(near, 0.1)  # given by position too
    assert not any(p.status == "correct" for p in report.points)
    with scoring():
        assert not any(p.status == "correct" for p in check_exercise_5_1(near, tolerance=0.1).points)


def test_course_mode_never_says_how_far(monkeypatch):
    far = {k: np.asarray(v) + [0.3, 0, 0] for k, v in _right_5_1().items()}
    assert "off by" in repr(check_exercise_5_1(far))
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "course")
    report = check_exercise_5_1(far)
    assert "off by" not in repr(report) and all(np.isnan(p.distance) for p in report.points)


def test_exam_mode_says_only_recorded(monkeypatch):
    right = _right_5_1()
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "exam")
    report = check_exercise_5_1(dict(right, **{"3": (0, 0, 0)}))
    assert {p.status for p in report.points} == {"recorded"}
    assert "correct" not in repr(report).replace("recorded", "") and report.score(7) == 0
    assert "7 of 7 points recorded" in report.headline()
    with scoring():  # the grader, in its own process, scores all the same
        assert check_exercise_5_1(right).score(7) == 7


def test_a_count_is_recorded_until_the_steps_are_right(monkeypatch):
    monkeypatch.setenv("PHOTOLIB_FEEDBACK", "course")
    report = check_collinearity_steps({"iterations": 3})
    assert report["iterations"].status == "recorded"
    assert "right or wrong is shown once" in report["iterations"].message
    with scoring():
        assert check_collinearity_steps({"iterations": 3})["iterations"].status in ("correct", "wrong")


def test_a_count_is_judged_once_the_rest_is_right():
    points = [PointFeedback("A", "correct", 0.0, "correct"), PointFeedback("n", "wrong", np.nan, "wrong")]
    set_feedback_mode("course")
    report = ExerciseReport("t", points, guessable=("n",))
    assert report["n"].status == "wrong"
    points[0] = PointFeedback("A", "wrong", 1.0, "off by 1 m")
    assert ExerciseReport("t", points, guessable=("n",))["n"].status == "recorded"


def test_the_unit_hint_is_not_garbled():
    entry = PointFeedback("x", "wrong", 2.5, "off by 2.5 mm -- hint: a unit is off by 1000: photo coordinates in mm")
    assert without_distance(entry).message == "wrong -- hint: a unit is off by 1000: photo coordinates in mm"
    entry = PointFeedback("x", "wrong", 2.5, "off by up to 0.0312 deg (most in omega) -- check the angles")
    assert without_distance(entry).message == "wrong -- check the angles"
    entry = PointFeedback("x", "wrong", 2.5, "off by 3e-05 (relative) -- hint: rounded")
    assert without_distance(entry).message == "wrong -- hint: rounded"


def test_a_guessed_count_scores_only_with_its_steps():
    """A copied or guessed count is no step done: the grader counts it once the steps it follows from are right."""
    from photolib.workbook.exercises.intersection_steps import check_collinearity_steps as check

    with scoring():
        n = 4  # the lecture's point 1 takes 4 iterations (tests/test_exercise_steps.py)
        assert check({"iterations": n})["iterations"].status == "wrong"
        assert "counts once the steps" in check({"iterations": n})["iterations"].message
