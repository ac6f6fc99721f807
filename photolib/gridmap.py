"""The block engine of object-space rectification and orthophotos: a ground grid mapped into a photo.

Both :func:`photolib.rectify.rectify_object_space` and :func:`photolib.ortho.orthophoto`
are inverse mappings (lecture 5, section 5, steps 3-6): every cell centre (X, Y) of a
north-up grid gets a height Z (a plane's, or the DEM's), goes into the photo by the
collinearity equations (:func:`collinearity_grid`) and into pixels by the sensor, and the
grey value there is resampled (:func:`photolib.kernels.resample`).  :class:`GridMapper`
does this for a block of grid rows; :func:`map_grid` runs the blocks on a few threads
(:func:`photolib._blocks.block_imap`) into memory or streams them into GeoTIFF files, so
a grid of any size is processed in bounded memory.

Cell codes of the results (:data:`CODES`): 0 valid, 1 outside the photo (or behind the
camera), 2 hidden from the camera (orthophoto with occlusion masking), 3 no terrain
height (outside the DEM or a DEM hole), 4 the source pixels are no-data.  Cells with a
code > 0 hold the nodata value in every band; in valid cells of integer images a band
value that equals nodata is moved one step away (0 becomes 1), so that no valid cell
reads as nodata (GDAL applies GDAL_NODATA band by band; :func:`fill_nodata`).

Examples
--------
>>> from photolib.orientation import Camera, Photo
>>> p1 = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600)
>>> x, y = collinearity_grid(p1, np.array([1260.0]), np.array([1410.0]), 210.0)
>>> print(np.round([x[0, 0], y[0, 0]], 3))
[29.518 51.438]
>>> check_nodata(np.dtype(np.uint8), None), fill_nodata(np.array([0, 7], np.uint8), np.array([True, False]), 0)
(0, array([1, 0], dtype=uint8))
"""

from __future__ import annotations

import contextvars
import math
import os
import queue
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ._blocks import block_imap, block_starts
from ._checks import instance_of, number, shorten
from .atomic import transaction
from .collinearity import collinearity, collinearity_offsets, depth
from .dem import DEM
from .distortion import PixelGeometry
from .errors import InputError
from .grid import Georeference
from .kernels import as_bands, resample
from .orientation import Photo
from .plausibility import MAX_ABS_GROUND, check_coordinate_range
from .raster import check_memory
from .rasterfile import write_geotiff
from .sensor import Sensor

__all__ = [
    "CODES",
    "VALID",
    "OUTSIDE",
    "OCCLUDED",
    "NO_HEIGHT",
    "NO_SOURCE",
    "BLOCK_CELLS",
    "collinearity_grid",
    "check_inputs",
    "check_nodata",
    "fill_nodata",
    "code_counts",
    "PlaneHeights",
    "DemHeights",
    "CollinearityProjection",
    "HomographyProjection",
    "DltProjection",
    "Projection",
    "GridMapper",
    "map_grid",
    "check_grid_memory",
    "WORK_BYTES_PER_CELL",
]

#: Cell codes of a rectified image or orthophoto.
CODES = {0: "valid", 1: "outside photo", 2: "occluded", 3: "no DEM height", 4: "no source data"}
VALID, OUTSIDE, OCCLUDED, NO_HEIGHT, NO_SOURCE = 0, 1, 2, 3, 4

#: Grid cells processed per block (about 20 MB of temporaries each).
BLOCK_CELLS = 1 << 18

#: Bytes of temporaries per cell of a block being computed (coordinates, heights, pixel positions, codes).
WORK_BYTES_PER_CELL = 80

#: Rows of tiles a GeoTIFF output holds while it is written (:func:`photolib.rasterfile.write_geotiff`).
_TILE_ROWS = 256

