"""Ground control points: rectification and space resection when the exterior orientation is unknown.

Exercise 5, part 3 of the lecture asks how a photo is rectified in object space when its exterior
orientation is *not* known and a few ground control points (GCPs, known X, Y, Z and measured x, y)
are given instead. There are two routes, and this module implements both:

1. **Flat terrain: the 2D projective transformation.** A plane in object space and the image plane
   are related by a homography (8 parameters),

       X = (a1 x + a2 y + a3) / (c1 x + c2 y + 1),   Y = (b1 x + b2 y + b3) / (c1 x + c2 y + 1),

   determined by >= 4 GCPs, no three collinear (:func:`projective_transformation`). It maps image
   points straight onto the ground plane -- rectification without any orientation -- and is exact
   when the terrain is that plane. On hilly terrain every point off the GCP plane keeps its relief
   displacement; :func:`relief_displacement_error` measures what is left at check points.

2. **Any terrain: recover the orientation, then rectify as in the lecture.**

   * Space resection with the collinearity equations (:func:`space_resection`): a calibrated camera,
     >= 3 GCPs (>= 4 for a check), Gauss-Newton on the six exterior-orientation parameters with
     initial values from a 2D similarity transformation (vertical-photo assumption,
     :func:`similarity_initial_values`) or from the DLT.
   * The DLT from >= 6 non-coplanar GCPs (:func:`dlt_resection`), which needs no camera and no
     initial values, and whose 11 parameters decompose into interior orientation (x0, y0, f and two
     affine terms) and exterior orientation (:func:`decompose_dlt`).

   With the orientation known, the lecture's object-space rectification (grid at mean height, inverse
   collinearity of the corners, collinearity per cell, resampling) or an orthophoto follows.

Wrong GCPs are found by Baarda's data snooping (:func:`data_snooping`, the w-test of each image
coordinate) and by RANSAC over minimal sets (:func:`ransac_resection`); :func:`compare_orientation`
compares an estimated orientation with a reference one.

Conventions as in :mod:`photolib.intersection`: residuals v = computed - observed, image coordinates
in mm, ground coordinates in m, angles of M = R3(kappa) R2(phi) R1(omega) in radians internally,
a-priori sigma of an image coordinate 0.005 mm, w-test at alpha = 0.001.
"""

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg
from skimage import transform as sktransform

from .adjustment import (
    DEFAULT_SIGMA0_MM,
    SINGULAR_RATIO,
    baarda_w_test,
    data_snooping_suspect,
    hadamard_ratio,
    observation_weights,
    w_critical,
)
from .collinearity import collinearity, depth, eop_jacobian
from .dlt import DltParameters, dlt_projection, normalization_2d, normalization_3d
from .errors import (
    BehindCameraError,
    ConvergenceError,
    CriticalConfigurationError,
    GeometryError,
    InputError,
    InsufficientControlError,
    PhotolibError,
    SingularSystemError,
)
from .orientation import Camera, Photo
from .rotation import angles_from_matrix

__all__ = [
    "MIN_POINTS",
    "PARAMETER_NAMES",
    "ProjectiveTransformation",
    "projective_transformation",
    "ReliefDisplacementCheck",
    "relief_displacement_error",
    "DltResection",
    "dlt_resection",
    "DltDecomposition",
    "decompose_dlt",
    "ResectionInitialValues",
    "similarity_initial_values",
    "dlt_initial_values",
    "ResectionStep",
    "SpaceResection",
    "space_resection",
    "Rejection",
    "DataSnooping",
    "data_snooping",
    "RansacResection",
    "ransac_resection",
    "OrientationComparison",
    "compare_orientation",
]

#: Smallest number of GCPs of each method.
MIN_POINTS = {"projective": 4, "collinearity": 3, "dlt": 6}

#: The six exterior-orientation parameters, in the order of every vector and matrix here.
PARAMETER_NAMES = ("omega", "phi", "kappa", "X0", "Y0", "Z0")

#: Spread ratios (smallest / largest singular value of the centred points) below which points count
#: as exactly collinear (2D or 3D) -- rounding level, the geometry is then undefined.
COLLINEAR_RATIO = 1e-6

#: Default smallest height spread / horizontal spread of the GCPs the DLT accepts.
DLT_PLANARITY_TOL = 1e-3


# ----------------------------------------------------------------------------- input checks


def _ids(ids, n):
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


def _array(a, width, name):
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numeric, shape (N, {width})") from None
    if arr.ndim != 2 or arr.shape[1] != width:
        raise InputError(f"{name} must have shape (N, {width}), got {arr.shape}")
    bad = ~np.isfinite(arr).all(axis=1)
    if np.any(bad):
        raise InputError(
            f"{name} contain NaN or infinite values (row {int(np.flatnonzero(bad)[0])}); remove or fix those points"
        )
    return arr


def _gcps(xy, ground, ids, method, ground_width=3):
    """Checked (N, 2) image and (N, 3) ground arrays, ids; at least MIN_POINTS[method] points."""
    xy = _array(xy, 2, "image coordinates")
    ground = _array(ground, ground_width, "ground coordinates")
    if xy.shape[0] != ground.shape[0]:
        raise InputError(
            f"{xy.shape[0]} image points but {ground.shape[0]} ground points; "
            "give both for every control point, in the same order"
        )
    need = MIN_POINTS[method]
    if xy.shape[0] < need:
        what = {"projective": "the 2D projective transformation", "collinearity": "space resection", "dlt": "the DLT"}[
            method
        ]
        raise InsufficientControlError(
            f"{what} needs at least {need} control points, got {xy.shape[0]}"
            + ("; use space resection with a calibrated camera (3 GCPs) instead" if method == "dlt" else "")
        )
    return xy, ground, _ids(ids, xy.shape[0])


def _spread(points):
    """Singular values of the centred points, descending, relative to the largest (shape (k,))."""
    c = points - points.mean(axis=0)
    s = np.linalg.svd(c, compute_uv=False)
    return s / s[0] if s[0] > 0 else np.zeros_like(s)


def _require_not_collinear(points, what):
    s = _spread(points)
    if s[0] == 0 or s[1] < COLLINEAR_RATIO:
        raise CriticalConfigurationError(
            f"the {what} are collinear (or coincide): they do not fix the orientation about their line; "
            "use control points spread over the photo"
        )


def _estimate(cls, src, dst):
    """scikit-image transform estimation (``from_estimate`` from 0.26, ``estimate`` before)."""
    if hasattr(cls, "from_estimate"):
        t = cls.from_estimate(src, dst)
        return t if t else None
    t = cls()  # pragma: no cover - scikit-image < 0.26
    return t if t.estimate(src, dst) else None  # pragma: no cover


# ----------------------------------------------------------------------------- 2D projective transformation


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

    def apply(self, xy):
        """Ground X, Y (m) of image points ``xy`` (mm), shape (..., 2) -> (..., 2)."""
        return _apply_homography(self.matrix, _xy_array(xy))

    def inverse(self, XY):
        """Image x, y (mm) of ground-plane points ``XY`` (m), shape (..., 2) -> (..., 2)."""
        return _apply_homography(np.linalg.inv(self.matrix), _xy_array(XY))

    def plane_height(self, XY):
        """Height of the GCP plane at ``XY`` (m), shape (..., 2) -> (...)."""
        XY = _xy_array(XY)
        return self.plane[0] + self.plane[1] * XY[..., 0] + self.plane[2] * XY[..., 1]


