"""A hint for each mistake that got none: 01, 5.1a, 5.1, 5.2a, 5.2, 5.2b and 07, made here one by one.

The answers are the right ones (computed with photolib on the exercise's data) with one mistake made;
each test expects the hint's words, and that the course mode keeps the hint but says no distance.
"""

import numpy as np
import pytest

from photolib import (
    collinearity,
    collinearity_intersection,
    dlt_design_matrix,
    dlt_from_orientation,
    dlt_intersection,
    parallax_initial_values,
    rotation_matrix,
)
from photolib.workbook.exercises import (
    EXERCISE_POINTS,
    check_collinearity_steps,
    check_dlt_steps,
    check_dlt_vs_collinearity,
    check_exercise_5_1,
    check_exercise_5_2,
    check_exercise_ortho_cell,
    check_rotation_steps,
    lecture5_exercise,
    ortho_cell_exercise,
    rotation_exercise,
    set_feedback_mode,
)
from photolib.workbook.exercises.students import grading_student


def _data():
    p = lecture5_exercise()
    photos = [p.photos["1"], p.photos["2"]]
    xy = np.array([[p.points[k]["1"], p.points[k]["2"]] for k in EXERCISE_POINTS])
    xy1 = np.array([[p.points["1"]["1"], p.points["1"]["2"]]])
    return photos, xy, xy1


def _rotation(student=None):
    with grading_student(student):
        photo, point = rotation_exercise()
    M = rotation_matrix(*photo.angles_deg, unit="deg")
    w, p, k = np.radians(photo.angles_deg)
    from photolib import R1, R2, R3

    right = dict(M_omega=R1(w, "rad"), M_phi=R2(p, "rad"), M_kappa=R3(k, "rad"), M=M, xy=collinearity(photo, point))
    return photo, point, right


def _dlt_steps(xy1=None):
    photos, _, own = _data()
    xy1 = own if xy1 is None else xy1
    mats = [dlt_from_orientation(p) for p in photos]
    A, L = dlt_design_matrix(mats, xy1)
    return {"dlt1": np.array(mats[0].L), "dlt2": np.array(mats[1].L), "A": A[0], "L": L[0]}


def _col_steps():
    photos, _, xy1 = _data()
    iv = parallax_initial_values(photos[0], photos[1], xy1[:, 0], xy1[:, 1])
    r = collinearity_intersection(photos, xy1, history=True)
    h = r.history[0]
    X, Y, Z = iv.ground[0]
    out = dict(Px=iv.Px[0], B=iv.B, Z_A0=Z, X_A0=X, Y_A0=Y, A1=h.A[0], L1=h.L[0], estimate1=h.estimate[0])
    return dict(out, iterations=len(r.history), final=r.ground[0])


def _points(method):
    photos, xy, _ = _data()
    g = dlt_intersection(photos, xy).ground if method == "dlt" else collinearity_intersection(photos, xy).ground
    return dict(zip(EXERCISE_POINTS, g))


# --------------------------------------------------------------------------- 01


def test_01_xy_rounded():
    _, _, right = _rotation()
    report = check_rotation_steps(dict(right, xy=np.round(right["xy"], 1)))
    assert report["xy"].status == "wrong" and "at most 1 decimals" in report["xy"].message


def test_01_the_lectures_point_instead_of_ones_own():
    photo, _, right = _rotation("s1001")
    lecture = collinearity(photo, (1500.0, 1300.0, 180.0))
    with grading_student("s1001"):
        report = check_rotation_steps(dict(right, xy=lecture))
    assert report["xy"].status == "wrong" and "lecture's point" in report["xy"].message, report["xy"]


# --------------------------------------------------------------------------- 5.1a


def _steps_hint(key, value, words, student=None):
    with grading_student(student):
        entry = check_dlt_steps(dict(_dlt_steps(), **{key: value}))[key]
    assert entry.status == "wrong" and words in entry.message, entry


def test_51a_sign_of_A():
    _steps_hint("A", -_dlt_steps()["A"], "the sign of A")


