"""How far an estimated exterior orientation is from a reference one.

:func:`compare_orientation` compares the result of a space resection (:mod:`photolib.resection`), of a
DLT decomposition (:mod:`photolib.dlt_resection`) or any :class:`~photolib.orientation.Photo` with a
reference (true) orientation: the angle differences, the attitude difference as one rotation angle,
the distance of the perspective centres and, at check points, the difference of the projections.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ._checks import coordinates
from .collinearity import collinearity
from .dlt_resection import DltDecomposition
from .errors import InputError
from .orientation import Photo
from .resection import SpaceResection
from .resection_lsq import wrap_angles

__all__ = ["OrientationComparison", "compare_orientation"]


@dataclass
class OrientationComparison:
    """Result of :func:`compare_orientation` (estimated minus reference).

    Attributes
    ----------
    angle_difference_deg : ndarray, shape (3,)
        omega, phi, kappa differences, degrees, each in [-180, 180).
    rotation_angle_deg : float
        Angle of the rotation M_est M_ref^T, degrees: the attitude difference as one number.
    centre_difference : ndarray, shape (3,)
        X0, Y0, Z0 differences, m.
    centre_distance : float
        |centre_difference|, m.
    image_difference : ndarray, shape (K, 2) or None
        Image coordinates of the check points under the estimate minus under the reference, mm.
    image_rms, image_max : float
        RMS (per coordinate) and largest |image difference|, mm (NaN without check points).
    """

    angle_difference_deg: np.ndarray
    rotation_angle_deg: float
    centre_difference: np.ndarray
    centre_distance: float
    image_difference: np.ndarray | None
    image_rms: float
    image_max: float

    @property
    def angle_difference_rad(self) -> np.ndarray:
        """omega, phi, kappa differences, rad."""
        return np.radians(self.angle_difference_deg)


def compare_orientation(
    estimated: Photo | SpaceResection | DltDecomposition,
    reference: Photo | SpaceResection | DltDecomposition,
    *,
    check_points: npt.ArrayLike | None = None,
) -> OrientationComparison:
    """Compare an estimated exterior orientation with a reference (true) one.

    Parameters
    ----------
    estimated, reference : Photo, SpaceResection or DltDecomposition
        Orientations (objects with a ``photo`` are reduced to it; a decomposition keeps its own camera).
    check_points : array_like, shape (K, 3), optional
        Ground points at which to compare the projections, m.

    Returns
    -------
    OrientationComparison

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> cam = Camera(0, 0, 152.0)
    >>> a = Photo(cam, 0.01, 0, 179.99, 1000, 1000, 1500, unit="deg")
    >>> b = Photo(cam, 0, 0, -179.99, 1000.3, 1000, 1500.4, unit="deg")
    >>> c = compare_orientation(a, b, check_points=[[1000, 1000, 100]])
    >>> print(np.round(c.angle_difference_deg, 4), round(c.centre_distance, 3))
    [ 0.01  0.   -0.02] 0.5
    """
    pa, pb = _as_photo(estimated, "estimated"), _as_photo(reference, "reference")
    ang = np.degrees(wrap_angles(np.array([pa.omega - pb.omega, pa.phi - pb.phi, pa.kappa - pb.kappa])))
    Rd = pa.M @ pb.M.T
    rot = math.degrees(math.acos(float(np.clip((np.trace(Rd) - 1) / 2, -1.0, 1.0))))
    dc = pa.centre - pb.centre
    diff, rms, mx = None, float("nan"), float("nan")
    if check_points is not None:
        cp = coordinates(check_points, 3, "check points", rows=True)
        diff = collinearity(pa, cp, check=False) - collinearity(pb, cp, check=False)
        rms = float(np.sqrt(np.mean(diff**2)))
        mx = float(np.hypot(diff[:, 0], diff[:, 1]).max())
    return OrientationComparison(
        angle_difference_deg=ang,
        rotation_angle_deg=rot,
        centre_difference=dc,
        centre_distance=float(np.linalg.norm(dc)),
        image_difference=diff,
        image_rms=rms,
        image_max=mx,
    )


def _as_photo(obj: object, what: str) -> Photo:
    if isinstance(obj, Photo):
        return obj
    if isinstance(obj, DltDecomposition):
        return obj.photo()
    if isinstance(getattr(obj, "photo", None), Photo):
        return obj.photo
    raise InputError(
        f"{what} orientation must be a Photo, a SpaceResection or a DltDecomposition, got {type(obj).__name__}"
    )