def _xy_array(a):
    arr = np.asarray(a, dtype=float)
    if arr.shape[-1:] != (2,):
        raise InputError(f"points must have shape (..., 2), got {arr.shape}")
    return arr


def _apply_homography(H, p):
    h = p @ H[:, :2].T + H[:, 2]
    return h[..., :2] / h[..., 2:3]


def projective_transformation(xy, ground, *, ids=None):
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
    xy, g, ids = _gcps(xy, ground, ids, "projective", ground_width=2 if width == 2 else 3)
    XY = g[:, :2]
    sv = _projective_design_singular_values(xy, XY)
    if sv[7] < 1e-9 * sv[0]:
        raise CriticalConfigurationError(
            "the GCPs do not fix a 2D projective transformation: they are collinear, or three of four lie "
            "on a line (in the image or on the ground); use 4 or more points spread over the photo"
        )
    t = _estimate(sktransform.ProjectiveTransform, xy, XY)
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


def _projective_design_singular_values(xy, XY):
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


def relief_displacement_error(transform, xy, ground, *, ids=None):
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
    if not isinstance(transform, ProjectiveTransformation):
        raise InputError(f"transform must be a ProjectiveTransformation, got {type(transform).__name__}")
    xy = _array(xy, 2, "image coordinates")
    g = _array(ground, 3, "ground coordinates")
    if xy.shape[0] != g.shape[0]:
        raise InputError(f"{xy.shape[0]} image points but {g.shape[0]} ground points")
    ids = _ids(ids, xy.shape[0])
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


# ----------------------------------------------------------------------------- DLT from control points


@dataclass
class DltResection:
    """Result of :func:`dlt_resection`.

    Attributes
    ----------
    params : DltParameters
        L1 ... L11 (scaled to L12 = 1).
    A : ndarray, shape (2N, 12)
        The homogeneous design matrix in normalised coordinates, rows
        (X~, 0, -x~ X~) and (0, X~, -y~ X~) with X~ the normalised homogeneous ground point.
    singular_values : ndarray, shape (12,)
        Of ``A``; the solution is the right singular vector of the smallest.
    P_normalized : ndarray, shape (3, 4)
        That solution, in normalised coordinates (unit norm).
    T_image : ndarray, shape (3, 3)
    T_ground : ndarray, shape (4, 4)
        Similarity normalisations (Hartley) of the image and ground points.
    residuals : ndarray, shape (N, 2)
        v = DLT-projected - observed image coordinates, mm.
    redundancy : int
        2N - 11.
    sigma0 : float
        sqrt(v^T v / (2N - 11)), mm (NaN for 6 GCPs, where the fit is exact up to one equation).
    planarity : float
        Smallest / largest singular value of the centred ground points (0: coplanar).
    point_ids : list of str
    ground : ndarray, shape (N, 3)
        The GCPs used, m.
    """

    params: DltParameters
    A: np.ndarray
    singular_values: np.ndarray
    P_normalized: np.ndarray
    T_image: np.ndarray
    T_ground: np.ndarray
    residuals: np.ndarray
    redundancy: int
    sigma0: float
    planarity: float
    point_ids: list
    ground: np.ndarray = field(repr=False)

    @property
    def condition(self):
        """Largest / second smallest singular value of ``A``: large means a weak configuration."""
        return float(self.singular_values[0] / self.singular_values[-2])

    @property
    def rms(self):
        """RMS image residual per coordinate, mm."""
        return float(np.sqrt(np.mean(self.residuals**2)))

    def decompose(self, name=None):
        """:func:`decompose_dlt` of the parameters, checked against the GCPs (they must be in front)."""
        d = decompose_dlt(self.params, name=name or self.params.name)
        q = (self.ground - d.centre) @ d.M[2]
        if np.all(q > 0):
            raise GeometryError(
                "the DLT decomposes into a camera that sees the GCPs from behind: the image axes are "
                "mirrored (left-handed image coordinates?); check the sign of x or y"
            )
        return d


def dlt_resection(xy, ground, *, ids=None, name="photo", planarity_tol=DLT_PLANARITY_TOL):
    """The 11 DLT parameters of a photo from >= 6 non-coplanar GCPs (no camera, no initial values).

    Each GCP gives the two equations of the lecture's DLT multiplied out,
    L1 X + L2 Y + L3 Z + L4 - x (L9 X + L10 Y + L11 Z + L12) = 0 (and the same for y with L5..L8),
    a homogeneous system A p = 0 in p = (L1 ... L12). Image and ground points are first normalised
    (:func:`~photolib.dlt.normalization_2d`, :func:`~photolib.dlt.normalization_3d`); p is the right
    singular vector of A for its smallest singular value (:func:`numpy.linalg.svd`), de-normalised
    (P = T_image^-1 P~ T_ground) and scaled to L12 = 1.

    Assumptions (checked): at least 6 GCPs; not collinear and not coplanar (the DLT of a plane is
    undetermined: use :func:`space_resection` with a calibrated camera, or :func:`projective_transformation`);
    the ground origin is not in the camera's principal plane (else L12 = 0 and the scaling fails).
    Image coordinates should be free of lens distortion (the DLT is linear).

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.
    ids : sequence of str, optional
    name : str
        Photo id stored in the parameters.
    planarity_tol : float
        Smallest accepted ratio of the ground points' smallest to largest spread (default 1e-3).

    Returns
    -------
    DltResection

    Raises
    ------
    InsufficientControlError
        Fewer than 6 GCPs.
    CriticalConfigurationError
        Collinear or (nearly) coplanar GCPs.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> from photolib.dlt import dlt_from_orientation
    >>> photo = Photo(Camera(0.01, -0.02, 152.0), 2, -3, 100, 1000, 2000, 1600, unit="deg")
    >>> ground = [[500, 1500, 100], [1500, 1500, 180], [1500, 2500, 90], [500, 2500, 250],
    ...           [1000, 2000, 300], [800, 1700, 120], [1300, 2300, 200]]
    >>> r = dlt_resection(collinearity(photo, ground), ground)
    >>> bool(np.allclose(r.params.L, dlt_from_orientation(photo).L, rtol=1e-6))
    True
    """
    xy, g, ids = _gcps(xy, ground, ids, "dlt")
    s = _spread(g)
    if s[0] == 0 or s[1] < COLLINEAR_RATIO:
        raise CriticalConfigurationError(
            "the GCPs are collinear: the DLT is undetermined; use control points spread over the photo and in height"
        )
    if s[2] < planarity_tol:
        raise CriticalConfigurationError(
            f"the GCPs are coplanar (height spread / horizontal spread = {s[2]:.2g} < {planarity_tol:g}): "
            "the DLT is undetermined for points in one plane; use space resection with a calibrated "
            "camera, or the 2D projective transformation for flat terrain"
        )
    _require_not_collinear(xy, "image points")
    Ti, Tg = normalization_2d(xy), normalization_3d(g)
    a = np.column_stack([xy, np.ones(len(xy))]) @ Ti.T
    Xn = np.column_stack([g, np.ones(len(g))]) @ Tg.T
    z = np.zeros_like(Xn)
    A = np.empty((2 * len(g), 12))
    A[0::2] = np.hstack([Xn, z, -a[:, :1] * Xn])
    A[1::2] = np.hstack([z, Xn, -a[:, 1:2] * Xn])
    _, sv, Vt = np.linalg.svd(A)
    Pn = Vt[-1].reshape(3, 4)
    P = np.linalg.inv(Ti) @ Pn @ Tg
    params = DltParameters.from_matrix(P, name=name)
    v = dlt_projection(params, g) - xy
    r = 2 * len(g) - 11
    s0 = float(np.sqrt(np.sum(v**2) / r)) if r > 0 else float("nan")
    return DltResection(
        params=params,
        A=A,
        singular_values=sv,
        P_normalized=Pn,
        T_image=Ti,
        T_ground=Tg,
        residuals=v,
        redundancy=r,
        sigma0=s0,
        planarity=float(s[2]),
        point_ids=ids,
        ground=g,
    )


