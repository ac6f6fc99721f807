"""Issue 14: notebook 04's exercise (precision of one point in four photos, a blunder to find), each mistake made here.

The right answer is computed here independently of photolib's solver: scipy's least squares on the
collinearity equations with numerical derivatives, then the lecture's formulas with numpy. Each
typical mistake is made in that independent solution and must get its hint.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares

from photolib import collinearity
from photolib.workbook.exercises import (
    MULTIPHOTO_TOLERANCE,
    check_exercise_multiphoto,
    multiphoto_exercise_data,
    set_feedback_mode,
    student_copy,
)
from photolib.workbook.exercises.mistakes import as_radians_mistake, transposed_mistake

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "04_multiphoto_precision.ipynb"
EX = multiphoto_exercise_data()
OBS = EX.xy.ravel()
SIGMA = EX.sigma_image


def _F(photos, X):
    return np.concatenate([collinearity(p, X, check=False) for p in photos])


def _A(photos, X, h=1e-3):
    """The design matrix by central differences, mm/m."""
    cols = [(_F(photos, X + e) - _F(photos, X - e)) / (2 * h) for e in np.eye(3) * h]
    return np.stack(cols, axis=1)


def _adjust(photos=EX.photos, obs=OBS, rows=None, start=EX.initial):
    """The least-squares point of the observations ``rows`` (scipy, numerical derivatives)."""
    rows = np.arange(obs.size) if rows is None else rows
    fit = least_squares(lambda X: (_F(photos, X) - obs)[rows], start, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return fit.x


def _solution(photos=EX.photos, obs=OBS):
    """Every answer from the independent least squares and the lecture's formulas (equal weights)."""
    X = _adjust(photos, obs)
    A = _A(photos, X)
    N = A.T @ A
    v = _F(photos, X) - obs
    r = obs.size - 3
    sigma0 = np.sqrt(v @ v / r)
    Q = np.linalg.inv(N)
    qvv = 1.0 - np.diag(A @ Q @ A.T)
    w = v / (SIGMA * np.sqrt(qvv))
    bad = int(np.argmax(np.abs(w)))
    readjusted = _adjust(photos, obs, np.delete(np.arange(obs.size), bad), X)
    out = dict(X=X, A=A, N=N, redundancy=r, sigma0=sigma0, sigma=sigma0 * np.sqrt(np.diag(Q)), w=w)
    return dict(out, blunder=EX.labels[bad], readjusted=readjusted)


RIGHT = _solution()
_V = _F(EX.photos, RIGHT["X"]) - OBS
_Q = np.linalg.inv(RIGHT["N"])
_QVV = 1.0 - np.diag(RIGHT["A"] @ _Q @ RIGHT["A"].T)
_PLAIN = EX.labels[int(np.argmax(np.abs(_V)))]
_BAD = EX.labels.index(RIGHT["blunder"])


def _with(**changes):
    return dict(RIGHT, **changes)


def _sigma0(divisor):
    return np.sqrt(_V @ _V / divisor)


def _wrong_photos(make):
    photos = [make(p) for p in EX.photos]
    X = _adjust(photos)
    return _with(X=X, A=_A(photos, X))


def _gauss_newton_step(X):
    """One iteration of the lecture's A X = L (total coordinates) from X."""
    A = _A(EX.photos, X)
    L = OBS - _F(EX.photos, X) + A @ X
    return np.linalg.solve(A.T @ A, A.T @ L)


def _without(i):
    return _adjust(rows=np.delete(np.arange(OBS.size), i), start=RIGHT["X"])


