"""Issue 14: three more mistakes of notebook 07's exercise (one orthophoto cell into photo 2), each made here.

The answers are computed from the definitions as tests/test_exercises.py's ``_ortho_cell_answers`` does
(the scene read as plain JSON, the rotation from tests/reference.py, the DEM lookup and the pixel
convention written there), not with photolib's collinearity or sensor.
"""

import numpy as np
import pytest
from reference import rotation_closed_form
from test_exercises import _lookup, _ortho_cell_answers, _rect_scene

from photolib.demfile import read_dem
from photolib.workbook.datasets import data_path
from photolib.workbook.exercises import (
    MONOPLOT_DEM,
    ORTHO_CELL_EXERCISE,
    check_exercise_ortho_cell,
    set_feedback_mode,
)


@pytest.fixture(scope="module")
def dem_grid():
    dem = read_dem(data_path(MONOPLOT_DEM))
    return dem.heights, dem.x_origin, dem.y_origin, dem.cell_size


def _answers(dem_grid, mistake=None):
    """The cell's answers with one of the mistakes of the collinearity step (and its pixel position from them)."""
    spec = ORTHO_CELL_EXERCISE
    (x0, y0, f), angles, C, (W, H), p = _rect_scene(spec["photo"])
    r, c = spec["cell"]
    X, Y = spec["x_origin"] + c * spec["cell_size"], spec["y_origin"] - r * spec["cell_size"]
    Z = float(_lookup(dem_grid, X, Y))
    u, v, w = rotation_closed_form(*np.radians(angles)) @ (np.array([X, Y, Z]) - C)
    if mistake == "f sign":  # x = x0 + f u / w
        x, y = x0 + f * u / w, y0 + f * v / w
    elif mistake == "pp sign":  # x + x0 = -f u / w: the principal point subtracted
        x, y = -x0 - f * u / w, -y0 - f * v / w
    elif mistake in ("metres", "metres, pixel size in m"):  # x0, y0, f taken in m: x, y come out in m
        x, y = x0 / 1000 - f / 1000 * u / w, y0 / 1000 - f / 1000 * v / w
    else:
        x, y = x0 - f * u / w, y0 - f * v / w
    # the pixel step from the student's own x, y; with x, y in m and the pixel size in m too it comes out right
    q = p / 1000 if mistake == "metres, pixel size in m" else p
    col, row = x / q + W / 2 - 0.5, H / 2 - y / q - 0.5
    return {"X": X, "Y": Y, "Z": Z, "x": x, "y": y, "row": row, "col": col}


MISTAKES = {
    "f sign": ("the sign of f is wrong", "x = x0 - f (m11 dX"),
    "pp sign": ("the principal point has the wrong sign", "x = x0 - f"),
    "metres": ("x, y are in metres", "keep x0, y0 and f in mm"),
    "metres, pixel size in m": ("x, y are in metres", "keep x0, y0 and f in mm"),
}


def test_the_right_answers_match_the_other_module(dem_grid):
    right, theirs = _answers(dem_grid), _ortho_cell_answers(dem_grid)
    assert all(abs(right[k] - theirs[k]) < 1e-9 for k in right)
    assert check_exercise_ortho_cell(right).all_correct


@pytest.mark.parametrize("mistake", MISTAKES)
def test_hint_names_the_formula(dem_grid, mistake):
    right = _answers(dem_grid)
    answers = _answers(dem_grid, mistake)
    report = check_exercise_ortho_cell(answers)
    for key in ("X", "Y", "Z"):
        assert report[key].status == "correct", report
    for key in ("x", "y"):
        q = report[key]
        assert abs(answers[key] - right[key]) > 0.005, (key, answers[key], right[key])
        assert q.status == "wrong" and all(w in q.message for w in MISTAKES[mistake]), (mistake, key, q.message)
        assert "off by" in q.message
    for key in ("row", "col"):  # from the wrong x, y: right when the pixel size was in m as well, else it follows
        q = report[key]
        if mistake == "metres, pixel size in m":
            assert q.status == "correct", q
        else:
            assert q.status == "wrong" and "follows from your x, y" in q.message, (mistake, key, q.message)


@pytest.mark.parametrize("mistake", ["f sign", "pp sign", "metres"])
def test_only_the_wrong_coordinate_gets_the_hint(dem_grid, mistake):
    """x from the mistake, y right (the pixel position left out): x has the hint, y is correct."""
    right, wrong = _answers(dem_grid), _answers(dem_grid, mistake)
    report = check_exercise_ortho_cell({**right, "x": wrong["x"], "row": None, "col": None})
    assert report["y"].status == "correct"
    assert MISTAKES[mistake][0] in report["x"].message
    assert report["row"].status == "missing"


def test_the_other_hints_of_the_step_are_unchanged(dem_grid):
    """No principal point at all still gets its own hint, not the sign's."""
    spec = ORTHO_CELL_EXERCISE
    (x0, y0, f), *_ = _rect_scene(spec["photo"])
    right = _answers(dem_grid)
    report = check_exercise_ortho_cell({"x": right["x"] - x0, "y": right["y"] - y0})
    for key in ("x", "y"):
        assert "principal point is missing" in report[key].message, report


@pytest.mark.parametrize("mistake", MISTAKES)
def test_graded_mode_says_no_distance(dem_grid, mistake):
    set_feedback_mode("graded")
    try:
        report = check_exercise_ortho_cell(_answers(dem_grid, mistake))
    finally:
        set_feedback_mode(None)
    text = repr(report)
    assert "off by" not in text and MISTAKES[mistake][0] in text
    assert all(np.isnan(q.distance) for q in report.points)


def test_the_answer_is_never_printed(dem_grid):
    right = _answers(dem_grid)
    for mistake in MISTAKES:
        text = repr(check_exercise_ortho_cell(_answers(dem_grid, mistake)))
        for k in ("x", "y", "row", "col"):
            assert f"{right[k]:.3f}" not in text and f"{right[k]:.2f}" not in text


def _keys(t, a=-0.5):
    """Keys' cubic convolution kernel (a = -1/2) at the distances t, written from its definition."""
    t = np.abs(t)
    return np.where(
        t <= 1,
        (a + 2) * t**3 - (a + 3) * t**2 + 1,
        np.where(t < 2, a * t**3 - 5 * a * t**2 + 8 * a * t - 4 * a, 0.0),
    )


def test_the_bicubic_dem_height_gets_its_hint(dem_grid):
    """Z read with Keys' bicubic kernel instead of the bilinear surface the orthophoto uses."""
    H, x0, y0, cell = dem_grid
    answers = _answers(dem_grid)
    c = (answers["X"] - x0) / cell
    r = (y0 - answers["Y"]) / cell
    c0, r0 = int(np.floor(c)), int(np.floor(r))
    cols, rows = np.arange(c0 - 1, c0 + 3), np.arange(r0 - 1, r0 + 3)
    Z = float(_keys(r - rows) @ H[np.ix_(rows, cols)] @ _keys(c - cols))
    # at the exercise's cell the two surfaces differ by 2 mm, inside the default 1 cm: the hint needs 0.5 mm here
    assert 0.001 < abs(Z - answers["Z"]) < 0.01
    assert check_exercise_ortho_cell({"X": answers["X"], "Y": answers["Y"], "Z": Z})["Z"].status == "correct"
    report = check_exercise_ortho_cell({"X": answers["X"], "Y": answers["Y"], "Z": Z}, tolerance_ground=0.0005)
    assert report["Z"].status == "wrong" and "bicubic height" in report["Z"].message, report
