"""Digital elevation models (DEMs) on a regular, north-up grid.

A :class:`DEM` stores terrain heights Z (metres) on square cells in the ground
coordinate system of the photogrammetric project (X east, Y north, metres). It
answers the question that monoplotting and orthophoto production keep asking:
"what is the terrain height at (X, Y)?" (:meth:`DEM.height`), and the terrain
gradient needed to judge whether the monoplotting iteration converges
(:meth:`DEM.gradient`, :meth:`DEM.slope`).

Grid convention
---------------
``heights[row, col]`` with row 0 the northmost row and column 0 the westmost
column. ``(x_origin, y_origin)`` is the ground position of the *centre* of the
upper-left cell ``[0, 0]``, so the centre of cell ``[row, col]`` is::

    X = x_origin + col * cell_size
    Y = y_origin - row * cell_size

Cells whose height is unknown ("no data") are stored as NaN internally; the
lookup methods never hand such a NaN back silently: they either raise
:class:`~photolib.errors.OutsideDemError` or mask the point
(``outside="mask"``).

Files
-----
ESRI ASCII grids (``.asc``) and single-band GeoTIFFs (``.tif``/``.tiff``) are
read with :func:`read_dem` (or the format-specific readers) and written with
:func:`write_esri_ascii` and :func:`write_geotiff_dem`.

Examples
--------
>>> import numpy as np
>>> from photolib.dem import DEM
>>> dem = DEM.from_function(lambda X, Y: 100.0 + 0.02 * X + 0.01 * Y,
...                         x_origin=0.0, y_origin=90.0, cell_size=10.0, shape=(10, 12))
>>> dem.shape, dem.bounds
((10, 12), (-5.0, -5.0, 115.0, 95.0))
>>> float(dem.height(55.0, 42.5))
101.525
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from photolib.errors import DemError, DemFileNotFoundError, InputError, OutsideDemError, RasterFormatError

__all__ = [
    "DEM",
    "GridHeights",
    "DemFileNotFoundError",
    "read_dem",
    "read_esri_ascii",
    "write_esri_ascii",
    "read_geotiff_dem",
    "write_geotiff_dem",
]

#: Interpolation methods accepted by :meth:`DEM.height`.
METHODS = ("nearest", "bilinear", "bicubic")
#: Ways to treat points outside the DEM or on no-data cells.
OUTSIDE_MODES = ("raise", "mask")

# Points this close (in cells) beyond the edge of the valid domain count as on
# the edge, so that coordinates computed as x_origin + k * cell_size with a
# rounding error still find the outermost cell centres.
_EDGE_TOLERANCE = 1e-9

# GeoTIFF tag and GeoKey numbers (GeoTIFF 1.0 specification / OGC 19-008r4).
_TAG_MODEL_PIXEL_SCALE = 33550
_TAG_MODEL_TIEPOINT = 33922
_TAG_MODEL_TRANSFORMATION = 34264
_TAG_GEO_KEY_DIRECTORY = 34735
_TAG_GDAL_NODATA = 42113
_KEY_MODEL_TYPE = 1024  # GTModelTypeGeoKey: 1 projected, 2 geographic, 3 geocentric
_KEY_RASTER_TYPE = 1025  # GTRasterTypeGeoKey: 1 PixelIsArea, 2 PixelIsPoint
_KEY_PROJECTED_CS = 3072  # ProjectedCSTypeGeoKey: EPSG code of the projected CRS
_KEY_PROJ_LINEAR_UNITS = 3076  # ProjLinearUnitsGeoKey: 9001 = metre
_KEY_VERTICAL_UNITS = 4099  # VerticalUnitsGeoKey: 9001 = metre
_MODEL_TYPE_PROJECTED = 1
_MODEL_TYPE_GEOGRAPHIC = 2
_RASTER_PIXEL_IS_AREA = 1
_RASTER_PIXEL_IS_POINT = 2
_UNIT_METRE = 9001
_USER_DEFINED = 32767


# --------------------------------------------------------------------------- #
# The DEM class
# --------------------------------------------------------------------------- #


@dataclass(frozen=True, eq=False, repr=False)
class DEM:
    """Terrain heights on a regular north-up grid of square cells.

    Parameters
    ----------
    heights : array_like, shape (ny, nx)
        Terrain heights Z in metres; row 0 is the northmost row, column 0 the
        westmost column. Cells equal to `nodata` or NaN (or masked, for a
        :class:`numpy.ma.MaskedArray`) are no-data cells. At least 2 x 2
        cells. Stored as a read-only float64 copy with NaN for no data.
    x_origin, y_origin : float
        Ground coordinates X, Y (m) of the **centre** of the upper-left cell
        ``heights[0, 0]``.
    cell_size : float
        Side length of the square cells (m), > 0.
    nodata : float, optional
        Value that marks no-data cells in `heights` and that is written for
        them to files. Default -9999.
    epsg : int or None, optional
        EPSG code of the projected coordinate system, if known (written to and
        read from GeoTIFF files). None for a local ground system.

    Raises
    ------
    DemError
        If `heights` is not a 2-D grid of at least 2 x 2 cells, contains
        infinite values or has no valid cell at all.
    InputError
        If a georeference value is not a finite number or `cell_size` <= 0.

    See Also
    --------
    read_dem, write_esri_ascii, write_geotiff_dem

    Notes
    -----
    The cell-centre extent :attr:`valid_bounds` is the domain of the bilinear
    and bicubic lookups; the cell-edge extent :attr:`bounds` is the domain of
    nearest-neighbour lookups.

    Examples
    --------
    >>> import numpy as np
    >>> dem = DEM(np.array([[110.0, 120.0, 130.0],
    ...                     [100.0, 110.0, -9999.0]]),
    ...           x_origin=500.0, y_origin=800.0, cell_size=25.0)
    >>> dem
    DEM(shape=(2, 3), x_origin=500.0, y_origin=800.0, cell_size=25.0, Z 100.000..130.000 m, 1 no-data cell)
    >>> dem.bounds          # cell edges: xmin, ymin, xmax, ymax
    (487.5, 762.5, 562.5, 812.5)
    >>> dem.valid_bounds    # cell centres
    (500.0, 775.0, 550.0, 800.0)
    >>> dem.mean_height
    114.0
    """

    heights: np.ndarray
    x_origin: float
    y_origin: float
    cell_size: float
    nodata: float = -9999.0
    epsg: int | None = None

    def __post_init__(self):
        for name in ("x_origin", "y_origin", "cell_size", "nodata"):
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise InputError(f"DEM {name} must be a number, got {value!r}") from None
            if not math.isfinite(value):
                raise InputError(f"DEM {name} must be finite, got {value}")
            object.__setattr__(self, name, value)
        if self.cell_size <= 0.0:
            raise InputError(f"DEM cell_size must be > 0 m, got {self.cell_size}")
        object.__setattr__(self, "epsg", _check_epsg(self.epsg, "DEM epsg"))

        try:
            if np.ma.isMaskedArray(self.heights):
                heights = np.ma.filled(self.heights.astype(np.float64), np.nan)
            else:
                heights = np.array(self.heights, dtype=np.float64)
        except (TypeError, ValueError):
            raise DemError("DEM heights must be a 2-D array of numbers") from None
        if heights.ndim != 2 or heights.shape[0] < 2 or heights.shape[1] < 2:
            raise DemError(f"DEM heights must be a 2-D grid of at least 2 x 2 cells, got shape {heights.shape}")
        if np.isinf(heights).any():
            raise DemError("DEM heights contain infinite values; mark unknown cells with the nodata value")
        heights[heights == self.nodata] = np.nan
        if np.isnan(heights).all():
            raise DemError("DEM has no valid cell: every height is no-data")
        heights.flags.writeable = False
        object.__setattr__(self, "heights", heights)

    @classmethod
    def from_function(
        cls,
        func: Callable[[np.ndarray, np.ndarray], np.ndarray],
        *,
        x_origin: float,
        y_origin: float,
        cell_size: float,
        shape: tuple[int, int],
        nodata: float = -9999.0,
        epsg: int | None = None,
    ) -> DEM:
        """Build a DEM by evaluating ``Z = func(X, Y)`` at the cell centres.

        Parameters
        ----------
        func : callable
            Vectorised function of ground coordinate arrays X, Y (m), each of
            shape (ny, nx), returning heights (m) of the same shape.
        x_origin, y_origin, cell_size, nodata, epsg
            As for :class:`DEM`.
        shape : tuple of int
            Grid size ``(ny, nx)``.

        Returns
        -------
        DEM

        Examples
        --------
        >>> dem = DEM.from_function(lambda X, Y: 0.0 * X + 5.0, x_origin=0.0,
        ...                         y_origin=0.0, cell_size=1.0, shape=(2, 2))
        >>> dem.heights
        array([[5., 5.],
               [5., 5.]])
        """
        ny, nx = (int(n) for n in shape)
        X, Y = np.meshgrid(x_origin + cell_size * np.arange(nx), y_origin - cell_size * np.arange(ny))
        return cls(np.asarray(func(X, Y), dtype=np.float64), x_origin, y_origin, cell_size, nodata, epsg)

    # ------------------------------------------------------------------ #
    # Descriptive properties
    # ------------------------------------------------------------------ #

    def __repr__(self) -> str:
        n = self.nodata_count
        return (
            f"DEM(shape={self.shape}, x_origin={self.x_origin!r}, y_origin={self.y_origin!r}, "
            f"cell_size={self.cell_size!r}, Z {self.min_height:.3f}..{self.max_height:.3f} m, "
            f"{n} no-data cell{'' if n == 1 else 's'})"
        )

    @property
    def shape(self) -> tuple[int, int]:
        """Grid size ``(ny, nx)``: number of rows (north to south) and columns (west to east)."""
        return self.heights.shape

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """Outer cell edges ``(xmin, ymin, xmax, ymax)`` in metres: the area the grid covers."""
        ny, nx = self.shape
        half = 0.5 * self.cell_size
        return (
            self.x_origin - half,
            self.y_origin - (ny - 0.5) * self.cell_size,
            self.x_origin + (nx - 0.5) * self.cell_size,
            self.y_origin + half,
        )

    @property
    def valid_bounds(self) -> tuple[float, float, float, float]:
        """Extent of the cell centres ``(xmin, ymin, xmax, ymax)`` in metres.

        This is the domain of bilinear and bicubic interpolation: both
        interpolate between cell centres and do not extrapolate beyond the
        outermost ones. (No-data holes inside it are excluded separately.)
        """
        ny, nx = self.shape
        return (
            self.x_origin,
            self.y_origin - (ny - 1) * self.cell_size,
            self.x_origin + (nx - 1) * self.cell_size,
            self.y_origin,
        )

    @property
    def valid_mask(self) -> np.ndarray:
        """Boolean array, shape (ny, nx): True where the cell has a height."""
        return ~np.isnan(self.heights)

    @property
    def nodata_count(self) -> int:
        """Number of no-data cells."""
        return int(np.isnan(self.heights).sum())

    @property
    def min_height(self) -> float:
        """Lowest height of the valid cells (m)."""
        return float(np.nanmin(self.heights))

    @property
    def max_height(self) -> float:
        """Highest height of the valid cells (m)."""
        return float(np.nanmax(self.heights))

    @property
    def mean_height(self) -> float:
        """Mean height of the valid cells (m): the starting height of the monoplotting iteration."""
        return float(np.nanmean(self.heights))

    # ------------------------------------------------------------------ #
    # Grid <-> ground coordinates
    # ------------------------------------------------------------------ #

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Ground coordinates of the column and row centres.

        Returns
        -------
        x : ndarray, shape (nx,)
            X (m) of the centres of columns 0..nx-1 (increasing).
        y : ndarray, shape (ny,)
            Y (m) of the centres of rows 0..ny-1 (decreasing: row 0 is north).
            ``np.meshgrid(x, y)`` gives the centre of every cell.
        """
        ny, nx = self.shape
        return (self.x_origin + self.cell_size * np.arange(nx), self.y_origin - self.cell_size * np.arange(ny))

    def xy_of(self, row, col) -> tuple[np.ndarray, np.ndarray]:
        """Ground coordinates of (fractional) grid positions.

        Parameters
        ----------
        row, col : array_like
            Row and column indices, integer or fractional (broadcast together).
            Integer positions are cell centres.

        Returns
        -------
        X, Y : ndarray
            Ground coordinates (m), shape of the broadcast inputs.

        Examples
        --------
        >>> dem = DEM(np.zeros((3, 4)), x_origin=100.0, y_origin=200.0, cell_size=5.0)
        >>> dem.xy_of([0, 2], [0, 3])
        (array([100., 115.]), array([200., 190.]))
        """
        row = np.asarray(row, dtype=np.float64)
        col = np.asarray(col, dtype=np.float64)
        return self.x_origin + col * self.cell_size, self.y_origin - row * self.cell_size

    def rowcol_of(self, X, Y) -> tuple[np.ndarray, np.ndarray]:
        """Fractional grid position of ground coordinates (inverse of :meth:`xy_of`).

        Parameters
        ----------
        X, Y : array_like
            Ground coordinates (m), broadcast together.

        Returns
        -------
        row, col : ndarray
            Fractional row and column; whole numbers at cell centres, row
            -0.5 at the northern edge and col -0.5 at the western edge.

        Examples
        --------
        >>> dem = DEM(np.zeros((3, 4)), x_origin=100.0, y_origin=200.0, cell_size=5.0)
        >>> dem.rowcol_of([112.5, 100.0], [195.0, 197.5])
        (array([1. , 0.5]), array([2.5, 0. ]))
        """
        X = np.asarray(X, dtype=np.float64)
        Y = np.asarray(Y, dtype=np.float64)
        return (self.y_origin - Y) / self.cell_size, (X - self.x_origin) / self.cell_size

    # ------------------------------------------------------------------ #
    # Lookups
    # ------------------------------------------------------------------ #

    def height(self, X, Y, method: str = "bilinear", outside: str = "raise"):
        """Terrain height at arbitrary ground coordinates.

        Parameters
        ----------
        X, Y : array_like
            Ground coordinates (m) of any shapes that broadcast together.
            Masked entries of masked arrays are passed through as masked
            (``outside="mask"`` only).
        method : {"nearest", "bilinear", "bicubic"}, optional
            ``"nearest"``: height of the cell that contains the point (a point
            on an edge between two cells takes the cell to the east/south).
            ``"bilinear"``: bilinear interpolation between the 2 x 2
            surrounding cell centres (the default).
            ``"bicubic"``: Keys' cubic convolution (a = -1/2) on the 4 x 4
            surrounding cell centres; see Notes.
        outside : {"raise", "mask"}, optional
            What to do with points outside the domain of `method` or whose
            interpolation uses a no-data cell. ``"raise"`` (default) raises
            :class:`~photolib.errors.OutsideDemError`; its message gives the
            number of such points, the first of them and the DEM bounds, and
            its attribute ``mask`` (bool array of the broadcast shape) marks
            them. ``"mask"`` returns a :class:`numpy.ma.MaskedArray` with them
            masked (their data are NaN).

        Returns
        -------
        Z : float, ndarray or numpy.ma.MaskedArray
            Heights (m), shape of the broadcast inputs (a NumPy float scalar
            for scalar input with ``outside="raise"``).

        Raises
        ------
        OutsideDemError
            With ``outside="raise"``, if any point is outside the domain or
            touches a no-data cell.
        InputError
            For an unknown `method` or `outside`, non-finite or non-numeric
            coordinates, shapes that do not broadcast, or masked coordinates
            with ``outside="raise"``.

        Notes
        -----
        Domains: ``"nearest"`` accepts every point of the grid area
        :attr:`bounds` (outer cell edges included). ``"bilinear"`` and
        ``"bicubic"`` accept points between the outermost cell *centres*,
        :attr:`valid_bounds`, edges included (with a tolerance of 1e-9 cell),
        so that a point exactly on an outer cell centre works; they never
        extrapolate.

        No data: a point is rejected if a no-data cell has a non-zero weight in
        its interpolation, i.e. the nearest cell for ``"nearest"``, any of the
        up to 2 x 2 cells for ``"bilinear"``, any of the up to 4 x 4 cells for
        ``"bicubic"``. A point exactly on a valid cell centre next to a hole
        is therefore still valid.

        Bicubic: Keys' cubic convolution kernel with a = -1/2 (R. Keys, "Cubic
        convolution interpolation for digital image processing", IEEE Trans.
        ASSP 29(6), 1981) is used rather than a B-spline (for example
        ``scipy.ndimage.map_coordinates(order=3)``) because it is local -- a
        no-data cell affects only its 4 x 4 neighbourhood, whereas the spline
        prefilter spreads it over the whole grid -- it passes through the
        cell-centre heights, and it reproduces planes and quadratic surfaces
        exactly. In the first and last row and column the missing outer
        neighbour is extrapolated as in Keys' paper, f(-1) = 3 f(0) - 3 f(1)
        + f(2), which keeps planes and quadratics exact up to the edge.

        Examples
        --------
        >>> dem = DEM.from_function(lambda X, Y: 200.0 + 0.05 * X - 0.02 * Y,
        ...                         x_origin=0.0, y_origin=100.0, cell_size=10.0, shape=(11, 11))
        >>> dem.height([12.0, 55.5], [48.0, 91.0])
        array([199.64 , 200.955])
        >>> float(dem.height(100.0, 0.0, method="bicubic"))   # an outer cell centre
        205.0
        >>> dem.height([50.0, 130.0], [50.0, 50.0], outside="mask")
        masked_array(data=[201.5, --],
                     mask=[False,  True],
               fill_value=1e+20)
        >>> dem.height(130.0, 50.0)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        photolib.errors.OutsideDemError: 1 of 1 point is outside the DEM ...
        """
        method = _check_choice("method", method, METHODS)
        outside = _check_choice("outside", outside, OUTSIDE_MODES)
        X, Y, masked = _coordinates(X, Y, outside)
        rows, cols = self.rowcol_of(X.ravel(), Y.ravel())
        if method == "nearest":
            values, out, missing = _sample_nearest(self.heights, rows, cols)
        elif method == "bilinear":
            values, out, missing = _sample_bilinear(self._height_grid, rows, cols)
        else:
            values, out, missing = _sample_bicubic(self._padded_height_grid, rows, cols)
        return self._result([values], out, missing, masked, X, Y, outside, f"{method} height")[0]

    def grid_heights(self, X) -> GridHeights:
        """Bilinear heights on an axis-aligned grid with column centres ``X`` (m), row block by row block.

        Much faster than :meth:`height` for a regular grid such as an orthophoto's: see
        :class:`GridHeights`.

        Examples
        --------
        >>> dem = DEM.from_function(lambda X, Y: 200.0 + 0.05 * X - 0.02 * Y,
        ...                         x_origin=0.0, y_origin=100.0, cell_size=10.0, shape=(11, 11))
        >>> h = dem.grid_heights(np.array([5.0, 15.0]))(np.array([95.0, 50.0]))
        >>> print(np.round(h, 3))
        [[198.35 198.85]
         [199.25 199.75]]
        """
        return GridHeights(self, X)

    def gradient(self, X, Y, outside: str = "raise"):
        """Terrain gradient (dZ/dX, dZ/dY) at arbitrary ground coordinates.

        The gradient is estimated at every cell centre by central differences
        of the neighbouring heights (a one-sided difference where a neighbour
        is missing: at the grid edge or next to a no-data cell) and then
        interpolated bilinearly to the points. Exact for planes.

        Parameters
        ----------
        X, Y : array_like
            Ground coordinates (m), broadcast together.
        outside : {"raise", "mask"}, optional
            As for :meth:`height` with ``method="bilinear"`` (domain: between
            the outermost cell centres). A cell with no height, or with no
            valid neighbour along an axis, has no gradient.

        Returns
        -------
        dZdX, dZdY : ndarray or numpy.ma.MaskedArray
            Height change per metre towards east and towards north
            (dimensionless), each of the broadcast shape.

        Raises
        ------
        OutsideDemError, InputError
            As for :meth:`height`.

        Examples
        --------
        >>> dem = DEM.from_function(lambda X, Y: 200.0 + 0.05 * X - 0.02 * Y,
        ...                         x_origin=0.0, y_origin=100.0, cell_size=10.0, shape=(11, 11))
        >>> gx, gy = dem.gradient(33.3, 0.0)
        >>> round(float(gx), 12), round(float(gy), 12)
        (0.05, -0.02)
        """
        outside = _check_choice("outside", outside, OUTSIDE_MODES)
        X, Y, masked = _coordinates(X, Y, outside)
        rows, cols = self.rowcol_of(X.ravel(), Y.ravel())
        gx_grid, gy_grid = self._gradient_grids
        gx, out, missing_x = _sample_bilinear(gx_grid, rows, cols)
        gy, _, missing_y = _sample_bilinear(gy_grid, rows, cols)
        gx, gy = self._result([gx, gy], out, missing_x | missing_y, masked, X, Y, outside, "gradient")
        return gx, gy

    def slope(self, X, Y, outside: str = "raise"):
        """Terrain slope angle at arbitrary ground coordinates.

        Parameters
        ----------
        X, Y : array_like
            Ground coordinates (m), broadcast together.
        outside : {"raise", "mask"}, optional
            As for :meth:`gradient`.

        Returns
        -------
        slope : ndarray or numpy.ma.MaskedArray
            Angle between the terrain and the horizontal plane in **radians**,
            ``arctan(hypot(dZ/dX, dZ/dY))``, broadcast shape.

        Examples
        --------
        >>> dem = DEM.from_function(lambda X, Y: 0.0 * Y + X, x_origin=0.0,
        ...                         y_origin=10.0, cell_size=10.0, shape=(2, 2))
        >>> float(np.degrees(dem.slope(5.0, 5.0)))
        45.0
        """
        gx, gy = self.gradient(X, Y, outside=outside)
        if np.ma.isMaskedArray(gx):
            return np.ma.arctan(np.ma.hypot(gx, gy))
        return np.arctan(np.hypot(gx, gy))

    # ------------------------------------------------------------------ #
    # Internals
    # ------------------------------------------------------------------ #

    @cached_property
    def _height_grid(self) -> _Grid:
        return _Grid.of(self.heights)

    @cached_property
    def _padded_height_grid(self) -> _Grid:
        return _Grid.of(_keys_pad(_keys_pad(self.heights, axis=0), axis=1))

    @cached_property
    def _gradient_grids(self) -> tuple[_Grid, _Grid]:
        # dZ/dX along columns; dZ/dY = -dZ/d(row) / cell_size because rows run southwards.
        gx = _central_differences(self.heights, axis=1) / self.cell_size
        gy = -_central_differences(self.heights, axis=0) / self.cell_size
        return _Grid.of(gx), _Grid.of(gy)

    def _result(self, arrays, out, missing, masked, X, Y, mode, what):
        """Reshape sampled values; raise or mask the invalid points."""
        shape = X.shape
        missing = missing & ~out
        bad = out | missing | masked.ravel()
        if mode == "raise":
            if bad.any():
                raise self._outside_error(bad, out, missing, X.ravel(), Y.ravel(), shape, what)
            return [a.reshape(shape)[()] for a in arrays]
        bad = bad.reshape(shape)
        return [np.ma.MaskedArray(np.where(bad, np.nan, a.reshape(shape)), mask=bad) for a in arrays]

    def _outside_error(self, bad, out, missing, X, Y, shape, what) -> OutsideDemError:
        n_bad, n = int(bad.sum()), bad.size
        first = int(np.flatnonzero(bad)[0])
        reason = "outside the domain" if out[first] else "uses a no-data cell"
        domain = "grid area (cell edges)" if what.startswith("nearest") else "area between the outermost cell centres"
        xmin, ymin, xmax, ymax = self.valid_bounds
        exmin, eymin, exmax, eymax = self.bounds
        index = np.unravel_index(first, shape) if shape else ()
        message = (
            f"{n_bad} of {n} point{'' if n == 1 else 's'} {'is' if n_bad == 1 else 'are'} outside the DEM "
            f"or on no-data cells for the {what} lookup ({int(out.sum())} outside the {domain}, "
            f"{int(missing.sum())} using no-data cells); first: X = {X[first]:.3f} m, Y = {Y[first]:.3f} m "
            f"at index {tuple(int(i) for i in index)} ({reason}). DEM cell centres span "
            f"X {xmin:.3f}..{xmax:.3f} m, Y {ymin:.3f}..{ymax:.3f} m; cell edges X {exmin:.3f}..{exmax:.3f} m, "
            f"Y {eymin:.3f}..{eymax:.3f} m. Pass outside='mask' to get a masked array instead."
        )
        error = OutsideDemError(message)
        error.mask = bad.reshape(shape)
        error.n_outside = int(out.sum())
        error.n_nodata = int(missing.sum())
        return error