@dataclass
class DltDecomposition:
    """Interior and exterior orientation recovered from DLT parameters (:func:`decompose_dlt`).

    The projection is written (X, Y, Z) -> (x, y) with homogeneous image coordinates
    ~ K M (X - X0, Y - Y0, Z - Z0), where

        K = [[-f, c, x0], [0, -a f, y0], [0, 0, 1]]

    i.e. x = x0 - f u/w + c v/w, y = y0 - a f v/w with (u, v, w) = M (X - X0): the collinearity
    equations plus an affinity a (different scale of the y axis) and a shear c of the image axes --
    the two extra parameters of the 11-parameter DLT. A metric camera has a = 1, c = 0.

    Attributes
    ----------
    x0, y0, f : float
        Principal point and principal distance, mm.
    affinity : float
        a (dimensionless; 1 for equal scales of x and y).
    skew : float
        c, mm (0 for orthogonal image axes).
    non_orthogonality_deg : float
        arctan(c / (a f)) in degrees: the shear of the image axes.
    K : ndarray, shape (3, 3)
    M : ndarray, shape (3, 3)
        Rotation matrix M = R3(kappa) R2(phi) R1(omega).
    omega, phi, kappa : float
        Rotation angles, rad (phi in [-90, 90] deg).
    centre : ndarray, shape (3,)
        (X0, Y0, Z0), m.
    name : str
    """

    x0: float
    y0: float
    f: float
    affinity: float
    skew: float
    non_orthogonality_deg: float
    K: np.ndarray
    M: np.ndarray
    omega: float
    phi: float
    kappa: float
    centre: np.ndarray
    name: str = "photo"

    @property
    def angles_deg(self):
        """(omega, phi, kappa) in degrees."""
        return tuple(math.degrees(a) for a in (self.omega, self.phi, self.kappa))

    @property
    def camera(self):
        """The interior orientation as a :class:`Camera` (affinity and shear dropped)."""
        return Camera(self.x0, self.y0, self.f, name=f"{self.name} (DLT)")

    def photo(self, camera=None):
        """A :class:`Photo` with this exterior orientation and ``camera`` (default :attr:`camera`)."""
        return Photo(camera or self.camera, self.omega, self.phi, self.kappa, *self.centre, unit="rad", name=self.name)


def decompose_dlt(params, *, name=None):
    """Decompose DLT parameters into interior orientation, affine terms and exterior orientation.

    With P = [H | p4] the 3 x 4 DLT matrix: the perspective centre is C = -H^-1 p4; the RQ
    decomposition H = K M (:func:`scipy.linalg.rq`) gives an upper-triangular K and an orthogonal M.
    The signs are fixed so that K has the form of :class:`DltDecomposition` (diagonal -f, -a f, +1)
    and det M = +1 (P is defined up to a factor, also -1); K is scaled to K[2, 2] = 1. The angles
    come from M by :func:`~photolib.rotation.angles_from_matrix` (the lecture's convention).

    Assumptions: the DLT describes a central projection with a finite perspective centre (H regular);
    right-handed image axes (else :meth:`DltResection.decompose` reports the GCPs behind the camera).
    Near phi = +-90 deg omega and kappa are not separable (the angles are then not unique).

    Parameters
    ----------
    params : DltParameters or array_like, shape (3, 4)
    name : str, optional
        Photo id (default the parameters' name).

    Returns
    -------
    DltDecomposition

    Raises
    ------
    GeometryError
        If H is singular (no finite perspective centre).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.dlt import dlt_from_orientation
    >>> photo = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> d = decompose_dlt(dlt_from_orientation(photo))
    >>> print(f"{d.x0:.3f} {d.y0:.3f} {d.f:.2f} {d.affinity:.6f} {abs(d.skew):.6f}")
    0.008 -0.012 152.14 1.000000 0.000000
    >>> print(np.round(d.angles_deg, 6), np.round(d.centre, 4))
    [2.  3.  6.1] [1114.  862. 1600.]
    """
    if isinstance(params, DltParameters):
        P, label = params.matrix, params.name
    else:
        P = np.asarray(params, dtype=float)
        if P.shape != (3, 4) or not np.all(np.isfinite(P)):
            raise InputError(f"DLT parameters must be DltParameters or a finite 3 x 4 matrix, got shape {P.shape}")
        label = "photo"
    H = P[:, :3]
    rows = np.linalg.norm(H, axis=1)
    if np.any(rows == 0) or abs(np.linalg.det(H / rows[:, None])) < 1e-10:
        raise GeometryError(
            "the DLT matrix has a singular left 3 x 3 block: no finite perspective centre "
            "(a parallel projection?); the parameters cannot be decomposed"
        )
    C = -np.linalg.solve(H, P[:, 3])
    R, Q = linalg.rq(H)
    S = np.diag([-np.sign(R[0, 0]), -np.sign(R[1, 1]), np.sign(R[2, 2])])
    K, M = R @ S, S @ Q
    if np.linalg.det(M) < 0:  # P ~ -P: the other sign of the projection matrix
        M = -M
    K = K / K[2, 2]
    f = -K[0, 0]
    a = K[1, 1] / K[0, 0]
    c = K[0, 1]
    omega, phi, kappa = (float(v) for v in angles_from_matrix(M, "rad"))
    return DltDecomposition(
        x0=float(K[0, 2]),
        y0=float(K[1, 2]),
        f=float(f),
        affinity=float(a),
        skew=float(c),
        non_orthogonality_deg=math.degrees(math.atan2(c, a * f)),
        K=K,
        M=M,
        omega=omega,
        phi=phi,
        kappa=kappa,
        centre=C,
        name=name or label,
    )


# ----------------------------------------------------------------------------- space resection


@dataclass
class ResectionInitialValues:
    """Initial values of the exterior orientation for :func:`space_resection`.

    Attributes
    ----------
    parameters : ndarray, shape (6,)
        omega, phi, kappa (rad), X0, Y0, Z0 (m).
    method : str
        "similarity" or "dlt".
    scale : float
        Similarity only: ground metres per image millimetre (NaN for the DLT).
    residuals : ndarray, shape (N, 2)
        Similarity: transformed - given ground X, Y, m; DLT: projected - observed image x, y, mm.
    dlt : DltResection or None
    """

    parameters: np.ndarray
    method: str
    scale: float
    residuals: np.ndarray
    dlt: object = None

    @property
    def angles_deg(self):
        """(omega, phi, kappa) in degrees."""
        return tuple(np.degrees(self.parameters[:3]))

    def photo(self, camera, name="photo"):
        """These values as a :class:`Photo`."""
        return _photo(camera, self.parameters, name)


