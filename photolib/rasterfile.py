"""Raster files: images, GeoTIFFs with their georeference, and ESRI world files.

Images (photos) are read and written by :func:`read_image` and :func:`write_image`:
tifffile (with imagecodecs: JPEG, LZW, Deflate, PackBits, ...; strips or tiles; grey, RGB
or YCbCr; 8 or 16 bit; interleaved or planar) for TIFF, scikit-image (imageio) for PNG/JPEG.

A raster on the ground (rectified photo, orthophoto, texture) has a
:class:`~photolib.grid.Georeference`: ``(x_origin, y_origin)`` is the ground position of
the *centre* of the upper-left cell.  GeoTIFF (:func:`write_geotiff`,
:func:`read_geotiff`) stores it as ModelPixelScaleTag + ModelTiepointTag with
GTRasterTypeGeoKey = PixelIsArea, i.e. the tiepoint ties raster position (0, 0) -- the
upper-left *corner* of the upper-left pixel -- to (x_origin - cell/2, y_origin + cell/2)
(:func:`photolib.geotiff.geotiff_tags`, read back by
:func:`photolib.geotiff.georeference_from_tags`, which also carry the CRS).  The ESRI world
file (``.tfw``) instead gives the *centre* of the upper-left pixel: its lines 5 and 6 are
x_origin and y_origin themselves (:func:`world_file`).  Mixing up the two conventions
shifts a map by half a cell; both are tested against each other.

Large outputs are written block by block: :func:`write_geotiff` accepts an iterator of
row blocks and assembles tiles on the fly, so the memory needed is one row of tiles,
independent of the number of rows.  Every output is atomic (:mod:`photolib.atomic`): it is
written to a temporary file beside the target and moved into place, with its world file,
only when complete.  DEM files are :mod:`photolib.demfile`'s.

Reading (:func:`read_tiff`) checks the decoded size against the memory budget from the
header before decoding, and turns whatever tifffile and its codecs raise for a damaged file
into :class:`~photolib.errors.ImageFileError` (or the caller's error class) naming the file
and what is wrong; tifffile's log messages and NumPy's warnings are kept off stderr.
"""

from __future__ import annotations

import logging
import math
import os
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ._checks import choice, file_path, instance_of, number, positive_int, shorten
from .atomic import atomic_outputs
from .distortion import PixelGeometry
from .errors import ImageFileError, InputError, MemoryBudgetError, PhotolibError, RasterFormatError
from .geotiff import georeference_from_tags, geotiff_tags
from .grid import Georeference
from .raster import IMAGE_DTYPES, GeoRaster, check_image_array, check_memory
from .sensor import Sensor

__all__ = [
    "ImageHeader",
    "image_header",
    "read_image",
    "write_image",
    "read_tiff",
    "quiet_decoding",
    "write_geotiff",
    "read_geotiff",
    "world_file",
    "write_world_file",
    "read_world_file",
    "world_file_path",
]

PathLike = str | os.PathLike

_PLANAR_SEPARATE = 2
_MAX_TILE = 8192  # px, the largest tile side write_geotiff writes
_MAX_SAMPLES = 65535  # SamplesPerPixel is a SHORT
_PHOTOMETRIC_MINISWHITE, _PHOTOMETRIC_PALETTE = 0, 3
_PHOTOMETRIC_SUPPORTED = {0: "min-is-white", 1: "min-is-black", 2: "RGB", 3: "palette", 6: "YCbCr"}


# --------------------------------------------------------------------------- #
# Reading TIFF files
# --------------------------------------------------------------------------- #

_quiet_lock = threading.Lock()
_quiet_depth = 0
_quiet_propagate = True


class _Collect(logging.Handler):
    """Keeps tifffile's log messages (for the error message) instead of printing them."""

    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        if record.levelno >= logging.WARNING:
            self.messages.append(record.getMessage())


