"""Issue 14 item 3: notebook 05's steps exercise -- the lecture's DEM loop by hand for point 5 on photo 2.

The right answer is computed here, independently of photolib.monoplot and of the check's own loop: the
rotation from tests/reference.py, the DEM grid interpolated by scipy's RegularGridInterpolator (bilinear or
nearest between the cell centres) and the lecture's loop written below. Each typical mistake is made in
that loop, and the check must name it.
"""

import json

import numpy as np
import pytest
from reference import rotation_closed_form
from scipy.interpolate import RegularGridInterpolator

from photolib import read_dem
from photolib.workbook.datasets import data_path, load_lecture5
from photolib.workbook.exercises import (
    EXERCISE_POINTS,
    MONOPLOT_DEM,
    MONOPLOT_STEPS_POINT,
    NOTEBOOK_DIR,
    check_monoplot_steps,
    set_feedback_mode,
    student_copy,
)

PROJECT = load_lecture5()
PHOTO = PROJECT.photos["2"]
_DEM = read_dem(data_path(MONOPLOT_DEM))
HEIGHTS = _DEM.heights
# cell centres: column c at x_origin + c cell, row r at y_origin - r cell (ascending for scipy: rows flipped)
_XS = _DEM.x_origin + _DEM.cell_size * np.arange(HEIGHTS.shape[1])
_YS = (_DEM.y_origin - _DEM.cell_size * np.arange(HEIGHTS.shape[0]))[::-1]
TERRAIN = {
    how: RegularGridInterpolator((_YS, _XS), HEIGHTS[::-1], method=how, bounds_error=False)
    for how in ("linear", "nearest")
}
MEAN = float(HEIGHTS.mean())


def _terrain(X, Y, how="linear"):
    return float(TERRAIN[how]([[Y, X]])[0])


def _ray(xy, mistake=None):
    """The ground direction of image point xy on photo 2, with the closed-form M (and a mistake, if any)."""
    angles = np.array(PHOTO.angles_deg) if mistake == "radians" else np.radians(PHOTO.angles_deg)
    M = rotation_closed_form(*angles)
    x0, y0 = (0.0, 0.0) if mistake == "no principal point" else (PHOTO.camera.x0, PHOTO.camera.y0)
    f = -PHOTO.camera.f if mistake == "f sign" else PHOTO.camera.f
    v = np.array([xy[0] - x0, xy[1] - y0, -f])
    return (M if mistake == "transpose" else M.T) @ v


def _loop(xy=None, start=MEAN, mistake=None, tol=1e-3, passes=50):
    """The lecture's loop as a student writes it; the answers of the steps exercise."""
    xy = PROJECT.points[MONOPLOT_STEPS_POINT]["2"] if xy is None else xy
    d, C = _ray(xy, mistake), np.array([PHOTO.X0, PHOTO.Y0, PHOTO.Z0])
    how = "nearest" if mistake == "nearest" else "linear"
    Z, rows = start, []
    for _ in range(passes):
        X, Y = C[:2] + (Z - C[2]) * d[:2] / d[2]
        h = _terrain(Y, X, how) if mistake == "swapped read" else _terrain(X, Y, how)
        dxy = np.hypot(X - rows[-1][0], Y - rows[-1][1]) if rows else np.inf
        rows.append((X, Y, h))
        if abs(h - Z) < tol and (mistake == "only dZ" or dxy < tol):
            break
        Z = h
    rows = np.array(rows)
    return {"Z_start": start, "first": rows[0], "history": rows, "passes": len(rows), "final": rows[-1]}


RIGHT = _loop()
N = RIGHT["passes"]


def _without(answers, *keys):
    return {k: v for k, v in answers.items() if k not in keys}


def _history(rows, passes=None):
    return dict(RIGHT, history=rows, passes=len(rows) if passes is None else passes)


def _on_ray():
    X, Y, Z = RIGHT["final"]
    d = _ray(PROJECT.points[MONOPLOT_STEPS_POINT]["2"])
    return dict(RIGHT, final=RIGHT["final"] + 0.5 * d / d[2])  # half a metre higher up the ray


def _on_terrain():
    X, Y, _ = RIGHT["final"]
    return dict(RIGHT, final=np.array([X + 1.0, Y, _terrain(X + 1.0, Y)]))


def _z_used():
    rows = RIGHT["history"].copy()
    rows[:, 2] = [MEAN, *rows[:-1, 2]]
    return dict(RIGHT, history=rows)


WRONG_ROWS = RIGHT["history"][:4] + 0.5  # no mistake's passes: another length, not the loop's first rows

