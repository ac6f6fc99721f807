"""The exercise of notebook 09: a feature measured in two real photos, intersected and compared with the DEM.

The student converts the two pixel positions (row, col) of :data:`REAL_PHOTOS_EXERCISE` into photo
coordinates by the pixel convention of :mod:`photolib.sensor`, written by hand
(x = (col + 1/2 - W/2) p, y = (H/2 - (row + 1/2)) p), intersects the two rays by the collinearity
equations with NGI's orientation (``data/ngi.json``), and compares the height with the DEM
(``data/ngi/dem.tif``, bilinear). The answers are graded one by one, in that order: ``xy`` (mm, one
row (x, y) per photo), ``X``, ``Y``, ``Z`` (m) and ``dZ`` = Z - DEM (m). A wrong answer that follows
correctly from the student's own wrong xy (or X, Y, Z) says so; otherwise the typical mistakes are
recomputed and named: of the pixel conversion the half pixel, y not flipped, row and column swapped,
the origin at the image corner, pixels not multiplied by the pixel size, a factor of 1000 (micrometres)
and the photos' order; of the height difference its sign and the nearest DEM cell.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from photolib import DEM, PhotolibError, Project, collinearity_intersection, load_project, read_dem

from ..datasets import data_path
from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
    as_vector,
    fixed_tolerance,
    grade_number,
    item_feedback,
    missing,
    same_status,
    unknown_keys,
    wrong_feedback,
)
from .variants import REAL_PHOTOS_LECTURE, real_photos_exercise

__all__ = ["REAL_PHOTOS_EXERCISE", "check_exercise_real_photos"]

#: Exercise of notebook 09: tie point t000256 of data/ngi_ties.json, a sharp detail on the valley floor
#: south of the middle of the 0182-0184 overlap, at its pixel positions (row, col; pixel centres at whole numbers).
REAL_PHOTOS_EXERCISE = REAL_PHOTOS_LECTURE

_KEYS = ("xy", "X", "Y", "Z", "dZ")
_CONVENTION = "x = (col + 1/2 - W/2) p, y = (H/2 - (row + 1/2)) p"
_HINTS = {
    "half pixel": "the half pixel is missing: pixel centres are at whole numbers, so the centre of pixel (row, col) "
    f"lies col + 1/2, row + 1/2 from the image's corner: {_CONVENTION}",
    "y down": "y is not flipped: rows count downwards, y upwards, so y = (H/2 - (row + 1/2)) p, "
    "not (row + 1/2 - H/2) p",
    "swapped": "row and column are swapped: the pixel is (row, col), x follows the column, y the row",
    "corner": "photo coordinates start at the image centre (the principal point), not at the corner: "
    f"subtract W/2 and H/2, {_CONVENTION}",
    "pixels": "those are pixels, not mm: multiply by the pixel size p (mm per pixel, project.sensor(...).pixel_size)",
    "factor 1000": "a factor of 1000 too large or too small (micrometres, or metres?): the pixel size p is in mm "
    "(project.sensor(...).pixel_size), and so are x and y",
    "order": "xy has one row (x, y) per photo, 0182 first: [[x, y] of 0182, [x, y] of 0184]",
    "sign": "the sign is reversed: dZ = Z (intersection) - DEM height",
    "nearest": "that is the height of the nearest DEM cell: interpolate bilinearly between the four surrounding "
    "cell centres (dem.height's default)",
    "follows": "it follows from your {what}: fix {fix} first",
}


def _pixel_mistakes(row: float, col: float, W: int, H: int, p: float) -> list[tuple[str, tuple[float, float]]]:
    """The photo coordinates (mm) of pixel (row, col) as the typical mistakes make them."""
    x, y = (col + 0.5 - W / 2) * p, (H / 2 - (row + 0.5)) * p
    return [
        ("half pixel", ((col - W / 2) * p, (H / 2 - row) * p)),
        ("half pixel", ((col - 0.5 - W / 2) * p, (H / 2 - (row - 0.5)) * p)),
        ("y down", (x, (row + 0.5 - H / 2) * p)),
        ("swapped", ((row + 0.5 - W / 2) * p, (H / 2 - (col + 0.5)) * p)),
        ("corner", ((col + 0.5) * p, -(row + 0.5) * p)),
        ("corner", ((col + 0.5) * p, (row + 0.5) * p)),
        ("pixels", (x / p, y / p)),
        ("factor 1000", (x * 1000, y * 1000)),
        ("factor 1000", (x / 1000, y / 1000)),
    ]


def _xy_variants(project: Project, ref: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """The (2, 2) answers of the pixel-conversion mistakes, both photos made the same way, and the photos' order."""
    per_photo = []
    for pid, (row, col) in real_photos_exercise()["pixel"].items():
        s = project.sensor(pid)
        per_photo.append(_pixel_mistakes(row, col, s.width_px, s.height_px, s.pixel_size))
    out = [(a[0], np.array([a[1], b[1]])) for a, b in zip(*per_photo)]
    return out + [("order", ref[::-1]), ("order", ref.T)]


