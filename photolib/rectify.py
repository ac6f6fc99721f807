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
   (:func:`collinearity_grid`), then into pixels by the sensor;
5. the grey value there is resampled (:func:`resample`);
6. and assigned to the cell -- inverse mapping, as in image processing.

An orthophoto (:mod:`photolib.ortho`) is the same with Z from a DEM per cell; both use
the block engine of this module, so a grid of any size is processed in bounded memory.

Resampling kernels (one meaning of each name in photolib):

* ``"nearest"``: the pixel that contains the point (:func:`scipy.ndimage.map_coordinates`, order 0);
* ``"bilinear"``: bilinear interpolation of the 2 x 2 neighbouring pixel centres (order 1);
* ``"bicubic"``: Keys' cubic convolution with a = -1/2 (Catmull-Rom) on 4 x 4 pixels --
  the kernel of :meth:`photolib.dem.DEM.height` (its weights are reused) and of
  :func:`skimage.transform.warp` with ``order=3``.  It is local (no prefilter over the
  whole image, unlike the cubic B-spline of ``map_coordinates(order=3)``), so blocks and
  no-data pixels affect only their 4 x 4 neighbourhood, and it passes through the pixel
  values.  Overshoot is clipped to the range of the sample type.

Cell codes of the results (:data:`CODES`): 0 valid, 1 outside the photo (or behind the
camera), 2 hidden from the camera (orthophoto with occlusion masking), 3 no terrain
height (outside the DEM or a DEM hole), 4 the source pixels are no-data.  Cells with a
code > 0 hold the nodata value in every band; in valid cells of integer images a band
value that equals nodata is moved one step away (0 becomes 1), so that no valid cell
reads as nodata (GDAL applies GDAL_NODATA band by band).
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from ._generated import collinearity as _gen
from .collinearity import collinearity, depth, inverse_collinearity
from .dem import _keys_weights
from .errors import BehindCameraError, InputError
from .orientation import Photo
from .raster import Georeference, check_memory, write_geotiff
from .sensor import Sensor

__all__ = [
    "RESAMPLING",
    "CODES",
    "nominal_gsd",
    "relief_displacement",
    "rectification_homography",
    "image_footprint",
    "collinearity_grid",
    "resample",
    "rectify_image_space",
    "rectify_object_space",
    "VerticalPhoto",
    "Rectification",
    "CellTrace",
]

#: Resampling methods.
RESAMPLING = ("nearest", "bilinear", "bicubic")

#: Cell codes of a rectified image or orthophoto.
CODES = {0: "valid", 1: "outside photo", 2: "occluded", 3: "no DEM height", 4: "no source data"}
VALID, OUTSIDE, OCCLUDED, NO_HEIGHT, NO_SOURCE = 0, 1, 2, 3, 4

#: Grid cells processed per block (about 20 MB of temporaries each).
BLOCK_CELLS = 1 << 18


# --------------------------------------------------------------------------- #
# Formulas
# --------------------------------------------------------------------------- #


def relief_displacement(radial_distance, height, flying_height):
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


