"""Visibility: which ground a photo's camera sees, for orthophotos with occlusion masking.

Without a visibility test, ground hidden behind a ridge still maps to a pixel -- the
one that shows the ridge -- and the orthophoto fills the hidden area with a "ghost"
copy of the ridge.  A ground point P is *hidden* when the ray from P towards the
perspective centre C passes below the terrain (the DEM's bilinear surface) somewhere more
than ``tolerance`` metres from P.

Three ways to answer it here:

* :func:`hidden_from_camera` follows each point's ray towards the camera in steps that
  cannot skip the terrain (a ray march; simple, and the reference of the tests);
* :func:`hidden_exact` walks the DEM cells under the ray one by one and intersects the ray
  with each cell's bilinear surface, a parabola along the ray: exact, and a few cells per
  point;
* :mod:`photolib.horizon` decides almost every cell of an orthophoto at once, by the
  angle-based method of Habib et al. (2007) on a polar grid around the nadir point, with
  bounds that say where it cannot decide.

:class:`Occlusion` combines the last two for the block engine
(:class:`photolib.gridmap.GridMapper`): the polar test for every cell, :func:`hidden_exact`
for the few it leaves undecided, so the mask equals :func:`hidden_exact` cell for cell.
:func:`depth_map` is the image-space view of the same question (first-surface distances on
a grid of image points, :func:`first_surface_distance`); :func:`footprint_on_dem` finds
where the image's edge meets the terrain.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ._checks import coordinates, instance_of, number, positive_number
from .dem import DEM
from .errors import InputError
from .horizon import Horizon, bilinear_coefficients
from .monoplot import BLOCK as MONOPLOT_BLOCK
from .monoplot import monoplot_robust
from .orientation import Photo
from .plausibility import MAX_ABS_GROUND, check_coordinate_range
from .rectify import nominal_gsd
from .sensor import Sensor

__all__ = [
    "first_surface_distance",
    "dem_lipschitz",
    "hidden_from_camera",
    "hidden_exact",
    "DepthMap",
    "depth_map",
    "footprint_on_dem",
    "Occlusion",
]


def first_surface_distance(
    photo: Photo, dem: DEM, xy: npt.ArrayLike, *, step: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Distance from the perspective centre to the first terrain surface along image rays, m.

    Parameters
    ----------
    photo : Photo
    dem : DEM
    xy : array_like, shape (N, 2)
        Photo coordinates, mm.
    step : float, optional
        Horizontal marching step of :func:`~photolib.monoplot.monoplot_robust`, m
        (default half a DEM cell).  A ray that only grazes a crest runs through the
        terrain for less than a step and may miss it: use about the orthophoto's cell
        size where that matters.

    Returns
    -------
    distance : ndarray, shape (N,)
        m; ``inf`` where the ray meets no terrain inside the DEM (it leaves the DEM or
        points at or above the horizon): nothing there can hide anything.
    ground : ndarray, shape (N, 3)
        The first surface points, m (NaN where the distance is inf).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> dem = DEM.from_function(lambda X, Y: 0 * X + 100.0, x_origin=0.0, y_origin=1000.0,
    ...                         cell_size=10.0, shape=(101, 101))
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1100)
    >>> d, g = first_surface_distance(ph, dem, [[0.0, 0.0], [30.0, 40.0], [900.0, 0.0]])
    >>> np.round(d, 3).tolist()          # 1000 m, 1000 * sqrt(1 + 0.5**2) m, outside the DEM
    [1000.0, 1118.034, inf]
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    r = monoplot_robust(photo, dem, xy, errors="flag", step=step)
    ok = r.status == "ok"
    dist = np.full(xy.shape[0], np.inf)
    dist[ok] = np.linalg.norm(r.ground[ok] - photo.centre, axis=1)
    return dist, r.ground


def dem_lipschitz(dem: DEM) -> float:
    """An upper bound of the slope |grad Z| of the DEM's bilinear surface (dimensionless).

    On a bilinear cell the gradient's components are linear between the slopes of the
    cell's edges, so sqrt(max|dZ/dX|^2 + max|dZ/dY|^2) over the edges bounds it.

    Examples
    --------
    >>> dem = DEM.from_function(lambda X, Y: 0.3 * X - 0.4 * Y, x_origin=0.0, y_origin=10.0,
    ...                         cell_size=1.0, shape=(11, 11))
    >>> round(dem_lipschitz(dem), 12)
    0.5
    """
    h = dem.heights
    with np.errstate(invalid="ignore"):
        gx = np.nanmax(np.abs(np.diff(h, axis=1))) if h.shape[1] > 1 else 0.0
        gy = np.nanmax(np.abs(np.diff(h, axis=0))) if h.shape[0] > 1 else 0.0
    return float(np.hypot(np.nan_to_num(gx), np.nan_to_num(gy)) / dem.cell_size)


def hidden_from_camera(
    photo: Photo,
    dem: DEM,
    ground: npt.ArrayLike,
    *,
    tolerance: float = 1.0,
    step: float | None = None,
    lipschitz: float | None = None,
) -> tuple[np.ndarray, int]:
    """Whether terrain lies between ground points and the camera: a ray march towards the camera.

    From each point P the ray towards the perspective centre C is followed, starting
    ``tolerance`` metres away from P, until it rises above the highest terrain.  P is
    hidden when the ray is below the DEM's (bilinear) surface anywhere on the way: then
    the first surface the camera sees along that ray lies more than ``tolerance`` in
    front of P.  The steps are safe: with the ray's height above the terrain g and the
    surface's slope bound L (:func:`dem_lipschitz`), the gap cannot close within
    g / (|u_Z| + L |u_XY|) metres along the unit ray u, so the march takes that step (at
    least ``step``); only a ray that comes within about ``step`` of the surface can slip
    through it unseen.

    Parameters
    ----------
    photo : Photo
    dem : DEM
    ground : array_like, shape (N, 3)
        Points on the terrain, m.
    tolerance : float
        m along the ray; terrain closer to P than that does not hide it.
    step : float, optional
        Smallest step, m along the ray (default: a hundredth of a DEM cell).
    lipschitz : float, optional
        Slope bound of the DEM (default :func:`dem_lipschitz`; pass it when calling often).

    Returns
    -------
    hidden : ndarray of bool, shape (N,)
    steps : int
        Passes of the march (for the curious).

    Raises
    ------
    InputError
        ``photo`` or ``dem`` of the wrong type; ``ground`` not of shape (N, 3) (or (3,) for one
        point) or not finite, or a point at the perspective centre; ``tolerance``, ``step`` or
        ``lipschitz`` not a finite number >= 0 (``step`` > 0).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.workbook.scene import ridge_dem
    >>> ph = Photo(Camera(0, 0, 150.0), 0, 0, 0, 700, 750, 1100)
    >>> hidden, _ = hidden_from_camera(ph, ridge_dem(), [[1020.0, 750.0, 100.0], [1080.0, 750.0, 100.0]])
    >>> hidden.tolist()                     # 20 m behind the crest hidden, 80 m behind visible
    [True, False]
    """
    P, tolerance, step, L = _march_inputs(photo, dem, ground, tolerance, step, lipschitz)
    n = P.shape[0]
    hidden = np.zeros(n, dtype=bool)
    if n == 0:
        return hidden, 0
    C = photo.centre
    v = C - P
    dist = np.linalg.norm(v, axis=1)
    if not np.all(dist > 0):
        raise InputError(
            f"ground point {int(np.argmin(dist)) + 1} is at the perspective centre of photo {photo.name!r}: "
            "it has no ray to follow"
        )
    u = v / dist[:, None]
    rate = np.maximum(np.abs(u[:, 2]) + L * np.hypot(u[:, 0], u[:, 1]), 1e-12)  # gap closing speed, per metre
    with np.errstate(divide="ignore", invalid="ignore"):
        s_end = np.where(u[:, 2] > 0, (dem.max_height - P[:, 2]) / u[:, 2], dist)
    s_end = np.minimum(s_end, dist)
    s = np.full(n, float(tolerance))
    active = np.flatnonzero(s < s_end)
    passes = 0
    while active.size:
        passes += 1
        Q = P[active] + s[active, None] * u[active]
        h = dem.height(Q[:, 0], Q[:, 1], outside="mask")
        gap = Q[:, 2] - np.ma.filled(h, -np.inf)  # outside the DEM nothing blocks
        below = gap <= 0
        hidden[active[below]] = True
        s[active] += np.maximum(gap / rate[active], step)
        keep = ~below & (s[active] < s_end[active])
        active = active[keep]
    return hidden, passes


def _march_inputs(
    photo: Photo, dem: DEM, ground: npt.ArrayLike, tolerance: object, step: object, lipschitz: object
) -> tuple[np.ndarray, float, float, float]:
    """The checked inputs of :func:`hidden_from_camera`: points (N, 3), tolerance, step and slope bound."""
    instance_of(photo, Photo, "photo")
    instance_of(dem, DEM, "dem")
    if isinstance(ground, (list, tuple)) and len(ground) == 0:
        ground = np.empty((0, 3))
    P = coordinates(ground, 3, "ground points (X, Y, Z)", rows=True)
    check_coordinate_range(P, MAX_ABS_GROUND, "ground points (X, Y, Z)", "m")
    tolerance = positive_number(tolerance, "tolerance", unit="m", allow_zero=True)
    step = dem.cell_size / 100 if step is None else positive_number(step, "step", unit="m")
    L = dem_lipschitz(dem) if lipschitz is None else positive_number(lipschitz, "lipschitz", allow_zero=True)
    return P, tolerance, step, L


def hidden_exact(
    photo: Photo,
    dem: DEM,
    ground: npt.ArrayLike,
    *,
    tolerance: float = 1.0,
    reach: npt.ArrayLike | None = None,
    coefficients: np.ndarray | None = None,
) -> tuple[np.ndarray, int]:
    """Whether terrain lies between ground points and the camera: exact, DEM cell by DEM cell.

    The ray from P towards the perspective centre C is followed over the DEM cells that
    its ground track crosses, in order (a 2-D DDA).  On one cell the DEM's bilinear
    surface along the track is a parabola in the horizontal distance t from P (m), and the
    ray is the line Z_P + s t, s = (Z0 - Z_P) / (horizontal distance from P to C); P is
    hidden when the parabola reaches the line at a distance more than ``tolerance`` metres
    along the ray from P.  The walk ends where the ray rises above the DEM's highest post,
    leaves the DEM (outside nothing blocks) or reaches ``reach``.  DEM cells with a
    no-data corner block nothing.

    Parameters
    ----------
    photo : Photo
        The camera C.
    dem : DEM
        The terrain (its bilinear surface).
    ground : array_like, shape (N, 3)
        The points P (X, Y, Z), m.
    tolerance : float
        Terrain within this distance of P along the ray, m, does not hide P.
    reach : float or array_like, shape (N,), optional
        Horizontal distance from P, m, up to which the ray is followed (default: all the way).
    coefficients : ndarray, optional
        :func:`bilinear_coefficients` of the DEM (pass them when calling often).

    Returns
    -------
    hidden : ndarray of bool, shape (N,)
    passes : int
        DEM cells walked by the longest ray.

    Examples
    --------
    A vertical photo west of :func:`photolib.workbook.scene.ridge_dem`'s crest (X = 1000 m):

    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.workbook import scene
    >>> points = [[1020.0, 750.0, 100.0], [1080.0, 750.0, 100.0]]  # 20 and 80 m behind the crest
    >>> above = Photo(Camera(0, 0, 150.0), 0, 0, 0, 700, 750, 1100)
    >>> [hidden_exact(above, scene.ridge_dem(), points, reach=r)[0].tolist() for r in (None, 5.0)]
    [[True, False], [False, False]]

    Followed only 5 m back, the first ray stops short of the ridge's flank.
    """
    P = np.asarray(ground, dtype=float).reshape(-1, 3)
    hidden = np.zeros(P.shape[0], dtype=bool)
    coef = bilinear_coefficients(dem) if coefficients is None else coefficients
    walk = _CellWalk(photo, dem, P, float(tolerance), reach)
    passes = 0
    while walk.alive:
        passes += 1
        index = walk.index  # before the step, which may drop the rays that are done
        hidden[index[walk.step(coef)]] = True
    return hidden, passes


class _CellWalk:
    """The rays of :func:`hidden_exact`, in DEM column/row units, each in its current DEM cell (i, j).

    Rays that are done stay in the arrays, inert (``end`` = -inf), until a quarter of them
    are done; then the arrays are compacted.
    """

    #: The per-ray arrays.
    ARRAYS = ("index", "Z", "s", "t_min", "end", "col", "row", "a", "b", "inv_a", "inv_b", "t0", "i", "j", "si", "sj")

    def __init__(self, photo: Photo, dem: DEM, P: np.ndarray, tolerance: float, reach: npt.ArrayLike | None) -> None:
        c = dem.cell_size
        self.ny, self.nx = dem.shape[0] - 1, dem.shape[1] - 1
        dX, dY, dZ = photo.X0 - P[:, 0], photo.Y0 - P[:, 1], photo.Z0 - P[:, 2]
        d = np.hypot(dX, dY)
        ok = d > 0  # straight below the camera the ray is vertical: nothing but P itself is under it
        d1 = np.where(ok, d, 1.0)
        s = dZ / d1  # the ray's rise per horizontal metre
        end = np.minimum(d, np.where(s > 0, (dem.max_height - P[:, 2]) / np.where(s > 0, s, 1.0), d))
        if reach is not None:
            end = np.minimum(end, np.broadcast_to(np.asarray(reach, dtype=float), end.shape))
        t_min = tolerance * d / np.sqrt(d * d + dZ * dZ)
        self.index = k = np.flatnonzero(ok & (end > t_min))
        self.Z, self.s, self.t_min, self.end = P[k, 2], s[k], t_min[k], end[k]
        self.col, self.row = (P[k, 0] - dem.x_origin) / c, (dem.y_origin - P[k, 1]) / c
        self.a, self.b = dX[k] / d1[k] / c, -dY[k] / d1[k] / c  # columns, rows per horizontal metre
        with np.errstate(divide="ignore"):  # +inf for a ray parallel to an axis (also for -0.0)
            self.inv_a = np.where(self.a == 0, np.inf, 1 / self.a)
            self.inv_b = np.where(self.b == 0, np.inf, 1 / self.b)
        self.t0 = np.zeros(k.size)
        self.i = np.clip(np.floor(self.row), 0, self.ny - 1).astype(np.intp)
        self.j = np.clip(np.floor(self.col), 0, self.nx - 1).astype(np.intp)
        self.si, self.sj = np.sign(self.b).astype(np.intp), np.sign(self.a).astype(np.intp)
        self.alive = k.size

    def step(self, coef: np.ndarray) -> np.ndarray:
        """Test every ray on its current DEM cell, move it into the next; the rays that hit (bool, shape (n,))."""
        i, j, a, b = self.i, self.j, self.a, self.b
        with np.errstate(invalid="ignore"):  # 0 x inf: a ray parallel to the axis, on an edge, never crosses it
            tc = np.nan_to_num((j + (self.sj >= 0) - self.col) * self.inv_a, nan=np.inf)  # to the next column edge ...
            tr = np.nan_to_num((i + (self.si >= 0) - self.row) * self.inv_b, nan=np.inf)  # ... and row edge, m
        across_col = tc <= tr
        t1 = np.minimum(np.minimum(tc, tr), self.end)
        lo = np.maximum(self.t0, self.t_min)
        z, bu, bv, e = (c.take(i * self.nx + j) for c in coef)
        u0, v0 = self.col - j, self.row - i
        A = z + bu * u0 + bv * v0 + e * u0 * v0 - self.Z  # surface minus ray at t = 0 ...
        B = bu * a + bv * b + e * (u0 * b + v0 * a) - self.s  # ... its slope ...
        E = e * a * b  # ... and its curvature: f(t) = A + B t + E t^2 on [lo, t1]
        with np.errstate(divide="ignore", invalid="ignore"):
            tv = np.minimum(np.maximum(-B / (2 * E), lo), t1)
            f = np.maximum(A + (B + E * lo) * lo, A + (B + E * t1) * t1)
            f = np.where(E < 0, np.maximum(f, A + (B + E * tv) * tv), f)
        hit = (lo <= t1) & (f >= 0)  # NaN (a no-data corner) compares False
        self.j, self.i, self.t0 = j + self.sj * across_col, i + self.si * ~across_col, t1
        done = hit | (t1 >= self.end) | (self.i.view(np.uintp) >= self.ny) | (self.j.view(np.uintp) >= self.nx)
        self.alive = self.index.size - int(np.count_nonzero(done))
        if self.alive < 0.75 * self.index.size:
            for name in self.ARRAYS:
                setattr(self, name, getattr(self, name)[~done])
        else:  # inert: nowhere to go, nothing to hit
            self.end[done], self.si[done], self.sj[done], self.i[done], self.j[done] = -np.inf, 0, 0, 0, 0
        return hit


@dataclass
class DepthMap:
    """First-surface distances on a coarse grid of image points (:func:`depth_map`).

    Attributes
    ----------
    rows : ndarray, shape (ny,)
        Pixel row positions of the grid lines (from -0.5 to H - 0.5), px.
    cols : ndarray, shape (nx,)
        Pixel column positions, px.
    distance : ndarray of float32, shape (ny, nx)
        Distance from the perspective centre to the first surface, m (inf: none).
    ground : ndarray, shape (ny, nx, 3)
        The first surface points, m (NaN where none).
    ambiguous : ndarray of bool, shape (ny - 1, nx - 1)
        Coarse cells where bilinear interpolation of the distance is not trusted: a
        corner's second difference exceeds the tolerance (an occlusion edge, where the
        distance jumps from a ridge to the ground behind it), or a corner ray misses the DEM.
    tolerance : float
        m.
    spacing : float
        Grid spacing, px.
    """

    rows: np.ndarray
    cols: np.ndarray
    distance: np.ndarray
    ground: np.ndarray = field(repr=False)
    ambiguous: np.ndarray = field(repr=False)
    tolerance: float = 1.0
    spacing: float = 8.0


def depth_map(
    photo: Photo, sensor: Sensor, dem: DEM, *, spacing: float | None = None, tolerance: float = 1.0
) -> DepthMap:
    """The depth map of a photo: first-surface distances on a coarse grid of image points.

    Parameters
    ----------
    photo : Photo
    sensor : Sensor
    dem : DEM
    spacing : float, optional
        Grid spacing, px (default: about half a DEM cell on the ground at the nominal
        GSD, at least 2 px).
    tolerance : float
        Depth tolerance, m: the threshold of the second differences that mark a coarse
        cell as ambiguous (see :class:`DepthMap`).

    Returns
    -------
    DepthMap
    """
    H, W = sensor.shape
    if spacing is None:
        gsd = nominal_gsd(photo, sensor, min(dem.mean_height, photo.Z0 - 1.0))
        spacing = max(2.0, math.floor(0.5 * dem.cell_size / gsd))
    spacing = number(spacing, "depth map spacing", unit="px")
    if not (math.isfinite(spacing) and spacing > 0):
        raise InputError(f"depth map spacing must be a positive number of pixels, got {spacing!r}")
    ny = max(2, int(math.ceil(H / spacing)) + 1)
    nx = max(2, int(math.ceil(W / spacing)) + 1)
    rows = np.linspace(-0.5, H - 0.5, ny)
    cols = np.linspace(-0.5, W - 0.5, nx)
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    x, y = sensor.pixel_to_photo(rr.ravel(), cc.ravel())
    xy = np.column_stack([x, y])
    # in pieces of two monoplot blocks: two threads at a time, and their temporaries freed in between
    piece = 2 * MONOPLOT_BLOCK
    parts = [first_surface_distance(photo, dem, xy[s : s + piece]) for s in range(0, xy.shape[0], piece)]
    dist = np.concatenate([p[0] for p in parts])
    ground = np.concatenate([p[1] for p in parts])
    D = dist.reshape(ny, nx)
    return DepthMap(
        rows=rows,
        cols=cols,
        distance=D.astype(np.float32),
        ground=ground.reshape(ny, nx, 3),
        ambiguous=_ambiguous_cells(D, tolerance),
        tolerance=float(tolerance),
        spacing=spacing,
    )


def _ambiguous_cells(D: np.ndarray, tolerance: float) -> np.ndarray:
    """Coarse cells (ny - 1, nx - 1) with a corner whose second difference of D exceeds ``tolerance``, or near inf."""
    ny, nx = D.shape
    bad = ~np.isfinite(D)
    Df = np.where(bad, 0.0, D)
    d2 = np.zeros((ny, nx))
    d2[1:-1] = np.abs(Df[:-2] - 2 * Df[1:-1] + Df[2:])
    d2[0], d2[-1] = d2[1], d2[-2]
    d2c = np.zeros((ny, nx))
    d2c[:, 1:-1] = np.abs(Df[:, :-2] - 2 * Df[:, 1:-1] + Df[:, 2:])
    d2c[:, 0], d2c[:, -1] = d2c[:, 1], d2c[:, -2]
    # a second difference is spoilt by a missing neighbour too
    near_bad = ndimage.binary_dilation(bad, np.ones((3, 3), bool))
    corner_bad = (np.maximum(d2, d2c) > tolerance) | near_bad
    return corner_bad[:-1, :-1] | corner_bad[1:, :-1] | corner_bad[:-1, 1:] | corner_bad[1:, 1:]


def footprint_on_dem(
    photo: Photo, sensor: Sensor, dem: DEM, *, spacing: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Where the image's outer edge meets the terrain (first surface), and what went wrong.

    Parameters
    ----------
    photo, sensor, dem
    spacing : float, optional
        Distance between edge points, px (default W / 64, at least 4).

    Returns
    -------
    ground : ndarray, shape (n, 3)
        Edge points on the terrain, m (NaN where the ray failed).
    status : ndarray of str, shape (n,)
        "ok", "outside DEM", "above horizon", ... (:func:`photolib.monoplot.monoplot_robust`).
    """
    spacing = max(4.0, sensor.width_px / 64) if spacing is None else float(spacing)
    rc = sensor.edge_pixels(spacing)
    xy = np.column_stack(sensor.pixel_to_photo(rc[:, 0], rc[:, 1]))
    r = monoplot_robust(photo, dem, xy, errors="flag")
    return r.ground, r.status


