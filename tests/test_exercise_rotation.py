"""Issue 14: notebook 01's exercise, M from omega, phi, kappa and one ground point by collinearity, each mistake made.

The right answer is computed here with plain numpy from ``data/lecture5.json`` (not with photolib's rotation
functions), so the check's references are tested independently.
"""

import json
from itertools import permutations
from pathlib import Path

import numpy as np
import pytest

from photolib.workbook.exercises import (
    ROTATION_EXERCISE,
    ROTATION_STEPS_TOLERANCE,
    check_rotation_steps,
    set_feedback_mode,
    student_copy,
)
from photolib.workbook.grading import GRADED

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "notebooks" / "01_rotation_and_collinearity.ipynb"
DATA = json.loads((ROOT / "data" / "lecture5.json").read_text(encoding="utf-8"))
PHOTO, OTHER = (DATA["photos"][k] for k in ("1", "2"))
CAM = DATA["cameras"][PHOTO["camera"]]
GROUND = np.array([1500.0, 1300.0, 180.0])  # the task's ground point, m


def r1(w):
    return np.array([[1, 0, 0], [0, np.cos(w), np.sin(w)], [0, -np.sin(w), np.cos(w)]])


def r2(p):
    return np.array([[np.cos(p), 0, -np.sin(p)], [0, 1, 0], [np.sin(p), 0, np.cos(p)]])


def r3(k):
    return np.array([[np.cos(k), np.sin(k), 0], [-np.sin(k), np.cos(k), 0], [0, 0, 1]])


def angles(photo=PHOTO):
    return np.radians([photo["omega"], photo["phi"], photo["kappa"]])


def project(M, photo=PHOTO, x0=CAM["x0"], y0=CAM["y0"], f=CAM["f"]):
    """x = x0 - f u/q, y = y0 - f v/q with (u, v, q) = M (P - O)."""
    u, v, q = np.asarray(M) @ (GROUND - np.array([photo["X0"], photo["Y0"], photo["Z0"]]))
    return np.array([x0 - f * u / q, y0 - f * v / q])


def answers(a=None, order=(2, 1, 0), flip=(), M=None, xy=None):
    """A student's answers from angles ``a`` (rad): elementary matrices (those in ``flip`` transposed), M, xy."""
    mats = [m(t) for m, t in zip((r1, r2, r3), angles() if a is None else a)]
    mats = [m.T if i in flip else m for i, m in enumerate(mats)]
    M = mats[order[0]] @ mats[order[1]] @ mats[order[2]] if M is None else M
    return {"M_omega": mats[0], "M_phi": mats[1], "M_kappa": mats[2], "M": M, "xy": project(M) if xy is None else xy}


RIGHT = answers()
DEG = np.array([PHOTO["omega"], PHOTO["phi"], PHOTO["kappa"]])


def only(*keys, **given):
    """The right answers of ``keys`` only, with ``given`` replacing some."""
    return {k: RIGHT[k] for k in keys} | given


