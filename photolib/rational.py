"""OpenCV's rational lens-distortion model: radial k1..k6 as a ratio of polynomials, tangential p1, p2.

The full model of OpenCV's ``calib3d`` without the thin-prism (s1..s4) and tilt (tau_x, tau_y)
terms (``cv2.CALIB_RATIONAL_MODEL``; distortion vector (k1, k2, p1, p2, k3, k4, k5, k6); orthority's
``OpenCVCamera`` with those eight), in normalised image coordinates (x, y) (OpenCV's form, y down;
see :mod:`photolib.distortion`):

    x_d = x R + 2 p1 x y + p2 (r^2 + 2 x^2),     y_d = y R + p1 (r^2 + 2 y^2) + 2 p2 x y,
    R = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6),     r^2 = x^2 + y^2.

A denominator that reaches 0 inside the field of view counts as a fold (there the model has a pole).

Examples
--------
>>> from photolib.orientation import Camera
>>> from photolib.sensor import Sensor
>>> lens = RationalModel(Camera(0, 0, 4.0), Sensor(1920, 1080, 0.003), k1=0.2, k4=0.3)
>>> [round(float(v), 6) for v in lens.distort(0.4, 0.2)]
[0.392453, 0.196226]
>>> [round(float(v), 12) for v in lens.undistort(*lens.distort(0.4, 0.2))]
[0.4, 0.2]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._generated import distortion as _gen
from .distortion import LensKind, LensModel

__all__ = ["RationalModel"]


@dataclass(frozen=True)
class RationalModel(LensModel):
    """OpenCV's rational distortion model (k1..k6, p1, p2).

    Parameters
    ----------
    camera : Camera
        The ideal camera (x0, y0, f in mm); the distortion is centred on its principal point.
    sensor : Sensor
        The pixel grid.
    k1, k2, k3 : float
        Numerator coefficients of the radial factor (per r^2, r^4, r^6).
    k4, k5, k6 : float
        Denominator coefficients.
    p1, p2 : float
        Tangential coefficients, OpenCV's sign convention (y down).

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> from photolib.sensor import Sensor
    >>> RationalModel(Camera(0, 0, 4.0), Sensor(1920, 1080, 0.003), k1=0.2, k4=0.3).to_opencv()[1]
    array([0.2, 0. , 0. , 0. , 0. , 0.3, 0. , 0. ])
    """

    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    k4: float = 0.0
    k5: float = 0.0
    k6: float = 0.0
    p1: float = 0.0
    p2: float = 0.0

    kind: ClassVar[LensKind] = LensKind.RATIONAL
    COEFFICIENTS: ClassVar[tuple[str, ...]] = ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6")
    OPENCV_ORDER: ClassVar[tuple[str, ...]] = COEFFICIENTS
    OPENCV_SIZES: ClassVar[tuple[int, ...]] = (8,)

    def _args(self) -> tuple[float, ...]:
        return (self.k1, self.k2, self.k3, self.k4, self.k5, self.k6, self.p1, self.p2)

    def distort_arrays(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x_d, y_d) at ideal normalised (x, y) (the generated :func:`rational_distort`)."""
        return _gen.rational_distort(x, y, *self._args())

    def distort_with_partials(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
        """(x_d, y_d) and d(x_d, y_d)/d(x, y) (the generated :func:`rational_jacobian`)."""
        return _gen.rational_jacobian(x, y, *self._args())

    def radial_profile(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """r_d = r R(r^2) and dr_d/dr."""
        return _gen.rational_radial(r, *self._args()[:6])
