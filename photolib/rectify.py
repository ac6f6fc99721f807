"""Analytical rectification (lecture 5, section 5): image space and object space.

Rectification removes the tilt displacement of a photo.  The lecture gives two ways.

**Image space** (:func:`rectify_image_space`).  Turn the photo into the *equivalent
vertical photo*: same perspective centre and camera, rotation removed.  An image
vector v = (x - x0, y - y0, -f) points along R v on the ground (R = M^T), and the
vertical photo sees that direction at x_v = x0 - f (Rv)_x / (Rv)_z, y_v likewise.  In
homogeneous photo coordinates this is the homography

    H = K R K^-1,    K^-1 = [[1, 0, -x0], [0, 1, -y0], [0, 0, -f]]

(:func:`rectification_homography`).  The resampling runs through
:func:`skimage.transform.warp` with the composed pixel-to-pixel homography.  The result
has the ground's X and Y axes along its columns and rows: on flat ground it is a map
at scale f / (Z0 - Z); where the ground is not flat, relief displacement remains.

**Object space** (:func:`rectify_object_space`), the lecture's six steps:

1. take the mean terrain height (or a given height) and a cell size = GSD, by default
   the nominal GSD = pixel size x (Z0 - Z) / f (:func:`nominal_gsd`);
2. map the four image corners onto that plane by inverse collinearity
   (:func:`image_footprint`) -- their bounding box is the grid's extent;
3. the grid cells all have Z = that height;
4. every cell centre (X, Y, Z) goes into the photo by the collinearity equations
   (:func:`photolib.gridmap.collinearity_grid`), then into pixels by the sensor;
5. the grey value there is resampled (:func:`photolib.kernels.resample`);
6. and assigned to the cell -- inverse mapping, as in image processing.

An orthophoto (:mod:`photolib.ortho`) is the same with Z from a DEM per cell; both run on
the block engine :mod:`photolib.gridmap`, so a grid of any size is processed in bounded
memory.  Its cell codes (:data:`photolib.gridmap.CODES`): 0 valid, 1 outside the photo
(or behind the camera), 2 hidden from the camera, 3 no terrain height, 4 the source
pixels are no-data.

The resampling kernels -- nearest, bilinear and Keys' bicubic (a = -1/2), one meaning of
each name in photolib, the DEM's too -- are :mod:`photolib.kernels`'; the image-space way
uses the same three through :func:`skimage.transform.warp` (orders 0, 1, 3).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ._blocks import block_starts
from ._checks import finite_number, instance_of, number
from .collinearity import inverse_collinearity
from .crs import CRS
from .distortion import PixelGeometry
from .errors import BehindCameraError, InputError
from .grid import Bounds, Georeference, check_bounds
from .gridmap import (
    BLOCK_CELLS,
    CODES,
    OUTSIDE,
    VALID,
    GridMapper,
    PlaneHeights,
    Projection,
    check_grid_memory,
    check_inputs,
    check_nodata,
    fill_nodata,
    map_grid,
)
from .kernels import WARP_ORDER, check_method, resample
from .orientation import Photo
from .plausibility import check_heights
from .raster import check_memory
from .sensor import Sensor
from .warp import valid_output, warp_bands

if TYPE_CHECKING:
    from .dem import DEM

__all__ = [
    "relief_displacement",
    "nominal_gsd",
    "rectification_homography",
    "image_footprint",
    "rectify_image_space",
    "rectify_object_space",
    "VerticalPhoto",
    "Rectification",
    "CellTrace",
]

# --------------------------------------------------------------------------- #
# Formulas
# --------------------------------------------------------------------------- #


def relief_displacement(
    radial_distance: npt.ArrayLike, height: npt.ArrayLike, flying_height: npt.ArrayLike
) -> np.ndarray:
    """Relief displacement of a vertical photo, d = r h / H (e.g. Wolf, Dewitt & Wilkinson, eq. 6-11).

    A point at height ``h`` above the datum plane is displaced radially, away from the
    nadir point, by d = r h / H, where r is the radial distance of its displaced image and
    H the flying height above the plane. The formula holds in the image (r, d in mm) and,
    scaled by H / f, on the plane (r, d in m): it is what plane rectification leaves.

    Parameters
    ----------
    radial_distance : float or array_like
        r: distance of the displaced position from the nadir point (mm in the image, or m on
        the plane).
    height : float or array_like
        h: height of the point above the plane, m (negative below it).
    flying_height : float or array_like
        H: height of the perspective centre above the plane, m (> 0).

    Returns
    -------
    d : ndarray
        Displacement in the unit of ``radial_distance``; positive away from the nadir.

    Examples
    --------
    >>> float(relief_displacement(100.0, 50.0, 1000.0))  # 100 mm from the nadir, 50 m high, H = 1000 m
    5.0
    """
    H = np.asarray(flying_height, dtype=float)
    if np.any(~(H > 0)):
        raise InputError(f"the flying height above the plane must be positive (m), got {flying_height}")
    return np.asarray(radial_distance, dtype=float) * np.asarray(height, dtype=float) / H


def nominal_gsd(photo: Photo, sensor: Sensor, height: float) -> float:
    """Nominal ground sample distance GSD = pixel size x (Z0 - Z) / f, m.

    Parameters
    ----------
    photo : Photo
        Supplies Z0 (m) and f (mm).
    sensor : Sensor
        Supplies the pixel size (mm).
    height : float
        Terrain height Z, m (below the camera).

    Returns
    -------
    float
        m per pixel at the nadir of a vertical photo.

    Raises
    ------
    InputError
        ``photo`` or ``sensor`` is not a photolib Photo or Sensor, or ``height`` is not a finite number.
    BehindCameraError
        ``height`` is not below the camera (Z >= Z0).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> ph = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600)
    >>> round(nominal_gsd(ph, Sensor(4000, 4000, 0.0575), 160.3), 4)
    0.5441
    """
    instance_of(photo, Photo, "photo")
    instance_of(sensor, PixelGeometry, "sensor")
    Z = _below_camera(photo, height, "the height")
    return sensor.pixel_size * (photo.Z0 - Z) / photo.camera.f


def _below_camera(photo: Photo, height: object, what: str) -> float:
    """``height`` as a finite, plausible float (m) below the camera, or :class:`BehindCameraError` naming ``what``."""
    Z = finite_number(height, "height", unit="m")
    check_heights(Z, "height", hint="give the plane's height in metres")
    if not Z < photo.Z0:
        raise BehindCameraError(
            f"{what} {Z} m is not below the camera of photo {photo.name!r} "
            f"(Z0 = {photo.Z0} m); check Z0 and the heights' datum"
        )
    return Z


def rectification_homography(photo: Photo) -> np.ndarray:
    """The homography H = K R K^-1 from photo coordinates to the equivalent vertical photo's.

    (x_v, y_v, 1) ~ H (x, y, 1), both in mm in the camera's own frame (same x0, y0, f);
    K^-1 (x, y, 1) = (x - x0, y - y0, -f) is the image vector, R = M^T turns it into the
    ground frame, and K maps a ground direction d to the vertical photo:
    x_v = x0 - f d_X / d_Z, y_v = y0 - f d_Y / d_Z.  The third component of H (x, y, 1)
    is -d_Z / f: positive for rays below the horizon.

    Parameters
    ----------
    photo : Photo

    Returns
    -------
    ndarray, shape (3, 3)
        Dimensionless, normalised to H[2, 2] = 1.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> bool(np.allclose(rectification_homography(Photo(cam, 0, 0, 0, 0, 0, 1000)), np.eye(3)))
    True
    >>> p1 = Photo(cam, 2, 3, 6.1, 1114, 862, 1600)
    >>> xv = rectification_homography(p1) @ [29.5181, 51.43756, 1.0]     # point 1 of Example 1
    >>> print(np.round(xv[:2] / xv[2], 3))
    [15.988 59.968]
    >>> # the vertical photo of ground point (1260, 1410, 210): x0 + f (X - X0)/(Z0 - Z), y0 + f (Y - Y0)/(Z0 - Z)
    >>> print(np.round([0.008 + 152.14 * 146 / 1390, -0.012 + 152.14 * 548 / 1390], 3))
    [15.988 59.968]
    """
    c = instance_of(photo, Photo).camera
    K_inv = np.array([[1.0, 0.0, -c.x0], [0.0, 1.0, -c.y0], [0.0, 0.0, -c.f]])
    K = np.linalg.inv(K_inv)
    H = K @ photo.R @ K_inv
    return H / H[2, 2]


def image_footprint(photo: Photo, sensor: Sensor, height: float) -> np.ndarray:
    """The photo's four corners on the horizontal plane Z = height (lecture step 2).

    Parameters
    ----------
    photo : Photo
    sensor : Sensor
        The corners are the outer corners of the pixel area (:attr:`Sensor.corners`).
    height : float
        Plane height Z, m.

    Returns
    -------
    ndarray, shape (4, 3)
        (X, Y, Z) of the upper-left, upper-right, lower-right and lower-left image
        corners, m.

    Raises
    ------
    BehindCameraError
        A corner ray does not reach the plane: the horizon is in view, or the plane is
        not below the camera.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1100)
    >>> print(image_footprint(ph, Sensor(200, 100, 0.5), 100.0))     # 100 mm x 50 mm frame, scale 1:10000
    [[   0.  750.  100.]
     [1000.  750.  100.]
     [1000.  250.  100.]
     [   0.  250.  100.]]
    """
    instance_of(photo, Photo, "photo")
    corners = instance_of(sensor, PixelGeometry, "sensor").corners
    Z = finite_number(height, "height", unit="m")
    check_heights(Z, "height", hint="give the plane's height in metres")
    try:
        return inverse_collinearity(photo, corners, Z)
    except BehindCameraError as e:
        raise BehindCameraError(
            f"object-space rectification onto Z = {Z} m: {e}; if the photo sees the horizon, "
            f"give the ground area (bounds) explicitly"
        ) from None


# --------------------------------------------------------------------------- #
# Image space
# --------------------------------------------------------------------------- #


@dataclass
class VerticalPhoto:
    """Result of :func:`rectify_image_space`: the equivalent vertical photo.

    Attributes
    ----------
    image : ndarray, shape (rows, cols) or (rows, cols, bands)
        Same sample type as the input; ``nodata`` outside the photo.
    valid : ndarray of bool, shape (rows, cols)
    homography : ndarray, shape (3, 3)
        H = K R K^-1, photo (mm) -> vertical photo (mm).
    photo_from_pixel : ndarray, shape (3, 3)
        (x_v, y_v, 1) = photo_from_pixel @ (col, row, 1) for the output's pixel centres.
    pixel_to_pixel : ndarray, shape (3, 3)
        Output pixel (col, row, 1) -> input pixel (col, row, 1), the inverse map given
        to :func:`skimage.transform.warp`.
    corners : ndarray, shape (4, 2)
        The input image's corners in the vertical photo, mm (UL, UR, LR, LL).
    pixel_size : float
        Output pixel side, mm (in the vertical photo's image plane).
    photo : Photo
    resampling : str
    nodata : float
    """

    image: np.ndarray
    valid: np.ndarray
    homography: np.ndarray
    photo_from_pixel: np.ndarray
    pixel_to_pixel: np.ndarray
    corners: np.ndarray
    pixel_size: float
    photo: Photo = field(repr=False)
    resampling: str = "bilinear"
    nodata: float = 0

    @property
    def vertical_photo(self) -> Photo:
        """The equivalent vertical photo as a :class:`Photo` (same camera and centre, no rotation)."""
        p = self.photo
        return Photo(p.camera, 0.0, 0.0, 0.0, p.X0, p.Y0, p.Z0, unit="rad", name=f"{p.name} (vertical)")

    def georeference_at(self, height: float, epsg: int | None = None) -> Georeference:
        """Where the output pixels lie on the ground plane Z = height (a map there).

        On that plane the vertical photo is a map at scale f / (Z0 - Z): pixel (row,
        col) has its centre at the inverse collinearity of the vertical photo.

        Returns
        -------
        Georeference
            Cell size = pixel_size x (Z0 - Z) / f, m.
        """
        vp = self.vertical_photo
        x, y = self.photo_from_pixel[:2] @ [0.0, 0.0, 1.0]
        X, Y, _ = inverse_collinearity(vp, [x, y], float(height))
        cell = self.pixel_size * (vp.Z0 - float(height)) / vp.camera.f
        return Georeference(X, Y, cell, self.image.shape[:2], epsg)


def rectify_image_space(
    photo: Photo,
    sensor: Sensor,
    image: npt.ArrayLike,
    *,
    resampling: str = "bilinear",
    pixel_size: float | None = None,
    nodata: float | None = None,
    invalid: npt.ArrayLike | None = None,
    block_rows: int | None = None,
) -> VerticalPhoto:
    """Image-space rectification: the equivalent vertical photo (lecture section 5, way 1).

    The output grid lies in the vertical photo's image plane with square pixels of
    ``pixel_size`` mm, covering the input's four corners mapped by H; every output pixel
    is mapped back through H^-1 and the sensor into the input and resampled by
    :func:`skimage.transform.warp` (orders 0, 1, 3: nearest, bilinear, Keys bicubic),
    block by block of output rows.

    Parameters
    ----------
    photo : Photo
    sensor : Sensor
    image : ndarray, shape (H, W) or (H, W, bands)
        Must match the sensor.
    resampling : {"nearest", "bilinear", "bicubic"}
    pixel_size : float, optional
        Output pixel size, mm (default: the sensor's).
    nodata : float, optional
        Value outside the photo (default 0 for integer images, -9999 for float).
    invalid : ndarray of bool, shape (H, W), optional
        Source pixels without data.
    block_rows : int, optional
        Output rows per block.

    Returns
    -------
    VerticalPhoto

    Raises
    ------
    ImageSizeError
        The image does not match the sensor.
    BehindCameraError
        A corner of the photo sees the horizon (its ray does not point downwards).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 30, 0, 0, 1000)          # kappa only
    >>> img = np.zeros((20, 20), np.uint8); img[5:15, 9:11] = 200       # a vertical bar
    >>> v = rectify_image_space(ph, Sensor(20, 20, 1.0), img)
    >>> v.image.shape                                                   # the turned frame is larger
    (28, 28)
    """
    method = check_method(resampling, "resampling")
    sensor.check_image(image)
    src = np.asarray(image)
    nodata = check_nodata(src.dtype, nodata)
    p_out = sensor.pixel_size if pixel_size is None else number(pixel_size, "pixel_size", unit="mm")
    if not (math.isfinite(p_out) and p_out > 0):
        raise InputError(f"pixel_size must be a positive number of mm, got {pixel_size!r}")
    H, corners, A_out, (rows, cols) = _vertical_frame(photo, sensor, p_out)
    nbands = 1 if src.ndim == 2 else src.shape[2]
    check_memory(
        rows * cols * (src.dtype.itemsize * nbands + 1) + src.shape[0] * src.shape[1] * 8,
        f"the {cols} x {rows} px vertical photo",
    )
    lens = None if isinstance(sensor, Sensor) else sensor  # a lens model: no matrix from photo mm to pixels
    # out (col, row, 1) -> in (col, row, 1); through a lens: -> ideal photo (x, y, 1), then the lens's map
    T = (np.eye(3) if lens is not None else sensor.pixel_from_photo) @ np.linalg.inv(H) @ A_out
    block_rows = max(1, BLOCK_CELLS // cols) if block_rows is None else int(block_rows)
    blocks = [(r0, min(block_rows, rows - r0)) for r0 in block_starts(rows, block_rows)]
    valid = valid_output(T, blocks, cols, sensor, invalid, method, lens)
    out = warp_bands(src, T, blocks, cols, WARP_ORDER[method], lens)
    out3 = out if out.ndim == 3 else out[..., None]
    for r0, nb in blocks:
        fill_nodata(out3[r0 : r0 + nb], valid[r0 : r0 + nb], nodata)
    return VerticalPhoto(
        image=out,
        valid=valid,
        homography=H,
        photo_from_pixel=A_out,
        pixel_to_pixel=T,
        corners=corners,
        pixel_size=p_out,
        photo=photo,
        resampling=method,
        nodata=nodata,
    )


def _vertical_frame(photo: Photo, sensor: Sensor, p_out: float) -> tuple:
    """H, the photo's corners in the vertical photo (mm), the output's pixel-to-photo matrix and its shape."""
    H = rectification_homography(photo)
    w = np.column_stack([sensor.corners, np.ones(4)]) @ H.T
    if not isinstance(sensor, Sensor):  # a lens model: its ideal edges are curves, the frame must hold all of them
        rc = sensor.edge_pixels(max(4.0, sensor.width_px / 64))
        edge = np.column_stack([*sensor.pixel_to_photo(rc[:, 0], rc[:, 1]), np.ones(len(rc))]) @ H.T
        w = np.vstack([w, edge])
    if np.any(w[:, 2] <= 1e-9 * np.abs(w[:, :2]).max()):
        raise BehindCameraError(
            f"photo {photo.name!r} sees the horizon: a corner ray points at or above it, "
            f"so the equivalent vertical photo would be infinite; rectify in object space "
            f"with explicit bounds instead"
        )
    frame = w[:, :2] / w[:, 2:]
    corners = frame[:4]
    xmin, ymax = np.floor(frame[:, 0].min() / p_out) * p_out, np.ceil(frame[:, 1].max() / p_out) * p_out
    cols = int(np.ceil((frame[:, 0].max() - xmin) / p_out - 1e-9))
    rows = int(np.ceil((ymax - frame[:, 1].min()) / p_out - 1e-9))
    A_out = np.array([[p_out, 0.0, xmin + 0.5 * p_out], [0.0, -p_out, ymax - 0.5 * p_out], [0.0, 0.0, 1.0]])
    return H, corners, A_out, (rows, cols)


@dataclass
class CellTrace:
    """The lecture's steps 3-6 for one grid cell, computed in float64 with the public functions.

    Attributes
    ----------
    row, col : int
        Grid cell.
    ground : ndarray, shape (3,)
        Cell centre (X, Y, Z), m.
    image_xy : ndarray, shape (2,)
        Its photo coordinates by :func:`photolib.collinearity.collinearity`, mm.
    pixel : ndarray, shape (2,)
        (row, col) in the photo, px.
    value : ndarray or scalar
        The resampled value (nodata if the cell is not valid).
    code : int
        Cell code (see :data:`photolib.gridmap.CODES`).
    """

    row: int
    col: int
    ground: np.ndarray
    image_xy: np.ndarray
    pixel: np.ndarray
    value: object
    code: int

    def __str__(self) -> str:
        X, Y, Z = self.ground
        return (
            f"cell ({self.row}, {self.col}): ground X = {X:.3f} m, Y = {Y:.3f} m, Z = {Z:.3f} m -> "
            f"photo x = {self.image_xy[0]:.4f} mm, y = {self.image_xy[1]:.4f} mm -> pixel row "
            f"{self.pixel[0]:.3f}, col {self.pixel[1]:.3f} -> value {self.value} ({CODES[self.code]})"
        )


@dataclass
class Rectification:
    """Result of :func:`rectify_object_space` (and, extended, of :func:`photolib.ortho.orthophoto`).

    Attributes
    ----------
    image : ndarray or None
        (rows, cols) or (rows, cols, bands), the input's sample type; None when written
        to a file only.
    codes : ndarray of uint8 or None
        Cell codes (:data:`photolib.gridmap.CODES`), (rows, cols); None when written to a file only.
    georef : Georeference
        The grid (step 1): cell size, extent.
    gsd : float
        Cell size, m.
    height : float or None
        Plane height (m) for a plane rectification, None for an orthophoto.
    corners_image : ndarray, shape (4, 2)
        The photo's corners, mm.
    corners_ground : ndarray, shape (4, 3)
        Their ground positions (step 2), m.
    resampling : str
    nodata : float
    counts : dict of str -> int
        Number of cells per code name.
    path : pathlib.Path or None
        The GeoTIFF written, if any.
    photo, sensor, source
        For :meth:`trace`: the orientation (None when rectified with a homography or DLT fitted to
        GCPs), the sensor and the photo's pixels.
    projection
        Ground -> photo of the run (:class:`photolib.gridmap.CollinearityProjection`,
        :class:`~photolib.gridmap.HomographyProjection` or :class:`~photolib.gridmap.DltProjection`).
    dem : DEM or None
        The terrain the cells' heights come from (None: the plane ``height``).
    """

    image: np.ndarray
    codes: np.ndarray
    georef: Georeference
    gsd: float
    height: float
    corners_image: np.ndarray
    corners_ground: np.ndarray
    resampling: str
    nodata: float
    counts: dict
    path: Path = None
    photo: Photo = field(default=None, repr=False)
    sensor: Sensor = field(default=None, repr=False)
    source: np.ndarray = field(default=None, repr=False)
    projection: Projection = field(default=None, repr=False)
    dem: DEM = field(default=None, repr=False)

    @property
    def valid(self) -> np.ndarray | None:
        """Boolean (rows, cols): cells with a value (None when not kept in memory)."""
        return None if self.codes is None else self.codes == VALID

    def height_at(self, X: float, Y: float) -> float:
        """The height of the cell centre (X, Y) used in the rectification, m: the plane's (or the DEM's, bilinear)."""
        return self.height if self.dem is None else float(self.dem.height(X, Y))

    def trace(self, row: int, col: int) -> CellTrace:
        """Recompute the lecture's steps for one cell with the float64 public functions.

        Parameters
        ----------
        row, col : int
            Grid cell.

        Returns
        -------
        CellTrace
        """
        row, col = int(row), int(col)
        X, Y = self.georef.xy_of(row, col)
        Z = self.height_at(X, Y)
        g = np.array([X, Y, Z], dtype=float)
        xy = self.projection.point(g)
        pr, pc = self.sensor.photo_to_pixel(xy[0], xy[1])
        value, ok = resample(self.source, np.array([pr]), np.array([pc]), self.resampling)
        code = int(self.codes[row, col]) if self.codes is not None else (VALID if ok[0] else OUTSIDE)
        v = fill_nodata(value, np.array([code == VALID]), self.nodata)[0]
        return CellTrace(row, col, g, xy, np.array([pr, pc]), v.tolist() if hasattr(v, "tolist") else v, code)

    @classmethod
    def from_run(cls, mapper: GridMapper, run: tuple, **fields: object) -> Rectification:
        """The result of ``run = map_grid(mapper, ...)`` (:func:`photolib.gridmap.map_grid`), with the other ``fields``."""
        image, codes, counts, path = run
        return cls(
            image=image,
            codes=codes,
            georef=mapper.georef,
            gsd=mapper.georef.cell_size,
            corners_image=mapper.sensor.corners,
            resampling=mapper.method,
            nodata=mapper.nodata,
            counts=counts,
            path=path,
            photo=mapper.photo,
            sensor=mapper.sensor,
            source=mapper.image,
            projection=mapper.projection,
            **fields,
        )

    def summary(self) -> str:
        """One line: grid size, cell size, extent and the share of each cell code."""
        rows, cols = self.georef.shape
        xmin, ymin, xmax, ymax = self.georef.bounds
        n = rows * cols
        shares = ", ".join(f"{name} {100.0 * k / n:.1f} %" for name, k in self.counts.items() if k)
        return (
            f"{cols} x {rows} cells of {self.gsd:.3f} m, X {xmin:.1f}..{xmax:.1f} m, "
            f"Y {ymin:.1f}..{ymax:.1f} m; {shares}"
        )


def rectify_object_space(
    photo: Photo,
    sensor: Sensor,
    image: npt.ArrayLike,
    *,
    height: float | None = None,
    dem: DEM | None = None,
    gsd: float | None = None,
    bounds: Bounds | None = None,
    grid: Georeference | None = None,
    resampling: str = "bilinear",
    nodata: float | None = None,
    invalid: npt.ArrayLike | None = None,
    epsg: int | None = None,
    out: str | os.PathLike | None = None,
    mask_out: str | os.PathLike | None = None,
    block_rows: int | None = None,
    threads: int = 2,
    max_bytes: int | None = None,
    crs: CRS | str | None = None,
) -> Rectification:
    """Object-space rectification onto a horizontal plane (lecture section 5, steps 1-6).

    Parameters
    ----------
    photo : Photo
    sensor : Sensor
    image : ndarray, shape (H, W) or (H, W, bands)
        The photo's pixels; must match the sensor.
    height : float, optional
        Plane height Z, m.  Default: ``dem.mean_height`` (the lecture's mean terrain height).
    dem : DEM, optional
        Only for the default height.
    gsd : float, optional
        Cell size, m (default :func:`nominal_gsd` at the plane).
    bounds : (xmin, ymin, xmax, ymax), optional
        Ground area, m (default: the bounding box of the image corners on the plane).
        Widened to whole multiples of the cell size.
    grid : Georeference, optional
        An explicit grid instead of ``gsd``/``bounds``.
    resampling : {"nearest", "bilinear", "bicubic"}
    nodata : float, optional
        Value of cells without data (default 0 for integer images, -9999 for float).
    invalid : ndarray of bool, shape (H, W), optional
        Source pixels without data.
    epsg : int, optional
        EPSG code of the ground system (GeoTIFF output).
    out : str or Path, optional
        Write a GeoTIFF (+ world file) block by block instead of returning arrays.
    mask_out : str or Path, optional
        With ``out``: also write the cell codes as a uint8 GeoTIFF.
    block_rows : int, optional
        Grid rows per block (default: about 262 k cells per block).
    threads : int
        Blocks computed at once.
    max_bytes : int, optional
        Memory budget for an in-memory result.
    crs : CRS or str, optional
        The ground CRS (``"EPSG:n"``, a PROJ string or WKT, see :func:`photolib.crs.parse_crs`),
        written into the GeoTIFF; instead of or agreeing with ``epsg``.

    Returns
    -------
    Rectification

    Raises
    ------
    ImageSizeError
        The image does not match the sensor.
    BehindCameraError
        The plane is not below the camera, or a corner ray does not reach it (horizon).
    MemoryBudgetError
        The grid would not fit in the memory budget, refused before anything is allocated
        (:func:`photolib.gridmap.check_grid_memory`; e.g. ``gsd=1e-6``): an in-memory result (use
        ``out``), or even the blocks and tiles of a file output (use a larger ``gsd`` or smaller
        ``bounds``).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1100)          # vertical, scale 1:10000
    >>> img = np.arange(1, 201, dtype=np.uint8).reshape(10, 20)          # 20 x 10 px of 0.5 mm
    >>> r = rectify_object_space(ph, Sensor(20, 10, 0.5), img, height=100.0)
    >>> r.gsd, r.georef.shape, r.georef.bounds
    (5.0, (10, 20), (450.0, 475.0, 550.0, 525.0))
    >>> bool((r.image == img).all())                                    # a vertical photo maps to itself
    True
    >>> print(r.trace(0, 0))
    cell (0, 0): ground X = 452.500 m, Y = 522.500 m, Z = 100.000 m -> photo x = -4.7500 mm, y = 2.2500 mm -> pixel row 0.000, col 0.000 -> value 1 (valid)
    """
    check_inputs(photo, sensor, image)
    method = check_method(resampling, "resampling")
    src = np.asarray(image)
    nodata = check_nodata(src.dtype, nodata)
    if height is None:
        if dem is None:
            raise InputError("give the plane height (m), or a DEM whose mean height is used")
        height = dem.mean_height
    Z = _below_camera(photo, height, "the plane Z =")
    grid, corners_ground = _plane_grid(photo, sensor, Z, gsd, bounds, grid, epsg, crs)
    budget = dict(out=out, block_rows=block_rows, threads=threads, max_bytes=max_bytes, what="the rectified image")
    check_grid_memory(grid, src, **budget)  # before the grid's cell centres are allocated
    mapper = GridMapper(photo, sensor, src, grid, method, nodata, invalid, PlaneHeights(Z))
    engine = dict(out=out, mask_out=mask_out, block_rows=block_rows, threads=threads, max_bytes=max_bytes)
    run = map_grid(mapper, **engine, what="the rectified image")
    return Rectification.from_run(mapper, run, height=Z, corners_ground=corners_ground)


def _plane_grid(
    photo: Photo,
    sensor: Sensor,
    Z: float,
    gsd: float | None,
    bounds: tuple | None,
    grid: Georeference | None,
    epsg: int | None,
    crs: CRS | str | None = None,
) -> tuple[Georeference, np.ndarray]:
    """The grid (lecture steps 1-2: cell size and extent) and the photo's corners on the plane (NaN: none)."""
    if grid is None and bounds is None:
        corners_ground = image_footprint(photo, sensor, Z)
        (xmin, ymin), (xmax, ymax) = corners_ground[:, :2].min(axis=0), corners_ground[:, :2].max(axis=0)
    else:
        try:
            corners_ground = image_footprint(photo, sensor, Z)
        except BehindCameraError:
            corners_ground = np.full((4, 3), np.nan)
    if grid is None:
        if bounds is not None:
            xmin, ymin, xmax, ymax = check_bounds(bounds)
        gsd = nominal_gsd(photo, sensor, Z) if gsd is None else gsd
        grid = Georeference.from_bounds(xmin, ymin, xmax, ymax, gsd, epsg=epsg, crs=crs)
    return grid, corners_ground
