"""Orthophoto mosaic of a block of photos, and the difference of two orthophotos (lecture 5, section 6).

Every photo of the block is made into an orthophoto (:func:`photolib.ortho.orthophoto`, with
occlusion masking) on **one common grid**, and each ground cell takes its value from one photo.

Seamline rule: **the photo that sees the cell closest to nadir**, i.e. with the smallest angle
theta between its ray to the cell and the plumb line,

    tan(theta) = sqrt((X - X0)^2 + (Y - Y0)^2) / (Z0 - Z),

among the photos whose orthophoto is valid there (inside the photo, not hidden, code 0 of
:data:`photolib.gridmap.CODES`). A height error dZ of the DEM shifts an orthophoto cell by
dZ tan(theta) on the ground (relief displacement that the DEM did not remove), so this photo is
the one that the DEM's errors and the occlusions affect least. Ties go to the photo named first.
The seams run where two photos' angles are equal: for photos at one flying height, along the
perpendicular bisectors of their nadir points (a Voronoi diagram of the nadirs).

Memory stays bounded whatever the grid's size: each photo's orthophoto and its cell codes are
streamed into temporary tiled GeoTIFFs on the common grid (one photo at a time), then read back
one row of tiles at a time, the cell selection made there and the mosaic streamed into its
GeoTIFF (or collected in memory, within a budget).

:func:`ortho_difference` is the grey-value difference of two orthophotos on one grid in their
overlap: where the two agree the difference is noise; a DEM error shows as a shift (opposite for
photos on opposite sides), a moving car or a shadow as a blob.

Examples
--------
Two vertical photos 400 m apart over flat ground, 600 m footprints: the seam is the bisector X = 400 m.

>>> from photolib.io import parse_project
>>> from photolib.dem import DEM
>>> project = parse_project({"units": {"angles": "deg"},
...     "cameras": {"c": {"x0": 0, "y0": 0, "f": 100.0, "sensor": {"width_px": 100, "height_px": 100, "pixel_size": 0.6}}},
...     "photos": {p: {"camera": "c", "omega": 0, "phi": 0, "kappa": 0, "X0": X0, "Y0": 500, "Z0": 1000}
...                for p, X0 in (("a", 200), ("b", 600))}})
>>> dem = DEM.from_function(lambda X, Y: 0 * X, x_origin=0.0, y_origin=1000.0, cell_size=50.0, shape=(21, 21))
>>> images = {"a": np.full((100, 100), 50, np.uint8), "b": np.full((100, 100), 200, np.uint8)}
>>> m = mosaic(project, images, dem, gsd=20.0)
>>> m.georef.bounds, m.counts
((20.0, 200.0, 900.0, 800.0), {'a': 570, 'b': 750, 'none': 0})
>>> X, _ = m.georef.xy_of(0, np.arange(m.georef.shape[1]))
>>> bool(np.all(m.source[25, X < 400] == 0) and np.all(m.source[25, X > 400] == 1))
True
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt
import tifffile

from ._checks import instance_of, positive_number
from .crs import CRS
from .dem import DEM
from .errors import InputError
from .grid import Bounds, Georeference, check_bounds
from .gridmap import VALID, DemHeights, check_nodata
from .io import Project
from .orientation import Photo
from .ortho import orthophoto
from .raster import check_memory
from .rasterfile import read_image, write_geotiff
from .rectify import Rectification, nominal_gsd
from .visibility import footprint_on_dem

__all__ = [
    "NO_PHOTO",
    "Mosaic",
    "OrthoDifference",
    "mosaic_extent",
    "mosaic_grid",
    "off_nadir_tangent",
    "seam_choice",
    "image_kind",
    "mosaic",
    "tile_rows",
    "ortho_difference",
]

#: Value of :attr:`Mosaic.source` for a cell that no photo sees.
NO_PHOTO = 255


@dataclass
class Mosaic:
    """Result of :func:`mosaic`.

    Attributes
    ----------
    georef : Georeference
        The common grid.
    photo_ids : list of str
        The photos, in the order of the indices of ``source``.
    image : ndarray or None
        (rows, cols) or (rows, cols, bands), the images' sample type; None when written to a file.
    source : ndarray of uint8 or None, shape (rows, cols)
        Index into ``photo_ids`` of the photo each cell comes from, :data:`NO_PHOTO` where none sees it.
    counts : dict of str -> int
        Cells per photo id, and ``"none"``: cells that no photo sees.
    ortho_counts : dict of str -> dict
        Each photo's orthophoto cell codes on the common grid (:attr:`Rectification.counts`).
    nodata : float
    path, source_path : pathlib.Path or None
        The GeoTIFFs written.
    seconds : dict of str -> float
        ``"orthophotos"`` and ``"selection"``, s.
    """

    georef: Georeference
    photo_ids: list
    image: np.ndarray | None = field(repr=False)
    source: np.ndarray | None = field(repr=False)
    counts: dict
    ortho_counts: dict = field(repr=False)
    nodata: float = 0
    path: Path | None = None
    source_path: Path | None = None
    seconds: dict = field(default_factory=dict)


@dataclass
class OrthoDifference:
    """Result of :func:`ortho_difference`: b - a in the overlap of two orthophotos.

    Attributes
    ----------
    difference : ndarray of float32, shape (rows, cols)
        Grey value of b minus that of a (band mean for colour), NaN outside the overlap.
    overlap : ndarray of bool, shape (rows, cols)
        Cells valid in both.
    a, b : ndarray of float32, shape (rows, cols)
        The two grey images (NaN outside the overlap), e.g. for
        :func:`photolib.workbook.compare.tile_shifts`.
    georef : Georeference
    """

    difference: np.ndarray = field(repr=False)
    overlap: np.ndarray = field(repr=False)
    a: np.ndarray = field(repr=False)
    b: np.ndarray = field(repr=False)
    georef: Georeference

    @property
    def window(self) -> tuple[slice, slice]:
        """Row and column slices of the overlap's bounding box (empty slices without an overlap)."""
        rows, cols = np.flatnonzero(self.overlap.any(axis=1)), np.flatnonzero(self.overlap.any(axis=0))
        if rows.size == 0:
            return slice(0, 0), slice(0, 0)
        return slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1)

    @property
    def median(self) -> float:
        """Median of the difference in the overlap, grey values (NaN without an overlap)."""
        d = self.difference[self.overlap]
        return float(np.median(d)) if d.size else float("nan")

    @property
    def mad(self) -> float:
        """Median absolute deviation of the difference from its median (unscaled), grey values."""
        d = self.difference[self.overlap]
        return float(np.median(np.abs(d - np.median(d)))) if d.size else float("nan")