def similarity_initial_values(camera, xy, ground):
    """Initial exterior orientation from a 2D similarity transformation (vertical-photo assumption).

    For a vertical photo (omega = phi = 0) the ground X, Y of a point are its image vector
    (x - x0, y - y0) rotated by kappa, scaled by s = (Z0 - Z)/f and shifted by (X0, Y0). So a 2D
    similarity (conformal) transformation from the image vectors to the GCPs' X, Y
    (:class:`skimage.transform.SimilarityTransform`, least squares) gives kappa (its rotation),
    X0, Y0 (its translation: the nadir point) and Z0 = s f + mean ground height. omega = phi = 0.

    Assumptions: a near-vertical photo (tilt up to some 10-20 deg still converges in practice) and
    moderate relief; at least 2 GCPs not coinciding. Any kappa is handled.

    Parameters
    ----------
    camera : Camera
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.

    Returns
    -------
    ResectionInitialValues

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0, 0, 152.0)
    >>> truth = Photo(cam, 0, 0, 100, 1000, 2000, 1600, unit="deg")
    >>> ground = [[500, 1500, 100], [1500, 1500, 100], [1500, 2500, 100], [500, 2500, 100]]
    >>> iv = similarity_initial_values(cam, collinearity(truth, ground), ground)
    >>> print(np.round(iv.angles_deg, 6), np.round(iv.parameters[3:], 3))
    [  0.   0. 100.] [1000. 2000. 1600.]
    """
    _check_camera(camera)
    xy = _array(xy, 2, "image coordinates")
    g = _array(ground, 3, "ground coordinates")
    if xy.shape[0] != g.shape[0] or xy.shape[0] < 2:
        raise InputError("the similarity needs the same number (>= 2) of image and ground points")
    src = xy - [camera.x0, camera.y0]
    t = _estimate(sktransform.SimilarityTransform, src, g[:, :2])
    if t is None or not np.isfinite(t.scale) or t.scale <= 0:
        raise CriticalConfigurationError(
            "the GCPs coincide in the image or on the ground: no similarity "
            "transformation (and no resection) is possible"
        )
    s, kappa = float(t.scale), float(t.rotation)
    X0, Y0 = (float(v) for v in t.translation)
    p = np.array([0.0, 0.0, _wrap(kappa), X0, Y0, s * camera.f + float(g[:, 2].mean())])
    return ResectionInitialValues(parameters=p, method="similarity", scale=s, residuals=t(src) - g[:, :2])


def dlt_initial_values(xy, ground, *, ids=None, planarity_tol=DLT_PLANARITY_TOL):
    """Initial exterior orientation from the DLT (:func:`dlt_resection` + :func:`decompose_dlt`).

    Needs >= 6 non-coplanar GCPs but no assumption about the attitude (oblique photos, any kappa).
    The interior orientation the DLT implies is not used here (the resection keeps the calibrated camera).

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.
    ids : sequence of str, optional
    planarity_tol : float
        See :func:`dlt_resection`.

    Returns
    -------
    ResectionInitialValues

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> truth = Photo(Camera(0, 0, 152.0), 10, 30, -45, 0, 0, 1500, unit="deg")
    >>> ground = [[-500, -400, 0], [600, -300, 80], [700, 500, 20], [-400, 600, 150],
    ...           [0, 0, 300], [300, 100, 60], [-200, 300, 10]]
    >>> iv = dlt_initial_values(collinearity(truth, ground), ground)
    >>> print(np.round(iv.angles_deg, 4) + 0.0, np.round(iv.parameters[3:], 2) + 0.0)
    [ 10.  30. -45.] [   0.    0. 1500.]
    """
    r = dlt_resection(xy, ground, ids=ids, planarity_tol=planarity_tol)
    d = r.decompose()
    return ResectionInitialValues(
        parameters=np.array([d.omega, d.phi, d.kappa, *d.centre]),
        method="dlt",
        scale=float("nan"),
        residuals=r.residuals,
        dlt=r,
    )


@dataclass
class ResectionStep:
    """One Gauss-Newton iteration of :func:`space_resection`.

    Attributes
    ----------
    iteration : int
    previous : ndarray, shape (6,)
        Estimate the equations were linearised at (omega, phi, kappa rad; X0, Y0, Z0 m).
    A : ndarray, shape (2N, 6)
        d(x, y)/d(omega, phi, kappa, X0, Y0, Z0) there (mm/rad, mm/m), rows x1, y1, x2, ...
    l : ndarray, shape (2N,)
        Misclosures observed - computed there, mm.
    correction : ndarray, shape (6,)
        (A^T P A)^-1 A^T P l.
    step_scale : float
        1, or the fraction of the correction applied after step halving (a full step increased
        the sum of squared residuals or put GCPs behind the camera).
    estimate : ndarray, shape (6,)
        previous + step_scale * correction.
    cost : float
        v^T P v at ``estimate``, mm^2.
    """

    iteration: int
    previous: np.ndarray
    A: np.ndarray
    l: np.ndarray
    correction: np.ndarray
    step_scale: float
    estimate: np.ndarray
    cost: float


