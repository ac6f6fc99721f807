"""Images and georeferenced rasters: reading, writing GeoTIFF and ESRI world files.

Images (photos) are NumPy arrays ``image[row, col]`` (grey) or ``image[row, col, band]``
(RGB), 8 or 16 bit unsigned or float; :func:`read_image` and :func:`write_image` use
tifffile for TIFF and scikit-image (imageio) for PNG/JPEG.

A raster on the ground (rectified photo, orthophoto, texture) has a
:class:`Georeference`: a north-up grid of square cells, the same convention as
:class:`photolib.dem.DEM` -- ``(x_origin, y_origin)`` is the ground position of the
*centre* of the upper-left cell, so cell ``[row, col]`` has its centre at::

    X = x_origin + col * cell_size,      Y = y_origin - row * cell_size

GeoTIFF (:func:`write_geotiff`, :func:`read_geotiff`) stores it as
ModelPixelScaleTag + ModelTiepointTag with GTRasterTypeGeoKey = PixelIsArea, i.e. the
tiepoint ties raster position (0, 0) -- the upper-left *corner* of the upper-left
pixel -- to (x_origin - cell/2, y_origin + cell/2).  The ESRI world file (``.tfw``)
instead gives the *centre* of the upper-left pixel: its lines 5 and 6 are x_origin and
y_origin themselves (:func:`world_file`).  Mixing up the two conventions shifts a map
by half a cell; both are tested against each other.

Large outputs are written block by block: :func:`write_geotiff` accepts an iterator of
row blocks and assembles tiles on the fly, so the memory needed is one row of tiles,
independent of the number of rows.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .dem import (
    _KEY_MODEL_TYPE,
    _KEY_PROJ_LINEAR_UNITS,
    _KEY_PROJECTED_CS,
    _KEY_RASTER_TYPE,
    _MODEL_TYPE_GEOGRAPHIC,
    _MODEL_TYPE_PROJECTED,
    _RASTER_PIXEL_IS_AREA,
    _RASTER_PIXEL_IS_POINT,
    _TAG_GDAL_NODATA,
    _TAG_GEO_KEY_DIRECTORY,
    _TAG_MODEL_PIXEL_SCALE,
    _TAG_MODEL_TIEPOINT,
    _TAG_MODEL_TRANSFORMATION,
    _UNIT_METRE,
    _check_epsg,
    _geo_keys,
)
from .errors import ImageFileError, InputError, MemoryBudgetError, RasterFormatError

__all__ = [
    "Georeference",
    "GeoRaster",
    "read_image",
    "write_image",
    "write_geotiff",
    "read_geotiff",
    "geotiff_tags",
    "georeference_from_tags",
    "world_file",
    "write_world_file",
    "read_world_file",
    "world_file_path",
    "epsg_from_crs",
    "available_memory",
    "check_memory",
]

#: Sample types accepted for images.
IMAGE_DTYPES = (np.uint8, np.uint16, np.float32, np.float64)


# --------------------------------------------------------------------------- #
# Georeference
# --------------------------------------------------------------------------- #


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
        EPSG code of the projected ground system, None for a local system.

    Examples
    --------
    >>> g = Georeference(100.5, 299.5, 1.0, (200, 300))
    >>> g.bounds                     # cell edges: xmin, ymin, xmax, ymax
    (100.0, 100.0, 400.0, 300.0)
    >>> g.xy_of(0, 0), g.rowcol_of(400.0, 100.0)
    ((100.5, 299.5), (199.5, 299.5))
    """

    x_origin: float
    y_origin: float
    cell_size: float
    shape: tuple
    epsg: int | None = None

    def __post_init__(self):
        for name in ("x_origin", "y_origin", "cell_size"):
            v = getattr(self, name)
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise InputError(f"georeference {name} must be a number (m), got {v!r}") from None
            if not math.isfinite(v):
                raise InputError(f"georeference {name} must be finite, got {v}")
            object.__setattr__(self, name, v)
        if not self.cell_size > 0:
            raise InputError(f"cell size must be > 0 m, got {self.cell_size}")
        try:
            rows, cols = (int(n) for n in self.shape)
        except (TypeError, ValueError):
            raise InputError(f"georeference shape must be (rows, cols), got {self.shape!r}") from None
        if rows < 1 or cols < 1:
            raise InputError(f"a raster needs at least one row and one column, got shape {self.shape!r}")
        object.__setattr__(self, "shape", (rows, cols))
        object.__setattr__(self, "epsg", _check_epsg(self.epsg, "epsg"))

    @classmethod
    def from_bounds(cls, xmin, ymin, xmax, ymax, cell_size, *, snap=True, epsg=None):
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

        Examples
        --------
        >>> Georeference.from_bounds(0.3, 0.2, 9.6, 5.0, 2.0)
        Georeference(x_origin=1.0, y_origin=5.0, cell_size=2.0, shape=(3, 5), epsg=None)
        """
        cell = float(cell_size)
        if not (math.isfinite(cell) and cell > 0):
            raise InputError(f"cell size must be a positive number of metres, got {cell_size!r}")
        vals = [float(v) for v in (xmin, ymin, xmax, ymax)]
        if not all(math.isfinite(v) for v in vals):
            raise InputError(f"bounds must be finite, got {vals}")
        xmin, ymin, xmax, ymax = vals
        if not (xmax > xmin and ymax > ymin):
            raise InputError(f"bounds must satisfy xmin < xmax and ymin < ymax, got {vals}")
        eps = 1e-9
        if snap:
            left, top = math.floor(xmin / cell + eps) * cell, math.ceil(ymax / cell - eps) * cell
        else:
            left, top = xmin, ymax
        cols = max(1, math.ceil((xmax - left) / cell - eps))
        rows = max(1, math.ceil((top - ymin) / cell - eps))
        return cls(left + cell / 2, top - cell / 2, cell, (rows, cols), epsg)

    @property
    def bounds(self):
        """Outer cell edges (xmin, ymin, xmax, ymax), m."""
        rows, cols = self.shape
        h = self.cell_size / 2
        return (
            self.x_origin - h,
            self.y_origin - (rows - 0.5) * self.cell_size,
            self.x_origin + (cols - 0.5) * self.cell_size,
            self.y_origin + h,
        )

    @property
    def size(self):
        """Number of cells."""
        return self.shape[0] * self.shape[1]

    def xy_of(self, row, col):
        """Ground coordinates (X, Y), m, of (fractional) grid positions; whole numbers are cell centres."""
        if np.isscalar(row) and np.isscalar(col):
            return (self.x_origin + float(col) * self.cell_size, self.y_origin - float(row) * self.cell_size)
        return (
            self.x_origin + np.asarray(col, dtype=float) * self.cell_size,
            self.y_origin - np.asarray(row, dtype=float) * self.cell_size,
        )

    def rowcol_of(self, X, Y):
        """Fractional grid position (row, col) of ground coordinates (inverse of :meth:`xy_of`)."""
        if np.isscalar(X) and np.isscalar(Y):
            return ((self.y_origin - float(Y)) / self.cell_size, (float(X) - self.x_origin) / self.cell_size)
        return (
            (self.y_origin - np.asarray(Y, dtype=float)) / self.cell_size,
            (np.asarray(X, dtype=float) - self.x_origin) / self.cell_size,
        )

    def cell_centres(self):
        """X of the column centres (shape (cols,)) and Y of the row centres (shape (rows,)), m."""
        rows, cols = self.shape
        return (self.x_origin + self.cell_size * np.arange(cols), self.y_origin - self.cell_size * np.arange(rows))

    def rows(self, start, stop):
        """The georeference of the row block ``start:stop``."""
        stop = min(stop, self.shape[0])
        return Georeference(
            self.x_origin,
            self.y_origin - start * self.cell_size,
            self.cell_size,
            (stop - start, self.shape[1]),
            self.epsg,
        )


@dataclass
class GeoRaster:
    """A raster read from a GeoTIFF.

    Attributes
    ----------
    data : ndarray, shape (rows, cols) or (rows, cols, bands)
    georef : Georeference
    nodata : float or None
        The GDAL_NODATA value, if the file has one.
    path : pathlib.Path
    """

    data: np.ndarray
    georef: Georeference
    nodata: float | None
    path: Path

    @property
    def valid(self):
        """Boolean (rows, cols): True where no band holds the nodata value (or NaN)."""
        d = self.data if self.data.ndim == 3 else self.data[..., None]
        bad = np.zeros(d.shape[:2], dtype=bool)
        if d.dtype.kind == "f":
            bad |= np.isnan(d).any(axis=2)
        if self.nodata is not None and not math.isnan(self.nodata):
            bad |= (d == self.nodata).all(axis=2)
        return ~bad


# --------------------------------------------------------------------------- #
# Memory
# --------------------------------------------------------------------------- #


def _size(n):
    return f"{n / 1e9:.2f} GB" if n >= 1e9 else f"{n / 1e6:.1f} MB" if n >= 1e5 else f"{int(n)} bytes"


def available_memory():
    """Memory the process may still use, bytes: MemAvailable of /proc/meminfo (Linux), else free pages.

    Returns 4 GiB where neither can be read.
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 4 << 30


