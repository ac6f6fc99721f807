"""Notebook 06's exercises: one pixel of the vertical photo by hand (check_exercise_image_rectification) and the
corners on the mean-height plane (check_exercise_rectify_corners, its hints for f, x0 and metres).

The right answers are computed here from the definitions with numpy: the orientation read from data/scene.json
as plain JSON, the rotation from tests/reference.py, H = K M^T K^-1, the pixel convention, the bilinear and Keys
kernels written out. Only the rendered photo (the exercise's data) comes from photolib's scene renderer.
"""

import json

import numpy as np
import pytest
from reference import rotation_closed_form

from photolib.workbook.datasets import data_path
from photolib.workbook.exercises import (
    IMAGE_RECTIFICATION_EXERCISE,
    NOTEBOOK_DIR,
    RECTIFY_CORNERS_EXERCISE,
    check_exercise_image_rectification,
    check_exercise_rectify_corners,
    set_feedback_mode,
    student_copy,
)
from photolib.workbook.scene import load_scene

SPEC = IMAGE_RECTIFICATION_EXERCISE
KEYS = ("H", "xy", "rc", "neighbours", "weights", "bicubic", "value")


def _scene_photo(pid):
    """(x0, y0, f) mm, angles deg, centre m, (W, H) px and pixel size mm of a photo of data/scene.json."""
    doc = json.loads(data_path("scene.json").read_text(encoding="utf-8"))
    ph = doc["photos"][pid]
    cam = doc["cameras"][ph["camera"]]
    return (
        (cam["x0"], cam["y0"], cam["f"]),
        np.array([ph[k] for k in ("omega", "phi", "kappa")], float),
        np.array([ph[k] for k in ("X0", "Y0", "Z0")], float),
        (cam["sensor"]["width_px"], cam["sensor"]["height_px"]),
        cam["sensor"]["pixel_size"],
    )


@pytest.fixture(scope="module")
def image():
    """Photo 2 of the scene as the notebook renders it (uint8, 400 x 400)."""
    return load_scene(SPEC["photo"], cache=False).image


def _keys(s, a=-0.5):
    s = abs(s)
    if s <= 1:
        return (a + 2) * s**3 - (a + 3) * s**2 + 1
    return a * s**3 - 5 * a * s**2 + 8 * a * s - 4 * a if s < 2 else 0.0


def _bilinear(img, r, c):
    r0, c0 = int(np.floor(r)), int(np.floor(c))
    a, b = r - r0, c - c0
    return float(np.outer([1 - a, a], [1 - b, b]).ravel() @ img[r0 : r0 + 2, c0 : c0 + 2].astype(float).ravel())


