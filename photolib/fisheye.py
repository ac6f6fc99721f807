"""OpenCV's fisheye lens model: equidistant projection with an odd polynomial in the field angle (k1..k4).

The model of OpenCV's ``cv2.fisheye`` module (distortion vector (k1, k2, k3, k4)), of OpenSfM's
``"fisheye_opencv"`` camera and of orthority's ``FisheyeCamera``; OpenSfM's ``"fisheye"`` is the
same with k3 = k4 = 0.  In normalised image coordinates (x, y) (OpenCV's form, y down; see
:mod:`photolib.distortion`), with the field angle theta of the ray:

    r = sqrt(x^2 + y^2),   theta = atan(r),
    theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
    (x_d, y_d) = (theta_d / r) (x, y).

A distorted radius is an angle (radians): a fisheye images up to 90 degrees off the axis at a
finite radius, theta_d(pi/2).  Normalised coordinates hold rays in front of the camera only (field
angles below 90 degrees); a distorted point beyond theta_d(89.99 degrees) (or beyond a fold of
theta_d) raises :class:`~photolib.errors.DistortionFoldError` in :meth:`~FisheyeModel.undistort`.

Examples
--------
>>> from photolib.orientation import Camera
>>> from photolib.sensor import Sensor
>>> lens = FisheyeModel(Camera(0, 0, 1.8), Sensor(1280, 960, 0.003), k1=-0.02, k2=0.003)
>>> [round(float(v), 6) for v in lens.distort(1.0, 0.0)]   # 45 degrees: theta_d = 0.7766 rad
[0.776605, 0.0]
>>> round(lens.max_distorted_radius, 4)                   # at 90 degrees (no fold)
1.5218
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._generated import distortion as _gen
from .distortion import LensKind, LensModel

__all__ = ["FisheyeModel", "TINY_RADIUS"]

#: Radii below this (normalised) are evaluated at it: theta_d / r -> 1 there, and the generated
#: formulas divide by r.  The error this makes is below 1e-40 (relative), far below float precision.
TINY_RADIUS = 1e-30


@dataclass(frozen=True)
class FisheyeModel(LensModel):
    """OpenCV's fisheye (equidistant) model with distortion k1..k4 of the field angle.

    Parameters
    ----------
    camera : Camera
        The ideal camera (x0, y0, f in mm); the distortion is centred on its principal point.
        f is the equidistant projection's constant: a distorted radius of theta_d rad is
        f theta_d mm from the principal point.
    sensor : Sensor
        The pixel grid.
    k1, k2, k3, k4 : float
        Coefficients of theta^3, theta^5, theta^7, theta^9 (unitless).

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> from photolib.sensor import Sensor
    >>> FisheyeModel(Camera(0, 0, 1.8), Sensor(1280, 960, 0.003), k1=-0.02).coefficients
    {'k1': -0.02, 'k2': 0.0, 'k3': 0.0, 'k4': 0.0}
    """

    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    k4: float = 0.0

    kind: ClassVar[LensKind] = LensKind.FISHEYE
    COEFFICIENTS: ClassVar[tuple[str, ...]] = ("k1", "k2", "k3", "k4")
    OPENCV_ORDER: ClassVar[tuple[str, ...]] = COEFFICIENTS
    OPENCV_SIZES: ClassVar[tuple[int, ...]] = (4,)

    def distort_arrays(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x_d, y_d) at ideal normalised (x, y) (the generated :func:`fisheye_distort`)."""
        r = np.maximum(np.hypot(x, y), TINY_RADIUS)
        return _gen.fisheye_distort(x, y, r, self.k1, self.k2, self.k3, self.k4)

    def distort_with_partials(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
        """(x_d, y_d) and d(x_d, y_d)/d(x, y) (the generated :func:`fisheye_jacobian`)."""
        r = np.maximum(np.hypot(x, y), TINY_RADIUS)
        return _gen.fisheye_jacobian(x, y, r, self.k1, self.k2, self.k3, self.k4)

    def radial_profile(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """r_d = theta_d(atan r) and dr_d/dr."""
        return _gen.fisheye_radial(r, self.k1, self.k2, self.k3, self.k4)