@dataclass
class SpaceResection:
    """Result of :func:`space_resection` (collinearity equations, Gauss-Newton).

    Attributes
    ----------
    photo : Photo
        The camera with the adjusted exterior orientation.
    parameters : ndarray, shape (6,)
        omega, phi, kappa (rad, each in [-180, 180) deg), X0, Y0, Z0 (m).
    initial : ndarray, shape (6,)
        Initial values used.
    initial_method : str
        "similarity", "dlt" or "given".
    tried : dict of str -> str
        Every initial-value method tried (``initial="auto"``) and its outcome ("ok" or the error).
    iterations : int
    history : list of ResectionStep
    residuals : ndarray, shape (N, 2)
        v = computed - observed image coordinates, mm.
    redundancy : int
        2N - 6.
    sigma0 : float
        A-posteriori sigma of unit weight sqrt(v^T P v / r), mm (NaN for r = 0).
    sigma0_prior : float
        A-priori sigma of unit weight, mm.
    cofactor : ndarray, shape (6, 6)
        (A^T P A)^-1 (rad and m per mm).
    covariance : ndarray, shape (6, 6)
        sigma0^2 (A^T P A)^-1 (rad^2, rad m, m^2); with r = 0 the a-priori sigma0 is used.
    sigma : ndarray, shape (6,)
        Standard deviations: omega, phi, kappa in rad, X0, Y0, Z0 in m.
    redundancy_numbers : ndarray, shape (N, 2)
        r_i = (Q_vv P)_ii; they sum to the redundancy.
    w : ndarray, shape (N, 2)
        Baarda's w = v_i / (sigma0_prior sqrt(q_vv,ii)); NaN where r_i ~ 0.
    w_critical : float
        Two-sided normal quantile at ``alpha`` (3.29 for 0.001).
    suspect : tuple (str, str, float) or None
        (GCP id, "x" or "y", w) of the largest |w| above the critical value, when r >= 2.
    point_ids : list of str
    weights : ndarray, shape (N, 2)
    """

    photo: Photo
    parameters: np.ndarray
    initial: np.ndarray
    initial_method: str
    tried: dict
    iterations: int
    history: list
    residuals: np.ndarray
    redundancy: int
    sigma0: float
    sigma0_prior: float
    cofactor: np.ndarray
    covariance: np.ndarray
    sigma: np.ndarray
    redundancy_numbers: np.ndarray
    w: np.ndarray
    w_critical: float
    suspect: tuple
    point_ids: list
    weights: np.ndarray

    @property
    def angles_rad(self):
        """(omega, phi, kappa), rad, shape (3,)."""
        return self.parameters[:3].copy()

    @property
    def angles_deg(self):
        """(omega, phi, kappa), degrees, shape (3,)."""
        return np.degrees(self.parameters[:3])

    @property
    def sigma_angles_rad(self):
        """sigma of (omega, phi, kappa), rad, shape (3,)."""
        return self.sigma[:3].copy()

    @property
    def sigma_angles_deg(self):
        """sigma of (omega, phi, kappa), degrees, shape (3,)."""
        return np.degrees(self.sigma[:3])

    @property
    def centre(self):
        """(X0, Y0, Z0), m, shape (3,)."""
        return self.parameters[3:].copy()

    @property
    def sigma_centre(self):
        """sigma of (X0, Y0, Z0), m, shape (3,)."""
        return self.sigma[3:].copy()

    @property
    def correlation(self):
        """Correlation matrix of the six parameters, shape (6, 6)."""
        s = np.sqrt(np.diag(self.cofactor))
        return self.cofactor / np.outer(s, s)

    @property
    def max_residual(self):
        """Largest |image residual|, mm."""
        return float(np.abs(self.residuals).max())

    def parameter_table(self, unit="deg"):
        """Rows (name, value, sigma, unit) of the six parameters, angles in ``unit`` ("deg" or "rad")."""
        if unit not in ("deg", "rad"):
            raise InputError(f"unit must be 'deg' or 'rad', got {unit!r}")
        conv = math.degrees if unit == "deg" else float
        rows = [
            (n, conv(v), conv(s), unit) for n, v, s in zip(PARAMETER_NAMES[:3], self.parameters[:3], self.sigma[:3])
        ]
        rows += [
            (n, float(v), float(s), "m") for n, v, s in zip(PARAMETER_NAMES[3:], self.parameters[3:], self.sigma[3:])
        ]
        return rows


def _check_camera(camera):
    if not isinstance(camera, Camera):
        raise InputError(
            f"camera must be a photolib Camera (the calibrated interior orientation), got {type(camera).__name__}"
        )


