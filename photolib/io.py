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
maps point ids to known ground coordinates. A camera may have a ``"sensor"`` (its pixel grid) and,
beside it, a ``"lens"`` (its distortion, read by :func:`photolib.lenses.lens_model_from_dict`);
:meth:`Project.sensor` then gives the lens model, so that every method maps pixels through it.
With ``"units": {"image": "px"}`` each observation is a pixel position ``[col, row]`` (x-like first,
as OpenSfM, orthority and COLMAP write them; (0, 0) the centre of the top-left pixel) that the
reader converts into ideal photo mm through the camera's lens model or sensor. Unknown keys are ignored so that later
tools can add their own; a missing required key, a non-numeric or non-finite value,
an unknown camera or photo id is a :class:`~photolib.errors.ProjectFileError` that
names the offending entry.

What :func:`load_project` refuses (a :class:`~photolib.errors.ProjectFileError` with a short
message, never another exception): a path that is not a regular file (a directory, a FIFO, a
device such as ``/dev/zero``) or is larger than :data:`MAX_PROJECT_BYTES`, both before reading;
bytes that are not UTF-8; text that is not JSON or is nested too deeply; a key that appears twice
in one object (anywhere: photos, cameras, points, the observations of a point, ...), named with
where it is; a value of the wrong type (a camera id that is a list, a sensor size given as a
string). Numbers too large for a float (e.g. 5000 digits) are read as infinity, which is refused
where a number is needed.

Plausibility of ``"angles": "rad"`` (degrees written into a file that says radians):

- a rotation angle (omega, phi or kappa) with magnitude over 2 pi (:data:`RAD_ANGLE_LIMIT`)
  is refused: no angle needs more than a full turn, so it is taken as degrees, and the message
  suggests ``"angles": "deg"``;
- omega or phi with magnitude over 0.5 rad (about 29 deg, :data:`RAD_TILT_LIMIT`) gives a
  :class:`~photolib.errors.PlausibilityWarning`: the file is read as it says, but a tilt that
  large is unusual for an aerial photo and is what degrees such as 2 or 3 look like in radians.
  kappa may be anything up to a full turn.

