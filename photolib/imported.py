"""Projects imported from other tools: cameras, oriented photos and tie observations, as a project file.

Every importer (:mod:`photolib.opensfm` for OpenDroneMap and OpenSfM, :mod:`photolib.colmap`,
:mod:`photolib.orthority_files`, :mod:`photolib.exif`) returns an :class:`ImportedProject`, and
:meth:`ImportedProject.document` turns it into a photolib project file (:mod:`photolib.io`):

- ``"cameras"``: ``x0``, ``y0``, ``f`` in mm, ``"sensor"`` (``width_px``, ``height_px``,
  ``pixel_size`` in mm) and, for a camera with distortion, ``"lens"`` as
  :func:`photolib.lenses.lens_model_from_dict` reads it (checked on writing); ``"pixel_size_from"``
  says where the pixel size came from (the mm values depend on it, the rays do not);
- ``"photos"``: ``omega``, ``phi``, ``kappa`` in degrees (M = R3(kappa) R2(phi) R1(omega) maps ground
  vectors into the image frame: x right, y up, the camera looking along -z), ``X0``, ``Y0``, ``Z0`` in
  m, and ``"image"``, the photo's file relative to the project file's folder;
- ``"points"`` (tie observations, if the source has them) in pixels, ``"units": {"image": "px"}``,
  each ``[col, row]`` in photolib's array positions: (0, 0) is the centre of the top-left pixel;
- ``"crs"`` (``"EPSG:<code>"`` where the CRS has one), ``"title"``, ``"note"`` and ``"source"``
  (the kind, the path, and whether the orientation is only ``"rough"``).

Other tools' cameras look along +z with y down (OpenCV's axes: OpenSfM, COLMAP, orthority's
internals): their world-to-camera rotation R gives photolib's M = diag(1, -1, -1) R
(:func:`matrix_from_opencv`).

Examples
--------
>>> import numpy as np
>>> from photolib.orientation import Camera
>>> from photolib.sensor import Sensor
>>> cam = ImportedCamera("c", Camera(0.0, 0.0, 8.8), Sensor(1368, 912, 0.00965), None, "--pixel-size")
>>> photo = ImportedPhoto("p", "c", matrix_from_opencv(np.diag([1.0, -1.0, -1.0])), np.array([10.0, 20.0, 100.0]))
>>> photo.angles_deg                              # a camera looking straight down, image top to the north
(0.0, 0.0, 0.0)
>>> doc = ImportedProject("colmap", "model", {"c": cam}, {"p": photo}, crs=None).document(".")
>>> doc["photos"]["p"]
{'camera': 'c', 'omega': 0.0, 'phi': 0.0, 'kappa': 0.0, 'X0': 10.0, 'Y0': 20.0, 'Z0': 100.0}
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._checks import json_text, shorten
from .distortion import LensModel
from .errors import InputError, ProjectFileError
from .io import read_project_bytes
from .lenses import lens_model_from_dict
from .orientation import Camera
from .rotation import angles_from_matrix
from .sensor import Sensor, sensor_from_dict

__all__ = [
    "SOURCE_KINDS",
    "DEFAULT_PIXEL_SIZE",
    "KNOWN_SENSORS",
    "ImportedCamera",
    "ImportedPhoto",
    "ImportedProject",
    "matrix_from_opencv",
    "rodrigues",
    "read_json_file",
    "table_pixel_size",
    "find_image",
    "write_project_document",
]

#: The kinds of source, with what each is.
SOURCE_KINDS = {
    "odm": "an OpenDroneMap dataset folder (opensfm/reconstruction.json in ODM's UTM-aligned frame)",
    "opensfm": "an OpenSfM reconstruction.json (topocentric at its reference_lla)",
    "colmap": "a COLMAP text model (cameras.txt, images.txt)",
    "orthority": "orthority's interior parameters (YAML) and exterior parameters (CSV or GeoJSON)",
    "exif": "photos' EXIF/XMP tags (GPS and gimbal angles: a rough orientation)",
}

#: The pixel size (mm) taken when neither the user, the EXIF tags nor :data:`KNOWN_SENSORS` give one.
#: The rays do not depend on it (f and the principal point scale with it); the mm values do.
DEFAULT_PIXEL_SIZE = 0.005

#: A small camera table: model (upper case, as EXIF ``Model`` writes it) -> (description, sensor width
#: mm, full-frame width px, full-frame height px).  Nominal sensor widths of the makers' data sheets
#: (a 1" type sensor is 13.2 x 8.8 mm, 1/2.3" is 6.17 x 4.55 mm); the pixel size is width / width_px.
KNOWN_SENSORS: dict[str, tuple[str, float, int, int]] = {
    "FC6310": ("DJI Phantom 4 Pro camera FC6310 (1-inch sensor)", 13.2, 5472, 3648),
    "FC6310S": ("DJI Phantom 4 Pro V2.0 camera FC6310S (1-inch sensor)", 13.2, 5472, 3648),
    "FC6310R": ("DJI Phantom 4 RTK camera FC6310R (1-inch sensor)", 13.2, 5472, 3648),
    "L1D-20C": ("DJI Mavic 2 Pro camera L1D-20c (1-inch sensor)", 13.2, 5472, 3648),
    "FC330": ("DJI Phantom 4 camera FC330 (1/2.3-inch sensor)", 6.17, 4000, 3000),
    "FC220": ("DJI Mavic Pro camera FC220 (1/2.3-inch sensor)", 6.17, 4000, 3000),
}

#: The axes flip between OpenCV's camera frame (y down, z forward) and photolib's (y up, z backward).
_FLIP = np.diag([1.0, -1.0, -1.0])


def matrix_from_opencv(R: np.ndarray) -> np.ndarray:
    """photolib's M (ground -> image frame, y up, looking along -z) of OpenCV's world-to-camera rotation R.

    Parameters
    ----------
    R : array_like, shape (3, 3) or (n, 3, 3)
        camera = R world + t, camera axes x right, y down, z forward (OpenCV, OpenSfM, COLMAP).

    Returns
    -------
    ndarray, same shape
        M = diag(1, -1, -1) R; the same matrix turns M back into R.

    Examples
    --------
    >>> np.diag(matrix_from_opencv(np.eye(3)))     # OpenCV's camera looking along +Z: photolib's along -Z
    array([ 1., -1., -1.])
    """
    return _FLIP @ np.asarray(R, dtype=float)


def rodrigues(r: object, where: str = "rotation") -> np.ndarray:
    """The rotation matrix of an angle-axis vector (OpenCV's ``Rodrigues``, OpenSfM's ``"rotation"``).

    Parameters
    ----------
    r : array_like, shape (3,)
        Axis times angle, radians.
    where : str
        The vector's place for messages.

    Returns
    -------
    ndarray, shape (3, 3)
        R = I + sin(t) K + (1 - cos(t)) K^2 with t = |r|, K the cross-product matrix of r / t.

    Examples
    --------
    >>> np.round(rodrigues([0.0, 0.0, np.pi / 2]), 12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    v = _vector(r, 3, where)
    t = math.sqrt(float(v @ v))
    if t < 1e-300:
        return np.eye(3)
    k = v / t
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(t) * K + (1.0 - math.cos(t)) * (K @ K)


def _vector(value: object, n: int, where: str) -> np.ndarray:
    """``value`` as a finite float vector of ``n`` numbers, or InputError naming ``where``."""
    ok = isinstance(value, (list, tuple, np.ndarray)) and len(value) == n
    if ok:
        try:
            v = np.array([float(x) for x in value if not isinstance(x, (bool, str))], dtype=float)
        except (TypeError, ValueError):
            v = np.array([])
        ok = v.shape == (n,) and bool(np.isfinite(v).all())
    if not ok:
        raise InputError(f"{where}: expected {n} finite numbers, got {json_text(value)}")
    return v


@dataclass(frozen=True)
class ImportedCamera:
    """A camera of an imported project: the ideal interior orientation, its pixel grid and its lens.

    Parameters
    ----------
    id : str
        The camera's id in the project file.
    camera : Camera
        x0, y0, f in mm (x0, y0 from the centre of the image, y up).
    sensor : Sensor
        The images' pixel grid (square pixels of ``pixel_size`` mm).
    lens : LensModel or None
        The distortion (None: a distortion-free pinhole camera).
    pixel_size_from : str
        Where the pixel size came from (``--pixel-size``, an EXIF tag, the camera table, the default).

    Examples
    --------
    >>> cam = ImportedCamera("c", Camera(0.0, 0.01, 8.8), Sensor(1368, 912, 0.00965), None, "--pixel-size")
    >>> cam.entry()
    {'x0': 0.0, 'y0': 0.01, 'f': 8.8, 'sensor': {'width_px': 1368, 'height_px': 912, 'pixel_size': 0.00965}, 'pixel_size_from': '--pixel-size'}
    """

    id: str
    camera: Camera
    sensor: Sensor
    lens: LensModel | None
    pixel_size_from: str

    def entry(self) -> dict:
        """The camera's entry of a project file (``"lens"`` checked by :func:`lens_model_from_dict`)."""
        c, s = self.camera, self.sensor
        out: dict = {"x0": c.x0, "y0": c.y0, "f": c.f}
        out["sensor"] = {"width_px": s.width_px, "height_px": s.height_px, "pixel_size": s.pixel_size}
        if self.lens is not None:
            out["lens"] = self.lens.to_dict()
            back = lens_model_from_dict(out["lens"], c, sensor_from_dict(out["sensor"]), where=f"camera {self.id!r}")
            if back.to_dict() != out["lens"]:  # pragma: no cover - a bug of the writer, not of the input
                raise InputError(f"camera {self.id!r}: the lens entry does not read back: {out['lens']}")
        out["pixel_size_from"] = self.pixel_size_from
        return out


@dataclass(frozen=True)
class ImportedPhoto:
    """An oriented photo of an imported project.

    Parameters
    ----------
    id : str
        The photo's id.
    camera : str
        Its camera's id.
    M : ndarray, shape (3, 3)
        Ground -> image rotation in photolib's convention (M = R3(kappa) R2(phi) R1(omega)).
    centre : ndarray, shape (3,)
        Perspective centre (X0, Y0, Z0) in the ground CRS, m.
    image : Path, optional
        The photo's image file, if found.

    Examples
    --------
    >>> from photolib.rotation import rotation_matrix
    >>> photo = ImportedPhoto("p", "c", rotation_matrix(2, 3, 6.1, "deg"), np.array([1114.0, 862.0, 1600.0]))
    >>> [round(a, 9) for a in photo.angles_deg]
    [2.0, 3.0, 6.1]
    """

    id: str
    camera: str
    M: np.ndarray = field(repr=False)
    centre: np.ndarray
    image: Path | None = None

    @property
    def angles_deg(self) -> tuple[float, float, float]:
        """(omega, phi, kappa), degrees (:func:`photolib.angles_from_matrix`)."""
        return tuple(float(a) for a in angles_from_matrix(self.M, "deg"))

    def entry(self, folder: str | os.PathLike) -> dict:
        """The photo's entry of a project file written into ``folder`` (``"image"`` relative to it)."""
        omega, phi, kappa = self.angles_deg
        X0, Y0, Z0 = (float(v) for v in self.centre)
        out: dict = {"camera": self.camera, "omega": omega, "phi": phi, "kappa": kappa, "X0": X0, "Y0": Y0, "Z0": Z0}
        if self.image is not None:
            out["image"] = _relative(self.image, folder)
        return out


def _relative(path: Path, folder: str | os.PathLike) -> str:
    """``path`` relative to ``folder`` with / separators (absolute if there is no relative path)."""
    target, base = os.path.abspath(path), os.path.abspath(folder)
    try:
        return Path(os.path.relpath(target, base)).as_posix()
    except ValueError:  # another drive (Windows)
        return Path(target).as_posix()


@dataclass
class ImportedProject:
    """What an importer read: cameras, oriented photos, tie observations, the CRS and notes.

    Parameters
    ----------
    kind : str
        One of :data:`SOURCE_KINDS`.
    source : str
        The path(s) it came from, for the output's ``"source"``.
    cameras : dict of str -> ImportedCamera
    photos : dict of str -> ImportedPhoto
    crs : str or None
        The ground CRS (``"EPSG:<code>"`` where it has one), None for a frame of the tool's own.
    points : dict of str -> dict of str -> (float, float)
        Tie observations: point id -> photo id -> (col, row), px, (0, 0) the centre of the top-left pixel.
    rough : bool
        The orientation is only rough (GPS and gimbal angles), not adjusted.
    notes : list of str
        What the user should know (where numbers came from, what was left out); in ``"note"``.
    title : str

    Examples
    --------
    >>> cam = ImportedCamera("c", Camera(0.0, 0.0, 8.8), Sensor(1368, 912, 0.00965), None, "--pixel-size")
    >>> photo = ImportedPhoto("p", "c", np.eye(3), np.array([0.0, 0.0, 100.0]))
    >>> ImportedProject("exif", "a.jpg", {"c": cam}, {"p": photo}, "EPSG:32651", rough=True).summary()[1:]
    ['1 photos, 1 camera(s), crs EPSG:32651', "camera 'c': f = 8.8000 mm, 1368 x 912 px of 0.00965 mm (--pixel-size), lens no distortion", '1 photo(s) without an image file found: p', 'ROUGH orientation: GPS position and gimbal angles, not adjusted (errors of metres and degrees)']
    """

    kind: str
    source: str
    cameras: dict[str, ImportedCamera]
    photos: dict[str, ImportedPhoto]
    crs: str | None
    points: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)
    rough: bool = False
    notes: list[str] = field(default_factory=list)
    title: str = ""

    def document(self, folder: str | os.PathLike) -> dict:
        """The project file (a JSON-ready dict) as written into ``folder``.

        Raises
        ------
        InputError
            No photo, a photo of an unknown camera, or an observation of an unknown photo.
        """
        if not self.photos:
            raise InputError(f"{self.source}: no oriented photo to import")
        for p in self.photos.values():
            if p.camera not in self.cameras:
                raise InputError(f"{self.source}: photo {p.id!r} has the unknown camera {p.camera!r}")
        for qid, obs in self.points.items():
            unknown = sorted(set(obs) - set(self.photos))
            if unknown:
                raise InputError(f"{self.source}: point {qid!r} is observed in unknown photo(s) {unknown[:3]}")
        doc: dict = {"title": self.title or f"Imported from {self.source} ({self.kind})"}
        doc["note"] = " ".join(self.notes)
        doc["source"] = {"kind": self.kind, "path": self.source, "rough": self.rough}
        doc["units"] = {"image": "px" if self.points else "mm", "ground": "m", "angles": "deg"}
        if self.crs is not None:
            doc["crs"] = self.crs
        used = {p.camera for p in self.photos.values()}
        doc["cameras"] = {cid: c.entry() for cid, c in self.cameras.items() if cid in used}
        doc["photos"] = {pid: p.entry(folder) for pid, p in self.photos.items()}
        if self.points:
            doc["points"] = {
                qid: {pid: [float(c), float(r)] for pid, (c, r) in obs.items()} for qid, obs in self.points.items()
            }
        return doc

    def summary(self) -> list[str]:
        """Lines for people: photos, cameras, CRS, source kind, rough or not, and the notes."""
        crs = self.crs or "none (the source's own frame)"
        lines = [
            f"source: {self.source} ({self.kind}: {SOURCE_KINDS.get(self.kind, '?')})",
            f"{len(self.photos)} photos, {len(self.cameras)} camera(s), crs {crs}",
        ]
        for c in self.cameras.values():
            lens = c.lens.kind.value if c.lens is not None else "no distortion"
            s = c.sensor
            lines.append(
                f"camera {c.id!r}: f = {c.camera.f:.4f} mm, {s.width_px} x {s.height_px} px of {s.pixel_size:.6g} mm "
                f"({c.pixel_size_from}), lens {lens}"
            )
        if self.points:
            n = sum(len(o) for o in self.points.values())
            lines.append(f"{len(self.points)} tie points, {n} observations (px)")
        missing = sorted(p.id for p in self.photos.values() if p.image is None)
        if missing:
            lines.append(f"{len(missing)} photo(s) without an image file found: {', '.join(missing[:5])}")
        if self.rough:
            lines.append(
                "ROUGH orientation: GPS position and gimbal angles, not adjusted (errors of metres and degrees)"
            )
        return lines


