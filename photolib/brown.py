"""Brown-Conrady lens distortion (radial k1, k2, k3 and tangential p1, p2) and OpenSfM's camera files.

The model of OpenCV's ``calib3d`` (distortion vector (k1, k2, p1, p2, k3)), of OpenSfM's and
OpenDroneMap's ``"brown"`` cameras, of orthority's ``BrownCamera`` and of the DJI XMP calibration,
in normalised image coordinates (x, y) (OpenCV's form, y down; see :mod:`photolib.distortion`):

    x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
    y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y,     r^2 = x^2 + y^2.

OpenSfM's ``"perspective"`` camera is its radial part with k1, k2 only (:class:`Perspective`).

OpenSfM's camera entries give lengths *normalised by the larger image side* s = max(W, H):
``focal_x`` (= ``focal_y``), ``c_x``, ``c_y`` (the principal point's offset from the image centre,
y down).  In pixels f_px = focal s and the principal point is at column (W - 1)/2 + c_x s,
row (H - 1)/2 + c_y s (OpenSfM's ``geometry`` documentation), so in photo coordinates, with pixels
of p mm,

    f = focal s p,     x0 = c_x s p,     y0 = -c_y s p      (mm, y up).

:func:`from_opensfm` and :func:`to_opensfm` convert both ways (exactly, to float precision).

Examples
--------
>>> cam = from_opensfm({"projection_type": "brown", "focal_x": 0.6665, "focal_y": 0.6665, "c_x": 0.0,
...                     "c_y": 0.0, "k1": -0.264, "k2": 0.102, "k3": -0.026, "p1": 0.0, "p2": 0.0}, 1368, 912)
>>> round(cam.focal_px, 6)                              # focal x max(W, H)
911.772
>>> to_opensfm(cam)["focal_x"]                          # back, to float precision
0.6665
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._checks import choice, json_number, positive_int, positive_number
from ._generated import distortion as _gen
from .camera_matrix import NOMINAL_PIXEL_SIZE_MM
from .distortion import LensKind, LensModel
from .errors import InputError
from .orientation import Camera
from .sensor import Sensor

__all__ = ["BrownConrady", "Perspective", "from_opensfm", "to_opensfm", "OPENSFM_KEYS"]

#: The keys of OpenSfM's camera entries (besides ``projection_type``, ``width``, ``height``) per projection.
OPENSFM_KEYS = {
    "brown": ("focal_x", "focal_y", "c_x", "c_y", "k1", "k2", "k3", "p1", "p2"),
    "perspective": ("focal", "k1", "k2"),
}


@dataclass(frozen=True)
class BrownConrady(LensModel):
    """Brown-Conrady distortion: radial k1, k2, k3 and tangential (decentring) p1, p2.

    Parameters
    ----------
    camera : Camera
        The ideal camera (x0, y0, f in mm); the distortion is centred on its principal point.
    sensor : Sensor
        The pixel grid.
    k1, k2, k3 : float
        Radial coefficients (OpenCV's normalised form: unitless, per r^2, r^4, r^6).
    p1, p2 : float
        Tangential coefficients, OpenCV's (and OpenSfM's) sign convention with y down.

    Examples
    --------
    >>> lens = BrownConrady(Camera(0, 0, 10.0), Sensor(1000, 800, 0.01), k1=-0.2, p1=0.001)
    >>> [round(float(v), 6) for v in lens.distort(0.3, -0.2)]
    [0.29208, -0.19459]
    >>> lens.to_opencv()[1]                              # OpenCV's distortion vector (k1, k2, p1, p2, k3)
    array([-0.2  ,  0.   ,  0.001,  0.   ,  0.   ])
    """

    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    p1: float = 0.0
    p2: float = 0.0

    kind: ClassVar[LensKind] = LensKind.BROWN
    COEFFICIENTS: ClassVar[tuple[str, ...]] = ("k1", "k2", "p1", "p2", "k3")
    OPENCV_ORDER: ClassVar[tuple[str, ...]] = ("k1", "k2", "p1", "p2", "k3")
    OPENCV_SIZES: ClassVar[tuple[int, ...]] = (4, 5)

    def distort_arrays(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x_d, y_d) at ideal normalised (x, y) (the generated :func:`brown_distort`)."""
        return _gen.brown_distort(x, y, self.k1, self.k2, self.k3, self.p1, self.p2)

    def distort_with_partials(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
        """(x_d, y_d) and d(x_d, y_d)/d(x, y) (the generated :func:`brown_jacobian`)."""
        return _gen.brown_jacobian(x, y, self.k1, self.k2, self.k3, self.p1, self.p2)

    def radial_profile(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """r_d = r (1 + k1 r^2 + k2 r^4 + k3 r^6) and dr_d/dr."""
        return _gen.brown_radial(r, self.k1, self.k2, self.k3)


@dataclass(frozen=True)
class Perspective(BrownConrady):
    """OpenSfM's ``"perspective"`` camera: the radial k1, k2 of :class:`BrownConrady`, no k3, p1, p2.

    Examples
    --------
    >>> Perspective(Camera(0, 0, 10.0), Sensor(1000, 800, 0.01), k1=-0.1, k2=0.01).coefficients
    {'k1': -0.1, 'k2': 0.01}
    """

    kind: ClassVar[LensKind] = LensKind.PERSPECTIVE
    COEFFICIENTS: ClassVar[tuple[str, ...]] = ("k1", "k2")

    def _validate(self, what: str) -> None:
        extra = {k: getattr(self, k) for k in ("k3", "p1", "p2") if getattr(self, k) != 0}
        if extra:
            raise InputError(f"{what}: the perspective form has k1 and k2 only, got {extra}; use BrownConrady")


def from_opensfm(
    camera: dict, width_px: int, height_px: int, *, pixel_size: float | None = None, name: str = "camera"
) -> BrownConrady:
    """The lens model of an OpenSfM (OpenDroneMap) camera entry, ``"brown"`` or ``"perspective"``.

    Parameters
    ----------
    camera : dict
        An entry of ``reconstruction.json``'s ``"cameras"`` (or of ``cameras.json``):
        ``projection_type`` and the keys of :data:`OPENSFM_KEYS`, lengths normalised by the
        larger image side; ``width``, ``height`` if present must have the image's aspect.
    width_px, height_px : int
        Size of the images, pixels.
    pixel_size : float, optional
        Pixel side, mm: the camera's real one where known (EXIF, a camera table). Without it, the
        stated nominal :data:`~photolib.camera_matrix.NOMINAL_PIXEL_SIZE_MM`; the rays do not depend on it.
    name : str
        The camera's name.

    Returns
    -------
    BrownConrady or Perspective
        Camera f = focal s p, x0 = c_x s p, y0 = -c_y s p (mm) with s = max(W, H).

    Raises
    ------
    InputError
        An unknown projection, a missing or non-numeric key, focal_x != focal_y (photolib's
        cameras have square pixels), or an image size of another aspect than the entry's.

    Examples
    --------
    >>> lens = from_opensfm({"projection_type": "perspective", "focal": 0.85, "k1": -0.05, "k2": 0.01}, 4000, 3000,
    ...                     pixel_size=0.00155)
    >>> lens.camera
    Camera(x0=0.0, y0=0.0, f=5.27, name='camera')
    """
    if not isinstance(camera, dict):
        raise InputError(f"an OpenSfM camera must be a dict (an entry of 'cameras'), got {type(camera).__name__}")
    where = f"OpenSfM camera {name!r}"
    proj = choice(camera.get("projection_type"), f"{where}: projection_type", tuple(OPENSFM_KEYS))
    W = positive_int(width_px, "width_px", unit="pixels")
    H = positive_int(height_px, "height_px", unit="pixels")
    missing = [k for k in OPENSFM_KEYS[proj] if k not in camera]
    if missing:
        raise InputError(f"{where}: missing key(s) {', '.join(missing)} of the {proj!r} projection")
    v = {k: json_number(camera[k], f"{where}.{k}") for k in OPENSFM_KEYS[proj]}
    if "width" in camera and "height" in camera:
        w, h = json_number(camera["width"], f"{where}.width"), json_number(camera["height"], f"{where}.height")
        if abs(w * H - h * W) > 1e-9 * w * H:
            raise InputError(f"{where} is for {w:g} x {h:g} px images, which have another aspect than {W} x {H}")
    if proj == "perspective":
        v.update(focal_x=v["focal"], focal_y=v["focal"], c_x=0.0, c_y=0.0)
    if v["focal_x"] != v["focal_y"]:
        raise InputError(
            f"{where}: focal_x = {v['focal_x']} and focal_y = {v['focal_y']} differ; photolib's cameras have one "
            "focal length (square pixels)"
        )
    s = max(W, H)
    p = NOMINAL_PIXEL_SIZE_MM if pixel_size is None else positive_number(pixel_size, "pixel_size", unit="mm")
    unit = s * p  # mm per OpenSfM unit; to_opensfm divides by the same product
    cam = Camera(v["c_x"] * unit, 0.0 - v["c_y"] * unit, v["focal_x"] * unit, name=name)
    sensor = Sensor(W, H, p, name=name)
    coefs = {k: v[k] for k in ("k1", "k2", "k3", "p1", "p2") if k in v}
    return (Perspective if proj == "perspective" else BrownConrady)(cam, sensor, **coefs)


def to_opensfm(lens: BrownConrady) -> dict:
    """The OpenSfM camera entry of a Brown-Conrady (or perspective) model, inverse of :func:`from_opensfm`.

    Parameters
    ----------
    lens : BrownConrady or Perspective
        With a nominal sensor (no fiducials); a :class:`Perspective` needs x0 = y0 = 0.

    Returns
    -------
    dict
        ``projection_type``, ``width``, ``height`` and the keys of :data:`OPENSFM_KEYS`,
        lengths normalised by the larger image side.
    """
    if not isinstance(lens, BrownConrady):
        raise InputError(f"to_opensfm needs a BrownConrady or Perspective model, got {type(lens).__name__}")
    if lens.sensor.fiducials is not None:
        raise InputError("to_opensfm: the camera's sensor has a fiducial transformation, which OpenSfM cannot hold")
    W, H = lens.width_px, lens.height_px
    unit = max(W, H) * lens.pixel_size
    c = lens.camera
    out = {"projection_type": lens.kind.value, "width": W, "height": H}
    if lens.kind == LensKind.PERSPECTIVE:
        if c.x0 != 0 or c.y0 != 0:
            raise InputError(f"to_opensfm: the perspective form has its principal point at the centre, got {c}")
        return {**out, "focal": c.f / unit, "k1": lens.k1, "k2": lens.k2}
    out.update(focal_x=c.f / unit, focal_y=c.f / unit, c_x=c.x0 / unit, c_y=0.0 - c.y0 / unit)
    return {**out, **{k: lens.coefficients[k] for k in ("k1", "k2", "k3", "p1", "p2")}}