# ----------------------------------------------------------------------------- the grid and the rule


def mosaic_extent(
    project: Project,
    photo_ids: Sequence[str],
    dem: DEM,
    *,
    gsd: float | None = None,
    bounds: Bounds | None = None,
) -> tuple[Bounds, float]:
    """The area and the cell size of a mosaic's grid (:func:`mosaic_grid`), before the grid is made.

    For a caller that checks the grid's size first: ``(xmin, ymin, xmax, ymax)`` (``bounds`` as
    given, or the footprints' bounding box cut to the DEM) and the cell size, m.

    Raises
    ------
    InputError
        No photo's footprint reaches the DEM (and no ``bounds``), a bad ``gsd`` or ``bounds``.
    """
    instance_of(dem, DEM)
    photos = [(project.photo(p), project.sensor(p)) for p in photo_ids]
    if gsd is None:
        gsd = min(nominal_gsd(ph, s, min(dem.mean_height, ph.Z0 - 1.0)) for ph, s in photos)
    gsd = positive_number(gsd, "gsd", unit="m")
    if bounds is None:
        edges = []
        for ph, s in photos:
            points, status = footprint_on_dem(ph, s, dem)
            edges.append(points[status == "ok"])
        edge = np.concatenate(edges)
        if edge.size == 0:
            raise InputError("no photo's footprint reaches the DEM: give bounds, or check the orientation and the DEM")
        xmin, ymin, xmax, ymax = dem.valid_bounds
        bounds = (
            max(edge[:, 0].min(), xmin),
            max(edge[:, 1].min(), ymin),
            min(edge[:, 0].max(), xmax),
            min(edge[:, 1].max(), ymax),
        )
    return check_bounds(bounds), gsd