# name: (answers, the item, words of its hint)
MISTAKES = {
    "start 0": (lambda: _loop(start=0.0), "Z_start", "not at Z = 0"),
    "start 0 first": (lambda: _loop(start=0.0), "first", "follows from your Z_start"),
    "start 0 history": (lambda: _loop(start=0.0), "history", "follows from your Z_start"),
    "start 0, no Z_start": (lambda: _without(_loop(start=0.0), "Z_start"), "first", "DEM's mean height"),
    "start Z0": (lambda: _loop(start=PHOTO.Z0), "Z_start", "camera's height Z0"),
    "start Z0 passes": (lambda: _loop(start=PHOTO.Z0), "passes", "follows from your Z_start"),
    "start Z0, no Z_start": (lambda: _without(_loop(start=PHOTO.Z0), "Z_start"), "history", "DEM's mean height"),
    "start Z0 passes, no Z_start": (lambda: _without(_loop(start=PHOTO.Z0), "Z_start"), "passes", "mean height"),
    "midrange": (lambda: _loop(start=(HEIGHTS.min() + HEIGHTS.max()) / 2), "Z_start", "(lowest + highest) / 2"),
    "nearest first": (lambda: _loop(mistake="nearest"), "first", "bilinearly"),
    "nearest history": (lambda: _loop(mistake="nearest"), "history", "bilinearly"),
    "nearest passes": (lambda: _loop(mistake="nearest"), "passes", "bilinearly"),
    "nearest final": (lambda: _loop(mistake="nearest"), "final", "bilinearly"),
    "one pass": (lambda: _loop(passes=1), "passes", "stopped after one pass"),
    "one pass history": (lambda: _loop(passes=1), "history", "stopped after one pass"),
    "one pass final": (lambda: _loop(passes=1), "final", "stopped after one pass"),
    "tolerance 1 cm": (lambda: _loop(tol=0.01), "passes", "one pass too few"),
    "tolerance 1 cm history": (lambda: _loop(tol=0.01), "history", "one pass too few"),
    "only the height change": (lambda: _loop(mistake="only dZ"), "passes", "BOTH below 0.001 m"),
    "tolerance 0.1 mm": (lambda: _loop(tol=1e-4), "passes", "one pass too many"),
    "tolerance 0.1 mm history": (lambda: _loop(tol=1e-4), "history", "one pass too many"),
    "history stopped early": (lambda: _history(RIGHT["history"][:3], N), "history", "stopped too early"),
    "history too long": (lambda: _history(RIGHT["history"][[*range(N), -1, -1]], N), "history", "go on after"),
    "history of another length": (lambda: _history(WRONG_ROWS, N), "history", "one row per pass"),
    "passes from the history": (lambda: _history(WRONG_ROWS), "passes", "follows from your history"),
    "final from the history": (lambda: dict(_history(WRONG_ROWS, N), final=WRONG_ROWS[-1]), "final", "your history"),
    "swapped read first": (lambda: _loop(mistake="swapped read"), "first", "swapped when reading the DEM"),
    "swapped read history": (lambda: _loop(mistake="swapped read"), "history", "swapped when reading the DEM"),
    "swapped read final": (lambda: _loop(mistake="swapped read"), "final", "swapped when reading the DEM"),
    "radians first": (lambda: _loop(mistake="radians"), "first", "angles are in degrees"),
    "radians final": (lambda: _loop(mistake="radians"), "final", "angles are in degrees"),
    "M for M^T first": (lambda: _loop(mistake="transpose"), "first", "R = M^T"),
    "M for M^T history": (lambda: _loop(mistake="transpose"), "history", "R = M^T"),
    "M for M^T passes": (lambda: _loop(mistake="transpose"), "passes", "R = M^T"),
    "principal point first": (lambda: _loop(mistake="no principal point"), "first", "principal point x0 = 0.008"),
    "principal point final": (lambda: _loop(mistake="no principal point"), "final", "principal point x0 = 0.008"),
    "f sign first": (lambda: _loop(mistake="f sign"), "first", "the sign of f"),
    "f sign final": (lambda: _loop(mistake="f sign"), "final", "the sign of f"),
    "plane height in first": (lambda: dict(RIGHT, first=[*RIGHT["first"][:2], MEAN]), "first", "not the height of"),
    "heights used in history": (_z_used, "history", "not the height of the plane the pass started on"),
    "first is the final": (lambda: dict(RIGHT, first=RIGHT["final"]), "first", "converged point"),
    "X and Y swapped": (lambda: dict(RIGHT, final=RIGHT["final"][[1, 0, 2]]), "final", "X and Y are swapped"),
    "final on the ray": (_on_ray, "final", "on the image ray but not on the terrain"),
    "final on the terrain": (_on_terrain, "final", "on the terrain but not on the ray"),
}