@contextmanager
def quiet_decoding() -> Iterator[list[str]]:
    """Keep tifffile's log records and NumPy's floating-point warnings off stderr while decoding.

    NumPy's error state is set for the calling thread only; tifffile reports through its logger
    (it does not use :mod:`warnings` for damaged files).

    Yields the list that collects tifffile's warning and error messages (for error messages).
    The ``tifffile`` logger stops propagating to the root logger for the time being (nested
    and concurrent uses share one switch).
    """
    global _quiet_depth, _quiet_propagate
    logger = logging.getLogger("tifffile")
    handler = _Collect()
    with _quiet_lock:
        if _quiet_depth == 0:
            _quiet_propagate = logger.propagate
            logger.propagate = False
        _quiet_depth += 1
        logger.addHandler(handler)
    try:
        with np.errstate(all="ignore"):  # thread-local, unlike warnings.catch_warnings
            yield handler.messages
    finally:
        with _quiet_lock:
            logger.removeHandler(handler)
            _quiet_depth -= 1
            if _quiet_depth == 0:
                logger.propagate = _quiet_propagate


def _describe(e: BaseException, log: list[str]) -> str:
    """``"Class: message"`` of a library's exception (``struct.error``, not ``error``), cut short, and tifffile's log."""
    name = e.__class__.__name__
    if name == "error":
        name = f"{e.__class__.__module__}.error"
    text = f"{name}: {_cut(str(e))}" if str(e) else name
    return text + (f" (tifffile: {_cut(log[0])})" if log else "")


def _cut(text: str, limit: int = 160) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _page_array(page: object) -> np.ndarray:
    """The decoded pixels of a TIFF page as (rows, cols) or (rows, cols, samples)."""
    data = page.asarray()
    if page.planarconfig == _PLANAR_SEPARATE and page.samplesperpixel > 1 and data.ndim == 3:
        data = np.moveaxis(data, 0, -1)
    return data


def read_tiff(
    path: Path,
    what: str,
    *,
    max_bytes: int | None = None,
    hint: str = "",
    error: type[Exception] = ImageFileError,
    extra_bytes_per_pixel: int = 0,
) -> tuple[dict, np.ndarray]:
    """Tags (code -> value) and pixels of the first image of a TIFF file, the memory budget checked first.

    Parameters
    ----------
    path : pathlib.Path
    what : str
        The file as the messages name it (``"image 'a.tif'"``).
    max_bytes : int, optional
        Memory budget (:func:`~photolib.raster.check_memory`), compared with the decoded size
        (rows x cols x samples x bytes per sample, from the header) before decoding.
    hint : str
        How to need less memory, for that message.
    error : type
        The error class for a file that cannot be read.
    extra_bytes_per_pixel : int
        Further bytes per pixel the caller will need (copies, conversions), counted in the budget.

    Returns
    -------
    tags : dict of int -> value
    data : ndarray, shape (rows, cols) or (rows, cols, samples)
        Planar (band-sequential) files are returned pixel-interleaved.

    Raises
    ------
    MemoryBudgetError
        The pixels would not fit.
    error
        ``"<what> is not a readable TIFF file: ..."`` for anything tifffile or its codecs cannot
        decode (a truncated file, a damaged header, corrupt compressed data, an unknown codec).
    """
    import tifffile

    with quiet_decoding() as log:
        stage = "damaged header or image directory"
        try:
            with tifffile.TiffFile(path) as tif:
                if not len(tif.pages):
                    raise error(f"{what} is not a readable TIFF file: it holds no image")
                page = tif.pages[0]
                tags = {tag.code: tag.value for tag in page.tags}
                _check_layout(page, what, error)
                n = math.prod(page.shape)
                check_memory(n * (page.dtype.itemsize + extra_bytes_per_pixel), what, max_bytes=max_bytes, hint=hint)
                stage = "its pixel data cannot be decoded"
                data = _page_array(page)
        except PhotolibError:
            raise
        except MemoryError:
            raise MemoryBudgetError(f"{what}: out of memory while decoding; {hint or 'use a smaller file'}") from None
        except Exception as e:  # tifffile and the codecs raise anything for damaged files
            raise error(f"{what} is not a readable TIFF file: {stage}: {_describe(e, log)}") from None
    return tags, data


