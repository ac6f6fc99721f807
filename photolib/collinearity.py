"""Collinearity equations, their Jacobians and inverse collinearity (lecture 5, section 3).

The collinearity equations of the lecture,

    x = x0 - f (m11 dX + m12 dY + m13 dZ) / q      (= F)
    y = y0 - f (m21 dX + m22 dY + m23 dZ) / q      (= G)
    q = m31 dX + m32 dY + m33 dZ,   (dX, dY, dZ) = (X - X0, Y - Y0, Z - Z0),

and their partial derivatives are evaluated by code that SymPy generated
(:mod:`photolib._generated.collinearity`, from :mod:`photolib.derive`).  This module
wraps that code for :class:`~photolib.orientation.Photo` objects, checks the input,
and evaluates large batches in chunks so that the temporaries stay in cache.

A ground point is in front of the camera when q < 0 (the image vector is
(x - x0, y - y0, -f) with f > 0).
"""

import numpy as np

from ._generated import collinearity as _gen
from .errors import BehindCameraError, InputError
from .orientation import Photo

__all__ = [
    "collinearity",
    "ground_jacobian",
    "ground_jacobian_elements",
    "eop_jacobian",
    "inverse_collinearity",
    "image_ray",
    "image_vector",
    "ray_point_at_height",
    "depth",
    "CHUNK",
]

#: Number of points evaluated at once by the generated functions.
CHUNK = 4096