def _wrap(a):
    """Angle(s) in [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _photo(camera, p, name="photo"):
    return Photo(camera, p[0], p[1], p[2], p[3], p[4], p[5], unit="rad", name=name)


def _gauss_newton(camera, xy, ground, p0, pw, *, tol, tol_angle, max_iter, max_halvings, ids, keep=True):
    """Iterate the linearised collinearity equations from p0; returns (p, steps, iterations)."""
    obs = xy.ravel()
    p = np.array(p0, dtype=float)
    photo = _photo(camera, p)
    behind = depth(photo, ground) >= 0
    if np.any(behind):
        bad = [ids[i] for i in np.flatnonzero(behind)]
        raise BehindCameraError(
            f"the initial values put GCP(s) {', '.join(bad)} behind the camera; "
            "give better initial values (e.g. Z0 above the ground, the right kappa)"
        )
    v = collinearity(photo, ground, check=False).ravel() - obs
    cost = float(v @ (pw * v))
    steps = []
    for it in range(1, int(max_iter) + 1):
        F, J = eop_jacobian(photo, ground, check=False)
        A = J.reshape(-1, 6)
        l = obs - F.ravel()
        N = A.T @ (A * pw[:, None])
        if hadamard_ratio(N) < SINGULAR_RATIO:
            raise SingularSystemError(
                f"in iteration {it} the normal matrix of the resection is singular: the GCPs do not fix the "
                "orientation (collinear points, points on the 'danger cylinder', or an iteration that wandered "
                "off from poor initial values); add GCPs elsewhere in the photo or give better initial values"
            )
        dp = np.linalg.solve(N, A.T @ (pw * l))
        small = bool(np.all(np.abs(dp[:3]) < tol_angle) and np.all(np.abs(dp[3:]) < tol))
        scale, accepted, reason = 1.0, False, ""
        for _ in range(int(max_halvings) + 1):
            cand = p + scale * dp
            cphoto = _photo(camera, cand)
            if np.any(depth(cphoto, ground) >= 0):
                reason = "puts GCPs behind the camera"
            else:
                vc = collinearity(cphoto, ground, check=False).ravel() - obs
                cost_c = float(vc @ (pw * vc))
                if small or cost_c <= cost * (1 + 1e-8) + 1e-16:
                    accepted = True
                    break
                reason = f"increases the sum of squared residuals ({cost:.3g} -> {cost_c:.3g} mm^2)"
            scale /= 2
        if not accepted:
            exc = BehindCameraError if "behind" in reason else ConvergenceError
            part = f"even 1/{2 ** int(max_halvings)} of the correction" if max_halvings else "the correction"
            raise exc(
                f"the resection diverges: in iteration {it} {part} {reason}; "
                "check the GCPs for blunders or give better initial values"
            )
        if keep:
            steps.append(
                ResectionStep(
                    iteration=it,
                    previous=p.copy(),
                    A=A,
                    l=l,
                    correction=dp,
                    step_scale=scale,
                    estimate=cand.copy(),
                    cost=cost_c,
                )
            )
        p, photo, cost = cand, cphoto, cost_c
        if small:  # a full correction below the thresholds (a halved one does not count)
            return p, steps, it
    raise ConvergenceError(
        f"the resection did not converge within {max_iter} iterations (last correction "
        f"{np.abs(dp[:3]).max():.2g} rad, {np.abs(dp[3:]).max():.2g} m); "
        "check the GCPs or raise max_iter"
    )


def _precision(camera, xy, ground, p, pw, sigma0_prior, alpha, ids):
    """Residuals, sigma0, covariance, redundancy numbers and w-tests at the solution p."""
    n = len(xy)
    F, J = eop_jacobian(_photo(camera, p), ground, check=False)
    A = J.reshape(-1, 6)
    v = F.ravel() - xy.ravel()
    N = A.T @ (A * pw[:, None])
    Q = np.linalg.inv(N)
    r = 2 * n - 6
    s0 = float(np.sqrt(v @ (pw * v) / r)) if r > 0 else float("nan")
    cov = (s0 if r > 0 else sigma0_prior) ** 2 * Q
    w, rnum = baarda_w_test(v, 1.0 / pw - np.einsum("ki,ij,kj->k", A, Q, A), pw, sigma0_prior)
    crit = w_critical(alpha)
    suspect = None
    k = int(data_snooping_suspect(w, crit)) if r >= 2 else -1
    if k >= 0:
        suspect = (ids[k // 2], "xy"[k % 2], float(w[k]))
    return dict(
        residuals=v.reshape(n, 2),
        redundancy=r,
        sigma0=s0,
        cofactor=Q,
        covariance=cov,
        sigma=np.sqrt(np.diag(cov)),
        redundancy_numbers=rnum.reshape(n, 2),
        w=w.reshape(n, 2),
        w_critical=crit,
        suspect=suspect,
    )


def space_resection(
    camera,
    xy,
    ground,
    *,
    ids=None,
    name="photo",
    initial="auto",
    weights=None,
    sigma0_prior=DEFAULT_SIGMA0_MM,
    tol=1e-5,
    tol_angle=1e-8,
    max_iter=20,
    alpha=0.001,
    max_halvings=8,
    planarity_tol=DLT_PLANARITY_TOL,
    history=True,
):
    """Space resection by the collinearity equations: the exterior orientation from >= 3 GCPs.

    The collinearity equations x = F(omega, phi, kappa, X0, Y0, Z0), y = G(...) of every GCP are
    linearised at the current estimate with :func:`~photolib.collinearity.eop_jacobian` (the
    SymPy-generated partials) and the corrections solved by least squares,

        A dp = l,   l = observed - computed,   dp = (A^T P A)^-1 A^T P l,

    repeated until every correction is below ``tol`` (m) and ``tol_angle`` (rad). Guards: an
    iteration limit; a correction that increases v^T P v or puts a GCP behind the camera is halved
    (up to ``max_halvings`` times) and the resection stops with an error if that does not help.
    After convergence: residuals, sigma0, the 6 x 6 covariance, redundancy numbers and Baarda's w-test.

    Assumptions: a calibrated camera (interior orientation known, distortion-free image coordinates);
    GCP coordinates error-free (only image coordinates are adjusted); >= 3 GCPs, not collinear
    (3 give no redundancy and no check -- use >= 4); initial values in the basin of the solution:
    ``"similarity"`` assumes a near-vertical photo (any kappa), ``"dlt"`` needs >= 6 non-coplanar GCPs
    and works for oblique photos.

    Parameters
    ----------
    camera : Camera
        Calibrated interior orientation.
    xy : array_like, shape (N, 2)
        Observed image coordinates of the GCPs, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates of the GCPs, m.
    ids : sequence of str, optional
        GCP ids (default "1", "2", ...).
    name : str
        Photo id of the result.
    initial : {"auto", "similarity", "dlt"}, Photo or array_like (6,)
        Initial values. "auto" tries the DLT (if >= 6 non-coplanar GCPs) and the similarity and keeps
        the converged solution with the smaller v^T P v. An array is omega, phi, kappa (rad), X0, Y0, Z0 (m).
    weights : array_like, shape (N,) or (N, 2), optional
        Relative weights of the image coordinates (default 1).
    sigma0_prior : float
        A-priori sigma of an image coordinate of unit weight, mm (default 0.005).
    tol, tol_angle : float
        Convergence thresholds for the corrections of X0, Y0, Z0 (m) and of the angles (rad).
    max_iter : int
        Iteration limit.
    alpha : float
        Significance level of each w-test (default 0.001).
    max_halvings : int
        Step halvings tried before giving up on an iteration.
    planarity_tol : float
        Used by the DLT initial values (see :func:`dlt_resection`).
    history : bool
        Keep every iteration's A, l, correction and estimate.

    Returns
    -------
    SpaceResection

    Raises
    ------
    InsufficientControlError
        Fewer than 3 GCPs.
    CriticalConfigurationError
        Collinear GCPs.
    ConvergenceError, BehindCameraError, SingularSystemError
        The iteration fails (see the message).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> truth = Photo(cam, 2, 3, 106.1, 1114, 862, 1600, unit="deg")
    >>> ground = [[700, 500, 100], [1500, 450, 150], [1550, 1250, 120], [650, 1300, 220], [1100, 900, 300]]
    >>> r = space_resection(cam, collinearity(truth, ground), ground)
    >>> print(r.initial_method, r.iterations, np.round(r.angles_deg, 6), np.round(r.centre, 4))
    similarity 4 [  2.    3.  106.1] [1114.  862. 1600.]
    """
    _check_camera(camera)
    xy, g, ids = _gcps(xy, ground, ids, "collinearity")
    _require_not_collinear(g, "GCPs")
    pw = observation_weights(weights, len(xy), per="GCP")
    if not (tol > 0 and tol_angle > 0 and int(max_iter) >= 1 and sigma0_prior > 0 and 0 < alpha < 1):
        raise InputError("tol, tol_angle and sigma0_prior must be positive, max_iter >= 1, 0 < alpha < 1")
    starts, tried = [], {}
    if isinstance(initial, str):
        if initial not in ("auto", "similarity", "dlt"):
            raise InputError(f"initial must be 'auto', 'similarity', 'dlt', a Photo or 6 numbers, got {initial!r}")
        methods = ["dlt", "similarity"] if initial == "auto" else [initial]
        for m in methods:
            if m == "dlt" and initial == "auto" and len(xy) < MIN_POINTS["dlt"]:
                tried["dlt"] = f"skipped: needs {MIN_POINTS['dlt']} GCPs"
                continue
            try:
                iv = (
                    dlt_initial_values(xy, g, ids=ids, planarity_tol=planarity_tol)
                    if m == "dlt"
                    else similarity_initial_values(camera, xy, g)
                )
            except PhotolibError as e:
                if initial != "auto":
                    raise
                tried[m] = f"skipped: {e}"
                continue
            starts.append((m, iv.parameters))
    else:
        if isinstance(initial, Photo):
            p0 = np.array([initial.omega, initial.phi, initial.kappa, *initial.centre])
        else:
            p0 = np.asarray(initial, dtype=float).ravel()
            if p0.shape != (6,) or not np.all(np.isfinite(p0)):
                raise InputError("initial values must be 6 finite numbers: omega, phi, kappa (rad), X0, Y0, Z0 (m)")
        starts.append(("given", p0))
    if not starts:
        raise CriticalConfigurationError(
            "no initial values could be computed: " + "; ".join(f"{k}: {v}" for k, v in tried.items())
        )
    best, first_error = None, None
    for m, p0 in starts:
        try:
            p, steps, its = _gauss_newton(
                camera,
                xy,
                g,
                p0,
                pw,
                tol=tol,
                tol_angle=tol_angle,
                max_iter=max_iter,
                max_halvings=max_halvings,
                ids=ids,
                keep=history,
            )
        except (ConvergenceError, BehindCameraError, SingularSystemError) as e:
            tried[m] = f"{type(e).__name__}: {e}"
            first_error = first_error or e
            continue
        v = collinearity(_photo(camera, p), g, check=False).ravel() - xy.ravel()
        cost = float(v @ (pw * v))
        tried[m] = "ok"
        if best is None or cost < best[0] * (1 - 1e-9):
            best = (cost, m, p0, p, steps, its)
    if best is None:
        raise first_error
    _, method, p0, p, steps, its = best
    p = np.concatenate([_wrap(p[:3]), p[3:]])
    prec = _precision(camera, xy, g, p, pw, sigma0_prior, alpha, ids)
    return SpaceResection(
        photo=_photo(camera, p, name),
        parameters=p,
        initial=np.asarray(p0, float),
        initial_method=method,
        tried=tried,
        iterations=its,
        history=steps,
        sigma0_prior=float(sigma0_prior),
        point_ids=ids,
        weights=pw.reshape(-1, 2),
        **prec,
    )


# ----------------------------------------------------------------------------- blunders


@dataclass
class Rejection:
    """A GCP rejected by data snooping: its id, the coordinate with the largest |w| and that w."""

    point: str
    axis: str
    w: float


@dataclass
class DataSnooping:
    """Result of :func:`data_snooping`.

    Attributes
    ----------
    resection : SpaceResection
        The final fit, without the rejected GCPs.
    rounds : list of SpaceResection
        Every fit, the first with all GCPs.
    rejected : list of Rejection
        In the order of rejection.
    kept : ndarray of bool, shape (N,)
        GCPs used in the final fit.
    point_ids : list of str
        All GCP ids.
    """

    resection: SpaceResection
    rounds: list
    rejected: list
    kept: np.ndarray
    point_ids: list

    @property
    def clean(self):
        """True when the final fit passes every w-test."""
        return self.resection.suspect is None


def data_snooping(camera, xy, ground, *, ids=None, min_points=4, max_rejections=None, **kwargs):
    """Baarda's data snooping on the space resection: reject the worst GCP while its w-test fails.

    Each round runs :func:`space_resection`; if the largest |w| of an image coordinate exceeds the
    critical value (3.29 at alpha = 0.001), its GCP is taken out and the resection repeated. The
    w-test assumes one blunder at a time and the a-priori sigma0 (``sigma0_prior``) to be right.

    Parameters
    ----------
    camera : Camera
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.
    ids : sequence of str, optional
    min_points : int
        Never go below this many GCPs (default 4: redundancy 2, the least that localises a blunder).
    max_rejections : int, optional
        Stop after this many rejections (default: no limit).
    **kwargs
        Passed to :func:`space_resection` (``sigma0_prior``, ``alpha``, ``initial``, ...).

    Returns
    -------
    DataSnooping

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0, 0, 152.0)
    >>> truth = Photo(cam, 1, -2, 45, 1000, 1000, 1500, unit="deg")
    >>> ground = np.array([[x, y, 100 + (x * y) % 97] for x in (400, 1000, 1600) for y in (400, 1000, 1600)])
    >>> xy = collinearity(truth, ground)
    >>> xy[4, 0] += 0.08                 # a blunder of 80 micrometres in x of point "5"
    >>> r = data_snooping(cam, xy, ground)
    >>> [(j.point, j.axis) for j in r.rejected], r.clean
    ([('5', 'x')], True)
    """
    _check_camera(camera)
    xy, g, ids = _gcps(xy, ground, ids, "collinearity")
    kept = np.ones(len(xy), dtype=bool)
    rounds, rejected = [], []
    while True:
        idx = np.flatnonzero(kept)
        sub_kwargs = dict(kwargs)
        if sub_kwargs.get("weights") is not None:
            sub_kwargs["weights"] = np.asarray(sub_kwargs["weights"], dtype=float)[idx]
        r = space_resection(camera, xy[idx], g[idx], ids=[ids[i] for i in idx], **sub_kwargs)
        rounds.append(r)
        if r.suspect is None or len(idx) - 1 < min_points:
            break
        if max_rejections is not None and len(rejected) >= max_rejections:
            break
        pid, axis, w = r.suspect
        rejected.append(Rejection(point=pid, axis=axis, w=w))
        kept[ids.index(pid)] = False
    return DataSnooping(resection=rounds[-1], rounds=rounds, rejected=rejected, kept=kept, point_ids=ids)


@dataclass
class RansacResection:
    """Result of :func:`ransac_resection`.

    Attributes
    ----------
    resection : SpaceResection or DltResection
        The fit with all inliers.
    method : str
        "collinearity" or "dlt".
    inliers : ndarray of bool, shape (N,)
    outliers : list of str
        Ids of the GCPs outside the consensus set.
    best_sample : tuple of str
        The minimal set whose model had the largest consensus.
    residual_norms : ndarray, shape (N,)
        |image residual| of every GCP (outliers included) under the final fit, mm.
    threshold : float
        Inlier threshold on the image residual length, mm.
    trials : int
        Minimal sets fitted.
    exhaustive : bool
        Whether every minimal set was tried (else a seeded random sample of them).
    seed : int
    point_ids : list of str
    """

    resection: object
    method: str
    inliers: np.ndarray
    outliers: list
    best_sample: tuple
    residual_norms: np.ndarray
    threshold: float
    trials: int
    exhaustive: bool
    seed: int
    point_ids: list


def _minimal_fit(method, camera, xy, g, ids, opts):
    """Model of a minimal set -> function giving image residual norms of any points."""
    if method == "dlt":
        params = dlt_resection(xy, g, ids=ids, planarity_tol=opts["planarity_tol"]).params
        return lambda a, b: np.linalg.norm(dlt_projection(params, b) - a, axis=1)
    p0 = similarity_initial_values(camera, xy, g).parameters
    p, _, _ = _gauss_newton(
        camera,
        xy,
        g,
        p0,
        np.ones(2 * len(xy)),
        tol=1e-4,
        tol_angle=1e-7,
        max_iter=15,
        max_halvings=4,
        ids=ids,
        keep=False,
    )
    photo = _photo(camera, p)

    def norms(a, b):
        res = np.linalg.norm(collinearity(photo, b, check=False) - a, axis=1)
        res[depth(photo, b) >= 0] = np.inf
        return res

    return norms


def ransac_resection(
    camera,
    xy,
    ground,
    *,
    ids=None,
    method="collinearity",
    threshold=None,
    max_trials=500,
    seed=0,
    sigma0_prior=DEFAULT_SIGMA0_MM,
    planarity_tol=DLT_PLANARITY_TOL,
    **kwargs,
):
    """RANSAC over minimal sets of GCPs: find the GCPs that disagree with the consensus, re-fit without them.

    Every minimal set (3 GCPs for the collinearity resection from the similarity start, 6 for the DLT)
    gives a model; the GCPs whose image residual under that model is at most ``threshold`` are its
    consensus set. The largest consensus set wins (ties: the smaller sum of squared inlier residuals);
    the final fit uses all its GCPs. When there are at most ``max_trials`` minimal sets they are all
    tried (deterministic); otherwise ``max_trials`` sets are drawn with ``numpy.random.default_rng(seed)``
    (deterministic for a given seed). Minimal sets that are degenerate or whose fit fails are skipped.

    Assumptions: most GCPs are right; the outliers are larger than ``threshold``; for "collinearity",
    a near-vertical photo (minimal sets start from the similarity); the threshold exceeds the
    noise propagated through a minimal set (default 20 sigma0_prior = 0.1 mm).

    Parameters
    ----------
    camera : Camera or None
        Calibrated camera (not used by the DLT).
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.
    ids : sequence of str, optional
    method : {"collinearity", "dlt"}
    threshold : float, optional
        Inlier threshold on |v| of a GCP, mm (default 20 * sigma0_prior).
    max_trials : int
        Largest number of minimal sets fitted.
    seed : int
        Seed of the random sampling (used only when not exhaustive).
    sigma0_prior : float
        A-priori sigma of an image coordinate, mm.
    planarity_tol : float
        DLT only, see :func:`dlt_resection`.
    **kwargs
        Passed to the final :func:`space_resection`.

    Returns
    -------
    RansacResection

    Raises
    ------
    InsufficientControlError
        Fewer GCPs than a minimal set plus one.
    GeometryError
        No minimal set found a consensus of more than its own points.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0, 0, 152.0)
    >>> truth = Photo(cam, 1, -2, 180, 1000, 1000, 1500, unit="deg")
    >>> ground = np.array([[x, y, 100 + (x * y) % 97] for x in (400, 1000, 1600) for y in (400, 1000, 1600)])
    >>> xy = collinearity(truth, ground)
    >>> xy[2] += [0.3, -0.2]             # point "3" is wrong
    >>> r = ransac_resection(cam, xy, ground)
    >>> r.outliers, r.exhaustive
    (['3'], True)
    """
    if method not in ("collinearity", "dlt"):
        raise InputError(f"method must be 'collinearity' or 'dlt', got {method!r}")
    if method == "collinearity":
        _check_camera(camera)
    xy, g, ids = _gcps(xy, ground, ids, method)
    k = MIN_POINTS[method]
    n = len(xy)
    if n < k + 1:
        raise InsufficientControlError(
            f"RANSAC with the {method} model needs at least {k + 1} GCPs (a minimal "
            f"set of {k} and one to check it), got {n}"
        )
    thr = 20 * sigma0_prior if threshold is None else float(threshold)
    if not thr > 0 or int(max_trials) < 1:
        raise InputError("threshold must be positive and max_trials at least 1")
    total = math.comb(n, k)
    exhaustive = total <= int(max_trials)
    if exhaustive:
        samples = list(itertools.combinations(range(n), k))
    else:
        rng = np.random.default_rng(seed)
        samples = [tuple(sorted(rng.choice(n, size=k, replace=False).tolist())) for _ in range(int(max_trials))]
    opts = dict(planarity_tol=planarity_tol)
    best, trials = None, 0
    for s in samples:
        idx = list(s)
        try:
            norms = _minimal_fit(method, camera, xy[idx], g[idx], [ids[i] for i in idx], opts)
        except PhotolibError:
            continue
        trials += 1
        res = norms(xy, g)
        inl = res <= thr
        score = (int(inl.sum()), -float(np.sum(np.minimum(res, thr) ** 2)))
        if best is None or score > best[0]:
            best = (score, s, inl)
    if best is None or best[0][0] <= k:
        raise GeometryError(
            f"RANSAC found no consensus: no minimal set of {k} GCPs agrees with any other GCP "
            f"within {thr:g} mm; check the GCPs, the camera, or raise the threshold"
        )
    _, s, inl = best
    idx = np.flatnonzero(inl)
    sub_ids = [ids[i] for i in idx]
    if method == "dlt":
        if len(idx) < MIN_POINTS["dlt"]:  # pragma: no cover - consensus > k implies >= 7
            raise InsufficientControlError("too few inliers for the DLT")
        final = dlt_resection(xy[idx], g[idx], ids=sub_ids, planarity_tol=planarity_tol)
        norms_all = np.linalg.norm(dlt_projection(final.params, g) - xy, axis=1)
    else:
        final = space_resection(camera, xy[idx], g[idx], ids=sub_ids, sigma0_prior=sigma0_prior, **kwargs)
        norms_all = np.linalg.norm(collinearity(final.photo, g, check=False) - xy, axis=1)
    return RansacResection(
        resection=final,
        method=method,
        inliers=inl,
        outliers=[ids[i] for i in np.flatnonzero(~inl)],
        best_sample=tuple(ids[i] for i in s),
        residual_norms=norms_all,
        threshold=thr,
        trials=trials,
        exhaustive=exhaustive,
        seed=int(seed),
        point_ids=ids,
    )


# ----------------------------------------------------------------------------- comparison


@dataclass
class OrientationComparison:
    """Result of :func:`compare_orientation` (estimated minus reference).

    Attributes
    ----------
    angle_difference_deg : ndarray, shape (3,)
        omega, phi, kappa differences, degrees, each in [-180, 180).
    rotation_angle_deg : float
        Angle of the rotation M_est M_ref^T, degrees: the attitude difference as one number.
    centre_difference : ndarray, shape (3,)
        X0, Y0, Z0 differences, m.
    centre_distance : float
        |centre_difference|, m.
    image_difference : ndarray, shape (K, 2) or None
        Image coordinates of the check points under the estimate minus under the reference, mm.
    image_rms, image_max : float
        RMS (per coordinate) and largest |image difference|, mm (NaN without check points).
    """

    angle_difference_deg: np.ndarray
    rotation_angle_deg: float
    centre_difference: np.ndarray
    centre_distance: float
    image_difference: np.ndarray
    image_rms: float
    image_max: float

    @property
    def angle_difference_rad(self):
        """omega, phi, kappa differences, rad."""
        return np.radians(self.angle_difference_deg)


def compare_orientation(estimated, reference, *, check_points=None):
    """Compare an estimated exterior orientation with a reference (true) one.

    Parameters
    ----------
    estimated, reference : Photo, SpaceResection or DltDecomposition
        Orientations (objects with a ``photo`` are reduced to it; a decomposition keeps its own camera).
    check_points : array_like, shape (K, 3), optional
        Ground points at which to compare the projections, m.

    Returns
    -------
    OrientationComparison

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> cam = Camera(0, 0, 152.0)
    >>> a = Photo(cam, 0.01, 0, 179.99, 1000, 1000, 1500, unit="deg")
    >>> b = Photo(cam, 0, 0, -179.99, 1000.3, 1000, 1500.4, unit="deg")
    >>> c = compare_orientation(a, b, check_points=[[1000, 1000, 100]])
    >>> print(np.round(c.angle_difference_deg, 4), round(c.centre_distance, 3))
    [ 0.01  0.   -0.02] 0.5
    """
    pa, pb = _as_photo(estimated, "estimated"), _as_photo(reference, "reference")
    ang = np.degrees(_wrap(np.array([pa.omega - pb.omega, pa.phi - pb.phi, pa.kappa - pb.kappa])))
    Rd = pa.M @ pb.M.T
    rot = math.degrees(math.acos(float(np.clip((np.trace(Rd) - 1) / 2, -1.0, 1.0))))
    dc = pa.centre - pb.centre
    diff, rms, mx = None, float("nan"), float("nan")
    if check_points is not None:
        cp = _array(check_points, 3, "check points")
        diff = collinearity(pa, cp, check=False) - collinearity(pb, cp, check=False)
        rms = float(np.sqrt(np.mean(diff**2)))
        mx = float(np.hypot(diff[:, 0], diff[:, 1]).max())
    return OrientationComparison(
        angle_difference_deg=ang,
        rotation_angle_deg=rot,
        centre_difference=dc,
        centre_distance=float(np.linalg.norm(dc)),
        image_difference=diff,
        image_rms=rms,
        image_max=mx,
    )


def _as_photo(obj, what):
    if isinstance(obj, Photo):
        return obj
    if isinstance(obj, DltDecomposition):
        return obj.photo()
    if isinstance(getattr(obj, "photo", None), Photo):
        return obj.photo
    raise InputError(
        f"{what} orientation must be a Photo, a SpaceResection or a DltDecomposition, got {type(obj).__name__}"
    )