def _pixel_answers(img, mistake=None):
    """The exercise solved from the definitions, optionally with one typical mistake (carried downstream)."""
    (x0, y0, f), angles, _, (W, Hpx), p = _scene_photo(SPEC["photo"])
    M = rotation_closed_form(*(angles if mistake == "radians" else np.radians(angles)))
    K_inv = np.array([[1, 0, -x0], [0, 1, -y0], [0, 0, -f]], float)
    H = np.linalg.inv(K_inv) @ (M if mistake == "transpose" else M.T) @ K_inv
    rv, cv = SPEC["pixel"][::-1] if mistake == "swapped v" else SPEC["pixel"]
    pv = SPEC["pixel_size"]
    half = pv / 2 if mistake == "half pixel v" else 0.0
    v = np.array([SPEC["x_origin"] + cv * pv + half, SPEC["y_origin"] - rv * pv - half, 1.0])
    w = H @ v if mistake == "forward" else np.linalg.inv(H) @ v
    x, y = w[:2] if mistake == "divide" else w[:2] / w[2]
    half_px = 0.0 if mistake == "half pixel" else 0.5
    col = x / p + W / 2 - half_px
    row = (Hpx / 2 + y / p if mistake == "y up" else Hpx / 2 - y / p) - half_px
    if mistake == "swapped rc":
        row, col = col, row
    r0, c0 = (int(np.floor(row + 0.5)), int(np.floor(col + 0.5))) if mistake == "rounded" else (int(row), int(col))
    a, b = row - int(row), col - int(col)
    g = img[c0 : c0 + 2, r0 : r0 + 2] if mistake == "xy index" else img[r0 : r0 + 2, c0 : c0 + 2]
    g = g.astype(float) if g.shape == (2, 2) else np.full((2, 2), np.nan)  # outside the photo
    wr, wc = ([a, 1 - a], [b, 1 - b]) if mistake == "flipped" else ([1 - a, a], [1 - b, b])
    weights = np.outer(wr, wc)
    if mistake == "nearest":
        weights = np.zeros((2, 2))
        weights[round(a), round(b)] = 1.0
    elif mistake == "swapped weights":
        weights = weights.T
    t = {"bicubic rows": a, "bicubic flipped": 1 - b}.get(mistake, b)
    ka = -0.75 if mistake == "keys a" else -0.5
    bicubic = [_keys(d, ka) for d in (1 + t, t, 1 - t, 2 - t)]
    value = float((weights * g).sum())
    if mistake == "bicubic value":
        r_, c_ = int(row), int(col)
        kr = [_keys(d) for d in (1 + a, a, 1 - a, 2 - a)]
        value = float(np.array(kr) @ img[r_ - 1 : r_ + 3, c_ - 1 : c_ + 3].astype(float) @ np.array(bicubic))
    if not np.isfinite(value):
        g = value = None
    return {
        "H": H,
        "xy": [x, y],
        "rc": [row, col],
        "neighbours": g,
        "weights": weights,
        "bicubic": bicubic,
        "value": value,
    }


def test_right_answers_all_correct(image):
    answers = _pixel_answers(image)
    report = check_exercise_image_rectification(answers)
    assert report.all_correct, report
    assert [p.point for p in report.points] == list(KEYS)
    assert report.score(7) == 7
    # any shape and any scale of H; lists instead of arrays; the rounded value
    answers = dict(answers, H=(3.7 * answers["H"]).ravel().tolist(), rc=np.array(answers["rc"])[None, :])
    answers["value"] = round(answers["value"])
    assert check_exercise_image_rectification(answers).all_correct


def test_the_reference_is_photolibs_vertical_photo(image):
    """The exercise's grid is rectify_image_space's, and the value is what that function puts into the pixel."""
    from photolib import load_project, rectify_image_space

    project = load_project(data_path("scene.json"))
    vertical = rectify_image_space(project.photos["2"], project.sensor("2"), image)
    A = vertical.photo_from_pixel
    assert (A[0, 0], A[1, 1], A[0, 2], A[1, 2]) == (0.5, -0.5, SPEC["x_origin"], SPEC["y_origin"])
    row, col = SPEC["pixel"]
    assert vertical.valid[row, col]
    assert int(vertical.image[row, col]) == round(_pixel_answers(image)["value"])


def test_not_attempted_and_invalid(image):
    for empty in ({}, None, {"h": 1}):
        report = check_exercise_image_rectification(empty)
        assert not report.attempted and "not attempted" in repr(report)
    assert "'h' is not an answer" in repr(check_exercise_image_rectification({"h": 1}))
    bad = {
        "H": np.zeros((3, 3)),
        "xy": [1, 2, 3],
        "rc": "a",
        "neighbours": [1],
        "weights": [np.nan] * 4,
        "bicubic": None,
        "value": [1, 2],
    }
    report = check_exercise_image_rectification(bad)
    assert [p.status for p in report.points] == ["invalid"] * 5 + ["missing", "invalid"], report
    assert all(p.status == "invalid" for p in check_exercise_image_rectification([1, 2]).points)


def _entry(image, mistake, key):
    """The check's entry for ``key`` when only that answer (with the mistake) is given."""
    answer = _pixel_answers(image, mistake)[key]
    return check_exercise_image_rectification({key: answer})[key]