def mosaic_grid(
    project: Project,
    photo_ids: Sequence[str],
    dem: DEM,
    *,
    gsd: float | None = None,
    bounds: Bounds | None = None,
    epsg: int | None = None,
    crs: CRS | str | None = None,
) -> Georeference:
    """The common grid of a mosaic: the photos' footprints on the DEM, at the finest nominal GSD.

    Parameters
    ----------
    project : Project
        The oriented photos and their sensors.
    photo_ids : sequence of str
    dem : DEM
    gsd : float, optional
        Cell size, m (default: the smallest :func:`~photolib.rectify.nominal_gsd` of the photos at
        the DEM's mean height).
    bounds : (xmin, ymin, xmax, ymax), optional
        Ground area, m (default: the bounding box of the footprints' edge points that reach the
        terrain, cut to the DEM). :func:`mosaic_extent` gives both before the grid is made.
    epsg : int, optional
    crs : CRS or str, optional
        The ground CRS (``"EPSG:n"``, PROJ or WKT text, see :class:`~photolib.grid.Georeference`);
        default (neither given): the DEM's. A DEM in another CRS is refused.

    Returns
    -------
    Georeference

    Raises
    ------
    InputError
        See :func:`mosaic_extent`; a DEM whose CRS is not ``crs`` (or ``epsg``'s).
    """
    area, gsd = mosaic_extent(project, photo_ids, dem, gsd=gsd, bounds=bounds)
    if epsg is None and crs is None:
        epsg, crs = dem.epsg, dem.crs
    grid = Georeference.from_bounds(*area, gsd, epsg=epsg, crs=crs)
    if grid.crs is not None and dem.crs is not None and grid.crs != dem.crs:
        raise InputError(f"the DEM is in {dem.crs} but the mosaic's CRS is {grid.crs}: give the DEM in that CRS")
    return grid


def off_nadir_tangent(photo: Photo, X: npt.ArrayLike, Y: npt.ArrayLike, Z: npt.ArrayLike) -> np.ndarray:
    """tan of the angle between the ray from the perspective centre to (X, Y, Z) and the plumb line.

    Parameters
    ----------
    photo : Photo
    X, Y, Z : array_like
        Ground coordinates, m (broadcast together).

    Returns
    -------
    ndarray
        Dimensionless; ``inf`` at or above the camera's height.

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 0, 0, 1000)
    >>> off_nadir_tangent(ph, [0.0, 300.0, 300.0], [0.0, 400.0, 0.0], [0.0, 500.0, 1000.0]).tolist()
    [0.0, 1.0, inf]
    """
    X, Y, Z = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (X, Y, Z)))
    below = photo.Z0 - Z
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.hypot(X - photo.X0, Y - photo.Y0) / below
    return np.where(below > 0, t, np.inf)


def seam_choice(tangents: npt.ArrayLike, visible: npt.ArrayLike) -> np.ndarray:
    """The seamline rule: per cell, the photo with the smallest off-nadir tangent among those that see it.

    Parameters
    ----------
    tangents : array_like, shape (P, ...)
        :func:`off_nadir_tangent` of each of P photos per cell.
    visible : array_like of bool, shape (P, ...)
        Whether the photo's orthophoto is valid in the cell.

    Returns
    -------
    ndarray of uint8, shape (...)
        The photo index (ties: the lower index), :data:`NO_PHOTO` where no photo sees the cell.

    Examples
    --------
    >>> seam_choice([[0.1, 0.5, 0.2], [0.3, 0.2, 0.2]], [[True, True, False], [True, True, False]]).tolist()
    [0, 1, 255]
    """
    t = np.asarray(tangents, dtype=float)
    v = np.asarray(visible, dtype=bool)
    if t.shape != v.shape or t.ndim < 1 or not 0 < t.shape[0] < NO_PHOTO:
        raise InputError(f"tangents {t.shape} and visible {v.shape} must have one shape (P, ...), 0 < P < {NO_PHOTO}")
    t = np.where(v, t, np.inf)
    out = np.argmin(t, axis=0).astype(np.uint8)
    out[~v.any(axis=0)] = NO_PHOTO
    return out


# ----------------------------------------------------------------------------- the mosaic


