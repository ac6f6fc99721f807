"""The second exercise of notebook 06: one pixel of the equivalent vertical photo, traced back and resampled by hand.

The lecture's image-space rectification (section 5, way 1) for one pixel of the rectified image of
photo 2 of ``data/scene.json``: the homography H = K R K^-1 (R = M^T), the photo coordinates of the
pixel in the tilted photo by the inverse mapping (x, y, 1) ~ H^-1 (x_v, y_v, 1), its pixel position,
and its grey value by a kernel written by hand: the bilinear 2 x 2 neighbours, their weights and the
value, and Keys' bicubic weights (a = -1/2) along the columns.

Each answer is graded on its own, in that order, against photolib's
(:func:`~photolib.rectify.rectification_homography`, :meth:`~photolib.sensor.Sensor.photo_to_pixel`,
:func:`~photolib.kernels.keys_weights`, :func:`~photolib.kernels.resample` on the rendered photo,
:func:`~photolib.workbook.scene.load_scene`): a wrong answer that follows correctly from the
student's own wrong earlier answers says so; otherwise the typical mistakes of that step are
recomputed and recognised.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

import numpy as np

from photolib import Photo, Sensor, load_project, rectification_homography, resample
from photolib.kernels import keys_weights

from ..datasets import data_path
from ..scene import load_scene
from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
    as_vector,
    fixed_tolerance,
    item_feedback,
    missing,
    unknown_keys,
)
from .mistakes import RADIANS_HINT, as_radians_mistake, transposed_mistake
from .variants import IMAGE_RECTIFICATION_LECTURE, image_rectification_exercise, scene_exercise_photo

__all__ = ["IMAGE_RECTIFICATION_EXERCISE", "IMAGE_RECTIFICATION_TOLERANCE", "check_exercise_image_rectification"]

#: Exercise of notebook 06: the pixel [row, col] of the equivalent vertical photo of photo 2, on the grid that
#: :func:`~photolib.rectify.rectify_image_space` makes (pixels of 0.5 mm, centre of [0, 0] at (x_origin, y_origin) mm).
IMAGE_RECTIFICATION_EXERCISE = IMAGE_RECTIFICATION_LECTURE

#: Largest errors counted as correct: H (each element of H / H33), xy (mm, distance), rc (px, distance),
#: neighbours (grey values, exact), weights and bicubic (each weight), value (grey values).
IMAGE_RECTIFICATION_TOLERANCE = {
    "H": 1e-7,
    "xy": 1e-3,
    "rc": 5e-3,
    "neighbours": 0.0,
    "weights": 5e-3,
    "bicubic": 5e-3,
    "value": 0.5,
}

_KEYS = ("H", "xy", "rc", "neighbours", "weights", "bicubic", "value")
_SIZE = {"H": 9, "xy": 2, "rc": 2, "neighbours": 4, "weights": 4, "bicubic": 4, "value": 1}
_UNIT = {
    "H": "(normalised)",
    "xy": "mm",
    "rc": "px",
    "neighbours": "DN",
    "weights": "(weight)",
    "bicubic": "(weight)",
    "value": "DN",
}
_LABELS = {
    "H": "H = K R K^-1 (3 x 3)",
    "xy": "x, y in the photo (mm)",
    "rc": "row, col in the photo (px)",
    "neighbours": "the 2 x 2 neighbours",
    "weights": "the bilinear weights",
    "bicubic": "Keys' weights along the columns",
    "value": "the bilinear value",
}
_INVALID = {
    "H": "H must be 9 finite numbers (3 x 3, row by row) with H33 != 0",
    "xy": "xy must be two finite numbers (x, y), mm",
    "rc": "rc must be two finite numbers (row, col), px",
    "neighbours": "neighbours must be the 4 grey values image[r0:r0 + 2, c0:c0 + 2]",
    "weights": "weights must be 4 finite numbers, in the order of image[r0:r0 + 2, c0:c0 + 2]",
    "bicubic": "bicubic must be 4 finite numbers, the weights of the columns c0 - 1, c0, c0 + 1, c0 + 2",
    "value": "value must be one finite number (a grey value)",
}
_NAMES = {"H": "H", "xy": "x, y", "rc": "row, col", "neighbours": "neighbours", "weights": "weights"}
_CORRECT = {
    "H": "correct (each element of H / H33 within {:g})",
    "xy": "correct (within {:g} mm)",
    "rc": "correct (within {:g} px)",
    "neighbours": "correct",
    "weights": "correct (each weight within {:g})",
    "bicubic": "correct (each weight within {:g})",
    "value": "correct (within {:g} grey values)",
}
_FALLBACK = {
    "H": "H = K R K^-1 with K^-1 = [[1, 0, -x0], [0, 1, -y0], [0, 0, -f]] and R = M^T",
    "xy": "(x, y, 1) ~ H^-1 (x_v, y_v, 1): solve, then divide by the third component",
    "rc": "col = x / p + W/2 - 1/2, row = H/2 - y / p - 1/2 (photolib.sensor's convention)",
    "neighbours": "image[r0:r0 + 2, c0:c0 + 2] with r0 = floor(row), c0 = floor(col)",
    "weights": "with a = row - r0, b = col - c0: (1 - a)(1 - b), (1 - a) b, a (1 - b), a b",
    "bicubic": "Keys' kernel (a = -1/2) at the distances 1 + b, b, 1 - b, 2 - b of the columns c0 - 1 .. c0 + 2",
    "value": "the sum of the four weights times the four neighbours",
}
_HINTS = {
    "radians": RADIANS_HINT,
    "transpose": "that is H^-1 = K M K^-1: M and R = M^T are mixed up -- R = M^T turns the image vector into "
    "the ground frame, and H = K R K^-1 maps the tilted photo onto the vertical one",
    "forward": "that is H (x_v, y_v, 1), the forward mapping: the rectified pixel asks where it comes from, "
    "(x, y, 1) ~ H^-1 (x_v, y_v, 1) (inverse mapping); or H was built with M in place of M^T",
    "divide": "the homogeneous result is not divided by its third component: x = w1 / w3, y = w2 / w3",
    "half pixel v": "that is half a pixel off in the rectified image: (x_origin, y_origin) is already the centre "
    "of its pixel [0, 0], so pixel [row, col] is at x_v = x_origin + col p, y_v = y_origin - row p",
    "swapped v": "row and column of the rectified pixel are swapped: x_v goes with its column, y_v with its row",
    "half pixel": "that is half a pixel off: pixel centres are at whole numbers, col = x / p + W/2 - 1/2, "
    "row = H/2 - y / p - 1/2 (photolib.sensor)",
    "y up": "rows count downwards while y counts upwards: row = H/2 - y / p - 1/2, not H/2 + y / p - 1/2",
    "swapped rc": "row and column are swapped: the column follows x, the row follows -y; give (row, col)",
    "xy index": "that is the image indexed [x, y], i.e. [col, row]: a numpy image is indexed image[row, col]",
    "rounded": "the 2 x 2 block starts at r0 = floor(row), c0 = floor(col), not at the rounded position",
    "flipped": "the weights are flipped (1 - d where d belongs): with a = row - r0 the row r0 gets 1 - a and "
    "the row r0 + 1 gets a (the nearer pixel gets the larger weight); the same along the columns",
    "nearest": "that is nearest neighbour (all the weight on the nearest pixel): bilinear interpolation "
    "weighs all four, (1 - a)(1 - b), (1 - a) b, a (1 - b), a b",
    "swapped weights": "row and column are swapped: a = row - r0 belongs to the rows (the first index), "
    "b = col - c0 to the columns",
    "bicubic rows": "those are the weights along the rows (t = row - r0): along the columns t = col - c0",
    "keys a": "that is Keys' kernel with another a (-0.75 or -1): the lecture's bicubic kernel has a = -1/2",
    "bicubic value": "that is the bicubic value: the answer asks for the bilinear one",
    "follows": "it follows from your {what}: fix {that} first",
}


# --------------------------------------------------------------------------- the steps, as formulas


def _photo_point(H: np.ndarray, v: np.ndarray) -> np.ndarray | None:
    """(x, y) with (x, y, 1) ~ H^-1 v (inverse mapping), or None when H is singular."""
    try:
        w = np.linalg.solve(H, v)
    except np.linalg.LinAlgError:
        return None
    with np.errstate(all="ignore"):
        return w[:2] / w[2]


def _fractions(rc: np.ndarray) -> tuple[int, int, float, float]:
    """r0 = floor(row), c0 = floor(col) and the fractions a = row - r0, b = col - c0."""
    r0, c0 = (int(np.floor(v)) for v in rc)
    return r0, c0, float(rc[0] - r0), float(rc[1] - c0)


def _bilinear_weights(rc: np.ndarray) -> np.ndarray:
    """The weights (4,) of image[r0:r0 + 2, c0:c0 + 2] (row by row) at the position rc = (row, col)."""
    _, _, a, b = _fractions(rc)
    return np.outer([1.0 - a, a], [1.0 - b, b]).ravel()


def _keys_kernel(s: float, a: float) -> float:
    """Keys' cubic convolution kernel w(s) with the parameter a (the lecture's a = -1/2)."""
    s = abs(s)
    if s <= 1.0:
        return (a + 2.0) * s**3 - (a + 3.0) * s**2 + 1.0
    return a * s**3 - 5.0 * a * s**2 + 8.0 * a * s - 4.0 * a if s < 2.0 else 0.0


def _keys_with(t: float, a: float) -> np.ndarray:
    """The Keys weights of the samples at offsets -1, 0, 1, 2 for the fraction t, with the parameter a.

    >>> bool(np.allclose(_keys_with(0.3, -0.5), keys_weights(0.3)))
    True
    """
    return np.array([_keys_kernel(d, a) for d in (1.0 + t, t, 1.0 - t, 2.0 - t)])


def _block(image: np.ndarray, r0: int, c0: int) -> np.ndarray | None:
    """image[r0:r0 + 2, c0:c0 + 2] row by row (4,), or None when the block is not inside the image."""
    if 0 <= r0 <= image.shape[0] - 2 and 0 <= c0 <= image.shape[1] - 2:
        return image[r0 : r0 + 2, c0 : c0 + 2].astype(float).ravel()
    return None


def _sample(image: np.ndarray, rc: np.ndarray, method: str = "bilinear") -> float | None:
    """The grey value at rc = (row, col) by photolib's kernel (float, not rounded), None outside the image."""
    value, ok = resample(image, np.array([rc[0]]), np.array([rc[1]]), method)
    return float(value[0]) if ok[0] else None