class Occlusion:
    """The visibility test of the module notes, for the cells of an orthophoto grid.

    Parameters
    ----------
    photo : Photo
    dem : DEM
    horizon : Horizon
        From :func:`polar_horizon` for the orthophoto's area.
    tolerance : float
        m along the ray.

    Called by the block engine with a block's X (cols,), Y (rows,), heights Z (rows, cols),
    pixel positions and candidate cells; returns the hidden cells.  ``exact`` counts the
    cells that :func:`hidden_exact` decided, ``tested`` all cells asked about.
    """

    def __init__(self, photo: Photo, dem: DEM, horizon: Horizon, tolerance: float) -> None:
        self.photo, self.dem, self.horizon = photo, dem, horizon
        self.tol = float(tolerance)
        self.coefficients = bilinear_coefficients(dem)
        self.exact = 0
        self.tested = 0
        self._lock = threading.Lock()

    def __call__(
        self, X: np.ndarray, Y: np.ndarray, Z: object, rows: np.ndarray, cols: np.ndarray, cand: np.ndarray
    ) -> np.ndarray:
        if np.ndim(Z) == 0:
            Z = np.full(cand.shape, Z, dtype=np.float32)
        hidden = np.zeros(cand.shape, dtype=bool)
        box, far_clear, near_clear, hidden_box = self.horizon.classify_box(X, Y, Z)
        n = 0
        if box is not None:  # outside the box every cell is visible
            inside = cand[box]
            hidden_box &= inside
            near = inside & far_clear & ~near_clear  # only the near band in doubt: the finer slope test first
            Xb, Yb, Zb = X[box[1]], Y[box[0]], Z[box]
            if near.any():
                jr, jc = np.nonzero(near)
                near[jr, jc] = ~self.horizon.corridor_clear(Xb[jc], Yb[jr], Zb[jr, jc])
            n = self._exact(hidden_box, Xb, Yb, Zb, *np.nonzero(near | (inside & ~far_clear & ~hidden_box)))
            hidden[box] = hidden_box
        with self._lock:
            self.exact += n
            self.tested += int(np.count_nonzero(cand))
        return hidden

    def _exact(
        self, hidden: np.ndarray, X: np.ndarray, Y: np.ndarray, Z: np.ndarray, jr: np.ndarray, jc: np.ndarray
    ) -> int:
        """Decide cells (jr, jc) of a block by :func:`hidden_exact`, into ``hidden``; how many."""
        if jr.size:
            Xu, Yu, Zu = X[jc], Y[jr], Z[jr, jc]
            ground = np.column_stack([Xu, Yu, Zu.astype(float)])
            reach = self.horizon.reach(Xu, Yu, Zu)
            hidden[jr, jc], _ = hidden_exact(
                self.photo, self.dem, ground, tolerance=self.tol, reach=reach, coefficients=self.coefficients
            )
        return int(jr.size)