def _check_layout(page: object, what: str, error: type[Exception]) -> None:
    """Refuse, before decoding, what cannot become a grid of numbers: no pixels, CMYK, Lab, bit-packed."""
    if not page.shape or 0 in page.shape:
        raise error(f"{what} is not a readable TIFF file: the image has no pixels (shape {page.shape})")
    if page.dtype is None:
        raise error(f"{what} is not a readable TIFF file: unsupported sample format or {page.bitspersample} bits")
    photometric = int(page.photometric)
    if photometric not in _PHOTOMETRIC_SUPPORTED:
        name = getattr(page.photometric, "name", str(photometric))
        raise error(f"{what}: photometric interpretation {name} ({photometric}) is not supported (grey or RGB only)")


def _as_grey_or_rgb(a: np.ndarray, tags: dict) -> np.ndarray:
    """Palette images as RGB (8 bit when the colour map fits), min-is-white inverted, alpha dropped."""
    photometric = int(tags.get(262, 1))
    if photometric == _PHOTOMETRIC_PALETTE and 320 in tags and a.ndim == 2 and a.dtype.kind == "u":
        colormap = np.asarray(tags[320], dtype=np.uint16).reshape(3, -1)
        colormap = (colormap if colormap.max() < 256 else colormap >> 8).astype(np.uint8)
        a = colormap[:, np.minimum(a, colormap.shape[1] - 1)].transpose(1, 2, 0)
    elif photometric == _PHOTOMETRIC_MINISWHITE and a.dtype.kind == "u" and a.ndim == 2:
        a = np.iinfo(a.dtype).max - a
    if a.ndim == 3 and a.shape[2] == 4:
        a = a[..., :3]
    return a


@dataclass(frozen=True)
class ImageHeader:
    """The size of an image file as its header gives it, before any pixel is decoded (:func:`image_header`).

    Attributes
    ----------
    path : pathlib.Path
    shape : tuple of int
        ``(rows, cols)`` for a grey image, ``(rows, cols, bands)`` otherwise, as :func:`read_image`
        will return it (palette images as RGB, RGBA without alpha). Anything with a ``shape``, so
        :meth:`photolib.sensor.Sensor.check_image` takes a header as it takes an array.
    dtype : numpy.dtype or None
        Sample type as stored (None where the header does not say it plainly: PNG, JPEG, ...).
    """

    path: Path
    shape: tuple[int, ...]
    dtype: np.dtype | None = None

    @property
    def width(self) -> int:
        """Columns, px."""
        return self.shape[1]

    @property
    def height(self) -> int:
        """Rows, px."""
        return self.shape[0]


def _existing_image(path: PathLike) -> Path:
    path = file_path(path, error=ImageFileError)
    if not path.is_file():
        raise ImageFileError(f"image file not found: '{path}'" if not path.exists() else f"'{path}' is not a file")
    return path


def image_header(path: PathLike) -> ImageHeader:
    """The size (and sample type) of an image file from its header, without decoding the pixels.

    Reads the first image directory of a TIFF (tifffile) or the header of a PNG, JPEG, ... (Pillow):
    milliseconds even for a 30000 x 30000 photo, so that a size that cannot be right (the sensor
    of another camera) is refused before seconds of decoding and gigabytes of memory.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    ImageHeader

    Raises
    ------
    ImageFileError
        Missing file, a header that cannot be read, a layout :func:`read_image` does not support.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     write_image(pathlib.Path(d) / "a.tif", np.zeros((3, 4, 3), np.uint8))
    ...     header = image_header(pathlib.Path(d) / "a.tif")
    >>> header.shape, header.width, header.height, header.dtype
    ((3, 4, 3), 4, 3, dtype('uint8'))
    >>> Sensor(4, 3, 0.01).check_image(header)      # what the CLI does before read_image
    """
    path = _existing_image(path)
    what = f"image '{path}'"
    if path.suffix.lower() not in (".tif", ".tiff"):
        return ImageHeader(path, _other_header(path, what))
    import tifffile

    with quiet_decoding() as log:
        try:
            with tifffile.TiffFile(path) as tif:
                if not len(tif.pages):
                    raise ImageFileError(f"{what} is not a readable TIFF file: it holds no image")
                page = tif.pages[0]
                _check_layout(page, what, ImageFileError)
                rows, cols, samples = int(page.imagelength), int(page.imagewidth), int(page.samplesperpixel)
                palette = int(page.photometric) == _PHOTOMETRIC_PALETTE
                dtype = page.dtype
        except PhotolibError:
            raise
        except Exception as e:  # tifffile raises anything for a damaged header
            raise ImageFileError(f"{what} is not a readable TIFF file: damaged header: {_describe(e, log)}") from None
    bands = 3 if palette or samples == 4 else samples
    return ImageHeader(path, (rows, cols) if bands == 1 else (rows, cols, bands), dtype)