@functools.lru_cache(maxsize=2)
def _rendered_image(project_name: str, photo_id: str) -> np.ndarray:
    """The scene's photo as the notebook renders it, as float (read-only; rendered once per process)."""
    scene = load_scene(photo_id, project=load_project(data_path(project_name)), cache=False)
    image = scene.image.astype(float)
    image.setflags(write=False)
    return image


# --------------------------------------------------------------------------- grading


class _PixelGrader:
    """The answers against the references, graded key by key (the correct, missing and invalid ones first)."""

    def __init__(self, answers: Mapping, ref: Mapping[str, np.ndarray], tol: Mapping[str, float]) -> None:
        self.ref, self.tol = ref, tol
        self.given: dict[str, np.ndarray] = {}
        self.out: dict[str, PointFeedback] = {}
        for k in _KEYS:
            self._parse(k, answers.get(k))

    def _parse(self, k: str, value: object) -> None:
        if value is None:
            self.out[k] = missing(k)
            return
        a = as_vector(value, _SIZE[k])
        if a is not None and k == "H":
            a = a / a[8] if a[8] != 0 else None
        if a is None:
            self.out[k] = item_feedback(k, "invalid", np.nan, _INVALID[k])
            return
        self.given[k] = a
        d = self.distance(k, a, self.ref[k])
        if d <= self.tol[k]:
            self.out[k] = item_feedback(k, "correct", d, _CORRECT[k].format(self.tol[k]))

    @staticmethod
    def distance(k: str, a: np.ndarray, b: np.ndarray) -> float:
        """How far a is from b: the distance of two points (xy, rc), else the largest difference."""
        return float(np.hypot(*(a - b)) if k in ("xy", "rc") else np.max(np.abs(a - b)))

    def open(self, k: str) -> bool:
        """Whether k is answered with numbers that are not correct (still to be graded)."""
        return k in self.given and k not in self.out

    def close(self, k: str, w: object) -> bool:
        """Whether answer k equals the variant w within its tolerance."""
        if w is None:
            return False
        w = np.asarray(w, dtype=float).ravel()
        if k == "H":
            w = w / w[8]
        return bool(np.all(np.isfinite(w))) and self.distance(k, self.given[k], w) <= self.tol[k]

    def wrong(self, *keys: str) -> bool:
        """Whether any of ``keys`` was graded wrong."""
        return any(k in self.out and self.out[k].status == "wrong" for k in keys)

    def own(self, k: str) -> np.ndarray:
        """The student's value of k where given, the reference's otherwise."""
        return self.given.get(k, self.ref[k])

    def grade(self, k: str, variants: list) -> None:
        """Grade the open answer k wrong, with the hint of the first (hint key, value) variant it matches."""
        hint = next((h for h, w in variants if self.close(k, w)), None)
        d = self.distance(k, self.given[k], self.ref[k])
        msg = f"off by {'up to ' if _SIZE[k] > 2 else ''}{d:.4g} {_UNIT[k]} -- "
        msg += f"hint: {hint}" if hint else _FALLBACK[k]
        self.out[k] = item_feedback(k, "wrong", d, msg)

    def follows(self, upstream: tuple[str, ...], value: object) -> list:
        """The variant "it follows from your (wrong upstream answers)" when one of ``upstream`` is wrong (else none)."""
        wrong = [_NAMES[k] for k in upstream if self.wrong(k)]
        if not wrong:
            return []
        that = "that answer" if len(wrong) == 1 else "those answers"
        return [(_HINTS["follows"].format(what=" and ".join(wrong), that=that), value)]


