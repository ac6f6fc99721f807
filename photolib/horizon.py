"""The angle-based visibility test of true orthophotos (Habib, Kim & Kim 2007), on a polar grid.

A ground point P is *hidden* when the ray from P to the perspective centre C passes below
the terrain more than a tolerance away from P.  That ray lies in the vertical plane through
P and the nadir point N = (X0, Y0), so only the terrain on the radial line from N to P can
hide P.  A terrain point Q on that line, at horizontal distance r from N and height Z,
lies above the ray exactly when its off-nadir "angle" tan(alpha) = r / (Z0 - Z) exceeds
P's: walking outward from N, a point is visible when its tan(alpha) is not below the
running maximum of the points before it (A. Habib, E.-M. Kim, C.-J. Kim, "New
methodologies for true orthophoto generation", PE&RS 73(1), 25-36, 2007).

:func:`polar_horizon` samples the DEM's bilinear surface (the surface the orthophoto uses)
on a polar grid around N (rings half a DEM cell apart, radials at most one cell apart), and takes
that running maximum along every radial with ``np.fmax.accumulate``.  Each orthophoto cell
then costs a few arithmetic passes and three table lookups (:meth:`Horizon.classify`), and
no ``arctan2`` or ``sqrt``: the radius is the L1 norm r = |X - X0| + |Y - Y0| and the
direction the "diamond angle" (:func:`diamond`), both from one addition and one division.
Along one radial r is proportional to the Euclidean distance, so comparing r / (Z0 - Z)
there is comparing tan(alpha).

The decisions are bounds, not estimates
---------------------------------------
A polar sample does not lie on P's own radial, so the running maximum is bracketed:

* every sample stands for its polar cell (half a ring along the radial, half the gap
  between radials across it); with the steepest |dZ/dX| and |dZ/dY| of the DEM cells
  around it, the bilinear surface on that cell lies within the sample's height plus or
  minus a spread (:func:`_cell_spread`), and never above their highest post; so an upper
  and a lower running maximum of tan(alpha) follow (``Horizon.upper``, ``Horizon.lower``);
* the terrain closer to P than the *near band* (two DEM cells of L1 radius, at least
  sqrt(2) x the tolerance) is left out of the polar maximum and bounded by slope instead:
  P's ray rises (Z0 - Z_P) / d metres per metre towards N, and where no DEM cell within
  the band rises faster in that direction (``Horizon.rise``), nothing in the band reaches
  the ray.

A cell is *visible* when its tan(alpha) exceeds the upper maximum and the near band is
clear, *hidden* when it is below the lower maximum (the blocking point then lies beyond
the band, so more than the tolerance away), and *undecided* otherwise: at the edges of
hidden areas, on slopes nearly parallel to the rays, next to DEM holes.  Where only the
near band is in doubt, :meth:`Horizon.corridor_clear` looks at the DEM cells along the band
alone; what is left gets the exact test :func:`photolib.visibility.hidden_exact`, over the
part of the ray where the upper maximum says terrain could hide the cell
(:meth:`Horizon.reach`).  The work is one polar grid (5 to 10 samples per DEM cell under
the area, independent of the orthophoto's size) and O(1) per cell; most orthophoto cells lie
in DEM cells that pass the test as a whole (``Horizon.clear``) and cost one lookup.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ._blocks import THREADS, block_imap
from ._checks import number
from .dem import DEM
from .errors import InputError
from .grid import Bounds
from .orientation import Photo

__all__ = ["MARGIN", "MAX_POLAR_SAMPLES", "bilinear_coefficients", "diamond", "Horizon", "polar_horizon"]

#: Relative safety margin of the fast decisions (float32 rounding of the per-cell arithmetic is < 1e-6).
MARGIN = 1e-5

#: Width of the near band, DEM cells (L1 radius).
NEAR_CELLS = 2.0

#: Polar samples computed at once (their temporaries stay in the processor's cache).
CHUNK = 1 << 16

#: Largest number of polar samples (the spacing grows beyond it; more cells are then tested exactly).
MAX_POLAR_SAMPLES = 8_000_000


# --------------------------------------------------------------------------- #
# The angle-based test on a polar grid around the nadir point
# --------------------------------------------------------------------------- #


def _turn(dX: npt.ArrayLike, dY: npt.ArrayLike, quarter: int) -> tuple:
    """Ground offsets from the nadir point turned by -quarter x 90 degrees (the polar frame's axes)."""
    return ((dX, dY), (dY, -dX), (-dX, -dY), (-dY, dX))[quarter]


def _unturn(u: np.ndarray, v: np.ndarray, quarter: int) -> tuple:
    """The inverse of :func:`_turn`."""
    return ((u, v), (-v, u), (-u, -v), (v, -u))[quarter]


def diamond(u: npt.ArrayLike, v: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """L1 radius r = |u| + |v| and diamond angle D of offsets (u, v), by broadcasting.

    D runs from -2 to 2 counter-clockwise, 0 along +u, 1 along +v, +-2 along -u; it is
    v / r on the right half (u >= 0) and +-2 - v / r on the left, so it increases with
    the polar angle (without trigonometry).  The point at L1 radius r and angle D is
    r (1 - |D|, D) for |D| <= 1 and r (1 - |D|, +-2 - D) beyond.

    Examples
    --------
    >>> r, D = diamond(np.array([3.0, 0.0, -1.0, -1.0]), np.array([1.0, 2.0, 1.0, -1.0]))
    >>> r.tolist(), D.tolist()
    ([4.0, 2.0, 2.0, 2.0], [0.25, 1.0, 1.5, -1.5])
    """
    u, v = np.asarray(u), np.asarray(v)
    r = np.abs(u) + np.abs(v)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = v / r
    left = u < 0
    return r, p * np.where(left, -1, 1).astype(p.dtype) + left * np.copysign(2, v).astype(p.dtype)


def _direction(D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit-L1 offsets (u, v) of the diamond angles D (the inverse of :func:`diamond` at r = 1)."""
    return 1 - np.abs(D), np.where(np.abs(D) <= 1, D, np.sign(D) * 2 - D)


def bilinear_coefficients(dem: DEM) -> np.ndarray:
    """The bilinear surface of every DEM cell as Z = a + b u + c v + e u v, shape (4, (ny - 1) (nx - 1)).

    (u, v) in [0, 1]^2 are the fractional column and row inside the cell (v southwards);
    column ``i (nx - 1) + j`` holds (a, b, c, e) of the cell between posts [i, j] and
    [i + 1, j + 1].  NaN where a corner has no height.

    Examples
    --------
    >>> dem = DEM(np.array([[1.0, 2.0], [3.0, 5.0]]), x_origin=0.0, y_origin=1.0, cell_size=1.0)
    >>> bilinear_coefficients(dem).tolist()
    [[1.0], [1.0], [2.0], [1.0]]
    """
    h = dem.heights
    z00, z01, z10, z11 = h[:-1, :-1], h[:-1, 1:], h[1:, :-1], h[1:, 1:]
    return np.stack([z00, z01 - z00, z10 - z00, z00 - z01 - z10 + z11]).reshape(4, -1)


def _quad_tables(dem: DEM) -> dict[str, np.ndarray]:
    """Bounds of the DEM's bilinear surface on each DEM cell (quad), shape (ny - 1, nx - 1).

    ``x_hi``, ``x_lo``: the largest and smallest dZ/dX on the quad (the differences along its
    northern and southern edges / cell size; the derivative is linear in between);
    ``y_hi``, ``y_lo``: the same for dZ/dY (Y north); ``abs_x``, ``abs_y``: the largest
    |dZ/dX|, |dZ/dY|; ``top``: the highest of its four posts.  A quad with a no-data corner
    has NaN slopes, ``abs_x`` = ``abs_y`` = inf and ``top`` = -inf (it blocks nothing);
    ``low``: the lowest post (NaN for a hole); ``coefficients``: :func:`bilinear_coefficients`.
    """
    h, c = dem.heights, dem.cell_size
    dx = np.stack([h[:-1, 1:] - h[:-1, :-1], h[1:, 1:] - h[1:, :-1]]) / c
    dy = np.stack([h[:-1, :-1] - h[1:, :-1], h[:-1, 1:] - h[1:, 1:]]) / c
    t = {"x_hi": dx.max(axis=0), "x_lo": dx.min(axis=0), "y_hi": dy.max(axis=0), "y_lo": dy.min(axis=0)}
    holes = np.isnan(t["x_hi"]) | np.isnan(t["y_hi"])
    t["abs_x"] = np.where(holes, np.inf, np.abs(dx).max(axis=0))
    t["abs_y"] = np.where(holes, np.inf, np.abs(dy).max(axis=0))
    t["top"] = np.where(holes, -np.inf, np.fmax(np.fmax(h[:-1, :-1], h[1:, :-1]), np.fmax(h[:-1, 1:], h[1:, 1:])))
    t["low"] = np.minimum(np.minimum(h[:-1, :-1], h[1:, :-1]), np.minimum(h[:-1, 1:], h[1:, 1:]))  # NaN: a hole
    t["coefficients"] = bilinear_coefficients(dem)
    return t


def _window_max(a: np.ndarray, w: int, outside: float, hole: float = np.inf) -> np.ndarray:
    """Largest value of ``a`` within ``w`` cells (a (2w+1)^2 window), NaN counting as ``hole``."""
    return ndimage.maximum_filter(np.where(np.isnan(a), hole, a), size=2 * w + 1, mode="constant", cval=outside)


@dataclass
class Horizon:
    """Running maxima of tan(alpha) along the radials of a photo's nadir point (see the module notes).

    Built by :func:`polar_horizon`.  The polar grid has rings at L1 radii
    ``r0 + k dr`` (k = 0..K-1, m) and radials at diamond angles ``d0 + j dd`` (j = 0..J-1)
    in a frame turned by ``quarter`` x 90 degrees.

    Attributes
    ----------
    centre : tuple of float
        (X0, Y0, Z0) of the perspective centre, m.
    quarter : int
    r0, dr : float
        m.
    d0, dd : float
        Dimensionless.
    near : float
        L1 width of the near band, m (the polar maxima stop that far before a cell).
    upper, lower : ndarray of float32, shape (K + 1, J)
        Upper and lower bounds of max r / (Z0 - Z) (dimensionless) over the terrain of rings
        0..k of radial j, in row k + 1 (row 0: no terrain).
    rise : tuple of ndarray of float32
        The steepest rise of the terrain towards the nadir point within the near band around
        each DEM cell (dimensionless): along X, shape (ny - 1, 2 (nx - 1)), the left half for
        cells west of the nadir point; along Y, shape (2 (ny - 1), nx - 1), the upper half for
        cells south of it.
    rise_1 : tuple of ndarray of float32
        The same within one DEM cell (for :meth:`corridor_clear`).
    dem_origin : tuple of float
        (x_origin, y_origin, cell_size) of the DEM, m.
    clear : ndarray of bool, shape (ny - 1, nx - 1)
        DEM cells whose every point is visible (the test of :meth:`classify` passed by the
        whole cell, :func:`_clear_cells`): orthophoto cells there need no test of their own.
    """

    centre: tuple[float, float, float]
    quarter: int
    r0: float
    dr: float
    d0: float
    dd: float
    near: float
    upper: np.ndarray = field(repr=False)
    lower: np.ndarray = field(repr=False)
    rise: tuple[np.ndarray, np.ndarray] = field(repr=False)
    rise_1: tuple[np.ndarray, np.ndarray] = field(repr=False)
    dem_origin: tuple[float, float, float] = (0.0, 0.0, 1.0)
    clear: np.ndarray = field(default=None, repr=False)

    def __post_init__(self) -> None:
        # the safety margin folded into the tables once, not applied per cell
        self._visible_above = np.nextafter(self.upper * np.float32(1 + MARGIN), np.float32(np.inf)).ravel()
        self._hidden_below = (self.lower * np.float32(1 - MARGIN)).ravel()
        self._rise = [np.nextafter(a / np.float32(1 - MARGIN), np.float32(np.inf)) for a in self.rise]
        self._rise_1 = [np.nextafter(a / np.float32(1 - MARGIN), np.float32(np.inf)) for a in self.rise_1]

    def classify(self, X: npt.ArrayLike, Y: npt.ArrayLike, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What the polar maxima and the near band's slope bound say about the cells of a north-up grid block.

        Parameters
        ----------
        X : array_like, shape (nc,)
            Cell-centre X of the columns, m.
        Y : array_like, shape (nb,)
            Cell-centre Y of the rows, m.
        Z : ndarray of float32, shape (nb, nc)
            The cells' terrain heights, m (below Z0).

        Returns
        -------
        far_clear : ndarray of bool, shape (nb, nc)
            Nothing beyond the near band can hide the cell.
        near_clear : ndarray of bool, shape (nb, nc)
            Nothing in the near band can hide it (visible: both).
        hidden : ndarray of bool, shape (nb, nc)
            Terrain beyond the near band hides it.  Neither visible nor hidden: undecided
            (:meth:`corridor_clear`, then :func:`photolib.visibility.hidden_exact`).
        """
        X, Y = np.asarray(X, dtype=float), np.asarray(Y, dtype=float)
        shape = (Y.size, X.size)
        far_clear, near_clear, hidden = np.ones(shape, bool), np.ones(shape, bool), np.zeros(shape, bool)
        box, *tests = self.classify_box(X, Y, Z)
        if box is not None:
            far_clear[box], near_clear[box], hidden[box] = tests
        return far_clear, near_clear, hidden

    def classify_box(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> tuple:
        """:meth:`classify` where it needs the cells' own tests: (box, far_clear, near_clear, hidden).

        Outside ``box`` (a pair of slices into the block, or None for none) every cell lies in
        a :attr:`clear` DEM cell and is visible; the three arrays cover the box.
        """
        qi, qj = self._dem_cell(X, Y)
        doubt = ~self.clear[qi].take(qj, axis=1)
        rows, cols = np.flatnonzero(doubt.any(axis=1)), np.flatnonzero(doubt.any(axis=0))
        if not rows.size:
            return None, None, None, None
        box = np.s_[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
        Xb, Yb = X[box[1]], Y[box[0]]
        dX = (Xb - self.centre[0]).astype(np.float32)[None, :]
        dY = (Yb - self.centre[1]).astype(np.float32)[:, None]
        r, idx = self._polar_index(dX, dY)
        height = np.float32(self.centre[2]) - Z[box]
        t = r / height  # tan(alpha) times the radial's constant |e|_1 / |e|_2
        hidden = t < self._hidden_below.take(idx)
        far_clear = t > self._visible_above.take(idx)
        return box, far_clear, self._near_rise(Xb, Yb, dX, dY) < height, hidden

    def corridor_clear(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """Whether the terrain along the near band of cells (X, Y, Z) stays below their rays, shape (n,).

        A finer test than :meth:`classify`'s, for its few cells whose near band is not clear:
        instead of every DEM cell around the cell, only those within one cell of the band
        (points every DEM cell along it, each with :attr:`rise_1`).
        """
        x0, y0, c = self.dem_origin
        dX = np.asarray(X, dtype=float) - self.centre[0]
        dY = np.asarray(Y, dtype=float) - self.centre[1]
        d = np.hypot(dX, dY)
        d1 = np.where(d > 0, d, 1.0)
        ny, nx = self.rise_1[1].shape[0] // 2, self.rise_1[0].shape[1] // 2
        length = self.near + self.dr  # the band's horizontal length is at most its L1 width
        worst = np.full(d.shape, -np.inf)
        for m in range(int(math.ceil(length / c)) + 1):  # points c apart: every point of the band within c / 2 of one
            step = np.minimum(m * c, d) / d1
            qi = np.clip(np.floor((y0 - (Y - step * dY)) / c), 0, ny - 1).astype(np.intp)
            qj = np.clip(np.floor((X - step * dX - x0) / c), 0, nx - 1).astype(np.intp)
            east = self._rise_1[0][qi, qj + nx * (dX >= 0)]
            north = self._rise_1[1][qi + ny * (dY >= 0), qj]
            worst = np.maximum(worst, np.abs(dX) * east + np.abs(dY) * north)
        return worst < self.centre[2] - np.asarray(Z, dtype=float)

    def reach(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """How far back from cells (X, Y, Z) towards the nadir point terrain may hide them, m (horizontal), shape (n,).

        The rings nearer the nadir point than the first one whose upper maximum reaches the
        cell's tan(alpha) cannot hide it, so an exact test (:func:`photolib.visibility.hidden_exact`)
        need not follow the ray beyond that ring; for a cell whose polar maximum is clear it
        is the near band.  Found by bisection: ``upper`` never decreases along a radial.
        """
        dX = (np.asarray(X, dtype=float) - self.centre[0]).astype(np.float32)
        dY = (np.asarray(Y, dtype=float) - self.centre[1]).astype(np.float32)
        r, idx = self._polar_index(dX, dY)
        J = self.upper.shape[1]
        t = r / (np.float32(self.centre[2]) - Z) * np.float32(1 - MARGIN)  # rows below t cannot hide the cell
        lo, hi = np.zeros(r.shape, np.intp), idx // J + 1  # row 0 never reaches t; row hi "does"
        flat = self.upper.ravel()
        for _ in range(int(math.ceil(math.log2(self.upper.shape[0] + 1)))):
            mid = (lo + hi) // 2
            reaches = flat.take(mid * J + idx % J) >= t
            hi, lo = np.where(reaches, mid, hi), np.where(reaches, lo, mid)
        band = r - (self.r0 + (hi - 1.5) * self.dr)  # L1 distance back to the inner edge of ring hi - 1, m
        euclid = np.hypot(dX, dY) / np.where(r > 0, r, 1)
        return band * euclid * (1 + 1e-6) + 1e-6

    def _polar_index(self, dX: np.ndarray, dY: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """L1 radius (float32, m) and the flat index into ``upper``/``lower`` of offsets (dX, dY).

        :func:`diamond` with the radial's index folded in: j = round((D - d0) / dd), and the
        table row k + 1 of the last ring whose outer edge lies ``near`` or more before the
        cell, k = floor((r - near - r0) / dr - 1/2) (both by truncation of non-negative numbers).
        """
        K, J = self.upper.shape[0] - 1, self.upper.shape[1]
        u, v = _turn(dX, dY, self.quarter)
        r = np.abs(u) + np.abs(v)
        per_dd = np.float32(1 / self.dd)
        left = u < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            j = v / r * np.where(left, -per_dd, per_dd)  # D / dd on the right half, -D / dd ...
            j += left * np.copysign(2 * per_dd, v)  # ... +- 2 / dd on the left
            j += np.float32(0.5 - self.d0 / self.dd)
            j = j.astype(np.int32)  # NaN at the nadir point: any radial
            row = (r * np.float32(1 / self.dr) - np.float32((self.near + self.r0) / self.dr - 0.5)).astype(np.int32)
        np.clip(j, 0, J - 1, out=j)
        np.clip(row, 0, K, out=row)  # row 0: no ring is that far before the cell
        row *= J
        row += j
        return r, row

    def _dem_cell(self, X: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row and column of the DEM cells (quads) that hold the rows Y and columns X (clipped into the DEM)."""
        x0, y0, c = self.dem_origin
        ny, nx = self.rise[0].shape[0], self.rise[1].shape[1]
        return (
            np.clip(np.floor((y0 - Y) / c), 0, ny - 1).astype(np.intp),
            np.clip(np.floor((X - x0) / c), 0, nx - 1).astype(np.intp),
        )

    def _near_rise(self, X: np.ndarray, Y: np.ndarray, dX: np.ndarray, dY: np.ndarray) -> np.ndarray:
        """A bound of the terrain's rise over the near band, per metre towards the nadir point, times the distance."""
        ny, nx = self.rise[0].shape[0], self.rise[1].shape[1]
        qi, qj = self._dem_cell(X, Y)
        east = self._rise[0][qi].take(qj + nx * (dX[0] >= 0), axis=1)
        north = self._rise[1][qi + ny * (dY[:, 0] >= 0)].take(qj, axis=1)
        east *= np.abs(dX)
        north *= np.abs(dY)
        east += north
        return east


def polar_horizon(
    photo: Photo,
    dem: DEM,
    bounds: Bounds,
    *,
    tolerance: float = 1.0,
    spacing: float | None = None,
    threads: int = THREADS,
) -> Horizon:
    """The angle-based visibility of a photo over the ground area ``bounds`` (see the module notes).

    Parameters
    ----------
    photo : Photo
    dem : DEM
    bounds : (xmin, ymin, xmax, ymax)
        The area whose cells will be classified, m.
    tolerance : float
        m along the ray; terrain closer to a cell than that does not hide it.
    spacing : float, optional
        Spacing of the rings, m (default half a DEM cell); neighbouring radials are at most
        twice that apart (one DEM cell).  Grown when more than :data:`MAX_POLAR_SAMPLES`
        samples would be needed.
    threads : int
        Rings computed at once.

    Returns
    -------
    Horizon

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.workbook.scene import ridge_dem
    >>> ph = Photo(Camera(0, 0, 150.0), 0, 0, 0, 700, 750, 1100)
    >>> hz = polar_horizon(ph, ridge_dem(), (800.0, 700.0, 1100.0, 800.0))
    >>> X = np.array([900.0, 990.0, 1020.0, 1080.0])  # front slope, 10 m before, 20 and 80 m behind the crest
    >>> far_clear, near_clear, hidden = hz.classify(X, np.array([750.0]), np.array([[200, 245, 100, 100]], np.float32))
    >>> (far_clear & near_clear).tolist(), hidden.tolist()  # visible; hidden; at 990 m the back flank is near: undecided
    ([[True, False, False, True]], [[False, False, True, False]])
    """
    c = dem.cell_size
    tolerance = number(tolerance, "tolerance", unit="m")
    spacing = c / 2 if spacing is None else number(spacing, "polar spacing", unit="m")
    if not (math.isfinite(spacing) and spacing > 0 and math.isfinite(tolerance) and tolerance >= 0):
        raise InputError(f"polar spacing must be > 0 m and tolerance >= 0 m, got {spacing!r} and {tolerance!r}")
    frame = _polar_frame(photo, dem, bounds, spacing)
    quads = _quad_tables(dem)
    upper, lower = _running_maxima(photo, dem, frame, quads, max(1, int(threads)))
    near = max(NEAR_CELLS * c, math.sqrt(2) * float(tolerance))  # L1 width >= sqrt(2) x the Euclidean tolerance
    hz = Horizon(
        centre=(photo.X0, photo.Y0, photo.Z0),
        quarter=frame["quarter"],
        r0=frame["r0"],
        dr=frame["dr"],
        d0=frame["d0"],
        dd=frame["dd"],
        near=near,
        upper=upper,
        lower=lower,
        rise=_rise_tables(quads, int(math.ceil((near + frame["dr"]) / c))),  # DEM cells the near band can reach
        rise_1=_rise_tables(quads, 1),
        dem_origin=(dem.x_origin, dem.y_origin, c),
    )
    reach = int(math.ceil((near + frame["dr"]) / c)) + 2  # the near band plus a DEM cell's L1 extent
    rise = [np.nextafter(a / np.float32(1 - MARGIN), np.float32(np.inf)) for a in _rise_tables(quads, reach)]
    hz.clear = _clear_cells(hz, quads["low"], quads["top"], rise)
    return hz


def _clear_cells(
    hz: Horizon, low: np.ndarray, high: np.ndarray, rise: tuple[np.ndarray, np.ndarray], widest: int = 32
) -> np.ndarray:
    """DEM cells (quads) every point of which is surely visible, shape (ny - 1, nx - 1).

    :meth:`Horizon.classify`'s test for the whole cell at once: the smallest tan(alpha) of
    the cell (its nearest L1 radius r_min, its lowest post) against the largest upper
    maximum that ends a near band before r_min (over the radials of the cell's corners, at
    most ``widest`` of them); the terrain between there and a point of the cell (at most
    the near band plus the cell's L1 extent, 2 cells) bounded by ``rise`` (the steepest
    rises within that reach) against the smallest height above the terrain.  Cells that
    hold the nadir point, or see it across the frame's seam, are left to their own tests.
    ``low``, ``high``: the lowest and highest posts of each DEM cell (NaN: a hole), m.
    """
    x0, y0, c = hz.dem_origin
    K, J = hz.upper.shape[0] - 1, hz.upper.shape[1]
    ax = x0 + c * np.arange(low.shape[1]) - hz.centre[0]  # the cells' western edges from the nadir point, m
    ay = y0 - c * np.arange(1, low.shape[0] + 1) - hz.centre[1]  # ... and their southern edges
    near_x, far_x = np.maximum.reduce([ax, 0 * ax, -ax - c]), np.maximum(np.abs(ax), np.abs(ax + c))
    near_y, far_y = np.maximum.reduce([ay, 0 * ay, -ay - c]), np.maximum(np.abs(ay), np.abs(ay + c))
    with np.errstate(divide="ignore", invalid="ignore"):  # NaN: a corner at the nadir point
        D = [diamond(*_turn(x[None, :], y[:, None], hz.quarter))[1] for x in (ax, ax + c) for y in (ay, ay + c)]
        d_lo, d_hi = np.minimum.reduce(D), np.maximum.reduce(D)
        j_lo = np.clip(((d_lo - hz.d0) / hz.dd + 0.5).astype(np.intp), 0, J - 1)
        j_hi = np.clip(((d_hi - hz.d0) / hz.dd + 0.5).astype(np.intp), 0, J - 1)
    near_r = near_x[None, :] + near_y[:, None]
    row = np.clip(((near_r - hz.near - hz.r0) / hz.dr + 0.5).astype(np.intp), 0, K) * J
    top = np.zeros(j_lo.shape, np.float32)
    for m in range(widest):
        top = np.maximum(top, hz._visible_above.take(row + np.minimum(j_lo + m, j_hi)))
    with np.errstate(divide="ignore", invalid="ignore"):
        far = near_r / (hz.centre[2] - low) > top
    climb = 0.0  # the largest rise over the reach, m
    for table, lo_abs, hi_abs, west, axis in (
        (rise[0], near_x[None, :], far_x[None, :], ax + c <= 0, 1),
        (rise[1], near_y[:, None], far_y[:, None], ay + c <= 0, 0),
    ):
        n = table.shape[axis] // 2
        halves = np.split(table, [n], axis=axis)
        g = np.where(np.expand_dims(west, 1 - axis), halves[0], np.maximum(halves[0], halves[1]))
        g = np.where(np.expand_dims((ax if axis else ay) >= 0, 1 - axis), halves[1], g)
        with np.errstate(invalid="ignore"):  # 0 x inf (a hole at the nadir point): NaN, not clear
            climb = climb + np.where(g >= 0, hi_abs * g, lo_abs * g)
    return far & (climb < hz.centre[2] - high) & (d_hi - d_lo <= 2) & (j_hi - j_lo < widest) & np.isfinite(low)


def _rise_tables(quads: dict, w: int) -> tuple[np.ndarray, np.ndarray]:
    """The steepest rise towards the nadir point within ``w`` DEM cells of each DEM cell (see :class:`Horizon`)."""
    east = [_window_max(quads["x_hi"], w, -np.inf), _window_max(-quads["x_lo"], w, -np.inf)]
    north = [_window_max(quads["y_hi"], w, -np.inf), _window_max(-quads["y_lo"], w, -np.inf)]
    return np.concatenate(east, axis=1).astype(np.float32), np.concatenate(north, axis=0).astype(np.float32)


def _polar_frame(photo: Photo, dem: DEM, bounds: Bounds, spacing: float) -> dict:
    """Rings and radials that cover ``bounds`` and the DEM between it and the nadir point.

    A full circle when the nadir point is in (or next to) the area, else the sector that
    holds it, in a frame turned so that the sector's diamond angles do not wrap.
    """
    xmin, ymin, xmax, ymax = bounds
    X0, Y0 = photo.X0, photo.Y0
    corners = np.array([[xmin, ymin], [xmin, ymax], [xmax, ymin], [xmax, ymax]]) - [X0, Y0]
    for _ in range(2):  # a second round only if the samples would be too many
        dr = spacing
        r_max = float(np.abs(corners).sum(axis=1).max()) + dr
        if xmin - dr <= X0 <= xmax + dr and ymin - dr <= Y0 <= ymax + dr:
            quarter, J = 0, int(math.ceil(4 * math.sqrt(2) * r_max / (2 * spacing))) + 1
            d0, dd = -2.0, 4.0 / (J - 1)  # the last radial is the first one again (D = 2 = -2)
        else:
            quarter = int(round(math.atan2(corners[:, 1].mean(), corners[:, 0].mean()) / (math.pi / 2))) % 4
            _, D = diamond(*_turn(corners[:, 0], corners[:, 1], quarter))
            dd = 2 * spacing / (math.sqrt(2) * r_max)  # neighbouring radials at most 2 x `spacing` apart
            d0, J = float(D.min()) - dd, int(math.ceil((D.max() - D.min()) / dd)) + 3
        vx0, vy0, vx1, vy1 = dem.valid_bounds
        r0 = max(0.0, max(vx0 - X0, 0.0, X0 - vx1) + max(vy0 - Y0, 0.0, Y0 - vy1) - dr)  # nearest DEM, L1
        K = int(math.ceil((r_max - r0) / dr)) + 1
        if K * J <= MAX_POLAR_SAMPLES:
            break
        spacing *= math.sqrt(K * J / MAX_POLAR_SAMPLES) * 1.01
    # every point of a polar cell lies within rho of its sample: half a ring plus half the gap between radials
    rho = dr / 2 + (r0 + (K - 0.5) * dr) * math.sqrt(2) * dd / 2
    frame = {"quarter": quarter, "r0": r0, "dr": dr, "K": K, "d0": d0, "dd": dd, "J": J, "rho": rho}
    frame["r_end"] = _exit_radii(frame, bounds, (X0, Y0)) + dr
    return frame


def _exit_radii(frame: dict, bounds: Bounds, nadir: tuple[float, float]) -> np.ndarray:
    """The largest L1 radius at which each radial's polar cell (D_j +- dd / 2) is inside ``bounds``, m, shape (J,).

    No cell of the area lies farther along the radial, so the rings beyond are not needed.
    """
    xmin, ymin, xmax, ymax = np.asarray(bounds, dtype=float) - [nadir[0], nadir[1], nadir[0], nadir[1]]
    D = frame["d0"] + frame["dd"] * (np.arange(2 * frame["J"] + 1) - 1) / 2  # edges and centres of the cells
    gx, gy = _unturn(*_direction(D), frame["quarter"])
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(gx > 0, xmax / gx, np.where(gx < 0, xmin / gx, np.inf))
        ty = np.where(gy > 0, ymax / gy, np.where(gy < 0, ymin / gy, np.inf))
    t = np.maximum(np.minimum(tx, ty), 0.0)  # where the line from the nadir point leaves the box
    corners = np.array([[x, y] for x in (xmin, xmax) for y in (ymin, ymax)])
    r_c, D_c = diamond(*_turn(corners[:, 0], corners[:, 1], frame["quarter"]))
    out = np.maximum(t[0:-1:2], t[2::2])  # the two edges of every cell ...
    for r, d in zip(r_c, D_c):  # ... and a corner inside it
        j = int(np.rint((d - frame["d0"]) / frame["dd"]))
        if 0 <= j < frame["J"]:
            out[j] = max(out[j], r)
    return out


def _cell_spread(frame: dict, r: np.ndarray, ex: np.ndarray, ey: np.ndarray, sx: np.ndarray, sy: np.ndarray) -> tuple:
    """How far the surface can rise above (``up``) and fall below (``across``) a sample within its polar cell, m.

    A point of the polar cell of sample q = r e(D_j) is r' e(D) with |r' - r| <= dr / 2 and
    |D - D_j| <= dd / 2.  From q, go across to r e(D) (each coordinate moves by at most
    r dd / 2), then along the radial ((r' - r) e(D)); with the steepest |dZ/dX| = sx and
    |dZ/dY| = sy around q, the height changes by at most ``across`` on the first leg and
    ``along`` on the second.  The lower bound needs only the point of P's radial at the same
    L1 radius (the first leg).
    """
    half_dd = frame["dd"] / 2
    with np.errstate(invalid="ignore"):  # 0 x inf at the nadir point
        across = r * half_dd * (sx + sy)
        along = frame["dr"] / 2 * ((np.abs(ex) + half_dd) * sx + (np.abs(ey) + half_dd) * sy)
    return np.where(np.isnan(across + along), np.inf, across + along), np.where(np.isnan(across), np.inf, across)


def _running_maxima(photo: Photo, dem: DEM, frame: dict, quads: dict, threads: int) -> tuple[np.ndarray, np.ndarray]:
    """Upper and lower running maxima of r / (Z0 - Z) over the rings, shape (K + 1, J), float32.

    In chunks of rings (:data:`CHUNK` samples, :func:`_ring_tangents` and the running
    maximum within the chunk, on ``threads`` threads), then the maximum carried from one
    chunk to the next.
    """
    K, J = frame["K"], frame["J"]
    w = max(1, int(math.ceil(frame["rho"] / dem.cell_size)))  # DEM cells within rho of a sample
    around = np.stack(
        [
            _window_max(np.pad(quads[key], w, constant_values=pad), w, pad, hole=pad)
            for key, pad in (("abs_x", np.inf), ("abs_y", np.inf), ("top", -np.inf))
        ],
        axis=-1,
    )
    rows = max(1, CHUNK // J)

    def chunk(k0: int) -> tuple:
        k1 = min(K, k0 + rows)
        j = np.flatnonzero(frame["r_end"] >= frame["r0"] + k0 * frame["dr"])  # radials still in the area
        tan_up, tan_lo = _ring_tangents(photo, dem, frame, np.arange(k0, k1), j, around, w, quads["coefficients"])
        return k0, k1, j, np.fmax.accumulate(tan_up, axis=0), np.fmax.accumulate(tan_lo, axis=0)  # NaN: nothing

    upper, lower = np.zeros((K + 1, J), np.float32), np.zeros((K + 1, J), np.float32)
    carry_up, carry_lo = np.zeros(J), np.zeros(J)
    for k0, k1, j, up_j, lo_j in block_imap(chunk, range(0, K, rows), threads=threads):
        up, lo = np.tile(carry_up, (k1 - k0, 1)), np.tile(carry_lo, (k1 - k0, 1))
        up[:, j], lo[:, j] = np.fmax(up_j, carry_up[j]), np.fmax(lo_j, carry_lo[j])
        upper[k0 + 1 : k1 + 1], lower[k0 + 1 : k1 + 1] = up, lo
        carry_up, carry_lo = up[-1], lo[-1]
    # float32 tables: round the upper bound up and the lower one down
    return np.nextafter(upper, np.float32(np.inf)), np.nextafter(lower, np.float32(0))


def _ring_tangents(
    photo: Photo, dem: DEM, frame: dict, k: np.ndarray, j: np.ndarray, around: np.ndarray, w: int, coef: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Upper and lower bounds of r / (Z0 - Z) on the polar cells of rings ``k`` and radials ``j``, shape (k.size, j.size).

    The sample's height is the DEM's bilinear surface; its polar cell lies within the
    sample's height + and - :func:`_cell_spread` and below the highest post around it
    (``around[..., 2]``, the steepest slopes in ``around[..., :2]``).  NaN: no terrain (outside
    the DEM or on a no-data cell; inf: at or above the camera.
    """
    c, (ny, nx) = dem.cell_size, (dem.shape[0] - 1, dem.shape[1] - 1)
    eu, ev = _direction(frame["d0"] + frame["dd"] * j)
    r = frame["r0"] + frame["dr"] * k[:, None]
    dX, dY = _unturn(r * eu, r * ev, frame["quarter"])
    col, row = (photo.X0 + dX - dem.x_origin) / c, (dem.y_origin - photo.Y0 - dY) / c
    qj, qi = np.floor(col), np.floor(row)
    inside = (qi >= 0) & (qi < ny) & (qj >= 0) & (qj < nx)
    qi, qj = qi.astype(np.intp), qj.astype(np.intp)
    cell = np.clip(qi, 0, ny - 1) * nx + np.clip(qj, 0, nx - 1)
    z, bu, bv, e = (a.take(cell) for a in coef)
    u, v = col - qj, row - qi
    Z = np.where(inside, z + bu * u + bv * v + e * u * v, np.nan)  # the bilinear surface (NaN: a hole)
    near = (qi >= -w) & (qi < ny + w) & (qj >= -w) & (qj < nx + w)
    flat = np.clip(qi + w, 0, ny + 2 * w - 1) * (nx + 2 * w) + np.clip(qj + w, 0, nx + 2 * w - 1)
    steep_x, steep_y, top = np.moveaxis(around.reshape(-1, 3).take(flat, axis=0), -1, 0)
    top = np.where(near, top, -np.inf)
    ex, ey = (ev, eu) if frame["quarter"] % 2 else (eu, ev)  # the radials' directions along ground X and Y
    up, down = _cell_spread(frame, r, ex, ey, steep_x, steep_y)
    with np.errstate(divide="ignore", invalid="ignore"):
        tan_up = (r + frame["dr"] / 2) / np.fmax(photo.Z0 - np.fmin(Z + up, top), 0.0)
        tan_lo = r / np.maximum(photo.Z0 - (Z - down), 0.0)
    return tan_up, tan_lo