def check_memory(nbytes, what, *, max_bytes=None, hint=""):
    """Raise :class:`~photolib.errors.MemoryBudgetError` if ``nbytes`` exceed the budget.

    Parameters
    ----------
    nbytes : int
        Estimated size of what is about to be allocated, bytes.
    what : str
        What it is, for the message.
    max_bytes : int, optional
        The budget; default half of :func:`available_memory`.
    hint : str
        How to need less (appended to the message).

    Examples
    --------
    >>> check_memory(3 << 30, "the orthophoto (40000 x 40000 x 2 bytes)", max_bytes=1 << 30,
    ...              hint="write it to a file (out=...)")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    photolib.errors.MemoryBudgetError: the orthophoto (40000 x 40000 x 2 bytes) needs about 3.22 GB but the memory budget is 1.07 GB; write it to a file (out=...)
    """
    budget = available_memory() // 2 if max_bytes is None else int(max_bytes)
    if nbytes > budget:
        msg = f"{what} needs about {_size(nbytes)} but the memory budget is {_size(budget)}"
        raise MemoryBudgetError(msg + (f"; {hint}" if hint else ""))


# --------------------------------------------------------------------------- #
# Plain images
# --------------------------------------------------------------------------- #


def _check_image_array(a, what):
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] != 3):
        raise ImageFileError(f"{what}: expected a grey (rows, cols) or RGB (rows, cols, 3) image, got shape {a.shape}")
    if a.dtype.type not in IMAGE_DTYPES:
        raise ImageFileError(f"{what}: unsupported sample type {a.dtype}; use 8 or 16 bit unsigned or float")
    return a