def _other_header(path: Path, what: str) -> tuple[int, ...]:
    """(rows, cols) or (rows, cols, bands) of a PNG, JPEG, ... from Pillow's header."""
    with quiet_decoding():
        try:
            from PIL import Image

            with Image.open(path) as im:
                (w, h), bands = im.size, len(im.getbands())
                grey = im.mode in ("1", "L", "I", "F") or im.mode.startswith("I;")
        except Exception as e:  # PIL raises many kinds of errors for bad files
            raise ImageFileError(f"{what} cannot be decoded: {_describe(e, [])}") from None
    return (h, w) if grey else (h, w, 3 if bands in (1, 4) else bands)


def read_image(path: PathLike, *, max_bytes: int | None = None, sensor: Sensor | None = None) -> np.ndarray:
    """Read a grey or RGB image (TIFF with tifffile, other formats with scikit-image).

    Parameters
    ----------
    path : str or os.PathLike
        ``.tif``/``.tiff`` (first page; any compression tifffile + imagecodecs decode, strips or
        tiles, interleaved or planar; palette images become RGB), ``.png``, ``.jpg``, ...
    max_bytes : int, optional
        Memory budget for the pixel array (see :func:`~photolib.raster.check_memory`);
        checked from the file's header before decoding.
    sensor : Sensor, optional
        The sensor of the camera that took the image: its size is compared with the file's header
        (:func:`image_header`, :meth:`~photolib.sensor.Sensor.check_image`) before decoding.

    Returns
    -------
    ndarray, shape (rows, cols) or (rows, cols, 3)
        uint8, uint16, float32 or float64 as stored.  RGBA files lose the alpha band.

    Raises
    ------
    ImageFileError
        Missing file, undecodable data, unsupported band count or sample type.
    ImageSizeError
        With ``sensor``: the header gives another size than the sensor's (nothing is decoded).
    MemoryBudgetError
        The decoded image would not fit.
    """
    path = _existing_image(path)
    what = f"image '{path}'"
    if sensor is not None:
        instance_of(sensor, PixelGeometry, "sensor").check_image(image_header(path), what=what)
    hint = "use a smaller image or more memory"
    if path.suffix.lower() in (".tif", ".tiff"):
        tags, a = read_tiff(path, what, max_bytes=max_bytes, hint=hint)
        a = _as_grey_or_rgb(a, tags)
    else:
        a = _read_other(path, what, max_bytes, hint)
        if a.ndim == 3 and a.shape[2] == 4:
            a = a[..., :3]
    return check_image_array(a, what)


def _read_other(path: Path, what: str, max_bytes: int | None, hint: str) -> np.ndarray:
    """A PNG, JPEG, ... image with scikit-image, its size checked from the header first."""
    with quiet_decoding():
        try:
            from PIL import Image

            with Image.open(path) as im:
                w, h = im.size
                bands = len(im.getbands())
            check_memory(w * h * bands * 2, what, max_bytes=max_bytes, hint=hint)
            import skimage.io

            return np.asarray(skimage.io.imread(path))
        except PhotolibError:
            raise
        except Exception as e:  # PIL/imageio raise many kinds of errors for bad files
            raise ImageFileError(f"{what} cannot be decoded: {_describe(e, [])}") from None