def nominal_gsd(photo, sensor, height):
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

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> ph = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600)
    >>> round(nominal_gsd(ph, Sensor(4000, 4000, 0.0575), 160.3), 4)
    0.5441
    """
    Z = float(height)
    if not math.isfinite(Z):
        raise InputError(f"height must be finite (m), got {height!r}")
    if not Z < photo.Z0:
        raise BehindCameraError(
            f"the height {Z} m is not below the camera of photo {photo.name!r} "
            f"(Z0 = {photo.Z0} m); check Z0 and the heights' datum"
        )
    return sensor.pixel_size * (photo.Z0 - Z) / photo.camera.f


def rectification_homography(photo):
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
    if not isinstance(photo, Photo):
        raise InputError(f"expected a photolib Photo, got {type(photo).__name__}")
    c = photo.camera
    K_inv = np.array([[1.0, 0.0, -c.x0], [0.0, 1.0, -c.y0], [0.0, 0.0, -c.f]])
    K = np.linalg.inv(K_inv)
    H = K @ photo.R @ K_inv
    return H / H[2, 2]


def image_footprint(photo, sensor, height):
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
    try:
        return inverse_collinearity(photo, sensor.corners, float(height))
    except BehindCameraError as e:
        raise BehindCameraError(
            f"object-space rectification onto Z = {height} m: {e}; if the photo sees the horizon, "
            f"give the ground area (bounds) explicitly"
        ) from None


def collinearity_grid(photo, X, Y, Z):
    """The collinearity equations on a north-up grid block, in float32, by broadcasting.

    Evaluates the generated equations of :func:`photolib.collinearity.collinearity`
    (the same code) with the ground coordinates centred on the perspective centre
    first, dX = X - X0 etc. in float64, then cast to float32: the image coordinates
    carry an error of about 1e-7 relative (below 0.001 px for a 23 cm frame), and the
    grid's structure (X per column, Y per row) makes the rotation cost one multiply per
    row or column instead of per cell.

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

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> p1 = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600)
    >>> x, y = collinearity_grid(p1, np.array([1260.0]), np.array([1410.0]), 210.0)
    >>> print(np.round([x[0, 0], y[0, 0]], 3))
    [29.518 51.438]
    """
    c = photo.camera
    dX = (np.asarray(X, dtype=float) - photo.X0).astype(np.float32)[None, :]
    dY = (np.asarray(Y, dtype=float) - photo.Y0).astype(np.float32)[:, None]
    if np.ndim(Z) == 0:
        dZ = np.float32(float(Z) - photo.Z0)
    else:
        dZ = (np.asarray(Z, dtype=float) - photo.Z0).astype(np.float32)
    m = [float(v) for v in photo.M.ravel()]
    x, y = _gen.collinearity_xy(dX, dY, dZ, 0.0, 0.0, 0.0, *m, float(c.x0), float(c.y0), float(c.f))
    shape = (dY.shape[0], dX.shape[1])
    return np.broadcast_to(x, shape), np.broadcast_to(y, shape)


def _check_method(method):
    if method not in RESAMPLING:
        raise InputError(f"resampling must be one of {', '.join(map(repr, RESAMPLING))}; got {method!r}")
    return method


def _as_bands(image):
    a = np.asarray(image)
    if a.ndim == 2:
        return a[..., None]
    if a.ndim == 3:
        return a
    raise InputError(f"an image must have shape (rows, cols) or (rows, cols, bands), got {a.shape}")


def resample(image, rows, cols, method="bilinear", *, invalid=None):
    """Grey values of an image at fractional pixel positions (lecture step 5).

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, bands)
        Any numeric sample type.
    rows, cols : ndarray, same shape S
        Array positions, px (pixel centres at whole numbers, the image area from -0.5
        to H - 0.5 / W - 0.5; see :mod:`photolib.sensor`).
    method : {"nearest", "bilinear", "bicubic"}
        See the module notes (bicubic = Keys' cubic convolution, a = -1/2).
    invalid : ndarray of bool, shape (H, W), optional
        Source pixels without data: a result that gives one of them a non-zero weight is
        not valid.

    Returns
    -------
    values : ndarray, shape S (grey) or S + (bands,)
        float32 for float images; for integer images rounded and clipped to the type.
        0 where not ``ok``.
    ok : ndarray of bool, shape S
        Inside the image area and not touching an invalid pixel.

    Examples
    --------
    >>> img = np.array([[0, 10], [20, 30]], dtype=np.uint8)
    >>> v, ok = resample(img, np.array([0.5, 0.0, 2.0]), np.array([0.5, 1.0, 0.0]))
    >>> v.tolist(), ok.tolist()
    ([15, 10, 0], [True, True, False])
    >>> resample(img, np.array([0.25]), np.array([0.0]), "nearest")[0].tolist()
    [0]
    """
    method = _check_method(method)
    src = _as_bands(image)
    H, W, nb = src.shape
    rows = np.asarray(rows)
    cols = np.asarray(cols)
    ok = (rows >= -0.5) & (rows <= H - 0.5) & (cols >= -0.5) & (cols <= W - 0.5)
    if method == "bicubic":
        r = np.clip(rows, -0.5, H - 0.5).astype(np.float32)
        c = np.clip(cols, -0.5, W - 0.5).astype(np.float32)
        stencil = _keys_stencil(r, c, H, W)
        out = np.empty(rows.shape + (nb,), dtype=np.float32)
        for b in range(nb):
            out[..., b] = _keys_apply(src[..., b], stencil)
        if src.dtype.kind != "f":
            info = np.iinfo(src.dtype)
            out = np.clip(np.rint(out), info.min, info.max).astype(src.dtype)
        if invalid is not None:
            bad = np.zeros(rows.shape, dtype=bool)
            flat = np.asarray(invalid, dtype=bool).ravel()
            for idx, w in zip(stencil[0], stencil[1]):
                bad |= flat[idx] & (w != 0)
            ok &= ~bad
    else:
        # map_coordinates clamps positions beyond the edge (mode "nearest") and, for an integer output
        # type, rounds to the nearest integer; bilinear and nearest values never leave the input's range
        order = 0 if method == "nearest" else 1
        coords = np.stack([np.asarray(rows, dtype=np.float32), np.asarray(cols, dtype=np.float32)])
        dtype = np.float32 if src.dtype.kind == "f" else src.dtype
        out = np.empty(rows.shape + (nb,), dtype=dtype)
        for b in range(nb):
            out[..., b] = ndimage.map_coordinates(src[..., b], coords, order=order, mode="nearest", output=dtype)
        if invalid is not None:
            bad = ndimage.map_coordinates(
                np.asarray(invalid, dtype=np.float32), coords, order=order, mode="nearest", output=np.float32
            )
            ok &= ~(bad > 0)
    out[~ok] = 0
    return (out[..., 0] if np.ndim(image) == 2 else out), ok


def _keys_stencil(r, c, H, W):
    """Flat indices and weights of the 4 x 4 Keys stencil at (r, c); edge pixels replicated."""
    r0, c0 = np.floor(r), np.floor(c)
    wr, wc = _keys_weights(r - r0), _keys_weights(c - c0)
    ri = [np.clip(r0 + k - 1, 0, H - 1).astype(np.intp) * W for k in range(4)]
    ci = [np.clip(c0 + k - 1, 0, W - 1).astype(np.intp) for k in range(4)]
    idx, w = [], []
    for k in range(4):
        for l in range(4):
            idx.append(ri[k] + ci[l])
            w.append(wr[k] * wc[l])
    return idx, w


def _keys_apply(band, stencil):
    flat = band.ravel()
    acc = np.zeros(stencil[0][0].shape, dtype=np.float32)
    for idx, w in zip(*stencil):
        acc += w * flat[idx]
    return acc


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
    def vertical_photo(self):
        """The equivalent vertical photo as a :class:`Photo` (same camera and centre, no rotation)."""
        p = self.photo
        return Photo(p.camera, 0.0, 0.0, 0.0, p.X0, p.Y0, p.Z0, unit="rad", name=f"{p.name} (vertical)")

    def georeference_at(self, height, epsg=None):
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


def _integer_nodata(dtype, nodata):
    if dtype.kind in "iu":
        info = np.iinfo(dtype)
        if not (float(nodata) == int(nodata) and info.min <= int(nodata) <= info.max):
            raise InputError(f"nodata {nodata!r} is not a value of the image's sample type {dtype}")


def _default_nodata(dtype):
    return 0 if dtype.kind in "iu" else -9999.0


def _fill(values, ok, nodata):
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


def rectify_image_space(
    photo, sensor, image, *, resampling="bilinear", pixel_size=None, nodata=None, invalid=None, block_rows=None
):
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
    from skimage.transform import warp

    method = _check_method(resampling)
    sensor.check_image(image)
    src = np.asarray(image)
    nodata = _default_nodata(src.dtype) if nodata is None else nodata
    _integer_nodata(src.dtype, nodata)
    p_out = sensor.pixel_size if pixel_size is None else float(pixel_size)
    if not (math.isfinite(p_out) and p_out > 0):
        raise InputError(f"pixel_size must be a positive number of mm, got {pixel_size!r}")
    H = rectification_homography(photo)
    w = np.column_stack([sensor.corners, np.ones(4)]) @ H.T
    if np.any(w[:, 2] <= 1e-9 * np.abs(w[:, :2]).max()):
        raise BehindCameraError(
            f"photo {photo.name!r} sees the horizon: a corner ray points at or above it, "
            f"so the equivalent vertical photo would be infinite; rectify in object space "
            f"with explicit bounds instead"
        )
    corners = w[:, :2] / w[:, 2:]
    xmin, ymax = np.floor(corners[:, 0].min() / p_out) * p_out, np.ceil(corners[:, 1].max() / p_out) * p_out
    cols = int(np.ceil((corners[:, 0].max() - xmin) / p_out - 1e-9))
    rows = int(np.ceil((ymax - corners[:, 1].min()) / p_out - 1e-9))
    nbands = 1 if src.ndim == 2 else src.shape[2]
    check_memory(
        rows * cols * (src.dtype.itemsize * nbands + 1) + src.shape[0] * src.shape[1] * 8,
        f"the {cols} x {rows} px vertical photo",
    )
    A_out = np.array([[p_out, 0.0, xmin + 0.5 * p_out], [0.0, -p_out, ymax - 0.5 * p_out], [0.0, 0.0, 1.0]])
    T = sensor.pixel_from_photo @ np.linalg.inv(H) @ A_out  # out (col, row, 1) -> in (col, row, 1)
    order = {"nearest": 0, "bilinear": 1, "bicubic": 3}[method]
    out = np.empty((rows, cols) + src.shape[2:], dtype=src.dtype)
    valid = np.empty((rows, cols), dtype=bool)
    bad_src = None
    if invalid is not None:
        bad_src = np.asarray(invalid, dtype=bool)
        if method == "bicubic":  # the 4 x 4 stencil reaches one pixel further than the 2 x 2 one
            bad_src = ndimage.binary_dilation(bad_src, np.ones((3, 3), bool))
        bad_src = bad_src.astype(np.float64)
    block_rows = max(1, BLOCK_CELLS // cols) if block_rows is None else int(block_rows)
    blocks = [(r0, min(block_rows, rows - r0)) for r0 in range(0, rows, block_rows)]

    def block_map(r0):
        return T @ np.array([[1.0, 0.0, 0.0], [0.0, 1.0, r0], [0.0, 0.0, 1.0]])

    for r0, nb in blocks:  # where the output pixels come from: inside the photo and on valid pixels
        Tb = block_map(r0)
        cc, rr = np.meshgrid(np.arange(cols, dtype=float), np.arange(nb, dtype=float))
        q = Tb[2, 0] * cc + Tb[2, 1] * rr + Tb[2, 2]
        ok = sensor.inside(
            (Tb[1, 0] * cc + Tb[1, 1] * rr + Tb[1, 2]) / q, (Tb[0, 0] * cc + Tb[0, 1] * rr + Tb[0, 2]) / q
        )
        if bad_src is not None:
            ok &= ~(
                warp(bad_src, Tb, output_shape=(nb, cols), order=min(order, 1), mode="edge", preserve_range=True) > 0
            )
        valid[r0 : r0 + nb] = ok
    src3 = src if src.ndim == 3 else src[..., None]
    out3 = out if out.ndim == 3 else out[..., None]
    for b in range(src3.shape[2]):
        # warp casts the matrix to the image's sample type: in float64 the block offsets stay exact, so the
        # block size does not change the result (and warp does not convert the whole image at every block)
        work = src3[..., b].astype(np.float64)
        lo, hi = work.min(), work.max()
        for r0, nb in blocks:
            vals = warp(
                work, block_map(r0), output_shape=(nb, cols), order=order, mode="edge", preserve_range=True, clip=True
            )
            if src.dtype.kind in "iu":
                vals = np.clip(np.rint(vals), lo, hi)
            out3[r0 : r0 + nb, :, b] = vals
        del work
    for r0, nb in blocks:
        _fill(out3[r0 : r0 + nb], valid[r0 : r0 + nb], nodata)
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


# --------------------------------------------------------------------------- #
# Object space: the block engine shared with the orthophoto
# --------------------------------------------------------------------------- #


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
        Cell code (see :data:`CODES`).
    """

    row: int
    col: int
    ground: np.ndarray
    image_xy: np.ndarray
    pixel: np.ndarray
    value: object
    code: int

    def __str__(self):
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
        Cell codes (:data:`CODES`), (rows, cols); None when written to a file only.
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
    photo, sensor
        For :meth:`trace`.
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
    _source: np.ndarray = field(default=None, repr=False)

    @property
    def valid(self):
        """Boolean (rows, cols): cells with a value (None when not kept in memory)."""
        return None if self.codes is None else self.codes == VALID

    def _height_at(self, X, Y):
        return self.height

    def trace(self, row, col):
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
        Z = self._height_at(X, Y)
        g = np.array([X, Y, Z], dtype=float)
        xy = collinearity(self.photo, g, check=False)
        pr, pc = self.sensor.photo_to_pixel(xy[0], xy[1])
        value, ok = resample(self._source, np.array([pr]), np.array([pc]), self.resampling)
        code = int(self.codes[row, col]) if self.codes is not None else (VALID if ok[0] else OUTSIDE)
        v = _fill(value, np.array([code == VALID]), self.nodata)[0]
        return CellTrace(row, col, g, xy, np.array([pr, pc]), v.tolist() if hasattr(v, "tolist") else v, code)

    def summary(self):
        """One line: grid size, cell size, extent and the share of each cell code."""
        rows, cols = self.georef.shape
        xmin, ymin, xmax, ymax = self.georef.bounds
        n = rows * cols
        shares = ", ".join(f"{name} {100.0 * k / n:.1f} %" for name, k in self.counts.items() if k)
        return (
            f"{cols} x {rows} cells of {self.gsd:.3f} m, X {xmin:.1f}..{xmax:.1f} m, "
            f"Y {ymin:.1f}..{ymax:.1f} m; {shares}"
        )


class _GridMapper:
    """Inverse mapping of a ground grid into a photo, block by block of rows (steps 3-6)."""

    def __init__(self, photo, sensor, image, georef, method, nodata, invalid, heights, occlusion=None):
        self.photo, self.sensor, self.src = photo, sensor, _as_bands(image)
        self.grey = np.ndim(image) == 2
        self.georef, self.method, self.nodata = georef, method, nodata
        self.invalid = None if invalid is None else np.asarray(invalid, dtype=bool)
        self.heights = heights  # (X, Y, r0, r1) -> float or (nb, nc) array, NaN = no height; .z_range
        self.occlusion = occlusion  # (dX, dY, dZ, rows, cols, candidates) -> bool (nb, nc)
        self.X, self.Y = georef.cell_centres()
        self.in_front = self._all_in_front()

    def _all_in_front(self):
        """True when every cell of the grid lies in front of the camera (checked at the box corners)."""
        xmin, ymin, xmax, ymax = self.georef.bounds
        zs = self.heights.z_range
        box = np.array([[x, y, z] for x in (xmin, xmax) for y in (ymin, ymax) for z in zs], dtype=float)
        return bool(np.all(depth(self.photo, box) < 0))

    def block(self, r0, r1):
        """Values (nb, nc[, bands]) and codes (nb, nc) of grid rows r0:r1."""
        X, Y = self.X, self.Y[r0:r1]
        Z = self.heights(X, Y, r0, r1)
        nb, nc = Y.size, X.size
        codes = np.zeros((nb, nc), dtype=np.uint8)
        if np.ndim(Z):
            no_height = np.isnan(Z)
            if no_height.any():
                codes[no_height] = NO_HEIGHT
                Z = np.where(no_height, np.float32(self.photo.Z0 - 1.0), Z)
        x, y = collinearity_grid(self.photo, X, Y, Z)
        rows, cols = self.sensor.photo_to_pixel(x, y)
        if not self.in_front:
            dX = (X - self.photo.X0)[None, :]
            dY = (Y - self.photo.Y0)[:, None]
            dZ = np.asarray(Z, dtype=float) - self.photo.Z0
            m = self.photo.M[2]
            behind = (m[0] * dX + m[1] * dY + m[2] * dZ) >= 0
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
        values = _fill(values, codes == VALID, self.nodata)
        return values, codes

    def blocks(self, block_rows, threads):
        """Yield (r0, values, codes) in order, computing up to ``threads`` blocks at once."""
        starts = list(range(0, self.georef.shape[0], block_rows))

        def work(s):
            return (s, *self.block(s, min(s + block_rows, self.georef.shape[0])))

        if threads <= 1 or len(starts) == 1:
            for s in starts:
                yield work(s)
            return
        with ThreadPoolExecutor(max_workers=threads) as pool:
            pending = []
            for s in starts:
                pending.append(pool.submit(work, s))
                if len(pending) > threads:
                    yield pending.pop(0).result()
            for f in pending:
                yield f.result()


def _run(mapper, *, out, mask_out, block_rows, threads, max_bytes, what):
    """Drive a _GridMapper into memory or into GeoTIFF files; return (image, codes, counts, path)."""
    rows, cols = mapper.georef.shape
    nbands = mapper.src.shape[2]
    dtype = mapper.src.dtype
    block_rows = max(1, BLOCK_CELLS // cols) if block_rows is None else max(1, int(block_rows))
    threads = max(1, int(threads))
    counts = np.zeros(len(CODES), dtype=np.int64)
    shape = (rows, cols) if mapper.grey else (rows, cols, nbands)
    if out is None:
        check_memory(
            rows * cols * (dtype.itemsize * nbands + 1),
            f"{what} ({cols} x {rows} cells)",
            max_bytes=max_bytes,
            hint="write it to a GeoTIFF instead (out=...), or choose a larger cell size or smaller bounds",
        )
        image = np.empty(shape, dtype=dtype)
        codes = np.empty((rows, cols), dtype=np.uint8)
        for r0, v, c in mapper.blocks(block_rows, threads):
            image[r0 : r0 + c.shape[0]] = v if not mapper.grey else v[..., 0]
            codes[r0 : r0 + c.shape[0]] = c
            counts += np.bincount(c.ravel(), minlength=len(CODES))
        return image, codes, counts, None

    import queue
    import threading

    mask_queue = queue.Queue(maxsize=4) if mask_out is not None else None
    mask_error = []

    def values():
        try:
            for _, v, c in mapper.blocks(block_rows, threads):
                counts[:] += np.bincount(c.ravel(), minlength=len(CODES))
                if mask_queue is not None:
                    mask_queue.put(c)
                yield v if not mapper.grey else v[..., 0]
        finally:
            if mask_queue is not None:
                mask_queue.put(None)

    def masks():
        while True:
            c = mask_queue.get()
            if c is None:
                return
            yield c

    def write_mask():
        try:
            write_geotiff(mask_out, masks(), mapper.georef, dtype=np.uint8, bands=1)
        except Exception as e:  # reported after the main write
            mask_error.append(e)
            while mask_queue.get() is not None:
                pass

    writer = None
    if mask_queue is not None:
        writer = threading.Thread(target=write_mask, daemon=True)
        writer.start()
    try:
        path = write_geotiff(out, values(), mapper.georef, nodata=mapper.nodata, dtype=dtype, bands=nbands)
    finally:
        if writer is not None:
            writer.join()
    if mask_error:
        raise mask_error[0]
    return None, None, counts, path


def _counts(counts):
    return {CODES[k]: int(counts[k]) for k in sorted(CODES)}


def _check_inputs(photo, sensor, image):
    if not isinstance(photo, Photo):
        raise InputError(f"expected a photolib Photo, got {type(photo).__name__}")
    if not isinstance(sensor, Sensor):
        raise InputError(f"expected a photolib Sensor, got {type(sensor).__name__}")
    sensor.check_image(image)
    if np.asarray(image).dtype.kind not in "uif":
        raise InputError(f"unsupported image sample type {np.asarray(image).dtype}")


def _grid_for(corners_ground, gsd, bounds, epsg):
    if bounds is not None:
        try:
            xmin, ymin, xmax, ymax = (float(v) for v in bounds)
        except (TypeError, ValueError):
            raise InputError(f"bounds must be four numbers (xmin, ymin, xmax, ymax) in m, got {bounds!r}") from None
    else:
        xmin, ymin = corners_ground[:, 0].min(), corners_ground[:, 1].min()
        xmax, ymax = corners_ground[:, 0].max(), corners_ground[:, 1].max()
    return Georeference.from_bounds(xmin, ymin, xmax, ymax, gsd, epsg=epsg)


def _check_gsd(gsd):
    g = float(gsd)
    if not (math.isfinite(g) and g > 0):
        raise InputError(f"the cell size (GSD) must be a positive number of metres, got {gsd!r}")
    return g


class _Plane:
    """Heights of a horizontal plane for the engine."""

    def __init__(self, Z):
        self.Z = float(Z)
        self.z_range = (self.Z, self.Z)

    def __call__(self, X, Y, r0, r1):
        return self.Z


def rectify_object_space(
    photo,
    sensor,
    image,
    *,
    height=None,
    dem=None,
    gsd=None,
    bounds=None,
    grid=None,
    resampling="bilinear",
    nodata=None,
    invalid=None,
    epsg=None,
    out=None,
    mask_out=None,
    block_rows=None,
    threads=2,
    max_bytes=None,
):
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
        An in-memory result would not fit; use ``out``.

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
    _check_inputs(photo, sensor, image)
    method = _check_method(resampling)
    src = np.asarray(image)
    nodata = _default_nodata(src.dtype) if nodata is None else nodata
    _integer_nodata(src.dtype, nodata)
    if height is None:
        if dem is None:
            raise InputError("give the plane height (m), or a DEM whose mean height is used")
        height = dem.mean_height
    Z = float(height)
    if not math.isfinite(Z):
        raise InputError(f"plane height must be finite, got {height!r}")
    if not Z < photo.Z0:
        raise BehindCameraError(
            f"the plane Z = {Z} m is not below the camera of photo {photo.name!r} (Z0 = {photo.Z0} m)"
        )
    corners_ground = image_footprint(photo, sensor, Z) if (grid is None and bounds is None) else None
    if grid is None:
        gsd = nominal_gsd(photo, sensor, Z) if gsd is None else _check_gsd(gsd)
        grid = _grid_for(corners_ground, gsd, bounds, epsg)
    if corners_ground is None:
        try:
            corners_ground = image_footprint(photo, sensor, Z)
        except BehindCameraError:
            corners_ground = np.full((4, 3), np.nan)
    mapper = _GridMapper(photo, sensor, src, grid, method, nodata, invalid, _Plane(Z))
    img, codes, counts, path = _run(
        mapper,
        out=out,
        mask_out=mask_out,
        block_rows=block_rows,
        threads=threads,
        max_bytes=max_bytes,
        what="the rectified image",
    )
    return Rectification(
        image=img,
        codes=codes,
        georef=grid,
        gsd=grid.cell_size,
        height=Z,
        corners_image=sensor.corners,
        corners_ground=corners_ground,
        resampling=method,
        nodata=nodata,
        counts=_counts(counts),
        path=path,
        photo=photo,
        sensor=sensor,
        _source=src,
    )
