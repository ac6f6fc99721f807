"""Raster files: images, GeoTIFFs with their georeference, and ESRI world files.

Images (photos) are read and written by :func:`read_image` and :func:`write_image`:
tifffile for TIFF, scikit-image (imageio) for PNG/JPEG.

A raster on the ground (rectified photo, orthophoto, texture) has a
:class:`~photolib.grid.Georeference`: ``(x_origin, y_origin)`` is the ground position of
the *centre* of the upper-left cell.  GeoTIFF (:func:`write_geotiff`,
:func:`read_geotiff`) stores it as ModelPixelScaleTag + ModelTiepointTag with
GTRasterTypeGeoKey = PixelIsArea, i.e. the tiepoint ties raster position (0, 0) -- the
upper-left *corner* of the upper-left pixel -- to (x_origin - cell/2, y_origin + cell/2)
(:func:`geotiff_tags`, read back by :func:`georeference_from_tags`).  The ESRI world file
(``.tfw``) instead gives the *centre* of the upper-left pixel: its lines 5 and 6 are
x_origin and y_origin themselves (:func:`world_file`).  Mixing up the two conventions
shifts a map by half a cell; both are tested against each other.

Large outputs are written block by block: :func:`write_geotiff` accepts an iterator of
row blocks and assembles tiles on the fly, so the memory needed is one row of tiles,
independent of the number of rows.  DEM files are :mod:`photolib.demfile`'s.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .errors import ImageFileError, InputError, MemoryBudgetError, RasterFormatError
from .grid import Georeference
from .raster import IMAGE_DTYPES, GeoRaster, check_image_array, check_memory

__all__ = [
    "read_image",
    "write_image",
    "read_tiff",
    "geotiff_tags",
    "georeference_from_tags",
    "write_geotiff",
    "read_geotiff",
    "world_file",
    "write_world_file",
    "read_world_file",
    "world_file_path",
]

PathLike = str | os.PathLike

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
_USER_DEFINED = 32767  # a GeoKey value: user-defined (EPSG codes are 1..32766)


# --------------------------------------------------------------------------- #
# Plain images
# --------------------------------------------------------------------------- #


def read_tiff(
    path: Path, what: str, *, max_bytes: int | None = None, hint: str = "", error: type[Exception] = ImageFileError
) -> tuple[dict, np.ndarray]:
    """Tags (code -> value) and pixels of the first image of a TIFF file, the memory budget checked first.

    Raises
    ------
    MemoryBudgetError
        The pixels would not fit (see :func:`~photolib.raster.check_memory`).
    error
        ``"<what> is not a readable TIFF file: ..."`` for anything tifffile cannot decode.
    """
    import tifffile

    try:
        with tifffile.TiffFile(path) as tif:
            page = tif.pages[0]
            tags = {tag.code: tag.value for tag in page.tags}
            check_memory(int(np.prod(page.shape)) * page.dtype.itemsize, what, max_bytes=max_bytes, hint=hint)
            data = page.asarray()
    except MemoryBudgetError:
        raise
    except (tifffile.TiffFileError, ValueError, IndexError, KeyError, OSError, NotImplementedError) as e:
        raise error(f"{what} is not a readable TIFF file: {e}") from None
    return tags, data


def read_image(path: PathLike, *, max_bytes: int | None = None) -> np.ndarray:
    """Read a grey or RGB image (TIFF with tifffile, other formats with scikit-image).

    Parameters
    ----------
    path : str or os.PathLike
        ``.tif``/``.tiff`` (first page), ``.png``, ``.jpg``, ...
    max_bytes : int, optional
        Memory budget for the pixel array (see :func:`~photolib.raster.check_memory`);
        checked from the file's header before decoding.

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
    hint = "use a smaller image or more memory"
    if path.suffix.lower() in (".tif", ".tiff"):
        _, a = read_tiff(path, what, max_bytes=max_bytes, hint=hint)
    else:
        try:
            from PIL import Image

            with Image.open(path) as im:
                w, h = im.size
                bands = len(im.getbands())
            check_memory(w * h * bands * 2, what, max_bytes=max_bytes, hint=hint)
            import skimage.io

            a = np.asarray(skimage.io.imread(path))
        except MemoryBudgetError:
            raise
        except Exception as e:  # PIL/imageio raise many kinds of errors for bad files
            raise ImageFileError(f"{what} cannot be decoded: {e.__class__.__name__}: {e}") from None
    if a.ndim == 3 and a.shape[2] == 4:
        a = a[..., :3]
    return check_image_array(a, what)


