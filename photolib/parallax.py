"""The lecture's initial values of a space intersection: the parallax equation and inverse collinearity.

For two near-vertical photos of a strip along the image x axis, the x-parallax Px = x' - x'' of a
point gives its height, Z_A0 = (Z01 + Z02)/2 - B f / Px with the air base
B = sqrt((X01 - X02)^2 + (Y01 - Y02)^2); inverse collinearity on the first photo at that height
gives X_A0, Y_A0 (:func:`parallax_initial_values`). :func:`parallax_applicable` says whether a pair
has that geometry; :func:`photolib.intersection.collinearity_intersection` falls back to the linear
:func:`photolib.rays.ray_intersection` where it has not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .collinearity import inverse_collinearity
from .errors import InputError, ZeroParallaxError
from .orientation import Photo

__all__ = [
    "MIN_PARALLAX_MM",
    "ParallaxInitialValues",
    "parallax_applicable",
    "parallax_height",
    "parallax_initial_values",
]

#: x-parallaxes smaller in magnitude than this (mm) give no height.
MIN_PARALLAX_MM = 1e-3


@dataclass
class ParallaxInitialValues:
    """Initial values from the parallax equation and inverse collinearity.

    Attributes
    ----------
    Px : ndarray, shape (N,)
        x-parallax x' - x'', mm.
    B : float
        Air base sqrt((X01 - X02)^2 + (Y01 - Y02)^2), m.
    Z : ndarray, shape (N,)
        Z_A0 = (Z01 + Z02)/2 - B f / Px, m.
    ground : ndarray, shape (N, 3)
        (X_A0, Y_A0, Z_A0) with X, Y from inverse collinearity on the first photo, m.
    """

    Px: np.ndarray
    B: float
    Z: np.ndarray
    ground: np.ndarray


def parallax_applicable(
    photo1: Photo, photo2: Photo, *, max_tilt_deg: float = 10.0, max_base_angle_deg: float = 15.0
) -> bool:
    """Whether the parallax equation gives sensible initial values for this pair.

    The equation assumes near-vertical photos whose image x axes run along the air base,
    with the second photo in the +x direction of the first.

    Parameters
    ----------
    photo1, photo2 : Photo
    max_tilt_deg : float
        Largest tilt (angle of the optical axis from the vertical) accepted.
    max_base_angle_deg : float
        Largest angle between the base (seen in either image) and that image's +x axis.

    Returns
    -------
    bool
    """
    base = photo2.centre - photo1.centre
    for p, b in ((photo1, base), (photo2, base)):
        tilt = np.degrees(np.arccos(np.clip(abs(p.M[2, 2]), 0, 1)))
        bi = p.M @ b
        if tilt > max_tilt_deg or np.hypot(bi[0], bi[1]) == 0:
            return False
        if abs(np.degrees(np.arctan2(bi[1], bi[0]))) > max_base_angle_deg:
            return False
    return True


def parallax_height(photo1: Photo, photo2: Photo, Px: np.ndarray) -> tuple[float, np.ndarray]:
    """The air base B (m) and the heights Z_A0 = (Z01 + Z02)/2 - B f / Px (m) of x-parallaxes ``Px`` (mm)."""
    B = float(np.hypot(photo1.X0 - photo2.X0, photo1.Y0 - photo2.Y0))
    return B, (photo1.Z0 + photo2.Z0) / 2 - B * photo1.camera.f / Px


def parallax_initial_values(
    photo1: Photo,
    photo2: Photo,
    xy1: npt.ArrayLike,
    xy2: npt.ArrayLike,
    *,
    min_parallax_mm: float = MIN_PARALLAX_MM,
) -> ParallaxInitialValues:
    """The lecture's initial values: Z from the parallax equation, X and Y by inverse collinearity.

    Z_A0 = (Z01 + Z02)/2 - B f / Px,  B = sqrt((X01 - X02)^2 + (Y01 - Y02)^2),  Px = x' - x''.

    Parameters
    ----------
    photo1, photo2 : Photo
        Left and right photo of the pair (photo 2 in the +x direction of photo 1).
    xy1, xy2 : array_like, shape (N, 2) or (2,)
        Image coordinates in photo 1 and photo 2, mm.
    min_parallax_mm : float
        Parallaxes smaller in magnitude than this raise :class:`ZeroParallaxError`.

    Returns
    -------
    ParallaxInitialValues

    Raises
    ------
    ZeroParallaxError
        If |Px| < ``min_parallax_mm`` for some point.
    BehindCameraError
        If the parallax gives a height above the camera (photos in the wrong order).

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> p1 = Photo(cam, 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> p2 = Photo(cam, 3.5, 2, 4.7, 1966, 904, 1590, unit="deg")
    >>> iv = parallax_initial_values(p1, p2, [29.5181, 51.43756], [-65.8298, 50.25667])
    >>> print(f"Px = {iv.Px[0]:.4f} mm, B = {iv.B:.4f} m, Z = {iv.Z[0]:.3f} m")
    Px = 95.3479 mm, B = 853.0346 m, Z = 233.872 m
    """
    xy1 = np.atleast_2d(np.asarray(xy1, dtype=float))
    xy2 = np.atleast_2d(np.asarray(xy2, dtype=float))
    if xy1.shape != xy2.shape or xy1.shape[-1] != 2:
        raise InputError(f"xy1 and xy2 must both have shape (N, 2), got {xy1.shape} and {xy2.shape}")
    Px = xy1[:, 0] - xy2[:, 0]
    small = np.abs(Px) < min_parallax_mm
    if np.any(small):
        i = int(np.flatnonzero(small)[0])
        raise ZeroParallaxError(
            f"{int(small.sum())} point(s) have (nearly) zero x-parallax (Px = {Px[i]:.3g} mm at index {i}); "
            "the parallax equation needs |Px| > 0 -- use a linear initial value instead (initial='linear')"
        )
    B, Z = parallax_height(photo1, photo2, Px)
    ground = inverse_collinearity(photo1, xy1, Z)
    return ParallaxInitialValues(Px=Px, B=B, Z=Z, ground=ground)