def write_image(path: PathLike, image: npt.ArrayLike) -> None:
    """Write a grey or RGB image without georeference (TIFF via tifffile, else scikit-image), atomically.

    Parameters
    ----------
    path : str or os.PathLike
    image : ndarray, shape (rows, cols) or (rows, cols, 3)
        uint8 or uint16 (float for TIFF only).
    """
    path = file_path(path)
    image = check_image_array(np.asarray(image), "image to write")
    if 0 in image.shape[:2]:
        raise ImageFileError(f"image to write: it has no pixels (shape {image.shape})")
    with atomic_outputs(path) as (tmp,):
        if path.suffix.lower() in (".tif", ".tiff"):
            import tifffile

            tifffile.imwrite(
                tmp,
                image,
                photometric="rgb" if image.ndim == 3 else "minisblack",
                compression="zlib",
                metadata=None,
                software="photolib",
            )
        else:
            import skimage.io

            skimage.io.imsave(tmp, image, check_contrast=False)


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
    """The world file that belongs to a raster: ``.tfw`` for ``.tif``/``.tiff``, else suffix[1] + suffix[-1] + ``"w"``
    (``.wld`` for a name without suffix)."""
    path = file_path(path)
    suffix = path.suffix.lower()
    if suffix in (".tif", ".tiff"):
        return path.with_suffix(".tfw")
    if len(suffix) >= 3:
        return path.with_suffix(suffix[:2] + suffix[-1] + "w")
    if not suffix:  # no suffix to derive one from: the generic world-file suffix
        return path.with_name(path.name + ".wld")
    return path.with_suffix(suffix + "w")


def _write_world_text(path: Path, georef: Georeference) -> None:
    path.write_text("".join(f"{v!r}\n" for v in world_file(georef)), encoding="ascii", newline="\n")


def write_world_file(path: PathLike, georef: Georeference) -> Path:
    """Write the world file of a raster (the raster's path; ``.tfw`` is derived), atomically; returns its path."""
    wf = world_file_path(path)
    with atomic_outputs(wf) as (tmp,):
        _write_world_text(tmp, georef)
    return wf


def read_world_file(path: PathLike) -> tuple[float, ...]:
    """The six numbers (A, D, B, E, C, F) of a world file.

    Raises
    ------
    RasterFormatError
        Not six numbers.
    """
    path = file_path(path, error=RasterFormatError)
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
        Output file, replaced atomically: written to a temporary file beside it and moved into
        place, with the world file, only when complete (an earlier file stays untouched if the
        write fails or is interrupted).
    data : ndarray or iterable of ndarray
        The raster, shape (rows, cols) or (rows, cols, bands) with ``georef.shape ==
        (rows, cols)``; or an iterable of row blocks (any number of rows each, in order)
        -- then ``dtype`` and ``bands`` are required and at most one row of tiles is
        held in memory.
    georef : Georeference
        With its CRS (``georef.crs``: an EPSG code, or a transverse Mercator written as
        user-defined GeoKeys, :func:`photolib.geotiff.crs_geo_keys`).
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

    Raises
    ------
    InputError
        ``georef`` is not a :class:`~photolib.grid.Georeference`; the raster or its blocks do not
        match it; an unsupported sample type or tile size; the output's folder does not exist or
        is not writable (before anything is written).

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

    path = file_path(path)
    rows, cols = instance_of(georef, Georeference, "georef").shape
    blocks, dtype, bands, tile = _row_blocks(data, georef, dtype, bands, tile)
    nodata, level, threads = _geotiff_options(dtype, nodata, compression, level, threads)
    fill = 0 if nodata is None or (dtype.kind in "iu" and math.isnan(float(nodata))) else nodata
    photometric = "rgb" if bands == 3 and dtype.kind == "u" else "minisblack"
    shape = (rows, cols) + ((bands,) if bands > 1 else ())
    kwargs = dict(compression=compression, compressionargs={"level": level}) if compression else {}
    targets = (path, world_file_path(path)) if world else (path,)
    with atomic_outputs(*targets) as temps:
        tifffile.imwrite(
            temps[0],
            _tile_stream(blocks, rows, cols, bands, dtype, (tile, tile), fill),
            shape=shape,
            dtype=dtype,
            tile=(tile, tile),
            photometric=photometric,
            planarconfig="contig",
            metadata=None,
            software="photolib",
            extratags=geotiff_tags(georef, nodata),
            maxworkers=threads,
            **kwargs,
        )
        if world:
            _write_world_text(temps[1], georef)
    return path