def _intersect(project: Project, xy: np.ndarray) -> np.ndarray:
    """The intersection (X, Y, Z) of the two rays of xy (2, 2) mm; NaN where it fails."""
    photos = [project.photo(p) for p in REAL_PHOTOS_EXERCISE["pixel"]]
    try:
        with np.errstate(all="ignore"):
            return collinearity_intersection(photos, np.asarray(xy, float)[None], errors="flag").ground[0]
    except (PhotolibError, ValueError, FloatingPointError, np.linalg.LinAlgError):
        return np.full(3, np.nan)


def _dem_at(dem: DEM, X: float, Y: float, method: str = "bilinear") -> float:
    """The DEM's height at (X, Y), NaN outside."""
    with np.errstate(all="ignore"):
        h = dem.height(X, Y, method=method, outside="mask")
    return np.nan if np.ma.is_masked(h) else float(h)


def _close(value: float, w: float, tol: float) -> bool:
    return bool(np.isfinite(w)) and abs(value - w) <= tol


def _read_xy(value: object) -> np.ndarray | None:
    """The xy answer as (2, 2) mm: 4 numbers in any shape, or a dict {photo: (x, y)}."""
    ids = list(REAL_PHOTOS_EXERCISE["pixel"])
    if isinstance(value, Mapping):
        given = {str(k): v for k, v in value.items()}
        if set(given) != set(ids):
            return None
        value = [as_vector(given[p], 2) for p in ids]
        if any(v is None for v in value):
            return None
    a = as_vector(value, 4)
    return None if a is None else a.reshape(2, 2)


def _grade_xy(value: object, ref: np.ndarray, variants: list, tol: float) -> tuple[np.ndarray | None, PointFeedback]:
    """The photo coordinates of both photos (one entry); a wrong answer's components are matched per number."""
    if value is None:
        return None, missing("xy")
    a = _read_xy(value)
    if a is None:
        msg = "xy must be 4 finite numbers, mm: [[x, y] of 0182, [x, y] of 0184]"
        return None, item_feedback("xy", "invalid", np.nan, msg)
    off = np.abs(a - ref)
    d = float(off.max())
    if d <= tol:
        return a, item_feedback("xy", "correct", d, f"correct (within {tol:g} mm)")
    wrong = off > tol
    hint = next((_HINTS[m] for m, v in variants if np.all(np.abs(a - v)[wrong] <= tol)), None)
    return a, wrong_feedback("xy", d, "mm", hint, f"for each photo {_CONVENTION}, p the pixel size (mm)")


def _grade_ground(given: Mapping, ref: Mapping, tol: float, own: np.ndarray | None, variants: list) -> dict:
    """X, Y, Z: the intersection; a wrong one that follows from the student's xy says so, else a mistake's hint."""
    out = {}
    for i, k in enumerate("XYZ"):
        v, fb = grade_number(
            k,
            given.get(k),
            ref[k],
            tol,
            invalid=f"{k} must be one finite number, m",
            correct=f"correct (within {tol:g} m)",
        )
        if fb is None:
            if own is not None and _close(v, own[i], tol):
                hint = _HINTS["follows"].format(what="xy", fix="xy")
            else:
                hint = next((_HINTS[m] for m, g in variants if _close(v, g[i], tol)), None)
            fb = wrong_feedback(k, abs(v - ref[k]), "m", hint, "intersect the two rays of your xy (collinearity)")
        out[k] = (v, fb)
    return out


