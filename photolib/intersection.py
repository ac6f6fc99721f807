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
(w-test) that names a suspected blunder; the partials of the last iteration serve for the
precision (no further Jacobian), the residuals are evaluated at the solution.

:func:`collinearity_intersection` runs in stages: the checks of the input, the initial
values, the iteration (with the lecture's per-iteration table in ``history``), and the
statistics. Large batches run block by block (:data:`BLOCK` points) on a few threads, every
block writing its rows straight into the result's arrays; a point's status is a small integer
code while it is computed (0 = "ok", else why it failed), turned into the
user-facing strings once at the end.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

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
    largest_ray_angles,
    observation_weights,
    symmetric_3x3_solution,
    w_critical,
)
from .collinearity import collinearity_offsets, ground_jacobian_elements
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
from .rays import closest_point_to_rays, intersection_photos, ray_directions

__all__ = [
    "BLOCK",
    "IterationStep",
    "CollinearityIntersection",
    "collinearity_intersection",
]


#: Points processed together in large batches (bounded memory, temporaries in cache).
BLOCK = 16384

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
        (A^T P A)^-1, m^2/mm^2, with A of the last iteration (taken within ``tol`` of the solution).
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
        Largest angle between two rays, degrees (the guard against parallel rays uses the angle
        between them as lines, min(angle, 180 - angle), as :func:`~photolib.dlt.dlt_intersection` does).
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


# ----------------------------------------------------------------------------- why a point fails

# Status codes of the points while they are computed (0: "ok"); _REASONS[code] says why.
(
    _PARALLEL,
    _ZERO_PARALLAX,
    _ABOVE_CAMERA,
    _PARALLEL_LINEAR,
    _BEHIND_START,
    _SINGULAR,
    _DIVERGED,
    _NO_CONVERGENCE,
    _BEHIND,
    _RAY_UP,
) = range(1, 11)

#: Why a point fails, by status code 1, 2, ...: (error class, message); ``{min_angle}``, ``{tol}``,
#: ``{max_iter}`` are the call's options.
_REASONS: dict[int, tuple[type[PhotolibError], str]] = {
    _PARALLEL: (
        ParallelRaysError,
        "the rays are (nearly) parallel (intersection angle below {min_angle} deg, or above 180 deg minus that "
        "for opposite rays); use photos with a longer base or check the image coordinates",
    ),
    _ZERO_PARALLAX: (ZeroParallaxError, "the x-parallax is (nearly) zero, so the parallax equation gives no height"),
    _ABOVE_CAMERA: (
        BehindCameraError,
        "the parallax equation puts the point above the camera (are the photos in left-right order?)",
    ),
    _PARALLEL_LINEAR: (ParallelRaysError, "the rays are parallel; they do not intersect"),
    _BEHIND_START: (
        BehindCameraError,
        "the initial point lies behind a camera: the rays do not meet in front of the photos",
    ),
    _SINGULAR: (SingularSystemError, "the normal matrix A^T P A is singular; the rays do not fix the point"),
    _DIVERGED: (ConvergenceError, "the iteration diverged"),
    _NO_CONVERGENCE: (
        ConvergenceError,
        "no convergence within {max_iter} iterations (last change above tol = {tol} m); "
        "check the observations and the orientation",
    ),
    _BEHIND: (BehindCameraError, "the intersected point lies behind a camera"),
    _RAY_UP: (
        BehindCameraError,
        "the image ray of the first photo does not reach the parallax equation's height in front of the camera "
        "(it points at or above the horizon)",
    ),
}

#: The result arrays that hold NaN for a point that failed.
_NAN_IF_FAILED = ("ground", "residuals", "sigma0", "cofactor", "covariance", "sigma", "redundancy_numbers", "w")


def _fail(code: np.ndarray, where: np.ndarray, reason: int) -> None:
    """The points ``where`` (mask or indices) that are still "ok" fail for ``reason``."""
    if where.dtype == bool:
        if where.any():
            code[where & (code == 0)] = reason
    elif where.size:
        code[where[code[where] == 0]] = reason