A camera's focal length below 1 mm (:data:`photolib.plausibility.MIN_FOCAL_MM`) gives a
:class:`~photolib.errors.PlausibilityWarning` too: it looks like metres (``"f": 0.152`` for 152 mm).
These rules live in :mod:`photolib.plausibility`, shared with the library and the command line.
"""

from __future__ import annotations

import json
import os
import stat
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import plausibility
from ._checks import json_number, json_text, shorten
from .distortion import LensModel, PixelGeometry
from .errors import InputError, PlausibilityWarning, ProjectFileError
from .lenses import lens_model_from_dict
from .orientation import Camera, Photo
from .sensor import Sensor, sensor_from_dict

__all__ = [
    "Project",
    "load_project",
    "parse_project",
    "EO_KEYS",
    "MAX_PROJECT_BYTES",
    "read_project_bytes",
    "pixels_to_photo",
    "RAD_ANGLE_LIMIT",
    "RAD_TILT_LIMIT",
]

#: The exterior-orientation keys of a photo entry (all six, or none for a photo still to be oriented).
EO_KEYS = ("omega", "phi", "kappa", "X0", "Y0", "Z0")

#: The largest project file :func:`load_project` reads, bytes (1 GiB); a larger one is refused unread.
MAX_PROJECT_BYTES = 1 << 30

#: In a file with ``"angles": "rad"``, an angle with a larger magnitude (rad) is refused as degrees
#: (:data:`photolib.plausibility.RAD_ANGLE_LIMIT`).
RAD_ANGLE_LIMIT = plausibility.RAD_ANGLE_LIMIT

#: In a file with ``"angles": "rad"``, omega or phi with a larger magnitude (rad) gives a PlausibilityWarning
#: (:data:`photolib.plausibility.RAD_TILT_LIMIT`).
RAD_TILT_LIMIT = plausibility.RAD_TILT_LIMIT

#: Integers with more digits than this are read as floats (infinity beyond float range), not as Python ints.
_INT_DIGITS = 400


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
    lenses : dict of str -> LensModel
        The cameras' optional ``"lens"`` entries (distortion; they need a ``"sensor"``), parsed by
        :func:`photolib.lenses.lens_model_from_dict`; only valid ones.  :meth:`sensor` gives the
        lens model of such a camera, so that every method maps its pixels through the distortion.
    lens_errors : dict of str -> ProjectFileError
        Why a camera's ``"lens"`` entry could not be used (raised by :meth:`sensor`, or by the
        reader when the file's image coordinates are pixels of that camera).
    image_unit : {"mm", "px"}
        The unit of the file's image coordinates (``units.image``).  ``"px"`` observations are
        [col, row] in :mod:`photolib.sensor`'s array positions; :attr:`points` holds them converted
        to ideal (distortion-free) photo mm through the camera's lens model, or its sensor.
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
    lenses: dict[str, LensModel] = field(default_factory=dict)
    lens_errors: dict[str, ProjectFileError] = field(default_factory=dict, repr=False)
    image_unit: str = "mm"

    def camera(self, photo_id: str) -> Camera:
        """The :class:`~photolib.orientation.Camera` of a photo, oriented or not."""
        if photo_id in self.photos:
            return self.photos[photo_id].camera
        if photo_id in self.unoriented:
            return self.unoriented[photo_id]
        raise ProjectFileError(
            f"no photo {shorten(photo_id)} in the project file "
            f"(photos: {_listing([*self.photos, *self.unoriented], lambda k: str(k)[:40]) or 'none'})"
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

    def sensor(self, photo_id: str) -> PixelGeometry:
        """The pixel geometry of the camera that took a photo: its lens model, else its sensor.

        A camera with a ``"lens"`` entry gives its :class:`~photolib.distortion.LensModel` (pixels
        to ideal photo mm through the distortion, and back); one without gives its
        :class:`~photolib.sensor.Sensor`.  Both are a :class:`~photolib.distortion.PixelGeometry`.

        Raises
        ------
        ProjectFileError
            If the photo is unknown, or its camera has no (valid) ``"sensor"`` entry, or an
            invalid ``"lens"`` entry.
        """
        cid = self.camera(photo_id).name
        if cid in self.lens_errors:
            raise self.lens_errors[cid]
        if cid in self.lenses:
            return self.lenses[cid]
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


def _key(key: object) -> str:
    """A key of the document as it is written in messages: JSON text, shortened."""
    return json_text(key, 40)


def _listing(ids: Iterable[object], show: object = _key, most: int = 8) -> str:
    """The first ``most`` ids, comma-separated, and how many there are in all if more."""
    ids = list(ids)
    text = ", ".join(map(show, ids[:most]))
    return text if len(ids) <= most else f"{text}, ... ({len(ids)} in all)"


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
        raise ProjectFileError(f"{where}: expected {expected}, got {json_text(value)}")
    return tuple(json_number(v, f"{where}[{i}]", error=ProjectFileError) for i, v in enumerate(value))


def _units(doc: dict) -> tuple[str, str]:
    """Stage 1: the ``units`` entry; returns the unit of the angles and that of the image coordinates."""
    units = _obj(doc, "units", "project")
    angle_unit = units.get("angles")
    if angle_unit not in ("deg", "rad"):
        raise ProjectFileError(f'units.angles must be "deg" or "rad", got {json_text(angle_unit)}')
    image_unit = units.get("image", "mm")
    if image_unit not in ("mm", "px"):
        raise ProjectFileError(
            f'units.image must be "mm" or "px" (got {json_text(image_unit)}); give image coordinates in '
            "millimetres, or as pixel positions [col, row]"
        )
    if units.get("ground", "m") != "m":
        raise ProjectFileError(f'units.ground must be "m" (got {json_text(units.get("ground"))})')
    return angle_unit, image_unit


def _lens(c: dict, camera: Camera, sensor: Sensor | ProjectFileError | None, where: str) -> LensModel:
    """A camera's ``"lens"`` entry as a lens model (``sensor``: its sensor, the sensor's error, or None)."""
    if sensor is None:
        raise ProjectFileError(
            f'{where}.lens: a lens needs the camera\'s pixel grid; add "sensor": '
            '{"width_px": W, "height_px": H, "pixel_size": mm} beside it'
        )
    if isinstance(sensor, ProjectFileError):
        raise ProjectFileError(f"{where}.lens: cannot be used without a valid sensor ({sensor})")
    return lens_model_from_dict(c["lens"], camera, sensor, where=f"{where}.lens")


def _cameras(doc: dict) -> tuple[dict[str, Camera], dict[str, Sensor], dict[str, ProjectFileError], dict, dict]:
    """Stage 2: the cameras, with their sensors and lenses, and the entries of those that cannot be used."""
    cameras, sensors, sensor_errors, lenses, lens_errors = {}, {}, {}, {}, {}
    for cid, c in _obj(doc, "cameras", "project").items():
        where = f"cameras[{_key(cid)}]"
        if not isinstance(c, dict):
            raise ProjectFileError(f"{where}: expected an object with x0, y0, f")
        vals = _fields(c, ("x0", "y0", "f"), where, "(mm)")
        if vals["f"] <= 0:
            raise ProjectFileError(f"{where}.f: the focal length must be positive (mm), got {shorten(c['f'])}")
        with plausibility.collect_notes():  # the camera's own note is dropped: the file's names the entry
            cameras[cid] = Camera(name=cid, **vals)
        plausibility.focal_length(vals["f"], what=where)  # into the notes of _parse
        if "sensor" in c:
            try:
                sensors[cid] = sensor_from_dict(c["sensor"], name=cid, where=f"{where}.sensor")
            except ProjectFileError as e:
                sensor_errors[cid] = e
        if "lens" in c:
            try:
                lenses[cid] = _lens(c, cameras[cid], sensors.get(cid, sensor_errors.get(cid)), where)
            except ProjectFileError as e:
                lens_errors[cid] = e
    if not cameras:
        raise ProjectFileError("project: 'cameras' is empty; give at least one camera")
    return cameras, sensors, sensor_errors, lenses, lens_errors


def _plausible_angles(vals: dict[str, float], where: str, angle_unit: str) -> None:
    """The plausibility rule for ``"angles": "rad"`` (module docstring, :func:`photolib.plausibility.radian_angles`):
    refuse > 2 pi, note a large tilt."""
    if angle_unit != "rad":
        return
    plausibility.radian_angles(
        {key: vals[key] for key in ("omega", "phi", "kappa")},
        where,
        declared='as the file says the angles are ("units": {"angles": "rad"})',
        fix='set "angles": "deg"',
        tilt_fix='set "units": {"angles": "deg"}',
        error=ProjectFileError,
    )


def _photo_camera(p: dict, where: str, cameras: dict[str, Camera]) -> Camera:
    """The camera a photo entry names (its ``"camera"`` must be the id of one of ``cameras``)."""
    if "camera" not in p:
        raise ProjectFileError(f"{where}: missing required key 'camera'")
    cid = p["camera"]
    if not isinstance(cid, str) or cid not in cameras:
        raise ProjectFileError(f"{where}.camera: unknown camera id {json_text(cid)} (cameras: {_listing(cameras)})")
    return cameras[cid]


def _photos(doc: dict, cameras: dict[str, Camera], angle_unit: str) -> tuple[dict[str, Photo], dict[str, Camera]]:
    """Stage 3: the oriented photos, and the photos given with a camera only (still to be oriented)."""
    photos, unoriented = {}, {}
    hint = f"(give all six of {', '.join(EO_KEYS)}, or none for a photo still to be oriented)"
    for pid, p in _obj(doc, "photos", "project").items():
        where = f"photos[{_key(pid)}]"
        if not isinstance(p, dict):
            raise ProjectFileError(f"{where}: expected an object with camera, omega, phi, kappa, X0, Y0, Z0")
        camera = _photo_camera(p, where, cameras)
        if not any(key in p for key in EO_KEYS):  # a photo still to be oriented (space resection)
            unoriented[pid] = camera
            continue
        vals = _fields(p, EO_KEYS, where, hint)
        _plausible_angles(vals, where, angle_unit)
        try:
            photos[pid] = Photo(camera, unit=angle_unit, name=pid, **vals)
        except InputError as e:  # pragma: no cover - values were checked above
            raise ProjectFileError(f"{where}: {e}") from None
    return photos, unoriented


def _points(doc: dict, photo_ids: list[str], image_unit: str = "mm") -> dict[str, dict[str, tuple[float, float]]]:
    """Stage 4: the image coordinates of each point per photo id (optional entry), as written in the file."""
    points, known = {}, set(photo_ids)
    expected = "image coordinates [x, y] in mm" if image_unit == "mm" else "a pixel position [col, row]"
    for qid, obs in (_obj(doc, "points", "project", required=False) or {}).items():
        where = f"points[{_key(qid)}]"
        if not isinstance(obs, dict):
            raise ProjectFileError(f"{where}: expected an object {{photo id: [x, y]}}")
        pts = {}
        for pid, xy in obs.items():
            w = f"{where}[{_key(pid)}]"
            if pid not in known:
                raise ProjectFileError(f"{w}: unknown photo id {_key(pid)} (photos: {_listing(photo_ids) or 'none'})")
            pts[pid] = _vector(xy, 2, w, expected)
        points[qid] = pts
    return points


def pixels_to_photo(
    project: Project, photo_id: str, col: np.ndarray, row: np.ndarray, point_ids: Sequence[str] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Ideal photo coordinates (mm) of pixel observations [col, row] in a photo of a project.

    Through the photo's camera's lens model when it has one, else its sensor (:meth:`Project.sensor`):
    how a file with ``"units": {"image": "px"}`` is read.

    Parameters
    ----------
    project : Project
    photo_id : str
    col, row : ndarray, shape (M,)
        Array positions, px ((0, 0) the centre of the top-left pixel).
    point_ids : sequence of str, optional
        The points' ids, for the message of one that cannot be undistorted.

    Returns
    -------
    x, y : ndarray, shape (M,)
        Photo coordinates, mm, distortion-free.

    Raises
    ------
    ProjectFileError
        The camera has no (valid) sensor or lens; a position lies beyond the fold of the lens model.

    Examples
    --------
    >>> doc = {"units": {"angles": "deg"}, "cameras": {"c": {"x0": 0, "y0": 0, "f": 10,
    ...        "sensor": {"width_px": 1000, "height_px": 800, "pixel_size": 0.01}, "lens": {"model": "brown", "k1": -0.2}}},
    ...        "photos": {"1": {"camera": "c", "omega": 0, "phi": 0, "kappa": 0, "X0": 0, "Y0": 0, "Z0": 100}}}
    >>> x, y = pixels_to_photo(parse_project(doc), "1", np.array([784.5]), np.array([779.5]))
    >>> [round(float(x[0]), 9), round(float(y[0]), 9)]
    [3.0, -4.0]
    """
    try:
        geometry = project.sensor(photo_id)
    except ProjectFileError as e:
        raise ProjectFileError(f'points: image coordinates in px ("units": {{"image": "px"}}): {e}') from None
    col, row = np.asarray(col, dtype=float), np.asarray(row, dtype=float)
    if isinstance(geometry, LensModel):
        x, y = geometry.pixel_to_photo(row, col, errors="flag")
    else:
        x, y = geometry.pixel_to_photo(row, col)
    x, y = np.atleast_1d(x), np.atleast_1d(y)
    bad = ~(np.isfinite(x) & np.isfinite(y))
    if bad.any():
        i = int(np.argmax(bad))
        qid = f"points[{_key(point_ids[i])}]" if point_ids is not None else "points"
        raise ProjectFileError(
            f"{qid}[{_key(photo_id)}]: pixel position [{shorten(col[i])}, {shorten(row[i])}] "
            f"lies beyond the fold of camera {project.camera(photo_id).name!r}'s lens model, where it cannot be "
            f"undistorted ({int(bad.sum())} such observation(s) in photo {_key(photo_id)})"
        )
    return x, y


