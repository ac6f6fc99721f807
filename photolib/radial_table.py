"""Radial distortion from a film camera's calibration report: a table of distortion against radius.

The classic aerial case.  A calibration certificate (USGS, or the manufacturer's for a Wild RC, Zeiss
RMK or Leica RC30 lens) lists the radial distortion Δr in micrometres at radial distances r in
millimetres from the principal point, e.g. every 10 or 20 mm out to the frame's corners; Δr > 0
moves a point outwards.  :class:`RadialTable` interpolates the table with a **natural cubic spline**
through (0, 0) and the tabulated points (second derivative 0 at both ends: at r = 0 that is what an
odd function Δr(r) = a1 r + a3 r^3 + ... has), and continues it **linearly** beyond the last radius
with the end slope, which keeps Δr twice continuously differentiable there.  Smooth derivatives
matter: the Jacobian of Newton's inverse is built from Δr'(r).

As a lens model (see :mod:`photolib.distortion`) the table gives the distorted radius of an ideal
one, r_d = r + Δr(r), i.e. (x_d, y_d) = s(r) (x, y) with s = 1 + Δr(r) / r, r = f sqrt(x^2 + y^2) mm
for normalised (x, y).  A report's Δr is measured minus ideal radius at the measured one; the
difference to evaluating it at the ideal one is Δr Δr'(r), below 0.01 µm for Δr of a few µm, far
below the measuring precision.  The distortion is centred on the camera's principal point (x0, y0).

Examples
--------
A made-up table of the size of a calibrated 153 mm aerial lens (|Δr| <= 4 µm):

>>> from photolib.orientation import Camera
>>> from photolib.sensor import Sensor
>>> lens = RadialTable(Camera(0.002, -0.004, 153.124), Sensor(11500, 11500, 0.02),
...                    radius_mm=(20, 40, 60, 80, 100, 120, 140, 160),
...                    distortion_um=(1.0, 2.4, 3.1, 2.2, 0.3, -1.9, -3.8, -3.5))
>>> round(float(lens.distortion_at(50.0)), 3)      # µm at r = 50 mm, between the tabulated 2.4 and 3.1
2.92
>>> row, col = lens.photo_to_pixel(60.002, -0.004)    # the ideal point 60 mm right of the principal point
>>> round((col - 5749.5) * 0.02 - 0.002 - 60, 6)      # is imaged 3.1 µm further out, mm
0.0031
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from ._generated import distortion as _gen
from .distortion import LensKind, LensModel
from .errors import InputError

__all__ = ["RadialTable", "natural_spline"]


def natural_spline(knots: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Natural cubic spline coefficients through (knots, values), continued linearly beyond the last knot.

    Parameters
    ----------
    knots : ndarray, shape (n + 1,)
        Strictly increasing abscissae, n >= 1.
    values : ndarray, shape (n + 1,)

    Returns
    -------
    ndarray, shape (n + 1, 4)
        Row i holds (a, b, c, d) of v(t) = a + b t + c t^2 + d t^3, t = u - knots[i], on
        [knots[i], knots[i + 1]); the last row is the linear continuation (c = d = 0).

    Examples
    --------
    >>> natural_spline(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 0.0]))
    array([[ 0. ,  1.5,  0. , -0.5],
           [ 1. ,  0. , -1.5,  0.5],
           [ 0. , -1.5,  0. ,  0. ]])
    """
    h = np.diff(knots)
    n = h.size
    M = np.zeros(n + 1)  # second derivatives; 0 at both ends (natural)
    if n > 1:
        A = np.diag(2.0 * (h[:-1] + h[1:])) + np.diag(h[1:-1], 1) + np.diag(h[1:-1], -1)
        slopes = np.diff(values) / h
        M[1:-1] = np.linalg.solve(A, 6.0 * np.diff(slopes))
    out = np.zeros((n + 1, 4))
    out[:n, 0] = values[:-1]
    out[:n, 1] = np.diff(values) / h - h * (2.0 * M[:-1] + M[1:]) / 6.0
    out[:n, 2] = M[:-1] / 2.0
    out[:n, 3] = np.diff(M) / (6.0 * h)
    out[n, 0] = values[-1]
    out[n, 1] = out[n - 1, 1] + 2 * out[n - 1, 2] * h[-1] + 3 * out[n - 1, 3] * h[-1] ** 2
    return out