class _Batch:
    """One call of :func:`collinearity_intersection`: the checked input, the options, and the outputs.

    Every block of points writes its rows of the preallocated output arrays (no joining of block
    results: memory stays at the size of the result) and of the status codes.
    """

    def __init__(
        self,
        photos: list[Photo],
        xy: np.ndarray,
        method: str,
        given: np.ndarray | None,
        *,
        weights: npt.ArrayLike | None,
        keep: bool,
        sigma0_prior: float,
        tol: float,
        max_iter: int,
        alpha: float,
        min_angle_deg: float,
        check_behind: bool,
    ) -> None:
        n, N = len(photos), xy.shape[0]
        self.photos, self.xy, self.method, self.given, self.n, self.keep = photos, xy, method, given, n, keep
        self.pw = observation_weights(weights, n, per="photo")
        self.sigma0_prior, self.tol, self.max_iter, self.alpha = sigma0_prior, tol, max_iter, alpha
        self.min_angle_deg, self.check_behind = min_angle_deg, check_behind
        self.labels = [(p.name, axis) for p in photos for axis in ("x", "y")]
        self.code = np.zeros(N, dtype=np.uint8)
        self.iterations = np.zeros(N, dtype=int)
        m = 2 * n
        shapes = dict(ground=(3,), initial=(3,), residuals=(m,), sigma0=(), cofactor=(3, 3), covariance=(3, 3))
        shapes.update(sigma=(3,), redundancy_numbers=(m,), w=(m,), intersection_angle=())
        self.out = {name: np.empty((N,) + shape) for name, shape in shapes.items()}
        self.suspect: list[tuple[str, str] | None] = [None] * N
        self.steps: list[IterationStep] = []
        self.parallax = None
        if method == "parallax":
            self.base = parallax_height(photos[0], photos[1], np.empty(0))[0]
            self.parallax = dict(Px=np.empty(N), Z=np.empty(N), ground=np.empty((N, 3)))

    def result(self) -> CollinearityIntersection:
        """The :class:`CollinearityIntersection` of the whole batch (status strings and errors made here, once)."""
        N, code, out = self.code.size, self.code, self.out
        names = ["ok"] + [_REASONS[c][0].__name__ for c in range(1, len(_REASONS) + 1)]
        present = np.flatnonzero(np.bincount(code, minlength=len(names)))
        width = max((len(names[c]) for c in present), default=1)
        status = np.array(names, dtype=f"<U{width}")[code]  # entries longer than width are never taken
        fill = dict(min_angle=self.min_angle_deg, tol=self.tol, max_iter=self.max_iter)
        errors = {}
        for i in np.flatnonzero(code).tolist():
            exc_type, message = _REASONS[int(code[i])]
            errors[i] = exc_type(f"point index {i}: " + message.format(**fill))
        parallax = None
        if self.parallax is not None:
            parallax = ParallaxInitialValues(B=self.base, **self.parallax)
        return CollinearityIntersection(
            ground=out["ground"],
            initial=out["initial"],
            initial_method=self.method,
            parallax=parallax,
            iterations=self.iterations,
            history=self.steps,
            residuals=out["residuals"].reshape(N, self.n, 2),
            redundancy=2 * self.n - 3,
            sigma0=out["sigma0"],
            sigma0_prior=float(self.sigma0_prior),
            cofactor=out["cofactor"],
            covariance=out["covariance"],
            sigma=out["sigma"],
            redundancy_numbers=out["redundancy_numbers"],
            w=out["w"],
            w_critical=w_critical(self.alpha),
            suspect=self.suspect,
            intersection_angle=out["intersection_angle"],
            photo_names=[p.name for p in self.photos],
            observation_labels=self.labels,
            status=status,
            errors=errors,
        )


# ----------------------------------------------------------------------------- stage 1: input and geometry


def _check_options(errors: str, tol: float, max_iter: int, sigma0_prior: float, alpha: float) -> None:
    errors_mode(errors)
    positive_number(tol, "tol", unit="m")
    positive_int(max_iter, "max_iter")
    positive_number(sigma0_prior, "sigma0_prior", unit="mm")
    probability(alpha, "alpha")


def _flag_small_angles(b: _Batch, xy: np.ndarray, code: np.ndarray, rows: slice) -> list:
    """The intersection angle of the block's points; points whose rays are (nearly) parallel as lines fail.

    The guard is the one of :func:`~photolib.dlt.dlt_intersection`: the largest angle between the rays as
    lines (:func:`~photolib.adjustment.largest_ray_angles`); the result reports the angle between the rays.
    Returns the unit ray directions, photo by photo.
    """
    dirs = ray_directions(b.photos, xy)
    rays, lines = largest_ray_angles(dirs)
    b.out["intersection_angle"][rows] = rays
    _fail(code, lines < b.min_angle_deg, _PARALLEL)
    return dirs


def _behind(photos: list[Photo], X: list[np.ndarray]) -> np.ndarray:
    """Mask of the points X (three coordinate arrays) behind or level with some camera (q >= 0; NaN: False)."""
    mask = None
    for p in photos:
        m = p.M[2]
        q = m[0] * (X[0] - p.X0) + m[1] * (X[1] - p.Y0) + m[2] * (X[2] - p.Z0)
        mask = q >= 0 if mask is None else mask | (q >= 0)
    return mask