def _grade_homography(g: _PixelGrader, photo: Photo) -> None:
    """H: the mistakes degrees as radians and M in place of M^T (which is H^-1)."""
    if g.open("H"):
        variants = [
            ("radians", rectification_homography(as_radians_mistake(photo))),
            ("transpose", rectification_homography(transposed_mistake(photo))),
        ]
        g.grade("H", [(_HINTS[h], w) for h, w in variants])


def _grade_photo_point(g: _PixelGrader, photo: Photo, spec: Mapping) -> None:
    """x, y: the inverse mapping of the rectified pixel's centre (x_v, y_v)."""
    if not g.open("xy"):
        return
    H = g.ref["H"].reshape(3, 3)
    (row, col), p = spec["pixel"], spec["pixel_size"]
    v = np.array([spec["x_origin"] + col * p, spec["y_origin"] - row * p, 1.0])
    c = photo.camera
    K_inv = np.array([[1.0, 0.0, -c.x0], [0.0, 1.0, -c.y0], [0.0, 0.0, -c.f]])
    unscaled = np.linalg.inv(K_inv) @ photo.R @ K_inv
    variants = g.follows(("H",), _photo_point(g.own("H").reshape(3, 3), v)) + [
        (_HINTS["radians"], _photo_point(rectification_homography(as_radians_mistake(photo)), v)),
        (_HINTS["forward"], (H @ v)[:2] / (H @ v)[2]),
        (_HINTS["divide"], np.linalg.solve(H, v)[:2]),
        (_HINTS["divide"], np.linalg.solve(unscaled, v)[:2]),
        (_HINTS["half pixel v"], _photo_point(H, v + [p / 2, -p / 2, 0.0])),
        (_HINTS["half pixel v"], _photo_point(H, v - [p / 2, -p / 2, 0.0])),
        (_HINTS["swapped v"], _photo_point(H, [spec["x_origin"] + row * p, spec["y_origin"] - col * p, 1.0])),
    ]
    g.grade("xy", variants)


