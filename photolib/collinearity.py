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

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from ._blocks import block_starts
from ._checks import coordinates, instance_of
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
    "collinearity_offsets",
]

#: Number of points evaluated at once by the generated functions.
CHUNK = 4096


def _chunked(func: Callable[..., tuple], pts: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Apply ``func(X, Y, Z) -> tuple of arrays`` chunk by chunk over points ``pts`` (N, 3).

    The results are written into ``out``, a (N, k) array whose columns receive the k outputs.
    """
    n = pts.shape[0]
    cols = [np.ascontiguousarray(pts[:, i]) for i in range(pts.shape[1])]
    for start in block_starts(n, CHUNK):
        stop = min(start + CHUNK, n)
        for i, r in enumerate(func(*(c[start:stop] for c in cols))):
            out[start:stop, i] = r
    return out


def depth(photo: Photo, ground: npt.ArrayLike) -> np.ndarray:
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
    instance_of(photo, Photo)
    return _depth(photo, coordinates(ground, 3, "ground points"))


def _depth(photo: Photo, g: np.ndarray) -> np.ndarray:
    m = photo.M[2]
    return m[0] * (g[..., 0] - photo.X0) + m[1] * (g[..., 1] - photo.Y0) + m[2] * (g[..., 2] - photo.Z0)


def _require_in_front(photo: Photo, ground: np.ndarray) -> None:
    q = _depth(photo, ground)
    behind = q >= 0
    if np.any(behind):
        i = int(np.flatnonzero(behind.ravel())[0])
        raise BehindCameraError(
            f"{int(behind.sum())} ground point(s) lie behind or level with the perspective centre of "
            f"photo {photo.name!r} (first: {np.reshape(ground, (-1, 3))[i].tolist()}); "
            "check the point's height and the photo's Z0 and angles"
        )


def _ground_args(photo: Photo) -> tuple[float, ...]:
    c = photo.camera
    return (photo.X0, photo.Y0, photo.Z0, *photo.M.ravel(), c.x0, c.y0, c.f)


def _eop_args(photo: Photo) -> tuple[float, ...]:
    c = photo.camera
    return (photo.X0, photo.Y0, photo.Z0, photo.omega, photo.phi, photo.kappa, c.x0, c.y0, c.f)


def _evaluate(
    photo: Photo,
    ground: npt.ArrayLike,
    check: bool,
    generated: Callable[..., tuple],
    orientation: Callable[[Photo], tuple[float, ...]],
    width: int,
) -> tuple[np.ndarray, tuple[int, ...]]:
    """The wrappers' common part: check the input, then evaluate ``generated`` chunk by chunk.

    ``generated(X, Y, Z, *orientation(photo))`` returns ``width`` arrays. Returns them as the
    columns of an ``(M, width)`` array for the M = prod(...) points, and the batch shape ``...``.
    """
    instance_of(photo, Photo)
    args = orientation(photo)
    g = coordinates(ground, 3, "ground points")
    if check:
        _require_in_front(photo, g)
    flat = g.reshape(-1, 3)
    out = _chunked(lambda X, Y, Z: generated(X, Y, Z, *args), flat, np.empty((flat.shape[0], width)))
    return out, g.shape[:-1]


def ground_jacobian_elements(photo: Photo, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> tuple[np.ndarray, ...]:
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


def collinearity(photo: Photo, ground: npt.ArrayLike, *, check: bool = True) -> np.ndarray:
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
    out, lead = _evaluate(photo, ground, check, _gen.collinearity_xy, _ground_args, 2)
    return out.reshape(lead + (2,))


def ground_jacobian(photo: Photo, ground: npt.ArrayLike, *, check: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Collinearity values and their partials with respect to the ground point.

    Parameters
    ----------
    photo : Photo
        Interior and exterior orientation, held fixed.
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
    out, lead = _evaluate(photo, ground, check, _gen.collinearity_ground_jacobian, _ground_args, 8)
    return out[:, :2].reshape(lead + (2,)), out[:, 2:].reshape(lead + (2, 3))


def eop_jacobian(photo: Photo, ground: npt.ArrayLike, *, check: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Collinearity values and their partials with respect to the exterior orientation.

    Parameters
    ----------
    photo : Photo
        The orientation at which the partials are taken (angles in radians inside).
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
    out, lead = _evaluate(photo, ground, check, _gen.collinearity_eop_jacobian, _eop_args, 14)
    return out[:, :2].reshape(lead + (2,)), out[:, 2:].reshape(lead + (2, 6))


def image_ray(photo: Photo, xy: npt.ArrayLike) -> np.ndarray:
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


def ray_point_at_height(
    origin: npt.ArrayLike, direction: np.ndarray, Z: npt.ArrayLike, *, name: str = "photo"
) -> np.ndarray:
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


def inverse_collinearity(photo: Photo, xy: npt.ArrayLike, Z: npt.ArrayLike) -> np.ndarray:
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
    d = image_vector(photo, xy)
    return ray_point_at_height(photo.centre, d, Z, name=photo.name)


def image_vector(photo: Photo, xy: npt.ArrayLike) -> np.ndarray:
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
    instance_of(photo, Photo)
    p = coordinates(xy, 2, "image coordinates")
    c = photo.camera
    u, v = p[..., 0] - c.x0, p[..., 1] - c.y0
    R = photo.R
    return np.stack([R[i, 0] * u + R[i, 1] * v - R[i, 2] * c.f for i in range(3)], axis=-1)


def collinearity_offsets(photo: Photo, dX: npt.ArrayLike, dY: npt.ArrayLike, dZ: npt.ArrayLike) -> tuple:
    """Image coordinates (x, y), mm, of ground offsets from the perspective centre (no checks).

    The fast path of :func:`collinearity` for a grid: ``dX = X - X0``, ``dY = Y - Y0``,
    ``dZ = Z - Z0`` (m) of any shapes that broadcast together and any float type (float32
    stays float32); the same generated equations. Points behind the camera get values too.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> p1 = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> print(np.round(collinearity_offsets(p1, 1260.0 - 1114, 1410.0 - 862, 210.0 - 1600), 4))
    [29.5181 51.4376]
    """
    c = photo.camera
    m = (float(v) for v in photo.M.ravel())
    return _gen.collinearity_xy(dX, dY, dZ, 0.0, 0.0, 0.0, *m, float(c.x0), float(c.y0), float(c.f))
