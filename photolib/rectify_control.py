"""Rectification from ground control points (lecture 5, exercise 5.3, methods 1 and 2).

When the exterior orientation of a photo is unknown, a few ground control points (GCPs) give a
transformation from the photo to the ground instead, and the object-space rectification's inverse
mapping (:mod:`photolib.rectify`, steps 3-6) runs with that transformation in place of the
collinearity equations:

1. **A 2D projective transformation (homography)** fitted to >= 4 GCPs
   (:func:`photolib.homography.projective_transformation`),
   X = (a1 x + a2 y + a3) / (c1 x + c2 y + 1), Y likewise: every ground cell (X, Y) goes into the photo
   by its inverse. Exact for flat terrain; off the GCPs' plane the relief displacement stays in the
   result (:func:`rectify_with_homography`).
2. **The DLT** fitted to >= 6 non-coplanar GCPs (:func:`photolib.dlt_resection.dlt_resection`),
   x = (L1 X + L2 Y + L3 Z + L4) / (L9 X + L10 Y + L11 Z + 1), y likewise: every ground cell with its
   height (a plane's, or a DEM's) goes into the photo by the DLT (:func:`rectify_with_dlt`).

Both run on the block engine :class:`photolib.gridmap.GridMapper` with its kernels (the same
resampling, cell codes and GeoTIFF streaming as :func:`photolib.rectify.rectify_object_space`) and
return a :class:`photolib.rectify.Rectification`.
"""

from __future__ import annotations

import os

import numpy as np
import numpy.typing as npt

from ._checks import finite_number, instance_of
from .dem import DEM
from .distortion import PixelGeometry
from .dlt import DltParameters
from .errors import BehindCameraError
from .grid import Bounds, Georeference, check_bounds
from .gridmap import (
    DemHeights,
    DltProjection,
    GridMapper,
    HomographyProjection,
    PlaneHeights,
    check_grid_memory,
    check_nodata,
    map_grid,
)
from .homography import ProjectiveTransformation
from .kernels import check_method
from .rectify import Rectification
from .sensor import Sensor

__all__ = ["dlt_footprint", "rectify_with_homography", "rectify_with_dlt"]


def dlt_footprint(params: DltParameters, xy: npt.ArrayLike, height: float) -> np.ndarray:
    """Ground points (X, Y, Z) on the plane Z = ``height`` of image points by the DLT (its inverse on a plane).

    Solves (L1 - x L9) X + (L2 - x L10) Y = x - L4 - (L3 - x L11) Z and the same for y with L5..L8.

    Parameters
    ----------
    params : DltParameters
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    height : float
        Z of the plane, m.

    Returns
    -------
    ndarray, shape (N, 3)
        m.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.dlt import dlt_from_orientation, dlt_projection
    >>> L = dlt_from_orientation(Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600))
    >>> print(np.round(dlt_footprint(L, dlt_projection(L, [[1260.0, 1410.0, 210.0]]), 210.0), 6))
    [[1260. 1410.  210.]]
    """
    P = params.matrix
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    out = np.empty((len(xy), 3))
    for k, (x, y) in enumerate(xy):
        A = np.array([P[0, :2] - x * P[2, :2], P[1, :2] - y * P[2, :2]])
        b = np.array([x - P[0, 3] - (P[0, 2] - x * P[2, 2]) * height, y - P[1, 3] - (P[1, 2] - y * P[2, 2]) * height])
        out[k, :2] = np.linalg.solve(A, b)
    out[:, 2] = height
    return out


