"""The DLT from ground control points, and its decomposition into interior and exterior orientation.

Exercise 5, part 3 of the lecture: when the exterior orientation of a photo is unknown, >= 6
non-coplanar ground control points (GCPs) fix the 11 DLT parameters (:func:`dlt_resection`). The DLT
needs no camera and no initial values; its parameters decompose into interior orientation (x0, y0, f
and two affine terms) and exterior orientation (:func:`decompose_dlt`), which give the initial
values of the collinearity resection (:func:`photolib.resection.dlt_initial_values`) or, with the
lecture's rectification, the rectified photo directly.

Conventions as in :mod:`photolib.dlt`: image coordinates in mm, ground coordinates in m, angles of
M = R3(kappa) R2(phi) R1(omega) in radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import linalg

from .dlt import DltParameters, dlt_projection, normalization_2d, normalization_3d
from .errors import CriticalConfigurationError, GeometryError, InputError
from .gcp import COLLINEAR_RATIO, gcp_arrays, require_not_collinear, spread_ratios
from .orientation import Camera, Photo
from .rotation import angles_from_matrix

__all__ = [
    "DLT_PLANARITY_TOL",
    "MIRRORED_AXES",
    "DltResection",
    "dlt_resection",
    "DltDecomposition",
    "decompose_dlt",
]

#: Default smallest height spread / horizontal spread of the GCPs the DLT accepts.
DLT_PLANARITY_TOL = 1e-3

#: How :meth:`DltResection.decompose` begins its message when the image axes are mirrored.
MIRRORED_AXES = "the DLT decomposes into a camera that sees the GCPs from behind"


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
    def condition(self) -> float:
        """Largest / second smallest singular value of ``A``: large means a weak configuration."""
        return float(self.singular_values[0] / self.singular_values[-2])

    @property
    def rms(self) -> float:
        """RMS image residual per coordinate, mm."""
        return float(np.sqrt(np.mean(self.residuals**2)))

    def decompose(self, name: str | None = None) -> DltDecomposition:
        """:func:`decompose_dlt` of the parameters, checked against the GCPs (they must be in front)."""
        d = decompose_dlt(self.params, name=name or self.params.name)
        q = (self.ground - d.centre) @ d.M[2]
        if np.all(q > 0):
            raise GeometryError(
                f"{MIRRORED_AXES}: the image axes are mirrored (left-handed image coordinates?); check the sign of x or y"
            )
        return d


def dlt_resection(
    xy: npt.ArrayLike,
    ground: npt.ArrayLike,
    *,
    ids: Sequence[object] | None = None,
    name: str = "photo",
    planarity_tol: float = DLT_PLANARITY_TOL,
) -> DltResection:
    """The 11 DLT parameters of a photo from >= 6 non-coplanar GCPs (no camera, no initial values).

    Each GCP gives the two equations of the lecture's DLT multiplied out,
    L1 X + L2 Y + L3 Z + L4 - x (L9 X + L10 Y + L11 Z + L12) = 0 (and the same for y with L5..L8),
    a homogeneous system A p = 0 in p = (L1 ... L12). Image and ground points are first normalised
    (:func:`~photolib.dlt.normalization_2d`, :func:`~photolib.dlt.normalization_3d`); p is the right
    singular vector of A for its smallest singular value (:func:`numpy.linalg.svd`), de-normalised
    (P = T_image^-1 P~ T_ground) and scaled to L12 = 1.

    Assumptions (checked): at least 6 GCPs; not collinear and not coplanar (the DLT of a plane is
    undetermined: use :func:`~photolib.resection.space_resection` with a calibrated camera, or
    :func:`~photolib.homography.projective_transformation`);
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
    xy, g, ids = gcp_arrays(xy, ground, ids, "dlt")
    s = spread_ratios(g)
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
    require_not_collinear(xy, "image points")
    Ti, Tg = normalization_2d(xy), normalization_3d(g)
    a = np.column_stack([xy, np.ones(len(xy))]) @ Ti.T
    Xn = np.column_stack([g, np.ones(len(g))]) @ Tg.T
    z = np.zeros_like(Xn)
    A = np.empty((2 * len(g), 12))
    A[0::2] = np.hstack([Xn, z, -a[:, :1] * Xn])
    A[1::2] = np.hstack([z, Xn, -a[:, 1:2] * Xn])
    _, sv, Vt = np.linalg.svd(A, full_matrices=False)  # (2N, 12) U, not the 2N x 2N one: O(N) memory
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
    def angles_deg(self) -> tuple[float, float, float]:
        """(omega, phi, kappa) in degrees."""
        return tuple(math.degrees(a) for a in (self.omega, self.phi, self.kappa))

    @property
    def camera(self) -> Camera:
        """The interior orientation as a :class:`Camera` (affinity and shear dropped)."""
        return Camera(self.x0, self.y0, self.f, name=f"{self.name} (DLT)")

    def photo(self, camera: Camera | None = None) -> Photo:
        """A :class:`Photo` with this exterior orientation and ``camera`` (default :attr:`camera`)."""
        return Photo(camera or self.camera, self.omega, self.phi, self.kappa, *self.centre, unit="rad", name=self.name)


def decompose_dlt(params: DltParameters | npt.ArrayLike, *, name: str | None = None) -> DltDecomposition:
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
