"""Project files: cameras, oriented photos and image observations in JSON.

The format (angles in the unit named by ``units.angles``, image coordinates in mm,
ground coordinates in m; several cameras allowed)::

    {"title": "...", "units": {"image": "mm", "ground": "m", "angles": "deg"},
     "cameras": {"cam": {"x0": 0.008, "y0": -0.012, "f": 152.14}},
     "photos": {"1": {"camera": "cam", "omega": 2, "phi": 3, "kappa": 6.1,
                      "X0": 1114, "Y0": 862, "Z0": 1600}},
     "points": {"1": {"1": [29.5181, 51.43756], "2": [-65.8298, 50.25667]}},
     "control": {"1": [1260.0, 1410.0, 210.0]},
     "crs": "EPSG:32639"}

``points`` maps a point id to its image coordinates per photo id; ``control`` (optional)
maps point ids to known ground coordinates. Unknown keys are ignored so that later
tools can add their own; a missing required key, a non-numeric or non-finite value,
an unknown camera or photo id is a :class:`~photolib.errors.ProjectFileError` that
names the offending entry.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from ._checks import json_number
from .errors import InputError, ProjectFileError
from .orientation import Camera, Photo
from .sensor import Sensor, sensor_from_dict

__all__ = ["Project", "load_project", "parse_project", "EO_KEYS"]

#: The exterior-orientation keys of a photo entry (all six, or none for a photo still to be oriented).
EO_KEYS = ("omega", "phi", "kappa", "X0", "Y0", "Z0")


@dataclass
class Project:
    """A parsed project file.

    Attributes
    ----------
    title : str
    angle_unit : {"deg", "rad"}
        Unit of the angles in the file (photolib keeps them in radians internally).
    cameras : dict of str -> Camera
    photos : dict of str -> Photo
        The oriented photos.
    unoriented : dict of str -> Camera
        Photos given with a camera but no exterior orientation (to be found by space resection).
    points : dict of str -> dict of str -> (float, float)
        Image coordinates (mm) of each point per photo id.
    control : dict of str -> (float, float, float)
        Known ground coordinates (m) of control points.
    crs : str or None
        Coordinate reference system of the ground frame, e.g. "EPSG:32639".
    sensors : dict of str -> Sensor
        The cameras' optional ``"sensor"`` entries (pixel grid of their images),
        parsed into :class:`~photolib.sensor.Sensor` objects; only valid ones.
    sensor_errors : dict of str -> ProjectFileError
        Why a camera's ``"sensor"`` entry could not be used. Such an entry does not
        stop the tools that need no sensor (intersection); :meth:`sensor` raises it.
    raw : dict
        The whole parsed JSON document.
    """

    title: str
    angle_unit: str
    cameras: dict[str, Camera]
    photos: dict[str, Photo]
    points: dict[str, dict[str, tuple[float, float]]]
    control: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    crs: str | None = None
    sensors: dict[str, Sensor] = field(default_factory=dict)
    raw: dict = field(default_factory=dict, repr=False)
    sensor_errors: dict[str, ProjectFileError] = field(default_factory=dict, repr=False)
    unoriented: dict[str, Camera] = field(default_factory=dict)

    def camera(self, photo_id: str) -> Camera:
        """The :class:`~photolib.orientation.Camera` of a photo, oriented or not."""
        if photo_id in self.photos:
            return self.photos[photo_id].camera
        if photo_id in self.unoriented:
            return self.unoriented[photo_id]
        raise ProjectFileError(
            f"no photo {photo_id!r} in the project file "
            f"(photos: {', '.join([*self.photos, *self.unoriented]) or 'none'})"
        )

    def photo(self, photo_id: str) -> Photo:
        """The oriented :class:`~photolib.orientation.Photo` with this id.

        Raises
        ------
        ProjectFileError
            If there is no such photo, or it has no exterior orientation yet.
        """
        if photo_id in self.photos:
            return self.photos[photo_id]
        self.camera(photo_id)  # unknown id: raises
        raise ProjectFileError(
            f"photo {photo_id!r} has no exterior orientation (only a camera); orient it "
            f"first, e.g. by space resection: python -m photolib resect FILE --photo {photo_id}"
        )

    def sensor(self, photo_id: str) -> Sensor:
        """The :class:`~photolib.sensor.Sensor` of the camera that took a photo.

        Raises
        ------
        ProjectFileError
            If the photo is unknown, or its camera has no (valid) ``"sensor"`` entry.
        """
        cid = self.camera(photo_id).name
        if cid in self.sensor_errors:
            raise self.sensor_errors[cid]
        if cid not in self.sensors:
            raise ProjectFileError(
                f'camera {cid!r} of photo {photo_id!r} has no "sensor" entry; add "sensor": '
                f'{{"width_px": W, "height_px": H, "pixel_size": mm}} to cameras["{cid}"]'
            )
        return self.sensors[cid]

    def observations(self, point_id: str) -> tuple[list[str], list[tuple[float, float]]]:
        """The photos and image coordinates of a point: (list of photo ids, list of (x, y))."""
        if point_id not in self.points:
            raise ProjectFileError(f"point {point_id!r} is not in the project file")
        obs = self.points[point_id]
        ids = list(obs)
        return ids, [obs[i] for i in ids]


def _obj(doc: dict, key: str, where: str, required: bool = True) -> dict | None:
    """``doc[key]``, which must be a JSON object; None when it is absent and not ``required``."""
    if key not in doc:
        if required:
            raise ProjectFileError(f"{where}: missing required key {key!r}")
        return None
    val = doc[key]
    if not isinstance(val, dict):
        raise ProjectFileError(f"{where}.{key}: expected an object {{...}}, got {type(val).__name__}")
    return val


def _fields(entry: dict, keys: tuple[str, ...], where: str, hint: str) -> dict[str, float]:
    """The numbers ``entry[key]`` for every key; ``hint`` follows the message of a missing key."""
    vals = {}
    for key in keys:
        if key not in entry:
            raise ProjectFileError(f"{where}: missing required key {key!r} {hint}")
        vals[key] = json_number(entry[key], f"{where}.{key}", error=ProjectFileError)
    return vals


def _vector(value: object, n: int, where: str, expected: str) -> tuple[float, ...]:
    """A JSON list of ``n`` numbers, e.g. image coordinates [x, y]."""
    if not isinstance(value, list) or len(value) != n:
        raise ProjectFileError(f"{where}: expected {expected}, got {json.dumps(value)}")
    return tuple(json_number(v, f"{where}[{i}]", error=ProjectFileError) for i, v in enumerate(value))


def _angle_unit(doc: dict) -> str:
    """Stage 1: the ``units`` entry; returns the unit of the angles."""
    units = _obj(doc, "units", "project")
    angle_unit = units.get("angles")
    if angle_unit not in ("deg", "rad"):
        raise ProjectFileError(f'units.angles must be "deg" or "rad", got {json.dumps(angle_unit)}')
    if units.get("image", "mm") != "mm":
        raise ProjectFileError(
            f'units.image must be "mm" (got {json.dumps(units.get("image"))}); convert image coordinates to millimetres'
        )
    if units.get("ground", "m") != "m":
        raise ProjectFileError(f'units.ground must be "m" (got {json.dumps(units.get("ground"))})')
    return angle_unit


def _cameras(doc: dict) -> tuple[dict[str, Camera], dict[str, Sensor], dict[str, ProjectFileError]]:
    """Stage 2: the cameras, with their sensors and the sensor entries that cannot be used."""
    cameras, sensors, sensor_errors = {}, {}, {}
    for cid, c in _obj(doc, "cameras", "project").items():
        where = f"cameras[{json.dumps(cid)}]"
        if not isinstance(c, dict):
            raise ProjectFileError(f"{where}: expected an object with x0, y0, f")
        vals = _fields(c, ("x0", "y0", "f"), where, "(mm)")
        if vals["f"] <= 0:
            raise ProjectFileError(f"{where}.f: the focal length must be positive (mm), got {c['f']}")
        cameras[cid] = Camera(name=cid, **vals)
        if "sensor" in c:
            try:
                sensors[cid] = sensor_from_dict(c["sensor"], name=cid, where=f"{where}.sensor")
            except ProjectFileError as e:
                sensor_errors[cid] = e
    if not cameras:
        raise ProjectFileError("project: 'cameras' is empty; give at least one camera")
    return cameras, sensors, sensor_errors


def _photos(doc: dict, cameras: dict[str, Camera], angle_unit: str) -> tuple[dict[str, Photo], dict[str, Camera]]:
    """Stage 3: the oriented photos, and the photos given with a camera only (still to be oriented)."""
    photos, unoriented = {}, {}
    hint = f"(give all six of {', '.join(EO_KEYS)}, or none for a photo still to be oriented)"
    for pid, p in _obj(doc, "photos", "project").items():
        where = f"photos[{json.dumps(pid)}]"
        if not isinstance(p, dict):
            raise ProjectFileError(f"{where}: expected an object with camera, omega, phi, kappa, X0, Y0, Z0")
        if "camera" not in p:
            raise ProjectFileError(f"{where}: missing required key 'camera'")
        if p["camera"] not in cameras:
            raise ProjectFileError(
                f"{where}.camera: unknown camera id {json.dumps(p['camera'])} "
                f"(cameras: {', '.join(map(json.dumps, cameras))})"
            )
        if not any(key in p for key in EO_KEYS):  # a photo still to be oriented (space resection)
            unoriented[pid] = cameras[p["camera"]]
            continue
        vals = _fields(p, EO_KEYS, where, hint)
        try:
            photos[pid] = Photo(cameras[p["camera"]], unit=angle_unit, name=pid, **vals)
        except InputError as e:  # pragma: no cover - values were checked above
            raise ProjectFileError(f"{where}: {e}") from None
    return photos, unoriented


def _points(doc: dict, photo_ids: list[str]) -> dict[str, dict[str, tuple[float, float]]]:
    """Stage 4: the image coordinates of each point per photo id (optional entry)."""
    points = {}
    for qid, obs in (_obj(doc, "points", "project", required=False) or {}).items():
        where = f"points[{json.dumps(qid)}]"
        if not isinstance(obs, dict):
            raise ProjectFileError(f"{where}: expected an object {{photo id: [x, y]}}")
        pts = {}
        for pid, xy in obs.items():
            w = f"{where}[{json.dumps(pid)}]"
            if pid not in photo_ids:
                raise ProjectFileError(
                    f"{w}: unknown photo id {json.dumps(pid)} (photos: {', '.join(map(json.dumps, photo_ids))})"
                )
            pts[pid] = _vector(xy, 2, w, "image coordinates [x, y] in mm")
        points[qid] = pts
    return points


def _control(doc: dict) -> dict[str, tuple[float, float, float]]:
    """Stage 5: the ground coordinates of the control points (optional entry)."""
    return {
        qid: _vector(xyz, 3, f"control[{json.dumps(qid)}]", "ground coordinates [X, Y, Z] in m")
        for qid, xyz in (_obj(doc, "control", "project", required=False) or {}).items()
    }


def _crs(doc: dict) -> str | None:
    """Stage 6: the coordinate reference system of the ground frame (optional)."""
    crs = doc.get("crs")
    if crs is not None and not isinstance(crs, str):
        raise ProjectFileError(f'crs: expected a string such as "EPSG:32639", got {json.dumps(crs)}')
    return crs


def parse_project(doc: object) -> Project:
    """Build a :class:`Project` from an already parsed JSON document (a dict).

    The entries are read in stages: units, cameras (with their sensors), photos, points,
    control, crs.

    Raises
    ------
    ProjectFileError
        Naming the first problem found.
    """
    if not isinstance(doc, dict):
        raise ProjectFileError("the project file must hold a JSON object {...} at the top level")
    angle_unit = _angle_unit(doc)
    cameras, sensors, sensor_errors = _cameras(doc)
    photos, unoriented = _photos(doc, cameras, angle_unit)
    return Project(
        title=str(doc.get("title", "")),
        angle_unit=angle_unit,
        cameras=cameras,
        photos=photos,
        points=_points(doc, [*photos, *unoriented]),
        control=_control(doc),
        crs=_crs(doc),
        sensors=sensors,
        raw=doc,
        sensor_errors=sensor_errors,
        unoriented=unoriented,
    )


def load_project(path: str | os.PathLike) -> Project:
    """Read a project file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Project

    Raises
    ------
    ProjectFileError
        If the file is missing, not JSON, or not a valid project (the message says where).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> project = load_project(data_path("lecture5.json"))
    >>> sorted(project.photos)
    ['1', '2']
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProjectFileError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ProjectFileError(f"{path}: cannot read the file ({e.__class__.__name__})") from None
    try:
        doc = json.loads(text, parse_constant=lambda c: float(c))
    except json.JSONDecodeError as e:
        raise ProjectFileError(f"{path}: not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})") from None
    try:
        return parse_project(doc)
    except ProjectFileError as e:
        raise ProjectFileError(f"{path}: {e}") from None
