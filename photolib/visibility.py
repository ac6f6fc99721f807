"""Visibility: which ground a photo's camera sees, for orthophotos with occlusion masking.

Without a visibility test, ground hidden behind a ridge still maps to a pixel -- the
one that shows the ridge -- and the orthophoto fills the hidden area with a "ghost"
copy of the ridge.  A cell P is *visible* when the first terrain surface along the
ray from the perspective centre C towards P is P itself, i.e. when

    |P - C| <= D(x(P)) + tolerance,

where D(x) is the distance from C to the first surface along the image ray through the
photo point x (the *depth map*), found by :func:`photolib.monoplot.monoplot_robust`.

Method (chosen for bounded memory and speed: the depth map depends on the photo, not on
the output's size, and the per-cell work is a lookup):

* D is computed once on a coarse grid of image points, :func:`depth_map` (spacing about
  half a DEM cell on the ground), and interpolated bilinearly for every cell.
* Bilinear interpolation of D is wrong only where D is not smooth: at an occlusion edge,
  where D jumps from the near ridge to the far ground.  The error of linear
  interpolation is at most half the largest second difference of the samples around it
  for a kink, and the whole jump for a step; so a coarse cell is *ambiguous* when one of
  its four corners has a second difference (along rows or columns) above the tolerance,
  or a corner ray misses the DEM.  Cells that fall into an ambiguous coarse cell are
  decided exactly by a ray march from the cell towards the camera
  (:func:`hidden_from_camera`, with steps that cannot skip the terrain).
* A pre-pass tests every k-th cell (k x cell size about min(2 x tolerance, DEM cell / 4))
  and marks the coarse cells into which hidden ground projects; the full grid is tested
  only there.  Where nothing is hidden -- most of a near-vertical photo -- the test
  costs nothing per cell.

The result is exact (to ``tolerance``) wherever the depth map and the pre-pass resolve
the terrain, i.e. for hidden areas wider than their spacing on the ground; on the ridge
of the tests it agrees with plane geometry cell for cell.

Alternatives considered: marching along every cell's ray towards the camera is exact
but costs tens of DEM lookups per cell; a z-buffer of projected DEM cells needs
rasterising triangles and leaves holes on slopes facing the camera.

:class:`Occlusion` is the test as the block engine (:class:`photolib.gridmap.GridMapper`)
calls it for the cells of an orthophoto; :func:`footprint_on_dem` finds where the image's
edge meets the terrain.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ._checks import number
from .dem import DEM
from .errors import InputError
from .grid import Georeference
from .gridmap import DemHeights, collinearity_grid
from .monoplot import BLOCK as MONOPLOT_BLOCK
from .monoplot import monoplot_robust
from .orientation import Photo
from .rectify import nominal_gsd
from .sensor import Sensor

__all__ = [
    "first_surface_distance",
    "dem_lipschitz",
    "hidden_from_camera",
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

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.workbook.scene import ridge_dem
    >>> ph = Photo(Camera(0, 0, 150.0), 0, 0, 0, 700, 750, 1100)
    >>> hidden, _ = hidden_from_camera(ph, ridge_dem(), [[1020.0, 750.0, 100.0], [1080.0, 750.0, 100.0]])
    >>> hidden.tolist()                     # 20 m behind the crest hidden, 80 m behind visible
    [True, False]
    """
    P = np.asarray(ground, dtype=float).reshape(-1, 3)
    n = P.shape[0]
    hidden = np.zeros(n, dtype=bool)
    if n == 0:
        return hidden, 0
    C = photo.centre
    v = C - P
    dist = np.linalg.norm(v, axis=1)
    u = v / dist[:, None]
    L = dem_lipschitz(dem) if lipschitz is None else float(lipschitz)
    step = dem.cell_size / 100 if step is None else float(step)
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