#: What the occlusion test gets: X (cols,), Y (rows,), Z, pixel rows and cols, the candidate cells -> hidden.
_OcclusionTest = Callable[[np.ndarray, np.ndarray, object, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def collinearity_grid(photo: Photo, X: npt.ArrayLike, Y: npt.ArrayLike, Z: float | npt.ArrayLike) -> tuple:
    """The collinearity equations on a north-up grid block, in float32, by broadcasting.

    Evaluates the generated equations of :func:`photolib.collinearity.collinearity`
    (the same code, through :func:`photolib.collinearity.collinearity_offsets`) with the
    ground coordinates centred on the perspective centre first, dX = X - X0 etc. in
    float64, then cast to float32: the image coordinates carry an error of about 1e-7
    relative (below 0.001 px for a 23 cm frame), and the grid's structure (X per column,
    Y per row) makes the rotation cost one multiply per row or column instead of per cell.

    Parameters
    ----------
    photo : Photo
    X : ndarray, shape (cols,)
        Cell-centre X of the columns, m.
    Y : ndarray, shape (rows,)
        Cell-centre Y of the rows, m.
    Z : float or ndarray, shape (rows, cols)
        Heights, m (a float: a horizontal plane).

    Returns
    -------
    x, y : ndarray of float32, shape (rows, cols)
        Image coordinates, mm.  Cells behind the camera get values too (mirrored);
        test them with :func:`photolib.collinearity.depth`.
    """
    dX = (np.asarray(X, dtype=float) - photo.X0).astype(np.float32)[None, :]
    dY = (np.asarray(Y, dtype=float) - photo.Y0).astype(np.float32)[:, None]
    if np.ndim(Z) == 0:
        dZ = np.float32(float(Z) - photo.Z0)
    else:
        dZ = (np.asarray(Z, dtype=float) - photo.Z0).astype(np.float32)
    x, y = collinearity_offsets(photo, dX, dY, dZ)
    shape = (dY.shape[0], dX.shape[1])
    return np.broadcast_to(x, shape), np.broadcast_to(y, shape)


# --------------------------------------------------------------------------- #
# Inputs and outputs of the engine
# --------------------------------------------------------------------------- #


def check_inputs(photo: Photo, sensor: Sensor, image: npt.ArrayLike) -> None:
    """A photolib Photo and Sensor, and an image of a numeric sample type that matches the sensor."""
    instance_of(photo, Photo)
    instance_of(sensor, PixelGeometry)
    sensor.check_image(image)
    if np.asarray(image).dtype.kind not in "uif":
        raise InputError(f"unsupported image sample type {np.asarray(image).dtype}")


def check_nodata(dtype: np.dtype, nodata: float | None) -> float:
    """The nodata value of an output of sample type ``dtype``: default 0 for integers, -9999 for floats.

    Raises
    ------
    InputError
        Not a number, or a value that the integer type cannot hold (NaN and infinity included).
    """
    if nodata is None:
        return 0 if dtype.kind in "iu" else -9999.0
    v = number(nodata, "nodata", text=False)
    if dtype.kind in "iu":
        info = np.iinfo(dtype)
        if not (math.isfinite(v) and v == int(v) and info.min <= int(v) <= info.max):
            raise InputError(f"nodata {shorten(nodata)} is not a value of the image's sample type {dtype}")
        return int(v)
    return v


def fill_nodata(values: np.ndarray, ok: np.ndarray, nodata: float) -> np.ndarray:
    """Put nodata where not ok; in valid integer cells, a band value equal to nodata moves one step away.

    GDAL reads GDAL_NODATA per band, so every band of a valid cell must differ from it.
    """
    if values.dtype.kind in "iu":
        okb = ok if values.ndim == ok.ndim else ok[..., None]
        clash = (values == nodata) & okb
        if clash.any():
            values[clash] = nodata + (1 if nodata < np.iinfo(values.dtype).max else -1)
    values[~ok] = nodata
    return values


def code_counts(counts: np.ndarray) -> dict[str, int]:
    """Cells per code name, from the counts per code number."""
    return {CODES[k]: int(counts[k]) for k in sorted(CODES)}


# --------------------------------------------------------------------------- #
# Heights of the grid cells
# --------------------------------------------------------------------------- #


class PlaneHeights:
    """Heights of a horizontal plane for the engine: ``(X, Y, r0, r1) -> Z`` and the range ``z_range``."""

    def __init__(self, Z: float) -> None:
        self.Z = float(Z)
        self.z_range = (self.Z, self.Z)

    def __call__(self, X: np.ndarray, Y: np.ndarray, r0: int | None, r1: int | None) -> float:
        return self.Z


class DemHeights:
    """The DEM's heights on a grid (:class:`photolib.dem.GridHeights`, NaN: none), with the
    height range ``z_range`` and the mean ``mean`` of the DEM window under the grid."""

    def __init__(self, dem: DEM, georef: Georeference) -> None:
        self.dem, self.georef = dem, georef
        X, Y = georef.cell_centres()
        r, c = dem.rowcol_of(X[[0, -1]], Y[[0, -1]])
        ny, nx = dem.shape
        rr = np.clip(np.floor([min(r), max(r)]).astype(int) + [0, 2], 0, ny)
        cc = np.clip(np.floor([min(c), max(c)]).astype(int) + [0, 2], 0, nx)
        window = dem.heights[rr[0] : rr[1], cc[0] : cc[1]]
        finite = window[np.isfinite(window)] if window.size else np.array([])
        self.z_range = (float(finite.min()), float(finite.max())) if finite.size else (dem.min_height, dem.max_height)
        self.mean = float(finite.mean()) if finite.size else dem.mean_height
        self._grid = dem.grid_heights(X)

    def __call__(self, X: np.ndarray, Y: np.ndarray, r0: int | None, r1: int | None) -> np.ndarray:
        return self._grid(Y)


# --------------------------------------------------------------------------- #
# Projections: ground -> photo (mm) for the engine
# --------------------------------------------------------------------------- #


class CollinearityProjection:
    """The collinearity equations of a photo (known orientation) as the engine's projection.

    Methods: ``grid(X, Y, Z) -> (x, y)`` (mm, float32, (rows, cols)), ``behind(X, Y, Z)`` (bool),
    ``in_front(box)`` (all points (n, 3) in front) and ``point(g) -> (2,)`` (float64, one cell).
    ``fill_height`` (m) is used for cells without a terrain height.
    """

    def __init__(self, photo: Photo) -> None:
        self.photo = instance_of(photo, Photo)
        self.fill_height = photo.Z0 - 1.0

    def grid(self, X: np.ndarray, Y: np.ndarray, Z: float | np.ndarray) -> tuple:
        """Photo coordinates (x, y), mm, float32 (rows, cols), of the cells (X (cols,), Y (rows,), Z)."""
        return collinearity_grid(self.photo, X, Y, Z)

    def behind(self, X: np.ndarray, Y: np.ndarray, Z: float | np.ndarray) -> np.ndarray:
        """Boolean (rows, cols): cells behind the camera."""
        dX, dY = (X - self.photo.X0)[None, :], (Y - self.photo.Y0)[:, None]
        m = self.photo.M[2]
        return (m[0] * dX + m[1] * dY + m[2] * (np.asarray(Z, dtype=float) - self.photo.Z0)) >= 0

    def in_front(self, box: np.ndarray) -> bool:
        """True when every point of ``box`` (n, 3), m, lies in front of the camera."""
        return bool(np.all(depth(self.photo, box) < 0))

    def point(self, g: np.ndarray) -> np.ndarray:
        """Photo coordinates (2,), mm, of one ground point (3,), m, in float64."""
        return collinearity(self.photo, g, check=False)


class _PlaneProjection:
    """A projective map of homogeneous ground coordinates to the photo, 3 x k matrix ``P``:
    (x, y, 1) ~ P (X, Y, [Z,] 1); in front where the third component has the sign it has at ``front``."""

    def __init__(self, P: np.ndarray, front: np.ndarray) -> None:
        self.P = np.asarray(P, dtype=float)
        self.fill_height = float(front[-1]) if front.size == 3 else 0.0
        self.sign = float(np.sign(self._h(front[None, :])[..., 2]).item()) or 1.0

    def _h(self, g: np.ndarray) -> np.ndarray:
        g = g[..., : self.P.shape[1] - 1]
        return g @ self.P[:, :-1].T + self.P[:, -1]

    def _cells(self, X: np.ndarray, Y: np.ndarray, Z: float | np.ndarray) -> np.ndarray:
        shape = (Y.size, X.size)
        Zs = np.broadcast_to(np.asarray(Z, dtype=float), shape)
        return np.stack(np.broadcast_arrays(X[None, :].astype(float), Y[:, None].astype(float), Zs), axis=-1)

    def grid(self, X: np.ndarray, Y: np.ndarray, Z: float | np.ndarray) -> tuple:
        """Photo coordinates (x, y), mm, float32 (rows, cols), of the cells (X (cols,), Y (rows,), Z)."""
        h = self._h(self._cells(X, Y, Z))
        with np.errstate(divide="ignore", invalid="ignore"):
            return (h[..., 0] / h[..., 2]).astype(np.float32), (h[..., 1] / h[..., 2]).astype(np.float32)

    def behind(self, X: np.ndarray, Y: np.ndarray, Z: float | np.ndarray) -> np.ndarray:
        """Boolean (rows, cols): cells on the other side of the horizon (the denominator's sign flips)."""
        return self.sign * self._h(self._cells(X, Y, Z))[..., 2] <= 0

    def in_front(self, box: np.ndarray) -> bool:
        """True when every point of ``box`` (n, 3), m, is on the photo's side of the horizon."""
        return bool(np.all(self.sign * self._h(np.asarray(box, dtype=float))[..., 2] > 0))

    def point(self, g: np.ndarray) -> np.ndarray:
        """Photo coordinates (2,), mm, of one ground point (3,), m, in float64."""
        h = self._h(np.asarray(g, dtype=float))
        return h[:2] / h[2]


class HomographyProjection(_PlaneProjection):
    """A plane homography ground (X, Y m) -> photo (x, y mm) as the engine's projection (Z is ignored).

    Parameters
    ----------
    image_to_ground : ndarray, shape (3, 3)
        H with (X, Y, 1) ~ H (x, y, 1), as :func:`photolib.homography.projective_transformation` fits it.
    front : ndarray, shape (2,) or (3,)
        A ground point the photo sees (e.g. where the principal point maps to), m.
    """

    def __init__(self, image_to_ground: npt.ArrayLike, front: npt.ArrayLike) -> None:
        super().__init__(np.linalg.inv(np.asarray(image_to_ground, dtype=float)), np.asarray(front, dtype=float))


class DltProjection(_PlaneProjection):
    """The DLT x = (L1 X + L2 Y + L3 Z + L4) / (L9 X + L10 Y + L11 Z + 1), y likewise, as the engine's projection.

    Parameters
    ----------
    matrix : ndarray, shape (3, 4)
        [[L1..L4], [L5..L8], [L9, L10, L11, 1]] (:attr:`photolib.dlt.DltParameters.matrix`).
    front : ndarray, shape (3,)
        A ground point in front of the camera (e.g. the centroid of the GCPs), m.
    """

    def __init__(self, matrix: npt.ArrayLike, front: npt.ArrayLike) -> None:
        super().__init__(np.asarray(matrix, dtype=float), np.asarray(front, dtype=float))


Projection = CollinearityProjection | HomographyProjection | DltProjection


# --------------------------------------------------------------------------- #
# The engine
# --------------------------------------------------------------------------- #


class GridMapper:
    """Inverse mapping of a ground grid into a photo, block by block of rows (lecture steps 3-6).

    Parameters
    ----------
    photo, sensor : Photo, Sensor
    image : ndarray, shape (H, W) or (H, W, bands)
    georef : Georeference
        The grid.
    method : str
        Resampling method (:data:`photolib.kernels.RESAMPLING`).
    nodata : float
    invalid : ndarray of bool, shape (H, W), or None
        Source pixels without data.
    heights : PlaneHeights or DemHeights
        ``(X, Y, r0, r1) -> float or (nb, nc) array`` (NaN: no height), with ``z_range``.
    occlusion : callable, optional
        ``(X, Y, Z, rows, cols, candidates) -> hidden (nb, nc)``, for the cells still valid.
    projection : CollinearityProjection, HomographyProjection or DltProjection, optional
        Ground -> photo (mm); default the collinearity equations of ``photo`` (which may then be None
        when a projection fitted to GCPs is given).
    """

    def __init__(
        self,
        photo: Photo | None,
        sensor: Sensor,
        image: npt.ArrayLike,
        georef: Georeference,
        method: str,
        nodata: float,
        invalid: npt.ArrayLike | None,
        heights: PlaneHeights | DemHeights,
        occlusion: _OcclusionTest | None = None,
        projection: Projection | None = None,
    ) -> None:
        bounds = np.array([instance_of(georef, Georeference, "grid").bounds])
        hint = "check the cell size (gsd) and the bounds"
        check_coordinate_range(bounds, MAX_ABS_GROUND, "the grid's bounds (xmin, ymin, xmax, ymax)", "m", hint=hint)
        self.projection = CollinearityProjection(photo) if projection is None else projection
        self.photo, self.sensor, self.image, self.src = photo, sensor, np.asarray(image), as_bands(image)
        self.grey = np.ndim(image) == 2
        self.georef, self.method, self.nodata = georef, method, nodata
        self.invalid = None if invalid is None else np.asarray(invalid, dtype=bool)
        self.heights = heights
        self.occlusion = occlusion
        self.X, self.Y = georef.cell_centres()
        self.in_front = self._all_in_front()

    def _all_in_front(self) -> bool:
        """True when every cell of the grid lies in front of the camera (checked at the box corners)."""
        xmin, ymin, xmax, ymax = self.georef.bounds
        zs = self.heights.z_range
        box = np.array([[x, y, z] for x in (xmin, xmax) for y in (ymin, ymax) for z in zs], dtype=float)
        return self.projection.in_front(box)

    def block(self, r0: int, r1: int) -> tuple[np.ndarray, np.ndarray]:
        """Values (nb, nc, bands) and codes (nb, nc) of grid rows r0:r1."""
        X, Y = self.X, self.Y[r0:r1]
        Z = self.heights(X, Y, r0, r1)
        codes = np.zeros((Y.size, X.size), dtype=np.uint8)
        if np.ndim(Z):
            no_height = np.isnan(Z)
            if no_height.any():
                codes[no_height] = NO_HEIGHT
                Z = np.where(no_height, np.float32(self.projection.fill_height), Z)
        x, y = self.projection.grid(X, Y, Z)
        if not self.in_front:
            behind = self.projection.behind(X, Y, Z)
            x, y = np.where(behind, np.float32(0.0), x), np.where(behind, np.float32(0.0), y)
        rows, cols = self.sensor.photo_to_pixel(x, y)
        if not self.in_front:
            rows = np.where(behind, np.float32(-1e6), rows)
        values, ok = resample(self.src, rows, cols, self.method, invalid=self.invalid)
        inside = self.sensor.inside(rows, cols)
        codes[(codes == VALID) & ~inside] = OUTSIDE
        codes[(codes == VALID) & ~ok] = NO_SOURCE
        if self.occlusion is not None:
            cand = codes == VALID
            if cand.any():
                hidden = self.occlusion(X, Y, Z, rows, cols, cand)
                codes[cand & hidden] = OCCLUDED
        values = fill_nodata(values, codes == VALID, self.nodata)
        return values, codes

    def blocks(self, block_rows: int, threads: int) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
        """Yield (r0, values, codes) in order, computing up to ``threads`` blocks at once."""
        n = self.georef.shape[0]
        return block_imap(
            lambda s: (s, *self.block(s, min(s + block_rows, n))), block_starts(n, block_rows), threads=threads
        )

    def output(self, values: np.ndarray) -> np.ndarray:
        """A block's values as the output holds them: (nb, nc) for a grey image."""
        return values[..., 0] if self.grey else values


def map_grid(
    mapper: GridMapper,
    *,
    out: str | os.PathLike | None,
    mask_out: str | os.PathLike | None,
    block_rows: int | None,
    threads: int,
    max_bytes: int | None,
    what: str,
) -> tuple[np.ndarray | None, np.ndarray | None, dict[str, int], Path | None]:
    """Run a :class:`GridMapper` into memory or into GeoTIFF files.

    Parameters
    ----------
    mapper : GridMapper
    out, mask_out : str or Path, optional
        Write the values (and the cell codes, uint8) as GeoTIFFs, block by block, instead
        of returning arrays.
    block_rows : int, optional
        Grid rows per block (default about :data:`BLOCK_CELLS` cells).
    threads : int
        Blocks computed at once.
    max_bytes : int, optional
        Memory budget of an in-memory result (:func:`photolib.raster.check_memory`).
    what : str
        The result, for the memory message.

    Returns
    -------
    image, codes : ndarray or None
        None when written to a file.
    counts : dict of str -> int
        Cells per code name (:func:`code_counts`).
    path : pathlib.Path or None
        The GeoTIFF written.

    Raises
    ------
    MemoryBudgetError
        The result (in memory) or the blocks and tiles (into files) would not fit
        (:func:`check_grid_memory`, before anything is allocated).
    """
    cols = mapper.georef.shape[1]
    engine = dict(out=out, block_rows=block_rows, threads=threads, max_bytes=max_bytes, what=what)
    check_grid_memory(mapper.georef, mapper.image, **engine)
    block_rows = max(1, BLOCK_CELLS // cols) if block_rows is None else max(1, int(block_rows))
    blocks = mapper.blocks(block_rows, max(1, int(threads)))
    counts = np.zeros(len(CODES), dtype=np.int64)
    if out is None:
        image, codes = _into_memory(mapper, blocks, counts, max_bytes, what)
        return image, codes, code_counts(counts), None
    path = _into_files(mapper, blocks, counts, out, mask_out)
    return None, None, code_counts(counts), path


def check_grid_memory(
    georef: Georeference,
    image: npt.ArrayLike,
    *,
    out: str | os.PathLike | None,
    block_rows: int | None,
    threads: int,
    max_bytes: int | None,
    what: str,
) -> None:
    """Refuse, before anything is allocated, a grid whose mapping would not fit in the memory budget.

    The estimate: the cell centres (8 bytes per row and column), the temporaries of ``threads``
    blocks (:data:`WORK_BYTES_PER_CELL` per cell), and the result: every cell (its bands and its
    code) in memory, or one row of tiles (256 rows) of each GeoTIFF written with ``out``. Call it as
    soon as the grid is known: a grid of 1e-6 m cells over a photo has billions of columns, and
    even its cell centres would take gigabytes.

    Parameters
    ----------
    georef : Georeference
        The grid.
    image : ndarray, shape (H, W) or (H, W, bands)
        The source image (its sample type and bands are the output's).
    out : str or Path, optional
        The GeoTIFF the result is streamed into (None: in memory).
    block_rows, threads, max_bytes
        As for :func:`map_grid`.
    what : str
        The result, for the message.

    Raises
    ------
    MemoryBudgetError
        ``"<what> (cols x rows cells) needs about ... but the memory budget is ..."`` and how to
        need less.

    Examples
    --------
    >>> g = Georeference(0.0, 0.0, 1e-6, (100_000_000, 200_000_000))
    >>> check_grid_memory(g, np.zeros((2, 2), np.uint8), out=None, block_rows=None, threads=2,
    ...                   max_bytes=1 << 30, what="the rectified image")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    photolib.errors.MemoryBudgetError: the rectified image (200000000 x 100000000 cells) needs about 4e+16 bytes but the memory budget is 1.07 GB; ...
    """
    rows, cols = georef.shape
    a = np.asarray(image)
    per_cell = a.dtype.itemsize * (a.shape[2] if a.ndim == 3 else 1) + 1  # the bands and the cell's code
    nb = max(1, BLOCK_CELLS // cols) if block_rows is None else max(1, int(block_rows))
    working = 8 * (rows + cols) + min(nb, rows) * cols * WORK_BYTES_PER_CELL * max(1, int(threads))
    if out is None:
        need, hint = rows * cols * per_cell, "write it to a GeoTIFF instead (out=...), or "
    else:
        need, hint = min(_TILE_ROWS, rows) * cols * per_cell, ""
    check_memory(
        need + working,
        f"{what} ({_count(cols)} x {_count(rows)} cells)",
        max_bytes=max_bytes,
        hint=hint + "choose a larger cell size or smaller bounds",
    )


def _count(n: int) -> str:
    """A grid dimension for messages; beyond 1e12 only its order of magnitude (a Python int of any size)."""
    return str(n) if n < 10**12 else f"about 10^{len(str(n)) - 1}"


def _into_memory(
    mapper: GridMapper, blocks: Iterator, counts: np.ndarray, max_bytes: int | None, what: str
) -> tuple[np.ndarray, np.ndarray]:
    """Assemble the blocks into one image and one code array (the memory budget checked by :func:`map_grid`)."""
    rows, cols = mapper.georef.shape
    nbands, dtype = mapper.src.shape[2], mapper.src.dtype
    image = np.empty((rows, cols) if mapper.grey else (rows, cols, nbands), dtype=dtype)
    codes = np.empty((rows, cols), dtype=np.uint8)
    for r0, v, c in blocks:
        image[r0 : r0 + c.shape[0]] = mapper.output(v)
        codes[r0 : r0 + c.shape[0]] = c
        counts += np.bincount(c.ravel(), minlength=len(CODES))
    return image, codes


class _MaskWriter:
    """Writes the cell codes into a GeoTIFF on a thread of its own, fed block by block by the main write.

    The queue between the two is bounded; every wait has a timeout, so that neither side can hang
    when the other stops: if the main write fails or is interrupted (``KeyboardInterrupt``),
    :meth:`finish` cancels the mask write (its temporary file is removed) and joins the thread;
    if the mask write fails, the next :meth:`put` raises its error in the main thread.
    """

    _POLL = 0.1  # seconds between checks of the other side

    def __init__(self, path: str | os.PathLike, georef: Georeference) -> None:
        self.queue: queue.Queue = queue.Queue(maxsize=4)
        self.cancelled = threading.Event()
        self.done = threading.Event()
        self.error: BaseException | None = None
        run = contextvars.copy_context().run  # the thread takes part in the caller's transaction
        self.thread = threading.Thread(target=run, args=(self._run, path, georef), daemon=True, name="photolib-mask")
        self.thread.start()

    def _run(self, path: str | os.PathLike, georef: Georeference) -> None:
        try:
            write_geotiff(path, self._codes(), georef, dtype=np.uint8, bands=1)
        except BaseException as e:  # handed to the main thread
            self.error = e
        finally:
            self.done.set()

    def _codes(self) -> Iterator[np.ndarray]:
        while True:
            try:
                c = self.queue.get(timeout=self._POLL)
            except queue.Empty:
                c = False
            if self.cancelled.is_set():
                raise InputError("the mask write was cancelled because the main write stopped")
            if c is None:
                return
            if c is not False:
                yield c

    def put(self, codes: np.ndarray | None) -> None:
        """Hand a block of codes (None: the end) to the writer; raise its error if it failed."""
        while not self.done.is_set():
            try:
                self.queue.put(codes, timeout=self._POLL)
                return
            except queue.Full:
                continue
        if self.error is not None and codes is not None:
            raise self.error

    def finish(self, ok: bool) -> None:
        """End the mask write (cancel it unless ``ok``), wait for the thread, raise its error after a good run."""
        if not ok:
            self.cancelled.set()
        self.put(None)
        while self.thread.is_alive():
            self.thread.join(self._POLL)
        if ok and self.error is not None:
            raise self.error


def _into_files(
    mapper: GridMapper,
    blocks: Iterator,
    counts: np.ndarray,
    out: str | os.PathLike,
    mask_out: str | os.PathLike | None,
) -> Path:
    """Stream the values into ``out`` and, on a second thread, the codes into ``mask_out``.

    Both files (with their world files) are committed together in one
    :func:`photolib.atomic.transaction`: when either write fails, or the run is interrupted,
    neither leaves a file behind, the earlier files stay, and the other write stops promptly.
    """
    with transaction():
        mask = _MaskWriter(mask_out, mapper.georef) if mask_out is not None else None
        return _write_values(mapper, blocks, counts, out, mask)


def _write_values(
    mapper: GridMapper, blocks: Iterator, counts: np.ndarray, out: str | os.PathLike, mask: _MaskWriter | None
) -> Path:
    """The main write of :func:`_into_files`, feeding the mask writer; it is finished (or cancelled) at the end."""

    def values() -> Iterator[np.ndarray]:
        for _, v, c in blocks:
            counts[:] += np.bincount(c.ravel(), minlength=len(CODES))
            if mask is not None:
                mask.put(c)
            yield mapper.output(v)

    ok = False
    try:
        path = write_geotiff(
            out, values(), mapper.georef, nodata=mapper.nodata, dtype=mapper.src.dtype, bands=mapper.src.shape[2]
        )
        ok = True
    finally:
        if mask is not None:
            mask.finish(ok)
    return path
