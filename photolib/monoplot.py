"""Single-photo intersection with a DEM: monoplotting (lecture 5, section 4).

With one oriented photo, an image point fixes a ray but not a ground point; a DEM supplies
the missing height.  The lecture's procedure iterates:

1. take the mean terrain height and intersect the ray with that plane (inverse
   collinearity) -- point 1;
2. read the DEM height under point 1 -- point 2;
3. intersect the ray with the plane at that height -- point 3;
4. read the DEM height there, and so on, until the planimetric and the height change are
   both below 0.001 m.

This fixed-point iteration Z <- h(X(Z), Y(Z)) converges only where it is a contraction:
with the ray's horizontal run per metre of descent ``(dx, dy)/|dz|`` (= tan of the
off-nadir angle) and the terrain gradient ``grad h``, the factor
``k = |grad h . (dx, dy)| / |dz|`` (tan(off-nadir) x tan(slope along the ray)) must be
below 1. On slopes facing the camera it is often above 1 and the loop oscillates or
diverges; behind a ridge it may settle on a surface the camera cannot see.
:func:`monoplot_lecture` detects both. :func:`monoplot_robust` marches down the ray from
above the highest terrain to the first crossing of the surface and refines it, which
always finds the first visible surface.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ._blocks import block_map, block_starts
from ._checks import choice, coordinates, errors_mode, finite_number, instance_of, positive_int, positive_number
from .collinearity import image_ray, ray_point_at_height
from .dem import DEM
from .errors import BehindCameraError, ConvergenceError, OutsideDemError, PhotolibError
from .orientation import Photo

__all__ = [
    "MonoplotStep",
    "MonoplotResult",
    "monoplot_lecture",
    "monoplot_robust",
    "monoplot",
    "lecture_convergence_factor",
    "BLOCK",
]

#: Rays processed together (bounded memory, cache-friendly temporaries); the blocks run on
#: :data:`photolib._blocks.THREADS` threads.
BLOCK = 65536


@dataclass
class MonoplotStep:
    """One pass of the lecture's loop, for all rays.

    Attributes
    ----------
    on_ray : ndarray, shape (N, 3)
        The ray's point at the current height (the lecture's points 1, 3, 5, ...), m.
    on_dem : ndarray, shape (N, 3)
        The same X, Y with the DEM height (points 2, 4, 6, ...), m.
    change_xy : ndarray, shape (N,)
        Planimetric change from the previous pass, m (inf in the first pass).
    change_z : ndarray, shape (N,)
        |DEM height - height used|, m.
    """

    on_ray: np.ndarray
    on_dem: np.ndarray
    change_xy: np.ndarray
    change_z: np.ndarray


@dataclass
class MonoplotResult:
    """Result of monoplotting N image points.

    Attributes
    ----------
    ground : ndarray, shape (N, 3)
        Ground points, m; NaN where ``status`` is not "ok".
    method : str
        "lecture" or "robust".
    iterations : ndarray of int, shape (N,)
        Passes of the lecture loop, or refinement steps of the robust method.
    converged : ndarray of bool, shape (N,)
    status : ndarray of str, shape (N,)
        "ok", or why not: "oscillating", "no convergence", "hidden surface", "outside DEM",
        "DEM hole" (robust method: the ray met the terrain's position in a no-data hole),
        "above horizon".
    history : list of MonoplotStep
        The lecture loop's passes (empty for the robust method or when not kept).
    errors : dict of int -> PhotolibError
        The error behind each failed point.
    """

    ground: np.ndarray
    method: str
    iterations: np.ndarray
    converged: np.ndarray
    status: np.ndarray
    history: list[MonoplotStep] = field(default_factory=list)
    errors: dict[int, PhotolibError] = field(default_factory=dict)


def _check(photo: Photo, dem: DEM, xy: npt.ArrayLike, errors: str) -> np.ndarray:
    """Both methods' input checks; returns the image coordinates as an (N, 2) array."""
    instance_of(photo, Photo)
    instance_of(dem, DEM)
    errors_mode(errors)
    xy = coordinates(xy, 2, "image coordinates", rows=True)
    if dem.max_height >= photo.Z0 and dem.min_height >= photo.Z0:
        raise BehindCameraError(
            f"the whole DEM (heights {dem.min_height:.1f}..{dem.max_height:.1f} m) lies at or "
            f"above the camera of photo {photo.name!r} (Z0 = {photo.Z0} m)"
        )
    return xy


class _Failures:
    """Per-point status bookkeeping shared by both methods."""

    MESSAGES = {
        "above horizon": (BehindCameraError, "the image ray points at or above the horizon"),
        "outside DEM": (OutsideDemError, "the ray leaves the DEM before it reaches the terrain"),
        "DEM hole": (
            OutsideDemError,
            "the ray meets the terrain where the DEM has no data (a no-data hole); fill the hole or use another DEM",
        ),
        "oscillating": (
            ConvergenceError,
            "the lecture loop oscillates or diverges: the terrain slope along "
            "the ray is too steep for it (tan(off-nadir) x tan(slope) >= 1); use method='robust'",
        ),
        "no convergence": (ConvergenceError, "the lecture loop did not converge within the iteration limit"),
        "hidden surface": (
            ConvergenceError,
            "the lecture loop settled on a surface hidden from the camera "
            "(the ray meets the terrain earlier); use method='robust'",
        ),
        "camera below terrain": (BehindCameraError, "the perspective centre lies below the terrain"),
    }

    def __init__(self, n: int) -> None:
        self.status = np.full(n, "ok", dtype=object)

    def mark(self, idx: npt.ArrayLike, why: str) -> None:
        idx = np.atleast_1d(idx)
        sel = idx[self.status[idx] == "ok"]
        self.status[sel] = why

    def errors(self) -> dict[int, PhotolibError]:
        out = {}
        for i in np.flatnonzero(self.status != "ok"):
            cls, msg = self.MESSAGES[self.status[i]]
            out[int(i)] = cls(f"point index {i}: {msg}")
        return out


def _finish(
    ground: np.ndarray,
    method: str,
    iterations: np.ndarray,
    fails: _Failures,
    history: list[MonoplotStep],
    errors: str,
) -> MonoplotResult:
    status = fails.status.astype(str)
    ok = status == "ok"
    ground = ground.copy()
    ground[~ok] = np.nan
    result = MonoplotResult(
        ground=ground,
        method=method,
        iterations=iterations,
        converged=ok,
        status=status,
        history=history,
        errors=fails.errors(),
    )
    if errors == "raise" and result.errors:
        raise result.errors[min(result.errors)]
    return result


def _rays(photo: Photo, xy: np.ndarray, fails: _Failures) -> np.ndarray:
    d = image_ray(photo, xy)
    up = d[:, 2] >= -1e-12
    fails.mark(np.flatnonzero(up), "above horizon")
    return d


def _first_crossing(
    dem: DEM, C: np.ndarray, d: np.ndarray, t_start: np.ndarray, t_end: np.ndarray, step: float, interpolation: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """First t in (t_start, t_end] where the ray C + t d goes below the terrain.

    Returns t_above, t_below (the bracket; NaN where no crossing), and ``holed`` (True where a
    sample before the crossing or the end fell into a no-data hole inside the DEM's domain, so
    that a ray with no crossing can be told "DEM hole" rather than "outside DEM").
    """
    n = d.shape[0]
    t_above = t_start.copy()
    t_below = np.full(n, np.nan)
    holed = np.zeros(n, dtype=bool)
    xmin, ymin, xmax, ymax = dem.valid_bounds
    dt = step / np.maximum(np.hypot(d[:, 0], d[:, 1]), 0.05)
    active = np.flatnonzero(t_end > t_start)
    t = t_start.copy()
    while active.size:
        t[active] = np.minimum(t[active] + dt[active], t_end[active])
        P = C + t[active, None] * d[active]
        h = dem.height(P[:, 0], P[:, 1], method=interpolation, outside="mask")
        outside = np.ma.getmaskarray(h)
        g = P[:, 2] - np.ma.filled(h, -np.inf)
        below = g <= 0
        inside = (P[:, 0] >= xmin) & (P[:, 0] <= xmax) & (P[:, 1] >= ymin) & (P[:, 1] <= ymax)
        holed[active[outside & inside]] = True
        hit = active[below]
        t_below[hit] = t[hit]
        not_hit = ~below
        t_above[active[not_hit]] = t[active[not_hit]]
        done = below | (t[active] >= t_end[active])
        active = active[~done]
    return t_above, t_below, holed


def _refine(
    dem: DEM,
    C: np.ndarray,
    d: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    tol: float,
    interpolation: str,
    max_steps: int = 60,
) -> tuple[np.ndarray, np.ndarray]:
    """Illinois (modified false position) on g(t) = ray height - terrain height, bracket [a, b]."""

    def g(t: np.ndarray, idx: np.ndarray) -> np.ndarray:
        P = C + t[:, None] * d[idx]
        return P[:, 2] - dem.height(P[:, 0], P[:, 1], method=interpolation, outside="mask").filled(np.nan)

    a, b = a.copy(), b.copy()
    everything = np.arange(a.shape[0])
    ga, gb = g(a, everything), g(b, everything)
    steps = np.zeros(a.shape, dtype=int)
    side = np.zeros(a.shape, dtype=int)
    active = np.flatnonzero(np.abs(gb) > tol)
    t = b.copy()
    for _ in range(max_steps):
        if active.size == 0:
            break
        A, B, GA, GB = a[active], b[active], ga[active], gb[active]
        tn = B - GB * (B - A) / (GB - GA)
        bad = ~np.isfinite(tn) | (tn <= np.minimum(A, B)) | (tn >= np.maximum(A, B))
        tn[bad] = 0.5 * (A[bad] + B[bad])
        gn = g(tn, active)
        steps[active] += 1
        t[active] = tn
        # keep the bracket: g(a) > 0 >= g(b)
        pos = gn > 0
        ia, ib = active[pos], active[~pos]
        a[ia], ga[ia] = tn[pos], gn[pos]
        gb[ia[side[ia] == 1]] *= 0.5  # Illinois: halve the stale end
        side[ia] = 1
        b[ib], gb[ib] = tn[~pos], gn[~pos]
        ga[ib[side[ib] == -1]] *= 0.5
        side[ib] = -1
        conv = (np.abs(gn) <= tol) | (np.abs(B - A) * np.abs(d[active, 2]) <= tol * 1e-3)
        active = active[~conv]
    return t, steps


def _t_at_height(C: np.ndarray, d: np.ndarray, Z: float) -> np.ndarray:
    return (Z - C[2]) / d[:, 2]


def _march_start(dem: DEM, C: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, float]:
    """Where a march down the rays starts: t just above the highest terrain, or at the camera if that is lower.

    Returns the ray parameters t (>= 0) and the start height, m.
    """
    z_top = min(dem.max_height + 1.0, C[2])
    return np.maximum(_t_at_height(C, d, z_top), 0.0), z_top


def _in_blocks(
    func: Callable[..., MonoplotResult], photo: Photo, dem: DEM, xy: np.ndarray, errors: str, **kwargs: object
) -> MonoplotResult:
    """Run ``func`` on blocks of :data:`BLOCK` rays, on a few threads (NumPy releases the GIL)."""
    block = BLOCK
    parts = block_map(
        lambda s: func(photo, dem, xy[s : s + block], errors="flag", **kwargs), block_starts(xy.shape[0], block)
    )
    fails = _Failures(xy.shape[0])
    fails.status = np.concatenate([p.status for p in parts]).astype(object)
    return _finish(
        np.concatenate([p.ground for p in parts]),
        parts[0].method,
        np.concatenate([p.iterations for p in parts]),
        fails,
        [],
        errors,
    )


def monoplot_robust(
    photo: Photo,
    dem: DEM,
    xy: npt.ArrayLike,
    *,
    step: float | None = None,
    tol: float = 0.001,
    interpolation: str = "bilinear",
    errors: str = "raise",
) -> MonoplotResult:
    """Monoplotting by marching along the ray to the first surface crossing.

    Each ray is followed from the perspective centre's side -- from the height just above
    the highest DEM cell, or from the camera if that is lower -- downwards in steps of
    ``step`` horizontal metres; the first step that ends below the terrain brackets the
    crossing, which the Illinois variant of false position refines until the ray and the
    terrain differ by less than ``tol`` in height. It finds the first visible surface, on
    any slope.

    Parameters
    ----------
    photo : Photo
    dem : DEM
    xy : array_like, shape (N, 2) or (2,)
        Image coordinates, mm.
    step : float, optional
        Horizontal marching step, m (default: half the DEM cell size). Terrain features
        narrower than the step may be skipped.
    tol : float
        Height tolerance of the crossing, m (default 0.001).
    interpolation : {"bilinear", "bicubic", "nearest"}
        DEM interpolation.
    errors : {"raise", "flag"}
        Raise the first point's error, or flag failed points (NaN, ``status``).

    Returns
    -------
    MonoplotResult
        ``iterations`` counts the refinement steps.

    Raises
    ------
    BehindCameraError
        A ray at or above the horizon, or the camera below the terrain.
    OutsideDemError
        The ray leaves the DEM before it reaches the terrain.
    """
    xy = _check(photo, dem, xy, errors)
    n = xy.shape[0]
    if n > BLOCK:
        return _in_blocks(monoplot_robust, photo, dem, xy, errors, step=step, tol=tol, interpolation=interpolation)
    step = 0.5 * dem.cell_size if step is None else positive_number(step, "step", unit="m")
    tol = positive_number(tol, "tol", unit="m")
    fails = _Failures(n)
    C = photo.centre
    d = _rays(photo, xy, fails)
    ok = np.flatnonzero(fails.status == "ok")
    ground = np.full((n, 3), np.nan)
    iterations = np.zeros(n, dtype=int)
    if ok.size:
        dd = d[ok]
        t0, z_top = _march_start(dem, C, dd)
        t1 = _t_at_height(C, dd, dem.min_height - 1.0)
        if z_top == C[2]:  # camera among the hills: is it above the terrain where it stands?
            h = dem.height(C[0], C[1], method=interpolation, outside="mask")
            if not np.ma.is_masked(h) and float(h) >= C[2]:
                fails.mark(ok, "camera below terrain")
                return _finish(ground, "robust", iterations, fails, [], errors)
        ta, tb, holed = _first_crossing(dem, C, dd, t0, t1, step, interpolation)
        miss = np.isnan(tb)
        fails.mark(ok[miss & holed], "DEM hole")
        fails.mark(ok[miss & ~holed], "outside DEM")
        hit = ~miss
        if np.any(hit):
            t, steps = _refine(dem, C, dd[hit], ta[hit], tb[hit], tol, interpolation)
            P = C + t[:, None] * dd[hit]
            P[:, 2] = dem.height(P[:, 0], P[:, 1], method=interpolation, outside="mask").filled(np.nan)
            ground[ok[hit]] = P
            iterations[ok[hit]] = steps
            fails.mark(ok[hit][~np.isfinite(P[:, 2])], "outside DEM")
    return _finish(ground, "robust", iterations, fails, [], errors)


def _lecture_step(
    n: int, active: np.ndarray, P: np.ndarray, hz: np.ndarray, dxy: np.ndarray, dz: np.ndarray
) -> MonoplotStep:
    """One pass of the loop for the history: the ``active`` rays' values, NaN for the others."""
    step = MonoplotStep(
        on_ray=np.full((n, 3), np.nan),
        on_dem=np.full((n, 3), np.nan),
        change_xy=np.full(n, np.nan),
        change_z=np.full(n, np.nan),
    )
    step.on_ray[active] = P
    step.on_dem[active] = np.column_stack([P[:, :2], hz])
    step.change_xy[active], step.change_z[active] = dxy, dz
    return step


def _lecture_passes(
    photo: Photo,
    dem: DEM,
    d: np.ndarray,
    fails: _Failures,
    Z0: float,
    *,
    tol: float,
    max_iter: int,
    interpolation: str,
    keep: bool,
) -> tuple[np.ndarray, np.ndarray, list[MonoplotStep]]:
    """The lecture's loop for the rays ``d`` still "ok" in ``fails``, from the plane at height ``Z0``.

    Marks the rays that leave the DEM, oscillate or do not converge; returns the ground points,
    the passes per ray and (with ``keep``) the history.
    """
    n = d.shape[0]
    C = photo.centre
    iterations = np.zeros(n, dtype=int)
    steps = []
    ground = np.full((n, 3), np.nan)
    # the rays still iterating, kept compact (their original indices in `active`)
    active = np.flatnonzero(fails.status == "ok")
    da = d[active]
    Z = np.full(active.size, Z0)
    prev_xy = np.full((active.size, 2), np.inf)
    prev_dz = np.full(active.size, np.inf)
    growing = np.zeros(active.size, dtype=int)
    z_cap = C[2] - 1e-6  # a pass above the camera would turn the ray around
    for it in range(1, max_iter + 1):
        if active.size == 0:
            break
        P = ray_point_at_height(C, da, np.minimum(Z, z_cap), name=photo.name)
        h = dem.height(P[:, 0], P[:, 1], method=interpolation, outside="mask")
        out = np.ma.getmaskarray(h)
        hz = np.ma.getdata(h)
        dxy = np.hypot(P[:, 0] - prev_xy[:, 0], P[:, 1] - prev_xy[:, 1])
        dz = np.abs(hz - P[:, 2])
        if keep:
            steps.append(_lecture_step(n, active, P, hz, dxy, dz))
        done = ~out & (dxy < tol) & (dz < tol)
        # oscillation / divergence: |dZ| not shrinking for three passes in a row
        growing = np.where(dz < 0.95 * prev_dz, 0, growing + 1)
        osc = ~out & ~done & (growing >= 3)
        stop = out | done | osc
        if np.any(stop):
            fin = active[stop]
            iterations[fin] = it
            ground[fin, :2] = P[stop, :2]
            ground[fin, 2] = hz[stop]
            fails.mark(active[out], "outside DEM")
            fails.mark(active[osc], "oscillating")
            go = ~stop
            active, da, P, hz, dz, growing = active[go], da[go], P[go], hz[go], dz[go], growing[go]
        prev_xy = P[:, :2]
        prev_dz = dz
        Z = hz
    iterations[active] = max_iter
    fails.mark(active, "no convergence")
    return ground, iterations, steps


def _mark_hidden(
    dem: DEM, C: np.ndarray, d: np.ndarray, ground: np.ndarray, fails: _Failures, tol: float, interpolation: str
) -> None:
    """Mark the converged points that the ray meets the terrain before ("hidden surface")."""
    conv = np.flatnonzero(fails.status == "ok")
    if conv.size == 0:
        return
    dd = d[conv]
    t_pt = np.einsum("ij,ij->i", ground[conv] - C, dd)
    t0, _ = _march_start(dem, C, dd)
    # a crossing more than a few tolerances before the point means the point is hidden
    t_end = t_pt - np.maximum(10 * tol, 0.05 * dem.cell_size) / np.abs(dd[:, 2]).clip(0.05)
    _, tb, _ = _first_crossing(dem, C, dd, t0, np.maximum(t_end, t0), 0.5 * dem.cell_size, interpolation)
    fails.mark(conv[np.isfinite(tb)], "hidden surface")


def monoplot_lecture(
    photo: Photo,
    dem: DEM,
    xy: npt.ArrayLike,
    *,
    tol: float = 0.001,
    max_iter: int = 50,
    start_height: float | None = None,
    interpolation: str = "bilinear",
    history: bool | None = None,
    check_visibility: bool = True,
    errors: str = "raise",
) -> MonoplotResult:
    """Monoplotting by the lecture's iteration between inverse collinearity and the DEM.

    Parameters
    ----------
    photo : Photo
    dem : DEM
    xy : array_like, shape (N, 2) or (2,)
        Image coordinates, mm.
    tol : float
        Stop when the planimetric and the height change are both below ``tol`` m (0.001).
    max_iter : int
        Iteration limit.
    start_height : float, optional
        Height of the first plane, m (default: the DEM's mean height, as the lecture).
    interpolation : {"bilinear", "bicubic", "nearest"}
        DEM interpolation.
    history : bool, optional
        Keep every pass (default: only for N <= 1000).
    check_visibility : bool, default True
        After convergence, check that the ray does not meet the terrain before the point
        (else status "hidden surface"): the loop can settle on a surface behind a ridge.
    errors : {"raise", "flag"}
        Raise the first point's error, or flag failed points (NaN, ``status``).

    Returns
    -------
    MonoplotResult

    Raises
    ------
    ConvergenceError
        Oscillation or divergence (detected when |dZ| stops shrinking), no convergence
        within ``max_iter``, or a hidden surface.
    OutsideDemError
        A pass lands outside the DEM.
    BehindCameraError
        A ray at or above the horizon.
    """
    xy = _check(photo, dem, xy, errors)
    n = xy.shape[0]
    keep = (n <= 1000) if history is None else bool(history)
    if n > BLOCK and not keep:
        return _in_blocks(
            monoplot_lecture,
            photo,
            dem,
            xy,
            errors,
            start_height=start_height,
            tol=tol,
            max_iter=max_iter,
            interpolation=interpolation,
            history=False,
            check_visibility=check_visibility,
        )
    max_iter = positive_int(max_iter, "max_iter")
    tol = positive_number(tol, "tol", unit="m")
    Z0 = dem.mean_height if start_height is None else finite_number(start_height, "start_height", unit="m")
    if not Z0 < photo.Z0:
        raise BehindCameraError(f"the start height {Z0:.3f} m is not below the camera (Z0 = {photo.Z0} m)")
    fails = _Failures(n)
    d = _rays(photo, xy, fails)
    ground, iterations, steps = _lecture_passes(
        photo, dem, d, fails, Z0, tol=tol, max_iter=max_iter, interpolation=interpolation, keep=keep
    )
    if check_visibility:
        _mark_hidden(dem, photo.centre, d, ground, fails, tol, interpolation)
    return _finish(ground, "lecture", iterations, fails, steps, errors)


def monoplot(photo: Photo, dem: DEM, xy: npt.ArrayLike, method: str = "lecture", **kwargs: object) -> MonoplotResult:
    """Monoplot image points with ``method="lecture"`` (:func:`monoplot_lecture`) or ``"robust"``."""
    if choice(method, "method", ("lecture", "robust")) == "lecture":
        return monoplot_lecture(photo, dem, xy, **kwargs)
    return monoplot_robust(photo, dem, xy, **kwargs)


def lecture_convergence_factor(photo: Photo, dem: DEM, ground: npt.ArrayLike) -> np.ma.MaskedArray:
    """Contraction factor k of the lecture loop at ground points (it converges where k < 1).

    k = |dh/dX dx + dh/dY dy| / |dz| for the unit ray direction (dx, dy, dz) towards the
    point: the terrain's rise along the ray's horizontal run per metre of the ray's
    descent, i.e. tan(off-nadir angle) x tan(terrain slope along the ray).

    Parameters
    ----------
    photo : Photo
    dem : DEM
    ground : array_like, shape (..., 3)
        Ground points, m (e.g. the robust monoplot's result; NaN rows, as a flagged result
        has for failed rays, come back masked).

    Returns
    -------
    k : numpy.ma.MaskedArray, shape (...)
        Dimensionless; masked outside the DEM and for NaN points.
    """
    g = np.ma.filled(np.ma.asarray(ground, dtype=float), np.nan)
    missing = ~np.isfinite(g).all(axis=-1)  # e.g. the NaN rows of a flagged monoplot result
    g = np.where(missing[..., None], photo.centre - [0.0, 0.0, 1.0], g)
    d = g - photo.centre
    gx, gy = dem.gradient(
        np.ma.masked_where(missing, g[..., 0]), np.ma.masked_where(missing, g[..., 1]), outside="mask"
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.ma.masked_where(missing, np.ma.abs(gx * d[..., 0] + gy * d[..., 1]) / np.abs(d[..., 2]))
