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

The grid is a :class:`photolib.grid.Georeference` (:attr:`DEM.georef`); the
lookups use the kernels of :mod:`photolib.kernels`, the same names and meanings
as the resampling of images.

Files
-----
ESRI ASCII grids (``.asc``) and single-band GeoTIFFs (``.tif``/``.tiff``) are
read with :func:`photolib.demfile.read_dem` (or the format-specific readers) and
written with :func:`~photolib.demfile.write_esri_ascii` and
:func:`~photolib.demfile.write_geotiff_dem`.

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

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import numpy.typing as npt

from ._checks import choice, epsg_code, number
from .crs import CRS
from .errors import DemError, InputError, OutsideDemError
from .grid import Bounds, Georeference, grid_numbers
from .kernels import (
    EDGE_TOLERANCE,
    HoledGrid,
    check_method,
    keys_pad,
    sample_bicubic,
    sample_bilinear,
    sample_nearest,
)
from .plausibility import check_heights

__all__ = ["DEM", "GridHeights", "OUTSIDE_MODES"]

#: Ways to treat points outside the DEM or on no-data cells.
OUTSIDE_MODES = ("raise", "mask")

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
    crs : CRS or str, optional
        The projected CRS (:class:`photolib.crs.CRS`, or text for
        :func:`photolib.crs.parse_crs`), e.g. a user-defined transverse Mercator
        read from a GeoTIFF; with an EPSG code, ``epsg`` is that code.

    Raises
    ------
    DemError
        If `heights` is not a 2-D grid of at least 2 x 2 cells, contains
        infinite values, has no valid cell at all, or a height with magnitude
        over 1e6 m (:data:`photolib.plausibility.MAX_ABS_HEIGHT`; the message
        names the cell).
    InputError
        If a georeference value is not a finite number or `cell_size` <= 0.

    Attributes
    ----------
    georef : Georeference
        The grid (origin, cell size, shape, epsg); :attr:`bounds`, :meth:`xy_of`,
        :meth:`rowcol_of` and :meth:`cell_centres` are its.

    See Also
    --------
    photolib.demfile.read_dem, photolib.demfile.write_esri_ascii, photolib.demfile.write_geotiff_dem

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
    crs: CRS | None = None
    georef: Georeference = field(init=False)

    def __post_init__(self) -> None:
        x, y, cell = grid_numbers(self.x_origin, self.y_origin, self.cell_size, what="DEM")
        nodata = number(self.nodata, "DEM nodata")
        if not np.isfinite(nodata):
            raise InputError(f"DEM nodata must be finite, got {nodata}")
        for name, value in (("x_origin", x), ("y_origin", y), ("cell_size", cell), ("nodata", nodata)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "epsg", epsg_code(self.epsg, "DEM epsg"))
        heights = self._checked_heights()
        object.__setattr__(self, "heights", heights)
        georef = Georeference(x, y, cell, heights.shape, self.epsg, self.crs)
        object.__setattr__(self, "georef", georef)
        object.__setattr__(self, "epsg", georef.epsg)
        object.__setattr__(self, "crs", georef.crs)

    def _checked_heights(self) -> np.ndarray:
        """The heights as a read-only float64 copy, NaN for no data."""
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
        hint = f"mark unknown cells with the nodata value ({self.nodata:g}), or give the heights in metres"
        check_heights(heights, "DEM heights", error=DemError, hint=hint)
        heights.flags.writeable = False
        return heights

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
        crs: CRS | str | None = None,
    ) -> DEM:
        """Build a DEM by evaluating ``Z = func(X, Y)`` at the cell centres.

        Parameters
        ----------
        func : callable
            Vectorised function of ground coordinate arrays X, Y (m), each of
            shape (ny, nx), returning heights (m) of the same shape.
        x_origin, y_origin, cell_size, nodata, epsg, crs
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
        grid = Georeference(*grid_numbers(x_origin, y_origin, cell_size, what="DEM"), shape)
        X, Y = np.meshgrid(*grid.cell_centres())
        heights = np.asarray(func(X, Y), dtype=np.float64)
        return cls(heights, grid.x_origin, grid.y_origin, grid.cell_size, nodata, epsg, crs)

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
    def bounds(self) -> Bounds:
        """Outer cell edges ``(xmin, ymin, xmax, ymax)`` in metres: the area the grid covers."""
        return self.georef.bounds

    @property
    def valid_bounds(self) -> Bounds:
        """Extent of the cell centres ``(xmin, ymin, xmax, ymax)`` in metres.

        This is the domain of bilinear and bicubic interpolation: both
        interpolate between cell centres and do not extrapolate beyond the
        outermost ones. (No-data holes inside it are excluded separately.)
        """
        return self.georef.centre_bounds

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
        return self.georef.cell_centres()

    def xy_of(self, row: npt.ArrayLike, col: npt.ArrayLike) -> tuple:
        """Ground coordinates of (fractional) grid positions.

        Parameters
        ----------
        row, col : array_like
            Row and column indices, integer or fractional (broadcast together).
            Integer positions are cell centres.

        Returns
        -------
        X, Y : ndarray (float for scalar input)
            Ground coordinates (m), shape of the broadcast inputs.

        Examples
        --------
        >>> dem = DEM(np.zeros((3, 4)), x_origin=100.0, y_origin=200.0, cell_size=5.0)
        >>> dem.xy_of([0, 2], [0, 3])
        (array([100., 115.]), array([200., 190.]))
        """
        return self.georef.xy_of(row, col)

    def rowcol_of(self, X: npt.ArrayLike, Y: npt.ArrayLike) -> tuple:
        """Fractional grid position of ground coordinates (inverse of :meth:`xy_of`).

        Parameters
        ----------
        X, Y : array_like
            Ground coordinates (m), broadcast together.

        Returns
        -------
        row, col : ndarray (float for scalar input)
            Fractional row and column; whole numbers at cell centres, row
            -0.5 at the northern edge and col -0.5 at the western edge.

        Examples
        --------
        >>> grid = DEM(np.zeros((3, 4)), x_origin=100.0, y_origin=200.0, cell_size=5.0)
        >>> grid.rowcol_of([112.5, 100.0], [195.0, 197.5])
        (array([1. , 0.5]), array([2.5, 0. ]))
        >>> grid.rowcol_of(97.5, 202.5)   # the north-west corner of the grid
        (-0.5, -0.5)
        """
        return self.georef.rowcol_of(X, Y)

    # ------------------------------------------------------------------ #
    # Lookups
    # ------------------------------------------------------------------ #

    def height(
        self, X: npt.ArrayLike, Y: npt.ArrayLike, method: str = "bilinear", outside: str = "raise"
    ) -> np.ndarray | np.ma.MaskedArray:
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
        method = check_method(method)
        outside = choice(outside, "outside", OUTSIDE_MODES)
        X, Y, masked = _coordinates(X, Y, outside)
        rows, cols = self.rowcol_of(X.ravel(), Y.ravel())
        if method == "nearest":
            values, out, missing = sample_nearest(self.heights, rows, cols)
        elif method == "bilinear":
            values, out, missing = sample_bilinear(self._height_grid, rows, cols)
        else:
            values, out, missing = sample_bicubic(self._padded_height_grid, rows, cols)
        return self._result([values], out, missing, masked, X, Y, outside, f"{method} height")[0]

    def grid_heights(self, X: npt.ArrayLike) -> GridHeights:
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

    def gradient(self, X: npt.ArrayLike, Y: npt.ArrayLike, outside: str = "raise") -> tuple:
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
        outside = choice(outside, "outside", OUTSIDE_MODES)
        X, Y, masked = _coordinates(X, Y, outside)
        rows, cols = self.rowcol_of(X.ravel(), Y.ravel())
        gx_grid, gy_grid = self._gradient_grids
        gx, out, missing_x = sample_bilinear(gx_grid, rows, cols)
        gy, _, missing_y = sample_bilinear(gy_grid, rows, cols)
        gx, gy = self._result([gx, gy], out, missing_x | missing_y, masked, X, Y, outside, "gradient")
        return gx, gy

    def slope(self, X: npt.ArrayLike, Y: npt.ArrayLike, outside: str = "raise") -> np.ndarray | np.ma.MaskedArray:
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
    def _height_grid(self) -> HoledGrid:
        return HoledGrid.of(self.heights)

    @cached_property
    def _padded_height_grid(self) -> HoledGrid:
        return HoledGrid.of(keys_pad(keys_pad(self.heights, axis=0), axis=1))

    @cached_property
    def _gradient_grids(self) -> tuple[HoledGrid, HoledGrid]:
        # dZ/dX along columns; dZ/dY = -dZ/d(row) / cell_size because rows run southwards.
        gx = _central_differences(self.heights, axis=1) / self.cell_size
        gy = -_central_differences(self.heights, axis=0) / self.cell_size
        return HoledGrid.of(gx), HoledGrid.of(gy)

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
# The bilinear surface on a grid, coordinate checks, gradients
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

    def __init__(self, dem: DEM, X: npt.ArrayLike) -> None:
        self.dem = dem
        nx = dem.shape[1]
        cols = (np.asarray(X, dtype=float) - dem.x_origin) / dem.cell_size
        self.out_c = (cols < -EDGE_TOLERANCE) | (cols > nx - 1 + EDGE_TOLERANCE)
        cc = np.clip(cols, 0, nx - 1)
        self.c0 = np.minimum(np.floor(cc), nx - 2).astype(np.intp)
        self.u = (cc - self.c0).astype(np.float32)

    def __call__(self, Y: npt.ArrayLike) -> np.ndarray:
        dem = self.dem
        ny = dem.shape[0]
        rows = (dem.y_origin - np.asarray(Y, dtype=float)) / dem.cell_size
        out_r = (rows < -EDGE_TOLERANCE) | (rows > ny - 1 + EDGE_TOLERANCE)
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


def _coordinates(X: npt.ArrayLike, Y: npt.ArrayLike, mode: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def _central_differences(heights: np.ndarray, axis: int) -> np.ndarray:
    """Derivative per grid step along `axis`: central where possible, else one-sided, else NaN."""
    step = np.diff(heights, axis=axis)
    pad_shape = list(heights.shape)
    pad_shape[axis] = 1
    nan = np.full(pad_shape, np.nan)
    before = np.concatenate([nan, step], axis=axis)  # f(i) - f(i-1)
    after = np.concatenate([step, nan], axis=axis)  # f(i+1) - f(i)
    return np.where(np.isnan(before), after, np.where(np.isnan(after), before, 0.5 * (before + after)))