def _geotiff_options(
    dtype: np.dtype, nodata: object, compression: object, level: object, threads: object
) -> tuple[float | None, int, int]:
    """:func:`write_geotiff`'s nodata (a value of ``dtype``; NaN for floats or ignored for integers), level, threads."""
    if compression is not None:
        choice(compression, "compression", ("zlib",))
    level = positive_int(level, "level")
    if level > 9:
        raise InputError(f"level must be a zlib level 1 (fast) .. 9 (small), got {level}")
    threads = positive_int(threads, "threads")
    if nodata is None:
        return None, level, threads
    v = number(nodata, "nodata", text=False)
    if dtype.kind in "iu" and not math.isnan(v):
        info = np.iinfo(dtype)
        if not (math.isfinite(v) and v == int(v) and info.min <= v <= info.max):
            raise InputError(
                f"nodata {shorten(nodata)} is not a value of the sample type {dtype} ({info.min}..{info.max})"
            )
    elif dtype.kind == "f" and math.isfinite(v) and abs(v) > np.finfo(dtype).max:
        raise InputError(f"nodata {shorten(nodata)} is beyond the range of the sample type {dtype}")
    return v, level, threads


def _row_blocks(
    data: np.ndarray | Iterable[np.ndarray], georef: Georeference, dtype: object, bands: object, tile: int
) -> tuple[Iterable[np.ndarray], np.dtype, int, int]:
    """The row blocks, sample type, band count and tile size of :func:`write_geotiff`'s input, checked."""
    rows, cols = georef.shape
    tile = positive_int(tile, "tile", unit="px")
    if tile % 16 or tile > _MAX_TILE:
        raise InputError(f"tile size must be a multiple of 16 px up to {_MAX_TILE} px, got {tile}")
    if isinstance(data, np.ndarray):
        if data.ndim not in (2, 3) or data.shape[:2] != (rows, cols):
            raise InputError(
                f"raster of shape {data.shape} does not match the georeference's {georef.shape}: "
                "give (rows, cols) or (rows, cols, bands)"
            )
        if data.ndim == 3 and data.shape[2] == 1:
            data = data[..., 0]
        dtype, bands = data.dtype, (data.shape[2] if data.ndim == 3 else 1)
        blocks = (data[s : s + tile] for s in range(0, rows, tile))
    else:
        if not isinstance(data, Iterable) or isinstance(data, (str, bytes)):
            raise InputError(
                f"write_geotiff: data must be an array or an iterable of row blocks, got {type(data).__name__}"
            )
        if dtype is None or bands is None:
            raise InputError("write_geotiff: give dtype and bands when data is an iterator of row blocks")
        try:
            dtype = np.dtype(dtype)
        except TypeError:
            raise InputError(f"write_geotiff: dtype {shorten(dtype)} is not a NumPy sample type") from None
        bands, blocks = positive_int(bands, "bands"), data
        if bands > _MAX_SAMPLES:
            raise InputError(f"a TIFF holds at most {_MAX_SAMPLES} bands, got {bands}")
    if dtype.type not in IMAGE_DTYPES and dtype.kind not in "iuf":
        raise InputError(f"unsupported sample type {dtype}")
    return blocks, dtype, bands, tile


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
    path = file_path(path, error=ImageFileError)
    if not path.is_file():
        raise ImageFileError(f"raster file not found: '{path}'")
    tags, data = read_tiff(path, f"raster '{path}'", max_bytes=max_bytes)
    georef, nodata = georeference_from_tags(tags, data.shape, path)
    return GeoRaster(data=data, georef=georef, nodata=nodata, path=path)