# --------------------------------------------------------------------------- #
# Sampling helpers (all vectorised over flat arrays of fractional row/col)
# --------------------------------------------------------------------------- #


class GridHeights:
    """The DEM's bilinear surface on the rows of an axis-aligned grid (float32; NaN: none).

    Bilinear interpolation is linear along X, then linear along Y. The grid's columns share
    their DEM columns and its rows their DEM rows, so the surface is first interpolated along
    X on the few DEM rows a block of grid rows needs, then along Y for every cell: two
    multiply-adds per cell instead of four gathers. The result equals :meth:`DEM.height` with
    ``method="bilinear"`` (to float32 precision); a cell beyond the outermost cell centres, or
    whose 2 x 2 neighbourhood holds a no-data cell (even with zero weight), is NaN.

    Parameters
    ----------
    dem : DEM
    X : ndarray, shape (cols,)
        Ground X of the grid's column centres, m.

    Calling it with ``Y`` (shape (rows,), the Y of a block of row centres, m) returns the
    heights, shape (rows, cols), m.
    """

    def __init__(self, dem: DEM, X):
        self.dem = dem
        nx = dem.shape[1]
        cols = (np.asarray(X, dtype=float) - dem.x_origin) / dem.cell_size
        self.out_c = (cols < -1e-9) | (cols > nx - 1 + 1e-9)
        cc = np.clip(cols, 0, nx - 1)
        self.c0 = np.minimum(np.floor(cc), nx - 2).astype(np.intp)
        self.u = (cc - self.c0).astype(np.float32)

    def __call__(self, Y):
        dem = self.dem
        ny = dem.shape[0]
        rows = (dem.y_origin - np.asarray(Y, dtype=float)) / dem.cell_size
        out_r = (rows < -1e-9) | (rows > ny - 1 + 1e-9)
        rc = np.clip(rows, 0, ny - 1)
        i0 = np.minimum(np.floor(rc), ny - 2).astype(np.intp)
        t = (rc - i0).astype(np.float32)[:, None]
        lo, hi = int(i0.min()), int(i0.max()) + 2
        strip = dem.heights[lo:hi].astype(np.float32)
        along_x = strip[:, self.c0] * (1 - self.u) + strip[:, self.c0 + 1] * self.u  # (DEM rows, cols)
        top = along_x[i0 - lo]
        h = top + t * (along_x[i0 - lo + 1] - top)
        if out_r.any():
            h[out_r] = np.nan
        if self.out_c.any():
            h[:, self.out_c] = np.nan
        return h