def _pixels_to_photo(project: Project) -> None:
    """Stage 4b (``"units": {"image": "px"}``): every observation [col, row] to ideal photo mm, in place,
    each photo's observations at once (:func:`pixels_to_photo`)."""
    by_photo: dict[str, list[str]] = {}
    for qid, obs in project.points.items():
        for pid in obs:
            by_photo.setdefault(pid, []).append(qid)
    for pid, qids in by_photo.items():
        col, row = np.array([project.points[q][pid] for q in qids], dtype=float).T
        x, y = pixels_to_photo(project, pid, col, row, qids)
        for q, xi, yi in zip(qids, x.tolist(), y.tolist()):
            project.points[q][pid] = (xi, yi)


def _control(doc: dict) -> dict[str, tuple[float, float, float]]:
    """Stage 5: the ground coordinates of the control points (optional entry)."""
    return {
        qid: _vector(xyz, 3, f"control[{_key(qid)}]", "ground coordinates [X, Y, Z] in m")
        for qid, xyz in (_obj(doc, "control", "project", required=False) or {}).items()
    }


def _crs(doc: dict) -> str | None:
    """Stage 6: the coordinate reference system of the ground frame (optional)."""
    crs = doc.get("crs")
    if crs is not None and not isinstance(crs, str):
        raise ProjectFileError(f'crs: expected a string such as "EPSG:32639", got {json_text(crs)}')
    return crs


