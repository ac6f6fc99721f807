"""Issue 14: notebook 09's exercise asks for its steps (the photo coordinates, the intersection, dZ), each mistake made here.

The answers are computed without photolib's sensor and intersection: the pixel convention written from
its definition, the camera and orientation read from data/ngi.json as plain JSON, the intersection by
tests/reference.py's least squares (scipy). Only the DEM's bilinear height is photolib's.
"""

import json

import numpy as np
import pytest
from reference import intersect_lsq

from photolib import read_dem
from photolib.workbook.datasets import data_path
from photolib.workbook.exercises import REAL_PHOTOS_EXERCISE, check_exercise_real_photos, set_feedback_mode
from photolib.workbook.student_copies import NOTEBOOK_DIR, student_copy

SPEC = REAL_PHOTOS_EXERCISE
DOC = json.loads(data_path(SPEC["project"]).read_text(encoding="utf-8"))
DEM = read_dem(data_path(SPEC["dem"]))


def _camera(pid):
    """(x0, y0, f) mm, (omega, phi, kappa rad, X0, Y0, Z0 m), (W, H) px and the pixel size (mm) of a photo."""
    ph = DOC["photos"][pid]
    cam = DOC["cameras"][ph["camera"]]
    s = cam["sensor"]
    eo = (*np.radians([ph["omega"], ph["phi"], ph["kappa"]]), ph["X0"], ph["Y0"], ph["Z0"])
    return (cam["x0"], cam["y0"], cam["f"]), eo, (s["width_px"], s["height_px"]), s["pixel_size"]


def _photo_xy(pid, mistake=None):
    """The photo coordinates (mm) of the feature's pixel in photo pid: x = (c + 0.5 - W/2) p, y = (H/2 - (r + 0.5)) p."""
    r, c = SPEC["pixel"][pid]
    _, _, (W, H), p = _camera(pid)
    if mistake == "swapped":  # (col, row) read as (row, col)
        r, c = c, r
    half = 0.0 if mistake == "half pixel" else 0.5
    cx, cy = (0.0, 0.0) if mistake == "corner" else (W / 2, H / 2)
    x, y = c + half - cx, cy - (r + half)
    if mistake == "y up":  # rows counted upwards
        y = (r + half) - cy
    if mistake == "corner":  # from the upper-left corner, y downwards negative
        y = -(r + half)
    scale = {"pixels": 1.0, "micrometres": 1000 * p}.get(mistake, p)
    return x * scale, y * scale


def _intersect(xy):
    cams, eos = zip(*(_camera(pid)[:2] for pid in SPEC["pixel"]))
    start = [np.mean([e[3] for e in eos]), np.mean([e[4] for e in eos]), 400.0]
    return intersect_lsq(cams, eos, xy, start)


def real_photos_reference(mistake=None):
    """The answers of notebook 09's exercise (xy mm (2, 2); X, Y, Z, dZ m), optionally with a pixel mistake."""
    xy = np.array([_photo_xy(pid, mistake) for pid in SPEC["pixel"]])
    X, Y, Z = _intersect(xy)
    dem_z = np.ma.filled(DEM.height(X, Y, outside="mask").astype(float), np.nan)  # NaN off the DEM (some mistakes)
    return {"xy": xy, "X": X, "Y": Y, "Z": Z, "dZ": Z - float(dem_z)}


RIGHT = real_photos_reference()

XY_MISTAKES = {
    "half pixel": "the half pixel is missing",
    "y up": "y is not flipped",
    "swapped": "row and column are swapped",
    "pixels": "those are pixels, not mm",
    "micrometres": "factor of 1000",
    "corner": "start at the image centre",
}


def test_right_answers_are_correct():
    report = check_exercise_real_photos(RIGHT)
    assert report.all_correct, report
    assert [q.point for q in report.points] == ["xy", "X", "Y", "Z", "dZ"]
    assert max(q.distance for q in report.points) < 1e-3
    assert 150 < RIGHT["Z"] < 170 and abs(RIGHT["dZ"]) < 5  # the valley floor, on the DEM


def test_xy_in_any_shape_or_by_photo():
    flat = RIGHT["xy"].ravel().tolist()
    by_photo = dict(zip(SPEC["pixel"], RIGHT["xy"].tolist()))
    for xy in (flat, [RIGHT["xy"].tolist()], by_photo, RIGHT["xy"].reshape(4, 1)):
        assert check_exercise_real_photos({"xy": xy})["xy"].status == "correct", xy


def test_blank_is_not_attempted():
    for blank in ({}, None):
        report = check_exercise_real_photos(blank)
        assert not report.attempted and "not attempted" in repr(report)
    report = check_exercise_real_photos({"XY": RIGHT["xy"]})
    assert not report.attempted and "'XY' is not an answer" in repr(report)


def test_invalid_answers():
    report = check_exercise_real_photos({"xy": [1.0, 2.0, 3.0], "X": "abc", "dZ": [1, 2]})
    assert [report[k].status for k in ("xy", "X", "Y", "dZ")] == ["invalid", "invalid", "missing", "invalid"]
    assert check_exercise_real_photos({"xy": {"0182": (1, 2)}})["xy"].status == "invalid"
    assert check_exercise_real_photos([1, 2]).points[0].status == "invalid"