@dataclass(frozen=True)
class _Grid:
    """A grid with NaN holes split into finite values (holes set to 0) and a hole mask."""

    values: np.ndarray
    missing: np.ndarray
    any_missing: bool = True

    @classmethod
    def of(cls, grid: np.ndarray) -> _Grid:
        missing = np.isnan(grid)
        return cls(np.ascontiguousarray(np.where(missing, 0.0, grid)), missing, bool(missing.any()))


def _check_choice(name: str, value, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise InputError(f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}")
    return value


def _check_epsg(value, name: str) -> int | None:
    if value is None:
        return None
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and 0 < value < _USER_DEFINED:
        return int(value)
    raise InputError(f"{name} must be None or an EPSG code 1..32766, got {value!r}")


def _coordinates(X, Y, mode: str):
    """Broadcast X, Y to float arrays; return them and the mask of masked input entries."""
    mask_x, mask_y = np.ma.getmaskarray(X), np.ma.getmaskarray(Y)
    try:
        X = np.asarray(np.ma.getdata(X), dtype=np.float64)
        Y = np.asarray(np.ma.getdata(Y), dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("ground coordinates X, Y must be numbers or numeric arrays") from None
    try:
        X, Y, mask_x, mask_y = np.broadcast_arrays(X, Y, mask_x, mask_y)
    except ValueError:
        raise InputError(f"X (shape {X.shape}) and Y (shape {Y.shape}) do not broadcast together") from None
    masked = mask_x | mask_y
    if masked.any():
        if mode == "raise":
            raise InputError("masked ground coordinates need outside='mask'")
        X, Y = np.where(masked, 0.0, X), np.where(masked, 0.0, Y)
    finite = np.isfinite(X) & np.isfinite(Y)
    if not finite.all():
        first = int(np.flatnonzero(~finite.ravel())[0])
        raise InputError(
            f"ground coordinates must be finite; got X = {X.ravel()[first]}, Y = {Y.ravel()[first]} "
            f"at flat index {first}"
        )
    return X, Y, masked


def _inside(rows, cols, lo, hi_row, hi_col):
    tol = _EDGE_TOLERANCE
    return (rows >= lo - tol) & (rows <= hi_row + tol) & (cols >= lo - tol) & (cols <= hi_col + tol)


def _sample_nearest(heights: np.ndarray, rows, cols):
    ny, nx = heights.shape
    out = ~_inside(rows, cols, -0.5, ny - 0.5, nx - 0.5)
    r = np.clip(np.floor(rows + 0.5), 0, ny - 1).astype(np.intp)
    c = np.clip(np.floor(cols + 0.5), 0, nx - 1).astype(np.intp)
    values = heights[r, c]
    missing = np.isnan(values)
    return np.where(missing, 0.0, values), out, missing


def _cell_and_fraction(pos, n):
    """Lower stencil index i0 in 0..n-2 and fraction t in [0, 1] with pos = i0 + t (clipped into the grid)."""
    pos = np.clip(pos, 0.0, n - 1.0)
    i0 = np.minimum(np.floor(pos), n - 2).astype(np.intp)
    return i0, pos - i0


def _convolve(grid: _Grid, r0, c0, row_weights, col_weights):
    """Sum of w_row[k] * w_col[l] * grid[r0 + k, c0 + l]; a hole counts where the weight is non-zero."""
    values = np.zeros(r0.shape)
    missing = np.zeros(r0.shape, dtype=bool)
    nx = grid.values.shape[1]
    flat = grid.values.ravel()
    holes = grid.missing.ravel()
    base = r0 * nx + c0  # flat indices: one gather per neighbour instead of 2-D fancy indexing
    for k, wr in enumerate(row_weights):
        for l, wc in enumerate(col_weights):
            w = wr * wc
            idx = base + (k * nx + l)
            values += w * flat.take(idx)
            if grid.any_missing:
                missing |= (w != 0.0) & holes.take(idx)
    return values, missing


def _sample_bilinear(grid: _Grid, rows, cols):
    ny, nx = grid.values.shape
    out = ~_inside(rows, cols, 0.0, ny - 1.0, nx - 1.0)
    r0, t = _cell_and_fraction(rows, ny)
    c0, u = _cell_and_fraction(cols, nx)
    values, missing = _convolve(grid, r0, c0, (1.0 - t, t), (1.0 - u, u))
    return values, out, missing


def _keys_weights(t):
    """Keys' cubic convolution weights (a = -1/2) of the samples at offsets -1, 0, 1, 2 for 0 <= t <= 1."""
    return (
        ((2.0 - t) * t - 1.0) * t / 2.0,
        ((3.0 * t - 5.0) * t * t + 2.0) / 2.0,
        ((4.0 - 3.0 * t) * t + 1.0) * t / 2.0,
        (t - 1.0) * t * t / 2.0,
    )


def _keys_pad(grid: np.ndarray, axis: int) -> np.ndarray:
    """Add one extrapolated row/column on both sides along `axis` (Keys' end condition).

    f(-1) = 3 f(0) - 3 f(1) + f(2) is exact for quadratics; with only two
    samples the linear rule f(-1) = 2 f(0) - f(1) is used. NaN propagates.
    """
    a = np.moveaxis(grid, axis, 0)
    if a.shape[0] >= 3:
        first, last = 3.0 * a[0] - 3.0 * a[1] + a[2], 3.0 * a[-1] - 3.0 * a[-2] + a[-3]
    else:
        first, last = 2.0 * a[0] - a[1], 2.0 * a[-1] - a[-2]
    return np.moveaxis(np.concatenate([first[None], a, last[None]]), 0, axis)


def _sample_bicubic(padded: _Grid, rows, cols):
    ny, nx = padded.values.shape[0] - 2, padded.values.shape[1] - 2
    out = ~_inside(rows, cols, 0.0, ny - 1.0, nx - 1.0)
    r0, t = _cell_and_fraction(rows, ny)
    c0, u = _cell_and_fraction(cols, nx)
    # In the padded grid, original index i sits at i + 1, so offsets -1..2 start at r0.
    values, missing = _convolve(padded, r0, c0, _keys_weights(t), _keys_weights(u))
    return values, out, missing


def _central_differences(heights: np.ndarray, axis: int) -> np.ndarray:
    """Derivative per grid step along `axis`: central where possible, else one-sided, else NaN."""
    step = np.diff(heights, axis=axis)
    pad_shape = list(heights.shape)
    pad_shape[axis] = 1
    nan = np.full(pad_shape, np.nan)
    before = np.concatenate([nan, step], axis=axis)  # f(i) - f(i-1)
    after = np.concatenate([step, nan], axis=axis)  # f(i+1) - f(i)
    return np.where(np.isnan(before), after, np.where(np.isnan(after), before, 0.5 * (before + after)))


# --------------------------------------------------------------------------- #
# Files
# --------------------------------------------------------------------------- #


def _existing_file(path) -> Path:
    path = Path(path)
    if not path.exists():
        raise DemFileNotFoundError(f"DEM file not found: '{path}'")
    if not path.is_file():
        raise RasterFormatError(f"'{path}' is not a file")
    return path


def _make_dem(path: Path, heights, x_origin, y_origin, cell_size, nodata, epsg=None) -> DEM:
    try:
        return DEM(heights, x_origin, y_origin, cell_size, nodata, epsg)
    except (DemError, InputError) as error:
        raise RasterFormatError(f"'{path}': {error}") from error


def read_dem(path) -> DEM:
    """Read a DEM file, choosing the format by the file-name suffix.

    Parameters
    ----------
    path : str or os.PathLike
        ``.asc`` for an ESRI ASCII grid, ``.tif`` or ``.tiff`` for a GeoTIFF
        (case-insensitive).

    Returns
    -------
    DEM

    Raises
    ------
    DemFileNotFoundError
        If the file does not exist (also a :class:`FileNotFoundError`).
    RasterFormatError
        For an unknown suffix or a malformed file.

    See Also
    --------
    read_esri_ascii, read_geotiff_dem

    Examples
    --------
    >>> import pathlib, tempfile
    >>> dem = DEM(np.arange(6.0).reshape(2, 3), x_origin=0.0, y_origin=10.0, cell_size=10.0)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     for name in ("dem.asc", "dem.tif"):
    ...         write = write_esri_ascii if name.endswith(".asc") else write_geotiff_dem
    ...         write(dem, pathlib.Path(folder) / name)
    ...         back = read_dem(pathlib.Path(folder) / name)
    ...         print(name, back.shape, back.x_origin, back.y_origin, back.cell_size, float(back.heights[1, 2]))
    dem.asc (2, 3) 0.0 10.0 10.0 5.0
    dem.tif (2, 3) 0.0 10.0 10.0 5.0
    """
    path = _existing_file(path)
    suffix = path.suffix.lower()
    if suffix == ".asc":
        return read_esri_ascii(path)
    if suffix in (".tif", ".tiff"):
        return read_geotiff_dem(path)
    raise RasterFormatError(
        f"cannot tell the DEM format of '{path}' from its suffix '{path.suffix}': "
        f"use .asc (ESRI ASCII grid) or .tif/.tiff (GeoTIFF), or call read_esri_ascii/read_geotiff_dem"
    )


# ---- ESRI ASCII grid ------------------------------------------------------ #

_ASC_KEYS = ("ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter", "cellsize", "nodata_value")


def read_esri_ascii(path) -> DEM:
    """Read an ESRI ASCII grid (``.asc``).

    The header has one ``key value`` pair per line, keys case-insensitive and
    in any order: ``ncols``, ``nrows``, ``cellsize``, either ``xllcorner`` and
    ``yllcorner`` (lower-left corner of the lower-left cell) or ``xllcenter``
    and ``yllcenter`` (its centre), and optionally ``nodata_value`` (default
    -9999). Then follow nrows x ncols heights, north row first, separated by
    any whitespace.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    DEM

    Raises
    ------
    DemFileNotFoundError
        If the file does not exist.
    RasterFormatError
        For a missing, repeated or unknown header key, a non-numeric or
        non-finite value, a non-integer or non-positive ncols/nrows, a
        cellsize <= 0, or a number of heights different from nrows x ncols.
        The message names the file and the offending line.
    """
    path = _existing_file(path)

    def fail(message: str, line: int | None = None) -> RasterFormatError:
        return RasterFormatError(f"'{path}'{'' if line is None else f', line {line}'}: {message}")

    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except UnicodeDecodeError as error:
        raise fail(f"not an ESRI ASCII grid: non-ASCII byte at offset {error.start}") from None

    header: dict[str, tuple[str, int]] = {}  # key -> (value text, line number)
    data_start = len(lines)
    for number, line in enumerate(lines, start=1):
        tokens = line.split()
        if not tokens:
            continue
        try:
            float(tokens[0])
        except ValueError:
            pass  # not a number: a header line
        else:
            data_start = number - 1
            break
        key = tokens[0].lower()
        if len(tokens) != 2:
            raise fail(f"a header line must be 'key value', got {line.strip()!r}", number)
        if key not in _ASC_KEYS:
            raise fail(f"unknown header key {tokens[0]!r} (expected {', '.join(_ASC_KEYS)})", number)
        if key in header:
            raise fail(f"header key {tokens[0]!r} appears twice", number)
        header[key] = (tokens[1], number)

    def number_of(key: str) -> float:
        if key not in header:
            raise fail(f"missing header key {key!r}")
        text, line = header[key]
        try:
            value = float(text)
        except ValueError:
            raise fail(f"header key {key!r} has a non-numeric value {text!r}", line) from None
        if not math.isfinite(value):
            raise fail(f"header key {key!r} must be finite, got {text!r}", line)
        return value

    size = {}
    for key in ("ncols", "nrows"):
        value = number_of(key)
        if value != int(value) or value < 1:
            raise fail(f"{key} must be a positive integer, got {header[key][0]!r}", header[key][1])
        size[key] = int(value)
    ncols, nrows = size["ncols"], size["nrows"]
    cellsize = number_of("cellsize")
    if cellsize <= 0.0:
        raise fail(f"cellsize must be > 0, got {header['cellsize'][0]!r}", header["cellsize"][1])
    nodata = number_of("nodata_value") if "nodata_value" in header else -9999.0

    corner = [k for k in ("xllcorner", "yllcorner") if k in header]
    centre = [k for k in ("xllcenter", "yllcenter") if k in header]
    if corner and centre:
        raise fail(f"the header mixes {corner + centre}; give xll/yll either as corner or as center")
    if centre:
        x_origin = number_of("xllcenter")
        y_origin = number_of("yllcenter") + (nrows - 1) * cellsize
    else:
        x_origin = number_of("xllcorner") + 0.5 * cellsize
        y_origin = number_of("yllcorner") + (nrows - 0.5) * cellsize

    data_lines = lines[data_start:]
    tokens = " ".join(data_lines).split()
    expected = nrows * ncols
    if len(tokens) != expected:
        raise fail(
            f"expected nrows x ncols = {nrows} x {ncols} = {expected} heights after the header, found {len(tokens)}"
        )
    try:
        values = np.array(tokens, dtype=np.float64)
    except ValueError:
        for offset, line in enumerate(data_lines):
            for token in line.split():
                try:
                    float(token)
                except ValueError:
                    raise fail(f"non-numeric height {token!r}", data_start + offset + 1) from None
        values = np.array([float(token) for token in tokens])
    if not np.isfinite(values).all():
        bad = tokens[int(np.flatnonzero(~np.isfinite(values))[0])]
        raise fail(f"non-finite height {bad!r}; mark missing cells with NODATA_value")
    return _make_dem(path, values.reshape(nrows, ncols), x_origin, y_origin, cellsize, nodata)


def write_esri_ascii(dem: DEM, path, *, fmt: str = "%.3f", header: str = "corner") -> None:
    """Write a DEM as an ESRI ASCII grid.

    Parameters
    ----------
    dem : DEM
    path : str or os.PathLike
        Output file (overwritten).
    fmt : str, optional
        printf-style format of the heights, default ``"%.3f"`` (1 mm). No-data
        cells are written as ``repr(dem.nodata)``, the same text as the
        ``NODATA_value`` header line.
    header : {"corner", "center"}, optional
        Write ``xllcorner``/``yllcorner`` (default) or ``xllcenter``/``yllcenter``.

    Notes
    -----
    One line per grid row, north row first, ``\\n`` line ends; the output is
    byte-for-byte reproducible.
    """
    header = _check_choice("header", header, ("corner", "center"))
    ny, nx = dem.shape
    if header == "corner":
        xmin, ymin, _, _ = dem.bounds
        position = [("xllcorner", xmin), ("yllcorner", ymin)]
    else:
        xmin, ymin, _, _ = dem.valid_bounds
        position = [("xllcenter", xmin), ("yllcenter", ymin)]
    nodata_text = repr(dem.nodata)
    lines = [f"ncols {nx}", f"nrows {ny}"]
    lines += [f"{key} {value!r}" for key, value in position]
    lines += [f"cellsize {dem.cell_size!r}", f"NODATA_value {nodata_text}"]
    missing = np.isnan(dem.heights)
    text = np.where(missing, nodata_text, np.char.mod(fmt, np.where(missing, 0.0, dem.heights)))
    lines += [" ".join(row) for row in text.tolist()]
    Path(path).write_text("\n".join(lines) + "\n", encoding="ascii", newline="\n")


# ---- GeoTIFF -------------------------------------------------------------- #


def _geo_keys(values, path: Path) -> dict[int, int]:
    """Short-valued GeoKeys of a GeoKeyDirectoryTag (keys stored in other tags are skipped)."""
    values = [int(v) for v in values]
    if len(values) < 4 or values[0] != 1:
        raise RasterFormatError(f"'{path}': malformed GeoKeyDirectoryTag (header {values[:4]})")
    count = values[3]
    if len(values) < 4 + 4 * count:
        raise RasterFormatError(f"'{path}': GeoKeyDirectoryTag announces {count} keys but is truncated")
    keys = {}
    for i in range(count):
        key, location, _, value = values[4 + 4 * i : 8 + 4 * i]
        if location == 0:
            keys[key] = value
    return keys


def read_geotiff_dem(path) -> DEM:
    """Read a single-band GeoTIFF DEM.

    The georeference comes from ModelPixelScaleTag + ModelTiepointTag (one
    tiepoint, at any raster position) or from an axis-aligned
    ModelTransformationTag. GTRasterTypeGeoKey selects the pixel
    registration: PixelIsArea (the default) puts raster position (i, j) at
    the upper-left *corner* of pixel (i, j); PixelIsPoint puts it at the pixel
    *centre*. The GDAL_NODATA tag, if present, gives the no-data value; NaN
    pixels are no data as well. ProjectedCSTypeGeoKey becomes ``DEM.epsg``.
    Only the first image of a multi-image file is read.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    DEM

    Raises
    ------
    DemFileNotFoundError
        If the file does not exist.
    RasterFormatError
        If the file is not a TIFF, has more than one band or a non-numeric
        sample type, lacks the georeference tags, is rotated or sheared
        (ModelTransformationTag with off-diagonal terms), has several
        tiepoints, non-square or south-up pixels, geographic (degree)
        coordinates or non-metre units, or an unreadable GDAL_NODATA value.
    """
    import tifffile

    path = _existing_file(path)
    try:
        with tifffile.TiffFile(path) as tif:
            page = tif.pages[0]
            tags = {tag.code: tag.value for tag in page.tags}
            samples = int(page.samplesperpixel)
            data = page.asarray() if samples == 1 else None
    except (tifffile.TiffFileError, ValueError, IndexError) as error:
        raise RasterFormatError(f"'{path}' is not a readable TIFF file: {error}") from None
    if samples != 1 or data.ndim != 2:
        raise RasterFormatError(f"'{path}': a DEM GeoTIFF must have one band, this one has {samples}")
    if data.dtype.kind not in "fiu":
        raise RasterFormatError(f"'{path}': unsupported sample type {data.dtype} (need integers or floats)")

    keys = _geo_keys(tags[_TAG_GEO_KEY_DIRECTORY], path) if _TAG_GEO_KEY_DIRECTORY in tags else {}
    if keys.get(_KEY_MODEL_TYPE, _MODEL_TYPE_PROJECTED) != _MODEL_TYPE_PROJECTED:
        geographic = keys[_KEY_MODEL_TYPE] == _MODEL_TYPE_GEOGRAPHIC
        kind = "geographic (longitude/latitude)" if geographic else "non-projected"
        raise RasterFormatError(
            f"'{path}': the grid is in {kind} coordinates (GTModelTypeGeoKey = {keys[_KEY_MODEL_TYPE]}); "
            f"a DEM needs projected coordinates in metres: reproject it first"
        )
    units = ((_KEY_PROJ_LINEAR_UNITS, "ProjLinearUnitsGeoKey"), (_KEY_VERTICAL_UNITS, "VerticalUnitsGeoKey"))
    for key, name in units:
        if keys.get(key, _UNIT_METRE) != _UNIT_METRE:
            raise RasterFormatError(f"'{path}': {name} = {keys[key]}, but only metres (9001) are supported")
    raster_type = keys.get(_KEY_RASTER_TYPE, _RASTER_PIXEL_IS_AREA)
    if raster_type not in (_RASTER_PIXEL_IS_AREA, _RASTER_PIXEL_IS_POINT):
        raise RasterFormatError(f"'{path}': unknown GTRasterTypeGeoKey value {raster_type} (1 = area, 2 = point)")
    epsg = keys.get(_KEY_PROJECTED_CS)
    epsg = epsg if epsg is not None and 0 < epsg < _USER_DEFINED else None

    scale, tiepoint = tags.get(_TAG_MODEL_PIXEL_SCALE), tags.get(_TAG_MODEL_TIEPOINT)
    transformation = tags.get(_TAG_MODEL_TRANSFORMATION)
    if transformation is not None:
        if scale is not None or tiepoint is not None:
            raise RasterFormatError(f"'{path}': has both ModelTransformationTag and ModelPixelScale/ModelTiepoint tags")
        m = np.asarray(transformation, dtype=np.float64)
        if m.size != 16:
            raise RasterFormatError(f"'{path}': ModelTransformationTag must hold 16 values, has {m.size}")
        m = m.reshape(4, 4)
        if m[0, 1] != 0.0 or m[1, 0] != 0.0:
            raise RasterFormatError(
                f"'{path}': the grid is rotated or sheared (ModelTransformationTag off-diagonal terms "
                f"{m[0, 1]!r}, {m[1, 0]!r}); only north-up grids are supported: resample it first (e.g. gdalwarp)"
            )
        sx, sy, i, j, x_tie, y_tie = m[0, 0], -m[1, 1], 0.0, 0.0, m[0, 3], m[1, 3]
    else:
        if scale is None or tiepoint is None:
            raise RasterFormatError(
                f"'{path}' has no georeference: it needs ModelPixelScaleTag (33550) and ModelTiepointTag "
                f"(33922), or ModelTransformationTag (34264)"
            )
        if len(scale) < 2 or len(tiepoint) < 6 or len(tiepoint) % 6:
            raise RasterFormatError(f"'{path}': malformed ModelPixelScaleTag {scale} or ModelTiepointTag {tiepoint}")
        if len(tiepoint) > 6:
            raise RasterFormatError(
                f"'{path}': {len(tiepoint) // 6} tiepoints (a control-point georeference) are not supported; "
                f"only one tiepoint plus a pixel scale"
            )
        sx, sy = float(scale[0]), float(scale[1])
        i, j, _, x_tie, y_tie, _ = (float(v) for v in tiepoint)
    if not (sx > 0.0 and sy > 0.0):
        raise RasterFormatError(
            f"'{path}': pixel size ({sx!r}, {sy!r}) must be positive in X and Y (a north-up grid with row 0 north)"
        )
    if abs(sx - sy) > 1e-9 * sx:
        raise RasterFormatError(f"'{path}': non-square pixels {sx!r} x {sy!r} m are not supported")

    # Raster position of the centre of pixel (0, 0): (0.5, 0.5) for PixelIsArea, (0, 0) for PixelIsPoint.
    centre = 0.5 if raster_type == _RASTER_PIXEL_IS_AREA else 0.0
    x_origin = x_tie + (centre - i) * sx
    y_origin = y_tie - (centre - j) * sy

    nodata = -9999.0
    if _TAG_GDAL_NODATA in tags:
        text = str(tags[_TAG_GDAL_NODATA]).strip().strip("\x00")
        try:
            value = float(text)
        except ValueError:
            raise RasterFormatError(f"'{path}': GDAL_NODATA tag {text!r} is not a number") from None
        if math.isfinite(value):
            nodata = value
    return _make_dem(path, data.astype(np.float64), x_origin, y_origin, sx, nodata, epsg)


def write_geotiff_dem(dem: DEM, path, crs_epsg: int | None = None, *, dtype: str = "float64") -> None:
    """Write a DEM as a single-band GeoTIFF (PixelIsArea, uncompressed).

    Parameters
    ----------
    dem : DEM
    path : str or os.PathLike
        Output file (overwritten).
    crs_epsg : int, optional
        EPSG code of the projected CRS, written as ProjectedCSTypeGeoKey.
        Default: ``dem.epsg`` (none for a local ground system).
    dtype : {"float64", "float32"}, optional
        Sample type. float64 (default) stores the heights exactly.

    Notes
    -----
    Tags written (by :func:`photolib.raster.geotiff_tags`): ModelPixelScaleTag (33550) =
    (cell_size, cell_size, 0); ModelTiepointTag (33922) tying raster (0, 0) to the
    upper-left corner of the grid; GeoKeyDirectoryTag (34735) with GTModelTypeGeoKey =
    projected, GTRasterTypeGeoKey = RasterPixelIsArea, ProjLinearUnitsGeoKey = metre and,
    with an EPSG code, ProjectedCSTypeGeoKey; GDAL_NODATA (42113) as ASCII text. No-data cells
    hold the nodata value (as stored in `dtype`). The output is byte-for-byte
    reproducible (no time stamp).
    """
    import tifffile

    if dtype not in ("float32", "float64"):
        raise InputError(f"dtype must be 'float32' or 'float64', got {dtype!r}")
    epsg = dem.epsg if crs_epsg is None else _check_epsg(crs_epsg, "crs_epsg")
    nodata = float(np.dtype(dtype).type(dem.nodata))
    data = np.where(np.isnan(dem.heights), nodata, dem.heights).astype(dtype)

    from .raster import Georeference, geotiff_tags  # raster builds on dem; imported here to avoid a cycle

    georef = Georeference(dem.x_origin, dem.y_origin, dem.cell_size, dem.shape, epsg)
    extratags = geotiff_tags(georef, nodata=nodata)
    tifffile.imwrite(
        Path(path), data, photometric="minisblack", metadata=None, software="photolib", extratags=extratags
    )