def _parse(doc: object) -> tuple[Project, list[str]]:
    """The project, and the plausibility notes to warn about (:func:`parse_project` does the warning)."""
    if not isinstance(doc, dict):
        raise ProjectFileError("the project file must hold a JSON object {...} at the top level")
    angle_unit, image_unit = _units(doc)
    with plausibility.collect_notes() as notes:  # the cameras' focal lengths and the angles
        cameras, sensors, sensor_errors, lenses, lens_errors = _cameras(doc)
        photos, unoriented = _photos(doc, cameras, angle_unit)
    project = Project(
        title=str(doc.get("title", "")),
        angle_unit=angle_unit,
        cameras=cameras,
        photos=photos,
        points=_points(doc, [*photos, *unoriented], image_unit),
        control=_control(doc),
        crs=_crs(doc),
        sensors=sensors,
        raw=doc,
        sensor_errors=sensor_errors,
        unoriented=unoriented,
        lenses=lenses,
        lens_errors=lens_errors,
        image_unit=image_unit,
    )
    if image_unit == "px":
        _pixels_to_photo(project)
    return project, notes


def _parse_checked(doc: object, prefix: str = "") -> Project:
    """:func:`_parse`, with its notes issued as warnings (``prefix`` before each) and RecursionError mapped."""
    try:
        project, notes = _parse(doc)
    except RecursionError:
        raise ProjectFileError(f"{prefix}the document is nested too deeply to be a project") from None
    except ProjectFileError as e:
        raise ProjectFileError(f"{prefix}{e}") from None
    for note in notes:
        warnings.warn(f"{prefix}{note}", PlausibilityWarning, stacklevel=3)
    return project


