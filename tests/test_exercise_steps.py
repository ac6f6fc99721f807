"""Issue 14 item 3: the step exercises of notebooks 02 and 03 (point 1 of Examples 1 and 2), each mistake made here."""

import numpy as np
import pytest

from photolib import (
    Camera,
    Photo,
    collinearity_intersection,
    dlt_design_matrix,
    dlt_from_orientation,
    inverse_collinearity,
    parallax_initial_values,
)
from photolib.workbook.datasets import load_lecture5
from photolib.workbook.exercises import check_collinearity_steps, check_dlt_steps, set_feedback_mode
from photolib.workbook.exercises.mistakes import transposed_mistake

#: Some cases give f in metres on purpose (the mistake a hint diagnoses); the camera's own warning is expected there.
pytestmark = pytest.mark.filterwarnings(
    "ignore:.*focal length f = .* is below 1 mm:photolib.errors.PlausibilityWarning"
)


P = load_lecture5()
PHOTOS = [P.photos["1"], P.photos["2"]]
XY = np.array([[P.points["1"]["1"], P.points["1"]["2"]]])  # (1 point, 2 photos, 2)
SLIDE_DLT1 = [
    0.0930,
    0.0101,
    -0.0045,
    -105.0332,
    -0.00999,
    0.0930,
    0.0038,
    -75.1536,
    -3.2205e-05,
    2.1446e-05,
    -6.1413e-04,
]


def _photo(ph, x0=None, y0=None, f=None, X0=None, unit="deg"):
    c = ph.camera
    cam = Camera(c.x0 if x0 is None else x0, c.y0 if y0 is None else y0, c.f if f is None else f)
    return Photo(cam, *ph.angles_deg, ph.X0 if X0 is None else X0, ph.Y0, ph.Z0, unit=unit)


def _dlt_answers(photos=PHOTOS, xy=XY, matrices=None):
    """The 02 answers a student computes from these photos (or DLT matrices) and image coordinates."""
    mats = matrices or [dlt_from_orientation(p).matrix for p in photos]
    A, L = dlt_design_matrix(mats, xy)
    return {"dlt1": mats[0].ravel()[:11], "dlt2": mats[1].ravel()[:11], "A": A[0], "L": L[0]}


def _f_negative(photo):
    """The DLT matrix with -f: the same as the image reflected through the principal point."""
    c = photo.camera
    S = np.array([[-1.0, 0, 2 * c.x0], [0, -1.0, 2 * c.y0], [0, 0, 1.0]])
    return S @ dlt_from_orientation(photo).matrix


DLT_MISTAKES = {
    "rounded (slide)": (lambda: dict(_dlt_answers(), dlt1=SLIDE_DLT1), "dlt1", "rounded DLT parameters"),
    "rounded A": (
        lambda: _dlt_answers(matrices=[np.append(SLIDE_DLT1, 1).reshape(3, 4), dlt_from_orientation(PHOTOS[1]).matrix]),
        "A",
        "rounded DLT parameters",
    ),
    "pp missing": (lambda: _dlt_answers([_photo(p, 0.0, 0.0) for p in PHOTOS]), "dlt1", "principal point x0 = 0.008"),
    "pp missing L": (lambda: _dlt_answers([_photo(p, 0.0, 0.0) for p in PHOTOS]), "L", "principal point x0 = 0.008"),
    "pp sign": (lambda: _dlt_answers([_photo(p, -0.008, 0.012) for p in PHOTOS]), "dlt2", "sign of the principal"),
    "f sign": (lambda: _dlt_answers(matrices=[_f_negative(p) for p in PHOTOS]), "dlt1", "sign of f"),
    "f sign A": (lambda: _dlt_answers(matrices=[_f_negative(p) for p in PHOTOS]), "A", "sign of f"),
    "radians": (lambda: _dlt_answers([_photo(p, unit="rad") for p in PHOTOS]), "dlt2", "angles are in degrees"),
    "radians A": (lambda: _dlt_answers([_photo(p, unit="rad") for p in PHOTOS]), "A", "angles are in degrees"),
    "M^T": (lambda: _dlt_answers([transposed_mistake(p) for p in PHOTOS]), "dlt1", "M and R = M^T"),
    "f in metres": (lambda: _dlt_answers([_photo(p, f=0.15214) for p in PHOTOS]), "dlt1", "f is in mm"),
    "erratum": (lambda: _dlt_answers([PHOTOS[0], _photo(PHOTOS[1], X0=2033.0)]), "dlt2", "2033"),
    "erratum L": (lambda: _dlt_answers([PHOTOS[0], _photo(PHOTOS[1], X0=2033.0)]), "L", "2033"),
    "x' x'' swapped": (lambda: _dlt_answers(xy=XY[:, ::-1]), "A", "photos are swapped"),
    "other photo": (lambda: dict(_dlt_answers(), dlt2=_dlt_answers()["dlt1"]), "dlt2", "other photo's"),
    "L sign": (lambda: dict(_dlt_answers(), L=-_dlt_answers()["L"]), "L", "not L4 - x"),
}


