"""The exercise of notebook 09: a feature measured in two real photos, intersected and compared with the DEM.

The student converts the two pixel positions (row, col) of :data:`REAL_PHOTOS_EXERCISE` into photo
coordinates with the camera's sensor, intersects the two rays by the collinearity equations with
NGI's orientation (``data/ngi.json``), and compares the height with the DEM (``data/ngi/dem.tif``,
bilinear). The answers ``X``, ``Y``, ``Z`` (m) and ``dZ`` = Z - DEM (m) are graded one by one; the
typical mistakes of the pixel conversion (row taken as y, the half pixel forgotten, row and column
swapped) are recomputed and named.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from photolib import collinearity_intersection, load_project, read_dem

from ..datasets import data_path
from .feedback import ItemizedReport, PointFeedback, answer_dict, grade_number, same_status, wrong_feedback

__all__ = ["REAL_PHOTOS_EXERCISE", "check_exercise_real_photos", "real_photos_reference"]

#: Exercise of notebook 09: tie point t000256 of data/ngi_ties.json, a sharp detail on the valley floor
#: south of the middle of the 0182-0184 overlap, at its pixel positions (row, col; pixel centres at whole numbers).
REAL_PHOTOS_EXERCISE = {
    "project": "ngi.json",
    "dem": "ngi/dem.tif",
    "feature": "A",
    "pixel": {"0182": (639.495, 519.279), "0184": (627.996, 100.518)},
}

_KEYS = ("X", "Y", "Z", "dZ")
_TOLERANCE = 0.05  # m
_HINTS = {
    "y down": "the row was taken as y: rows run downwards, y upwards (use project.sensor(...).pixel_to_photo)",
    "half pixel": "the half pixel is missing: pixel centres are at whole numbers, x = (col + 1/2 - W/2) p",
    "swapped": "row and column are swapped: pixel (row, col), x follows the column",
}


def _intersect(xy: dict) -> np.ndarray:
    project = load_project(data_path(REAL_PHOTOS_EXERCISE["project"]))
    ids = list(xy)
    with np.errstate(all="ignore"):
        r = collinearity_intersection([project.photo(p) for p in ids], np.array([xy[p] for p in ids]), errors="flag")
    return r.ground[0]


def _photo_xy(mistake: str | None) -> dict:
    """The photo coordinates (mm) of the two pixels, as computed right or with a typical ``mistake``."""
    project = load_project(data_path(REAL_PHOTOS_EXERCISE["project"]))
    out = {}
    for pid, (row, col) in REAL_PHOTOS_EXERCISE["pixel"].items():
        s = project.sensor(pid)
        p, (H, W) = s.pixel_size, s.shape
        if mistake == "y down":
            out[pid] = ((col + 0.5 - W / 2) * p, (row + 0.5 - H / 2) * p)
        elif mistake == "half pixel":
            out[pid] = ((col - W / 2) * p, (H / 2 - row) * p)
        elif mistake == "swapped":
            out[pid] = s.pixel_to_photo(col, row)
        else:
            out[pid] = s.pixel_to_photo(row, col)
    return out


def real_photos_reference() -> dict[str, float]:
    """The reference answers: X, Y, Z (m) of the intersection and dZ = Z - DEM (m)."""
    X, Y, Z = _intersect(_photo_xy(None))
    dem = read_dem(data_path(REAL_PHOTOS_EXERCISE["dem"]))
    return {"X": float(X), "Y": float(Y), "Z": float(Z), "dZ": float(Z - dem.height(X, Y))}


def check_exercise_real_photos(answers: Mapping) -> ItemizedReport:
    """Grade ``answers = {"X": ..., "Y": ..., "Z": ..., "dZ": ...}`` (m) within 5 cm each.

    Examples
    --------
    >>> ref = real_photos_reference()
    >>> check_exercise_real_photos(ref).all_correct
    True
    >>> print(check_exercise_real_photos({}).headline())
    intersect feature A of photos 0182 and 0184: not attempted yet
    """
    title = "intersect feature A of photos 0182 and 0184"
    given = answer_dict(answers)
    if given is None:
        return ItemizedReport(title, same_status(_KEYS, "invalid", "answers must be a dict"))
    ref = real_photos_reference()
    wrong_ground = {m: _intersect(_photo_xy(m)) for m in _HINTS}
    points = []
    for i, key in enumerate(_KEYS):
        value, fb = grade_number(
            key, given.get(key), ref[key], _TOLERANCE, invalid="must be a number, m", correct="correct (within 5 cm)"
        )
        if fb is None:
            fb = _wrong(key, value, ref, wrong_ground, i)
        points.append(fb)
    unknown = [k for k in given if k not in _KEYS]
    return ItemizedReport(title, points, unknown=unknown)


def _wrong(key: str, value: float, ref: dict, wrong_ground: dict, index: int) -> PointFeedback:
    """Feedback on a wrong number: a recognised mistake of the pixel conversion, or how far off it is."""
    hint = None
    if index < 3:
        hint = next((_HINTS[m] for m, g in wrong_ground.items() if abs(value - g[index]) <= _TOLERANCE), None)
    elif abs(value + ref["dZ"]) <= _TOLERANCE:
        hint = "the sign is reversed: dZ = Z (intersection) - DEM height"
    return wrong_feedback(key, abs(value - ref[key]), "m", hint, "check the intersection and the DEM's bilinear height")