def _as_points(a, width, name):
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numeric, shape (..., {width})") from None
    if arr.ndim == 0 or arr.shape[-1] != width:
        raise InputError(f"{name} must have shape (..., {width}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr).all(axis=-1)))
        raise InputError(f"{name} contains NaN or infinite values ({bad} point(s)); remove or fix them")
    return arr


def _check_photo(photo):
    if not isinstance(photo, Photo):
        raise InputError(f"expected a photolib Photo, got {type(photo).__name__}")


def _chunked(func, pts, out):
    """Apply ``func(X, Y, Z) -> tuple of arrays`` chunk by chunk over points ``pts`` (N, 3).

    The results are written into ``out``, a (N, k) array whose columns receive the k outputs.
    """
    n = pts.shape[0]
    cols = [np.ascontiguousarray(pts[:, i]) for i in range(pts.shape[1])]
    for start in range(0, n, CHUNK):
        stop = min(start + CHUNK, n)
        for i, r in enumerate(func(*(c[start:stop] for c in cols))):
            out[start:stop, i] = r
    return out


def depth(photo, ground):
    """The denominator q = m31 dX + m32 dY + m33 dZ, m; negative in front of the camera.

    Parameters
    ----------
    photo : Photo
    ground : array_like, shape (..., 3)
        Ground points (X, Y, Z), m.

    Returns
    -------
    q : ndarray, shape (...)
    """
    _check_photo(photo)
    g = _as_points(ground, 3, "ground points")
    m = photo.M[2]
    return m[0] * (g[..., 0] - photo.X0) + m[1] * (g[..., 1] - photo.Y0) + m[2] * (g[..., 2] - photo.Z0)


def _require_in_front(photo, ground):
    q = depth(photo, ground)
    behind = q >= 0
    if np.any(behind):
        i = int(np.flatnonzero(behind.ravel())[0])
        raise BehindCameraError(
            f"{int(behind.sum())} ground point(s) lie behind or level with the perspective centre of "
            f"photo {photo.name!r} (first: {np.reshape(ground, (-1, 3))[i].tolist()}); "
            "check the point's height and the photo's Z0 and angles"
        )


def _ground_args(photo):
    c = photo.camera
    return (photo.X0, photo.Y0, photo.Z0, *photo.M.ravel(), c.x0, c.y0, c.f)


def ground_jacobian_elements(photo, X, Y, Z):
    """F, G and their six ground partials as separate arrays (no checks, no stacking).

    The fast path behind :func:`ground_jacobian` for callers that accumulate normal
    equations element by element. Inputs must be finite float arrays of one shape.

    Parameters
    ----------
    photo : Photo
    X, Y, Z : ndarray, shape (M,)
        Ground coordinates, m.

    Returns
    -------
    tuple of 8 ndarrays, shape (M,)
        x, y (mm), dx/dX, dx/dY, dx/dZ, dy/dX, dy/dY, dy/dZ (mm/m).
    """
    return _gen.collinearity_ground_jacobian(X, Y, Z, *_ground_args(photo))


def collinearity(photo, ground, *, check=True):
    """Image coordinates of ground points by the collinearity equations (F, G).

    Parameters
    ----------
    photo : Photo
        Interior and exterior orientation.
    ground : array_like, shape (..., 3)
        Ground points (X, Y, Z), m.
    check : bool, default True
        Raise :class:`BehindCameraError` for points behind the camera.

    Returns
    -------
    xy : ndarray, shape (..., 2)
        Image coordinates (x, y), mm.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> p1 = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> print(np.round(collinearity(p1, [1260, 1410, 210]), 4))
    [29.5181 51.4376]
    """
    _check_photo(photo)
    g = _as_points(ground, 3, "ground points")
    if check:
        _require_in_front(photo, g)
    flat = g.reshape(-1, 3)
    args = _ground_args(photo)
    out = _chunked(lambda X, Y, Z: _gen.collinearity_xy(X, Y, Z, *args), flat, np.empty((flat.shape[0], 2)))
    return out.reshape(g.shape[:-1] + (2,))


def ground_jacobian(photo, ground, *, check=True):
    """Collinearity values and their partials with respect to the ground point.

    Parameters
    ----------
    photo : Photo
    ground : array_like, shape (..., 3)
        Ground points (X, Y, Z), m.
    check : bool, default True
        Raise :class:`BehindCameraError` for points behind the camera.

    Returns
    -------
    xy : ndarray, shape (..., 2)
        F, G at the points, mm.
    J : ndarray, shape (..., 2, 3)
        ``J[..., i, j]`` = d(F, G)_i / d(X, Y, Z)_j, mm/m.
    """
    _check_photo(photo)
    g = _as_points(ground, 3, "ground points")
    if check:
        _require_in_front(photo, g)
    flat = g.reshape(-1, 3)
    args = _ground_args(photo)
    out = _chunked(
        lambda X, Y, Z: _gen.collinearity_ground_jacobian(X, Y, Z, *args), flat, np.empty((flat.shape[0], 8))
    )
    lead = g.shape[:-1]
    return out[:, :2].reshape(lead + (2,)), out[:, 2:].reshape(lead + (2, 3))


def eop_jacobian(photo, ground, *, check=True):
    """Collinearity values and their partials with respect to the exterior orientation.

    Parameters
    ----------
    photo : Photo
    ground : array_like, shape (..., 3)
        Ground points (X, Y, Z), m.
    check : bool, default True
        Raise :class:`BehindCameraError` for points behind the camera.

    Returns
    -------
    xy : ndarray, shape (..., 2)
        F, G, mm.
    J : ndarray, shape (..., 2, 6)
        Partials with respect to (omega, phi, kappa) in mm/rad and (X0, Y0, Z0) in mm/m.
    """
    _check_photo(photo)
    g = _as_points(ground, 3, "ground points")
    if check:
        _require_in_front(photo, g)
    flat = g.reshape(-1, 3)
    c = photo.camera
    args = (photo.X0, photo.Y0, photo.Z0, photo.omega, photo.phi, photo.kappa, c.x0, c.y0, c.f)
    out = _chunked(lambda X, Y, Z: _gen.collinearity_eop_jacobian(X, Y, Z, *args), flat, np.empty((flat.shape[0], 14)))
    lead = g.shape[:-1]
    return out[:, :2].reshape(lead + (2,)), out[:, 2:].reshape(lead + (2, 6))


def image_ray(photo, xy):
    """Direction of the image ray in the ground frame, R (x - x0, y - y0, -f) normalised.

    Parameters
    ----------
    photo : Photo
    xy : array_like, shape (..., 2)
        Image coordinates, mm.

    Returns
    -------
    d : ndarray, shape (..., 3)
        Unit vectors from the perspective centre towards the ground.
    """
    d = image_vector(photo, xy)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def ray_point_at_height(origin, direction, Z, *, name="photo"):
    """Point where the ray ``origin + t * direction`` (t > 0) reaches the height Z.

    Parameters
    ----------
    origin : array_like, shape (3,)
        Start of the ray (a perspective centre), m.
    direction : ndarray, shape (..., 3)
        Ray directions (any length), ground frame.
    Z : float or array_like, shape (...)
        Heights, m (broadcast against the rays).
    name : str
        Photo id for the error message.

    Returns
    -------
    ground : ndarray, shape (..., 3)
        (X, Y, Z), m.

    Raises
    ------
    BehindCameraError
        If a ray does not reach the height in front of its origin (it points at or above
        the horizon, or the height is above the origin).
    """
    origin = np.asarray(origin, dtype=float)
    Zb = np.asarray(Z, dtype=float)
    if not np.all(np.isfinite(Zb)):
        raise InputError("plane height Z must be finite")
    den = direction[..., 2]
    dz = np.broadcast_to(Zb - origin[2], den.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = dz / den
    bad = ~(t > 0)
    if np.any(bad):
        n = int(np.count_nonzero(bad))
        up = int(np.count_nonzero(bad & (den >= 0)))
        raise BehindCameraError(
            f"{n} image ray(s) of photo {name!r} do not reach the plane in front of the camera "
            f"({up} of them point at or above the horizon); the plane must lie below the camera "
            f"(Z0 = {origin[2]} m) and the image points inside the photo"
        )
    X = origin[0] + t * direction[..., 0]
    Y = origin[1] + t * direction[..., 1]
    return np.stack([X, Y, np.broadcast_to(Zb, X.shape).astype(float)], axis=-1)


def inverse_collinearity(photo, xy, Z):
    """Ground position where an image ray meets the horizontal plane at height Z.

    The lecture's inverse collinearity, with R = M^T:

        X = X0 + (Z - Z0) [r11 (x - x0) + r12 (y - y0) - r13 f] / [r31 (x - x0) + r32 (y - y0) - r33 f]
        Y = Y0 + (Z - Z0) [r21 (x - x0) + r22 (y - y0) - r23 f] / [same]

    i.e. the point at height Z on the ray with direction R (x - x0, y - y0, -f) from the
    perspective centre (:func:`ray_point_at_height`).

    Parameters
    ----------
    photo : Photo
    xy : array_like, shape (..., 2)
        Image coordinates, mm.
    Z : float or array_like, shape (...)
        Height of the plane, m (broadcast against the points).

    Returns
    -------
    ground : ndarray, shape (..., 3)
        (X, Y, Z), m.

    Raises
    ------
    BehindCameraError
        If a ray points upwards (above the horizon) or does not reach the plane in
        front of the camera.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> p1 = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> print(np.round(inverse_collinearity(p1, [29.5181, 51.43756], 210.0), 3))
    [1260. 1410.  210.]
    """
    return ray_point_at_height(photo.centre, image_vector(photo, xy), Z, name=photo.name)


def image_vector(photo, xy):
    """The image vector R (x - x0, y - y0, -f) in the ground frame, mm (not normalised).

    Parameters
    ----------
    photo : Photo
    xy : array_like, shape (..., 2)
        Image coordinates, mm.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    _check_photo(photo)
    p = _as_points(xy, 2, "image coordinates")
    c = photo.camera
    u, v = p[..., 0] - c.x0, p[..., 1] - c.y0
    R = photo.R
    return np.stack([R[i, 0] * u + R[i, 1] * v - R[i, 2] * c.f for i in range(3)], axis=-1)
