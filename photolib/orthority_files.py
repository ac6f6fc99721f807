"""orthority's parameter files (what ``oty`` reads and writes) as photolib projects.

**Interior parameters** (YAML, :func:`read_interior_yaml`): camera id -> ``type`` (``pinhole``,
``brown``, ``fisheye``, ``opencv``), ``im_size`` [W, H] px, ``focal_len`` (one value or [fx, fy]),
optional ``sensor_size`` [width, height] in the focal length's unit (mm) -- without it ``focal_len``
is normalised by the larger image side, as OpenSfM's -- optional ``cx``, ``cy`` (the principal point's
offset from the centre, normalised by the larger side, y down) and the type's coefficients (brown:
k1, k2, p1, p2, k3; fisheye: k1..k4; opencv: k1, k2, p1, p2, k3, k4, k5, k6 and the thin-prism and
tilt terms s1..s4, tx, ty, which photolib does not have and refuses unless 0).  The flat form of one
camera and the old ``camera:`` form are read too.  So with pixels of p mm and s = max(W, H):
f = focal s p (normalised) or focal (with a sensor size, p = width / W), x0 = cx s p, y0 = -cy s p.

**Exterior parameters**: a CSV file (:func:`read_exterior_csv`; orthority's dialects: comma, space,
semicolon, colon or tab, optional quotes, a header naming ``filename``, ``x y z`` or ``latitude
longitude altitude``, ``omega phi kappa`` or ``roll pitch yaw``, ``camera``; without a header the
legacy order filename x y z omega phi kappa; angles in degrees unless ``radians``; the CRS of x, y, z
from ``crs`` or a ``.prj`` file beside it), or orthority's GeoJSON (:func:`read_exterior_geojson`:
a FeatureCollection with ``world_crs`` and per feature ``filename``, ``camera``, ``xyz``, ``opk``
in radians).  orthority's omega, phi, kappa are photolib's (M = R3(kappa) R2(phi) R1(omega), image
x right, y up; checked on the NGI block and the OpenDroneMap example).  Roll, pitch, yaw (Pix4D's
convention, :func:`photolib.exif.pix4d_matrix`) give a rough orientation, moved into the CRS exactly.

Examples
--------
>>> from photolib.workbook.datasets import data_path
>>> cameras = read_interior_yaml(data_path("ngi/ngi_int_param.yaml"))
>>> c = cameras["Integraph DMC"]
>>> c.camera, c.sensor.pixel_size
(Camera(x0=0.0, y0=0.0, f=120.0, name='Integraph DMC'), 0.144)
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._checks import json_number, json_text, shorten
from .brown import BrownConrady
from .errors import InputError
from .exif import pix4d_matrix
from .fisheye import FisheyeModel
from .geodesy import (
    LocalFrame,
    crs_label,
    crs_object,
    crs_to_crs,
    ecef_to_crs,
    geographic_to_crs,
    reproject_orientation,
    utm_crs_at,
)
from .imported import DEFAULT_PIXEL_SIZE, ImportedCamera, ImportedPhoto, ImportedProject, find_image, read_json_file
from .orientation import Camera
from .rational import RationalModel
from .rotation import rotation_matrix
from .sensor import Sensor

__all__ = [
    "ORTHORITY_TYPES",
    "ExteriorRow",
    "read_interior_yaml",
    "read_exterior_csv",
    "read_exterior_geojson",
    "import_orthority",
]

#: orthority's frame camera types -> their coefficients.
ORTHORITY_TYPES = {
    "pinhole": (),
    "brown": ("k1", "k2", "p1", "p2", "k3"),
    "fisheye": ("k1", "k2", "k3", "k4"),
    "opencv": ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tx", "ty"),
}

#: Image name endings taken off a ``filename`` to make the photo id.
_IMAGE_SUFFIXES = (".tif", ".tiff", ".jpg", ".jpeg", ".png")


@dataclass(frozen=True)
class ExteriorRow:
    """One photo of an exterior parameter file, as written.

    Attributes
    ----------
    name : str
        ``filename`` as written (with or without an extension).
    camera : str or None
    position : (float, float, float)
        x, y, z (m, in the file's CRS) or latitude, longitude (degrees), altitude (m).
    angles : (float, float, float)
        omega, phi, kappa or roll, pitch, yaw, degrees.
    geographic : bool
        ``position`` is latitude, longitude, altitude.
    rpy : bool
        ``angles`` are roll, pitch, yaw.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> read_exterior_csv(data_path("odm/io/odm_xyz_opk.csv"))[0].angles       # orthority's printed degrees
    (28.831, 0.94, 1.782)
    """

    name: str
    camera: str | None
    position: tuple[float, float, float]
    angles: tuple[float, float, float]
    geographic: bool = False
    rpy: bool = False


# --------------------------------------------------------------------------- interior parameters


def read_interior_yaml(path: str | Path, *, pixel_size: float | None = None) -> dict[str, ImportedCamera]:
    """The cameras of an orthority interior parameter file (YAML): id -> :class:`~photolib.imported.ImportedCamera`.

    ``pixel_size`` (mm) is for the cameras without a ``sensor_size`` (default
    :data:`photolib.imported.DEFAULT_PIXEL_SIZE`).

    Raises
    ------
    InputError
        Not YAML, an unknown type, a missing key, a coefficient photolib has no model for.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> camera = read_interior_yaml(data_path("ngi/ngi_int_param.yaml"))["Integraph DMC"]
    >>> camera.pixel_size_from
    'sensor_size 92.16 x 165.888 / im_size 640 x 1152 px'
    """
    import yaml

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file (orthority's interior parameters)")
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8-sig"))
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not a YAML file ({shorten(str(e).splitlines()[0], 100)})") from None
    if isinstance(doc, dict) and isinstance(doc.get("camera"), dict):  # the old simple-ortho config.yaml
        doc = doc["camera"]
    if isinstance(doc, dict) and doc and not isinstance(next(iter(doc.values())), dict):  # one camera, flat
        doc = {str(doc.get("name", "camera")): {k: v for k, v in doc.items() if k != "name"}}
    if not (isinstance(doc, dict) and doc and all(isinstance(v, dict) for v in doc.values())):
        raise InputError(f"{path}: expected camera id -> its parameters (type, im_size, focal_len, ...)")
    return {
        str(cid): _interior(entry, str(cid), pixel_size, f"{path}: camera {str(cid)!r}") for cid, entry in doc.items()
    }


def _pair(value: object, where: str, expected: str = "[width, height]") -> tuple[float, float]:
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise InputError(f"{where}: expected {expected}, got {json_text(value)}")
    return json_number(value[0], where), json_number(value[1], where)


def _interior(entry: dict, cid: str, pixel_size: float | None, where: str) -> ImportedCamera:
    """One camera of the interior parameter file."""
    for key in ("type", "im_size", "focal_len"):
        if key not in entry:
            raise InputError(f"{where}: missing key {key!r}")
    kind = str(entry["type"]).lower()
    if kind not in ORTHORITY_TYPES:
        raise InputError(
            f"{where}: type {json_text(entry['type'])} is not one photolib reads ({', '.join(ORTHORITY_TYPES)})"
        )
    unknown = sorted(set(entry) - {"type", "im_size", "focal_len", "sensor_size", "cx", "cy", *ORTHORITY_TYPES[kind]})
    if unknown:
        raise InputError(f"{where}: unknown parameter(s) {', '.join(unknown)} for a {kind} camera")
    W, H = _pair(entry["im_size"], f"{where}.im_size")
    if not (W.is_integer() and H.is_integer() and W > 0 and H > 0):
        raise InputError(f"{where}.im_size: expected whole numbers of pixels, got {json_text(entry['im_size'])}")
    focal = entry["focal_len"]
    fx, fy = (
        _pair(focal, f"{where}.focal_len", "a number or [fx, fy]")
        if isinstance(focal, list)
        else (json_number(focal, f"{where}.focal_len"),) * 2
    )
    f = (fx + fy) / 2
    if "sensor_size" in entry:
        sw, sh = _pair(entry["sensor_size"], f"{where}.sensor_size")
        p, why = sw / W, f"sensor_size {sw:g} x {sh:g} / im_size {W:g} x {H:g} px"
        if abs(sh / H - p) > 1e-6 * p:
            raise InputError(
                f"{where}: sensor_size / im_size gives non-square pixels ({p:g} x {sh / H:g}); photolib's are square"
            )
        unit, f_mm = max(sw, sh), f
    else:
        p = DEFAULT_PIXEL_SIZE if pixel_size is None else pixel_size
        why = (
            "--pixel-size"
            if pixel_size is not None
            else f"default {DEFAULT_PIXEL_SIZE} mm (no sensor_size, no --pixel-size)"
        )
        unit = max(W, H) * p
        f_mm = f * unit
    if fx != fy:
        why += f"; focal_len fx = {fx:g}, fy = {fy:g}: their mean taken"
    cx, cy = (json_number(entry.get(k, 0.0), f"{where}.{k}") for k in ("cx", "cy"))
    camera = Camera(cx * unit, 0.0 - cy * unit, f_mm, name=cid)
    sensor = Sensor(int(W), int(H), p, name=cid)
    return ImportedCamera(cid, camera, sensor, _lens(kind, entry, camera, sensor, where), why)


def _lens(kind: str, entry: dict, camera: Camera, sensor: Sensor, where: str) -> object:
    coefs = {k: json_number(entry.get(k, 0.0), f"{where}.{k}") for k in ORTHORITY_TYPES[kind]}
    if kind == "pinhole":
        return None
    if kind == "fisheye":
        return FisheyeModel(camera, sensor, **coefs)
    extra = {k: v for k, v in coefs.items() if k in ("s1", "s2", "s3", "s4", "tx", "ty") and v != 0}
    if extra:
        raise InputError(f"{where}: photolib has no thin-prism or tilt terms ({', '.join(extra)} must be 0)")
    if any(coefs.get(k, 0.0) for k in ("k4", "k5", "k6")):
        return RationalModel(camera, sensor, **{k: coefs[k] for k in RationalModel.COEFFICIENTS})
    return BrownConrady(camera, sensor, **{k: coefs.get(k, 0.0) for k in BrownConrady.COEFFICIENTS})


# --------------------------------------------------------------------------- exterior parameters


def _dialect(first: str) -> tuple[str, str]:
    """(delimiter, quote character) of a CSV file from its first line (orthority's set of dialects)."""
    quote = "'" if first.count("'") >= 2 and first.count('"') < 2 else '"'
    bare = first.replace(quote, "")
    for delimiter in (",", "\t", ";", ":"):
        if delimiter in bare:
            return delimiter, quote
    return " ", quote


def read_exterior_csv(path: str | Path, *, radians: bool = False) -> list[ExteriorRow]:
    """The rows of an orthority CSV exterior parameter file (see the module's text).

    Raises
    ------
    InputError
        No filename, position or angle fields, a value that is not a number (naming the line).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> row = read_exterior_csv(data_path("ngi/camera_pos_ori.txt"))[0]      # no header: the legacy order
    >>> row.name, row.position, row.angles
    ('3324c_2015_1004_05_0182_RGB', (-55094.50448, -3727407.03748, 5258.30793), (-0.349216, 0.298484, -179.086702))
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file (orthority's exterior parameters)")
    text = path.read_text(encoding="utf-8-sig")
    lines = [(k, line) for k, line in enumerate(text.splitlines(), 1) if line.strip()]
    if not lines:
        raise InputError(f"{path}: empty exterior parameter file")
    delimiter, quote = _dialect(lines[0][1])
    rows = []
    for k, line in lines:
        cells = [
            c.strip() for c in next(csv.reader([line], delimiter=delimiter, quotechar=quote, skipinitialspace=True))
        ]
        rows.append((k, [c for c in cells if c] if delimiter == " " else cells))  # runs of spaces are one delimiter
    header = [c.lower() for c in rows[0][1]]
    if "filename" in header:
        rows = rows[1:]
    else:
        header = ["filename", "x", "y", "z", "omega", "phi", "kappa"]
    xyz, lla = ({"x", "y", "z"} <= set(header)), ({"latitude", "longitude", "altitude"} <= set(header))
    opk, rpy = ({"omega", "phi", "kappa"} <= set(header)), ({"roll", "pitch", "yaw"} <= set(header))
    if not (xyz or lla) or not (opk or rpy):
        raise InputError(
            f"{path}: the fields must include x, y, z (or latitude, longitude, altitude) and omega, phi, kappa (or roll, pitch, yaw); got {', '.join(header)}"
        )
    pos = ("x", "y", "z") if xyz else ("latitude", "longitude", "altitude")
    ang = ("omega", "phi", "kappa") if opk else ("roll", "pitch", "yaw")
    out = []
    for k, r in rows:
        if len(r) < len(header):
            raise InputError(f"{path}, line {k}: {len(r)} fields, the header has {len(header)}")
        cell = dict(zip(header, r))
        values = _numbers([cell[c] for c in (*pos, *ang)], f"{path}, line {k}")
        angles = tuple(math.degrees(a) for a in values[3:]) if radians else tuple(values[3:])
        out.append(
            ExteriorRow(cell["filename"], cell.get("camera") or None, tuple(values[:3]), angles, not xyz, not opk)
        )
    return out


def _numbers(cells: list[str], where: str) -> list[float]:
    try:
        values = [float(c) for c in cells]
    except ValueError:
        raise InputError(f"{where}: expected numbers, got {shorten(' '.join(cells))}") from None
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{where}: the numbers must be finite")
    return values


def read_exterior_geojson(path: str | Path) -> tuple[list[ExteriorRow], str]:
    """The rows and the ``world_crs`` of an orthority GeoJSON exterior parameter file (``opk`` in radians).

    Examples
    --------
    >>> import json, tempfile
    >>> path = Path(tempfile.mkdtemp()) / "ext.geojson"
    >>> props = {"filename": "a.tif", "camera": None, "xyz": [1.0, 2.0, 3.0], "opk": [0.0, 0.0, math.pi / 2]}
    >>> feature = {"type": "Feature", "properties": props, "geometry": {"type": "Point", "coordinates": [0, 0, 0]}}
    >>> _ = path.write_text(json.dumps({"type": "FeatureCollection", "world_crs": "EPSG:32651", "features": [feature]}))
    >>> rows, crs = read_exterior_geojson(path)
    >>> rows[0].angles, crs
    ((0.0, 0.0, 90.0), 'EPSG:32651')
    """
    path = Path(path)
    doc = read_json_file(path, "orthority's exterior parameters")
    if not (isinstance(doc, dict) and doc.get("type") == "FeatureCollection" and isinstance(doc.get("features"), list)):
        raise InputError(f"{path}: expected a GeoJSON FeatureCollection with 'world_crs' and 'features'")
    if not isinstance(doc.get("world_crs"), str):
        raise InputError(f"{path}: missing 'world_crs' (the CRS of xyz, as EPSG, PROJ or WKT text)")
    out = []
    for i, feature in enumerate(doc["features"]):
        where = f"{path}: features[{i}].properties"
        props = feature.get("properties") if isinstance(feature, dict) else None
        if not isinstance(props, dict) or not isinstance(props.get("filename"), str):
            raise InputError(f"{where}: expected an object with filename, camera, xyz, opk")
        xyz = [json_number(v, f"{where}.xyz") for v in _list3(props.get("xyz"), f"{where}.xyz")]
        opk = [math.degrees(json_number(v, f"{where}.opk")) for v in _list3(props.get("opk"), f"{where}.opk")]
        camera = props.get("camera")
        out.append(ExteriorRow(props["filename"], None if camera is None else str(camera), tuple(xyz), tuple(opk)))
    return out, doc["world_crs"]


def _list3(value: object, where: str) -> list:
    if not (isinstance(value, list) and len(value) == 3):
        raise InputError(f"{where}: expected 3 numbers, got {json_text(value)}")
    return value


def _photo_id(name: str) -> str:
    base = Path(name).name
    return base[: -len(Path(base).suffix)] if Path(base).suffix.lower() in _IMAGE_SUFFIXES else base


def _orient(
    rows: list[ExteriorRow], source: str | None, target: str | None
) -> tuple[np.ndarray, np.ndarray, str | None]:
    """Centres and M of the rows in the target CRS (rough roll-pitch-yaw and latitude-longitude moved exactly)."""
    geo, rpy = rows[0].geographic, rows[0].rpy
    if target is None and geo:
        target = utm_crs_at(
            float(np.mean([r.position[0] for r in rows])), float(np.mean([r.position[1] for r in rows]))
        )
    if target is None and rpy:
        raise InputError("roll, pitch, yaw angles need the CRS of x, y, z: give --crs or a .prj file")
    P = np.array([r.position for r in rows])
    A = np.array([r.angles for r in rows])
    if not rpy:
        if geo and source is None:
            raise InputError("omega, phi, kappa with latitude, longitude: give --crs, the CRS the angles refer to")
        M = rotation_matrix(A[:, 0], A[:, 1], A[:, 2], "deg")
        if geo:
            return geographic_to_crs(crs_object(target))(P[:, [1, 0, 2]]), M, target
        if source is not None and target is not None and crs_label(source) != crs_label(target):
            return (*reproject_orientation(crs_to_crs(crs_object(source), crs_object(target)), P, M), target)
        return P, M, target or source
    lla = P if geo else _to_geographic(P, source or target)
    ecef = ecef_to_crs(crs_object(target))
    centres, Ms = [], []
    for (lat, lon, h), (roll, pitch, yaw) in zip(lla, A):
        frame = LocalFrame(float(lat), float(lon), float(h))
        c, m = reproject_orientation(
            lambda xyz, f=frame: ecef(f.to_ecef(xyz)), np.zeros((1, 3)), pix4d_matrix(roll, pitch, yaw)[None]
        )
        centres.append(c[0])
        Ms.append(m[0])
    return np.array(centres), np.array(Ms), target


def _to_geographic(P: np.ndarray, crs: str) -> np.ndarray:
    """Latitude, longitude, height of points (E, N, h) of a projected CRS."""
    from pyproj import CRS, Transformer

    t = Transformer.from_crs(crs_object(crs), CRS("EPSG:4979"), always_xy=True)
    lon, lat, h = t.transform(P[:, 0], P[:, 1], P[:, 2])
    return np.column_stack([lat, lon, h])


def import_orthority(
    interior: str | Path,
    exterior: str | Path,
    *,
    crs: str | None = None,
    pixel_size: float | None = None,
    images: str | Path | None = None,
    radians: bool = False,
) -> ImportedProject:
    """Import orthority's interior (YAML) and exterior (CSV or GeoJSON) parameter files.

    Parameters
    ----------
    interior, exterior : str or Path
    crs : str, optional
        The output CRS; default the exterior file's (GeoJSON ``world_crs``, the CSV's ``.prj``, the UTM
        zone for latitude/longitude with roll/pitch/yaw).  For a CSV without a ``.prj`` it is the CRS of x, y, z.
    pixel_size : float, optional
        mm, for cameras without ``sensor_size``.
    images : str or Path, optional
        The images' folder (default: the exterior file's folder).
    radians : bool
        The CSV's angles are radians (orthority's ``--radians``).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> ngi = data_path("ngi/dem.tif").parent
    >>> lo25 = (ngi / "ngi_xyz_opk.prj").read_text()    # no .prj of the same name: x, y, z are in --crs
    >>> project = import_orthority(ngi / "ngi_int_param.yaml", ngi / "camera_pos_ori.txt", crs=lo25)
    >>> project.crs, [round(a, 6) for a in project.photos["3324c_2015_1004_05_0182_RGB"].angles_deg]
    ('+proj=tmerc +lat_0=0 +lon_0=25 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs=True', [-0.349216, 0.298484, -179.086702])
    """
    cameras = read_interior_yaml(interior, pixel_size=pixel_size)
    exterior = Path(exterior)
    if exterior.suffix.lower() in (".geojson", ".json"):
        rows, source = read_exterior_geojson(exterior)
    else:
        rows = read_exterior_csv(exterior, radians=radians)
        prj = exterior.with_suffix(".prj")
        source = prj.read_text(encoding="utf-8-sig").strip() if prj.is_file() else None
    if not rows:
        raise InputError(f"{exterior}: no photo")
    source_crs = None if rows[0].geographic else source
    target = crs or source_crs
    centres, M, label = _orient(rows, source_crs or crs, target)
    if images is not None and not Path(images).is_dir():
        raise InputError(f"--images: no such folder '{images}'")
    folders = [Path(images) if images is not None else exterior.parent]
    photos = {}
    for row, c, m in zip(rows, centres, M):
        cid = row.camera if row.camera is not None else (next(iter(cameras)) if len(cameras) == 1 else None)
        if cid not in cameras:
            raise InputError(
                f"{exterior}: photo {row.name!r} has the camera {cid!r}, not one of {interior}'s ({', '.join(cameras)})"
            )
        pid = _photo_id(row.name)
        if pid in photos:
            raise InputError(f"{exterior}: the photo {pid!r} is listed twice")
        photos[pid] = ImportedPhoto(pid, cid, m, c, find_image(folders, Path(row.name).name))
    notes = [
        f"orthority's parameter files {Path(interior).name} and {exterior.name}; omega, phi, kappa are photolib's."
    ]
    if rows[0].rpy:
        notes.append(
            "ROUGH orientation: roll, pitch, yaw (Pix4D's convention, as orthority reads them) moved into the CRS exactly."
        )
    if label is None:
        notes.append("No CRS: no --crs and no .prj file beside the exterior file.")
    return ImportedProject(
        "orthority",
        f"{interior} + {exterior}",
        cameras,
        photos,
        crs_label(label) if label else None,
        rough=rows[0].rpy,
        notes=notes,
    )