def read_image(path, *, max_bytes=None):
    """Read a grey or RGB image (TIFF with tifffile, other formats with scikit-image).

    Parameters
    ----------
    path : str or os.PathLike
        ``.tif``/``.tiff`` (first page), ``.png``, ``.jpg``, ...
    max_bytes : int, optional
        Memory budget for the pixel array (see :func:`check_memory`); checked from the
        file's header before decoding.

    Returns
    -------
    ndarray, shape (rows, cols) or (rows, cols, 3)
        uint8, uint16, float32 or float64 as stored.  RGBA files lose the alpha band.

    Raises
    ------
    ImageFileError
        Missing file, undecodable data, unsupported band count or sample type.
    MemoryBudgetError
        The decoded image would not fit.
    """
    path = Path(path)
    if not path.is_file():
        raise ImageFileError(f"image file not found: '{path}'" if not path.exists() else f"'{path}' is not a file")
    what = f"image '{path}'"
    if path.suffix.lower() in (".tif", ".tiff"):
        import tifffile

        try:
            with tifffile.TiffFile(path) as tif:
                page = tif.pages[0]
                nbytes = int(np.prod(page.shape)) * page.dtype.itemsize
                check_memory(nbytes, what, max_bytes=max_bytes, hint="use a smaller image or more memory")
                a = page.asarray()
        except MemoryBudgetError:
            raise
        except (tifffile.TiffFileError, ValueError, IndexError, KeyError, OSError, NotImplementedError) as e:
            raise ImageFileError(f"{what} is not a readable TIFF file: {e}") from None
    else:
        try:
            from PIL import Image

            with Image.open(path) as im:
                w, h = im.size
                bands = len(im.getbands())
            check_memory(w * h * bands * 2, what, max_bytes=max_bytes, hint="use a smaller image or more memory")
            import skimage.io

            a = np.asarray(skimage.io.imread(path))
        except MemoryBudgetError:
            raise
        except Exception as e:  # PIL/imageio raise many kinds of errors for bad files
            raise ImageFileError(f"{what} cannot be decoded: {e.__class__.__name__}: {e}") from None
    if a.ndim == 3 and a.shape[2] == 4:
        a = a[..., :3]
    return _check_image_array(a, what)