def _grade_pixel(g: _PixelGrader, sensor: Sensor) -> None:
    """row, col: the sensor's convention; the mistakes half a pixel, rows counted upwards, row and col swapped."""
    if not g.open("rc"):
        return
    (row, col), y = g.ref["rc"], g.ref["xy"][1]
    variants = g.follows(("xy",), sensor.photo_to_pixel(*g.own("xy"))) + [
        (_HINTS["half pixel"], (row + 0.5, col + 0.5)),
        (_HINTS["half pixel"], (row - 0.5, col - 0.5)),
        (_HINTS["y up"], (sensor.height_px / 2 + y / sensor.pixel_size - 0.5, col)),
        (_HINTS["swapped rc"], (col, row)),
    ]
    g.grade("rc", variants)


def _grade_neighbours(g: _PixelGrader, image: np.ndarray | None) -> None:
    """The 2 x 2 grey values: the mistakes image[x, y] and the block at the rounded position."""
    if not g.open("neighbours"):
        return
    r0, c0, _, _ = _fractions(g.ref["rc"])
    own_r0, own_c0, _, _ = _fractions(g.own("rc"))
    xy_block = _block(image, c0, r0)  # image[c0:c0 + 2, r0:r0 + 2]
    rr, rc_ = (int(np.floor(v + 0.5)) for v in g.ref["rc"])
    variants = g.follows(("rc",), _block(image, own_r0, own_c0)) + [
        (_HINTS["xy index"], xy_block),
        (_HINTS["xy index"], None if xy_block is None else xy_block.reshape(2, 2).T),
        (_HINTS["rounded"], _block(image, rr, rc_)),
    ]
    g.grade("neighbours", variants)


