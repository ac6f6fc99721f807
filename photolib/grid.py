"""The north-up grid of square cells that every raster on the ground uses.

A DEM (:class:`photolib.dem.DEM`), a rectified photo, an orthophoto and a ground texture
all sit on a :class:`Georeference`: ``shape = (rows, cols)`` cells of side ``cell_size``
(m), row 0 the northmost row, column 0 the westmost column, and ``(x_origin, y_origin)``
the ground position of the *centre* of the upper-left cell ``[0, 0]``, so that the centre
of cell ``[row, col]`` is::

    X = x_origin + col * cell_size,      Y = y_origin - row * cell_size

Files store the same grid in their own conventions (GeoTIFF ties the upper-left *corner*,
a world file the upper-left *centre*, an ESRI ASCII grid the lower-left corner or centre):
see :mod:`photolib.rasterfile` and :mod:`photolib.demfile`.  The grid's projected CRS
(:class:`photolib.crs.CRS`: an EPSG code or a user-defined transverse Mercator) goes with it
into GeoTIFF outputs (:mod:`photolib.geotiff`).

Examples
--------
>>> g = Georeference(100.5, 299.5, 1.0, (200, 300), epsg=32639)
>>> g.bounds, g.centre_bounds
((100.0, 100.0, 400.0, 300.0), (100.5, 100.5, 399.5, 299.5))
>>> epsg_from_crs("EPSG:32639") == g.epsg
True
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ._checks import epsg_code, number
from .crs import CRS, check_projected_epsg, parse_crs
from .errors import InputError

__all__ = ["Georeference", "Bounds", "grid_numbers", "check_bounds", "epsg_from_crs", "crs_and_epsg"]

#: A ground area (xmin, ymin, xmax, ymax), m.
Bounds = tuple[float, float, float, float]


def grid_numbers(x_origin: object, y_origin: object, cell_size: object, *, what: str) -> tuple[float, float, float]:
    """The three numbers of a grid as floats: finite origin (m) and a cell size > 0 (m).

    ``what`` names the grid in the messages ("DEM", "georeference").

    Examples
    --------
    >>> grid_numbers(0, "10", 2.5, what="DEM")
    (0.0, 10.0, 2.5)
    >>> grid_numbers(0, 0, 0, what="DEM")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: DEM cell_size must be > 0 m (a positive cell size), got 0.0
    """
    values = []
    for name, value in (("x_origin", x_origin), ("y_origin", y_origin), ("cell_size", cell_size)):
        v = number(value, f"{what} {name}")
        if not math.isfinite(v):
            raise InputError(f"{what} {name} must be finite, got {v}")
        values.append(v)
    if not values[2] > 0.0:
        raise InputError(f"{what} cell_size must be > 0 m (a positive cell size), got {values[2]}")
    return values[0], values[1], values[2]


@dataclass(frozen=True)
class Georeference:
    """A north-up grid of square cells on the ground.

    Parameters
    ----------
    x_origin, y_origin : float
        Ground coordinates (m) of the centre of the upper-left cell ``[0, 0]``.
    cell_size : float
        Cell side, m (> 0).
    shape : tuple of int
        (rows, cols).
    epsg : int or None
        EPSG code of the projected ground system, None for a local system (or a CRS without
        an EPSG code). A code that is not a projected CRS in metres is refused
        (:func:`photolib.crs.check_projected_epsg`): ``epsg=4326`` is latitude and longitude.
    crs : CRS or str, optional
        The projected CRS (:func:`photolib.crs.parse_crs` text: ``"EPSG:n"``, PROJ or WKT); given
        an ``epsg``, ``CRS.from_epsg(epsg)``.  ``epsg`` is the CRS's EPSG code.  Not in the repr.

    Examples
    --------
    >>> g = Georeference(100.5, 299.5, 1.0, (200, 300))
    >>> g.bounds                     # cell edges: xmin, ymin, xmax, ymax
    (100.0, 100.0, 400.0, 300.0)
    >>> g.xy_of(0, 0), g.rowcol_of(400.0, 100.0)
    ((100.5, 299.5), (199.5, 299.5))
    >>> Georeference(100.5, 299.5, 1.0, (200, 300), epsg=4326)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: crs EPSG:4326 (WGS 84) is a geographic CRS, latitude and longitude in degrees, ...
    """

    x_origin: float
    y_origin: float
    cell_size: float
    shape: tuple
    epsg: int | None = None
    crs: CRS | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        x, y, cell = grid_numbers(self.x_origin, self.y_origin, self.cell_size, what="georeference")
        for name, value in (("x_origin", x), ("y_origin", y), ("cell_size", cell)):
            object.__setattr__(self, name, value)
        try:
            rows, cols = (int(n) for n in self.shape)
        except (TypeError, ValueError):
            raise InputError(f"georeference shape must be (rows, cols), got {self.shape!r}") from None
        if rows < 1 or cols < 1:
            raise InputError(f"a raster needs at least one row and one column, got shape {self.shape!r}")
        object.__setattr__(self, "shape", (rows, cols))
        epsg, crs = crs_and_epsg(self.crs, self.epsg)
        object.__setattr__(self, "epsg", epsg)
        object.__setattr__(self, "crs", crs)

    @classmethod
    def from_bounds(
        cls,
        xmin: float,
        ymin: float,
        xmax: float,
        ymax: float,
        cell_size: float,
        *,
        snap: bool = True,
        epsg: int | None = None,
        crs: CRS | str | None = None,
    ) -> Georeference:
        """The grid of ``cell_size`` cells that covers a rectangle.

        Parameters
        ----------
        xmin, ymin, xmax, ymax : float
            Rectangle, m.
        cell_size : float
            Cell side, m.
        snap : bool
            Widen the rectangle to whole multiples of ``cell_size`` (so that grids of
            the same cell size line up); otherwise start at (xmin, ymax) and widen
            only the right and bottom edges.
        epsg : int, optional
        crs : CRS or str, optional
            As for the class.

        Examples
        --------
        >>> Georeference.from_bounds(0.3, 0.2, 9.6, 5.0, 2.0)
        Georeference(x_origin=1.0, y_origin=5.0, cell_size=2.0, shape=(3, 5), epsg=None)
        """
        cell = number(cell_size, "cell size", unit="m")
        if not (math.isfinite(cell) and cell > 0):
            raise InputError(f"cell size must be a positive number of metres, got {cell_size!r}")
        vals = [number(v, "bounds", unit="m") for v in (xmin, ymin, xmax, ymax)]
        if not all(math.isfinite(v) for v in vals):
            raise InputError(f"bounds must be finite, got {vals}")
        xmin, ymin, xmax, ymax = vals
        if not (xmax > xmin and ymax > ymin):
            raise InputError(f"bounds must satisfy xmin < xmax and ymin < ymax, got {vals}")
        eps = 1e-9
        if not all(math.isfinite(v / cell) for v in vals):
            raise InputError(f"cell size {cell:g} m is too small for bounds {vals}: the grid would have no end")
        if snap:
            left, top = math.floor(xmin / cell + eps) * cell, math.ceil(ymax / cell - eps) * cell
        else:
            left, top = xmin, ymax
        cols = max(1, math.ceil((xmax - left) / cell - eps))
        rows = max(1, math.ceil((top - ymin) / cell - eps))
        return cls(left + cell / 2, top - cell / 2, cell, (rows, cols), epsg, crs)

    @property
    def bounds(self) -> Bounds:
        """Outer cell edges (xmin, ymin, xmax, ymax), m: the area the grid covers."""
        rows, cols = self.shape
        h = self.cell_size / 2
        return (
            self.x_origin - h,
            self.y_origin - (rows - 0.5) * self.cell_size,
            self.x_origin + (cols - 0.5) * self.cell_size,
            self.y_origin + h,
        )

    @property
    def centre_bounds(self) -> Bounds:
        """Extent of the cell centres (xmin, ymin, xmax, ymax), m: the domain of interpolation between them."""
        rows, cols = self.shape
        return (
            self.x_origin,
            self.y_origin - (rows - 1) * self.cell_size,
            self.x_origin + (cols - 1) * self.cell_size,
            self.y_origin,
        )

    @property
    def size(self) -> int:
        """Number of cells."""
        return self.shape[0] * self.shape[1]

    def xy_of(self, row: npt.ArrayLike, col: npt.ArrayLike) -> tuple:
        """Ground coordinates (X, Y), m, of (fractional) grid positions; whole numbers are cell centres.

        Floats for scalar input, else arrays of the broadcast shape.
        """
        if np.isscalar(row) and np.isscalar(col):
            return (self.x_origin + float(col) * self.cell_size, self.y_origin - float(row) * self.cell_size)
        return (
            self.x_origin + np.asarray(col, dtype=float) * self.cell_size,
            self.y_origin - np.asarray(row, dtype=float) * self.cell_size,
        )

    def rowcol_of(self, X: npt.ArrayLike, Y: npt.ArrayLike) -> tuple:
        """Fractional grid position (row, col) of ground coordinates (inverse of :meth:`xy_of`).

        Whole numbers at cell centres, row -0.5 at the northern edge and col -0.5 at the western edge.
        """
        if np.isscalar(X) and np.isscalar(Y):
            return ((self.y_origin - float(Y)) / self.cell_size, (float(X) - self.x_origin) / self.cell_size)
        return (
            (self.y_origin - np.asarray(Y, dtype=float)) / self.cell_size,
            (np.asarray(X, dtype=float) - self.x_origin) / self.cell_size,
        )

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """X of the column centres (shape (cols,), increasing) and Y of the row centres (shape (rows,), decreasing), m.

        ``np.meshgrid(X, Y)`` gives the centre of every cell.
        """
        rows, cols = self.shape
        return (self.x_origin + self.cell_size * np.arange(cols), self.y_origin - self.cell_size * np.arange(rows))

    def rows(self, start: int, stop: int) -> Georeference:
        """The georeference of the row block ``start:stop``."""
        stop = min(stop, self.shape[0])
        return Georeference(
            self.x_origin,
            self.y_origin - start * self.cell_size,
            self.cell_size,
            (stop - start, self.shape[1]),
            self.epsg,
            self.crs,
        )


def crs_and_epsg(crs: object, epsg: object) -> tuple[int | None, CRS | None]:
    """The EPSG code and :class:`~photolib.crs.CRS` of a grid given either or both (they must agree).

    Examples
    --------
    >>> crs_and_epsg(None, 32639)[1].to_proj()
    '+proj=utm +zone=39 +datum=WGS84 +units=m'
    >>> crs_and_epsg("+proj=utm +zone=39 +datum=WGS84", None)[0]
    32639
    """
    code = epsg_code(epsg, "epsg")
    parsed = parse_crs(crs)
    if parsed is None:
        return code, (None if code is None else CRS.from_epsg(code))
    if code is not None and parsed.epsg != code:
        raise InputError(f"epsg {code} and crs {str(parsed)!r} disagree")
    return parsed.epsg, parsed


def epsg_from_crs(crs: str | None) -> int | None:
    """EPSG code of a CRS string such as ``"EPSG:32639"`` (None for None).

    For PROJ strings and WKT as well, use :func:`photolib.crs.parse_crs`.

    Raises
    ------
    InputError
        For anything but ``EPSG:<code>`` of a projected CRS in metres
        (:func:`photolib.crs.check_projected_epsg`: ``"EPSG:4326"`` is refused).

    Examples
    --------
    >>> epsg_from_crs("EPSG:32639"), epsg_from_crs(None)
    (32639, None)
    """
    if crs is None:
        return None
    m = re.fullmatch(r"\s*EPSG:(\d{1,5})\s*", str(crs), flags=re.IGNORECASE)
    if not m:
        raise InputError(f'crs {crs!r} cannot be written to a GeoTIFF: give it as "EPSG:<code>", e.g. "EPSG:32639"')
    return check_projected_epsg(int(m.group(1)))


def check_bounds(bounds: object) -> Bounds:
    """A ground area ``(xmin, ymin, xmax, ymax)`` as four floats, m (their order is checked by the grid).

    Examples
    --------
    >>> check_bounds([0, 1, 10, "11"])
    (0.0, 1.0, 10.0, 11.0)
    """
    try:
        values = tuple(float(v) for v in bounds)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        values = ()
    if len(values) != 4:
        raise InputError(f"bounds must be four numbers (xmin, ymin, xmax, ymax) in m, got {bounds!r}")
    return values  # type: ignore[return-value]
