"""Orthophotos with occlusion masking (lecture 5, section 6).

An orthophoto is object-space rectification (:mod:`photolib.rectify`) with the terrain
height of every cell taken from the DEM instead of one plane height: differential
rectification.  For each cell centre (X, Y) of a north-up grid with cell size = GSD:

1. Z = the DEM's bilinear surface at (X, Y).  The grid is axis-aligned with the DEM, so
   the surface is interpolated along X once per DEM row and then along Y per cell
   (:meth:`photolib.dem.DEM.grid_heights`; equal to :meth:`photolib.dem.DEM.height`, tested);
2. (x, y) = collinearity(X, Y, Z) (:func:`photolib.gridmap.collinearity_grid`), then
   pixel (row, col) by the sensor;
3. the grey value is resampled there (nearest, bilinear or Keys bicubic);
4. the cell is masked when the camera cannot see it (below).

The cells run through the block engine of :mod:`photolib.gridmap`, as for a plane.

The cell is masked (code 2) when the camera cannot see it: the angle-based test of
:mod:`photolib.horizon` (a running maximum of the off-nadir angle along the radials of the
photo's nadir point, on a polar grid of the DEM) decides almost every cell with a few
arithmetic passes, and :func:`photolib.visibility.hidden_exact` the few it leaves undecided,
so the mask is exact (on the DEM's bilinear surface, to ``tolerance``) cell for cell.

Large outputs: rows of cells are processed in blocks (a few hundred thousand cells) and
streamed into a tiled GeoTIFF (``out=``), so the memory needed does not grow with the
number of rows.  An in-memory result is refused with
:class:`~photolib.errors.MemoryBudgetError` before it is allocated when it would not fit.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ._checks import instance_of, number
from .collinearity import image_ray
from .crs import CRS
from .dem import DEM
from .errors import BehindCameraError, InputError, OutsideDemError
from .grid import Bounds, Georeference, check_bounds
from .gridmap import DemHeights, GridMapper, check_grid_memory, check_inputs, check_nodata, map_grid
from .horizon import Horizon, polar_horizon
from .kernels import check_method
from .orientation import Photo
from .rectify import Rectification, nominal_gsd
from .sensor import Sensor
from .visibility import Occlusion, footprint_on_dem

__all__ = ["orthophoto", "Orthophoto"]


@dataclass
class Orthophoto(Rectification):
    """Result of :func:`orthophoto`: a :class:`~photolib.rectify.Rectification` with the DEM's heights.

    Extra attributes
    ----------------
    dem : DEM
    horizon : Horizon or None
        The polar visibility model used for occlusion masking (None without it); also
        available as ``depth`` (its former name, when it was a depth map).
    tolerance : float
        Tolerance of the visibility test, m.
    exact_tests : int
        Cells whose visibility was decided by following their own ray
        (:func:`photolib.visibility.hidden_exact`).
    footprint : ndarray, shape (n, 3)
        The image edge on the terrain, m.
    """

    dem: DEM = field(default=None, repr=False)
    horizon: Horizon = field(default=None, repr=False)
    tolerance: float = None
    exact_tests: int = 0
    footprint: np.ndarray = field(default=None, repr=False)

    @property
    def depth(self) -> Horizon | None:
        """The visibility model used for occlusion masking (:attr:`horizon`; the former name)."""
        return self.horizon

    def height_at(self, X: float, Y: float) -> float:
        """The height of the cell centre (X, Y) used in the orthophoto, m: the DEM's (bilinear)."""
        return float(self.dem.height(X, Y))