def _grade_weights(g: _PixelGrader) -> None:
    """The bilinear weights: flipped (1 - d for d), nearest neighbour, row and column swapped."""
    if not g.open("weights"):
        return
    W = g.ref["weights"].reshape(2, 2)
    nearest = np.zeros((2, 2))
    _, _, a, b = _fractions(g.ref["rc"])
    nearest[int(a >= 0.5), int(b >= 0.5)] = 1.0
    variants = g.follows(("rc",), _bilinear_weights(g.own("rc"))) + [
        (_HINTS["flipped"], W[::-1, ::-1]),
        (_HINTS["flipped"], W[::-1, :]),
        (_HINTS["flipped"], W[:, ::-1]),
        (_HINTS["nearest"], nearest),
        (_HINTS["swapped weights"], W.T),
    ]
    g.grade("weights", variants)


def _grade_bicubic(g: _PixelGrader) -> None:
    """Keys' weights along the columns: flipped, the rows' fraction, another parameter a."""
    if not g.open("bicubic"):
        return
    _, _, a, b = _fractions(g.ref["rc"])
    variants = g.follows(("rc",), keys_weights(_fractions(g.own("rc"))[3])) + [
        (_HINTS["flipped"], keys_weights(1.0 - b)),
        (_HINTS["bicubic rows"], keys_weights(a)),
        (_HINTS["keys a"], _keys_with(b, -0.75)),
        (_HINTS["keys a"], _keys_with(b, -1.0)),
    ]
    g.grade("bicubic", variants)


def _grade_value(g: _PixelGrader, image: np.ndarray | None) -> None:
    """The bilinear value: nearest, image[x, y], flipped weights, bicubic; or following from earlier answers."""
    if not g.open("value"):
        return
    rc, W = g.ref["rc"], g.ref["weights"].reshape(2, 2)
    r0, c0, _, _ = _fractions(rc)
    block = g.ref["neighbours"].reshape(2, 2)
    xy_block = _block(image, c0, r0)  # image[c0:c0 + 2, r0:r0 + 2]
    variants = (
        g.follows(("neighbours", "weights"), g.own("neighbours") @ g.own("weights"))
        + g.follows(("rc",), _sample(image, g.own("rc")))
        + [
            (_HINTS["nearest"], _sample(image, rc, "nearest")),
            (_HINTS["xy index"], None if xy_block is None else float(W.ravel() @ xy_block)),
            (_HINTS["xy index"], _sample(image, rc[::-1])),
            (_HINTS["flipped"], float((W[::-1, ::-1] * block).sum())),
            (_HINTS["flipped"], float((W[::-1, :] * block).sum())),
            (_HINTS["flipped"], float((W[:, ::-1] * block).sum())),
            (_HINTS["bicubic value"], _sample(image, rc, "bicubic")),
        ]
    )
    g.grade("value", variants)


def _references(photo: Photo, sensor: Sensor, spec: Mapping, image: np.ndarray | None) -> dict[str, np.ndarray]:
    """The exercise's answers by photolib (the grey values only when the image is given)."""
    (row, col), p = spec["pixel"], spec["pixel_size"]
    H = rectification_homography(photo)
    xy = _photo_point(H, np.array([spec["x_origin"] + col * p, spec["y_origin"] - row * p, 1.0]))
    rc = np.array(sensor.photo_to_pixel(xy[0], xy[1]), dtype=float)
    r0, c0, _, b = _fractions(rc)
    ref = {"H": H.ravel(), "xy": xy, "rc": rc, "weights": _bilinear_weights(rc), "bicubic": np.array(keys_weights(b))}
    if image is not None:
        ref["neighbours"] = _block(image, r0, c0)
        ref["value"] = np.array([_sample(image, rc)])
    return ref