def _grade_dz(value: object, ref: Mapping, tol: float, ground: Mapping, dem: DEM) -> PointFeedback:
    """dZ = Z - DEM(X, Y); a wrong one that follows from the student's X, Y, Z says so; the sign, the nearest cell."""
    v, fb = grade_number(
        "dZ", value, ref["dZ"], tol, invalid="dZ must be one finite number, m", correct=f"correct (within {tol:g} m)"
    )
    if fb is not None:
        return fb
    X, Y, Z = (ground[k][0] if ground[k][0] is not None else ref[k] for k in "XYZ")
    own_wrong = any(ground[k][1].status == "wrong" for k in "XYZ")
    own_dz = Z - _dem_at(dem, X, Y) if own_wrong else np.nan
    if own_wrong and _close(v, own_dz, tol):
        hint = _HINTS["follows"].format(what="X, Y, Z", fix="them")
    elif _close(v, -ref["dZ"], tol) or _close(v, -own_dz, tol):
        hint = _HINTS["sign"]
    elif _close(v, ref["Z"] - _dem_at(dem, ref["X"], ref["Y"], "nearest"), tol):
        hint = _HINTS["nearest"]
    else:
        hint = None
    return wrong_feedback("dZ", abs(v - ref["dZ"]), "m", hint, "dZ = Z - the DEM's bilinear height at (X, Y)")


@fixed_tolerance
def check_exercise_real_photos(
    answers: Mapping | None, *, tolerance_image: float = 0.001, tolerance_ground: float = 0.05
) -> ItemizedReport:
    """Self-check of notebook 09's exercise: feature A of photos 0182 and 0184, step by step.

    The task (:data:`REAL_PHOTOS_EXERCISE`): the photo coordinates of the feature's two pixels by the
    pixel convention of :mod:`photolib.sensor` written by hand, their intersection with NGI's
    orientation (``data/ngi.json``) and its height above the DEM (``data/ngi/dem.tif``, bilinear).
    Each answer is compared with photolib (:meth:`~photolib.sensor.Sensor.pixel_to_photo`,
    :func:`~photolib.intersection.collinearity_intersection`, :meth:`~photolib.dem.DEM.height`); the
    correct answer is never printed.

    Parameters
    ----------
    answers : dict
        ``"xy"``: the photo coordinates, mm, 4 numbers [[x, y] of 0182, [x, y] of 0184] in any shape
        (or a dict {"0182": (x, y), "0184": (x, y)}); ``"X"``, ``"Y"``, ``"Z"``: the intersection, m;
        ``"dZ"``: Z minus the DEM's bilinear height at (X, Y), m. Missing keys are "not attempted".
    tolerance_image, tolerance_ground : float
        Largest errors counted as correct: xy in mm (each number), X, Y, Z and dZ in m.

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> print(check_exercise_real_photos({}).headline())
    intersect feature A of photos 0182 and 0184: not attempted yet
    >>> check_exercise_real_photos({"xy": [1.0, 2.0, 3.0]})["xy"].status
    'invalid'
    """
    spec = real_photos_exercise()  # the student's own feature (the lecture's A without an id)
    title = f"intersect feature {spec['feature']} of photos 0182 and 0184"
    given = answer_dict(answers)
    if given is None:
        return ItemizedReport(title, same_status(_KEYS, "invalid", "answers must be a dict"))
    project = load_project(data_path(spec["project"]))
    dem = read_dem(data_path(spec["dem"]))
    xy = np.array([project.sensor(p).pixel_to_photo(*rc) for p, rc in spec["pixel"].items()])
    X, Y, Z = collinearity_intersection([project.photo(p) for p in spec["pixel"]], xy[None]).ground[0]
    ref = {"X": float(X), "Y": float(Y), "Z": float(Z), "dZ": float(Z - dem.height(X, Y))}
    variants = _xy_variants(project, xy)
    a, xy_fb = _grade_xy(given.get("xy"), xy, variants, tolerance_image)
    own = _intersect(project, a) if xy_fb.status == "wrong" else None
    ground_variants = [(m, _intersect(project, v)) for m, v in variants]
    ground = _grade_ground(given, ref, tolerance_ground, own, ground_variants)
    dz = _grade_dz(given.get("dZ"), ref, tolerance_ground, ground, dem)
    points = [xy_fb] + [ground[k][1] for k in "XYZ"] + [dz]
    return ItemizedReport(title, points, unknown=unknown_keys(given, _KEYS))