def test_the_old_keys_alone_still_grade():
    report = check_exercise_real_photos({k: RIGHT[k] for k in ("X", "Y", "Z", "dZ")})
    assert report["xy"].status == "missing"
    assert all(report[k].status == "correct" for k in ("X", "Y", "Z", "dZ"))


@pytest.mark.parametrize("mistake", XY_MISTAKES)
def test_each_xy_mistake_gets_its_hint(mistake):
    wrong = real_photos_reference(mistake)["xy"]
    assert np.max(np.abs(wrong - RIGHT["xy"])) > 0.01
    report = check_exercise_real_photos({"xy": wrong})
    q = report["xy"]
    assert q.status == "wrong" and XY_MISTAKES[mistake] in q.message and "off by" in q.message, q.message


@pytest.mark.parametrize("mistake", ["half pixel", "y up"])
def test_a_mistake_in_one_photo_or_one_coordinate_is_named(mistake):
    wrong = RIGHT["xy"].copy()
    wrong[1] = real_photos_reference(mistake)["xy"][1]  # photo 0184 only
    assert XY_MISTAKES[mistake] in check_exercise_real_photos({"xy": wrong})["xy"].message


def test_photos_in_the_wrong_order():
    for wrong in (RIGHT["xy"][::-1], RIGHT["xy"].T):
        q = check_exercise_real_photos({"xy": wrong})["xy"]
        assert q.status == "wrong" and "one row (x, y) per photo, 0182 first" in q.message, q.message


@pytest.mark.parametrize("mistake", ["half pixel", "y up", "corner"])
def test_the_later_steps_follow_from_a_wrong_xy(mistake):
    answers = real_photos_reference(mistake)
    assert abs(answers["X"] - RIGHT["X"]) > 0.5 or abs(answers["Y"] - RIGHT["Y"]) > 0.5
    report = check_exercise_real_photos(answers)
    assert XY_MISTAKES[mistake] in report["xy"].message
    for k in ("X", "Y", "Z"):
        if report[k].status != "correct":
            assert "follows from your xy" in report[k].message, (k, report[k].message)
    assert report["dZ"].status == "wrong" and "follows from your X, Y, Z" in report["dZ"].message


@pytest.mark.parametrize("mistake", ["half pixel", "y up", "corner"])
def test_without_xy_the_ground_point_names_the_pixel_mistake(mistake):
    """The old behaviour: only X, Y, Z answered, from a wrong pixel conversion."""
    answers = real_photos_reference(mistake)
    report = check_exercise_real_photos({k: answers[k] for k in ("X", "Y")})
    assert all(XY_MISTAKES[mistake] in report[k].message for k in ("X", "Y")), report


def test_dz_mistakes():
    sign = check_exercise_real_photos({**RIGHT, "dZ": -RIGHT["dZ"]})["dZ"]
    assert sign.status == "wrong" and "sign is reversed" in sign.message
    nearest = RIGHT["Z"] - float(DEM.height(RIGHT["X"], RIGHT["Y"], method="nearest"))
    assert abs(nearest - RIGHT["dZ"]) > 0.5
    q = check_exercise_real_photos({**RIGHT, "dZ": nearest})["dZ"]
    assert q.status == "wrong" and "nearest DEM cell" in q.message
    q = check_exercise_real_photos({**RIGHT, "dZ": RIGHT["dZ"] + 3.0})["dZ"]
    assert q.status == "wrong" and "bilinear height" in q.message


@pytest.mark.parametrize("mistake", [*XY_MISTAKES, None])
def test_graded_mode_gives_no_distance(mistake):
    answers = real_photos_reference(mistake) if mistake else {**RIGHT, "X": RIGHT["X"] + 1.0, "dZ": -RIGHT["dZ"]}
    set_feedback_mode("graded")
    try:
        report = check_exercise_real_photos(answers)
    finally:
        set_feedback_mode(None)
    text = repr(report)
    assert "off by" not in text and not report.all_correct
    if mistake:
        assert XY_MISTAKES[mistake] in report["xy"].message
    assert all(np.isnan(q.distance) for q in report.points)


def _printed(value, decimals):
    return {f"{value:.{d}f}" for d in decimals}


def test_the_answer_is_never_printed():
    values = set()
    for v in RIGHT["xy"].ravel():
        values |= _printed(v, (3, 4))
    for k in ("X", "Y", "Z", "dZ"):
        values |= _printed(RIGHT[k], (2, 3))
    for mistake in (*XY_MISTAKES, None):
        answers = real_photos_reference(mistake) if mistake else {k: np.asarray(v) + 0.37 for k, v in RIGHT.items()}
        text = repr(check_exercise_real_photos(answers))
        assert not [v for v in values if v in text], (mistake, text)


def test_the_student_copy_holds_no_reference_value():
    nb = json.loads((NOTEBOOK_DIR / "09_real_photos.ipynb").read_text(encoding="utf-8"))
    text = json.dumps(student_copy(nb))
    assert "BEGIN SOLUTION" not in text and "pixel_to_photo(" not in text
    values = set()
    for v in RIGHT["xy"].ravel():
        values |= _printed(v, (2, 3))
    for k in ("X", "Y", "Z", "dZ"):
        values |= _printed(RIGHT[k], (1, 2))
    assert not [v for v in values if v in text]