# ----------------------------------------------------------------------------- stage 2: initial values


def _given_initial(initial: npt.ArrayLike, N: int) -> np.ndarray:
    """The initial values given as an array, broadcast to (N, 3) and checked."""
    try:
        X = np.broadcast_to(np.array(initial, dtype=float).reshape(-1, 3), (N, 3))
    except (TypeError, ValueError):
        raise InputError(f"initial values must be an (N, 3) array (or 3 numbers) for N = {N} points") from None
    if not np.all(np.isfinite(X)):
        raise InputError("initial values contain NaN or infinite values")
    return X


def _columns(G: np.ndarray) -> list[np.ndarray]:
    return [np.ascontiguousarray(G[:, j]) for j in range(3)]


def _parallax_start(b: _Batch, d: list[np.ndarray], obs: list[np.ndarray], code: np.ndarray, rows: slice) -> list:
    """The parallax equation for the block's points still "ok"; zero parallaxes, heights above the camera fail.

    X, Y by inverse collinearity on the first photo: where its image ray (unit direction ``d``) reaches
    the height Z (with ``check_behind`` in front of the camera only; else on the line of the ray).
    """
    p0, p1 = b.photos
    Px = obs[0] - obs[2]
    _fail(code, np.abs(Px) < MIN_PARALLAX_MM, _ZERO_PARALLAX)
    ok = code == 0
    Z = parallax_height(p0, p1, Px)[1]
    if not ok.all():
        Z[~ok] = np.nan
    t = (Z - p0.Z0) / d[2]
    if b.check_behind:
        _fail(code, Z >= p0.Z0, _ABOVE_CAMERA)
        _fail(code, ~(t > 0), _RAY_UP)
    X = [p0.X0 + t * d[0], p0.Y0 + t * d[1], Z.copy()]
    failed = code != 0
    if failed.any():
        for c in X:
            c[failed] = np.nan
    b.parallax["Px"][rows], b.parallax["Z"][rows] = Px, Z
    for j in range(3):
        b.parallax["ground"][rows, j] = X[j]
    return X


def _linear_start(b: _Batch, xy: np.ndarray, code: np.ndarray) -> list:
    """:func:`~photolib.rays.ray_intersection` for the block's points still "ok"; parallel rays fail."""
    ok = code == 0
    G = np.full((xy.shape[0], 3), np.nan)
    if ok.any():
        sel = slice(None) if ok.all() else ok
        G[sel], parallel = closest_point_to_rays(b.photos, xy[sel])
        _fail(code, np.flatnonzero(ok)[parallel], _PARALLEL_LINEAR)
    return _columns(G)


def _initial_values(
    b: _Batch, xy: np.ndarray, dirs: list, obs: list[np.ndarray], code: np.ndarray, rows: slice
) -> list:
    """Initial points of the block as three coordinate arrays (NaN where failed), written to ``initial``."""
    if b.method == "given":
        X = _columns(b.given[rows])
    elif b.method == "parallax":
        X = _parallax_start(b, dirs[0], obs, code, rows)
    else:
        X = _linear_start(b, xy, code)
    if b.check_behind:
        _fail(code, _behind(b.photos, X), _BEHIND_START)
    for j in range(3):
        b.out["initial"][rows, j] = X[j]
    return X


# ----------------------------------------------------------------------------- stage 3: the lecture's iteration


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


def _iteration_step(
    N: int,
    idx: np.ndarray,
    parts: list[tuple[np.ndarray, ...]],
    misc_cols: list[np.ndarray],
    Xa: list[np.ndarray],
    Xn: list[np.ndarray],
    dX: list[np.ndarray],
) -> IterationStep:
    """The lecture's table of one iteration, for all N points (NaN for those not iterated)."""
    Xa, Xn, dX = (np.stack(c, axis=1) for c in (Xa, Xn, dX))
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


