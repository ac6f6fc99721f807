"""Ground control points (GCPs): the checked input every GCP method starts from.

A GCP is a point with known ground coordinates X, Y, Z (m) and measured image coordinates x, y (mm).
The methods of exercise 5.3 -- the 2D projective transformation (:mod:`photolib.homography`), the DLT
(:mod:`photolib.dlt_resection`) and the space resection (:mod:`photolib.resection`,
:mod:`photolib.robust`) -- all check their GCPs here: array shapes, finite values, unique ids, the
least number of points of each method, and whether the points are collinear.

>>> xy, ground, ids = gcp_arrays([[0, 0], [1, 0], [0, 1]], [[0, 0, 0], [10, 0, 0], [0, 10, 5]], None, "collinearity")
>>> ids, xy.shape, ground.shape
(['1', '2', '3'], (3, 2), (3, 3))
>>> gcp_arrays([[0, 0], [1, 0]], [[0, 0, 0], [10, 0, 0]], None, "collinearity")
Traceback (most recent call last):
...
photolib.errors.InsufficientControlError: space resection needs at least 3 control points, got 2
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from ._checks import coordinates
from .errors import CriticalConfigurationError, InputError, InsufficientControlError
from .plausibility import MAX_ABS_GROUND, MAX_ABS_IMAGE, check_coordinate_range

__all__ = [
    "MIN_POINTS",
    "COLLINEAR_RATIO",
    "point_ids",
    "gcp_arrays",
    "spread_ratios",
    "require_not_collinear",
    "estimate_transform",
]

#: Smallest number of GCPs of each method.
MIN_POINTS = {"projective": 4, "collinearity": 3, "dlt": 6}

#: What each method is called in messages.
METHOD_NAMES = {"projective": "the 2D projective transformation", "collinearity": "space resection", "dlt": "the DLT"}

#: Spread ratios (smallest / largest singular value of the centred points) below which points count
#: as exactly collinear (2D or 3D) -- rounding level, the geometry is then undefined.
COLLINEAR_RATIO = 1e-6


def point_ids(ids: Sequence[object] | None, n: int) -> list[str]:
    """The ids of ``n`` GCPs as strings (default "1", "2", ...); each must be given once."""
    if ids is None:
        return [str(i + 1) for i in range(n)]
    ids = [str(i) for i in ids]
    if len(ids) != n:
        raise InputError(f"got {len(ids)} point ids for {n} points; give one id per control point")
    seen = set()
    for i in ids:
        if i in seen:
            raise InputError(f"control point id {i!r} occurs twice; each GCP needs its own id")
        seen.add(i)
    return ids


def gcp_arrays(
    xy: npt.ArrayLike, ground: npt.ArrayLike, ids: Sequence[object] | None, method: str, ground_width: int = 3
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Checked (N, 2) image and (N, ``ground_width``) ground arrays and the ids, N >= MIN_POINTS[method].

    Coordinates must be finite and plausible (:mod:`photolib.plausibility`): ground coordinates at most
    :data:`~photolib.plausibility.MAX_ABS_GROUND` m, image coordinates at most
    :data:`~photolib.plausibility.MAX_ABS_IMAGE` mm in magnitude; a number such as 1e308 would make
    the configuration tests overflow and call the points collinear.

    >>> gcp_arrays([[0, 0], [1, 0], [0, 1]], [[0, 0, 0], [1e308, 0, 0], [0, 10, 5]], None, "collinearity")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: ground coordinates of point '2': 1e+308 m is not a plausible coordinate (magnitude <= 1e+08 m expected); check the value and its unit
    """
    xy = coordinates(xy, 2, "image coordinates", rows=True)
    ground = coordinates(ground, ground_width, "ground coordinates", rows=True)
    if xy.shape[0] != ground.shape[0]:
        raise InputError(
            f"{xy.shape[0]} image points but {ground.shape[0]} ground points; "
            "give both for every control point, in the same order"
        )
    need = MIN_POINTS[method]
    if xy.shape[0] < need:
        raise InsufficientControlError(
            f"{METHOD_NAMES[method]} needs at least {need} control points, got {xy.shape[0]}"
            + ("; use space resection with a calibrated camera (3 GCPs) instead" if method == "dlt" else "")
        )
    ids = point_ids(ids, xy.shape[0])
    check_coordinate_range(xy, MAX_ABS_IMAGE, "image coordinates", "mm", ids=ids)
    check_coordinate_range(ground, MAX_ABS_GROUND, "ground coordinates", "m", ids=ids)
    return xy, ground, ids


def spread_ratios(points: np.ndarray) -> np.ndarray:
    """Singular values of the centred points, descending, relative to the largest (shape (k,))."""
    c = points - points.mean(axis=0)
    s = np.linalg.svd(c, compute_uv=False)
    return s / s[0] if s[0] > 0 else np.zeros_like(s)


def require_not_collinear(points: np.ndarray, what: str) -> None:
    """Raise :class:`CriticalConfigurationError` if the points (2D or 3D) are collinear or coincide."""
    s = spread_ratios(points)
    if s[0] == 0 or s[1] < COLLINEAR_RATIO:
        raise CriticalConfigurationError(
            f"the {what} are collinear (or coincide): they do not fix the orientation about their line; "
            "use control points spread over the photo"
        )


def estimate_transform(cls: type, src: np.ndarray, dst: np.ndarray) -> object | None:
    """A scikit-image transform fitted to ``src`` -> ``dst``, or None if the estimation fails.

    ``cls.from_estimate`` from scikit-image 0.26, ``cls().estimate`` before.
    """
    if hasattr(cls, "from_estimate"):
        t = cls.from_estimate(src, dst)
        return t if t else None
    t = cls()  # pragma: no cover - scikit-image < 0.26
    return t if t.estimate(src, dst) else None  # pragma: no cover