def parse_project(doc: object) -> Project:
    """Build a :class:`Project` from an already parsed JSON document (a dict).

    The entries are read in stages: units, cameras (with their sensors), photos, points,
    control, crs. Angles in radians are checked for plausibility (module docstring): over
    2 pi is an error, omega or phi over 0.5 rad a :class:`~photolib.errors.PlausibilityWarning`.

    Raises
    ------
    ProjectFileError
        Naming the first problem found.

    Warns
    -----
    PlausibilityWarning
        When a file with ``"angles": "rad"`` has an omega or phi over 0.5 rad (degrees?), or a
        camera's focal length is below 1 mm (metres?).

    Examples
    --------
    >>> import warnings
    >>> doc = {"units": {"angles": "rad"}, "cameras": {"c": {"x0": 0, "y0": 0, "f": 150}},
    ...        "photos": {"1": {"camera": "c", "omega": 2, "phi": 3, "kappa": 6.1, "X0": 0, "Y0": 0, "Z0": 1000}}}
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     project = parse_project(doc)
    >>> print(caught[0].message)  # doctest: +ELLIPSIS
    photos["1"]: omega = 2 rad (115 deg) and phi = 3 rad (172 deg): a tilt this large is unusual ...
    >>> doc["photos"]["1"]["kappa"] = 100
    >>> parse_project(doc)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    photolib.errors.ProjectFileError: photos["1"].kappa: 100 is more than a full turn (2 pi) in radians, ...
    """
    return _parse_checked(doc)


