"""Batched least-squares building blocks shared by the intersection methods.

Many small problems (one per ground point) are solved at once: normal matrices of shape
(N, u, u), right-hand sides (N, u).
"""

import numpy as np

from .errors import InputError

__all__ = [
    "image_observations",
    "largest_ray_angle",
    "observation_weights",
    "normal_equations",
    "hadamard_ratio",
    "solve_normal_equations",
    "solve_symmetric_3x3",
    "invert_symmetric_3x3",
    "SINGULAR_RATIO",
    "DEFAULT_SIGMA0_MM",
]

#: A-priori standard deviation of an image coordinate of unit weight, mm (5 micrometres).
DEFAULT_SIGMA0_MM = 0.005

#: Normal matrices whose Hadamard ratio det(N) / prod(diag N) is below this count as singular.
SINGULAR_RATIO = 1e-12


def normal_equations(A, l, weights=None):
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


def hadamard_ratio(N):
    """det(N) / prod(diag(N)) of symmetric positive semi-definite matrices, shape (...,).

    1 for a diagonal matrix, 0 for a singular one; unlike the determinant it does not
    depend on the units of the unknowns, and it is much cheaper than a condition number.
    """
    d = np.einsum("...ii->...i", N)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.linalg.det(N) / np.prod(d, axis=-1)
    return np.where(np.isfinite(r), r, 0.0)


def solve_normal_equations(N, b):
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


def solve_symmetric_3x3(n00, n01, n02, n11, n12, n22, b0, b1, b2):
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
    c00 = n11 * n22 - n12 * n12
    c01 = n02 * n12 - n01 * n22
    c02 = n01 * n12 - n02 * n11
    det = n00 * c00 + n01 * c01 + n02 * c02
    c11 = n00 * n22 - n02 * n02
    c12 = n01 * n02 - n00 * n12
    c22 = n00 * n11 - n01 * n01
    with np.errstate(divide="ignore", invalid="ignore"):
        singular = ~(det / (n00 * n11 * n22) >= SINGULAR_RATIO)
        inv = 1.0 / det
        x = np.stack(
            [
                (c00 * b0 + c01 * b1 + c02 * b2) * inv,
                (c01 * b0 + c11 * b1 + c12 * b2) * inv,
                (c02 * b0 + c12 * b1 + c22 * b2) * inv,
            ],
            axis=-1,
        )
    if singular.any():
        x[singular] = np.nan
    return x, singular


def invert_symmetric_3x3(n00, n01, n02, n11, n12, n22):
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
    c00 = n11 * n22 - n12 * n12
    c01 = n02 * n12 - n01 * n22
    c02 = n01 * n12 - n02 * n11
    c11 = n00 * n22 - n02 * n02
    c12 = n01 * n02 - n00 * n12
    c22 = n00 * n11 - n01 * n01
    det = n00 * c00 + n01 * c01 + n02 * c02
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(det / (n00 * n11 * n22) >= SINGULAR_RATIO, 1.0 / det, np.nan)
    return c00 * inv, c01 * inv, c02 * inv, c11 * inv, c12 * inv, c22 * inv


def w_critical(alpha):
    """Critical value of Baarda's w-test: the two-sided standard-normal quantile at ``alpha``.

    Examples
    --------
    >>> print(f"{w_critical(0.001):.2f}")
    3.29
    """
    from scipy import stats

    return float(stats.norm.ppf(1 - alpha / 2))


def baarda_w_test(v, qvv, weights, sigma0_prior):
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
    with np.errstate(divide="ignore", invalid="ignore"):
        w = v / (sigma0_prior * np.sqrt(np.clip(qvv, 0, None)))
    w = np.where(r < 1e-6, np.nan, w)
    return w, r


def data_snooping_suspect(w, critical):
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


def observation_weights(weights, n, *, per="photo"):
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
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise InputError("image weights must be positive finite numbers")
    return w


def image_observations(xy, n):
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


def largest_ray_angle(directions, *, lines=False):
    """Largest angle between any two rays of each point.

    Parameters
    ----------
    directions : list of (dx, dy, dz), one per photo
        Unit ray directions, each component an array of shape (N,).
    lines : bool
        Treat the rays as lines (direction sign unknown, angle in [0, 90] deg).

    Returns
    -------
    ndarray, shape (N,)
        Degrees.
    """
    best = np.zeros(np.shape(directions[0][0]))
    for i in range(len(directions)):
        for j in range(i + 1, len(directions)):
            a, b = directions[i], directions[j]
            c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
            c = np.abs(c) if lines else c
            np.maximum(best, np.arccos(np.clip(c, -1.0, 1.0)), out=best)
    return np.degrees(best)