def _iterate(b: _Batch, obs: list[np.ndarray], X: list[np.ndarray], code: np.ndarray, start: int) -> list:
    """Gauss-Newton in the lecture's form, element by element over the block's points still "ok".

    Points leave the iteration when converged (their statistics are computed at once, from this
    iteration's partials, :func:`_statistics`) or failed. Returns the estimates (three arrays).
    """
    active = code == 0
    iterations = b.iterations[start : start + active.size]
    for it in range(1, int(b.max_iter) + 1):
        idx = None if active.all() else np.flatnonzero(active)  # None: every point of the block
        if idx is not None and idx.size == 0:
            break
        Xa = X if idx is None else [c[idx] for c in X]
        oa = obs if idx is None else [o[idx] for o in obs]
        parts = _linearise(b.photos, Xa)
        misc = [o - v for o, v in zip(oa, (v for p in parts for v in p[:2]))]
        dX, cof, inv, sing = symmetric_3x3_solution(*_normal_elements(parts, misc, b.pw))
        Xn = [a + d for a, d in zip(Xa, dX)]
        where = np.arange(active.size) if idx is None else idx
        if b.keep:
            b.steps.append(_iteration_step(active.size, where, parts, misc, Xa, Xn, dX))
        if idx is None and not sing.any():
            X = Xn
        else:
            for c, v in zip(X, Xn):
                c[where[~sing]] = v[~sing]
        iterations[slice(None) if idx is None else idx] = it
        bad = ~np.isfinite(Xn[0] + Xn[1] + Xn[2])  # singular (NaN) or diverged
        if bad.any():
            _fail(code, where[sing], _SINGULAR)
            _fail(code, where[bad & ~sing], _DIVERGED)
            active[where[bad]] = False
        conv = (np.abs(dX[0]) < b.tol) & (np.abs(dX[1]) < b.tol) & (np.abs(dX[2]) < b.tol)
        if conv.all() and idx is None:  # the usual case: the whole block converges at once
            _statistics(b, slice(start, start + active.size), parts, [c * inv for c in cof], Xn, oa)
            active[:] = False
        elif conv.any():
            sub = [tuple(a[conv] for a in p) for p in parts]
            q = [c[conv] * inv[conv] for c in cof]
            _statistics(b, start + where[conv], sub, q, [c[conv] for c in Xn], [o[conv] for o in oa])
            active[where[conv]] = False
    _fail(code, active, _NO_CONVERGENCE)
    return X


# ----------------------------------------------------------------------------- stage 4: statistics


def _diag_aqat(partials: list[tuple[np.ndarray, ...]], q: list[np.ndarray], shape: tuple[int, int]) -> np.ndarray:
    """diag(A Q A^T), one value per observation, from the six partials per photo and the upper triangle of Q."""
    q00, q01, q02, q11, q12, q22 = q
    aqa = np.empty(shape)
    for k, p in enumerate(partials):
        for j, (a0, a1, a2) in enumerate((p[0:3], p[3:6])):
            aqa[:, 2 * k + j] = (
                a0 * (q00 * a0 + 2 * (q01 * a1 + q02 * a2)) + a1 * (q11 * a1 + 2 * q12 * a2) + a2 * q22 * a2
            )
    return aqa


def _statistics(
    b: _Batch,
    rows: slice | np.ndarray,
    parts: list[tuple[np.ndarray, ...]],
    q: list[np.ndarray],
    X: list[np.ndarray],
    obs: list[np.ndarray],
) -> None:
    """The :class:`~photolib.adjustment.AdjustmentStatistics` of the points that converged in an iteration.

    ``rows`` are their rows in the batch; ``parts`` and ``q`` (the upper triangle of (A^T P A)^-1) are
    that iteration's, ``X`` its new estimates and ``obs`` the observations, all of these points only.
    The residuals v = F(X) - observed are evaluated at the solution; the cofactor, redundancy numbers
    and w-tests use the last iteration's partials, taken within ``tol`` of the solution. Points behind
    a camera at the solution fail (their statistics become NaN with the block).
    """
    out, M, m = b.out, X[0].size, 2 * b.n
    view = isinstance(rows, slice)  # then v and Q are written in place
    v = out["residuals"][rows] if view else np.empty((M, m))
    for k, p in enumerate(b.photos):
        x, y = collinearity_offsets(p, X[0] - p.X0, X[1] - p.Y0, X[2] - p.Z0)
        np.subtract(x, obs[2 * k], out=v[:, 2 * k])
        np.subtract(y, obs[2 * k + 1], out=v[:, 2 * k + 1])
    Q = out["cofactor"][rows] if view else np.empty((M, 3, 3))
    q00, q01, q02, q11, q12, q22 = q
    Q.reshape(M, 9)[...] = np.stack([q00, q01, q02, q01, q11, q12, q02, q12, q22], axis=1)
    qvv = 1.0 / b.pw - _diag_aqat([p[2:8] for p in parts], q, (M, m))
    st = adjustment_statistics(v, b.pw, Q, qvv, m - 3, b.sigma0_prior, b.alpha)
    if not view:
        out["residuals"][rows], out["cofactor"][rows] = v, Q
    out["sigma0"][rows], out["covariance"][rows], out["sigma"][rows] = st.sigma0, st.covariance, st.sigma
    out["redundancy_numbers"][rows], out["w"][rows] = st.redundancy_numbers, st.w
    first = rows.start if view else 0
    index = np.arange(first, first + M) if view else rows
    for i in np.flatnonzero(st.suspect >= 0).tolist():
        b.suspect[int(index[i])] = b.labels[st.suspect[i]]
    if b.check_behind:
        behind = _behind(b.photos, X)
        if behind.any():
            b.code[index[behind]] = _BEHIND  # these points converged: they are still "ok"


