"""OpenCV's camera matrix and distortion vectors, and photolib's camera and pixel grid.

OpenCV (and orthority, and most structure-from-motion tools) give the interior orientation in
pixels: a camera matrix K = [[f, 0, c_x], [0, f, c_y], [0, 0, 1]] with the principal point
(c_x, c_y) in OpenCV's pixel coordinates, which are photolib's fractional (col, row) array positions
(pixel centres at whole numbers, row down; :mod:`photolib.sensor`), and the distortion
coefficients as one vector.  photolib's :class:`~photolib.orientation.Camera` is in mm with y up,
its :class:`~photolib.sensor.Sensor` says how big a pixel is.  :func:`camera_from_matrix` converts;
the lens models (:mod:`photolib.distortion`) give K back as ``camera_matrix``.

>>> camera_from_matrix([[1000, 0, 299.5], [0, 1000, 199.5], [0, 0, 1]], 600, 400, pixel_size=0.005)[0]
Camera(x0=0.0, y0=0.0, f=5.0, name='camera')
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ._checks import positive_int, positive_number
from .errors import InputError
from .orientation import Camera
from .sensor import Sensor

__all__ = ["NOMINAL_PIXEL_SIZE_MM", "camera_from_matrix", "opencv_vector"]

#: The pixel side (mm) assumed for a camera known only in pixels or in OpenSfM's normalised units, when
#: neither the file nor the caller gives the real one: 5 micrometres, a typical drone or phone sensor's order.
NOMINAL_PIXEL_SIZE_MM = 0.005


def camera_from_matrix(
    K: npt.ArrayLike, width_px: int, height_px: int, *, pixel_size: float | None = None, name: str = "camera"
) -> tuple[Camera, Sensor]:
    """The ideal camera and the pixel grid of an OpenCV camera matrix.

    Parameters
    ----------
    K : array_like, shape (3, 3)
        ``[[f_px, 0, c_x], [0, f_px, c_y], [0, 0, 1]]``: focal length and principal point in
        pixels, OpenCV's pixel coordinates (pixel centres at whole numbers, c_y downwards). Square
        pixels and no skew: f_x must equal f_y (to 1e-12).
    width_px, height_px : int
        Image size, pixels.
    pixel_size : float, optional
        Pixel side, mm.  Without it, the stated nominal :data:`NOMINAL_PIXEL_SIZE_MM` (the geometry
        only depends on ratios such as x / f, so any consistent pixel size gives the same rays; photo
        coordinates are then "nominal millimetres").
    name : str
        Camera name for messages.

    Returns
    -------
    camera : Camera
        x0 = (c_x - (W - 1)/2) p, y0 = ((H - 1)/2 - c_y) p, f = f_px p, mm.
    sensor : Sensor
        The nominal pixel grid.

    Examples
    --------
    >>> cam, sensor = camera_from_matrix([[1000, 0, 300.5], [0, 1000, 199.5], [0, 0, 1]], 600, 400, pixel_size=0.005)
    >>> cam
    Camera(x0=0.005, y0=0.0, f=5.0, name='camera')
    """
    W = positive_int(width_px, "width_px", unit="pixels")
    H = positive_int(height_px, "height_px", unit="pixels")
    try:
        K = np.asarray(K, dtype=float)
    except (TypeError, ValueError):
        raise InputError("camera matrix K must be a numeric 3 x 3 array") from None
    if K.shape != (3, 3) or not np.isfinite(K).all():
        raise InputError(f"camera matrix K must be a finite 3 x 3 array, got shape {K.shape}")
    fx, fy, skew = K[0, 0], K[1, 1], K[0, 1]
    if not (fx > 0 and abs(fy - fx) <= 1e-12 * fx and skew == 0 and np.array_equal(K[2], [0, 0, 1]) and K[1, 0] == 0):
        raise InputError(
            f"camera matrix K must be [[f, 0, c_x], [0, f, c_y], [0, 0, 1]] with one f > 0 (square pixels, no "
            f"skew); got f_x = {fx}, f_y = {fy}, skew = {skew}"
        )
    p = NOMINAL_PIXEL_SIZE_MM if pixel_size is None else positive_number(pixel_size, "pixel_size", unit="mm")
    camera = Camera(((K[0, 2] - (W - 1) / 2) * p), (((H - 1) / 2 - K[1, 2]) * p), fx * p, name=name)
    return camera, Sensor(W, H, p, name=name)


def opencv_vector(dist: npt.ArrayLike, sizes: tuple[int, ...], what: str) -> np.ndarray:
    """OpenCV's distortion vector as a flat float array of one of ``sizes``, finite, or raise InputError.

    >>> opencv_vector([0.1, 0.0, 0.0], (4, 5), "Brown-Conrady")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: distortion vector Brown-Conrady must have 4 or 5 values, got 3
    """
    try:
        d = np.asarray(dist, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"distortion vector {what} must be numeric") from None
    if d.size not in sizes:
        raise InputError(f"distortion vector {what} must have {' or '.join(map(str, sizes))} values, got {d.size}")
    if not np.isfinite(d).all():
        raise InputError(f"distortion vector {what} contains NaN or infinite values: {d.tolist()}")
    return d