MISTAKES = {
    # the elementary matrices
    "omega radians": (lambda: answers(DEG), "M_omega", "angles are in degrees"),
    "phi radians": (lambda: answers(DEG), "M_phi", "angles are in degrees"),
    "kappa radians": (lambda: answers(DEG), "M_kappa", "angles are in degrees"),
    "radians twice": (lambda: answers(np.radians(angles())), "M_kappa", "converted to radians twice"),
    "omega sines flipped": (lambda: only(M_omega=r1(angles()[0]).T), "M_omega", "sines of R1(omega)"),
    "phi sines flipped": (lambda: only(M_phi=r2(angles()[1]).T), "M_phi", "sines of R2(phi)"),
    "kappa sines flipped": (lambda: only(M_kappa=r3(angles()[2]).T), "M_kappa", "sines of R3(kappa)"),
    "omega rounded": (lambda: only(M_omega=np.round(RIGHT["M_omega"], 4)), "M_omega", "rounded"),
    "other photo": (lambda: answers(angles(OTHER)), "M_phi", "other photo"),
    "axes swapped": (lambda: only(M_omega=RIGHT["M_phi"]), "M_omega", "another angle"),
    # their product
    "M radians": (lambda: only(M=r3(DEG[2]) @ r2(DEG[1]) @ r1(DEG[0])), "M", "angles are in degrees"),
    "M radians twice": (lambda: only(M=answers(np.radians(angles()))["M"]), "M", "converted to radians twice"),
    "M order R1 R2 R3": (lambda: answers(order=(0, 1, 2)), "M", "order of the product"),
    "M order R2 R3 R1": (lambda: answers(order=(1, 2, 0)), "M", "order of the product"),
    "M^T": (lambda: only(M=RIGHT["M"].T), "M", "M and R = M^T"),
    "M with R1 flipped": (lambda: only(M=answers(flip=(0,))["M"]), "M", "sines of R1(omega)"),
    "M with R2 flipped": (lambda: only(M=answers(flip=(1,))["M"]), "M", "sines of R2(phi)"),
    "M with R3 flipped": (lambda: only(M=answers(flip=(2,))["M"]), "M", "sines of R3(kappa)"),
    "M follows from M_phi": (lambda: answers(flip=(1,)), "M", "follows from your M_phi"),
    "M follows from two": (lambda: answers(flip=(0, 2)), "M", "follows from your M_omega, M_kappa: fix them"),
    "M follows, own order": (lambda: answers(flip=(1,), order=(0, 1, 2)), "M", "order of the product"),
    "M rounded": (lambda: only(M=np.round(RIGHT["M"], 4)), "M", "rounded"),
    "M other photo": (lambda: only(M=answers(angles(OTHER))["M"]), "M", "other photo"),
    # xy
    "f sign": (lambda: only(xy=project(RIGHT["M"], f=-CAM["f"])), "xy", "sign of f"),
    "pp missing": (lambda: only(xy=project(RIGHT["M"], x0=0.0, y0=0.0)), "xy", "principal point is missing"),
    "pp sign": (lambda: only(xy=project(RIGHT["M"], x0=-CAM["x0"], y0=-CAM["y0"])), "xy", "wrong sign: x = x0"),
    "xy with M^T": (lambda: only(xy=project(RIGHT["M"].T)), "xy", "M and R = M^T"),
    "xy in metres": (lambda: only(xy=RIGHT["xy"] / 1000), "xy", "off by 1000"),
    "f in metres": (lambda: only(xy=project(RIGHT["M"], f=CAM["f"] / 1000)), "xy", "off by 1000"),
    "x y swapped": (lambda: only(xy=RIGHT["xy"][::-1]), "xy", "x and y are swapped"),
    "xy follows from M": (lambda: answers(M=RIGHT["M"].T), "xy", "follows from your M: fix it first"),
    "xy follows from M_kappa": (
        lambda: {k: v for k, v in answers(flip=(2,)).items() if k != "M"},
        "xy",
        "follows from your M_kappa",
    ),
    "xy radians (no M given)": (lambda: only(xy=answers(DEG)["xy"]), "xy", "angles are in degrees"),
    "xy order (no M given)": (lambda: only(xy=answers(order=(0, 1, 2))["xy"]), "xy", "order of the product"),
    "xy other photo": (lambda: only(xy=project(answers(angles(OTHER))["M"], OTHER)), "xy", "other photo"),
}


def test_right_answer_in_any_shape_and_at_the_tolerance():
    report = check_rotation_steps(RIGHT)
    assert report.all_correct, report
    assert report.score(5) == 5
    flat = {k: np.ravel(v).tolist() for k, v in RIGHT.items()}
    assert check_rotation_steps(flat).all_correct
    odd = {k: np.reshape(v, (-1, 1)) for k, v in RIGHT.items()} | {"xy": np.reshape(RIGHT["xy"], (1, 2))}
    assert check_rotation_steps(odd).all_correct
    decimals = {"M_omega": 6, "M_phi": 6, "M_kappa": 6, "M": 6, "xy": 3}  # half a unit is inside the tolerance
    assert check_rotation_steps({k: np.round(v, decimals[k]) for k, v in RIGHT.items()}).all_correct
    assert ROTATION_STEPS_TOLERANCE == {"M_omega": 1e-6, "M_phi": 1e-6, "M_kappa": 1e-6, "M": 1e-6, "xy": 1e-3}
    assert tuple(ROTATION_EXERCISE["ground"]) == tuple(GROUND)
    assert "within 1e-06 per element" in repr(report) and "within 0.001 mm" in repr(report)


