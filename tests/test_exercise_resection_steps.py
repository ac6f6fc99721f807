"""Issue 14: the steps of notebook 08's space resection, written with numpy; each typical mistake made here.

The right steps are computed in this file from the exercise data alone: the pixel convention, a linear
least-squares 2D similarity, the lecture's M = R3(kappa) R2(phi) R1(omega), numerical derivatives and a plain
Gauss-Newton loop (not photolib's resection).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from photolib.workbook.exercises import check_resection_steps, resection_exercise_data, set_feedback_mode
from photolib.workbook.student_copies import TEXT_STUB, student_copy

EX = resection_exercise_data()
CAM = EX.camera
IDS = list(EX.control)
GROUND = np.array([EX.control[i] for i in IDS])
RC = np.array([EX.measurements[i] for i in IDS])  # (row, col) by GCP id
H, W, PX = EX.sensor.height_px, EX.sensor.width_px, EX.sensor.pixel_size
NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "08_rectification_from_gcps.ipynb"


def _pixels_to_mm(rows, cols, half=0.5, y_up=True):
    x = (cols + half - W / 2) * PX
    y = (H / 2 - rows - half) * PX if y_up else (rows + half - H / 2) * PX
    return np.column_stack([x, y])


XY = _pixels_to_mm(RC[:, 0], RC[:, 1])


def _M(omega, phi, kappa):
    cw, sw, cp, sp, ck, sk = np.cos(omega), np.sin(omega), np.cos(phi), np.sin(phi), np.cos(kappa), np.sin(kappa)
    R1 = np.array([[1, 0, 0], [0, cw, sw], [0, -sw, cw]])
    R2 = np.array([[cp, 0, -sp], [0, 1, 0], [sp, 0, cp]])
    R3 = np.array([[ck, sk, 0], [-sk, ck, 0], [0, 0, 1]])
    return R3 @ R2 @ R1


def _F(p, x0=CAM.x0, y0=CAM.y0, ground=GROUND):
    """x1, y1, x2, ... (mm) of the GCPs under p = (omega, phi, kappa rad, X0, Y0, Z0 m)."""
    u = (ground - p[3:]) @ _M(*p[:3]).T
    return np.column_stack([x0 - CAM.f * u[:, 0] / u[:, 2], y0 - CAM.f * u[:, 1] / u[:, 2]]).ravel()


def _jacobian(p, **kw):
    """Central differences, 2n x 6."""
    steps = [1e-6] * 3 + [1e-3] * 3
    cols = []
    for j, h in enumerate(steps):
        e = np.zeros(6)
        e[j] = h
        cols.append((_F(p + e, **kw) - _F(p - e, **kw)) / (2 * h))
    return np.column_stack(cols)


def _similarity(xy, ground=GROUND, x0=CAM.x0, y0=CAM.y0):
    """omega = phi = 0, kappa, X0, Y0 (rad, m) and Z0 = s f + mean Z, from X = a u - b v + X0, Y = b u + a v + Y0."""
    u, v, n = xy[:, 0] - x0, xy[:, 1] - y0, len(xy)
    S = np.zeros((2 * n, 4))
    S[0::2] = np.column_stack([u, -v, np.ones(n), np.zeros(n)])
    S[1::2] = np.column_stack([v, u, np.zeros(n), np.ones(n)])
    a, b, X0, Y0 = np.linalg.lstsq(S, ground[:, :2].ravel(), rcond=None)[0]
    return np.array([0.0, 0.0, np.arctan2(b, a), X0, Y0, np.hypot(a, b) * CAM.f + ground[:, 2].mean()])


def _deg(p):
    return np.concatenate([np.degrees(p[:3]), p[3:]])


def _steps(xy=XY, ground=GROUND, x0=CAM.x0, y0=CAM.y0):
    """Every answer of the exercise from these data, and the final parameters."""
    p = _similarity(xy, ground, x0, y0)
    out = {"xy": xy, "initial": _deg(p)}
    for it in range(1, 30):
        A = _jacobian(p, x0=x0, y0=y0, ground=ground)
        L = xy.ravel() - _F(p, x0, y0, ground)
        d = np.linalg.solve(A.T @ A, A.T @ L)
        if it == 1:
            out.update(A1=A, L1=L, N1=A.T @ A, corrections1=d)
        p = p + d
        if np.all(np.abs(d[:3]) < 1e-8) and np.all(np.abs(d[3:]) < 1e-5):
            break
    out["iterations"] = it
    return out, p


RIGHT, FINAL = _steps()
P0 = _similarity(XY)
N_IT = RIGHT["iterations"]


def _in_degrees():
    """A and L with the initial angles in degrees put into the sines (as radians)."""
    p = np.concatenate([_deg(P0)[:3], P0[3:]])
    A, L = _jacobian(p), XY.ravel() - _F(p)
    return A, L, np.linalg.solve(A.T @ A, A.T @ L)


# --------------------------------------------------------------------------- right, blank, shapes, modes


def test_right_steps_are_all_correct():
    report = check_resection_steps(RIGHT)
    assert report.all_correct, repr(report)
    assert report.score(7) == 7.0 and not report.warnings()


def test_any_shape_and_plain_data_are_accepted():
    """Nested lists (the grader reads JSON), a transposed xy and A, a flat N, the count as a float."""
    plain = json.loads(json.dumps({k: np.asarray(v).tolist() for k, v in RIGHT.items()}))
    assert check_resection_steps(plain).all_correct
    turned = dict(RIGHT, xy=XY.T, A1=RIGHT["A1"].T, N1=RIGHT["N1"].ravel(), iterations=float(N_IT))
    turned["initial"] = RIGHT["initial"] + [0.0, 0.0, 360.0, 0.0, 0.0, 0.0]  # kappa modulo 360 deg
    assert check_resection_steps(turned).all_correct, repr(check_resection_steps(turned))


def test_blank_is_not_attempted():
    for blank in ({}, None, {"xy": None}):
        report = check_resection_steps(blank)
        assert not report.attempted and report.score(7) == 0.0
        assert all(p.message == "not attempted" for p in report.points)
    assert all(p.status == "invalid" for p in check_resection_steps([1, 2]).points)


def test_unknown_keys_and_invalid_answers():
    report = check_resection_steps({"XY": XY, "A": RIGHT["A1"], "N1": np.eye(5), "iterations": 2.5})
    assert any("'XY'" in w for w in report.warnings()) and any("'A'" in w for w in report.warnings())
    assert report["N1"].status == "invalid" and "36 finite numbers" in report["N1"].message
    assert report["iterations"].status == "invalid"
    assert check_resection_steps({"xy": "58.8 mm"})["xy"].status == "invalid"


def test_a_step_right_for_accepted_earlier_answers_counts():
    """Initial values within their tolerance (kappa 5e-5 deg off): A and L computed from them are right."""
    p = P0 + [0.0, 0.0, np.radians(5e-5), 0.0, 0.0, 0.0]
    answers = {"initial": _deg(p), "A1": _jacobian(p), "L1": XY.ravel() - _F(p)}
    report = check_resection_steps(answers)
    assert all(report[k].status == "correct" for k in answers), repr(report)
    assert "of what your initial give" in report["A1"].message  # A is off the reference by more than 1e-4 mm/rad


def test_graded_mode_never_says_how_far():
    half = _steps(_pixels_to_mm(RC[:, 0], RC[:, 1], half=0.0))[0]
    set_feedback_mode("graded")
    try:
        report = check_resection_steps(dict(half, L1=-RIGHT["L1"], iterations=1))
    finally:
        set_feedback_mode(None)
    text = repr(report)
    assert "off by" not in text and "half a pixel off" in text and "follows from your xy" in text
    assert "not computed - observed" in text and all(np.isnan(p.distance) for p in report.points)


# --------------------------------------------------------------------------- the typical mistakes


def _half_pixel():
    return _pixels_to_mm(RC[:, 0], RC[:, 1], half=0.0)


def _y_down():
    return _pixels_to_mm(RC[:, 0], RC[:, 1], y_up=False)


def _perm(a, order):
    return np.asarray(a)[..., order]


def _with_its_N(A):
    return {"A1": A, "N1": A.T @ A}


MEASURED_ORDER = [IDS.index(i) for i in EX.measurements]

MISTAKES = {
    # the photo coordinates: the pixel convention
    "half pixel": (lambda: {"xy": _half_pixel()}, "xy", "half a pixel off"),
    "y not flipped": (lambda: {"xy": _y_down()}, "xy", "the image y axis points up"),
    "row and col swapped": (lambda: {"xy": _pixels_to_mm(RC[:, 1], RC[:, 0])}, "xy", "row and column are swapped"),
    "pixels, not mm": (lambda: {"xy": XY / PX}, "xy", "must be in mm"),
    "raw (col, row)": (lambda: {"xy": RC[:, ::-1]}, "xy", "(row, col) pixel positions"),
    "measuring order": (lambda: {"xy": XY[MEASURED_ORDER]}, "xy", "paired by position"),
    # the initial values
    "initial from half-pixel xy": (lambda: {"initial": _deg(_similarity(_half_pixel()))}, "initial", "half a pixel"),
    "initial follows from xy": (lambda: _steps(_y_down())[0], "initial", "follows from your xy"),
    "kappa sign": (lambda: {"initial": _deg(P0 * [1, 1, -1, 1, 1, 1])}, "initial", "kappa has the wrong sign"),
    "Z0 without mean height": (
        lambda: {"initial": _deg(P0 - [0, 0, 0, 0, 0, GROUND[:, 2].mean()])},
        "initial",
        "mean height of the GCPs",
    ),
    "kappa in radians": (lambda: {"initial": P0}, "initial", "the angles are in radians"),
    "X and Y swapped": (
        lambda: {"initial": _deg(_similarity(XY, GROUND[:, [1, 0, 2]]))},
        "initial",
        "X and Y of the GCPs are swapped",
    ),
    "no principal point": (lambda: {"initial": _deg(_similarity(XY, x0=0.0, y0=0.0))}, "initial", "principal point is"),
    "pp sign": (
        lambda: {"initial": _deg(_similarity(XY, x0=-CAM.x0, y0=-CAM.y0))},
        "initial",
        "sign of the principal point",
    ),
    # iteration 1
    "A columns, centre first": (
        lambda: {"A1": _perm(RIGHT["A1"], [3, 4, 5, 0, 1, 2])},
        "A1",
        "columns of A are in another order",
    ),
    "A columns, kappa phi omega": (
        lambda: {"A1": _perm(RIGHT["A1"], [2, 1, 0, 3, 4, 5])},
        "A1",
        "columns of A are in another order",
    ),
    "A with degrees in the sines": (lambda: {"A1": _in_degrees()[0]}, "A1", "before taking sines and cosines"),
    "A per degree": (lambda: {"A1": RIGHT["A1"] * np.repeat([np.pi / 180, 1], 3)}, "A1", "not per degree"),
    "A rows x then y": (
        lambda: {"A1": np.vstack([RIGHT["A1"][0::2], RIGHT["A1"][1::2]])},
        "A1",
        "the rows of A and L go",
    ),
    "L rows x then y": (lambda: {"L1": np.r_[RIGHT["L1"][0::2], RIGHT["L1"][1::2]]}, "L1", "the rows of A and L go"),
    "L computed - observed": (lambda: {"L1": -RIGHT["L1"]}, "L1", "not computed - observed"),
    "L with degrees in the sines": (lambda: {"L1": _in_degrees()[1]}, "L1", "before taking sines and cosines"),
    "L follows from xy": (
        lambda: {"xy": _half_pixel(), "initial": RIGHT["initial"], "L1": _half_pixel().ravel() - _F(P0)},
        "L1",
        "follows from your xy, which is wrong",
    ),
    "N = A A^T": (lambda: {"N1": RIGHT["A1"] @ RIGHT["A1"].T}, "N1", "not A A^T"),
    "N follows from A": (  # (a wrong kappa or the rows in another order would leave N = A^T A as it is)
        lambda: _with_its_N(RIGHT["A1"] / [1, 1, 1, 2, 2, 2]),
        "N1",
        "follows from your A1",
    ),
    "corrections with the wrong sign": (
        lambda: {"corrections1": -RIGHT["corrections1"]},
        "corrections1",
        "the corrections have the wrong sign",
    ),
    "corrections follow from L": (
        lambda: {"L1": -RIGHT["L1"], "corrections1": -RIGHT["corrections1"]},
        "corrections1",
        "follows from your L1",
    ),
    "corrections in degrees": (
        lambda: {"corrections1": np.r_[np.degrees(RIGHT["corrections1"][:3]), RIGHT["corrections1"][3:]]},
        "corrections1",
        "do not convert them",
    ),
    "corrections, centre first": (
        lambda: {"corrections1": _perm(RIGHT["corrections1"], [3, 4, 5, 0, 1, 2])},
        "corrections1",
        "in another order",
    ),
    "corrections with degrees in the sines": (
        lambda: {"corrections1": _in_degrees()[2]},
        "corrections1",
        "before taking sines and cosines",
    ),
    # the number of iterations
    "stopped after one iteration": (lambda: {"iterations": 1}, "iterations", "one iteration is not enough"),
    "last iteration not counted": (lambda: {"iterations": N_IT - 1}, "iterations", "count the last iteration too"),
    "one iteration too many": (lambda: {"iterations": N_IT + 1}, "iterations", "do not count another"),
    "loop did not converge": (lambda: {"iterations": 20}, "iterations", "did not converge"),
}


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_mistake_gets_its_hint(name):
    make, key, words = MISTAKES[name]
    report = check_resection_steps(make())
    entry = report[key]
    assert entry.status == "wrong" and words in entry.message, (name, repr(report))


def test_the_right_chain_with_a_wrong_start_says_where_it_went_wrong():
    """Every step right for the half-pixel xy: each says which earlier answer it follows from."""
    report = check_resection_steps(_steps(_half_pixel())[0])
    assert "half a pixel off" in report["xy"].message
    for key, words in (("initial", "your xy"), ("A1", "your initial"), ("L1", "your xy and initial")):
        assert f"follows from {words}" in report[key].message, repr(report)
    assert "follows from your A1" in report["N1"].message
    assert "follows from your N1, A1 and L1" in report["corrections1"].message
    assert report["iterations"].status == "correct"


# --------------------------------------------------------------------------- the student copy of notebook 08


def _student_text():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    copy = student_copy(nb)
    return copy, "\n".join("".join(c["source"]) for c in copy["cells"])


def test_student_copy_holds_no_reference_value():
    copy, text = _student_text()
    assert all(c.get("outputs", []) == [] for c in copy["cells"] if c["cell_type"] == "code")
    values = [f"{v:.4f}" for v in np.degrees(FINAL[:3])] + [f"{v:.2f}" for v in FINAL[3:]]
    values += [f"{RIGHT['initial'][2]:.4f}"] + [f"{v:.2f}" for v in RIGHT["initial"][3:]]
    values += [f"{v:.4f}" for v in XY[0]] + [f"{v:.4f}" for v in RIGHT["A1"][0, :3]]
    values += [f"{v:.4f}" for v in RIGHT["L1"][:3]] + [f"{RIGHT['N1'][0, 0]:.1f}"]
    values += [f"{v:.2f}" for v in RIGHT["corrections1"][3:]]
    assert not [v for v in values if v in text]
    assert "answers_resection_steps = {}" in text and "check_resection_steps(answers_resection_steps)" in text
    assert "space_resection(ex.camera" not in text and "eop_jacobian(Photo" not in text


def test_student_copy_does_not_answer_exercise_5_3():
    copy, text = _student_text()
    written = [c for c in copy["cells"] if c.get("metadata", {}).get("nbgrader", {}).get("grade_id") == "ex5_3_written"]
    assert len(written) == 1 and "".join(written[0]["source"]) == TEXT_STUB
    for answering in (
        "least GCPs",
        "what it assumes",
        "no camera data at all",
        "Methods 2 and 3 recover an orientation",
        "So the answer to exercise 5.3",
        "It was the most accurate method here",
        "I would use space resection",
    ):
        assert answering not in text, answering