def test_51a_row_order():
    right = _dlt_steps()
    _steps_hint("A", right["A"][[0, 2, 1, 3]], "another order")
    _steps_hint("L", right["L"][[0, 2, 1, 3]], "another order")


def test_51a_A_rounded():
    _steps_hint("A", np.round(_dlt_steps()["A"], 4), "at most 4 decimals")


def test_51a_image_x_y_swapped():
    _, _, xy1 = _data()
    swapped = _dlt_steps(xy1[..., ::-1])
    _steps_hint("A", swapped["A"], "x and y of the image coordinates are swapped")
    _steps_hint("L", swapped["L"], "x and y of the image coordinates are swapped")


# --------------------------------------------------------------------------- 5.1 and 5.2


def test_51_sign_of_L():
    photos, xy, _ = _data()
    A, L = dlt_design_matrix([dlt_from_orientation(p) for p in photos], xy)
    mirrored = {p: np.linalg.lstsq(A[k], -L[k], rcond=None)[0] for k, p in enumerate(EXERCISE_POINTS)}
    entry = check_exercise_5_1(mirrored)["3"]
    assert entry.status == "wrong" and "L4 - x" in entry.message, entry


def test_51_image_x_y_swapped():
    """(The collinearity iteration on swapped coordinates diverges: 5.2 has no answer to hint at.)"""
    photos, xy, _ = _data()
    g = dlt_intersection(photos, xy[..., ::-1]).ground
    entry = check_exercise_5_1(dict(zip(EXERCISE_POINTS, g)))["4"]
    assert entry.status == "wrong" and "x and y of the image coordinates" in entry.message, entry


def test_52_initial_values_only():
    photos, xy, _ = _data()
    start = parallax_initial_values(photos[0], photos[1], xy[:, 0], xy[:, 1]).ground
    entry = check_exercise_5_2(dict(zip(EXERCISE_POINTS, start)))["2"]
    assert entry.status == "wrong" and "initial values" in entry.message, entry


def test_52_corrections_returned():
    photos, xy, _ = _data()
    r = collinearity_intersection(photos, xy, history=True)
    entry = check_exercise_5_2(dict(zip(EXERCISE_POINTS, r.history[0].change)))["2"]
    assert entry.status == "wrong" and "correction" in entry.message, entry


def test_52_a_z_nearly_right_is_no_height_formula_mistake():
    right = _points("collinearity")
    near = {k: np.asarray(v) + [0, 0, 0.05] for k, v in right.items()}  # stopped early: Z 5 cm off
    entry = check_exercise_5_2(near)["2"]
    assert "height formula" not in entry.message and "iterate until" in entry.message, entry
    far = {k: np.asarray(v) + [0, 0, 40.0] for k, v in right.items()}
    assert "height formula" in check_exercise_5_2(far)["2"].message


# --------------------------------------------------------------------------- 5.2a


def _col_hint(changes, key, words):
    entry = check_collinearity_steps(dict(_col_steps(), **changes))[key]
    assert entry.status == "wrong" and words in entry.message, entry


def test_52a_rounded_A_L_estimate():
    right = _col_steps()
    _col_hint({"A1": np.round(right["A1"], 4)}, "A1", "at most 4 decimals")
    _col_hint({"L1": np.round(right["L1"], 2)}, "L1", "at most 2 decimals")
    _col_hint({"estimate1": np.round(right["estimate1"], 1)}, "estimate1", "at most 1 decimals")


def test_52a_row_order():
    right = _col_steps()
    _col_hint({"A1": right["A1"][[0, 2, 1, 3]]}, "A1", "another order")