def write_image(path, image):
    """Write a grey or RGB image without georeference (TIFF via tifffile, else scikit-image).

    Parameters
    ----------
    path : str or os.PathLike
    image : ndarray, shape (rows, cols) or (rows, cols, 3)
        uint8 or uint16 (float for TIFF only).
    """
    path = Path(path)
    image = _check_image_array(np.asarray(image), "image to write")
    if path.suffix.lower() in (".tif", ".tiff"):
        import tifffile

        tifffile.imwrite(
            path,
            image,
            photometric="rgb" if image.ndim == 3 else "minisblack",
            compression="zlib",
            metadata=None,
            software="photolib",
        )
    else:
        import skimage.io

        skimage.io.imsave(path, image, check_contrast=False)


# --------------------------------------------------------------------------- #
# GeoTIFF tags
# --------------------------------------------------------------------------- #


def epsg_from_crs(crs):
    """EPSG code of a CRS string such as ``"EPSG:32639"`` (None for None).

    Raises
    ------
    InputError
        For anything but ``EPSG:<code>``.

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
    return _check_epsg(int(m.group(1)), "crs EPSG code")


def geotiff_tags(georef, nodata=None):
    """The GeoTIFF tags of a north-up raster, as tifffile ``extratags``.

    ModelPixelScaleTag (33550) = (cell, cell, 0); ModelTiepointTag (33922) ties raster
    (0, 0), the upper-left corner of the upper-left pixel, to (xmin, ymax);
    GeoKeyDirectoryTag (34735) with GTModelTypeGeoKey = projected, GTRasterTypeGeoKey =
    PixelIsArea, ProjLinearUnitsGeoKey = metre and, with an EPSG code,
    ProjectedCSTypeGeoKey; GDAL_NODATA (42113) as ASCII text when ``nodata`` is given.

    Parameters
    ----------
    georef : Georeference
    nodata : float, optional

    Returns
    -------
    list of tuple
        ``(code, dtype, count, value, writeonce)`` entries for :func:`tifffile.imwrite`.

    Examples
    --------
    >>> tags = geotiff_tags(Georeference(100.5, 299.5, 1.0, (200, 300), epsg=32639), nodata=0)
    >>> [t[0] for t in tags]
    [33550, 33922, 34735, 42113]
    >>> tags[1][3], tags[2][3]
    ((0.0, 0.0, 0.0, 100.0, 300.0, 0.0), (1, 1, 0, 4, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 32639, 3076, 0, 1, 9001))
    """
    keys = [(_KEY_MODEL_TYPE, _MODEL_TYPE_PROJECTED), (_KEY_RASTER_TYPE, _RASTER_PIXEL_IS_AREA)]
    if georef.epsg is not None:
        keys.append((_KEY_PROJECTED_CS, int(georef.epsg)))
    keys.append((_KEY_PROJ_LINEAR_UNITS, _UNIT_METRE))
    directory = [1, 1, 0, len(keys)]
    for key, value in sorted(keys):
        directory += [key, 0, 1, value]
    xmin, _, _, ymax = georef.bounds
    tags = [
        (_TAG_MODEL_PIXEL_SCALE, "d", 3, (georef.cell_size, georef.cell_size, 0.0), True),
        (_TAG_MODEL_TIEPOINT, "d", 6, (0.0, 0.0, 0.0, xmin, ymax, 0.0), True),
        (_TAG_GEO_KEY_DIRECTORY, "H", len(directory), tuple(directory), True),
    ]
    if nodata is not None:
        tags.append((_TAG_GDAL_NODATA, "s", 0, _nodata_text(nodata), True))
    return tags


def _nodata_text(nodata):
    v = float(nodata)
    if math.isnan(v):
        return "nan"
    return str(int(v)) if v == int(v) else repr(v)


def georeference_from_tags(tags, shape, path="raster"):
    """Georeference and nodata value of a GeoTIFF from its tags.

    Accepts ModelPixelScaleTag + one ModelTiepointTag (at any raster position) or an
    axis-aligned ModelTransformationTag; PixelIsArea (default) or PixelIsPoint.

    Parameters
    ----------
    tags : dict of int -> value
        Tag code -> value, as tifffile gives them.
    shape : tuple
        Shape of the raster (rows, cols, ...).
    path : str
        For messages.

    Returns
    -------
    georef : Georeference
    nodata : float or None

    Raises
    ------
    RasterFormatError
        Missing or malformed georeference, rotation/shear, several tiepoints, non-square
        or south-up pixels, geographic coordinates or non-metre units.
    """
    path = Path(path)
    keys = _geo_keys(tags[_TAG_GEO_KEY_DIRECTORY], path) if _TAG_GEO_KEY_DIRECTORY in tags else {}
    if keys.get(_KEY_MODEL_TYPE, _MODEL_TYPE_PROJECTED) != _MODEL_TYPE_PROJECTED:
        kind = "geographic (longitude/latitude)" if keys[_KEY_MODEL_TYPE] == _MODEL_TYPE_GEOGRAPHIC else "non-projected"
        raise RasterFormatError(f"'{path}': the raster is in {kind} coordinates; photolib needs projected metres")
    if keys.get(_KEY_PROJ_LINEAR_UNITS, _UNIT_METRE) != _UNIT_METRE:
        raise RasterFormatError(
            f"'{path}': ProjLinearUnitsGeoKey = {keys[_KEY_PROJ_LINEAR_UNITS]}, only metres (9001) are supported"
        )
    raster_type = keys.get(_KEY_RASTER_TYPE, _RASTER_PIXEL_IS_AREA)
    if raster_type not in (_RASTER_PIXEL_IS_AREA, _RASTER_PIXEL_IS_POINT):
        raise RasterFormatError(f"'{path}': unknown GTRasterTypeGeoKey {raster_type} (1 = area, 2 = point)")
    epsg = keys.get(_KEY_PROJECTED_CS)
    epsg = epsg if epsg is not None and 0 < epsg < 32767 else None

    scale, tiepoint = tags.get(_TAG_MODEL_PIXEL_SCALE), tags.get(_TAG_MODEL_TIEPOINT)
    transformation = tags.get(_TAG_MODEL_TRANSFORMATION)
    if transformation is not None:
        m = np.asarray(transformation, dtype=float)
        if m.size != 16:
            raise RasterFormatError(f"'{path}': ModelTransformationTag must hold 16 values, has {m.size}")
        m = m.reshape(4, 4)
        if m[0, 1] != 0.0 or m[1, 0] != 0.0:
            raise RasterFormatError(f"'{path}': the raster is rotated or sheared; only north-up rasters are supported")
        sx, sy, i, j, x_tie, y_tie = m[0, 0], -m[1, 1], 0.0, 0.0, m[0, 3], m[1, 3]
    else:
        if scale is None or tiepoint is None:
            raise RasterFormatError(
                f"'{path}' has no georeference (ModelPixelScaleTag + ModelTiepointTag or ModelTransformationTag)"
            )
        if len(scale) < 2 or len(tiepoint) != 6:
            raise RasterFormatError(
                f"'{path}': need one tiepoint and a pixel scale; got {len(tiepoint) // 6} "
                f"tiepoint(s), scale {tuple(scale)}"
            )
        sx, sy = float(scale[0]), float(scale[1])
        i, j, _, x_tie, y_tie, _ = (float(v) for v in tiepoint)
    if not (sx > 0 and sy > 0):
        raise RasterFormatError(f"'{path}': pixel size ({sx!r}, {sy!r}) must be positive (north-up, row 0 north)")
    if abs(sx - sy) > 1e-9 * sx:
        raise RasterFormatError(f"'{path}': non-square pixels {sx!r} x {sy!r} m are not supported")
    centre = 0.5 if raster_type == _RASTER_PIXEL_IS_AREA else 0.0
    georef = Georeference(x_tie + (centre - i) * sx, y_tie - (centre - j) * sy, sx, tuple(shape[:2]), epsg)
    nodata = None
    if _TAG_GDAL_NODATA in tags:
        text = str(tags[_TAG_GDAL_NODATA]).strip().strip("\x00")
        try:
            nodata = float(text)
        except ValueError:
            raise RasterFormatError(f"'{path}': GDAL_NODATA tag {text!r} is not a number") from None
    return georef, nodata


# --------------------------------------------------------------------------- #
# World files
# --------------------------------------------------------------------------- #


def world_file(georef):
    """The six numbers of an ESRI world file (A, D, B, E, C, F).

    A = cell size (X per column), D = B = 0 (no rotation), E = -cell size (Y per row),
    and (C, F) = the **centre** of the upper-left pixel.  A pixel (row, col) centre is
    X = A col + B row + C, Y = D col + E row + F.

    Examples
    --------
    >>> world_file(Georeference(100.5, 299.5, 1.0, (200, 300)))
    (1.0, 0.0, 0.0, -1.0, 100.5, 299.5)
    """
    return (georef.cell_size, 0.0, 0.0, -georef.cell_size, georef.x_origin, georef.y_origin)


def world_file_path(path):
    """The world file that belongs to a raster: ``.tfw`` for ``.tif``/``.tiff``, else suffix[1] + suffix[-1] + "w"."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".tif", ".tiff"):
        return path.with_suffix(".tfw")
    if len(suffix) >= 3:
        return path.with_suffix(suffix[:2] + suffix[-1] + "w")
    return path.with_suffix(suffix + "w")


