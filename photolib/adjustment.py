"""Least-squares building blocks shared by the intersection and resection methods.

Many small problems (one per ground point) are solved at once: normal matrices of shape
(N, u, u), right-hand sides (N, u). After the adjustment, every method reports the same
statistics (:class:`AdjustmentStatistics`: residuals, sigma0, covariance, redundancy numbers,
Baarda's w-test), computed once by :func:`adjustment_statistics`.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ._checks import positive_numbers
from .errors import InputError

__all__ = [
    "image_observations",
    "largest_ray_angles",
    "observation_weights",
    "normal_equations",
    "hadamard_ratio",
    "solve_normal_equations",
    "symmetric_3x3_cofactors",
    "symmetric_3x3_solution",
    "symmetric_3x3_eigenvalues",
    "solve_symmetric_3x3",
    "invert_symmetric_3x3",
    "w_critical",
    "baarda_w_test",
    "data_snooping_suspect",
    "Statistics",
    "adjustment_statistics",
    "AdjustmentStatistics",
    "SINGULAR_RATIO",
    "DEFAULT_SIGMA0_MM",
    "MIN_INTERSECTION_ANGLE_DEG",
]

#: A-priori standard deviation of an image coordinate of unit weight, mm (5 micrometres).
DEFAULT_SIGMA0_MM = 0.005

#: Normal matrices whose Hadamard ratio det(N) / prod(diag N) is below this count as singular.
SINGULAR_RATIO = 1e-12

#: Rays meeting at less than this angle (degrees) are treated as parallel.
MIN_INTERSECTION_ANGLE_DEG = 0.1


def normal_equations(A: np.ndarray, l: np.ndarray, weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Normal matrix A^T P A and right-hand side A^T P l of many small systems.

    Parameters
    ----------
    A : ndarray, shape (N, m, u)
        Design matrices.
    l : ndarray, shape (N, m)
        Observations or misclosures.
    weights : ndarray, shape (m,), optional
        Diagonal weights, the same for every system (default 1).

    Returns
    -------
    N : ndarray, shape (N, u, u)
    b : ndarray, shape (N, u)
    """
    Aw = A if weights is None else A * weights[:, None]
    At = np.swapaxes(Aw, 1, 2)
    return At @ A, (At @ l[..., None])[..., 0]


def hadamard_ratio(N: np.ndarray) -> np.ndarray:
    """det(N) / prod(diag(N)) of symmetric positive semi-definite matrices, shape (...,).

    1 for a diagonal matrix, 0 for a singular one; unlike the determinant it does not
    depend on the units of the unknowns, and it is much cheaper than a condition number.
    """
    d = np.einsum("...ii->...i", N)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.linalg.det(N) / np.prod(d, axis=-1)
    return np.where(np.isfinite(r), r, 0.0)