MISTAKES = {
    # step 1: the point, A and N
    "initial values copied": (lambda: _with(X=EX.initial), "X", "these are the initial values"),
    "one iteration": (lambda: _with(X=_gauss_newton_step(EX.initial)), "X", "after one iteration"),
    "X without the blunder": (lambda: _with(X=RIGHT["readjusted"]), "X", "step 1 uses all 2n observations"),
    "radians": (lambda: _wrong_photos(as_radians_mistake), "A", "the angles are in degrees"),
    "radians X": (lambda: _wrong_photos(as_radians_mistake), "X", "the angles are in degrees"),
    "M^T": (lambda: _wrong_photos(transposed_mistake), "X", "M and R = M^T are mixed up"),
    "M^T A": (lambda: _wrong_photos(transposed_mistake), "A", "M and R = M^T are mixed up"),
    "A without the blunder's row": (
        lambda: _with(A=np.delete(_A(EX.photos, RIGHT["readjusted"]), _BAD, axis=0)),
        "A",
        "step 1 uses all 2n observations",
    ),
    "A at the initial values": (lambda: _with(A=_A(EX.photos, EX.initial)), "A", "evaluated at the initial values"),
    "A rows x first": (
        lambda: _with(A=np.concatenate([RIGHT["A"][0::2], RIGHT["A"][1::2]])),
        "A",
        "photo by photo, x1, y1",
    ),
    "A negated": (lambda: _with(A=-RIGHT["A"]), "A", "not their negatives"),
    "A in mm/mm": (lambda: _with(A=RIGHT["A"] / 1000), "A", "millimetres and metres are mixed"),
    "N = A A^T": (lambda: _with(N=RIGHT["A"] @ RIGHT["A"].T), "N", "A A^T is 2n x 2n"),
    "N = A**2": (lambda: _with(N=RIGHT["A"] ** 2), "N", "not the elementwise square"),
    "N = column sums of A**2": (lambda: _with(N=(RIGHT["A"] ** 2).sum(axis=0)), "N", "not the elementwise square"),
    "N^-1 for N": (lambda: _with(N=_Q), "N", "this is N^-1"),
    "N at the initial values": (
        lambda: _with(N=_A(EX.photos, EX.initial).T @ _A(EX.photos, EX.initial)),
        "N",
        "evaluated at the initial values",
    ),
    # step 1: redundancy, sigma0, sigma
    "redundancy 2n": (lambda: _with(redundancy=8), "redundancy", "r = 2n - u"),
    "redundancy photos": (lambda: _with(redundancy=4), "redundancy", "two per photo"),
    "sigma0 over 2n": (lambda: _with(sigma0=_sigma0(8)), "sigma0", "r = 2n - u, not 2n or 2n - 1"),
    "sigma0 over 2n - 1": (lambda: _with(sigma0=_sigma0(7)), "sigma0", "r = 2n - u, not 2n or 2n - 1"),
    "sigma0 squared": (lambda: _with(sigma0=_sigma0(5) ** 2), "sigma0", "take the square root"),
    "sigma0 a priori": (lambda: _with(sigma0=SIGMA), "sigma0", "a-priori sigma"),
    "sigma0 without the blunder": (
        lambda: _with(sigma0=np.sqrt(np.sum(np.delete(_F(EX.photos, RIGHT["readjusted"]) - OBS, _BAD) ** 2) / 4)),
        "sigma0",
        "step 1 uses all 2n observations",
    ),
    "sigma0 in micrometres": (lambda: _with(sigma0=_sigma0(5) * 1000), "sigma0", "millimetres and metres"),
    "sigma without sigma0": (lambda: _with(sigma=np.sqrt(np.diag(_Q))), "sigma", "the covariance is sigma0^2 N^-1"),
    "sigma0 not squared": (
        lambda: _with(sigma=np.sqrt(_sigma0(5) * np.diag(_Q))),
        "sigma",
        "square sigma0 (this used sigma0 itself)",
    ),
    "sigma in mm": (lambda: _with(sigma=RIGHT["sigma"] * 1000), "sigma", "millimetres and metres are mixed"),
    "sigma from sigma0 in m": (lambda: _with(sigma=RIGHT["sigma"] / 1000), "sigma", "millimetres and metres"),
    "variances": (lambda: _with(sigma=RIGHT["sigma"] ** 2), "sigma", "their square roots"),
    "covariance matrix": (lambda: _with(sigma=_sigma0(5) ** 2 * _Q), "sigma", "their square roots"),
    "sigma with the redundancy 2n": (
        lambda: _with(sigma=_sigma0(8) * np.sqrt(np.diag(_Q))),
        "sigma",
        "r = 2n - u",
    ),
    "sigma from N": (lambda: _with(sigma=_sigma0(5) * np.sqrt(np.diag(RIGHT["N"]))), "sigma", "the inverse of N"),
    # step 2: w, the blunder, the re-adjusted point
    "w sign": (lambda: _with(w=-RIGHT["w"]), "w", "the opposite sign"),
    "w a posteriori": (lambda: _with(w=_V / (_sigma0(5) * np.sqrt(_QVV))), "w", "not the a-posteriori"),
    "w without q_vv": (lambda: _with(w=_V / SIGMA), "w", "its own standard deviation"),
    "w without sqrt": (lambda: _with(w=_V / (SIGMA * _QVV)), "w", "take the square root of q_vv"),
    "w with A Q A^T": (lambda: _with(w=_V / (SIGMA * np.sqrt(1 - _QVV))), "w", "Q_vv = P^-1 - A N^-1 A^T"),
    "w = v": (lambda: _with(w=_V), "w", "these are the residuals v"),
    "largest plain residual": (lambda: _with(blunder=_PLAIN), "blunder", "largest plain residual"),
    "wrong coordinate": (
        lambda: _with(blunder=(RIGHT["blunder"][0], "y" if RIGHT["blunder"][1] == "x" else "x")),
        "blunder",
        "the other coordinate",
    ),
    "still the blunder": (lambda: _with(readjusted=RIGHT["X"]), "readjusted", "still the adjustment with all"),
    "whole photo left out": (
        lambda: _with(readjusted=_adjust(EX.photos[:3], OBS[:6], start=RIGHT["X"])),
        "readjusted",
        "left out the whole photo",
    ),
    "plain residual left out": (
        lambda: _with(readjusted=_without(EX.labels.index(_PLAIN))),
        "readjusted",
        "largest plain residual",
    ),
    "other coordinate left out": (lambda: _with(readjusted=_without(_BAD ^ 1)), "readjusted", "other coordinate"),
}