def orthophoto(
    photo: Photo,
    sensor: Sensor,
    image: npt.ArrayLike,
    dem: DEM,
    *,
    gsd: float | None = None,
    bounds: Bounds | None = None,
    grid: Georeference | None = None,
    resampling: str = "bilinear",
    occlusion: bool = True,
    tolerance: float = 1.0,
    horizon_spacing: float | None = None,
    depth_spacing: float | None = None,
    nodata: float | None = None,
    invalid: npt.ArrayLike | None = None,
    epsg: int | None = None,
    out: str | os.PathLike | None = None,
    mask_out: str | os.PathLike | None = None,
    block_rows: int | None = None,
    threads: int = 2,
    max_bytes: int | None = None,
    prepass: int | None = None,
    crs: CRS | str | None = None,
) -> Orthophoto:
    """Orthophoto by differential rectification on a DEM, with occlusion masking.

    Parameters
    ----------
    photo : Photo
    sensor : Sensor
    image : ndarray, shape (H, W) or (H, W, bands)
        The photo's pixels; must match the sensor.
    dem : DEM
    gsd : float, optional
        Cell size, m (default: :func:`~photolib.rectify.nominal_gsd` at the mean DEM
        height inside the area).
    bounds : (xmin, ymin, xmax, ymax), optional
        Ground area, m.  Default: the footprint of the image edge on the terrain, cut
        to the DEM; cells outside the DEM get code 3 ("no DEM height").
    grid : Georeference, optional
        An explicit grid instead of ``gsd``/``bounds``.
    resampling : {"nearest", "bilinear", "bicubic"}
    occlusion : bool
        Mask cells the camera cannot see (code 2).  Without it, hidden ground shows a
        ghost copy of what hides it.
    tolerance : float
        Tolerance of the visibility test, m along the ray: terrain closer to a cell than
        that does not hide it.
    horizon_spacing : float, optional
        Ring spacing of the visibility test's polar grid, m (default half a DEM cell;
        see :func:`photolib.horizon.polar_horizon`).  Only the speed depends on it.
    depth_spacing : float, optional
        No effect (kept for compatibility: the visibility test no longer uses a depth map).
    nodata : float, optional
        Value of cells without data (default 0 for integer images, -9999 for float).
    invalid : ndarray of bool, shape (H, W), optional
        Source pixels without data.
    epsg : int, optional
        EPSG code of the ground system (default: the DEM's).
    crs : CRS or str, optional
        The ground CRS (``"EPSG:n"``, a PROJ string or WKT, see :func:`photolib.crs.parse_crs`),
        written into the GeoTIFF; default: the DEM's (when neither ``epsg`` nor ``crs`` is given).
    out, mask_out : str or Path, optional
        Write the orthophoto (and the cell codes) as GeoTIFF, block by block.
    block_rows : int, optional
        Grid rows per block.
    threads : int
        Blocks computed at once.
    max_bytes : int, optional
        Memory budget for an in-memory result.
    prepass : int, optional
        No effect (kept for compatibility: the visibility test needs no pre-pass).

    Returns
    -------
    Orthophoto

    Raises
    ------
    ImageSizeError
        The image does not match the sensor.
    BehindCameraError
        The DEM reaches up to the camera inside the area, or (default bounds) the photo
        sees the horizon.
    OutsideDemError
        (Default bounds) an edge ray of the photo leaves the DEM.
    MemoryBudgetError
        The grid would not fit in the memory budget, refused before anything is allocated
        (:func:`photolib.gridmap.check_grid_memory`): an in-memory result (use ``out``), or even
        the blocks and tiles of a file output (use a larger ``gsd`` or smaller ``bounds``).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.sensor import Sensor
    >>> dem = DEM.from_function(lambda X, Y: 100.0 + 0.1 * X, x_origin=0.0, y_origin=1000.0,
    ...                         cell_size=10.0, shape=(101, 101))
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1200)
    >>> img = np.full((40, 40), 120, dtype=np.uint8)
    >>> o = orthophoto(ph, Sensor(40, 40, 1.0), img, dem, gsd=20.0)
    >>> o.georef.cell_size, o.counts["valid"] > 0, o.counts["occluded"]
    (20.0, True, 0)
    """
    check_inputs(photo, sensor, image)
    instance_of(dem, DEM)
    method = check_method(resampling, "resampling")
    src = np.asarray(image)
    nodata = check_nodata(src.dtype, nodata)
    tolerance = number(tolerance, "tolerance", unit="m")
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"tolerance must be a positive number of metres, got {tolerance!r}")
    if dem.min_height >= photo.Z0:
        raise BehindCameraError(
            f"the whole DEM ({dem.min_height:.1f}..{dem.max_height:.1f} m) lies at or above "
            f"the camera of photo {photo.name!r} (Z0 = {photo.Z0} m); check Z0 and the DEM's "
            f"height datum"
        )
    if epsg is None and crs is None:
        epsg, crs = dem.epsg, dem.crs
    if grid is None and bounds is None:
        _check_horizon(photo, sensor)  # before following rays to the horizon through the whole DEM
    footprint, status = footprint_on_dem(photo, sensor, dem)
    if grid is None:
        bounds = _footprint_bounds(photo, dem, footprint, status) if bounds is None else check_bounds(bounds)
        if gsd is None:
            coarse = Georeference.from_bounds(*bounds, dem.cell_size)
            gsd = nominal_gsd(photo, sensor, min(DemHeights(dem, coarse).mean, photo.Z0 - 1.0))
        grid = Georeference.from_bounds(*bounds, gsd, epsg=epsg, crs=crs)
    budget = dict(out=out, block_rows=block_rows, threads=threads, max_bytes=max_bytes, what="the orthophoto")
    check_grid_memory(grid, src, **budget)  # before the grid's heights and cell centres are allocated
    heights = DemHeights(dem, grid)
    if heights.z_range[1] >= photo.Z0:
        raise BehindCameraError(
            f"the DEM reaches {heights.z_range[1]:.1f} m inside the orthophoto area, at or above "
            f"the camera of photo {photo.name!r} (Z0 = {photo.Z0} m); check Z0, the DEM's height "
            f"datum or the bounds"
        )
    horizon = occl = None
    if occlusion:
        horizon = polar_horizon(photo, dem, grid.bounds, tolerance=tolerance, spacing=horizon_spacing, threads=threads)
        occl = Occlusion(photo, dem, horizon, tolerance)
    mapper = GridMapper(photo, sensor, src, grid, method, nodata, invalid, heights, occl)
    engine = dict(out=out, mask_out=mask_out, block_rows=block_rows, threads=threads, max_bytes=max_bytes)
    result = Orthophoto.from_run(
        mapper,
        map_grid(mapper, **engine, what="the orthophoto"),
        height=None,
        corners_ground=_corner_hits(footprint, status, sensor),
        dem=dem,
        horizon=horizon,
        tolerance=tolerance,
        footprint=footprint[status == "ok"],
    )
    result.exact_tests = occl.exact if occl else 0
    return result