@pytest.mark.parametrize(
    "mistake, key, words",
    [
        ("radians", "H", "angles are in degrees"),
        ("transpose", "H", "M and R = M^T are mixed up"),
        ("radians", "xy", "angles are in degrees"),
        ("forward", "xy", "forward mapping"),
        ("transpose", "xy", "forward mapping"),
        ("divide", "xy", "not divided by its third component"),
        ("half pixel v", "xy", "half a pixel off in the rectified image"),
        ("swapped v", "xy", "row and column of the rectified pixel are swapped"),
        ("half pixel", "rc", "half a pixel off"),
        ("y up", "rc", "rows count downwards"),
        ("swapped rc", "rc", "row and column are swapped"),
        ("xy index", "neighbours", "indexed [x, y]"),
        ("rounded", "neighbours", "floor(row)"),
        ("flipped", "weights", "1 - d where d belongs"),
        ("nearest", "weights", "nearest neighbour"),
        ("swapped weights", "weights", "row and column are swapped"),
        ("bicubic flipped", "bicubic", "1 - d where d belongs"),
        ("bicubic rows", "bicubic", "along the rows"),
        ("keys a", "bicubic", "a = -1/2"),
        ("flipped", "value", "1 - d where d belongs"),
        ("xy index", "value", "indexed [x, y]"),
        ("bicubic value", "value", "bicubic value"),
    ],
)
def test_hint_for_each_mistake(image, mistake, key, words):
    right = np.ravel(_pixel_answers(image)[key]).astype(float)
    wrong = np.ravel(_pixel_answers(image, mistake)[key]).astype(float)
    assert np.max(np.abs(wrong - right)) > 0.01, (mistake, key)
    entry = _entry(image, mistake, key)
    assert entry.status == "wrong" and words in entry.message, (mistake, entry)


def test_nearest_neighbour_value(image):
    row, col = _pixel_answers(image)["rc"]
    nearest = float(image[round(row), round(col)])
    entry = check_exercise_image_rectification({"value": nearest})["value"]
    assert entry.status == "wrong" and "nearest neighbour" in entry.message, entry


@pytest.mark.parametrize(
    "mistake, first, follows",
    [
        (
            "transpose",
            "H",
            {
                "xy": "your H",
                "rc": "your x, y",
                "neighbours": "your row, col",
                "weights": "your row, col",
                "bicubic": "your row, col",
                "value": "your neighbours and weights:",
            },
        ),
        ("radians", "H", {"xy": "your H", "rc": "your x, y", "weights": "your row, col", "bicubic": "your row, col"}),
        ("half pixel", "rc", {"neighbours": "your row, col", "weights": "your row, col", "value": "your neighbours"}),
        ("xy index", "neighbours", {"value": "your neighbours: fix that answer first"}),
        ("flipped", "weights", {"value": "your weights:"}),
    ],
)
def test_downstream_answers_follow_from_a_wrong_one(image, mistake, first, follows):
    answers = _pixel_answers(image, mistake)
    report = check_exercise_image_rectification(answers)
    assert report[first].status == "wrong" and "follows" not in report[first].message, report
    for key, words in follows.items():
        entry = report[key]
        assert entry.status == "wrong" and f"follows from {words}" in entry.message, (key, entry)
    # without the wrong upstream answer the same downstream answer gets the mistake's own hint or advice
    alone = check_exercise_image_rectification({k: v for k, v in answers.items() if k != first})
    assert all("follows from your " + first not in p.message for p in alone.points)


def test_value_follows_from_the_students_row_col(image):
    answers = _pixel_answers(image)
    row, col = answers["rc"]
    report = check_exercise_image_rectification(
        {"rc": [row + 0.3, col - 0.2], "value": _bilinear(image, row + 0.3, col - 0.2)}
    )
    assert report["rc"].status == "wrong"
    assert "follows from your row, col" in report["value"].message, report


def test_graded_mode_never_says_how_far(image):
    answers = {k: np.asarray(v, float) * 1.1 + 0.3 for k, v in _pixel_answers(image).items()}
    assert "off by" in repr(check_exercise_image_rectification(answers))
    set_feedback_mode("graded")
    try:
        reports = [
            check_exercise_image_rectification(answers),
            check_exercise_image_rectification(_pixel_answers(image, "radians")),
            check_exercise_rectify_corners({"corners": _corners("plus f"), "gsd": 1.0}),
        ]
    finally:
        set_feedback_mode(None)
    for report in reports:
        assert all(p.status in ("wrong", "missing") and np.isnan(p.distance) for p in report.points), report
        assert "off by" not in repr(report) and "--  " not in repr(report), report
    assert "angles are in degrees" in reports[1]["H"].message