def mosaic(
    project: Project,
    images: Mapping[str, object],
    dem: DEM,
    *,
    photo_ids: Sequence[str] | None = None,
    gsd: float | None = None,
    bounds: Bounds | None = None,
    grid: Georeference | None = None,
    resampling: str = "bilinear",
    tolerance: float = 1.0,
    nodata: float | None = None,
    epsg: int | None = None,
    crs: CRS | str | None = None,
    out: str | os.PathLike | None = None,
    source_out: str | os.PathLike | None = None,
    workdir: str | os.PathLike | None = None,
    max_bytes: int | None = None,
) -> Mosaic:
    """Orthophoto mosaic of several photos: each cell from the photo that sees it closest to nadir.

    Parameters
    ----------
    project : Project
        The oriented photos and their cameras' ``"sensor"``.
    images : mapping of photo id -> ndarray or path
        The photos (arrays of the sensor's shape, or image files, read one at a time); all of one
        sample type and band count.
    dem : DEM
    photo_ids : sequence of str, optional
        The photos, in this order (default: all of ``images``); at most 254.
    gsd, bounds, epsg, crs
        The common grid, see :func:`mosaic_grid`.
    grid : Georeference, optional
        The common grid itself instead.
    resampling, tolerance, nodata
        See :func:`photolib.ortho.orthophoto` (occlusion masking is always on).
    out : str or Path, optional
        Write the mosaic as a tiled GeoTIFF (and world file) instead of returning it.
    source_out : str or Path, optional
        Also write :attr:`Mosaic.source` as a uint8 GeoTIFF (nodata :data:`NO_PHOTO`).
    workdir : str or Path, optional
        Folder of the temporary orthophotos (default: the system's temporary folder); they
        take about (bytes per cell + 1) x cells per photo and are deleted afterwards.
    max_bytes : int, optional
        Memory budget of an in-memory result.

    Returns
    -------
    Mosaic

    Raises
    ------
    InputError
        Fewer than one photo, images of different sample types, a bad parameter.
    ProjectFileError
        Unknown or unoriented photo, camera without ``"sensor"``.
    ImageFileError, ImageSizeError
        An image cannot be read or does not fit its sensor.
    MemoryBudgetError
        An in-memory result would not fit; use ``out``.
    """
    ids = _photo_ids(images, photo_ids)
    grid = mosaic_grid(project, ids, dem, gsd=gsd, bounds=bounds, epsg=epsg, crs=crs) if grid is None else grid
    instance_of(grid, Georeference)
    first = _image(project, images, ids[0])
    nodata = check_nodata(first.dtype, nodata)
    bands = first.shape[2] if first.ndim == 3 else 1
    if out is None:
        rows, cols = grid.shape
        check_memory(
            rows * cols * (first.dtype.itemsize * bands + 1),
            f"the mosaic ({cols} x {rows} cells)",
            max_bytes=max_bytes,
            hint="write it to a GeoTIFF instead (out=...), or choose a larger cell size or smaller bounds",
        )
    del first
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="photolib-mosaic-", dir=workdir) as tmp:
        files, ortho_counts = _orthophotos(project, images, ids, dem, grid, Path(tmp), resampling, tolerance, nodata)
        t_ortho = time.perf_counter()
        run = _Run([project.photo(p) for p in ids], dem, grid, files, np.zeros(len(ids) + 1, dtype=np.int64))
        image, source, path, source_path = _outputs(run, nodata, bands, out, source_out)
        counts = run.counts
    seconds = {"orthophotos": t_ortho - start, "selection": time.perf_counter() - t_ortho}
    counts_d = {pid: int(n) for pid, n in zip(ids, counts[:-1], strict=True)} | {"none": int(counts[-1])}
    return Mosaic(grid, ids, image, source, counts_d, ortho_counts, nodata, path, source_path, seconds)


def _photo_ids(images: Mapping[str, object], photo_ids: Sequence[str] | None) -> list[str]:
    if not isinstance(images, Mapping):
        raise InputError("images must map photo ids to image arrays or file paths")
    ids = list(images) if photo_ids is None else [str(p) for p in photo_ids]
    if not 0 < len(ids) < NO_PHOTO:
        raise InputError(f"a mosaic needs 1 to {NO_PHOTO - 1} photos, got {len(ids)}")
    missing = [p for p in ids if p not in images]
    if missing:
        raise InputError(f"no image given for photo(s) {', '.join(map(repr, missing))}")
    return ids