@dataclass(frozen=True)
class RadialTable(LensModel):
    """Radial distortion interpolated in a calibration report's table (natural cubic spline).

    Parameters
    ----------
    camera : Camera
        The calibrated camera (x0, y0 and the calibrated focal length f, mm).
    sensor : Sensor
        The pixel grid (of a scan: with its fiducial transformation).
    radius_mm : sequence of float
        Radial distances from the principal point, mm, strictly increasing, > 0 (a leading 0 with
        distortion 0 may be given; the spline always passes through (0, 0)).
    distortion_um : sequence of float
        Radial distortion Δr at those radii, µm (> 0 outwards).

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> from photolib.sensor import Sensor
    >>> lens = RadialTable(Camera(0, 0, 152.0), Sensor(9000, 9000, 0.025), radius_mm=(50, 100), distortion_um=(2, -1))
    >>> lens.to_dict()
    {'model': 'radial_table', 'radius_mm': [50.0, 100.0], 'distortion_um': [2.0, -1.0]}
    """

    radius_mm: tuple = ()
    distortion_um: tuple = ()
    spline: np.ndarray = field(init=False, repr=False, compare=False)

    kind: ClassVar[LensKind] = LensKind.RADIAL_TABLE

    def _validate(self, what: str) -> None:
        r, d = _table(self.radius_mm, self.distortion_um, what)
        object.__setattr__(self, "radius_mm", tuple(r.tolist()))
        object.__setattr__(self, "distortion_um", tuple(d.tolist()))
        f = self.camera.f
        knots = np.concatenate([[0.0], r]) / f  # normalised radius
        values = np.concatenate([[0.0], d]) / 1000.0 / f  # normalised distortion
        S = natural_spline(knots, values)
        S = np.column_stack([knots, S])  # (knot, a, b, c, d)
        S.setflags(write=False)
        object.__setattr__(self, "spline", S)

    @property
    def coefficients(self) -> dict[str, list[float]]:
        """The table: ``{"radius_mm": [...], "distortion_um": [...]}``."""
        return {"radius_mm": list(self.radius_mm), "distortion_um": list(self.distortion_um)}

    def _evaluate(self, rho: np.ndarray) -> tuple[np.ndarray, ...]:
        """delta(rho), delta'(rho), s = 1 + delta / rho and q = s'(rho) / rho at normalised radii rho >= 0."""
        S = self.spline
        i = np.clip(np.searchsorted(S[:, 0], rho, side="right") - 1, 0, S.shape[0] - 1)
        k, a, b, c, d = (S[i, j] for j in range(5))
        t = rho - k
        delta = a + t * (b + t * (c + t * d))
        ddelta = b + t * (2.0 * c + 3.0 * d * t)
        first = i == 0  # a = c = 0 there: delta / rho = b + d rho^2, q = 2 d exactly
        rs = np.where(first, 1.0, rho)
        s = 1.0 + np.where(first, b + d * rho * rho, delta / rs)
        q = np.where(first, 2.0 * d, (ddelta * rs - delta) / rs**3)
        return delta, ddelta, s, q

    def distortion_at(self, r_mm: npt.ArrayLike) -> np.ndarray:
        """The interpolated radial distortion Δr, µm, at radial distances r (mm) from the principal point."""
        r = np.asarray(r_mm, dtype=float)
        if not (np.isfinite(r).all() and (r >= 0).all()):
            raise InputError("radial distances must be finite and >= 0 (mm)")
        return self._evaluate(r / self.camera.f)[0] * self.camera.f * 1000.0

    def distort_arrays(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x_d, y_d) = s(r) (x, y) at ideal normalised (x, y)."""
        s = self._evaluate(np.hypot(x, y))[2]
        return s * x, s * y

    def distort_with_partials(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
        """(x_d, y_d) and d(x_d, y_d)/d(x, y) (the generated :func:`radial_scale_jacobian`)."""
        _, _, s, q = self._evaluate(np.hypot(x, y))
        return _gen.radial_scale_jacobian(x, y, s, q)

    def radial_profile(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """r_d = r + delta(r) and dr_d/dr = 1 + delta'(r), normalised."""
        delta, ddelta, _, _ = self._evaluate(r)
        return r + delta, 1.0 + ddelta


def _table(radius: object, distortion: object, what: str) -> tuple[np.ndarray, np.ndarray]:
    """The table as float arrays without a leading (0, 0), checked."""
    try:
        r = np.asarray(radius, dtype=float).ravel()
        d = np.asarray(distortion, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"{what}: radius_mm and distortion_um must be sequences of numbers") from None
    if r.size != d.size:
        raise InputError(f"{what}: radius_mm has {r.size} values but distortion_um has {d.size}; give one per radius")
    if not (np.isfinite(r).all() and np.isfinite(d).all()):
        raise InputError(f"{what}: the distortion table contains NaN or infinite values")
    if r.size and r[0] == 0:
        if d[0] != 0:
            raise InputError(f"{what}: the distortion at radius 0 must be 0, got {d[0]} µm")
        r, d = r[1:], d[1:]
    if r.size == 0:
        raise InputError(f"{what}: the distortion table needs at least one radius > 0")
    if not (r[0] > 0 and np.all(np.diff(r) > 0)):
        raise InputError(f"{what}: radius_mm must be positive and strictly increasing, got {r.tolist()}")
    if np.any(np.abs(d) / 1000.0 >= 0.1 * r):
        raise InputError(
            f"{what}: a distortion of {float(np.max(np.abs(d))):g} µm is implausibly large for its radius: give Δr in "
            "µm (e.g. 4.2) and r in mm"
        )
    return r, d
