"""Direct linear transformation (DLT) and space intersection with it (lecture 5, section 2).

The DLT writes the central projection with 11 parameters,

    x = (L1 X + L2 Y + L3 Z + L4) / (L9 X + L10 Y + L11 Z + 1)
    y = (L5 X + L6 Y + L7 Z + L8) / (L9 X + L10 Y + L11 Z + 1),

i.e. a 3 x 4 matrix P = [[L1 L2 L3 L4], [L5 L6 L7 L8], [L9 L10 L11 1]] acting on
homogeneous ground coordinates.  Multiplying out the denominator gives two equations
that are *linear* in (X, Y, Z) for every photo a point is seen in:

    (L1 - L9 x) X + (L2 - L10 x) Y + (L3 - L11 x) Z = x - L4
    (L5 - L9 y) X + (L6 - L10 y) Y + (L7 - L11 y) Z = y - L8

Stacked for n photos they form the lecture's system A X = L (2n x 3), solved by
least squares X = (A^T A)^-1 A^T L with no initial values.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ._blocks import block_map, block_starts
from ._checks import instance_of
from .adjustment import (
    MIN_INTERSECTION_ANGLE_DEG,
    image_observations,
    largest_ray_angles,
    solve_symmetric_3x3,
    symmetric_3x3_eigenvalues,
)
from .errors import InputError, ParallelRaysError, SingularSystemError
from .orientation import Photo

__all__ = [
    "DltParameters",
    "dlt_from_orientation",
    "dlt_projection",
    "dlt_design_matrix",
    "DltIntersection",
    "dlt_intersection",
    "normalization_2d",
    "normalization_3d",
]

#: Points solved together (cache-friendly temporaries).
CHUNK = 16384


@dataclass(frozen=True)
class DltParameters:
    """The 11 DLT parameters of one photo.

    Attributes
    ----------
    L : ndarray, shape (11,)
        L1 ... L11. With image coordinates in mm and ground in m, L1-L3 and L5-L7 are in
        mm/m, L4 and L8 in mm, L9-L11 in 1/m.
    name : str
        Photo id.
    """

    L: np.ndarray
    name: str = "photo"
    matrix: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        L = np.asarray(self.L, dtype=float)
        if L.shape != (11,):
            raise InputError(f"DLT parameters must be 11 numbers L1..L11, got shape {L.shape}")
        if not np.all(np.isfinite(L)):
            raise InputError(f"DLT parameters of photo {self.name!r} contain NaN or infinity")
        L.setflags(write=False)
        object.__setattr__(self, "L", L)
        P = np.append(L, 1.0).reshape(3, 4)
        P.setflags(write=False)
        object.__setattr__(self, "matrix", P)

    @classmethod
    def from_matrix(cls, P: npt.ArrayLike, name: str = "photo") -> DltParameters:
        """From a 3 x 4 projection matrix (scaled so that P[2, 3] = 1)."""
        P = np.asarray(P, dtype=float)
        if P.shape != (3, 4):
            raise InputError(f"a DLT matrix must be 3 x 4, got {P.shape}")
        if abs(P[2, 3]) < 1e-12 * np.abs(P).max():
            raise InputError(
                "the DLT matrix has P[2,3] = 0: the origin lies in the camera's principal "
                "plane; shift the ground coordinates"
            )
        return cls((P / P[2, 3]).ravel()[:11], name=name)

    @property
    def centre(self) -> np.ndarray:
        """Perspective centre implied by the parameters, m, shape (3,)."""
        H, p4 = self.matrix[:, :3], self.matrix[:, 3]
        return -np.linalg.solve(H, p4)

    def ray_direction(self, xy: npt.ArrayLike) -> np.ndarray:
        """Direction (unit, sign not fixed) of the image rays through ``xy`` (mm), shape (..., 3)."""
        xy = np.asarray(xy, dtype=float)
        h = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], axis=-1)
        d = np.linalg.solve(self.matrix[:, :3], h.reshape(-1, 3).T).T.reshape(h.shape)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)


def dlt_from_orientation(photo: Photo) -> DltParameters:
    """Convert interior and exterior orientation to the 11 DLT parameters.

    With D = m31 X0 + m32 Y0 + m33 Z0 (lecture 5 / chapter 4):

        L1 = (f m11 - x0 m31) / D     L2 = (f m12 - x0 m32) / D     L3 = (f m13 - x0 m33) / D
        L5 = (f m21 - y0 m31) / D     L6 = (f m22 - y0 m32) / D     L7 = (f m23 - y0 m33) / D
        L9 = -m31 / D                 L10 = -m32 / D                L11 = -m33 / D
        L4 = x0 - f (m11 X0 + m12 Y0 + m13 Z0) / D
        L8 = y0 - f (m21 X0 + m22 Y0 + m23 Z0) / D

    Parameters
    ----------
    photo : Photo
        Interior orientation in mm, perspective centre in m, angles of any unit.

    Returns
    -------
    DltParameters

    Raises
    ------
    InputError
        If D = 0 (the ground origin lies in the camera's principal plane), where the
        DLT normalised by L12 = 1 does not exist.

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> p1 = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> dlt = dlt_from_orientation(p1)
    >>> print(f"L1 = {dlt.L[0]:.4f}, L4 = {dlt.L[3]:.4f}, L9 = {dlt.L[8]:.9f}")
    L1 = 0.0930, L4 = -105.0332, L9 = -0.000032205
    """
    instance_of(photo, Photo)
    M, C, c = photo.M, photo.centre, photo.camera
    D = M[2] @ C
    if abs(D) < 1e-9 * np.linalg.norm(C) or D == 0:
        raise InputError(
            f"photo {photo.name!r}: the ground origin lies in the camera's principal plane "
            "(m31 X0 + m32 Y0 + m33 Z0 = 0), so the DLT with L12 = 1 does not exist; shift the ground origin"
        )
    row1 = (c.f * M[0] - c.x0 * M[2]) / D
    row2 = (c.f * M[1] - c.y0 * M[2]) / D
    row3 = -M[2] / D
    L4 = c.x0 - c.f * (M[0] @ C) / D
    L8 = c.y0 - c.f * (M[1] @ C) / D
    return DltParameters(np.concatenate([row1, [L4], row2, [L8], row3]), name=photo.name)


def dlt_projection(params: DltParameters, ground: npt.ArrayLike) -> np.ndarray:
    """Image coordinates of ground points by the DLT equations.

    Parameters
    ----------
    params : DltParameters
    ground : array_like, shape (..., 3)
        Ground points, m.

    Returns
    -------
    xy : ndarray, shape (..., 2)
        Image coordinates, mm.
    """
    g = np.asarray(ground, dtype=float)
    if g.shape[-1:] != (3,):
        raise InputError(f"ground points must have shape (..., 3), got {g.shape}")
    P = params.matrix
    X, Y, Z = g[..., 0], g[..., 1], g[..., 2]
    w = P[2, 0] * X + P[2, 1] * Y + P[2, 2] * Z + P[2, 3]
    x = (P[0, 0] * X + P[0, 1] * Y + P[0, 2] * Z + P[0, 3]) / w
    y = (P[1, 0] * X + P[1, 1] * Y + P[1, 2] * Z + P[1, 3]) / w
    return np.stack([x, y], axis=-1)


def dlt_design_matrix(
    params_list: Sequence[DltParameters | np.ndarray], xy: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The lecture's linear system A X = L for the DLT intersection.

    Parameters
    ----------
    params_list : sequence of DltParameters (or 3 x 4 arrays), length n
        For a general 3 x 4 matrix P the rows are P[0, :3] - x P[2, :3] with right-hand
        side x P[2, 3] - P[0, 3]; with P[2, 3] = 1 they are the lecture's rows.
    xy : ndarray, shape (N, n, 2)
        Image coordinates of N points in the n photos, mm.

    Returns
    -------
    A : ndarray, shape (N, 2n, 3)
        Rows (L1 - L9 x, L2 - L10 x, L3 - L11 x) and (L5 - L9 y, L6 - L10 y, L7 - L11 y),
        photo by photo (x row, then y row).
    L : ndarray, shape (N, 2n)
        x - L4 and y - L8.
    """
    P = np.stack([p.matrix if isinstance(p, DltParameters) else np.asarray(p, float) for p in params_list])
    x, y = xy[..., 0], xy[..., 1]  # (N, n)
    Ax = P[None, :, 0, :3] - P[None, :, 2, :3] * x[..., None]
    Ay = P[None, :, 1, :3] - P[None, :, 2, :3] * y[..., None]
    A = np.stack([Ax, Ay], axis=2).reshape(xy.shape[0], -1, 3)
    # general 3 x 4 form; with P[2, 3] = 1 (the lecture's L12 = 1) this is x - L4, y - L8
    Lx = x * P[None, :, 2, 3] - P[None, :, 0, 3]
    Ly = y * P[None, :, 2, 3] - P[None, :, 1, 3]
    L = np.stack([Lx, Ly], axis=2).reshape(xy.shape[0], -1)
    return A, L


def normalization_2d(points: npt.ArrayLike) -> np.ndarray:
    """Hartley's similarity normalisation of 2D points (centroid to 0, mean distance sqrt 2).

    Parameters
    ----------
    points : array_like, shape (N, 2)

    Returns
    -------
    T : ndarray, shape (3, 3)
        Homogeneous similarity with ``T @ [x, y, 1]`` the normalised point.
    """
    return _normalization(np.asarray(points, dtype=float), 2)


def normalization_3d(points: npt.ArrayLike) -> np.ndarray:
    """Hartley's similarity normalisation of 3D points (centroid to 0, mean distance sqrt 3).

    Parameters
    ----------
    points : array_like, shape (N, 3)

    Returns
    -------
    T : ndarray, shape (4, 4)
    """
    return _normalization(np.asarray(points, dtype=float), 3)


def _normalization(p: np.ndarray, k: int) -> np.ndarray:
    if p.ndim != 2 or p.shape[1] != k or p.shape[0] < 1:
        raise InputError(f"normalisation needs points of shape (N, {k}), got {p.shape}")
    c = p.mean(axis=0)
    d = np.linalg.norm(p - c, axis=1).mean()
    if not d > 0:
        raise InputError("cannot normalise coinciding points: their mean distance from the centroid is 0")
    s = np.sqrt(k) / d
    T = np.eye(k + 1)
    T[:k, :k] *= s
    T[:k, k] = -s * c
    return T


@dataclass
class DltIntersection:
    """Result of :func:`dlt_intersection`.

    Attributes
    ----------
    ground : ndarray, shape (N, 3)
        Intersected ground points, m.
    residuals : ndarray, shape (N, n, 2)
        v = DLT-projected minus observed image coordinates, mm (the same sign as the
        collinearity intersection's residuals).
    normalized : bool
        Whether coordinate normalisation was used.
    T_image : list of ndarray (3, 3) or None
        Image normalisations used, photo by photo.
    T_ground : ndarray (4, 4) or None
        Ground normalisation used.
    names : list of str
        Photo ids, in column order.
    intersection_angle : ndarray, shape (N,)
        Largest angle between two rays of each point as lines, degrees in [0, 90] (the DLT does not
        know which way a ray points; :func:`~photolib.adjustment.largest_ray_angles`).
    matrices : ndarray, shape (n, 3, 4)
        The projection matrices of the solved system (normalised ones if ``normalized``).
    observations : ndarray, shape (N, n, 2)
        The image coordinates of the solved system (normalised ones if ``normalized``).

    The lecture's system is available as the properties ``A`` (N, 2n, 3) and ``L`` (N, 2n),
    its normal matrix as ``normal_matrix`` and its condition as ``condition``; they are
    computed when asked for, so that a million points do not carry them along.
    """

    ground: np.ndarray
    residuals: np.ndarray
    normalized: bool
    T_image: list[np.ndarray] | None
    T_ground: np.ndarray | None
    names: list[str]
    intersection_angle: np.ndarray
    matrices: np.ndarray
    observations: np.ndarray

    @property
    def A(self) -> np.ndarray:
        """Design matrix of the lecture's system, shape (N, 2n, 3)."""
        return dlt_design_matrix(list(self.matrices), self.observations)[0]

    @property
    def L(self) -> np.ndarray:
        """Right-hand side of the lecture's system, shape (N, 2n)."""
        return dlt_design_matrix(list(self.matrices), self.observations)[1]

    @property
    def normal_matrix(self) -> np.ndarray:
        """A^T A, shape (N, 3, 3)."""
        A = self.A
        return np.swapaxes(A, 1, 2) @ A

    @property
    def condition(self) -> np.ndarray:
        """Condition number of A^T A per point, shape (N,): how well each system is posed; inf where the
        system is singular (its smallest eigenvalue not above the rounding error of the largest)."""
        n = len(self.observations)
        out = np.empty(n)

        def block(start: int) -> None:
            obs = self.observations[start : start + _CONDITION_BLOCK]
            n6 = [np.zeros(len(obs)) for _ in range(6)]
            for P, xy in zip(self.matrices, np.moveaxis(obs, 1, 0)):
                for row, coordinate in ((0, xy[:, 0]), (1, xy[:, 1])):  # this photo's rows of A, element by element
                    a = [P[row, i] - P[2, i] * coordinate for i in range(3)]
                    for k, (i, j) in enumerate(_UPPER):
                        n6[k] += a[i] * a[j]
            smallest, _, largest = symmetric_3x3_eigenvalues(*n6)
            singular = ~(smallest > 8 * np.finfo(float).eps * largest)
            with np.errstate(divide="ignore", invalid="ignore"):
                out[start : start + len(obs)] = np.where(singular, np.inf, largest / np.where(singular, 1.0, smallest))

        block_map(block, block_starts(n, _CONDITION_BLOCK))
        return out


#: Points per block of :attr:`DltIntersection.condition` (its temporaries stay in cache).
_CONDITION_BLOCK = 16384

#: The upper triangle of a symmetric 3 x 3 matrix, element by element.
_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def _max_ray_angle(params: list[DltParameters], xy: np.ndarray) -> np.ndarray:
    """Largest angle (degrees) between any two image rays of each point as lines (sign unknown), shape (N,)."""
    dirs = []
    for k, p in enumerate(params):
        Hi = np.linalg.inv(p.matrix[:, :3])  # ray direction through (x, y): H^-1 (x, y, 1)
        x, y = xy[:, k, 0], xy[:, k, 1]
        d = [Hi[i, 0] * x + Hi[i, 1] * y + Hi[i, 2] for i in range(3)]
        norm = np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
        dirs.append([c / norm for c in d])
    return largest_ray_angles(dirs)[1]


def _dlt_inputs(
    params_list: Sequence[DltParameters | Photo], xy: npt.ArrayLike
) -> tuple[list[DltParameters], np.ndarray]:
    """DLT parameters of >= 2 photos (photos converted) with distinct perspective centres, checked observations."""
    params = [dlt_from_orientation(p) if isinstance(p, Photo) else p for p in params_list]
    if len(params) < 2:
        raise InputError(f"intersection needs at least two photos, got {len(params)}")
    if not all(isinstance(p, DltParameters) for p in params):
        raise InputError("params_list must hold DltParameters or Photo objects")
    xy = image_observations(xy, len(params))
    centres = np.stack([p.centre for p in params])
    for i in range(len(params)):
        for j in range(i + 1, len(params)):
            if np.linalg.norm(centres[i] - centres[j]) < 1e-6 * (1 + np.abs(centres).max()):
                raise ParallelRaysError(
                    f"photos {params[i].name!r} and {params[j].name!r} have the same perspective "
                    "centre: their rays cannot intersect"
                )
    return params, xy


def _ray_angles(params: list[DltParameters], xy: np.ndarray, min_angle_deg: float) -> np.ndarray:
    """The intersection angle of every point (as lines), degrees; :class:`ParallelRaysError` below ``min_angle_deg``.

    The same guard as :func:`~photolib.intersection.collinearity_intersection`'s: the largest angle between
    the rays as lines (:func:`~photolib.adjustment.largest_ray_angles`).
    """
    angle = np.empty(xy.shape[0])
    for start in block_starts(xy.shape[0], CHUNK):
        angle[start : start + CHUNK] = _max_ray_angle(params, xy[start : start + CHUNK])
    small = angle < min_angle_deg
    if np.any(small):
        i = int(np.flatnonzero(small)[0])
        raise ParallelRaysError(
            f"{int(small.sum())} point(s) have (nearly) parallel rays: intersection angle "
            f"{angle[i]:.3g} deg at point index {i} (minimum {min_angle_deg} deg); "
            "use photos with a longer base or check the image coordinates"
        )
    return angle


def _image_normalization(pts: np.ndarray) -> np.ndarray:
    """Hartley's normalisation of one photo's image points; for a single point, centred and scaled by 1/100."""
    if pts.shape[0] >= 2 and np.ptp(pts, axis=0).max() > 0:
        return normalization_2d(pts)
    T = np.eye(3)  # a single point: centre on it, scale by the focal-plane size of the rays
    T[:2, 2] = -pts.mean(axis=0)
    T[:2] /= 100.0
    T[2, 2] = 1.0
    return T


def _normalized_system(
    params: list[DltParameters], xy: np.ndarray
) -> tuple[list[np.ndarray], np.ndarray, np.ndarray, np.ndarray]:
    """Image normalisations, the ground normalisation, the normalised matrices (n, 3, 4) and observations.

    The ground frame is centred on the perspective centres and scaled by their spread; the normalised
    matrices P' = T_img P T_ground^-1 keep their general form (scaled to unit norm): the centre of the
    normalised ground frame may lie in a principal plane, where L12 = 1 is impossible.
    """
    T_img = [_image_normalization(xy[:, k]) for k in range(len(params))]
    obs = np.empty_like(xy)
    for k, T in enumerate(T_img):
        h = np.concatenate([xy[:, k], np.ones((xy.shape[0], 1))], axis=1) @ T.T
        obs[:, k] = h[:, :2] / h[:, 2:]
    centres = np.stack([p.centre for p in params])
    spread = np.linalg.norm(centres - centres.mean(axis=0), axis=1).mean()
    T_gr = np.eye(4)
    s = np.sqrt(3) / spread
    T_gr[:3, :3] *= s
    T_gr[:3, 3] = -s * centres.mean(axis=0)
    Tg_inv = np.linalg.inv(T_gr)
    use = []
    for k, p in enumerate(params):
        Pn = T_img[k] @ p.matrix @ Tg_inv
        use.append(Pn / np.linalg.norm(Pn))
    return T_img, T_gr, np.stack(use), obs


def _solve_points(P: np.ndarray, obs: np.ndarray) -> np.ndarray:
    """The lecture's least-squares system of every point, chunk by chunk; singular systems raise."""
    sol = np.empty((obs.shape[0], 3))
    bad = np.zeros(obs.shape[0], dtype=bool)
    for start in block_starts(obs.shape[0], CHUNK):
        stop = start + CHUNK
        sol[start:stop], bad[start:stop] = _solve_lecture_system(P, obs[start:stop])
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise SingularSystemError(
            f"the DLT normal matrix of point index {i} is singular; the rays do not define a point"
        )
    return sol


def _dlt_residuals(params: list[DltParameters], ground: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """DLT-projected minus observed image coordinates, shape (N, n, 2), mm."""
    residuals = np.empty_like(xy)
    for start in block_starts(xy.shape[0], CHUNK):
        g = ground[start : start + CHUNK]
        for k, p in enumerate(params):
            residuals[start : start + CHUNK, k] = dlt_projection(p, g) - xy[start : start + CHUNK, k]
    return residuals


def dlt_intersection(
    params_list: Sequence[DltParameters | Photo],
    xy: npt.ArrayLike,
    *,
    normalize: bool = False,
    min_angle_deg: float = MIN_INTERSECTION_ANGLE_DEG,
) -> DltIntersection:
    """Space intersection with the DLT: the lecture's linear least-squares system.

    Parameters
    ----------
    params_list : sequence of DltParameters or Photo, length n >= 2
        DLT parameters of the photos (photos are converted by :func:`dlt_from_orientation`).
    xy : array_like, shape (N, n, 2) or (n, 2)
        Image coordinates of each point in each photo, mm.
    normalize : bool, default False
        Solve in normalised coordinates: each photo's image points are moved to their
        centroid and scaled to a mean distance of sqrt 2 (Hartley), the ground frame is
        centred on the perspective centres and scaled by their spread; the DLT matrices
        are transformed accordingly (P' = T_img P T_ground^-1, scaled to unit norm), the
        same linear system is solved for the normalised point, and the solution is
        de-normalised. The result then no longer depends on where the ground origin is.
    min_angle_deg : float
        Smallest acceptable intersection angle; below it the rays count as parallel.

    Returns
    -------
    DltIntersection

    Raises
    ------
    ParallelRaysError
        If a point's rays are (nearly) parallel.
    SingularSystemError
        If A^T A is numerically singular.

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> p1 = Photo(cam, 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> p2 = Photo(cam, 3.5, 2, 4.7, 1966, 904, 1590, unit="deg")
    >>> r = dlt_intersection([p1, p2], [[29.5181, 51.43756], [-65.8298, 50.25667]])
    >>> print(np.round(r.ground[0], 2))
    [1260. 1410.  210.]
    """
    params, xy = _dlt_inputs(params_list, xy)
    angle = _ray_angles(params, xy, min_angle_deg)
    if normalize:
        T_img, T_gr, P, obs = _normalized_system(params, xy)
        h = np.concatenate([_solve_points(P, obs), np.ones((xy.shape[0], 1))], axis=1) @ np.linalg.inv(T_gr).T
        ground = h[:, :3] / h[:, 3:]
    else:
        T_img, T_gr, P, obs = None, None, np.stack([p.matrix for p in params]), xy
        ground = _solve_points(P, obs)
    return DltIntersection(
        ground=ground,
        residuals=_dlt_residuals(params, ground, xy),
        normalized=normalize,
        T_image=T_img,
        T_ground=T_gr,
        names=[p.name for p in params],
        intersection_angle=angle,
        matrices=P,
        observations=obs,
    )


def _solve_lecture_system(P: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares solution of the lecture's system for a chunk of points.

    The normal equations (A^T A) X = A^T L are accumulated element by element from the
    rows (P[0, :3] - x P[2, :3]) . X = x P[2, 3] - P[0, 3] (and likewise for y), which is
    the same system as :func:`dlt_design_matrix` builds, without the (N, 2n, 3) arrays.

    Returns the solutions (M, 3) and a mask of singular systems (M,).
    """
    zero = np.zeros(xy.shape[0])
    n00, n01, n02, n11, n12, n22, b0, b1, b2 = (zero.copy() for _ in range(9))
    for k in range(P.shape[0]):
        p2 = P[k, 2]
        for row, obs in ((P[k, 0], xy[:, k, 0]), (P[k, 1], xy[:, k, 1])):
            a0 = row[0] - p2[0] * obs
            a1 = row[1] - p2[1] * obs
            a2 = row[2] - p2[2] * obs
            l = obs * p2[3] - row[3]
            n00 += a0 * a0
            n01 += a0 * a1
            n02 += a0 * a2
            n11 += a1 * a1
            n12 += a1 * a2
            n22 += a2 * a2
            b0 += a0 * l
            b1 += a1 * l
            b2 += a2 * l
    return solve_symmetric_3x3(n00, n01, n02, n11, n12, n22, b0, b1, b2)