def _footprint_gsd(corners: np.ndarray, sensor: Sensor) -> float:
    """The cell size that keeps the photo's pixel count: sqrt(footprint area / (W H)), m."""
    x, y = corners[:, 0], corners[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return float(np.sqrt(area / (sensor.width_px * sensor.height_px)))


def _grid_of(
    corners: np.ndarray,
    sensor: Sensor,
    gsd: float | None,
    bounds: Bounds | None,
    grid: Georeference | None,
    epsg: int | None,
) -> Georeference:
    """The ground grid: given, or the footprint's bounding box (or ``bounds``) at ``gsd`` (default: the photo's)."""
    if grid is not None:
        return instance_of(grid, Georeference, "grid")
    if not np.all(np.isfinite(corners)):
        raise BehindCameraError("a corner ray of the photo does not reach the ground: give the bounds or the grid")
    if bounds is None:
        (xmin, ymin), (xmax, ymax) = corners[:, :2].min(axis=0), corners[:, :2].max(axis=0)
    else:
        xmin, ymin, xmax, ymax = check_bounds(bounds)
    gsd = _footprint_gsd(corners, sensor) if gsd is None else gsd
    return Georeference.from_bounds(xmin, ymin, xmax, ymax, gsd, epsg=epsg)


#: The result, as the memory budget's message names it.
_WHAT = "the rectified image"


def _run(mapper: GridMapper, engine: dict, **fields: object) -> Rectification:
    return Rectification.from_run(mapper, map_grid(mapper, **engine, what=_WHAT), **fields)


def rectify_with_homography(
    image: npt.ArrayLike,
    transform: ProjectiveTransformation,
    sensor: Sensor,
    *,
    grid: Georeference | None = None,
    gsd: float | None = None,
    bounds: Bounds | None = None,
    resampling: str = "bilinear",
    nodata: float | None = None,
    invalid: npt.ArrayLike | None = None,
    epsg: int | None = None,
    out: str | os.PathLike | None = None,
    mask_out: str | os.PathLike | None = None,
    block_rows: int | None = None,
    threads: int = 2,
) -> Rectification:
    """Rectify a photo with a 2D projective transformation fitted to GCPs (exercise 5.3, method 1).

    Every cell centre (X, Y) of the ground grid goes into the photo by the inverse of the
    transformation, (x, y, 1) ~ H^-1 (X, Y, 1), then into pixels by the sensor, and is resampled
    there. No orientation and no heights are used: on terrain off the GCPs' plane, the relief
    displacement stays in the result (:func:`photolib.homography.relief_displacement_error`).

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, bands)
        The photo's pixels; must match the sensor.
    transform : ProjectiveTransformation
        Image (mm) -> ground (X, Y m), :func:`photolib.homography.projective_transformation`.
    sensor : Sensor
    grid : Georeference, optional
        The ground grid (default: the bounding box of the photo's corners mapped by the transformation).
    gsd : float, optional
        Cell size, m (default sqrt(footprint area / pixel count)).
    bounds : (xmin, ymin, xmax, ymax), optional
        Ground area, m.
    resampling : {"nearest", "bilinear", "bicubic"}
    nodata : float, optional
    invalid : ndarray of bool, shape (H, W), optional
    epsg : int, optional
    out, mask_out : str or Path, optional
        Write GeoTIFFs block by block instead of returning arrays.
    block_rows : int, optional
    threads : int

    Returns
    -------
    Rectification
        ``photo`` is None; ``height`` is the GCPs' mean plane height at the footprint's centre, m (NaN for 2D GCPs).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> from photolib.homography import projective_transformation
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1100)
    >>> gcp = [[460, 480, 100], [540, 480, 100], [540, 520, 100], [460, 520, 100]]
    >>> t = projective_transformation(collinearity(ph, gcp), gcp)
    >>> img = np.arange(1, 201, dtype=np.uint8).reshape(10, 20)
    >>> r = rectify_with_homography(img, t, Sensor(20, 10, 0.5))
    >>> r.gsd, r.georef.shape, bool((r.image == img).all())
    (5.0, (10, 20), True)
    """
    instance_of(transform, ProjectiveTransformation, "transform")
    instance_of(sensor, PixelGeometry, "sensor")
    w = np.column_stack([sensor.corners, np.ones(4)]) @ transform.matrix[2]
    if not np.all(w * transform.matrix[2, 2] > 0):
        raise BehindCameraError(
            "the transformation maps part of the photo beyond the horizon (its denominator changes sign inside "
            "the frame): the GCPs do not fix it well; use GCPs spread over the photo"
        )
    corners = np.column_stack([transform.apply(sensor.corners), np.zeros(4)])
    centre = corners[:, :2].mean(axis=0)
    height = float(transform.plane_height(centre))
    corners[:, 2] = height
    grid = _grid_of(corners, sensor, gsd, bounds, grid, epsg)
    check_grid_memory(grid, image, out=out, block_rows=block_rows, threads=threads, max_bytes=None, what=_WHAT)
    projection = HomographyProjection(transform.matrix, transform.apply(np.array([0.0, 0.0])))
    mapper = _mapper(image, sensor, grid, resampling, nodata, invalid, PlaneHeights(0.0), projection)
    engine = dict(out=out, mask_out=mask_out, block_rows=block_rows, threads=threads, max_bytes=None)
    return _run(mapper, engine, height=height, corners_ground=corners)


def _mapper(
    image: npt.ArrayLike,
    sensor: Sensor,
    grid: Georeference,
    resampling: str,
    nodata: float | None,
    invalid: npt.ArrayLike | None,
    heights: PlaneHeights | DemHeights,
    projection: HomographyProjection | DltProjection,
) -> GridMapper:
    """The block engine for a projection fitted to GCPs (no photo)."""
    instance_of(sensor, PixelGeometry, "sensor")
    method = check_method(resampling, "resampling")
    src = np.asarray(image)
    return GridMapper(
        None, sensor, src, grid, method, check_nodata(src.dtype, nodata), invalid, heights, None, projection
    )


def rectify_with_dlt(
    image: npt.ArrayLike,
    dlt: DltParameters | object,
    sensor: Sensor,
    terrain: DEM | float,
    *,
    grid: Georeference | None = None,
    gsd: float | None = None,
    bounds: Bounds | None = None,
    resampling: str = "bilinear",
    nodata: float | None = None,
    invalid: npt.ArrayLike | None = None,
    epsg: int | None = None,
    out: str | os.PathLike | None = None,
    mask_out: str | os.PathLike | None = None,
    block_rows: int | None = None,
    threads: int = 2,
) -> Rectification:
    """Rectify a photo with the DLT fitted to GCPs (exercise 5.3, method 2), onto a plane or a DEM.

    Every cell centre (X, Y) of the ground grid, with its height Z (the plane's, or the DEM's:
    an orthophoto without occlusion test), goes into the photo by the DLT
    x = (L1 X + L2 Y + L3 Z + L4) / (L9 X + L10 Y + L11 Z + 1), y likewise, then into pixels by the
    sensor, and is resampled there.

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, bands)
        The photo's pixels; must match the sensor.
    dlt : DltParameters or DltResection
        L1..L11 for image coordinates in mm and ground in m (:func:`photolib.dlt_resection.dlt_resection`).
    sensor : Sensor
    terrain : DEM or float
        The heights of the cells: a DEM, or the height of a plane, m.
    grid : Georeference, optional
        The ground grid (default: the bounding box of the photo's corners on the plane, or on the
        DEM's mean height).
    gsd : float, optional
        Cell size, m (default sqrt(footprint area / pixel count)).
    bounds : (xmin, ymin, xmax, ymax), optional
    resampling : {"nearest", "bilinear", "bicubic"}
    nodata : float, optional
    invalid : ndarray of bool, shape (H, W), optional
    epsg : int, optional
    out, mask_out : str or Path, optional
    block_rows : int, optional
    threads : int

    Returns
    -------
    Rectification
        ``photo`` is None; ``height`` is the plane's (None on a DEM, then ``dem`` is set).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.dlt import dlt_from_orientation
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1100)
    >>> img = np.arange(1, 201, dtype=np.uint8).reshape(10, 20)
    >>> r = rectify_with_dlt(img, dlt_from_orientation(ph), Sensor(20, 10, 0.5), 100.0)
    >>> r.gsd, r.georef.bounds, bool((r.image == img).all())
    (5.0, (450.0, 475.0, 550.0, 525.0), True)
    """
    params = instance_of(getattr(dlt, "params", dlt), DltParameters, "dlt")
    instance_of(sensor, PixelGeometry, "sensor")
    dem = terrain if isinstance(terrain, DEM) else None
    Z = dem.mean_height if dem is not None else finite_number(terrain, "terrain", unit="a plane height in m, or a DEM")
    corners = dlt_footprint(params, sensor.corners, Z)
    grid = _grid_of(corners, sensor, gsd, bounds, grid, epsg)
    check_grid_memory(grid, image, out=out, block_rows=block_rows, threads=threads, max_bytes=None, what=_WHAT)
    front = dlt_footprint(params, [[0.0, 0.0]], Z)[0]
    heights = PlaneHeights(Z) if dem is None else DemHeights(dem, grid)
    mapper = _mapper(image, sensor, grid, resampling, nodata, invalid, heights, DltProjection(params.matrix, front))
    engine = dict(out=out, mask_out=mask_out, block_rows=block_rows, threads=threads, max_bytes=None)
    return _run(mapper, engine, height=None if dem is not None else Z, corners_ground=corners, dem=dem)