def read_json_file(path: str | os.PathLike, what: str) -> object:
    """A JSON file, parsed, with a key repeated in one object refused; errors name the file.

    Parameters
    ----------
    path : str or path
    what : str
        What the file is for the messages, e.g. ``"the OpenSfM reconstruction"``.

    Raises
    ------
    InputError
        Missing, not a regular file, not UTF-8, not JSON, or a repeated key.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "r.json"
    >>> _ = path.write_text('{"shots": {}, "shots": {}}')
    >>> read_json_file(path, "the reconstruction")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: .../r.json: the reconstruction has the key 'shots' twice in one object
    """
    try:
        data = read_project_bytes(path)
    except ProjectFileError as e:
        raise InputError(f"{e} ({what})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: {what} is not UTF-8 text (byte {e.start})") from None

    def pairs(items: list[tuple[str, object]]) -> dict:
        out: dict = {}
        for key, value in items:
            if key in out:
                raise InputError(f"{path}: {what} has the key {shorten(key)} twice in one object")
            out[key] = value
        return out

    try:
        return json.loads(text, object_pairs_hook=pairs)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: {what} is not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})") from None
    except RecursionError:
        raise InputError(f"{path}: {what} is nested too deeply") from None


def table_pixel_size(model: str | None, width_px: int, height_px: int) -> tuple[float, str] | None:
    """The pixel size of a camera in :data:`KNOWN_SENSORS`, scaled to images of ``width_px`` x ``height_px``.

    Parameters
    ----------
    model : str or None
        The camera model (EXIF ``Model``, or OpenSfM's camera id, e.g. ``"v2 dji fc6310r 5472 3648 brown 0.6666"``).
    width_px, height_px : int
        The images' size: the full frame or the full frame downsampled (same aspect).

    Returns
    -------
    (pixel_size, source) or None
        Pixel size in mm and a sentence saying where it comes from; None for an unknown model or a
        cropped frame (another aspect).

    Examples
    --------
    >>> p, why = table_pixel_size("v2 dji fc6310r 5472 3648 brown 0.6666", 1368, 912)
    >>> round(p, 8), why
    (0.00964912, 'camera table: DJI Phantom 4 RTK camera FC6310R (1-inch sensor), 13.2 mm sensor width / 5472 px full frame = 0.00241228 mm, x 4 for 1368 px wide images')
    """
    if not model:
        return None
    words = model.upper().replace("_", " ").split()
    found = next((w for w in words if w in KNOWN_SENSORS), None)
    if found is None:
        return None
    name, width_mm, full_w, full_h = KNOWN_SENSORS[found]
    scale = full_w / width_px
    if abs(full_h / scale - height_px) > 1.0:  # a crop (another aspect): the table does not apply
        return None
    p = width_mm / width_px
    base = f"camera table: {name}, {width_mm:g} mm sensor width / {full_w} px full frame = {width_mm / full_w:.6g} mm"
    return p, base if scale == 1 else f"{base}, x {scale:g} for {width_px} px wide images"