def test_dlt_steps_right_any_shape_and_blank():
    right = _dlt_answers()
    shaped = dict(right, dlt1=np.append(right["dlt1"], 1).reshape(3, 4), A=right["A"].T, L=right["L"][:, None])
    seven = {k: [float(f"{x:.7g}") for x in np.ravel(v)] for k, v in right.items()}  # as the task asks
    for answers in (right, shaped, dict(seven, A=np.round(right["A"], 6), L=np.round(right["L"], 4))):
        report = check_dlt_steps(answers)
        assert report.all_correct and report.score() == 1.0, report
    assert "tolerance" not in repr(check_dlt_steps(right)) and "within 1e-06 mm/m" in repr(check_dlt_steps(right))
    assert not check_dlt_steps({}).attempted and not check_dlt_steps(None).attempted
    assert "'a' is not an answer" in repr(check_dlt_steps(dict(right, a=1)))
    assert check_dlt_steps(dict(right, A=[1, 2]))["A"].status == "invalid"


@pytest.mark.parametrize("name", sorted(DLT_MISTAKES))
def test_dlt_steps_hint_for_each_mistake(name):
    make, item, words = DLT_MISTAKES[name]
    entry = check_dlt_steps(make())[item]
    assert entry.status == "wrong" and words in entry.message, entry


# --------------------------------------------------------------------------- notebook 03


def _col_answers(photos=PHOTOS, xy=XY):
    """The 03 answers a student computes from these photos and image coordinates (a program that does not refuse)."""
    iv = parallax_initial_values(photos[0], photos[1], xy[:, 0], xy[:, 1])
    with np.errstate(all="ignore"):
        r = collinearity_intersection(photos, xy, history=True, errors="flag", check_behind=False)
    h = r.history[0]
    X, Y, Z = iv.ground[0]
    out = dict(Px=iv.Px[0], B=iv.B, Z_A0=Z, X_A0=X, Y_A0=Y, A1=h.A[0], L1=h.L[0], estimate1=h.estimate[0])
    return dict(out, iterations=len(r.history), final=r.ground[0])


RIGHT = _col_answers()


def _xy_at_right_height(photo, xy):
    return dict(RIGHT, X_A0=inverse_collinearity(photo, xy, RIGHT["Z_A0"])[0])


def _changes():
    h = collinearity_intersection(PHOTOS, XY, history=True).history[0]
    return dict(RIGHT, L1=h.misclosure[0], estimate1=h.change[0])