def test_the_data_plant_a_blunder_that_plain_residuals_miss():
    """The design the exercise rests on: |w| names the blunder, the largest |v| is another photo's coordinate."""
    assert EX.photos[3].name == "4" and RIGHT["blunder"] == ("4", "x")
    assert _PLAIN[0] != RIGHT["blunder"][0]
    assert abs(RIGHT["w"][_BAD]) > 3.29
    assert np.array_equal(EX.xy, multiphoto_exercise_data().xy)  # deterministic
    EX.xy[0, 0] += 1.0  # a fresh copy on every call
    assert not np.array_equal(EX.xy, multiphoto_exercise_data().xy)
    EX.xy[0, 0] -= 1.0


def test_right_answers_in_any_shape_and_rounded_as_asked():
    report = check_exercise_multiphoto(RIGHT)
    assert report.all_correct and report.score(9) == 9, report
    decimals = dict(X=3, A=6, N=6, sigma0=5, sigma=4, w=2, readjusted=3)
    rounded = {k: (np.round(v, decimals[k]) if k in decimals else v) for k, v in RIGHT.items()}
    shaped = dict(
        rounded,
        A=rounded["A"].T.tolist(),
        w=rounded["w"].reshape(4, 2),
        X=rounded["X"][:, None],
        blunder="x4",
        redundancy=5.0,
        sigma0=[rounded["sigma0"]],
    )
    for answers in (rounded, shaped, json.loads(json.dumps({k: np.asarray(v).tolist() for k, v in RIGHT.items()}))):
        assert check_exercise_multiphoto(answers).all_correct, check_exercise_multiphoto(answers)
    for spelling in (("4", "x"), ["x", 4], "4x", "x4", "4 x"):
        assert check_exercise_multiphoto({"blunder": spelling})["blunder"].status == "correct", spelling