def find_image(folders: list[Path], name: str) -> Path | None:
    """The image file called ``name`` (or ``name`` with an image suffix) in the first of ``folders`` that has it.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> find_image([data_path("odm/PROVENANCE.md").parent / "images"], "100_0005_0018").name
    '100_0005_0018.tif'
    """
    suffixes = ("", ".tif", ".tiff", ".jpg", ".jpeg", ".png", ".JPG", ".JPEG", ".TIF", ".TIFF", ".PNG")
    for folder in folders:
        for suffix in suffixes:
            path = folder / f"{name}{suffix}"
            if path.is_file():
                return path
    return None


def write_project_document(doc: Mapping, path: str | os.PathLike) -> None:
    """Write a project document as JSON (one observation per line), UTF-8, replacing ``path``.

    Raises
    ------
    InputError
        The file cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "p.json"
    >>> write_project_document({"title": "t", "points": {"1": {"a": [1.5, 2.0]}}}, path)
    >>> print(path.read_text(), end="")
    {
     "title": "t",
     "points": {
     "1": {"a": [1.5, 2.0]}
     }
    }
    """
    doc = dict(doc)
    points = doc.pop("points", None)
    text = json.dumps(doc, indent=1, ensure_ascii=False)
    if points:
        lines = [
            f" {json.dumps(pid, ensure_ascii=False)}: {json.dumps(obs, ensure_ascii=False)}"
            for pid, obs in points.items()
        ]
        text = text[:-2] + ',\n "points": {\n' + ",\n".join(lines) + "\n }\n}"
    try:
        Path(path).write_text(text + "\n", encoding="utf-8")
    except OSError as e:
        raise InputError(f"cannot write '{path}': {e.strerror or e}") from None