def write_image(path: PathLike, image: npt.ArrayLike) -> None:
    """Write a grey or RGB image without georeference (TIFF via tifffile, else scikit-image).

    Parameters
    ----------
    path : str or os.PathLike
    image : ndarray, shape (rows, cols) or (rows, cols, 3)
        uint8 or uint16 (float for TIFF only).
    """
    path = Path(path)
    image = check_image_array(np.asarray(image), "image to write")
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


def geotiff_tags(georef: Georeference, nodata: float | None = None) -> list[tuple]:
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


def _nodata_text(nodata: float) -> str:
    v = float(nodata)
    if math.isnan(v):
        return "nan"
    return str(int(v)) if v == int(v) else repr(v)


def georeference_from_tags(
    tags: dict, shape: tuple, path: PathLike = "raster", *, vertical_units: bool = False
) -> tuple[Georeference, float | None]:
    """Georeference and nodata value of a GeoTIFF from its tags.

    Accepts ModelPixelScaleTag + one ModelTiepointTag (at any raster position) or an
    axis-aligned ModelTransformationTag.  GTRasterTypeGeoKey selects the pixel
    registration: PixelIsArea (the default) puts raster position (i, j) at the upper-left
    *corner* of pixel (i, j); PixelIsPoint puts it at the pixel *centre*.
    ProjectedCSTypeGeoKey becomes the EPSG code.

    Parameters
    ----------
    tags : dict of int -> value
        Tag code -> value, as tifffile gives them.
    shape : tuple
        Shape of the raster (rows, cols, ...).
    path : str
        For messages.
    vertical_units : bool
        Also require VerticalUnitsGeoKey, if present, to be metres (for heights).

    Returns
    -------
    georef : Georeference
    nodata : float or None
        The GDAL_NODATA value, if the file has one.

    Raises
    ------
    RasterFormatError
        Missing or malformed georeference, rotation/shear, several tiepoints, non-square
        or south-up pixels, geographic coordinates or non-metre units, a GDAL_NODATA
        tag that is not a number.
    """
    path = Path(path)
    keys = _geo_keys(tags[_TAG_GEO_KEY_DIRECTORY], path) if _TAG_GEO_KEY_DIRECTORY in tags else {}
    raster_type, epsg = _check_geo_keys(keys, path, vertical_units)
    sx, sy, i, j, x_tie, y_tie = _pixel_scale_and_tiepoint(tags, path)
    if not (sx > 0.0 and sy > 0.0):
        raise RasterFormatError(
            f"'{path}': pixel size ({sx!r}, {sy!r}) must be positive in X and Y (a north-up grid with row 0 north)"
        )
    if abs(sx - sy) > 1e-9 * sx:
        raise RasterFormatError(f"'{path}': non-square pixels {sx!r} x {sy!r} m are not supported")
    # Raster position of the centre of pixel (0, 0): (0.5, 0.5) for PixelIsArea, (0, 0) for PixelIsPoint.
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


def _geo_keys(values: Iterable, path: Path) -> dict[int, int]:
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