def _regular_file(path: Path, st: os.stat_result) -> None:
    """Refuse what is not a regular file of at most MAX_PROJECT_BYTES (from its stat, before reading)."""
    if not stat.S_ISREG(st.st_mode):
        kinds = [(stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a device")]
        kind = next((name for test, name in kinds if test(st.st_mode)), "a special file")
        raise ProjectFileError(f"{path}: is {kind}, not a regular file; give the project's JSON file")
    if st.st_size > MAX_PROJECT_BYTES:
        raise ProjectFileError(
            f"{path}: the file has {st.st_size:,} bytes, more than a project file may have "
            f"({MAX_PROJECT_BYTES:,} bytes, photolib.io.MAX_PROJECT_BYTES)"
        )


def read_project_bytes(path: str | os.PathLike) -> bytes:
    """The bytes of a project file: a regular file of at most :data:`MAX_PROJECT_BYTES`, checked by stat
    before opening (a FIFO never blocks) and again once opened.

    Raises
    ------
    ProjectFileError
        A missing, special, unreadable or oversized file, naming it.
    """
    path = Path(path)
    try:
        _regular_file(path, os.stat(path))
        # O_NONBLOCK: if the path became a FIFO since the stat, opening it does not wait for a writer.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
        with open(fd, "rb") as fh:
            _regular_file(path, os.fstat(fh.fileno()))
            data = fh.read(MAX_PROJECT_BYTES + 1)
    except ProjectFileError:
        raise
    except FileNotFoundError:
        raise ProjectFileError(f"{path}: no such file") from None
    except (OSError, ValueError) as e:  # ValueError: a NUL byte in the path
        raise ProjectFileError(f"{path}: cannot read the file ({e.__class__.__name__})") from None
    except MemoryError:
        raise ProjectFileError(f"{path}: not enough memory to read the file") from None
    if len(data) > MAX_PROJECT_BYTES:  # it grew while being read
        raise ProjectFileError(f"{path}: the file has more than {MAX_PROJECT_BYTES:,} bytes (MAX_PROJECT_BYTES)")
    return data


def _json_int(text: str) -> int | float:
    """A JSON integer: an int, or a float (infinity beyond float range) if it has very many digits."""
    return int(text) if len(text) <= _INT_DIGITS else float(text)


def _location(doc: object, target: object) -> str:
    """Where the object ``target`` is in ``doc``, e.g. ``photos["1"]`` (found by identity, no recursion)."""
    stack = [(doc, "")]
    while stack:
        node, where = stack.pop()
        if node is target:
            return where or "the top-level object"
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for key, value in items:
            if isinstance(value, (dict, list)):
                if isinstance(key, int):
                    step = f"[{key}]"
                elif not where and key.isidentifier() and len(key) <= 40:  # a top-level key, e.g. photos
                    step = key
                else:
                    step = f"[{_key(key)}]"
                stack.append((value, where + step))
    return "an object"  # pragma: no cover - the target is always in the document


def _json_document(text: str) -> object:
    """Parse JSON text; a key repeated in one object is an error that names it and where it is."""
    repeated: list[tuple[dict, str]] = []

    def pairs_hook(pairs: list[tuple[str, object]]) -> dict:
        obj = dict(pairs)
        if len(obj) < len(pairs):
            seen: set[str] = set()
            repeated.append((obj, next(k for k, _ in pairs if k in seen or seen.add(k))))
        return obj

    try:
        doc = json.loads(text, object_pairs_hook=pairs_hook, parse_constant=float, parse_int=_json_int)
    except json.JSONDecodeError as e:
        raise ProjectFileError(f"not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})") from None
    except RecursionError:
        raise ProjectFileError("not a usable JSON document: arrays or objects nested too deeply") from None
    except MemoryError:
        raise ProjectFileError("not enough memory to parse the JSON document") from None
    if repeated:
        obj, key = repeated[0]
        raise ProjectFileError(
            f"duplicate key {_key(key)} in {_location(doc, obj)}: a key may appear only once in an object "
            "(else the last value would silently replace the others)"
        )
    return doc


def load_project(path: str | os.PathLike) -> Project:
    """Read a project file.

    The file must be a regular file of at most :data:`MAX_PROJECT_BYTES` (checked before
    reading), UTF-8 JSON without repeated keys in an object; what the module docstring lists
    (including the plausibility rule for ``"angles": "rad"``) is refused with a short message.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Project

    Raises
    ------
    ProjectFileError
        If the file is missing, not a regular file, too large, not UTF-8 JSON, or not a valid
        project (the message names the file and says where).

    Warns
    -----
    PlausibilityWarning
        As :func:`parse_project` (the message starts with the file's name).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> project = load_project(data_path("lecture5.json"))
    >>> sorted(project.photos)
    ['1', '2']
    """
    path = Path(path)
    data = read_project_bytes(path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ProjectFileError(
            f"{path}: not a text (UTF-8) file: byte 0x{data[e.start]:02x} at offset {e.start} cannot be decoded"
        ) from None
    try:
        doc = _json_document(text)
    except ProjectFileError as e:
        raise ProjectFileError(f"{path}: {e}") from None
    return _parse_checked(doc, f"{path}: ")
