"""DEM files: ESRI ASCII grids and single-band GeoTIFFs.

:func:`read_dem` reads either, choosing the format by the file-name suffix;
:func:`write_esri_ascii` and :func:`write_geotiff_dem` write them (byte for byte
reproducibly).  The ESRI ASCII header gives the lower-left corner (``xllcorner``) or
centre (``xllcenter``) of the grid, the GeoTIFF its tags (:mod:`photolib.rasterfile`);
both become a :class:`~photolib.dem.DEM` with the upper-left cell centre as its origin.

Examples
--------
>>> import pathlib, tempfile
>>> import numpy as np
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

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ._checks import choice, epsg_code
from .atomic import atomic_outputs
from .dem import DEM
from .errors import DemError, DemFileNotFoundError, InputError, RasterFormatError
from .geotiff import gdal_scale_offset, georeference_from_tags, geotiff_tags, height_factor
from .grid import Georeference
from .plausibility import MAX_ABS_HEIGHT, implausible_height
from .raster import check_memory
from .rasterfile import quiet_decoding, read_tiff

__all__ = ["read_dem", "read_esri_ascii", "write_esri_ascii", "read_geotiff_dem", "write_geotiff_dem"]

PathLike = str | os.PathLike

_TAG_SAMPLES_PER_PIXEL = 277

#: Bytes per cell a DEM reader needs beyond the file's samples: the float64 heights and the DEM's copy.
_DEM_BYTES_PER_CELL = 16

#: What to do about a DEM too large for memory.
_DEM_HINT = "cut the DEM to the area of the photos (e.g. gdal_translate -projwin) or resample it coarser"

#: The no-data value of a file that does not give one.
DEFAULT_NODATA = -9999.0


def _existing_file(path: PathLike) -> Path:
    path = Path(path)
    if not path.exists():
        raise DemFileNotFoundError(f"DEM file not found: '{path}'")
    if not path.is_file():
        raise RasterFormatError(f"'{path}' is not a file")
    return path


def _check_plausible(path: Path, heights: np.ndarray, nodata: float) -> None:
    """Refuse a height beyond :data:`photolib.plausibility.MAX_ABS_HEIGHT` (not the file's no-data value)."""
    far = implausible_height(heights, ignore=nodata)
    if far is not None:
        (row, col), value = far
        raise RasterFormatError(
            f"'{path}': a height of {value:.6g} m is no terrain height (row {row}, column {col}; |Z| <= "
            f"{MAX_ABS_HEIGHT:g} m): a damaged file, heights not in metres, or a no-data value the file does not "
            f"declare (declare it, e.g. gdal_edit.py -a_nodata {value:.9g})"
        )


def _make_dem(
    path: Path,
    heights: np.ndarray,
    x_origin: float,
    y_origin: float,
    cell_size: float,
    nodata: float,
    georef: Georeference | None = None,
) -> DEM:
    crs = None if georef is None else georef.crs
    _check_plausible(path, heights, nodata)
    try:
        with np.errstate(all="ignore"):
            return DEM(heights, x_origin, y_origin, cell_size, nodata, crs=crs)
    except (DemError, InputError) as error:
        raise RasterFormatError(f"'{path}': {error}") from error


def read_dem(path: PathLike) -> DEM:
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


# --------------------------------------------------------------------------- #
# ESRI ASCII grid
# --------------------------------------------------------------------------- #

_ASC_KEYS = ("ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter", "cellsize", "nodata_value")


def read_esri_ascii(path: PathLike) -> DEM:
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
        The ``.asc`` file.

    Returns
    -------
    DEM
        Its ``nodata`` is the header's NODATA_value; ``epsg`` is None (the format has no CRS).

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
    # the text, its lines and tokens take about ten times the file's size while parsed
    check_memory(path.stat().st_size * 10, f"DEM '{path}'", hint=_DEM_HINT)
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except UnicodeDecodeError as error:
        raise _fault(path, f"not an ESRI ASCII grid: non-ASCII byte at offset {error.start}") from None
    except OSError as error:
        raise _fault(path, f"cannot be read: {error.strerror or error}") from None
    header, data_start = _ascii_header(lines, path)
    nrows, ncols, x_origin, y_origin, cellsize, nodata = _ascii_grid(header, path)
    values = _ascii_heights(lines, data_start, nrows, ncols, path)
    return _make_dem(path, values.reshape(nrows, ncols), x_origin, y_origin, cellsize, nodata)


def _fault(path: Path, message: str, line: int | None = None) -> RasterFormatError:
    """The error for a malformed ESRI ASCII grid, naming the file and the line."""
    return RasterFormatError(f"'{path}'{'' if line is None else f', line {line}'}: {message}")


def _ascii_header(lines: list[str], path: Path) -> tuple[dict[str, tuple[str, int]], int]:
    """Header key (lower case) -> (value text, line number), and the index of the first data line."""
    header: dict[str, tuple[str, int]] = {}
    for number, line in enumerate(lines, start=1):
        tokens = line.split()
        if not tokens:
            continue
        try:
            float(tokens[0])
        except ValueError:
            pass  # not a number: a header line
        else:
            return header, number - 1
        key = tokens[0].lower()
        if len(tokens) != 2:
            raise _fault(path, f"a header line must be 'key value', got {line.strip()!r}", number)
        if key not in _ASC_KEYS:
            raise _fault(path, f"unknown header key {tokens[0]!r} (expected {', '.join(_ASC_KEYS)})", number)
        if key in header:
            raise _fault(path, f"header key {tokens[0]!r} appears twice", number)
        header[key] = (tokens[1], number)
    return header, len(lines)


def _header_number(header: dict[str, tuple[str, int]], key: str, path: Path) -> float:
    if key not in header:
        raise _fault(path, f"missing header key {key!r}")
    text, line = header[key]
    try:
        value = float(text)
    except ValueError:
        raise _fault(path, f"header key {key!r} has a non-numeric value {text!r}", line) from None
    if not math.isfinite(value):
        raise _fault(path, f"header key {key!r} must be finite, got {text!r}", line)
    return value


def _ascii_grid(header: dict[str, tuple[str, int]], path: Path) -> tuple:
    """(nrows, ncols, x_origin, y_origin, cellsize, nodata) of a header; the origin is the upper-left cell centre."""
    size = {}
    for key in ("ncols", "nrows"):
        value = _header_number(header, key, path)
        if value != int(value) or value < 1:
            raise _fault(path, f"{key} must be a positive integer, got {header[key][0]!r}", header[key][1])
        size[key] = int(value)
    ncols, nrows = size["ncols"], size["nrows"]
    cellsize = _header_number(header, "cellsize", path)
    if cellsize <= 0.0:
        raise _fault(path, f"cellsize must be > 0, got {header['cellsize'][0]!r}", header["cellsize"][1])
    nodata = _header_number(header, "nodata_value", path) if "nodata_value" in header else DEFAULT_NODATA
    corner = [k for k in ("xllcorner", "yllcorner") if k in header]
    centre = [k for k in ("xllcenter", "yllcenter") if k in header]
    if corner and centre:
        raise _fault(path, f"the header mixes {corner + centre}; give xll/yll either as corner or as center")
    if centre:
        x_origin = _header_number(header, "xllcenter", path)
        y_origin = _header_number(header, "yllcenter", path) + (nrows - 1) * cellsize
    else:
        x_origin = _header_number(header, "xllcorner", path) + 0.5 * cellsize
        y_origin = _header_number(header, "yllcorner", path) + (nrows - 0.5) * cellsize
    return nrows, ncols, x_origin, y_origin, cellsize, nodata


def _ascii_heights(lines: list[str], data_start: int, nrows: int, ncols: int, path: Path) -> np.ndarray:
    """The nrows x ncols finite heights after the header, in file order."""
    data_lines = lines[data_start:]
    tokens = " ".join(data_lines).split()
    expected = nrows * ncols
    if len(tokens) != expected:
        raise _fault(
            path,
            f"expected nrows x ncols = {nrows} x {ncols} = {expected} heights after the header, found {len(tokens)}",
        )
    try:
        values = np.array(tokens, dtype=np.float64)
    except ValueError:
        for offset, line in enumerate(data_lines):
            for token in line.split():
                try:
                    float(token)
                except ValueError:
                    raise _fault(path, f"non-numeric height {token!r}", data_start + offset + 1) from None
        values = np.array([float(token) for token in tokens])
    if not np.isfinite(values).all():
        bad = tokens[int(np.flatnonzero(~np.isfinite(values))[0])]
        raise _fault(path, f"non-finite height {bad!r}; mark missing cells with NODATA_value")
    return values


def write_esri_ascii(dem: DEM, path: PathLike, *, fmt: str = "%.3f", header: str = "corner") -> None:
    """Write a DEM as an ESRI ASCII grid.

    Parameters
    ----------
    dem : DEM
    path : str or os.PathLike
        Output file, replaced atomically (written beside it, then moved into place).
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
    header = choice(header, "header", ("corner", "center"))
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
    with atomic_outputs(path) as (tmp,):
        tmp.write_text("\n".join(lines) + "\n", encoding="ascii", newline="\n")


# --------------------------------------------------------------------------- #
# GeoTIFF
# --------------------------------------------------------------------------- #


def read_geotiff_dem(path: PathLike, *, max_bytes: int | None = None) -> DEM:
    """Read a single-band GeoTIFF DEM, as GDAL and other tools write them.

    The georeference comes from ModelPixelScaleTag + ModelTiepointTag (one
    tiepoint, at any raster position) or from an axis-aligned
    ModelTransformationTag. GTRasterTypeGeoKey selects the pixel
    registration: PixelIsArea (the default) puts raster position (i, j) at
    the upper-left *corner* of pixel (i, j); PixelIsPoint puts it at the pixel
    *centre*, half a cell further north-west
    (:func:`photolib.geotiff.georeference_from_tags`). The GDAL_NODATA
    tag, if present, gives the no-data value; NaN pixels are no data as well.
    The projected CRS (an EPSG code, or a user-defined transverse Mercator)
    becomes ``DEM.crs`` (and an EPSG code ``DEM.epsg``).  Heights: GDAL's scale and
    offset (GDAL_METADATA) are applied; a VerticalUnitsGeoKey in feet, US survey
    feet or another known unit is converted to metres; absent or 32767
    (user-defined: what GDAL writes for a compound CRS such as "EGM2008 height")
    means metres (:func:`photolib.geotiff.height_factor`).  Only the first image
    of a multi-image file is read; any compression, strips or tiles.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.tif``/``.tiff`` file.
    max_bytes : int, optional
        Memory budget (:func:`photolib.raster.check_memory`), checked from the header
        before anything is decoded: the file's samples plus 16 bytes per cell.

    Returns
    -------
    DEM
        float64 heights in metres, whatever the sample type and unit of the file.

    Raises
    ------
    DemFileNotFoundError
        If there is no file at `path`.
    RasterFormatError
        If the file is not a readable TIFF (truncated, damaged), has more than one band or a
        non-numeric sample type, lacks the georeference tags, is rotated or sheared
        (ModelTransformationTag with off-diagonal terms), has several
        tiepoints, non-square or south-up pixels, geographic (degree)
        coordinates or non-metre horizontal units, an unknown vertical unit, or an
        unreadable GDAL_NODATA value.
    MemoryBudgetError
        The DEM would not fit into memory.
    """
    path = _existing_file(path)
    tags, data = read_tiff(
        path,
        f"DEM '{path}'",
        max_bytes=max_bytes,
        hint=_DEM_HINT,
        error=RasterFormatError,
        extra_bytes_per_pixel=_DEM_BYTES_PER_CELL,
    )
    samples = tags.get(_TAG_SAMPLES_PER_PIXEL, 1)
    if samples != 1 or data.ndim != 2:
        raise RasterFormatError(f"'{path}': a DEM GeoTIFF must have one band, this one has {samples}")
    if data.dtype.kind not in "fiu":
        raise RasterFormatError(f"'{path}': unsupported sample type {data.dtype} (need integers or floats)")
    georef, nodata = georeference_from_tags(tags, data.shape, path, vertical_units=True)
    heights = _heights_in_metres(tags, data, nodata, path)
    nodata = nodata if nodata is not None and math.isfinite(nodata) else DEFAULT_NODATA
    g = georef
    return _make_dem(path, heights, g.x_origin, g.y_origin, g.cell_size, nodata, g)


def _heights_in_metres(tags: dict, data: np.ndarray, nodata: float | None, path: Path) -> np.ndarray:
    """float64 heights in metres: GDAL's scale and offset, then the vertical unit; no-data cells NaN."""
    scale, offset = gdal_scale_offset(tags, path)
    factor = height_factor(tags, path)
    with quiet_decoding():
        heights = data.astype(np.float64)
        if (scale, offset, factor) == (1.0, 0.0, 1.0):
            return heights
        if nodata is not None:
            heights[data == nodata] = np.nan
        heights = (heights * scale + offset) * factor
    return heights


def write_geotiff_dem(dem: DEM, path: PathLike, crs_epsg: int | None = None, *, dtype: str = "float64") -> None:
    """Write a DEM as a single-band GeoTIFF (PixelIsArea, uncompressed), atomically.

    Parameters
    ----------
    dem : DEM
    path : str or os.PathLike
        The GeoTIFF, written to a temporary file beside it and moved into place when complete.
    crs_epsg : int, optional
        EPSG code of the projected CRS, written as ProjectedCSTypeGeoKey.
        Default: ``dem.crs`` (an EPSG code, or a user-defined transverse Mercator written
        with its parameters; none for a local ground system).
    dtype : {"float64", "float32"}, optional
        Sample type. float64 (default) stores the heights exactly.

    Notes
    -----
    Tags written (by :func:`photolib.geotiff.geotiff_tags`): ModelPixelScaleTag (33550) =
    (cell_size, cell_size, 0); ModelTiepointTag (33922) tying raster (0, 0) to the
    upper-left corner of the grid; GeoKeyDirectoryTag (34735) with GTModelTypeGeoKey =
    projected, GTRasterTypeGeoKey = RasterPixelIsArea, ProjLinearUnitsGeoKey = metre and
    the CRS's keys; GDAL_NODATA (42113) as ASCII text. No-data cells
    hold the nodata value (as stored in `dtype`). The output is byte-for-byte
    reproducible (no time stamp).
    """
    import tifffile

    dtype = choice(dtype, "dtype", ("float32", "float64"))
    epsg = epsg_code(crs_epsg, "crs_epsg")
    with np.errstate(over="ignore", invalid="ignore"):
        nodata = float(np.dtype(dtype).type(dem.nodata))
        data = np.where(np.isnan(dem.heights), nodata, dem.heights).astype(dtype)
    if epsg is None:
        georef = Georeference(dem.x_origin, dem.y_origin, dem.cell_size, dem.shape, crs=dem.crs)
    else:
        georef = Georeference(dem.x_origin, dem.y_origin, dem.cell_size, dem.shape, epsg)
    with atomic_outputs(path) as (tmp,):
        tifffile.imwrite(
            tmp,
            data,
            photometric="minisblack",
            metadata=None,
            software="photolib",
            extratags=geotiff_tags(georef, nodata=nodata),
        )