def _check_geo_keys(keys: dict[int, int], path: Path, vertical_units: bool) -> tuple[int, int | None]:
    """The raster type and EPSG code of the GeoKeys; projected coordinates in metres only."""
    if keys.get(_KEY_MODEL_TYPE, _MODEL_TYPE_PROJECTED) != _MODEL_TYPE_PROJECTED:
        geographic = keys[_KEY_MODEL_TYPE] == _MODEL_TYPE_GEOGRAPHIC
        kind = "geographic (longitude/latitude)" if geographic else "non-projected"
        raise RasterFormatError(
            f"'{path}': the grid is in {kind} coordinates (GTModelTypeGeoKey = {keys[_KEY_MODEL_TYPE]}); "
            f"photolib needs projected coordinates in metres: reproject it first"
        )
    units = [(_KEY_PROJ_LINEAR_UNITS, "ProjLinearUnitsGeoKey")]
    if vertical_units:
        units.append((_KEY_VERTICAL_UNITS, "VerticalUnitsGeoKey"))
    for key, name in units:
        if keys.get(key, _UNIT_METRE) != _UNIT_METRE:
            raise RasterFormatError(f"'{path}': {name} = {keys[key]}, but only metres (9001) are supported")
    raster_type = keys.get(_KEY_RASTER_TYPE, _RASTER_PIXEL_IS_AREA)
    if raster_type not in (_RASTER_PIXEL_IS_AREA, _RASTER_PIXEL_IS_POINT):
        raise RasterFormatError(f"'{path}': unknown GTRasterTypeGeoKey value {raster_type} (1 = area, 2 = point)")
    epsg = keys.get(_KEY_PROJECTED_CS)
    return raster_type, (epsg if epsg is not None and 0 < epsg < _USER_DEFINED else None)


def _pixel_scale_and_tiepoint(tags: dict, path: Path) -> tuple[float, ...]:
    """(sx, sy, i, j, X, Y): pixel size along X and (southwards) Y, and raster position (i, j) at (X, Y)."""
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
        return m[0, 0], -m[1, 1], 0.0, 0.0, m[0, 3], m[1, 3]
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
    i, j, _, x_tie, y_tie, _ = (float(v) for v in tiepoint)
    return float(scale[0]), float(scale[1]), i, j, x_tie, y_tie


# --------------------------------------------------------------------------- #
# World files
# --------------------------------------------------------------------------- #


def world_file(georef: Georeference) -> tuple[float, ...]:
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


def world_file_path(path: PathLike) -> Path:
    """The world file that belongs to a raster: ``.tfw`` for ``.tif``/``.tiff``, else suffix[1] + suffix[-1] + "w"."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".tif", ".tiff"):
        return path.with_suffix(".tfw")
    if len(suffix) >= 3:
        return path.with_suffix(suffix[:2] + suffix[-1] + "w")
    return path.with_suffix(suffix + "w")


def write_world_file(path: PathLike, georef: Georeference) -> Path:
    """Write the world file of a raster (the raster's path; ``.tfw`` is derived); returns its path."""
    wf = world_file_path(path)
    wf.write_text("".join(f"{v!r}\n" for v in world_file(georef)), encoding="ascii", newline="\n")
    return wf


def read_world_file(path: PathLike) -> tuple[float, ...]:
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


def _tile_stream(
    blocks: Iterable[np.ndarray], rows: int, cols: int, bands: int, dtype: np.dtype, tile: tuple, fill: float
) -> Iterator[np.ndarray]:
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
    path: PathLike,
    data: np.ndarray | Iterable[np.ndarray],
    georef: Georeference,
    *,
    nodata: float | None = None,
    dtype: npt.DTypeLike | None = None,
    bands: int | None = None,
    tile: int = 256,
    compression: str | None = "zlib",
    level: int = 6,
    world: bool = True,
    threads: int = 2,
) -> Path:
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


def read_geotiff(path: PathLike, *, max_bytes: int | None = None) -> GeoRaster:
    """Read a georeferenced raster written by :func:`write_geotiff` (or GDAL, north-up).

    Parameters
    ----------
    path : str or os.PathLike
    max_bytes : int, optional
        Memory budget (see :func:`~photolib.raster.check_memory`).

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
    path = Path(path)
    if not path.is_file():
        raise ImageFileError(f"raster file not found: '{path}'")
    tags, data = read_tiff(path, f"raster '{path}'", max_bytes=max_bytes)
    georef, nodata = georeference_from_tags(tags, data.shape, path)
    return GeoRaster(data=data, georef=georef, nodata=nodata, path=path)