@dataclass
class DepthMap:
    """First-surface distances on a coarse grid of image points (see the module notes).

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
        Coarse cells where the interpolated distance is not trusted.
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

    def at(self, rows: npt.ArrayLike, cols: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Interpolated distance (float32, m) and the ambiguity flag at pixel positions (rows, cols)."""
        gr, gc = self._position(rows, cols)
        d = ndimage.map_coordinates(self._finite, np.stack([gr, gc]), order=1, mode="nearest", output=np.float32)
        return d, self.ambiguous[self._cell(gr, gc)]

    def cell_of(self, rows: npt.ArrayLike, cols: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Indices (i, j) of the coarse cells that contain pixel positions (rows, cols), clipped to the map."""
        return self._cell(*self._position(rows, cols))

    def _position(self, rows: npt.ArrayLike, cols: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Fractional (row, col) in the coarse grid of pixel positions, float32."""
        gr = (np.asarray(rows, dtype=np.float32) - np.float32(self.rows[0])) * np.float32(1.0 / self._step_r)
        gc = (np.asarray(cols, dtype=np.float32) - np.float32(self.cols[0])) * np.float32(1.0 / self._step_c)
        return gr, gc

    def _cell(self, gr: np.ndarray, gc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (
            np.clip(gr.astype(np.intp), 0, self.ambiguous.shape[0] - 1),
            np.clip(gc.astype(np.intp), 0, self.ambiguous.shape[1] - 1),
        )

    def __post_init__(self) -> None:
        self._step_r = (self.rows[-1] - self.rows[0]) / (self.rows.size - 1)
        self._step_c = (self.cols[-1] - self.cols[0]) / (self.cols.size - 1)
        # inf cannot be interpolated; such corners are ambiguous anyway
        self._finite = np.where(np.isfinite(self.distance), self.distance, np.float32(1e9)).astype(np.float32)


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
        cell as ambiguous (see the module notes).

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
    photo, sensor, dem
    depth : DepthMap
    tolerance : float
        Depth tolerance, m.
    step : float
        Smallest step of the exact ray march (:func:`hidden_from_camera`), m.

    ``prepare`` runs the test on every k-th row and column of the grid and marks the
    depth-map cells into which hidden ground projects, one cell around them and the
    ambiguous cells connected to them; the full grid is then tested only where its
    cells fall into marked depth-map cells, so the cost follows the hidden area, not the
    grid size.  Hidden strips narrower than the pre-pass spacing that lie apart from any
    other hidden ground can be missed.
    """

    def __init__(self, photo: Photo, sensor: Sensor, dem: DEM, depth: DepthMap, tolerance: float, step: float) -> None:
        self.photo, self.sensor, self.dem, self.depth = photo, sensor, dem, depth
        self.tol = float(tolerance)
        self.step = float(step)  # smallest step of the exact ray march, m
        self.lipschitz = dem_lipschitz(dem)
        self.exact = 0
        self.tested = 0
        self.marked = None
        self._lock = threading.Lock()

    def hidden(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Hidden flags of single cells: X, Y float64, Z, rows, cols float32, all shape (n,)."""
        p = self.photo
        dX, dY = (X - p.X0).astype(np.float32), (Y - p.Y0).astype(np.float32)
        dZ = Z - np.float32(p.Z0)
        dist = np.sqrt(dX * dX + dY * dY + dZ * dZ)
        D, amb = self.depth.at(rows, cols)
        hidden = (dist - D > np.float32(self.tol)) & ~amb
        n = int(np.count_nonzero(amb))
        if n:
            ground = np.column_stack([X[amb], Y[amb], Z[amb].astype(float)])
            hidden[amb], _ = hidden_from_camera(
                p, self.dem, ground, tolerance=self.tol, step=self.step, lipschitz=self.lipschitz
            )
        with self._lock:
            self.exact += n
            self.tested += X.size
        return hidden

    def prepare(self, grid: Georeference, step: int) -> None:
        """Mark the depth-map cells that hidden ground projects into, from every ``step``-th cell."""
        depth = self.depth
        marked = np.zeros(depth.ambiguous.shape, dtype=bool)
        rows_n, cols_n = grid.shape
        coarse = Georeference(
            grid.x_origin, grid.y_origin, grid.cell_size * step, (-(-rows_n // step), -(-cols_n // step))
        )
        heights = DemHeights(self.dem, coarse)
        X, Y = coarse.cell_centres()
        for s in range(0, Y.size, 64):
            Ys = Y[s : s + 64]
            Z = heights(X, Ys, None, None)
            ok = np.isfinite(Z)
            Z = np.where(ok, Z, np.float32(self.photo.Z0 - 1.0))
            x, y = collinearity_grid(self.photo, X, Ys, Z)
            rows, cols = self.sensor.photo_to_pixel(x, y)
            ok &= self.sensor.inside(rows, cols) & self._in_front(X, Ys, Z)
            if not ok.any():
                continue
            jr, jc = np.nonzero(ok)
            hid = self.hidden(X[jc], Ys[jr], Z[ok], rows[ok], cols[ok])
            if hid.any():
                ir, ic = depth.cell_of(rows[ok][hid], cols[ok][hid])
                marked[ir, ic] = True
        if marked.any():
            # one cell around, and along the ambiguous cells (the occlusion edges) that touch them: the edges of a
            # hidden area are where the pre-pass, marching in coarse steps, may miss rays that graze a crest
            marked = ndimage.binary_dilation(marked, np.ones((3, 3), bool))
            marked = ndimage.binary_propagation(marked, np.ones((3, 3), bool), mask=marked | depth.ambiguous)
        self.marked = marked
        self.prepass_step = step

    def _in_front(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> np.ndarray:
        m = self.photo.M[2]
        q = (m[0] * (X - self.photo.X0))[None, :] + (m[1] * (Y - self.photo.Y0))[:, None] + m[2] * (Z - self.photo.Z0)
        return q < 0

    def __call__(
        self, X: np.ndarray, Y: np.ndarray, Z: object, rows: np.ndarray, cols: np.ndarray, cand: np.ndarray
    ) -> np.ndarray:
        out = np.zeros(cand.shape, dtype=bool)
        if self.marked is not None:
            if not self.marked.any():
                return out
            ir, ic = self.depth.cell_of(rows, cols)
            cand = cand & self.marked[ir, ic]
        if not cand.any():
            return out
        jr, jc = np.nonzero(cand)
        Zc = Z[cand] if np.ndim(Z) else np.full(jr.size, Z, dtype=np.float32)
        out[cand] = self.hidden(X[jc], Y[jr], Zc, rows[cand], cols[cand])
        return out