def write_world_file(path, georef):
    """Write the world file of a raster (the raster's path; ``.tfw`` is derived); returns its path."""
    wf = world_file_path(path)
    wf.write_text("".join(f"{v!r}\n" for v in world_file(georef)), encoding="ascii", newline="\n")
    return wf


def read_world_file(path):
    """The six numbers (A, D, B, E, C, F) of a world file.

    Raises
    ------
    RasterFormatError
        Not six numbers.
    """
    path = Path(path)
    try:
        values = [float(t) for t in path.read_text(encoding="ascii").split()]
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise RasterFormatError(f"'{path}' is not a readable world file: {e}") from None
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise RasterFormatError(f"'{path}': a world file holds six finite numbers, found {len(values)}")
    return tuple(values)


# --------------------------------------------------------------------------- #
# GeoTIFF
# --------------------------------------------------------------------------- #


def _tile_stream(blocks, rows, cols, bands, dtype, tile, fill):
    """Turn row blocks (any heights, adding up to ``rows``) into the tiles of a tiled TIFF, row-major."""
    th, tw = tile
    ntx = -(-cols // tw)
    shape = (th, ntx * tw) + ((bands,) if bands > 1 else ())
    buf = np.full(shape, fill, dtype=dtype)
    filled = 0
    done = 0
    for block in blocks:
        block = np.asarray(block)
        if block.shape[1:] != ((cols, bands) if bands > 1 else (cols,)):
            raise InputError(
                f"row block of shape {block.shape} does not match the raster ({cols} columns, {bands} band(s))"
            )
        start = 0
        while start < block.shape[0]:
            n = min(th - filled, block.shape[0] - start)
            buf[filled : filled + n, :cols] = block[start : start + n]
            filled += n
            start += n
            if filled == th:
                for k in range(ntx):
                    yield buf[:, k * tw : (k + 1) * tw].copy()
                done += th
                filled = 0
                buf[...] = fill
    if done + filled != rows:
        raise InputError(f"the row blocks hold {done + filled} rows, the raster has {rows}")
    if filled:
        for k in range(ntx):
            yield buf[:, k * tw : (k + 1) * tw].copy()


def write_geotiff(
    path,
    data,
    georef,
    *,
    nodata=None,
    dtype=None,
    bands=None,
    tile=256,
    compression="zlib",
    level=6,
    world=True,
    threads=2,
):
    """Write a georeferenced, tiled, compressed GeoTIFF (and its ``.tfw`` world file).

    Parameters
    ----------
    path : str or os.PathLike
        Output file (overwritten).
    data : ndarray or iterable of ndarray
        The raster, shape (rows, cols) or (rows, cols, bands) with ``georef.shape ==
        (rows, cols)``; or an iterable of row blocks (any number of rows each, in order)
        -- then ``dtype`` and ``bands`` are required and at most one row of tiles is
        held in memory.
    georef : Georeference
    nodata : float, optional
        Written as GDAL_NODATA (the same value in every band); also fills the padding
        of the edge tiles.
    dtype, bands : optional
        Sample type and band count, for block input.
    tile : int
        Tile side, px (multiple of 16).
    compression : {"zlib", None}
        "zlib" is Deflate (TIFF compression 8), readable by GDAL and every TIFF reader.
    level : int
        zlib level 1 (fast) .. 9 (small).
    world : bool
        Also write the ESRI world file (``.tfw``, pixel-centre convention).
    threads : int
        Threads that compress tiles.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> g = Georeference(1000.25, 2000.75, 0.5, (3, 4), epsg=32639)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = write_geotiff(pathlib.Path(d) / "a.tif", np.arange(12, dtype=np.uint8).reshape(3, 4), g, nodata=0)
    ...     r = read_geotiff(p)
    ...     print(r.georef, r.nodata, int(r.data[2, 3]), read_world_file(p.with_suffix(".tfw")))
    Georeference(x_origin=1000.25, y_origin=2000.75, cell_size=0.5, shape=(3, 4), epsg=32639) 0.0 11 (0.5, 0.0, 0.0, -0.5, 1000.25, 2000.75)
    """
    import tifffile

    path = Path(path)
    rows, cols = georef.shape
    if isinstance(data, np.ndarray):
        if data.shape[:2] != (rows, cols):
            raise InputError(f"raster of shape {data.shape} does not match the georeference's {georef.shape}")
        if data.ndim == 3 and data.shape[2] == 1:
            data = data[..., 0]
        dtype, bands = data.dtype, (data.shape[2] if data.ndim == 3 else 1)
        blocks = (data[s : s + tile] for s in range(0, rows, tile))
    else:
        if dtype is None or bands is None:
            raise InputError("write_geotiff: give dtype and bands when data is an iterator of row blocks")
        dtype, bands, blocks = np.dtype(dtype), int(bands), data
    if dtype.type not in IMAGE_DTYPES and dtype.kind not in "iuf":
        raise InputError(f"unsupported sample type {dtype}")
    if tile % 16:
        raise InputError(f"tile size must be a multiple of 16 px, got {tile}")
    fill = 0 if nodata is None or (dtype.kind in "iu" and math.isnan(float(nodata))) else nodata
    photometric = "rgb" if bands == 3 and dtype.kind == "u" else "minisblack"
    shape = (rows, cols) + ((bands,) if bands > 1 else ())
    kwargs = dict(compression=compression, compressionargs={"level": int(level)}) if compression else {}
    tifffile.imwrite(
        path,
        _tile_stream(blocks, rows, cols, bands, dtype, (tile, tile), fill),
        shape=shape,
        dtype=dtype,
        tile=(tile, tile),
        photometric=photometric,
        planarconfig="contig",
        metadata=None,
        software="photolib",
        extratags=geotiff_tags(georef, nodata),
        maxworkers=max(1, int(threads)),
        **kwargs,
    )
    if world:
        write_world_file(path, georef)
    return path


def read_geotiff(path, *, max_bytes=None):
    """Read a georeferenced raster written by :func:`write_geotiff` (or GDAL, north-up).

    Parameters
    ----------
    path : str or os.PathLike
    max_bytes : int, optional
        Memory budget (see :func:`check_memory`).

    Returns
    -------
    GeoRaster

    Raises
    ------
    ImageFileError
        Missing or unreadable file.
    RasterFormatError
        Missing or unsupported georeference.
    """
    import tifffile

    path = Path(path)
    if not path.is_file():
        raise ImageFileError(f"raster file not found: '{path}'")
    try:
        with tifffile.TiffFile(path) as tif:
            page = tif.pages[0]
            tags = {t.code: t.value for t in page.tags}
            check_memory(int(np.prod(page.shape)) * page.dtype.itemsize, f"raster '{path}'", max_bytes=max_bytes)
            data = page.asarray()
    except MemoryBudgetError:
        raise
    except (tifffile.TiffFileError, ValueError, IndexError, OSError) as e:
        raise ImageFileError(f"'{path}' is not a readable TIFF file: {e}") from None
    georef, nodata = georeference_from_tags(tags, data.shape, path)
    return GeoRaster(data=data, georef=georef, nodata=nodata, path=path)