def test_blank_invalid_and_unknown_keys():
    for blank in ({}, None):
        report = check_rotation_steps(blank)
        assert not report.attempted and "not attempted yet" in repr(report)
    report = check_rotation_steps(dict(RIGHT, M=np.ravel(RIGHT["M"])[:8], xy="x, y", Mkappa=1))
    assert report["M"].status == "invalid" and "9 numbers" in report["M"].message
    assert report["xy"].status == "invalid" and "x, y in mm" in report["xy"].message
    assert report["M_kappa"].status == "correct"
    assert "'Mkappa' is not an answer this exercise asks for" in repr(report)
    assert all(p.status == "invalid" for p in check_rotation_steps([1, 2, 3]).points)


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_hint_for_each_mistake(name):
    make, key, words = MISTAKES[name]
    report = check_rotation_steps(make())
    entry = report[key]
    assert entry.status == "wrong" and words in entry.message, entry
    assert "off by" in entry.message


def test_a_wrong_answer_without_a_known_mistake_gets_the_steps_advice():
    report = check_rotation_steps(only(M=RIGHT["M"] + 0.01, xy=RIGHT["xy"] + 0.5))
    assert "hint" not in report["M"].message and "M = M_kappa @ M_phi @ M_omega" in report["M"].message
    assert "hint" not in report["xy"].message and "x = x0 - f u/q" in report["xy"].message


def test_messages_never_hold_the_reference():
    wrong = {k: np.asarray(v) + 0.3 for k, v in RIGHT.items()}
    text = repr(check_rotation_steps(wrong)) + repr(check_rotation_steps(answers(DEG)))
    for v in np.concatenate([np.ravel(v) for v in RIGHT.values()]):
        if abs(abs(v) - 1) > 1e-12 and v != 0:
            assert f"{abs(v):.4f}" not in text


def test_graded_mode_never_says_how_far():
    mistakes = [answers(DEG), answers(order=(0, 1, 2)), only(xy=RIGHT["xy"] + 0.5), answers(flip=(1,))]
    assert "off by" in repr(check_rotation_steps(mistakes[0]))
    set_feedback_mode("graded")
    try:
        reports = [check_rotation_steps(m) for m in mistakes]
    finally:
        set_feedback_mode(None)
    for report in reports:
        wrong = [p for p in report.points if p.status == "wrong"]
        assert wrong and all(np.isnan(p.distance) and p.message.startswith("wrong") for p in wrong), report
        assert "off by" not in repr(report)
    assert "hint: it follows from your M_phi" in reports[3]["M"].message


def test_the_wrong_orders_are_all_told_apart_from_the_right_one():
    for order in permutations(range(3)):
        entry = check_rotation_steps(answers(order=order))["M"]
        assert (entry.status == "correct") == (order == (2, 1, 0)), (order, entry)


def _student_text(nb):
    return "\n".join(c["source"] if isinstance(c["source"], str) else "".join(c["source"]) for c in nb["cells"])


def test_notebook_solution_passes_and_student_copy_holds_no_reference():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    check_cells = [c for c in nb["cells"] if "check_rotation_steps(answers_rotation)" in "".join(c["source"])]
    assert len(check_cells) == 1 and check_cells[0]["metadata"]["nbgrader"]["points"] == 5
    printed = "".join("".join(o.get("text", "")) for o in check_cells[0]["outputs"])
    assert "5 of 5 answers correct" in printed, printed
    copy = student_copy(nb)
    assert copy is not None
    text = _student_text(copy)
    assert "BEGIN SOLUTION" not in text and "answers_rotation = {}" in text
    assert all(not c.get("outputs") for c in copy["cells"] if c["cell_type"] == "code")
    # Section 1 prints the slide's M1 (4 decimals) on purpose, before the exercise: 4 decimals are allowed there only.
    slide = [_student_text({"cells": [c]}) for c in copy["cells"] if "M_slide = {" in "".join(c["source"])]
    rest = _student_text({"cells": [c for c in copy["cells"] if "M_slide = {" not in "".join(c["source"])]})
    assert len(slide) == 1
    for v in np.concatenate([np.ravel(v) for v in RIGHT.values()]):
        if abs(abs(v) - 1) < 1e-12 or v == 0:
            continue
        for d in (4, 5, 6, 7):
            assert f"{abs(v):.{d}f}" not in rest, (v, d)
            assert d == 4 or f"{abs(v):.{d}f}" not in slide[0], (v, d)


def test_graded_by_the_grader():
    assert ("rotation-steps", "answers_rotation", check_rotation_steps) in GRADED["01_rotation_and_collinearity.ipynb"]