# ----------------------------------------------------------------------------- the intersection


def _intersect_block(b: _Batch, start: int, stop: int) -> None:
    """The stages of :func:`collinearity_intersection` for the points ``start:stop``, into ``b``'s arrays."""
    rows = slice(start, stop)
    xy, code = b.xy[rows], b.code[rows]
    obs = [np.ascontiguousarray(xy[:, k, j]) for k in range(b.n) for j in (0, 1)]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        dirs = _flag_small_angles(b, xy, code, rows)
        X = _initial_values(b, xy, dirs, obs, code, rows)
        X = _iterate(b, obs, X, code, start)
    for j in range(3):
        b.out["ground"][rows, j] = X[j]
    failed = np.flatnonzero(code)
    if failed.size:
        for name in _NAN_IF_FAILED:
            b.out[name][start + failed] = np.nan
        for i in (start + failed).tolist():
            b.suspect[i] = None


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
        Points whose rays, as lines, meet at a smaller angle raise :class:`ParallelRaysError`: rays
        meeting at more than 180 - ``min_angle_deg`` deg (opposite cameras) are just as parallel.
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
    xy = image_observations(xy, len(photos))
    N = xy.shape[0]
    keep = (N <= 1000) if history is None else bool(history)
    _check_options(errors, tol, max_iter, sigma0_prior, alpha)
    method = _initial_method(initial, photos)
    given = _given_initial(initial, N) if method == "given" else None
    b = _Batch(
        photos,
        xy,
        method,
        given,
        weights=weights,
        keep=keep,
        sigma0_prior=sigma0_prior,
        tol=tol,
        max_iter=max_iter,
        alpha=alpha,
        min_angle_deg=min_angle_deg,
        check_behind=check_behind,
    )
    size = N if keep else BLOCK  # the history needs one batch; else blocks, so that the temporaries stay small
    block_map(lambda s: _intersect_block(b, s, min(s + size, N)), block_starts(N, size))
    result = b.result()
    if errors == "raise" and result.errors:
        raise result.errors[min(result.errors)]
    return result


# ----------------------------------------------------------------------------- helpers


def _linearise(photos: list[Photo], X: list[np.ndarray]) -> list[tuple[np.ndarray, ...]]:
    """Per photo: F, G and the six ground partials at the estimates X (three arrays), as 8 arrays each."""
    return [ground_jacobian_elements(p, *X) for p in photos]


def _normal_elements(
    parts: list[tuple[np.ndarray, ...]], l: list[np.ndarray] | None, pw: np.ndarray
) -> tuple[list, list]:
    """Upper triangle of A^T P A and A^T P l, accumulated element by element (in place, from the first row).

    ``l`` is a list of 2n contiguous misclosure arrays (x, y per photo), or None when only
    the normal matrix is needed.
    """
    n6: list = []
    b3: list = []
    for k, p in enumerate(parts):
        for j, (a0, a1, a2) in enumerate((p[2:5], p[5:8])):
            w = pw[2 * k + j]
            wa0, wa1, wa2 = (a0, a1, a2) if w == 1.0 else (w * a0, w * a1, w * a2)
            terms = [wa0 * a0, wa0 * a1, wa0 * a2, wa1 * a1, wa1 * a2, wa2 * a2]
            rhs = [] if l is None else [wa0 * l[2 * k + j], wa1 * l[2 * k + j], wa2 * l[2 * k + j]]
            if not n6:
                n6, b3 = terms, rhs
                continue
            for acc, t in zip(n6 + b3, terms + rhs):
                acc += t
    return n6, b3


def _design_matrix(parts: list[tuple[np.ndarray, ...]]) -> np.ndarray:
    """The design matrix A (M, 2n, 3) from the partials (for the iteration history)."""
    rows = []
    for p in parts:
        rows.append(np.stack(p[2:5], axis=-1))
        rows.append(np.stack(p[5:8], axis=-1))
    return np.stack(rows, axis=1)


def _scatter(N: int, idx: np.ndarray, a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    out = np.full((N,) + shape, np.nan)
    out[idx] = a
    return out
