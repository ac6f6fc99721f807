"""Image rays of oriented photos: the photos of an intersection, the angle of their rays, their closest point.

The geometry every space intersection starts from. :func:`intersection_photos` checks the photos
(at least two, distinct perspective centres); :func:`intersection_angle` is the largest angle between
two rays of a point (small angles mean a weak, nearly parallel intersection); :func:`ray_intersection`
is the linear intersection, the point closest to all rays, which needs no initial values and is the
initial value of :func:`photolib.intersection.collinearity_intersection` wherever the parallax
equation (:mod:`photolib.parallax`) does not apply.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from ._checks import instance_of
from .adjustment import image_observations, largest_ray_angles, solve_symmetric_3x3
from .collinearity import image_ray
from .errors import InputError, ParallelRaysError
from .orientation import Photo

__all__ = ["intersection_photos", "ray_directions", "intersection_angle", "closest_point_to_rays", "ray_intersection"]


def intersection_photos(photos: Iterable[Photo]) -> list[Photo]:
    """``photos`` as a list, checked for a space intersection: >= 2 Photo objects, distinct centres.

    Raises
    ------
    InputError
        Fewer than two photos, or something that is not a :class:`Photo`.
    ParallelRaysError
        Two photos with the same perspective centre.
    """
    photos = list(photos)
    if len(photos) < 2:
        raise InputError(f"space intersection needs at least two photos, got {len(photos)}")
    for p in photos:
        instance_of(p, Photo)
    C = np.stack([p.centre for p in photos])
    for i in range(len(photos)):
        for j in range(i + 1, len(photos)):
            if np.linalg.norm(C[i] - C[j]) < 1e-6:
                raise ParallelRaysError(
                    f"photos {photos[i].name!r} and {photos[j].name!r} have the same perspective centre: "
                    "their rays meet only there; check X0, Y0, Z0"
                )
    return photos


def ray_directions(photos: Sequence[Photo], xy: np.ndarray) -> list[list[np.ndarray]]:
    """Unit directions R (x - x0, y - y0, -f) / |...| of the image rays, photo by photo (no checks).

    Parameters
    ----------
    photos : sequence of Photo, length n
    xy : ndarray, shape (N, n, 2)
        Checked image coordinates, mm.

    Returns
    -------
    list of n lists [dx, dy, dz], each an ndarray of shape (N,)
    """
    dirs = []
    for k, p in enumerate(photos):
        c, R = p.camera, p.R
        u, v = xy[:, k, 0] - c.x0, xy[:, k, 1] - c.y0
        d = [R[i, 0] * u + R[i, 1] * v - R[i, 2] * c.f for i in range(3)]
        norm = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        dirs.append([di / norm for di in d])
    return dirs


def intersection_angle(photos: Iterable[Photo], xy: npt.ArrayLike) -> np.ndarray:
    """Largest angle between two image rays of each point.

    Parameters
    ----------
    photos : sequence of Photo, length n
    xy : array_like, shape (N, n, 2)
        Image coordinates, mm.

    Returns
    -------
    angle : ndarray, shape (N,)
        Degrees, in [0, 180]. The intersections' guard against parallel rays uses the angle between
        the rays as lines, min(angle, 180 deg - angle) (:func:`~photolib.adjustment.largest_ray_angles`).
    """
    photos = list(photos)
    xy = image_observations(xy, len(photos))
    return largest_ray_angles(ray_directions(photos, xy))[0]


def closest_point_to_rays(photos: Sequence[Photo], xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`ray_intersection` without checks: the points (N, 3) and the mask of parallel rays (N,).

    ``photos`` and ``xy`` (N, n, 2) must be checked already; the points with parallel rays are NaN.
    """
    zero = np.zeros(xy.shape[0])
    s00, s01, s02, s11, s12, s22, b0, b1, b2 = (zero.copy() for _ in range(9))
    for k, p in enumerate(photos):
        d = image_ray(p, xy[:, k])
        dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
        cx, cy, cz = p.centre
        # (I - d d^T) and its product with the centre
        p00, p01, p02 = 1 - dx * dx, -dx * dy, -dx * dz
        p11, p12, p22 = 1 - dy * dy, -dy * dz, 1 - dz * dz
        s00 += p00
        s01 += p01
        s02 += p02
        s11 += p11
        s12 += p12
        s22 += p22
        b0 += p00 * cx + p01 * cy + p02 * cz
        b1 += p01 * cx + p11 * cy + p12 * cz
        b2 += p02 * cx + p12 * cy + p22 * cz
    return solve_symmetric_3x3(s00, s01, s02, s11, s12, s22, b0, b1, b2)


def ray_intersection(photos: Iterable[Photo], xy: npt.ArrayLike) -> np.ndarray:
    """Linear intersection: the point closest (least squares) to all image rays.

    Minimises the sum of squared perpendicular distances to the rays
    C_k + t d_k, i.e. solves  sum_k (I - d_k d_k^T) X = sum_k (I - d_k d_k^T) C_k.
    For two rays this is the midpoint of their common perpendicular.  Valid for any
    number of photos and any orientation, so it is the initial value wherever the
    parallax equation does not apply.

    Parameters
    ----------
    photos : sequence of Photo, length n >= 2
    xy : array_like, shape (N, n, 2) or (n, 2)
        Image coordinates, mm.

    Returns
    -------
    ground : ndarray, shape (N, 3)
        m.

    Raises
    ------
    ParallelRaysError
        If the rays of a point are parallel (the system is singular).

    Examples
    --------
    Two rays of photos 100 m apart, both through the ground point (50, 0, 0):

    >>> from photolib.orientation import Camera
    >>> cam = Camera(0, 0, 100.0)
    >>> a, b = Photo(cam, 0, 0, 0, 0, 0, 1000, unit="deg"), Photo(cam, 0, 0, 0, 100, 0, 1000, unit="deg")
    >>> print(ray_intersection([a, b], [[5.0, 0.0], [-5.0, 0.0]]).round(6) + 0.0)
    [[50.  0.  0.]]
    """
    photos = intersection_photos(photos)
    X, bad = closest_point_to_rays(photos, image_observations(xy, len(photos)))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ParallelRaysError(f"{int(bad.sum())} point(s) have parallel rays (index {i}); they do not intersect")
    return X
