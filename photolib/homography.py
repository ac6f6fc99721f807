"""Rectification of flat terrain from ground control points: the 2D projective transformation.

Exercise 5, part 3 of the lecture asks how a photo is rectified in object space when its exterior
orientation is *not* known and a few ground control points (GCPs) are given instead. For flat
terrain, a plane in object space and the image plane are related by a homography (8 parameters),

    X = (a1 x + a2 y + a3) / (c1 x + c2 y + 1),   Y = (b1 x + b2 y + b3) / (c1 x + c2 y + 1),

determined by >= 4 GCPs, no three collinear (:func:`projective_transformation`). It maps image
points straight onto the ground plane -- rectification without any orientation -- and is exact
when the terrain is that plane. On hilly terrain every point off the GCP plane keeps its relief
displacement; :func:`relief_displacement_error` measures what is left at check points. For any
terrain, recover the orientation instead (:mod:`photolib.dlt_resection`, :mod:`photolib.resection`).

Image coordinates in mm, ground coordinates in m.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from skimage import transform as sktransform

from ._checks import coordinates, instance_of
from .dlt import normalization_2d
from .errors import CriticalConfigurationError, InputError
from .gcp import estimate_transform, gcp_arrays, point_ids

__all__ = [
    "ProjectiveTransformation",
    "projective_transformation",
    "ReliefDisplacementCheck",
    "relief_displacement_error",
]


@dataclass
class ProjectiveTransformation:
    """Result of :func:`projective_transformation`: image (x, y mm) -> ground plane (X, Y m).

    Attributes
    ----------
    matrix : ndarray, shape (3, 3)
        Homography H with H[2, 2] = 1: (X, Y, 1) ~ H (x, y, 1).
    parameters : ndarray, shape (8,)
        a1, a2, a3, b1, b2, b3, c1, c2 of X = (a1 x + a2 y + a3) / (c1 x + c2 y + 1),
        Y = (b1 x + b2 y + b3) / (c1 x + c2 y + 1); a1..b2 in m/mm, a3, b3 in m, c1, c2 in 1/mm.
    residuals : ndarray, shape (N, 2)
        v = transformed - given ground X, Y at the GCPs, m.
    rms : float
        sqrt(mean(vX^2 + vY^2)), m (0 for exactly 4 GCPs).
    redundancy : int
        2N - 8.
    design_singular_values : ndarray, shape (9,)
        Singular values of the normalised linear system (the last is ~0); the 8th, relative to the
        first, says how well the configuration fixes the homography.
    plane : ndarray, shape (3,)
        (p0, p1, p2) of the best-fitting plane Z = p0 + p1 X + p2 Y through the GCPs, m and m/m.
    plane_rms : float
        RMS of the GCP heights about that plane, m: 0 when the flat-terrain assumption holds.
    point_ids : list of str
    """

    matrix: np.ndarray
    parameters: np.ndarray
    residuals: np.ndarray
    rms: float
    redundancy: int
    design_singular_values: np.ndarray
    plane: np.ndarray
    plane_rms: float
    point_ids: list

    def apply(self, xy: npt.ArrayLike) -> np.ndarray:
        """Ground X, Y (m) of image points ``xy`` (mm), shape (..., 2) -> (..., 2)."""
        return _apply_homography(self.matrix, _xy_array(xy))

    def inverse(self, XY: npt.ArrayLike) -> np.ndarray:
        """Image x, y (mm) of ground-plane points ``XY`` (m), shape (..., 2) -> (..., 2)."""
        return _apply_homography(np.linalg.inv(self.matrix), _xy_array(XY))

    def plane_height(self, XY: npt.ArrayLike) -> np.ndarray:
        """Height of the GCP plane at ``XY`` (m), shape (..., 2) -> (...)."""
        XY = _xy_array(XY)
        return self.plane[0] + self.plane[1] * XY[..., 0] + self.plane[2] * XY[..., 1]


def _xy_array(a: npt.ArrayLike) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if arr.shape[-1:] != (2,):
        raise InputError(f"points must have shape (..., 2), got {arr.shape}")
    return arr


def _apply_homography(H: np.ndarray, p: np.ndarray) -> np.ndarray:
    h = p @ H[:, :2].T + H[:, 2]
    return h[..., :2] / h[..., 2:3]


def projective_transformation(
    xy: npt.ArrayLike, ground: npt.ArrayLike, *, ids: Sequence[object] | None = None
) -> ProjectiveTransformation:
    """The 2D projective (8-parameter) transformation from image to ground, fitted to GCPs.

    X = (a1 x + a2 y + a3) / (c1 x + c2 y + 1),  Y = (b1 x + b2 y + b3) / (c1 x + c2 y + 1).

    Estimated with :class:`skimage.transform.ProjectiveTransform` (normalised, total least squares
    of the linearised equations; for 4 GCPs it is exact).

    Assumptions (checked where possible): the terrain is a plane -- then the transformation is exact
    and needs no orientation at all (the plane's RMS height deviation is reported as ``plane_rms``; on
    hilly terrain the points off that plane keep their relief displacement, see
    :func:`relief_displacement_error`); at least 4 GCPs, no three of four collinear (a degenerate
    configuration raises :class:`CriticalConfigurationError`); the ground plane does not pass through
    the perspective centre.

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Image coordinates of the GCPs, mm.
    ground : array_like, shape (N, 3) or (N, 2)
        Ground coordinates X, Y (and Z, used only for the flatness report), m.
    ids : sequence of str, optional
        GCP ids (default "1", "2", ...).

    Returns
    -------
    ProjectiveTransformation

    Raises
    ------
    InsufficientControlError
        Fewer than 4 GCPs.
    CriticalConfigurationError
        The GCPs are (nearly) degenerate: all collinear, or three of four on a line.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> photo = Photo(Camera(0, 0, 152.0), 2, -1, 30, 1000, 2000, 1600, unit="deg")
    >>> ground = [[500, 1500, 100], [1500, 1500, 100], [1500, 2500, 100], [500, 2500, 100]]
    >>> t = projective_transformation(collinearity(photo, ground), ground)
    >>> print(np.round(t.apply(collinearity(photo, [1200, 1800, 100])), 6))
    [1200. 1800.]
    """
    width = np.asarray(ground).shape[-1] if np.ndim(ground) == 2 else 3
    xy, g, ids = gcp_arrays(xy, ground, ids, "projective", ground_width=2 if width == 2 else 3)
    XY = g[:, :2]
    sv = _projective_design_singular_values(xy, XY)
    if sv[7] < 1e-9 * sv[0]:
        raise CriticalConfigurationError(
            "the GCPs do not fix a 2D projective transformation: they are collinear, or three of four lie "
            "on a line (in the image or on the ground); use 4 or more points spread over the photo"
        )
    t = estimate_transform(sktransform.ProjectiveTransform, xy, XY)
    if t is None:  # pragma: no cover - excluded by the singular-value test
        raise CriticalConfigurationError("scikit-image could not estimate the projective transformation")
    H = t.params / t.params[2, 2]
    v = _apply_homography(H, xy) - XY
    if g.shape[1] == 3:
        Apl = np.column_stack([np.ones(len(g)), XY])
        plane, *_ = np.linalg.lstsq(Apl, g[:, 2], rcond=None)
        plane_rms = float(np.sqrt(np.mean((Apl @ plane - g[:, 2]) ** 2)))
    else:
        plane, plane_rms = np.array([np.nan, 0.0, 0.0]), float("nan")
    return ProjectiveTransformation(
        matrix=H,
        parameters=np.concatenate([H[0], H[1], H[2, :2]]),
        residuals=v,
        rms=float(np.sqrt(np.mean(np.sum(v**2, axis=1)))),
        redundancy=2 * len(xy) - 8,
        design_singular_values=sv,
        plane=plane,
        plane_rms=plane_rms,
        point_ids=ids,
    )


def _projective_design_singular_values(xy: np.ndarray, XY: np.ndarray) -> np.ndarray:
    """Singular values of the Hartley-normalised 2N x 9 homography design (configuration test only)."""
    Ti, Tg = normalization_2d(xy), normalization_2d(XY)
    a = np.column_stack([xy, np.ones(len(xy))]) @ Ti.T
    b = np.column_stack([XY, np.ones(len(XY))]) @ Tg.T
    z = np.zeros((len(a), 3))
    rows_x = np.hstack([a, z, -a * b[:, :1]])
    rows_y = np.hstack([z, a, -a * b[:, 1:2]])
    return np.linalg.svd(np.vstack([rows_x, rows_y]), compute_uv=False)


@dataclass
class ReliefDisplacementCheck:
    """Result of :func:`relief_displacement_error`.

    Attributes
    ----------
    rectified : ndarray, shape (K, 2)
        X, Y given by the projective transformation, m.
    error : ndarray, shape (K, 2)
        rectified - true X, Y, m: the relief displacement left over.
    distance : ndarray, shape (K,)
        |error|, m.
    height_above_plane : ndarray, shape (K,)
        Z - (height of the GCP plane at the point), m.
    rms, max : float
        RMS and largest ``distance``, m.
    point_ids : list of str
    """

    rectified: np.ndarray
    error: np.ndarray
    distance: np.ndarray
    height_above_plane: np.ndarray
    rms: float
    max: float
    point_ids: list


def relief_displacement_error(
    transform: ProjectiveTransformation,
    xy: npt.ArrayLike,
    ground: npt.ArrayLike,
    *,
    ids: Sequence[object] | None = None,
) -> ReliefDisplacementCheck:
    """Planimetric error a 2D projective rectification leaves at check points off the GCP plane.

    The homography is exact for points on the plane of its GCPs; a point at height h above that plane
    is moved radially (from the nadir, for a vertical photo by about R h / (H - h), R the distance from
    the nadir and H the flying height above the plane): the relief displacement that rectification
    does not remove. This function measures it: error = H(x, y) - (X, Y).

    Parameters
    ----------
    transform : ProjectiveTransformation
    xy : array_like, shape (K, 2)
        Image coordinates of check points, mm.
    ground : array_like, shape (K, 3)
        Their true ground coordinates, m.
    ids : sequence of str, optional

    Returns
    -------
    ReliefDisplacementCheck

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> photo = Photo(Camera(0, 0, 152.0), 0, 0, 0, 1000, 1000, 1600, unit="deg")
    >>> gcp = [[500, 500, 100], [1500, 500, 100], [1500, 1500, 100], [500, 1500, 100]]
    >>> t = projective_transformation(collinearity(photo, gcp), gcp)
    >>> check = [[1500, 1000, 400]]   # 300 m above the GCP plane, 500 m from the nadir
    >>> r = relief_displacement_error(t, collinearity(photo, check), check)
    >>> print(np.round(r.error, 3) + 0.0, round(500 * 300 / (1500 - 300), 3))
    [[125.   0.]] 125.0
    """
    instance_of(transform, ProjectiveTransformation, "transform")
    xy = coordinates(xy, 2, "image coordinates", rows=True)
    g = coordinates(ground, 3, "ground coordinates", rows=True)
    if xy.shape[0] != g.shape[0]:
        raise InputError(f"{xy.shape[0]} image points but {g.shape[0]} ground points")
    ids = point_ids(ids, xy.shape[0])
    rect = transform.apply(xy)
    err = rect - g[:, :2]
    dist = np.hypot(err[:, 0], err[:, 1])
    return ReliefDisplacementCheck(
        rectified=rect,
        error=err,
        distance=dist,
        height_above_plane=g[:, 2] - transform.plane_height(g[:, :2]),
        rms=float(np.sqrt(np.mean(dist**2))) if len(dist) else float("nan"),
        max=float(dist.max()) if len(dist) else float("nan"),
        point_ids=ids,
    )