def _horizon_error(photo: Photo, n: int, total: int) -> BehindCameraError:
    return BehindCameraError(
        f"photo {photo.name!r} sees the horizon ({n} of {total} edge rays point at or above it), "
        f"so its footprint is unbounded; give the ground area (bounds) explicitly"
    )


def _check_horizon(photo: Photo, sensor: Sensor) -> None:
    """Raise :class:`BehindCameraError` if a ray along the image edge points at or above the horizon."""
    edge = sensor.edge_pixels(max(4.0, sensor.width_px / 64))
    up = image_ray(photo, np.column_stack(sensor.pixel_to_photo(edge[:, 0], edge[:, 1])))[:, 2] >= -1e-9
    if up.any():
        raise _horizon_error(photo, int(up.sum()), up.size)


def _footprint_bounds(photo: Photo, dem: DEM, footprint: np.ndarray, status: np.ndarray) -> Bounds:
    """The default area: the bounding box of the image edge on the terrain, cut to the DEM."""
    if np.any(status == "camera below terrain"):
        raise BehindCameraError(
            f"the DEM reaches above the camera of photo {photo.name!r} (Z0 = {photo.Z0} m) "
            f"where it stands; check Z0 and the DEM's height datum"
        )
    if np.any(status == "above horizon"):
        raise _horizon_error(photo, int(np.sum(status == "above horizon")), status.size)
    if np.any(status != "ok"):
        xmin, ymin, xmax, ymax = dem.valid_bounds
        raise OutsideDemError(
            f"the DEM does not cover the photo's footprint: {int(np.sum(status != 'ok'))} of {status.size} rays "
            f"along the image edge leave the DEM before they reach the terrain; the DEM spans "
            f"X {xmin:.1f}..{xmax:.1f} m, Y {ymin:.1f}..{ymax:.1f} m; use a DEM that covers the whole photo "
            f"or give bounds inside the DEM"
        )
    xmin, ymin, xmax, ymax = dem.valid_bounds
    return (
        max(footprint[:, 0].min(), xmin),
        max(footprint[:, 1].min(), ymin),
        min(footprint[:, 0].max(), xmax),
        min(footprint[:, 1].max(), ymax),
    )


def _corner_hits(footprint: np.ndarray, status: np.ndarray, sensor: Sensor) -> np.ndarray:
    """The image corners' points on the terrain out of the edge points (NaN where failed)."""
    rc = sensor.edge_pixels(max(4.0, sensor.width_px / 64))
    H, W = sensor.shape
    want = [(-0.5, -0.5), (-0.5, W - 0.5), (H - 0.5, W - 0.5), (H - 0.5, -0.5)]
    out = np.full((4, 3), np.nan)
    for k, (r, c) in enumerate(want):
        i = int(np.argmin(np.hypot(rc[:, 0] - r, rc[:, 1] - c)))
        if status[i] == "ok":
            out[k] = footprint[i]
    return out