def _image(project: Project, images: Mapping[str, object], pid: str) -> np.ndarray:
    """The image of photo ``pid`` (read if it is a path), checked against its sensor."""
    image = images[pid]
    if isinstance(image, (str, os.PathLike)):
        image = read_image(image, sensor=project.sensor(pid))  # the size from the header, before decoding
    image = np.asarray(image)
    project.sensor(pid).check_image(image, what=f"the image of photo {pid!r}")
    return image


def _orthophotos(
    project: Project,
    images: Mapping[str, object],
    ids: list[str],
    dem: DEM,
    grid: Georeference,
    tmp: Path,
    resampling: str,
    tolerance: float,
    nodata: float,
) -> tuple[list[tuple[Path, Path]], dict]:
    """Each photo's orthophoto and cell codes on ``grid``, as temporary GeoTIFFs: (paths, counts per photo)."""
    files, counts, kind = [], {}, None
    for k, pid in enumerate(ids):
        image = _image(project, images, pid)
        if kind is None:
            kind = (image.dtype, image.shape[2:])
        elif (image.dtype, image.shape[2:]) != kind:
            raise InputError(
                f"the image of photo {pid!r} is {image_kind(image.dtype, image.shape)}, that of photo {ids[0]!r} "
                f"{image_kind(*kind)}: all images of a mosaic must have one sample type and band count"
            )
        paths = (tmp / f"ortho_{k}.tif", tmp / f"codes_{k}.tif")
        o = orthophoto(
            project.photo(pid),
            project.sensor(pid),
            image,
            dem,
            grid=grid,
            resampling=resampling,
            tolerance=tolerance,
            nodata=nodata,
            out=paths[0],
            mask_out=paths[1],
        )
        files.append(paths)
        counts[pid] = o.counts
    return files, counts


def image_kind(dtype: npt.DTypeLike, shape: tuple[int, ...]) -> str:
    """An image's bands and sample type for people: ``"grey, uint8"``, ``"RGB (3 bands), uint16"``.

    ``shape`` is the image's, or only its band part (``()`` for grey, ``(3,)``).

    >>> image_kind(np.uint8, (400, 400)), image_kind("uint8", (3,)), image_kind(np.float32, (5, 5, 2))
    ('grey, uint8', 'RGB (3 bands), uint8', '2 bands, float32')
    """
    bands = shape[2] if len(shape) == 3 else shape[0] if len(shape) == 1 else 1
    name = {1: "grey", 3: "RGB (3 bands)", 4: "RGBA (4 bands)"}.get(bands, f"{bands} bands")
    return f"{name}, {np.dtype(dtype).name}"


