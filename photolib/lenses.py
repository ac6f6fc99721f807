"""The registry of lens models: one name per model kind, and the ``"lens"`` entry of a camera in files.

:data:`LENS_MODELS` maps each :class:`~photolib.distortion.LensKind` value to its class; a program
that takes "a lens model" looks the name up here and never needs to know the classes.  A lens in a
JSON document (a project file's camera, see the proposal in :func:`lens_model_from_dict`) is

    {"model": "brown", "k1": -0.264, "k2": 0.102, "k3": -0.026, "p1": 0.0007, "p2": 0.0003}

with the coefficient names of the model's class (``COEFFICIENTS``; a coefficient left out is 0)
or, for a calibration report's table, ``{"model": "radial_table", "radius_mm": [...],
"distortion_um": [...]}``.  The camera (x0, y0, f) and the sensor come from the camera's other
entries: the lens only adds the distortion.

Examples
--------
>>> from photolib.orientation import Camera
>>> from photolib.sensor import Sensor
>>> lens = lens_model_from_dict({"model": "fisheye", "k1": -0.01}, Camera(0, 0, 1.8), Sensor(1280, 960, 0.003))
>>> type(lens).__name__, lens.to_dict()
('FisheyeModel', {'model': 'fisheye', 'k1': -0.01, 'k2': 0.0, 'k3': 0.0, 'k4': 0.0})
>>> sorted(LENS_MODELS)
['brown', 'fisheye', 'perspective', 'radial_table', 'rational']
"""

from __future__ import annotations

from ._checks import json_number, json_text
from .brown import BrownConrady, Perspective
from .distortion import LensKind, LensModel
from .errors import InputError, ProjectFileError
from .fisheye import FisheyeModel
from .orientation import Camera
from .radial_table import RadialTable
from .rational import RationalModel
from .sensor import Sensor

__all__ = ["LENS_MODELS", "lens_model", "lens_model_from_dict"]

#: Model name (the :class:`~photolib.distortion.LensKind` value) -> class.
LENS_MODELS: dict[str, type[LensModel]] = {
    cls.kind.value: cls for cls in (BrownConrady, Perspective, RationalModel, FisheyeModel, RadialTable)
}

#: The keys of a radial table's entry besides "model".
_TABLE_KEYS = ("radius_mm", "distortion_um")


def lens_model(kind: str | LensKind, camera: Camera, sensor: Sensor, **coefficients: object) -> LensModel:
    """The lens model of a kind, by name.

    Parameters
    ----------
    kind : str or LensKind
        One of :data:`LENS_MODELS`.
    camera : Camera
        The ideal camera, mm.
    sensor : Sensor
        The pixel grid.
    **coefficients
        The model's coefficients (``k1=...``; a table's ``radius_mm``, ``distortion_um``).

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> from photolib.sensor import Sensor
    >>> lens_model("brown", Camera(0, 0, 8.8), Sensor(1368, 912, 0.00965), k1=-0.26).coefficients
    {'k1': -0.26, 'k2': 0.0, 'p1': 0.0, 'p2': 0.0, 'k3': 0.0}
    """
    name = kind.value if isinstance(kind, LensKind) else kind
    if name not in LENS_MODELS:
        raise InputError(f"lens model must be one of {', '.join(map(repr, LENS_MODELS))}; got {json_text(kind)}")
    cls = LENS_MODELS[name]
    known = _TABLE_KEYS if cls is RadialTable else cls.COEFFICIENTS
    unknown = sorted(set(coefficients) - set(known))
    if unknown:
        raise InputError(
            f"a {name} lens has the coefficients {', '.join(known)}; got unknown {', '.join(map(repr, unknown))}"
        )
    return cls(camera, sensor, **coefficients)


def lens_model_from_dict(doc: object, camera: Camera, sensor: Sensor, *, where: str | None = None) -> LensModel:
    """Build a lens model from its JSON entry (see the module's text).

    Suggested place in a project file: ``cameras[id]["lens"]``, beside ``x0``, ``y0``, ``f`` and
    ``"sensor"``.

    Parameters
    ----------
    doc : dict
        ``{"model": name, <coefficient>: number, ...}``.
    camera : Camera
        The camera's ideal interior orientation.
    sensor : Sensor
        Its pixel grid.
    where : str, optional
        The entry's place for messages, e.g. ``cameras["fc6310r"].lens``.

    Returns
    -------
    LensModel

    Raises
    ------
    ProjectFileError
        Naming the key that is missing, unknown or not a number, or the coefficient that is invalid.

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> from photolib.sensor import Sensor
    >>> lens_model_from_dict({"model": "brown", "K1": -0.2}, Camera(0, 0, 8.8), Sensor(1368, 912, 0.00965))
    Traceback (most recent call last):
    ...
    photolib.errors.ProjectFileError: lens: a brown lens has the coefficients k1, k2, p1, p2, k3; got unknown 'K1'
    """
    where = where or "lens"
    if not isinstance(doc, dict):
        raise ProjectFileError(f'{where}: expected an object {{"model": name, ...}}, got {json_text(doc)}')
    if "model" not in doc:
        raise ProjectFileError(f"{where}: missing key 'model' (one of {', '.join(map(repr, LENS_MODELS))})")
    values = {}
    for key, value in doc.items():
        if key == "model":
            continue
        if key in _TABLE_KEYS:
            if not isinstance(value, list):
                raise ProjectFileError(f"{where}.{key}: expected a list of numbers, got {json_text(value)}")
            values[key] = [json_number(v, f"{where}.{key}[{i}]", error=ProjectFileError) for i, v in enumerate(value)]
        else:
            values[key] = json_number(value, f"{where}.{key}", error=ProjectFileError)
    try:
        return lens_model(doc["model"], camera, sensor, **values)
    except InputError as e:
        if isinstance(e, ProjectFileError):
            raise
        raise ProjectFileError(f"{where}: {e}") from None