def test_52a_later_answers_follow_from_ones_own():
    photos, _, xy1 = _data()
    right = _col_steps()
    Px = right["Px"] + 1.0  # a wrong parallax, and everything after it computed from it
    Z = (photos[0].Z0 + photos[1].Z0) / 2 - right["B"] * photos[0].camera.f / Px
    from photolib import inverse_collinearity

    X, Y, _ = inverse_collinearity(photos[0], xy1[0, 0], Z)
    report = check_collinearity_steps(dict(right, Px=Px, Z_A0=Z, X_A0=X, Y_A0=Y))
    assert "follows from your Px" in report["Z_A0"].message, report["Z_A0"]
    assert "follows from your Z_A0" in report["X_A0"].message, report["X_A0"]
    A1 = right["A1"] * 1.01
    est = np.linalg.lstsq(A1, right["L1"], rcond=None)[0]
    entry = check_collinearity_steps(dict(right, A1=A1, estimate1=est))["estimate1"]
    assert "follows from your A1" in entry.message, entry


# --------------------------------------------------------------------------- 5.2b


def _52b_right():
    photos, xy, _ = _data()
    col = collinearity_intersection(photos, xy)
    d = (dlt_intersection(photos, xy).ground - col.ground) * 1e6
    py = (col.residuals[:, 1, 1] - col.residuals[:, 0, 1]) * 1000
    return {p: (*d[k], py[k]) for k, p in enumerate(EXERCISE_POINTS)}


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda v: (-v[0], -v[1], -v[2], v[3]), "not collinearity - DLT"),
        (lambda v: (v[0] / 1000, v[1] / 1000, v[2] / 1000, v[3]), "not mm"),
        (lambda v: (0.0, 0.0, 0.0, v[3]), "3-decimal tables"),
        (lambda v: (v[0], v[1], v[2], -v[3]), "v_y'' - v_y'"),
        (lambda v: (v[0], v[1], v[2], v[3] / 1000), "residuals are in mm"),
    ],
)
def test_52b_sign_unit_tables_parallax(make, words):
    right = _52b_right()
    entry = check_dlt_vs_collinearity({p: make(v) for p, v in right.items()})["5"]
    assert entry.status == "wrong" and words in entry.message, entry


def test_52b_right_to_the_printed_two_decimals_and_own_data():
    right = _52b_right()
    assert check_dlt_vs_collinearity({p: np.round(v, 2) for p, v in right.items()}).all_correct
    entry = check_dlt_vs_collinearity({p: v[:3] for p, v in right.items()})["2"]
    assert entry.status == "invalid" and "four" in entry.message


# --------------------------------------------------------------------------- 07


def _cell():
    from photolib import Georeference
    from photolib.workbook.scene import scene_photo

    photo, sensor, dem = scene_photo("2")
    spec = ortho_cell_exercise()
    grid = Georeference(spec["x_origin"], spec["y_origin"], spec["cell_size"], spec["shape"])
    X, Y = grid.xy_of(*spec["cell"])
    Z = float(dem.height(X, Y))
    x, y = collinearity(photo, [X, Y, Z])
    row, col = sensor.photo_to_pixel(x, y)
    return dict(X=X, Y=Y, Z=Z, x=x, y=y, row=float(row), col=float(col))


def test_07_half_pixel_with_the_wrong_sign():
    right = _cell()
    entry = check_exercise_ortho_cell(dict(right, col=right["col"] + 1.0))["col"]
    assert entry.status == "wrong" and "wrong sign" in entry.message, entry


def test_07_pixel_rounded():
    right = _cell()
    r = float(np.round(right["row"]))
    if abs(r - right["row"]) <= 0.01:
        r += 1.0
    entry = check_exercise_ortho_cell(dict(right, row=r))["row"]
    assert entry.status == "wrong" and ("whole pixel" in entry.message or "half" in entry.message), entry


@pytest.fixture(autouse=True)
def _self_study():
    set_feedback_mode(None)
    yield
    set_feedback_mode(None)


def test_the_new_hints_stay_in_the_course_mode_without_a_distance():
    right = _col_steps()
    set_feedback_mode("course")
    entry = check_collinearity_steps(dict(right, A1=np.round(right["A1"], 4)))["A1"]
    assert "at most 4 decimals" in entry.message and "off by" not in entry.message and np.isnan(entry.distance)