def tile_rows(path: str | os.PathLike, shape: tuple[int, int]) -> Iterator[np.ndarray]:
    """The rows of tiles of a tiled TIFF (as :func:`~photolib.rasterfile.write_geotiff` writes), one at a time.

    Parameters
    ----------
    path : str or Path
    shape : (rows, cols)
        The raster's shape: the padding of the edge tiles is cut off.

    Yields
    ------
    ndarray, shape (tile rows, cols) or (tile rows, cols, bands)
        Only one row of tiles is held in memory; the last one may be shorter.
    """
    rows, cols = shape
    with tifffile.TiffFile(path) as tif:
        page = tif.pages[0]
        th, tw = page.tilelength, page.tilewidth
        ntx = -(-cols // tw)
        row, r0 = [], 0
        for data, _, _ in page.segments(sort=True):
            row.append(data[0])
            if len(row) == ntx:
                block = np.concatenate(row, axis=1)[: min(th, rows - r0), :cols]
                yield block[..., 0] if block.shape[-1] == 1 else block
                row, r0 = [], r0 + th


def _mosaic_blocks(
    photos: list[Photo], dem: DEM, grid: Georeference, files: list, counts: np.ndarray, *, values: bool = True
) -> Iterator[tuple[np.ndarray | None, np.ndarray]]:
    """(values, source) of each row of tiles of the common grid; adds the cells per source to ``counts``.

    Without ``values`` only the cell codes are read and the values are None.
    """
    heights = DemHeights(dem, grid)
    X, Y = grid.cell_centres()
    codes = [tile_rows(c, grid.shape) for _, c in files]
    grey = [tile_rows(v, grid.shape) for v, _ in files] if values else []
    r0 = 0
    while r0 < grid.shape[0]:
        valid = [next(c) == VALID for c in codes]
        r1 = r0 + valid[0].shape[0]
        Z = heights(X, Y[r0:r1], r0, r1)
        source = seam_choice([off_nadir_tangent(ph, X[None, :], Y[r0:r1, None], Z) for ph in photos], valid)
        counts += np.bincount(np.minimum(source.ravel(), len(photos)), minlength=len(photos) + 1)
        block = None
        if values:
            tiles = [next(v) for v in grey]
            block = tiles[0].copy()
            for k, v in enumerate(tiles[1:], start=1):
                block[source == k] = v[source == k]
        yield block, source
        r0 = r1


def _outputs(
    run: _Run, nodata: float, bands: int, out: str | os.PathLike | None, source_out: str | os.PathLike | None
) -> tuple[np.ndarray | None, np.ndarray | None, Path | None, Path | None]:
    """Collect the blocks in memory or stream them into ``out`` (and a second pass into ``source_out``)."""
    grid = run.grid
    if out is None:
        parts = list(run.blocks())
        image = np.concatenate([v for v, _ in parts])
        source = np.concatenate([s for _, s in parts])
        spath = None if source_out is None else write_geotiff(source_out, source, grid, nodata=NO_PHOTO)
        return image, source, None, spath
    with tifffile.TiffFile(run.files[0][0]) as tif:
        dtype = tif.pages[0].dtype
    path = write_geotiff(out, (v for v, _ in run.blocks()), grid, nodata=nodata, dtype=dtype, bands=bands)
    spath = None
    if source_out is not None:  # a second pass over the cell codes only
        sources = (s for _, s in run.blocks(values=False, count=False))
        spath = write_geotiff(source_out, sources, grid, nodata=NO_PHOTO, dtype=np.uint8, bands=1)
    return None, None, path, spath


@dataclass
class _Run:
    """The temporary orthophotos of a mosaic and the cells counted per source."""

    photos: list
    dem: DEM
    grid: Georeference
    files: list
    counts: np.ndarray

    def blocks(self, *, values: bool = True, count: bool = True) -> Iterator[tuple[np.ndarray | None, np.ndarray]]:
        counts = self.counts if count else np.zeros_like(self.counts)
        return _mosaic_blocks(self.photos, self.dem, self.grid, self.files, counts, values=values)


# ----------------------------------------------------------------------------- the difference of two orthophotos


def ortho_difference(a: Rectification, b: Rectification) -> OrthoDifference:
    """The grey-value difference b - a of two orthophotos on one grid, in their overlap.

    Parameters
    ----------
    a, b : Rectification
        Results of :func:`photolib.ortho.orthophoto` (or of a rectification) on the same grid
        (``grid=``), kept in memory; colour images are compared by their band mean.

    Returns
    -------
    OrthoDifference

    Raises
    ------
    InputError
        Not results in memory, or on different grids.

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> from photolib.sensor import Sensor
    >>> dem = DEM.from_function(lambda X, Y: 0 * X, x_origin=0.0, y_origin=1000.0, cell_size=50.0, shape=(21, 21))
    >>> g = Georeference(210.0, 790.0, 20.0, (20, 30))
    >>> img = np.tile(np.arange(100, dtype=np.uint8), (100, 1))
    >>> pa, pb = (Photo(Camera(0, 0, 100.0), 0, 0, 0, X0, 500, 1000) for X0 in (400, 600))
    >>> d = ortho_difference(*(orthophoto(p, Sensor(100, 100, 0.6), img, dem, grid=g) for p in (pa, pb)))
    >>> int(d.overlap.sum()), round(d.median, 3)         # the same ground 200 m = 33 px apart in the images
    (400, -33.0)
    """
    for name, r in (("a", a), ("b", b)):
        if not isinstance(r, Rectification) or r.image is None:
            raise InputError(f"ortho_difference: {name} must be an orthophoto kept in memory (no out=)")
    if a.georef != b.georef:
        raise InputError(f"the two orthophotos lie on different grids: {a.georef} and {b.georef}; use one grid=")
    overlap = a.valid & b.valid
    ga, gb = (np.where(overlap, _grey(r.image), np.float32(np.nan)) for r in (a, b))
    return OrthoDifference(gb - ga, overlap, ga, gb, a.georef)


def _grey(image: np.ndarray) -> np.ndarray:
    """float32 (rows, cols): the image, or the mean of its bands."""
    return (image.mean(axis=2) if image.ndim == 3 else image).astype(np.float32)