def test_blank_invalid_and_unknown_keys():
    assert not check_exercise_multiphoto({}).attempted and not check_exercise_multiphoto(None).attempted
    assert all(p.status == "invalid" for p in check_exercise_multiphoto([1, 2]).points)
    report = check_exercise_multiphoto({"A": [1, 2], "blunder": "z9", "redundancy": 4.5, "sigma": "a", "Sigma0": 1})
    assert [report[k].status for k in ("A", "blunder", "redundancy", "sigma")] == ["invalid"] * 4
    assert "'Sigma0' is not an answer" in repr(report)


def test_tolerances_are_the_ones_stated():
    assert (
        dict(X=1e-3, A=1e-6, N=1e-6, redundancy=0, sigma0=1e-5, sigma=1e-4, w=0.01, readjusted=1e-3)
        == MULTIPHOTO_TOLERANCE
    )
    for key in ("X", "sigma0", "sigma", "w", "readjusted"):
        off = _with(**{key: np.asarray(RIGHT[key]) + 3 * MULTIPHOTO_TOLERANCE[key]})
        assert check_exercise_multiphoto(off)[key].status == "wrong", key


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_hint_for_each_mistake(name):
    make, item, words = MISTAKES[name]
    answers = make()
    report = check_exercise_multiphoto(answers)
    entry = report[item]
    assert entry.status == "wrong" and words in entry.message, entry
    same = [k for k in RIGHT if k != item and np.array_equal(np.asarray(answers[k]), np.asarray(RIGHT[k]))]
    assert all(report[k].status == "correct" for k in same), report  # the others are still right


def test_graded_mode_never_says_how_far():
    wrong = {k: np.asarray(v) * 1.01 for k, v in RIGHT.items() if k not in ("blunder", "redundancy")}
    wrong.update(blunder=_PLAIN, redundancy=8)
    assert "off by" in repr(check_exercise_multiphoto(wrong))
    set_feedback_mode("graded")
    try:
        report = check_exercise_multiphoto(wrong)
        hinted = check_exercise_multiphoto(MISTAKES["sigma0 over 2n"][0]())
    finally:
        set_feedback_mode(None)
    assert all(p.status in ("wrong", "recorded") and np.isnan(p.distance) for p in report.points), report
    assert {p.point for p in report.points if p.status == "recorded"} == {"blunder", "redundancy"}
    assert "off by" not in repr(report) and "off by" not in repr(hinted)
    assert "r = 2n - u" in hinted["sigma0"].message


def _reference_strings():
    """The reference values as the notebook prints them (and a little coarser)."""
    out = [f"{v:.3f}" for v in (*RIGHT["X"], *RIGHT["readjusted"])]
    out += [f"{v:.2f}" for v in (*RIGHT["X"], *RIGHT["readjusted"])]
    out += [f"{RIGHT['sigma0']:.5f}", f"{RIGHT['sigma0']:.4f}"] + [f"{v:.4f}" for v in RIGHT["sigma"]]
    out += [f"{v:.6f}" for v in (*RIGHT["A"].ravel(), *RIGHT["N"].ravel())]
    return out + [f"{v:.2f}" for v in RIGHT["w"] if abs(v) > 1]


def test_student_copy_holds_no_reference_value():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    text = json.dumps(student_copy(nb))
    leaked = [s for s in _reference_strings() if s in text]
    assert not leaked, leaked
    cells = student_copy(nb)["cells"]
    start = next(i for i, c in enumerate(cells) if "multiphoto_exercise_data" in "".join(c["source"]))
    section = "".join("".join(c["source"]) for c in cells[start - 1 : start + 4])
    assert "x4" not in section and "('4', 'x')" not in section  # nor where the blunder is
    solution = json.dumps(nb)
    assert "answers_precision = {}" in solution and "check_exercise_multiphoto(answers_precision)" in solution