def test_answer_is_never_printed(image):
    right = _pixel_answers(image)
    for mistake in ("radians", "half pixel", "flipped", "xy index"):
        text = repr(check_exercise_image_rectification(_pixel_answers(image, mistake)))
        for v in np.concatenate([np.ravel(right[k]) for k in ("xy", "rc")]):
            assert f"{v:.3f}" not in text and f"{v:.2f}" not in text, (mistake, v, text)
        assert f"{right['value']:.1f}" not in text


# --------------------------------------------------------------------------- the corners exercise: new hints


def _mean_height():
    """The mean of the DEM's heights, read from the ASCII grid with numpy."""
    lines = data_path("terrain_dem.asc").read_text().splitlines()
    header = {k.lower(): float(v) for k, v in (line.split() for line in lines[:6])}
    z = np.array([float(t) for line in lines[6:] for t in line.split()])
    return float(z[z != header["nodata_value"]].mean())


def _corners(mistake=None):
    """The image's corners (UL, UR, LR, LL) on the mean-height plane, optionally with a mistake."""
    (x0, y0, f), angles, C, (W, Hpx), p = _scene_photo(RECTIFY_CORNERS_EXERCISE["photo"])
    xy = np.array([[-W, Hpx], [W, Hpx], [W, -Hpx], [-W, -Hpx]]) * p / 2
    if mistake == "metres":
        xy = xy / 1000.0
    if mistake == "pp sign":
        x0, y0 = -x0, -y0
    R = rotation_closed_form(*np.radians(angles)).T
    v = np.column_stack([xy[:, 0] - x0, xy[:, 1] - y0, np.full(4, f if mistake == "plus f" else -f)]) @ R.T
    Z = _mean_height()
    return np.column_stack([C[0] + (Z - C[2]) * v[:, 0] / v[:, 2], C[1] + (Z - C[2]) * v[:, 1] / v[:, 2]])


def test_corners_right_answer_independently():
    report = check_exercise_rectify_corners({"corners": _corners()})
    assert all(p.status == "correct" for p in report.points[:4]), report


@pytest.mark.parametrize(
    "mistake, words",
    [
        ("plus f", "the sign of f is wrong"),
        ("pp sign", "the principal point has the wrong sign"),
        ("metres", "went in as metres"),
    ],
)
def test_corners_new_hints(mistake, words):
    corners = _corners(mistake)
    assert np.all(np.hypot(*(corners - _corners()).T) > 0.05), corners
    report = check_exercise_rectify_corners({"corners": corners})
    for q in report.points[:4]:
        assert q.status == "wrong" and words in q.message, (mistake, q.message)


# --------------------------------------------------------------------------- the student copy


def test_student_copy_holds_no_reference_value(image):
    nb = json.loads((NOTEBOOK_DIR / "06_analytical_rectification.ipynb").read_text(encoding="utf-8"))
    copy = student_copy(nb)
    text = json.dumps(copy)
    ids = [c["metadata"].get("nbgrader", {}).get("grade_id") for c in copy["cells"]]
    assert {"image_rectification_solution", "image_rectification_check", "rectify_corners_solution"} <= set(ids)
    right = _pixel_answers(image)
    numbers = np.concatenate([np.ravel(right[k]) for k in ("xy", "rc", "weights", "bicubic")])
    for v in numbers:
        assert f"{v:.4f}" not in text, v
    assert f"{right['value']:.2f}" not in text
    for v in np.ravel(right["H"] / right["H"][2, 2])[:8]:
        assert f"{v:.6f}" not in text, v
    for v in _corners().ravel():
        assert f"{v:.2f}" not in text, v
    assert "answers_resampling = {}" in text and "rectification_homography(photo2" not in text
