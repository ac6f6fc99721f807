"""Space intersection with the collinearity equations (lecture 5, section 3).

The collinearity equations are non-linear in the ground point, so the lecture
linearises them by a Taylor series around an approximate point X_0 and iterates

    A X = L,   A = d(F, G)/d(X, Y, Z) at X_0,   L = obs - F(X_0) + A X_0,
    X = (A^T A)^-1 A^T L,

until the largest coordinate change is below a threshold (0.00001 in the lecture).
Initial values come from the parallax equation (two near-vertical photos of a strip
along the image x axis) and inverse collinearity (:mod:`photolib.parallax`); for any
other geometry a linear solution -- the point closest to all image rays
(:func:`photolib.rays.ray_intersection`) -- is used, and the result says which.  After
convergence the result carries the adjustment's precision: residuals, the a-posteriori
sigma0, the covariance of the point, redundancy numbers and Baarda's data snooping
(w-test) that names a suspected blunder.

:func:`collinearity_intersection` runs in stages: the checks of the input, the initial
values, the iteration (with the lecture's per-iteration table in ``history``), and the
statistics; large batches run block by block (:data:`BLOCK` points) on a few threads.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ._blocks import block_map, block_starts
from ._checks import errors_mode, positive_int, positive_number, probability
from .adjustment import (
    DEFAULT_SIGMA0_MM,
    MIN_INTERSECTION_ANGLE_DEG,
    AdjustmentStatistics,
    adjustment_statistics,
    image_observations,
    invert_symmetric_3x3,
    observation_weights,
    solve_symmetric_3x3,
    w_critical,
)
from .collinearity import depth, ground_jacobian_elements, image_ray, inverse_collinearity
from .errors import (
    BehindCameraError,
    ConvergenceError,
    InputError,
    ParallelRaysError,
    PhotolibError,
    SingularSystemError,
    ZeroParallaxError,
)
from .orientation import Photo
from .parallax import MIN_PARALLAX_MM, ParallaxInitialValues, parallax_applicable, parallax_height
from .rays import intersection_angle, intersection_photos, ray_intersection

__all__ = [
    "BLOCK",
    "IterationStep",
    "CollinearityIntersection",
    "collinearity_intersection",
]


#: Points processed together in large batches (bounded memory, cache-friendly temporaries).
BLOCK = 32768

#: The initial-value methods :func:`collinearity_intersection` accepts by name.
INITIAL_METHODS = ("auto", "parallax", "linear")


# ----------------------------------------------------------------------------- results


@dataclass
class IterationStep:
    """One iteration of the linearised collinearity intersection (the lecture's table row).

    Attributes
    ----------
    A : ndarray, shape (N, 2n, 3)
        Partials dF/dX ... at the previous estimate, rows x', y', x'', y'', ...; mm/m.
    F : ndarray, shape (N, 2n)
        F, G at the previous estimate, mm.
    L : ndarray, shape (N, 2n)
        The lecture's right-hand side obs - F(X_0) + A X_0, mm.
    misclosure : ndarray, shape (N, 2n)
        obs - F(X_0), mm.
    previous : ndarray, shape (N, 3)
        The estimate the system was linearised at, m.
    estimate : ndarray, shape (N, 3)
        The new estimate (A^T P A)^-1 A^T P L, m.
    change : ndarray, shape (N, 3)
        estimate - previous, m.
    """

    A: np.ndarray
    F: np.ndarray
    L: np.ndarray
    misclosure: np.ndarray
    previous: np.ndarray
    estimate: np.ndarray
    change: np.ndarray


@dataclass
class CollinearityIntersection(AdjustmentStatistics):
    """Result of :func:`collinearity_intersection` for N points seen in n photos.

    Coordinates are NaN only for points whose ``status`` is not ``"ok"`` (possible with
    ``errors="flag"``); ``errors[i]`` then holds the exception that explains why.

    Attributes
    ----------
    ground : ndarray, shape (N, 3)
        Adjusted ground points, m.
    initial : ndarray, shape (N, 3)
        Initial values, m.
    initial_method : str
        ``"parallax"`` (parallax equation + inverse collinearity) or ``"linear"`` (closest point
        to the rays).
    parallax : ParallaxInitialValues or None
        The parallax-equation values when they were used.
    iterations : ndarray of int, shape (N,)
        Iterations until the largest change fell below ``tol``.
    history : list of IterationStep
        Per iteration, for all points (empty when history was not kept).
    residuals : ndarray, shape (N, n, 2)
        v = F(X) - observed at the solution, mm.
    redundancy : int
        2n - 3.
    sigma0 : ndarray, shape (N,)
        A-posteriori standard deviation of unit weight, mm.
    sigma0_prior : float
        A-priori standard deviation of unit weight, mm (used by the w-test).
    cofactor : ndarray, shape (N, 3, 3)
        (A^T P A)^-1, m^2/mm^2.
    covariance : ndarray, shape (N, 3, 3)
        sigma0^2 (A^T P A)^-1, m^2.
    sigma : ndarray, shape (N, 3)
        sigma_X, sigma_Y, sigma_Z from ``covariance``, m.
    redundancy_numbers : ndarray, shape (N, 2n)
        r_i = (Q_vv P)_ii, summing to the redundancy; near 0 means an uncontrolled observation.
    w : ndarray, shape (N, 2n)
        Baarda's w-test statistic v_i / (sigma0_prior sqrt(q_vv,ii)); NaN where r_i ~ 0.
    w_critical : float
        Critical value of |w| (two-sided normal quantile at ``alpha``).
    suspect : list of (str, str) or None, length N
        (photo id, "x" or "y") of the observation with the largest |w| above the critical value,
        for points with redundancy >= 2; else None.
    intersection_angle : ndarray, shape (N,)
        Largest angle between two rays, degrees.
    photo_names : list of str
    observation_labels : list of (str, str)
        (photo id, "x"/"y") of the rows of A.
    status : ndarray of str, shape (N,)
        "ok" or the name of the error class.
    errors : dict of int -> PhotolibError
    """

    ground: np.ndarray
    initial: np.ndarray
    initial_method: str
    parallax: ParallaxInitialValues | None
    iterations: np.ndarray
    history: list[IterationStep]
    # residuals ... suspect: from AdjustmentStatistics (documented above)
    intersection_angle: np.ndarray
    photo_names: list[str]
    observation_labels: list[tuple[str, str]]
    status: np.ndarray
    errors: dict[int, PhotolibError] = field(default_factory=dict)

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the points that were intersected, shape (N,)."""
        return self.status == "ok"


class _Failures:
    """The status of every point ("ok" or the name of its error class) and the errors of those that failed."""

    def __init__(self, n: int) -> None:
        self.status = np.full(n, "ok", dtype=object)
        self.errors: dict[int, PhotolibError] = {}

    def ok(self) -> np.ndarray:
        return self.status == "ok"

    def active(self) -> np.ndarray:
        """Indices of the points still "ok"."""
        return np.flatnonzero(self.status == "ok")

    def fail(self, idx: npt.ArrayLike, exc_type: type[PhotolibError], message: str) -> None:
        """Mark the points ``idx`` (those still "ok") as failed with ``exc_type(message)``."""
        for i in np.atleast_1d(idx):
            i = int(i)
            if self.status[i] == "ok":
                self.status[i] = exc_type.__name__
                self.errors[i] = exc_type(f"point index {i}: {message}")


# ----------------------------------------------------------------------------- stage 1: input and geometry


def _check_options(errors: str, tol: float, max_iter: int, sigma0_prior: float, alpha: float) -> None:
    errors_mode(errors)
    positive_number(tol, "tol", unit="m")
    positive_int(max_iter, "max_iter")
    positive_number(sigma0_prior, "sigma0_prior", unit="mm")
    probability(alpha, "alpha")


def _flag_small_angles(photos: list[Photo], xy: np.ndarray, min_angle_deg: float, failures: _Failures) -> np.ndarray:
    """The intersection angle of every point (degrees); points below ``min_angle_deg`` fail."""
    angle = intersection_angle(photos, xy)
    small = angle < min_angle_deg
    if np.any(small):
        failures.fail(
            np.flatnonzero(small),
            ParallelRaysError,
            f"the rays are (nearly) parallel (intersection angle below {min_angle_deg} deg); "
            "use photos with a longer base or check the image coordinates",
        )
    return angle


def _flag_behind(photos: list[Photo], X: np.ndarray, failures: _Failures, message: str) -> None:
    """Points (still "ok") at X that lie behind a camera fail with ``message``."""
    act = failures.active()
    if act.size:
        q = np.stack([depth(p, X[act]) for p in photos], axis=1)
        failures.fail(act[np.any(q >= 0, axis=1)], BehindCameraError, message)


# ----------------------------------------------------------------------------- stage 2: initial values


def _initial_method(initial: str | npt.ArrayLike, photos: list[Photo]) -> str:
    """ "parallax", "linear" or "given" (an array of initial values)."""
    if not isinstance(initial, str):
        return "given"
    if initial not in INITIAL_METHODS:
        raise InputError(f"initial must be 'auto', 'parallax', 'linear' or an (N, 3) array, got {initial!r}")
    n = len(photos)
    method = initial
    if initial == "auto":
        method = "parallax" if n == 2 and parallax_applicable(photos[0], photos[1]) else "linear"
    if method == "parallax" and n != 2:
        raise InputError(f"the parallax equation needs exactly two photos, got {n}")
    return method


def _parallax_start(
    photos: list[Photo], xy: np.ndarray, X: np.ndarray, failures: _Failures, check_behind: bool
) -> ParallaxInitialValues:
    """The parallax equation for the points still "ok" (into ``X``); zero parallaxes, heights above the camera fail."""
    Px = xy[:, 0, 0] - xy[:, 1, 0]
    failures.fail(
        np.flatnonzero((np.abs(Px) < MIN_PARALLAX_MM) & failures.ok()),
        ZeroParallaxError,
        "the x-parallax is (nearly) zero, so the parallax equation gives no height",
    )
    act = failures.active()
    Zp = np.full(xy.shape[0], np.nan)
    B, Zp[act] = parallax_height(photos[0], photos[1], Px[act])
    if check_behind:
        failures.fail(
            act[Zp[act] >= photos[0].Z0],
            BehindCameraError,
            "the parallax equation puts the point above the camera (are the photos in left-right order?)",
        )
    act = failures.active()
    if act.size and check_behind:
        X[act] = inverse_collinearity(photos[0], xy[act, 0], Zp[act])
    elif act.size:  # the line through the image ray, also behind the camera
        d = image_ray(photos[0], xy[act, 0])
        X[act] = photos[0].centre + d * ((Zp[act] - photos[0].Z0) / d[:, 2])[:, None]
    return ParallaxInitialValues(Px=Px, B=B, Z=Zp, ground=X.copy())


def _linear_start(photos: list[Photo], xy: np.ndarray, X: np.ndarray, failures: _Failures) -> None:
    """:func:`~photolib.rays.ray_intersection` for the points still "ok" (into ``X``); parallel rays fail."""
    act = failures.active()
    try:
        X[act] = ray_intersection(photos, xy[act])
    except ParallelRaysError:  # find which ones, point by point
        for i in act:
            try:
                X[i] = ray_intersection(photos, xy[i : i + 1])[0]
            except ParallelRaysError as e:
                failures.fail(i, ParallelRaysError, str(e))


def _initial_values(
    photos: list[Photo],
    xy: np.ndarray,
    initial: str | npt.ArrayLike,
    method: str,
    failures: _Failures,
    check_behind: bool,
) -> tuple[np.ndarray, ParallaxInitialValues | None]:
    """Initial points (N, 3) (NaN where failed) and the parallax-equation values when used."""
    N = xy.shape[0]
    X = np.full((N, 3), np.nan)
    parallax = None
    if method == "given":
        X = np.array(initial, dtype=float).reshape(-1, 3) * np.ones((N, 1))
        if not np.all(np.isfinite(X)):
            raise InputError("initial values contain NaN or infinite values")
    elif failures.active().size and method == "parallax":
        parallax = _parallax_start(photos, xy, X, failures, check_behind)
    elif failures.active().size:
        _linear_start(photos, xy, X, failures)
    if check_behind:
        _flag_behind(
            photos, X, failures, "the initial point lies behind a camera: the rays do not meet in front of the photos"
        )
    return X, parallax


# ----------------------------------------------------------------------------- stage 3: the lecture's iteration


def _iteration_step(
    N: int,
    idx: np.ndarray,
    parts: list[tuple[np.ndarray, ...]],
    misc_cols: list[np.ndarray],
    Xa: np.ndarray,
    Xn: np.ndarray,
    dX: np.ndarray,
) -> IterationStep:
    """The lecture's table of one iteration, for all N points (NaN for those not iterated)."""
    m = len(misc_cols)
    misc = np.stack(misc_cols, axis=1)
    F = np.stack([v for p in parts for v in p[:2]], axis=1)
    A = _design_matrix(parts)
    L = misc + np.einsum("mki,mi->mk", A, Xa)
    return IterationStep(
        A=_scatter(N, idx, A, (m, 3)),
        F=_scatter(N, idx, F, (m,)),
        L=_scatter(N, idx, L, (m,)),
        misclosure=_scatter(N, idx, misc, (m,)),
        previous=_scatter(N, idx, Xa, (3,)),
        estimate=_scatter(N, idx, Xn, (3,)),
        change=_scatter(N, idx, dX, (3,)),
    )


def _iterate(
    photos: list[Photo],
    obs: np.ndarray,
    X: np.ndarray,
    pw: np.ndarray,
    tol: float,
    max_iter: int,
    keep: bool,
    failures: _Failures,
) -> tuple[np.ndarray, np.ndarray, list[IterationStep]]:
    """Gauss-Newton in the lecture's form, element by element over the points still "ok".

    Returns the estimates (N, 3), the iterations per point and the history (if ``keep``).
    """
    N = obs.shape[0]
    obs_cols = [np.ascontiguousarray(obs[:, i]) for i in range(obs.shape[1])]
    iterations = np.zeros(N, dtype=int)
    steps = []
    active = failures.ok()
    for it in range(1, int(max_iter) + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        every = idx.size == N
        Xa = X if every else X[idx]
        parts = _linearise(photos, Xa)
        cols = obs_cols if every else [c[idx] for c in obs_cols]
        misc_cols = [o - v for o, v in zip(cols, (v for p in parts for v in p[:2]))]
        N6, b3 = _normal_elements(parts, misc_cols, pw)
        dX, sing = solve_symmetric_3x3(*N6, *b3)
        if np.any(sing):
            failures.fail(
                idx[sing], SingularSystemError, "the normal matrix A^T P A is singular; the rays do not fix the point"
            )
            active[idx[sing]] = False
        Xn = Xa + dX
        if keep:
            steps.append(_iteration_step(N, idx, parts, misc_cols, Xa, Xn, dX))
        if every and not sing.any():
            X = Xn
        else:
            X[idx[~sing]] = Xn[~sing]
        iterations[idx] = it
        active[idx[(np.abs(dX[:, 0]) < tol) & (np.abs(dX[:, 1]) < tol) & (np.abs(dX[:, 2]) < tol)]] = False
        diverged = ~sing & ~np.isfinite(Xn[:, 0] + Xn[:, 1] + Xn[:, 2])
        failures.fail(idx[diverged], ConvergenceError, "the iteration diverged")
        active[idx[diverged]] = False
    failures.fail(
        np.flatnonzero(active),
        ConvergenceError,
        f"no convergence within {max_iter} iterations (last change "
        f"above tol = {tol} m); check the observations and the orientation",
    )
    return X, iterations, steps


# ----------------------------------------------------------------------------- stage 4: statistics


def _diag_aqat(parts: list[tuple[np.ndarray, ...]], q: tuple[np.ndarray, ...], shape: tuple[int, int]) -> np.ndarray:
    """diag(A Q A^T), one value per observation, from the partials and the upper triangle of Q."""
    q00, q01, q02, q11, q12, q22 = q
    aqa = np.empty(shape)
    for k, p in enumerate(parts):
        for j, (a0, a1, a2) in enumerate((p[2:5], p[5:8])):
            aqa[:, 2 * k + j] = (
                a0 * (q00 * a0 + 2 * (q01 * a1 + q02 * a2)) + a1 * (q11 * a1 + 2 * q12 * a2) + a2 * q22 * a2
            )
    return aqa


def _statistics(
    photos: list[Photo],
    obs: np.ndarray,
    X: np.ndarray,
    pw: np.ndarray,
    act: np.ndarray,
    sigma0_prior: float,
    alpha: float,
    labels: list[tuple[str, str]],
) -> dict:
    """The :class:`~photolib.adjustment.AdjustmentStatistics` fields at the solution (NaN for failed points)."""
    N, m = obs.shape
    r = m - 3
    res, rn, wstat = (np.full((N, m), np.nan) for _ in range(3))
    s0 = np.full(N, np.nan)
    Q, cov = np.full((N, 3, 3), np.nan), np.full((N, 3, 3), np.nan)
    sig = np.full((N, 3), np.nan)
    suspect = [None] * N
    crit = w_critical(alpha)
    if act.size:
        parts = _linearise(photos, X[act])
        v = np.stack([c for p in parts for c in p[:2]], axis=1) - obs[act]
        q = invert_symmetric_3x3(*_normal_elements(parts, None, pw)[0])
        Qa = np.stack([np.stack(q[0:3], -1), np.stack([q[1], q[3], q[4]], -1), np.stack([q[2], q[4], q[5]], -1)], -2)
        st = adjustment_statistics(v, pw, Qa, 1.0 / pw - _diag_aqat(parts, q, v.shape), r, sigma0_prior, alpha)
        res[act], s0[act], Q[act], cov[act], sig[act] = v, st.sigma0, Qa, st.covariance, st.sigma
        rn[act], wstat[act] = st.redundancy_numbers, st.w
        for i, k in zip(act, st.suspect):
            if k >= 0:
                suspect[i] = labels[k]
    return dict(
        residuals=res.reshape(N, m // 2, 2),
        redundancy=r,
        sigma0=s0,
        sigma0_prior=float(sigma0_prior),
        cofactor=Q,
        covariance=cov,
        sigma=sig,
        redundancy_numbers=rn,
        w=wstat,
        w_critical=crit,
        suspect=suspect,
    )


# ----------------------------------------------------------------------------- the intersection


def _in_blocks(
    photos: list[Photo], xy: np.ndarray, initial: str | npt.ArrayLike, **options: Any
) -> CollinearityIntersection:
    """:func:`_intersect` block by block (:data:`BLOCK` points, on a few threads), the results joined."""
    N = xy.shape[0]
    init = None if isinstance(initial, str) else np.array(initial, dtype=float).reshape(-1, 3) * np.ones((N, 1))

    def block(start: int) -> CollinearityIntersection:
        first = initial if init is None else init[start : start + BLOCK]
        return _intersect(photos, xy[start : start + BLOCK], first, keep=False, **options)

    return _concatenate(block_map(block, block_starts(N, BLOCK)))


def collinearity_intersection(
    photos: Sequence[Photo],
    xy: npt.ArrayLike,
    *,
    initial: str | npt.ArrayLike = "auto",
    weights: npt.ArrayLike | None = None,
    sigma0_prior: float = DEFAULT_SIGMA0_MM,
    tol: float = 1e-5,
    max_iter: int = 20,
    alpha: float = 0.001,
    history: bool | None = None,
    errors: str = "raise",
    min_angle_deg: float = MIN_INTERSECTION_ANGLE_DEG,
    check_behind: bool = True,
) -> CollinearityIntersection:
    """Space intersection by the linearised collinearity equations, iterated to convergence.

    Parameters
    ----------
    photos : sequence of Photo, length n >= 2
        Oriented photos (interior orientation in mm, exterior in m and radians).
    xy : array_like, shape (N, n, 2) or (n, 2)
        Observed image coordinates of N points in the n photos, mm.
    initial : {"auto", "parallax", "linear"} or array_like (N, 3)
        Initial values. "auto" uses the lecture's parallax equation when
        :func:`~photolib.parallax.parallax_applicable` says so for two photos, otherwise the linear
        :func:`~photolib.rays.ray_intersection`. An array gives them directly (m).
    weights : array_like, shape (n,) or (n, 2), optional
        Relative weights of the image coordinates per photo (and per axis), default 1.
    sigma0_prior : float
        A-priori standard deviation of an image coordinate of unit weight, mm; it scales
        Baarda's w-test (default 0.005 mm).
    tol : float
        Stop when the largest |change| of X, Y, Z is below ``tol`` m (lecture: 0.00001).
    max_iter : int
        Iteration limit; a point still changing then raises :class:`ConvergenceError`.
    alpha : float
        Significance level of each w-test (default 0.001, critical |w| = 3.29).
    history : bool, optional
        Keep A, L and the estimates of every iteration (default: only for N <= 1000).
    errors : {"raise", "flag"}
        "raise": the first failing point raises its error (the message gives its index).
        "flag": failing points get NaN coordinates, ``status`` and ``errors`` say why.
    min_angle_deg : float
        Points whose rays meet at a smaller angle raise :class:`ParallelRaysError`.
    check_behind : bool, default True
        Refuse points behind a camera. ``False`` lets the least squares run on the lines
        through the image rays, which meet behind the cameras when the data are wrong
        (used by the exercise checks to recognise what a wrong input produces).

    Returns
    -------
    CollinearityIntersection

    Raises
    ------
    ParallelRaysError, BehindCameraError, ZeroParallaxError, SingularSystemError, ConvergenceError
        With ``errors="raise"``, for the first point that fails.

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> p1 = Photo(cam, 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> p2 = Photo(cam, 3.5, 2, 4.7, 1966, 904, 1590, unit="deg")
    >>> r = collinearity_intersection([p1, p2], [[29.5181, 51.43756], [-65.8298, 50.25667]])
    >>> print(np.round(r.ground[0], 3), r.initial_method, int(r.iterations[0]))
    [1260. 1410.  210.] parallax 4
    """
    photos = intersection_photos(photos)
    n = len(photos)
    xy = image_observations(xy, n)
    N = xy.shape[0]
    keep = (N <= 1000) if history is None else bool(history)
    _check_options(errors, tol, max_iter, sigma0_prior, alpha)
    options = dict(
        weights=weights,
        sigma0_prior=sigma0_prior,
        tol=tol,
        max_iter=max_iter,
        alpha=alpha,
        min_angle_deg=min_angle_deg,
        check_behind=check_behind,
    )
    if N > BLOCK and not keep:  # large batches: block by block, so that the temporaries stay small and in cache
        result = _in_blocks(photos, xy, initial, **options)
    else:
        result = _intersect(photos, xy, initial, keep=keep, **options)
    if errors == "raise" and result.errors:
        raise result.errors[min(result.errors)]
    return result


def _intersect(
    photos: list[Photo],
    xy: np.ndarray,
    initial: str | npt.ArrayLike,
    *,
    weights: npt.ArrayLike | None,
    sigma0_prior: float,
    tol: float,
    max_iter: int,
    alpha: float,
    keep: bool,
    min_angle_deg: float,
    check_behind: bool,
) -> CollinearityIntersection:
    """The stages of :func:`collinearity_intersection` for one batch, failing points flagged."""
    n, N = len(photos), xy.shape[0]
    pw = observation_weights(weights, n, per="photo")
    names = [p.name for p in photos]
    labels = [(name, axis) for name in names for axis in ("x", "y")]
    failures = _Failures(N)
    angle = _flag_small_angles(photos, xy, min_angle_deg, failures)
    method = _initial_method(initial, photos)
    X, parallax = _initial_values(photos, xy, initial, method, failures, check_behind)
    X0 = X.copy()
    obs = xy.reshape(N, 2 * n)
    X, iterations, steps = _iterate(photos, obs, X, pw, tol, max_iter, keep, failures)
    if check_behind:
        _flag_behind(photos, X, failures, "the intersected point lies behind a camera")
    stats = _statistics(photos, obs, X, pw, failures.active(), sigma0_prior, alpha, labels)
    X[~failures.ok()] = np.nan
    return CollinearityIntersection(
        ground=X,
        initial=X0,
        initial_method=method,
        parallax=parallax,
        iterations=iterations,
        history=steps,
        intersection_angle=angle,
        photo_names=names,
        observation_labels=labels,
        status=failures.status.astype(str),
        errors=failures.errors,
        **stats,
    )


# ----------------------------------------------------------------------------- helpers


def _linearise(photos: list[Photo], X: np.ndarray) -> list[tuple[np.ndarray, ...]]:
    """Per photo: F, G and the six ground partials at the estimates X (M, 3), as 8 arrays each."""
    Xc, Yc, Zc = (np.ascontiguousarray(X[:, i]) for i in range(3))
    return [ground_jacobian_elements(p, Xc, Yc, Zc) for p in photos]


def _normal_elements(
    parts: list[tuple[np.ndarray, ...]], l: list[np.ndarray] | None, pw: np.ndarray
) -> tuple[list, list]:
    """Upper triangle of A^T P A and A^T P l, accumulated element by element.

    ``l`` is a list of 2n contiguous misclosure arrays (x, y per photo), or None when only
    the normal matrix is needed.
    """
    n6 = [0.0] * 6
    b3 = [0.0] * 3
    for k, p in enumerate(parts):
        for j, (a0, a1, a2) in enumerate((p[2:5], p[5:8])):
            w = pw[2 * k + j]
            wa0, wa1, wa2 = (a0, a1, a2) if w == 1.0 else (w * a0, w * a1, w * a2)
            n6[0] = n6[0] + wa0 * a0
            n6[1] = n6[1] + wa0 * a1
            n6[2] = n6[2] + wa0 * a2
            n6[3] = n6[3] + wa1 * a1
            n6[4] = n6[4] + wa1 * a2
            n6[5] = n6[5] + wa2 * a2
            if l is not None:
                li = l[2 * k + j]
                b3[0] = b3[0] + wa0 * li
                b3[1] = b3[1] + wa1 * li
                b3[2] = b3[2] + wa2 * li
    return n6, b3


def _design_matrix(parts: list[tuple[np.ndarray, ...]]) -> np.ndarray:
    """The design matrix A (M, 2n, 3) from the partials (for the iteration history)."""
    rows = []
    for p in parts:
        rows.append(np.stack(p[2:5], axis=-1))
        rows.append(np.stack(p[5:8], axis=-1))
    return np.stack(rows, axis=1)


def _concatenate(parts: list[CollinearityIntersection]) -> CollinearityIntersection:
    """Join the results of consecutive blocks of points into one."""
    first = parts[0]

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(p, name) for p in parts], axis=0)

    errs, offset = {}, 0
    suspect = []
    for p in parts:
        for i, e in p.errors.items():
            errs[i + offset] = type(e)(str(e).replace(f"point index {i}:", f"point index {i + offset}:", 1))
        suspect += p.suspect
        offset += p.ground.shape[0]
    parallax = None
    if first.parallax is not None:
        parallax = ParallaxInitialValues(
            Px=np.concatenate([p.parallax.Px for p in parts]),
            B=first.parallax.B,
            Z=np.concatenate([p.parallax.Z for p in parts]),
            ground=np.concatenate([p.parallax.ground for p in parts]),
        )
    arrays = (
        "ground",
        "initial",
        "iterations",
        "residuals",
        "sigma0",
        "cofactor",
        "covariance",
        "sigma",
        "redundancy_numbers",
        "w",
        "intersection_angle",
        "status",
    )
    return CollinearityIntersection(
        **{a: cat(a) for a in arrays},
        initial_method=first.initial_method,
        parallax=parallax,
        history=[],
        redundancy=first.redundancy,
        sigma0_prior=first.sigma0_prior,
        w_critical=first.w_critical,
        suspect=suspect,
        photo_names=first.photo_names,
        observation_labels=first.observation_labels,
        errors=errs,
    )


def _scatter(N: int, idx: np.ndarray, a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    out = np.full((N,) + shape, np.nan)
    out[idx] = a
    return out