def solve_normal_equations(N: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve N x = b for many systems; singular ones are flagged, not solved.

    Parameters
    ----------
    N : ndarray, shape (M, u, u)
    b : ndarray, shape (M, u)

    Returns
    -------
    x : ndarray, shape (M, u)
        Solutions; NaN where ``singular``.
    singular : ndarray of bool, shape (M,)
        Systems whose Hadamard ratio is below :data:`SINGULAR_RATIO`.
    """
    singular = hadamard_ratio(N) < SINGULAR_RATIO
    x = np.full(b.shape, np.nan)
    ok = ~singular
    if np.any(ok):
        x[ok] = np.linalg.solve(N[ok], b[ok][..., None])[..., 0]
    return x, singular


def symmetric_3x3_cofactors(
    n00: np.ndarray, n01: np.ndarray, n02: np.ndarray, n11: np.ndarray, n12: np.ndarray, n22: np.ndarray
) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
    """Cofactors, determinants and the singular mask of many symmetric 3 x 3 matrices given element by element.

    The inverse of each matrix is ``c / det`` (upper triangle c00, c01, c02, c11, c12, c22). A matrix
    counts as singular when its Hadamard ratio det / (n00 n11 n22) is below :data:`SINGULAR_RATIO`
    (or not a number).

    Returns
    -------
    c : tuple of 6 ndarrays, shape (M,)
    det : ndarray, shape (M,)
    singular : ndarray of bool, shape (M,)
    """
    c00 = n11 * n22 - n12 * n12
    c01 = n02 * n12 - n01 * n22
    c02 = n01 * n12 - n02 * n11
    det = n00 * c00 + n01 * c01 + n02 * c02
    c11 = n00 * n22 - n02 * n02
    c12 = n01 * n02 - n00 * n12
    c22 = n00 * n11 - n01 * n01
    with np.errstate(divide="ignore", invalid="ignore"):
        singular = ~(det / (n00 * n11 * n22) >= SINGULAR_RATIO)
    return (c00, c01, c02, c11, c12, c22), det, singular


#: Matrices with 1 - |r| below this (two eigenvalues within ~0.1 % of each other) are solved by LAPACK.
_NEARLY_EQUAL = 1e-6


def symmetric_3x3_eigenvalues(
    n00: np.ndarray, n01: np.ndarray, n02: np.ndarray, n11: np.ndarray, n12: np.ndarray, n22: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues of many symmetric 3 x 3 matrices given element by element, in closed form.

    The trigonometric solution of the characteristic cubic (O. K. Smith, 1961): with q = tr(N) / 3,
    p = sqrt(tr((N - qI)^2) / 6) and r = det((N - qI) / p) / 2, the eigenvalues are
    q + 2p cos(acos(r) / 3 + 2 pi k / 3). Near |r| = 1 (two eigenvalues nearly equal) the arc
    cosine would amplify rounding to about 1e-8 of the largest eigenvalue, so those few matrices
    go to LAPACK (:func:`numpy.linalg.eigvalsh`); elsewhere the error is a few units of the largest
    eigenvalue's last digits, as LAPACK's, at a fraction of its time on millions of matrices.

    Parameters
    ----------
    n00, n01, n02, n11, n12, n22 : ndarray, shape (M,)
        The upper triangle of each matrix.

    Returns
    -------
    smallest, middle, largest : ndarray, shape (M,)

    Examples
    --------
    >>> lo, mid, hi = symmetric_3x3_eigenvalues(*(np.array([v]) for v in (2.0, 1.0, 0.0, 2.0, 0.0, 5.0)))
    >>> print(lo, mid, hi)
    [1.] [3.] [5.]
    """
    q = (n00 + n11 + n22) / 3.0
    d00, d11, d22 = n00 - q, n11 - q, n22 - q
    off = n01 * n01 + n02 * n02 + n12 * n12
    p = np.sqrt((d00 * d00 + d11 * d11 + d22 * d22 + 2.0 * off) / 6.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        det = d00 * (d11 * d22 - n12 * n12) - n01 * (n01 * d22 - n12 * n02) + n02 * (n01 * n12 - d11 * n02)
        r = np.where(p > 0, det / (2.0 * p**3), 0.0)
    angle = np.arccos(np.clip(r, -1.0, 1.0)) / 3.0
    largest = q + 2.0 * p * np.cos(angle)
    smallest = q + 2.0 * p * np.cos(angle + 2.0 * np.pi / 3.0)
    middle = 3.0 * q - largest - smallest
    near = np.flatnonzero(~(np.abs(r) < 1.0 - _NEARLY_EQUAL))
    if near.size:
        N = np.stack([n00, n01, n02, n01, n11, n12, n02, n12, n22], axis=-1)[near].reshape(-1, 3, 3)
        ev = np.linalg.eigvalsh(np.nan_to_num(N))
        ev[~np.isfinite(N).all(axis=(1, 2))] = np.nan
        smallest[near], middle[near], largest[near] = ev.T
    return smallest, middle, largest


def symmetric_3x3_solution(
    n6: Sequence[np.ndarray], b3: Sequence[np.ndarray]
) -> tuple[list[np.ndarray], tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
    """Solutions of many symmetric 3 x 3 systems (Cramer's rule), with what their inverses need.

    Parameters
    ----------
    n6 : sequence of 6 ndarrays, shape (M,)
        The upper triangle n00, n01, n02, n11, n12, n22 of each normal matrix.
    b3 : sequence of 3 ndarrays, shape (M,)
        The right-hand sides.

    Returns
    -------
    x : list of 3 ndarrays, shape (M,)
        The solution, component by component; NaN where ``singular``.
    c : tuple of 6 ndarrays
        The cofactors (:func:`symmetric_3x3_cofactors`).
    inv_det : ndarray, shape (M,)
        1 / det: the inverse of each matrix is ``c * inv_det``.
    singular : ndarray of bool, shape (M,)
    """
    c, det, singular = symmetric_3x3_cofactors(*n6)
    c00, c01, c02, c11, c12, c22 = c
    b0, b1, b2 = b3
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        x = [
            (c00 * b0 + c01 * b1 + c02 * b2) * inv,
            (c01 * b0 + c11 * b1 + c12 * b2) * inv,
            (c02 * b0 + c12 * b1 + c22 * b2) * inv,
        ]
    if singular.any():
        for xi in x:
            xi[singular] = np.nan
    return x, c, inv, singular


def solve_symmetric_3x3(
    n00: np.ndarray,
    n01: np.ndarray,
    n02: np.ndarray,
    n11: np.ndarray,
    n12: np.ndarray,
    n22: np.ndarray,
    b0: np.ndarray,
    b1: np.ndarray,
    b2: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Solve many symmetric 3 x 3 systems given element by element (Cramer's rule).

    Parameters
    ----------
    n00, n01, n02, n11, n12, n22 : ndarray, shape (M,)
        The upper triangle of each normal matrix.
    b0, b1, b2 : ndarray, shape (M,)
        The right-hand sides.

    Returns
    -------
    x : ndarray, shape (M, 3)
        Solutions; NaN where ``singular``.
    singular : ndarray of bool, shape (M,)
        Systems whose Hadamard ratio det / (n00 n11 n22) is below :data:`SINGULAR_RATIO`.

    Examples
    --------
    >>> x, s = solve_symmetric_3x3(*[np.array([v]) for v in (4.0, 1, 0, 3, 0, 2, 5, 4, 2)])
    >>> print(x.round(6).tolist(), s.tolist())
    [[1.0, 1.0, 1.0]] [False]
    """
    x, _, _, singular = symmetric_3x3_solution((n00, n01, n02, n11, n12, n22), (b0, b1, b2))
    return np.stack(x, axis=-1), singular


def invert_symmetric_3x3(
    n00: np.ndarray, n01: np.ndarray, n02: np.ndarray, n11: np.ndarray, n12: np.ndarray, n22: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Inverses of many symmetric 3 x 3 matrices given element by element.

    Parameters
    ----------
    n00, n01, n02, n11, n12, n22 : ndarray, shape (M,)
        The upper triangle of each matrix.

    Returns
    -------
    q00, q01, q02, q11, q12, q22 : ndarray, shape (M,)
        The upper triangle of each inverse (NaN where the matrix is singular).

    Examples
    --------
    >>> q = invert_symmetric_3x3(*[np.array([v]) for v in (2.0, 0, 0, 4, 0, 8)])
    >>> print([float(v[0]) for v in q])
    [0.5, 0.0, 0.0, 0.25, 0.0, 0.125]
    """
    c, det, singular = symmetric_3x3_cofactors(n00, n01, n02, n11, n12, n22)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(singular, np.nan, 1.0 / det)
    return tuple(ci * inv for ci in c)


@functools.lru_cache(maxsize=64)
def w_critical(alpha: float) -> float:
    """Critical value of Baarda's w-test: the two-sided standard-normal quantile at ``alpha``.

    Computed once per ``alpha`` (the first call also imports :mod:`scipy.stats`).

    Examples
    --------
    >>> print(f"{w_critical(0.001):.2f}")
    3.29
    """
    from scipy import stats

    return float(stats.norm.ppf(1 - alpha / 2))


def baarda_w_test(
    v: np.ndarray, qvv: np.ndarray, weights: np.ndarray, sigma0_prior: float
) -> tuple[np.ndarray, np.ndarray]:
    """Baarda's w-statistics and the redundancy numbers of observations.

    w_i = v_i / (sigma0_prior sqrt(q_vv,ii)),  r_i = q_vv,ii p_i (the share of a blunder in
    observation i that shows in its own residual; the r_i sum to the redundancy).

    Parameters
    ----------
    v : ndarray, shape (..., m)
        Residuals, mm.
    qvv : ndarray, shape (..., m)
        Diagonal of the residuals' cofactor matrix, 1/p_i - (A Q A^T)_ii, mm^2.
    weights : ndarray, shape (m,) or (..., m)
        Weights p_i of the observations.
    sigma0_prior : float
        A-priori standard deviation of unit weight, mm.

    Returns
    -------
    w : ndarray, shape (..., m)
        NaN where r_i < 1e-6 (an uncontrolled observation: its blunder cannot be seen).
    r : ndarray, shape (..., m)
        Redundancy numbers.
    """
    r = qvv * weights
    s = np.sqrt(np.maximum(qvv, 0.0))
    s *= sigma0_prior
    with np.errstate(divide="ignore", invalid="ignore"):
        w = v / s
    uncontrolled = r < 1e-6
    if uncontrolled.any():
        w[uncontrolled] = np.nan
    return w, r


def data_snooping_suspect(w: np.ndarray, critical: float) -> np.ndarray:
    """Index of the observation with the largest |w| above ``critical`` in each row, else -1.

    Parameters
    ----------
    w : ndarray, shape (..., m)
        w-statistics (NaN for uncontrolled observations).
    critical : float

    Returns
    -------
    ndarray of int, shape (...)
    """
    a = np.abs(np.where(np.isfinite(w), w, -np.inf))
    k = np.argmax(a, axis=-1)
    top = np.take_along_axis(a, k[..., None], axis=-1)[..., 0]
    return np.where(top > critical, k, -1)


def observation_weights(weights: npt.ArrayLike | None, n: int, *, per: str = "photo") -> np.ndarray:
    """Weights of the 2n image coordinates of n photos (or GCPs), x and y alternating.

    Parameters
    ----------
    weights : array_like, shape (n,) or (n, 2), or None
        One relative weight per photo (used for x and y), or one per coordinate; None gives 1.
    n : int
    per : str
        What the n entries are, for the error message.

    Returns
    -------
    ndarray, shape (2n,)

    Raises
    ------
    InputError
        For a wrong shape or a weight that is not a positive finite number.
    """
    if weights is None:
        return np.ones(2 * n)
    w = np.asarray(weights, dtype=float)
    if w.shape == (n,):
        w = np.repeat(w, 2)
    elif w.shape == (n, 2):
        w = w.ravel()
    else:
        raise InputError(f"weights must have shape ({n},) (one per {per}) or ({n}, 2) (x and y), got {w.shape}")
    return positive_numbers(w, "image weights")


def image_observations(xy: npt.ArrayLike, n: int) -> np.ndarray:
    """Check and shape the image coordinates of N points in n photos.

    Parameters
    ----------
    xy : array_like, shape (N, n, 2) or (n, 2)
        Image coordinates, mm.
    n : int
        Number of photos.

    Returns
    -------
    ndarray, shape (N, n, 2)

    Raises
    ------
    InputError
        Non-numeric values, a wrong shape, NaN or infinity.
    """
    try:
        xy = np.asarray(xy, dtype=float)
    except (TypeError, ValueError):
        raise InputError("image coordinates must be numeric") from None
    if xy.ndim == 2:
        xy = xy[None]
    if xy.ndim != 3 or xy.shape[1:] != (n, 2):
        raise InputError(f"image coordinates must have shape (N, {n}, 2) or ({n}, 2) for {n} photos, got {xy.shape}")
    if not np.all(np.isfinite(xy)):
        raise InputError("image coordinates contain NaN or infinite values")
    return xy


def largest_ray_angles(directions: list) -> tuple[np.ndarray, np.ndarray]:
    """Largest angle between any two rays of each point: as rays and as lines.

    The guard against (nearly) parallel rays of every space intersection uses the angle between
    the rays *as lines*, min(theta, 180 deg - theta): rays meeting at 179.98 deg (cameras on opposite
    sides, looking at each other) are as parallel as rays meeting at 0.02 deg, and a method that
    does not know the direction of its rays (the DLT) sees only the lines.

    Parameters
    ----------
    directions : list of (dx, dy, dz), one per photo
        Unit ray directions, each component an array of shape (N,).

    Returns
    -------
    rays : ndarray, shape (N,)
        Largest angle between two rays, degrees in [0, 180].
    lines : ndarray, shape (N,)
        Largest angle between two of the lines, degrees in [0, 90].

    Examples
    --------
    >>> up, down, tilted = ([np.array([v]) for v in d] for d in ((0, 0, 1), (0, 0, -1), (0, 0.6, -0.8)))
    >>> rays, lines = largest_ray_angles([up, down])
    >>> print(rays.round(6), lines.round(6))
    [180.] [0.]
    >>> rays, lines = largest_ray_angles([up, down, tilted])
    >>> print(rays.round(4), lines.round(4))
    [180.] [36.8699]
    """
    rays = np.zeros(np.shape(directions[0][0]))
    lines = np.zeros_like(rays)
    for i in range(len(directions)):
        for j in range(i + 1, len(directions)):
            a, b = directions[i], directions[j]
            theta = np.arccos(np.clip(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], -1.0, 1.0))
            np.maximum(rays, theta, out=rays)
            np.maximum(lines, np.minimum(theta, np.pi - theta), out=lines)
    return np.degrees(rays), np.degrees(lines)


class Statistics(NamedTuple):
    """What :func:`adjustment_statistics` returns for M adjustments (leading axis M)."""

    sigma0: np.ndarray
    covariance: np.ndarray
    sigma: np.ndarray
    redundancy_numbers: np.ndarray
    w: np.ndarray
    w_critical: float
    suspect: np.ndarray


def adjustment_statistics(
    v: np.ndarray,
    weights: np.ndarray,
    cofactor: np.ndarray,
    qvv: np.ndarray,
    redundancy: int,
    sigma0_prior: float,
    alpha: float,
) -> Statistics:
    """The a-posteriori statistics of M least-squares adjustments with the same redundancy r.

    sigma0 = sqrt(v^T P v / r) (NaN for r = 0), covariance = sigma0^2 Q (the a-priori sigma0 for
    r = 0), sigma = sqrt(diag(covariance)), Baarda's w and the redundancy numbers
    (:func:`baarda_w_test`), and the index of the suspected observation (:func:`data_snooping_suspect`,
    only for r >= 2: with r = 1 a blunder cannot be localised).

    Parameters
    ----------
    v : ndarray, shape (M, m)
        Residuals, mm.
    weights : ndarray, shape (m,) or (M, m)
        Weights p_i of the observations.
    cofactor : ndarray, shape (M, u, u)
        Q = (A^T P A)^-1.
    qvv : ndarray, shape (M, m)
        Diagonal of the residuals' cofactor matrix, 1/p_i - (A Q A^T)_ii.
    redundancy : int
        m - u.
    sigma0_prior : float
        A-priori standard deviation of unit weight, mm.
    alpha : float
        Significance level of each w-test.

    Returns
    -------
    Statistics
        ``sigma0`` (M,), ``covariance`` (M, u, u), ``sigma`` (M, u), ``redundancy_numbers`` and ``w``
        (M, m), ``w_critical`` (float), ``suspect`` (M,) the observation index or -1.

    Examples
    --------
    The mean of three observations 1.0, 1.2, 0.8 mm (one unknown, A = (1, 1, 1), r = 2):

    >>> v = np.array([[0.0, -0.2, 0.2]])
    >>> s = adjustment_statistics(v, np.ones(3), np.full((1, 1, 1), 1 / 3), np.full((1, 3), 2 / 3), 2, 0.2, 0.001)
    >>> print(np.round(s.sigma0, 6), np.round(s.sigma, 6), np.round(s.w, 4), s.suspect)
    [0.2] [[0.11547]] [[ 0.     -1.2247  1.2247]] [-1]
    """
    vpv = np.einsum("...i,...i,...i->...", v, v, np.broadcast_to(weights, v.shape))
    if redundancy > 0:
        s0 = np.sqrt(vpv / redundancy)
        scale = s0
    else:
        s0 = np.full(vpv.shape, np.nan)
        scale = np.full(vpv.shape, float(sigma0_prior))
    cov = scale[..., None, None] ** 2 * cofactor
    w, rnum = baarda_w_test(v, qvv, weights, sigma0_prior)
    crit = w_critical(alpha)
    suspect = data_snooping_suspect(w, crit) if redundancy >= 2 else np.full(vpv.shape, -1)
    return Statistics(
        sigma0=s0,
        covariance=cov,
        sigma=np.sqrt(np.einsum("...ii->...i", cov)),
        redundancy_numbers=rnum,
        w=w,
        w_critical=crit,
        suspect=suspect,
    )


@dataclass(kw_only=True)
class AdjustmentStatistics:
    """Precision and blunder statistics of a least-squares adjustment of image coordinates.

    The common part of :class:`~photolib.resection.SpaceResection` (one adjustment: scalars and
    (6, 6) matrices) and :class:`~photolib.intersection.CollinearityIntersection` (one adjustment per
    point: a leading axis of N points); each documents the shapes of its own fields.

    Attributes
    ----------
    residuals : ndarray
        v = computed - observed image coordinates, mm.
    redundancy : int
        Observations minus unknowns.
    sigma0 : float or ndarray
        A-posteriori standard deviation of unit weight sqrt(v^T P v / r), mm.
    sigma0_prior : float
        A-priori standard deviation of unit weight, mm (used by the w-test).
    cofactor : ndarray, shape (..., u, u)
        (A^T P A)^-1.
    covariance : ndarray, shape (..., u, u)
        sigma0^2 (A^T P A)^-1.
    sigma : ndarray, shape (..., u)
        Standard deviations of the unknowns from ``covariance``.
    redundancy_numbers : ndarray
        r_i = (Q_vv P)_ii, summing to the redundancy; near 0 means an uncontrolled observation.
    w : ndarray
        Baarda's w-test statistic v_i / (sigma0_prior sqrt(q_vv,ii)); NaN where r_i ~ 0.
    w_critical : float
        Critical value of |w| (two-sided normal quantile at ``alpha``).
    suspect : object
        The observation(s) with the largest |w| above the critical value, or None.
    """

    residuals: np.ndarray
    redundancy: int
    sigma0: Any
    sigma0_prior: float
    cofactor: np.ndarray
    covariance: np.ndarray
    sigma: np.ndarray
    redundancy_numbers: np.ndarray
    w: np.ndarray
    w_critical: float
    suspect: Any

    @property
    def correlation(self) -> np.ndarray:
        """Correlation matrix of the unknowns from ``cofactor``, shape (..., u, u)."""
        s = np.sqrt(np.einsum("...ii->...i", self.cofactor))
        return self.cofactor / (s[..., :, None] * s[..., None, :])
