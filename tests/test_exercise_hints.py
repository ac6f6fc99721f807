"""Issue 14: each listed mistake of exercises 5.1 / 5.2 made on purpose gets its hint; shapes, keys, modes, leaks."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from photolib import Camera, DltParameters, Photo, collinearity_intersection, dlt_from_orientation, dlt_intersection
from photolib.workbook.datasets import load_lecture5
from photolib.workbook.exercises import EXERCISE_POINTS, check_exercise_5_1, check_exercise_5_2, set_feedback_mode

#: Some cases give f in metres on purpose (the mistake a hint diagnoses); the camera's own warning is expected there.
pytestmark = pytest.mark.filterwarnings(
    "ignore:.*focal length f = .* is below 1 mm:photolib.errors.PlausibilityWarning"
)


ROOT = Path(__file__).resolve().parent.parent


def _data():
    p = load_lecture5()
    photos = [p.photos["1"], p.photos["2"]]
    xy = np.array([[p.points[q]["1"], p.points[q]["2"]] for q in EXERCISE_POINTS])
    return photos, xy


def _with(photos, x0=None, y0=None, f=None, X02=None):
    out = []
    for k, ph in enumerate(photos):
        c = ph.camera
        cam = Camera(c.x0 if x0 is None else x0, c.y0 if y0 is None else y0, c.f if f is None else f)
        X0 = X02 if (X02 is not None and k == 1) else ph.X0
        out.append(Photo(cam, *ph.angles_deg, X0, ph.Y0, ph.Z0, unit="deg"))
    return out


def _rounded(photos):
    out = []
    for ph in photos:
        L = np.array(dlt_from_orientation(ph).L)
        out.append(DltParameters(np.concatenate([np.round(L[:8], 4), [float(f"{v:.5g}") for v in L[8:]]])))
    return out


def _answers(photos, xy, dlt):
    with np.errstate(all="ignore"):
        if dlt:
            g = dlt_intersection(photos, xy).ground
        else:
            g = collinearity_intersection(photos, xy, errors="flag", check_behind=False).ground
    return {p: g[k] for k, p in enumerate(EXERCISE_POINTS)}


def _mistake(name, dlt):
    photos, xy = _data()
    c = photos[0].camera
    made = {
        "f_metres": lambda: (_with(photos, f=c.f / 1000), xy),
        "xy_metres": lambda: (photos, xy / 1000),
        "f_sign": lambda: (photos, 2 * np.array([c.x0, c.y0]) - xy),  # x = x0 + f (...) / (...)
        "pp_sign": lambda: (_with(photos, x0=-c.x0, y0=-c.y0), xy),
        "pp_missing": lambda: (_with(photos, x0=0.0, y0=0.0), xy),
        "erratum": lambda: (_with(photos, X02=2033.0), xy),
    }
    if name == "rounded_dlt":
        return _answers(_rounded(photos), xy, True)
    if name == "one_iteration":
        return {
            p: collinearity_intersection(photos, xy, history=True).history[0].estimate[k]
            for k, p in enumerate(EXERCISE_POINTS)
        }
    right = _answers(photos, xy, dlt)
    if name == "order":
        return dict(zip(EXERCISE_POINTS, [right[p] for p in EXERCISE_POINTS[1:] + EXERCISE_POINTS[:1]]))
    if name == "xy_swapped":
        return {p: v[[1, 0, 2]] for p, v in right.items()}
    return _answers(*made[name](), dlt)


WORDS = {
    "f_metres": "f is in mm",
    "xy_metres": "image coordinates are in mm",
    "f_sign": "sign of f",
    "pp_sign": "sign of the principal point",
    "pp_missing": "principal point x0 = 0.008 mm",
    "erratum": "2033",
    "rounded_dlt": "rounded DLT parameters",
    "one_iteration": "one iteration",
    "order": "wrong order",
    "xy_swapped": "X and Y are swapped",
}


@pytest.mark.parametrize("check", [check_exercise_5_1, check_exercise_5_2], ids=["5.1", "5.2"])
@pytest.mark.parametrize("mistake", sorted(WORDS))
def test_hint_for_each_listed_mistake(check, mistake):
    if mistake == "rounded_dlt" and check is check_exercise_5_2:
        pytest.skip("the slide's rounded DLT parameters belong to exercise 5.1")
    # f or x, y in metres: a collinearity program does not converge; its first, linear solution is the DLT's
    dlt = check is check_exercise_5_1 or mistake in ("f_metres", "xy_metres")
    report = check(_mistake(mistake, dlt))
    wrong = [p for p in report.points if p.status == "wrong"]
    assert len(wrong) >= 5, report  # (point 7 has X = Y: swapping X and Y leaves it right)
    assert all(WORDS[mistake] in p.message for p in wrong), report


def test_any_shape_holding_three_numbers_and_unknown_keys():
    right = _answers(*_data(), True)
    shaped = {p: (np.reshape(v, (3, 1)) if k % 2 else np.reshape(v, (1, 3))) for k, (p, v) in enumerate(right.items())}
    report = check_exercise_5_1(dict(shaped, P9=(1, 2, 3)))
    assert report.all_correct, report
    assert "'P9' is not an answer" in repr(report)


def test_graded_mode_says_wrong_but_never_how_far():
    right = _answers(*_data(), True)
    off = {p: v + np.array([0.3, 0.0, 0.0]) for p, v in right.items()}
    set_feedback_mode("graded")
    try:
        report = check_exercise_5_1(off)
    finally:
        set_feedback_mode(None)
    assert all(p.status == "wrong" and np.isnan(p.distance) for p in report.points)
    assert "off by" not in repr(report) and "wrong" in repr(report)
    assert "off by" in repr(check_exercise_5_1(off))  # self-study mode keeps the distance


def test_no_reference_by_an_obvious_name():
    from photolib.workbook.exercises import dlt_collinearity, resection

    assert not hasattr(dlt_collinearity, "_solve") and not hasattr(resection, "_resection_reference")


def test_student_copies_hold_no_answer_text():
    """Every reference value and answer phrase of the solution notebooks is absent from the student copies."""
    right = _answers(*_data(), True)
    phrases = [
        "The two methods agree to about a hundredth of a millimetre",
        "So the answer to exercise 5.3 is this",
        "Exercise 5.3, the answer",
        "the two usual answers",
    ]
    values = [f"{c:.3f}" for v in right.values() for c in v]
    for path in sorted((ROOT / "notebooks" / "exercises").glob("*.ipynb")):
        text = "\n".join("".join(c["source"]) for c in json.loads(path.read_text(encoding="utf-8"))["cells"])
        for s in phrases:
            assert s not in text, (path.name, s)
        for v in values:
            assert not re.search(rf"(?<![0-9]){re.escape(v)}(?![0-9])", text), (path.name, v)


def test_counts_are_never_given_away():
    """A wrong number of iterations / passes / a wrong redundancy says "wrong", not by how much (that is the answer)."""
    from photolib.workbook.exercises import (
        check_collinearity_steps,
        check_exercise_multiphoto,
        check_monoplot_steps,
        check_resection_steps,
    )

    cases = [
        (check_collinearity_steps, "iterations"),
        (check_resection_steps, "iterations"),
        (check_monoplot_steps, "passes"),
        (check_exercise_multiphoto, "redundancy"),
    ]
    for check, key in cases:
        right = [k for k in range(1, 31) if check({key: k})[key].status == "correct"]
        assert len(right) == 1, (key, right)
        for guess in (2, 3, 9, 13):
            entry = check({key: guess})[key]
            if guess == right[0]:
                continue
            assert entry.status == "wrong" and "off by" not in entry.message, (key, guess, entry.message)
            assert not re.search(rf"(?<![0-9.]){right[0]}(?![0-9.])", entry.message), entry.message
            assert np.isnan(entry.distance)
