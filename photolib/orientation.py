"""Interior and exterior orientation of a photo.

:class:`Camera` holds the interior orientation (principal point and focal length,
millimetres); :class:`Photo` holds a camera and the exterior orientation (three
rotation angles and the perspective centre in ground metres).  Both validate their
input on construction, so the formulas downstream never see a NaN or a zero focal
length.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._checks import finite_number, instance_of
from .errors import InputError
from .plausibility import focal_length
from .rotation import angle_unit, rotation_matrix, to_radians

__all__ = ["Camera", "Photo"]


@dataclass(frozen=True)
class Camera:
    """Interior orientation of a metric camera.

    Parameters
    ----------
    x0, y0 : float
        Principal point in the fiducial (image) frame, mm.
    f : float
        Focal length (principal distance), mm, positive.
    name : str, optional
        A label used in messages.

    Raises
    ------
    InputError
        A value that is not a finite real number (NaN, infinity, text such as ``"152"``, True/False),
        or f <= 0.

    Warns
    -----
    PlausibilityWarning
        f below 1 mm (:data:`photolib.plausibility.MIN_FOCAL_MM`): it looks like metres (0.152 for
        152 mm). Drone lenses (3-9 mm) and metric cameras never warn.

    Examples
    --------
    >>> Camera(x0=0.008, y0=-0.012, f=152.14)
    Camera(x0=0.008, y0=-0.012, f=152.14, name='camera')
    """

    x0: float
    y0: float
    f: float
    name: str = "camera"

    def __post_init__(self) -> None:
        what = f"camera {self.name!r}"
        for key in ("x0", "y0", "f"):
            object.__setattr__(self, key, finite_number(getattr(self, key), key, what=what, unit="mm", text=False))
        if self.f <= 0:
            raise InputError(
                f"{what}: focal length f must be positive (mm), got {self.f}; "
                "photolib uses f > 0 and writes the image vector as (x - x0, y - y0, -f)"
            )
        focal_length(self.f, what=what, stacklevel=3)  # a PlausibilityWarning below 1 mm (metres?)


@dataclass(frozen=True)
class Photo:
    """A photo: its camera and its exterior orientation.

    Parameters
    ----------
    camera : Camera
        Interior orientation.
    omega, phi, kappa : float
        Rotation angles in ``unit`` (M = R3(kappa) R2(phi) R1(omega)).
    X0, Y0, Z0 : float
        Perspective centre in ground coordinates, m.
    unit : {"deg", "rad"}
        Unit of the angles as given. They are stored in radians.
    name : str, optional
        The photo id used in messages and results.

    Attributes
    ----------
    M : ndarray, shape (3, 3)
        Object-to-image rotation matrix.
    R : ndarray, shape (3, 3)
        Image-to-object rotation, ``M.T``.
    centre : ndarray, shape (3,)
        (X0, Y0, Z0) in m.

    Examples
    --------
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> p1 = Photo(cam, 2, 3, 6.1, 1114, 862, 1600, unit="deg", name="1")
    >>> round(float(p1.M[0, 1]), 4)
    0.108
    """

    camera: Camera
    omega: float
    phi: float
    kappa: float
    X0: float
    Y0: float
    Z0: float
    unit: str = "deg"
    name: str = "photo"
    M: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        what = f"photo {self.name!r}"
        instance_of(self.camera, Camera, "camera", what=what)
        for key in ("omega", "phi", "kappa", "X0", "Y0", "Z0"):
            object.__setattr__(self, key, finite_number(getattr(self, key), key, what=what, text=False))
        angle_unit(self.unit, what=what)
        for key in ("omega", "phi", "kappa"):
            object.__setattr__(self, key, float(to_radians(getattr(self, key), self.unit)))
        object.__setattr__(self, "unit", "rad")
        M = rotation_matrix(self.omega, self.phi, self.kappa, unit="rad")
        M.setflags(write=False)
        object.__setattr__(self, "M", M)

    @property
    def R(self) -> np.ndarray:
        """Image-to-object rotation ``M.T``, shape (3, 3)."""
        return self.M.T

    @property
    def centre(self) -> np.ndarray:
        """Perspective centre (X0, Y0, Z0), m, shape (3,)."""
        return np.array([self.X0, self.Y0, self.Z0])

    @property
    def angles_deg(self) -> tuple[float, float, float]:
        """(omega, phi, kappa) in degrees."""
        return tuple(float(np.rad2deg(a)) for a in (self.omega, self.phi, self.kappa))

    def replace(self, **changes: object) -> Photo:
        """A copy with some exterior-orientation values changed (angles in ``unit``, default degrees)."""
        unit = changes.pop("unit", "deg")
        values = dict(
            zip(("omega", "phi", "kappa"), self.angles_deg if unit == "deg" else (self.omega, self.phi, self.kappa))
        )
        values.update(X0=self.X0, Y0=self.Y0, Z0=self.Z0, camera=self.camera, name=self.name)
        values.update(changes)
        return Photo(unit=unit, **values)