B_ERR = float(np.hypot(PHOTOS[0].X0 - 2033.0, PHOTOS[0].Y0 - PHOTOS[1].Y0))
MEAN_Z = (PHOTOS[0].Z0 + PHOTOS[1].Z0) / 2
COL_MISTAKES = {
    "x' x'' swapped (Px)": (lambda: dict(RIGHT, Px=-RIGHT["Px"]), "Px", "x' and x'' are swapped"),
    "erratum B": (lambda: dict(RIGHT, B=B_ERR), "B", "2033"),
    "B with dZ": (lambda: dict(RIGHT, B=np.sqrt(RIGHT["B"] ** 2 + 100)), "B", "horizontal air base"),
    "Z sign": (lambda: dict(RIGHT, Z_A0=MEAN_Z + RIGHT["B"] * 152.14 / RIGHT["Px"]), "Z_A0", "the sign of f"),
    "erratum Z": (lambda: dict(RIGHT, Z_A0=MEAN_Z - B_ERR * 152.14 / RIGHT["Px"]), "Z_A0", "2033"),
    "radians X": (lambda: _xy_at_right_height(_photo(PHOTOS[0], unit="rad"), XY[0, 0]), "X_A0", "in degrees"),
    "pp missing X": (lambda: _xy_at_right_height(_photo(PHOTOS[0], 0.0, 0.0), XY[0, 0]), "X_A0", "x0 = 0.008"),
    "pp sign X": (lambda: _xy_at_right_height(_photo(PHOTOS[0], -0.008, 0.012), XY[0, 0]), "X_A0", "sign of the prin"),
    "R for M X": (lambda: _xy_at_right_height(transposed_mistake(PHOTOS[0]), XY[0, 0]), "X_A0", "M and R = M^T"),
    "f sign X": (
        lambda: _xy_at_right_height(PHOTOS[0], 2 * np.array([0.008, -0.012]) - XY[0, 0]),
        "X_A0",
        "sign of f",
    ),
    "erratum A1": (lambda: _col_answers([PHOTOS[0], _photo(PHOTOS[1], X0=2033.0)]), "A1", "2033"),
    "radians L1": (lambda: _col_answers([_photo(p, unit="rad") for p in PHOTOS]), "L1", "in degrees"),
    "pp missing L1": (lambda: _col_answers([_photo(p, 0.0, 0.0) for p in PHOTOS]), "L1", "x0 = 0.008"),
    "corrections L1": (_changes, "L1", "total coordinates"),
    "corrections estimate1": (_changes, "estimate1", "total coordinates"),
    "one iteration": (lambda: dict(RIGHT, iterations=1), "iterations", "one iteration is not enough"),
    "slide's two": (lambda: dict(RIGHT, iterations=2), "iterations", "slide stops after 2"),
    "last not counted": (lambda: dict(RIGHT, iterations=RIGHT["iterations"] - 1), "iterations", "count the last"),
    "one too many": (lambda: dict(RIGHT, iterations=RIGHT["iterations"] + 1), "iterations", "do not count another"),
    "stopped after one": (lambda: dict(RIGHT, final=RIGHT["estimate1"]), "final", "after one iteration"),
    "erratum final": (lambda: _col_answers([PHOTOS[0], _photo(PHOTOS[1], X0=2033.0)]), "final", "2033"),
}


def test_collinearity_steps_right_rounded_and_blank():
    assert RIGHT["iterations"] == 4  # the slide prints two; iteration 3 still changes the point by 0.1 mm
    report = check_collinearity_steps(RIGHT)
    assert report.all_correct, report
    asked = dict(Px=4, B=4, Z_A0=3, X_A0=3, Y_A0=3, A1=6, L1=4, estimate1=3, final=3)  # the decimals the task asks
    rounded = {k: (np.round(v, asked[k]) if k in asked else v) for k, v in RIGHT.items()}
    assert check_collinearity_steps(dict(rounded, A1=rounded["A1"].T.tolist())).all_correct
    assert not check_collinearity_steps({}).attempted
    assert check_collinearity_steps(dict(RIGHT, iterations=2.5))["iterations"].status == "invalid"


@pytest.mark.parametrize("name", sorted(COL_MISTAKES))
def test_collinearity_steps_hint_for_each_mistake(name):
    make, item, words = COL_MISTAKES[name]
    entry = check_collinearity_steps(make())[item]
    assert entry.status == "wrong" and words in entry.message, entry


def test_graded_mode_never_says_how_far():
    wrong = {k: np.asarray(v) + 0.5 for k, v in RIGHT.items()}
    wrong["iterations"] = 2
    assert "off by" in repr(check_collinearity_steps(wrong))
    set_feedback_mode("graded")
    try:
        reports = [check_collinearity_steps(wrong), check_dlt_steps({k: v * 1.01 for k, v in _dlt_answers().items()})]
    finally:
        set_feedback_mode(None)
    for report in reports:
        assert all(p.status in ("wrong", "recorded") and np.isnan(p.distance) for p in report.points), report
        assert "off by" not in repr(report)