@fixed_tolerance
def check_exercise_image_rectification(
    answers: dict | None, *, tolerance: Mapping[str, float] | None = None
) -> ItemizedReport:
    """Self-check of notebook 06's second exercise: one pixel of the vertical photo, traced back and resampled.

    The task (:data:`IMAGE_RECTIFICATION_EXERCISE`): the equivalent vertical photo of photo "2" of
    ``data/scene.json`` on the grid of :func:`~photolib.rectify.rectify_image_space` (0.5 mm pixels,
    centre of pixel [0, 0] at (-120.75, 120.25) mm); for its pixel (row 103, col 320) give the
    homography H = K R K^-1 (3 x 3, any scale), the photo coordinates x, y (mm) of the pixel's centre
    in the tilted photo, (x, y, 1) ~ H^-1 (x_v, y_v, 1), its position row, col (px) in the photo
    (pixel centres at whole numbers, :mod:`photolib.sensor`), and from the rendered photo
    (:func:`~photolib.workbook.scene.load_scene`) the 2 x 2 neighbours image[r0:r0 + 2, c0:c0 + 2],
    their bilinear weights, Keys' bicubic weights (a = -1/2) of the columns c0 - 1 .. c0 + 2 and the
    bilinear value.

    A wrong answer that follows correctly from the student's own (wrong) earlier answers says so;
    otherwise the typical mistakes get a hint: degrees as radians, M in place of M^T (= H^-1), the
    forward instead of the inverse mapping, no division by the third component, half a pixel (in
    the rectified grid or the photo's), rows counted upwards, row and column swapped, the image
    indexed [x, y], the block at the rounded position, the weights flipped (1 - d where d belongs),
    nearest neighbour, the rows' fraction or another a for Keys' weights, the bicubic value. The
    correct answer is never printed.

    Parameters
    ----------
    answers : dict
        Keys "H" (9 numbers), "xy" (mm), "rc" (px), "neighbours" (4 grey values), "weights" (4),
        "bicubic" (4), "value" (grey value); any array shape holding those numbers (row by row).
        Missing keys are "not attempted"; other keys are warned about.
    tolerance : dict, optional
        Overrides of :data:`IMAGE_RECTIFICATION_TOLERANCE` by key.

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_exercise_image_rectification({"Value": 90})
    exercise: pixel (103, 320) of photo 2's vertical photo, resampled by hand: not attempted yet
      H = K R K^-1 (3 x 3): not attempted
      x, y in the photo (mm): not attempted
      row, col in the photo (px): not attempted
      the 2 x 2 neighbours: not attempted
      the bilinear weights: not attempted
      Keys' weights along the columns: not attempted
      the bilinear value: not attempted
      warning: 'Value' is not an answer this exercise asks for (misspelt? keys are case-sensitive)
    """
    spec = image_rectification_exercise()  # the student's pixel (the lecture's without an id)
    title = f"exercise: pixel {tuple(spec['pixel'])} of photo {spec['photo']}'s vertical photo, resampled by hand"
    answers = answer_dict(answers, str_keys=True)
    if answers is None:
        msg = 'answers must be a dict {"H": ..., "xy": ..., "rc": ..., ...}'
        return ItemizedReport(title, [item_feedback(k, "invalid", np.nan, msg) for k in _KEYS], _LABELS)
    project = load_project(data_path(spec["project"]))
    photo, sensor = scene_exercise_photo(spec["photo"]), project.sensor(spec["photo"])
    needs_image = any(answers.get(k) is not None for k in ("neighbours", "value"))
    image = _rendered_image(spec["project"], spec["photo"]) if needs_image else None
    g = _PixelGrader(
        answers, _references(photo, sensor, spec, image), dict(IMAGE_RECTIFICATION_TOLERANCE, **(tolerance or {}))
    )
    _grade_homography(g, photo)
    _grade_photo_point(g, photo, spec)
    _grade_pixel(g, sensor)
    _grade_neighbours(g, image)
    _grade_weights(g)
    _grade_bicubic(g)
    _grade_value(g, image)
    points = [g.out[k] for k in _KEYS]
    return ItemizedReport(title, points, _LABELS, unknown=unknown_keys(answers, _KEYS))