def test_the_right_answer_in_any_shape():
    assert 5 <= N <= 10  # point 5 needs a few passes more than the lecture's point 1
    report = check_monoplot_steps(RIGHT)
    assert report.all_correct and report.score(5) == 5, report
    assert "correct (within 0.001 m)" in repr(report)
    shaped = dict(
        Z_start=[RIGHT["Z_start"]],
        first=RIGHT["first"].reshape(1, 3).tolist(),
        history=RIGHT["history"].T,
        passes=np.int64(N),
        final=tuple(RIGHT["final"]),
    )
    rounded = {k: np.round(v, 3) for k, v in RIGHT.items()}  # the 3 decimals the task asks
    for answers in (shaped, rounded, dict(RIGHT, history=RIGHT["history"].ravel(), passes=float(N))):
        assert check_monoplot_steps(answers).all_correct, answers


def test_blank_invalid_and_unknown_keys():
    for blank in ({}, None, {"Z_starts": 160.3}):
        report = check_monoplot_steps(blank)
        assert not report.attempted and "not attempted" in repr(report)
    assert "'Z_starts' is not an answer" in repr(check_monoplot_steps({"Z_starts": 160.3}))
    assert "'Final' is not an answer" in repr(check_monoplot_steps(dict(RIGHT, Final=1)))
    bad = check_monoplot_steps(dict(Z_start="abc", first=[1, 2], history=np.ones(8), passes=2.5, final=[np.nan] * 3))
    assert all(p.status == "invalid" for p in bad.points), bad
    assert check_monoplot_steps([1, 2, 3]).points[0].status == "invalid"
    partial = check_monoplot_steps({"final": RIGHT["final"]})
    assert partial["final"].status == "correct" and partial["history"].status == "missing"


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_hint_for_each_mistake(name):
    make, item, words = MISTAKES[name]
    entry = check_monoplot_steps(make())[item]
    assert entry.status == "wrong" and words in entry.message, entry


def test_the_mistakes_differ_from_the_right_answer():
    """Each mistake changes the item it is tested on by more than the tolerance (so the hint is needed)."""
    for name, (make, item, _) in MISTAKES.items():
        a, b = np.asarray(make()[item], dtype=float), np.asarray(RIGHT[item], dtype=float)
        assert a.shape != b.shape or np.max(np.abs(a - b)) > 1e-3, name


def test_graded_mode_never_says_how_far():
    wrong = [_loop(start=0.0), _loop(mistake="nearest"), _history(WRONG_ROWS, N), {k: v + 1 for k, v in RIGHT.items()}]
    assert "off by" in repr(check_monoplot_steps(wrong[-1]))
    set_feedback_mode("graded")
    try:
        reports = [check_monoplot_steps(w) for w in wrong]
    finally:
        set_feedback_mode(None)
    for report in reports:
        assert "off by" not in repr(report), report
        assert all(np.isnan(p.distance) for p in report.points if p.status == "wrong"), report
    assert reports[2]["history"].status == "wrong" and "wrong number of rows" in reports[2]["history"].message


def test_no_reference_value_is_printed_or_in_the_student_copy():
    points = {pid: _loop(PROJECT.points[pid]["2"])["final"] for pid in EXERCISE_POINTS}
    values = [RIGHT["Z_start"], *np.ravel(RIGHT["history"]), *np.ravel(list(points.values()))]
    printed = "\n".join(repr(check_monoplot_steps(w)) for w in (_loop(start=0.0), _history(WRONG_ROWS, N)))
    nb = json.loads((NOTEBOOK_DIR / "05_monoplotting_dem.ipynb").read_text(encoding="utf-8"))
    copy = student_copy(nb)
    text = "\n".join("".join(c["source"]) + json.dumps(c.get("outputs", [])) for c in copy["cells"])
    for v in values:
        assert f"{v:.3f}" not in text and f"{v:.3f}" not in printed, v
    assert "answers_mono_steps = {}" in text and "def lecture_loop" not in text


def test_the_notebook_solutions_pass_their_checks():
    nb = json.loads((NOTEBOOK_DIR / "05_monoplotting_dem.ipynb").read_text(encoding="utf-8"))
    cells = {c["metadata"].get("nbgrader", {}).get("grade_id"): c for c in nb["cells"]}
    for exercise, points in (("monoplot_steps", 5), ("monoplot", 7)):
        assert cells[f"{exercise}_solution"]["metadata"]["nbgrader"]["solution"] is True
        check = cells[f"{exercise}_check"]
        assert check["metadata"]["nbgrader"]["points"] == points
        out = "".join(o.get("text", "") for o in check.get("outputs", []) if o.get("output_type") == "stream")
        assert f"{points} of {points}" in out and "correct" in out, out
    solution = "".join(cells["monoplot_solution"]["source"])
    assert "monoplot_lecture" not in solution and "lecture_loop(" in solution
