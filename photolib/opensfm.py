"""OpenDroneMap and OpenSfM reconstructions as photolib projects.

OpenSfM's ``reconstruction.json`` is a list of reconstructions (the first is the largest); each
holds ``"cameras"`` (interior orientation, lengths normalised by the image's larger side s =
max(W, H)), ``"shots"`` (one per photo: ``"rotation"``, an angle-axis vector, and
``"translation"`` t of the world-to-camera motion camera = R world + t, OpenCV's camera axes x right,
y down, z forward; so the centre is -R^T t and photolib's M = diag(1, -1, -1) R) and
``"reference_lla"``.  The world frame depends on who wrote the file:

- **OpenSfM** (:func:`import_opensfm`): topocentric east-north-up at ``reference_lla`` (WGS 84,
  ellipsoidal altitude).  Centres and rotations are moved exactly into the output CRS through
  geocentric coordinates (:func:`photolib.geodesy.reproject_orientation`): the grid's convergence
  (0.86 degrees in the example) and the frame's tilt away from the origin are taken into account.
- **OpenDroneMap** (:func:`import_odm`, a dataset folder): ODM rewrites the reconstruction into a
  frame aligned with its UTM grid: east/north/up offsets from a UTM point with whole-metre
  coordinates, whose geodetic position is ``reference_lla``.  So UTM = that point + the local
  coordinates, rotations unchanged.  The CRS is the DSM's (``odm_dem/dsm.tif``, read by photolib's
  GeoTIFF reader), else ``odm_georeferencing/coords.txt``'s, else the UTM zone of ``reference_lla``.

Cameras (:func:`opensfm_lens`): ``perspective`` and ``brown`` by :func:`photolib.brown.from_opensfm`
(exact and reversible by :func:`photolib.brown.to_opensfm`), ``simple_radial`` and ``radial`` as
Brown-Conrady with the missing coefficients 0, ``fisheye`` and ``fisheye_opencv`` as
:class:`photolib.fisheye.FisheyeModel`.  The normalised lengths become mm through a pixel size
(:func:`photolib.exif.pixel_size_for`: ``--pixel-size``, the photos' EXIF, the camera table
:data:`photolib.imported.KNOWN_SENSORS`, or :data:`photolib.imported.DEFAULT_PIXEL_SIZE`).

Tie observations: OpenSfM's ``tracks.csv`` beside the reconstruction (normalised image
coordinates x, y; col = x s + (W - 1)/2, row = y s + (H - 1)/2), for the tracks the reconstruction
triangulated, seen in two or more of its photos.

Examples
--------
>>> from photolib.workbook.datasets import data_path
>>> odm = import_odm(data_path("odm/PROVENANCE.md").parent)
>>> odm.crs, len(odm.photos)
('EPSG:32651', 4)
>>> p = odm.photos["100_0005_0018"]
>>> [round(float(v), 3) for v in p.centre], [round(a, 3) for a in p.angles_deg]
([292746.19, 2731093.469, 186.56], [-2.728, -30.083, -93.729])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._checks import json_number, json_text, shorten
from .brown import from_opensfm
from .distortion import LensModel
from .errors import InputError
from .exif import pixel_size_for
from .fisheye import FisheyeModel
from .geodesy import (
    LocalFrame,
    crs_label,
    crs_object,
    crs_to_crs,
    geographic_to_crs,
    reproject_orientation,
    utm_crs_at,
)
from .geotiff import crs_from_geo_keys, geo_keys
from .imported import (
    ImportedCamera,
    ImportedPhoto,
    ImportedProject,
    find_image,
    matrix_from_opencv,
    read_json_file,
    rodrigues,
)
from .orientation import Camera
from .sensor import Sensor

__all__ = [
    "OPENSFM_PROJECTIONS",
    "WHOLE_METRE_TOLERANCE",
    "Reconstruction",
    "read_reconstruction",
    "opensfm_lens",
    "read_tracks",
    "import_opensfm",
    "import_odm",
    "odm_crs",
    "geotiff_crs",
]

#: OpenSfM projection -> (its keys, with OpenSfM's default 0 for a coefficient left out).
OPENSFM_PROJECTIONS: dict[str, tuple[str, ...]] = {
    "perspective": ("focal", "k1", "k2"),
    "brown": ("focal_x", "focal_y", "c_x", "c_y", "k1", "k2", "k3", "p1", "p2"),
    "simple_radial": ("focal_x", "focal_y", "c_x", "c_y", "k1"),
    "radial": ("focal_x", "focal_y", "c_x", "c_y", "k1", "k2"),
    "fisheye": ("focal", "k1", "k2"),
    "fisheye_opencv": ("focal_x", "focal_y", "c_x", "c_y", "k1", "k2", "k3", "k4"),
}

#: The keys without a default (the focal length).
_REQUIRED = {"focal", "focal_x", "focal_y"}

#: How close (m) ``reference_lla`` must project to whole metres to be OpenDroneMap's UTM offset.
WHOLE_METRE_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Reconstruction:
    """The first reconstruction of an OpenSfM ``reconstruction.json``, checked.

    Attributes
    ----------
    path : Path
    cameras : dict of str -> dict
        The camera entries as written.
    shots : dict of str -> (ndarray (3, 3), ndarray (3,), str)
        photolib's M in the file's world frame, the centre (m) and the camera id of each shot.
    reference : (float, float, float) or None
        ``reference_lla``: latitude, longitude (degrees), altitude (m); None if absent.
    point_ids : frozenset of str
        The ids of the reconstructed 3D points (tracks).
    others : int
        How many further (smaller) reconstructions the file holds (not imported).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> rec = read_reconstruction(data_path("odm/opensfm/reconstruction.json"))
    >>> rec.reference, len(rec.shots), rec.others
    ((24.680944366323203, 120.9505624780138, 0.0), 4, 0)
    """

    path: Path
    cameras: dict
    shots: dict
    reference: tuple[float, float, float] | None
    point_ids: frozenset
    others: int


def read_reconstruction(path: str | Path) -> Reconstruction:
    """Read and check an OpenSfM ``reconstruction.json`` (its first, largest reconstruction).

    Raises
    ------
    InputError
        Not JSON, not a list of reconstructions, no shots, a shot without a valid rotation,
        translation or camera; each message names the file and the entry.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> M, centre, camera = read_reconstruction(data_path("odm/opensfm/reconstruction.json")).shots["100_0005_0018"]
    >>> centre.round(3).tolist(), camera                  # -R^T t, in ODM's local frame
    ([114.19, -75.531, 186.56], 'v2 dji fc6310r 5472 3648 brown 0.6666')
    """
    path = Path(path)
    doc = read_json_file(path, "the OpenSfM reconstruction")
    if not (isinstance(doc, list) and doc and all(isinstance(r, dict) for r in doc)):
        raise InputError(
            f"{path}: an OpenSfM reconstruction.json is a list of reconstructions [{{...}}], got {json_text(doc)}"
        )
    rec = doc[0]
    cameras, shots = rec.get("cameras"), rec.get("shots")
    if not isinstance(cameras, dict) or not isinstance(shots, dict) or not shots:
        raise InputError(f"{path}: the reconstruction needs 'cameras' and 'shots' objects, with at least one shot")
    out = {}
    for sid, s in shots.items():
        where = f"{path}: shots[{shorten(sid)}]"
        if not isinstance(s, dict):
            raise InputError(f"{where}: expected an object with rotation, translation, camera")
        if s.get("camera") not in cameras:
            raise InputError(f"{where}.camera: {json_text(s.get('camera'))} is not one of the file's cameras")
        R = rodrigues(s.get("rotation"), f"{where}.rotation")
        t = np.array([json_number(v, f"{where}.translation") for v in _three(s.get("translation"), where)])
        out[sid] = (matrix_from_opencv(R), -R.T @ t, s["camera"])
    points = rec.get("points", {})
    return Reconstruction(
        path, cameras, out, _reference(rec, path), frozenset(points if isinstance(points, dict) else ()), len(doc) - 1
    )


def _three(value: object, where: str) -> list:
    if not (isinstance(value, list) and len(value) == 3):
        raise InputError(f"{where}.translation: expected 3 numbers, got {json_text(value)}")
    return value


def _reference(rec: dict, path: Path) -> tuple[float, float, float] | None:
    ref = rec.get("reference_lla")
    if ref is None:
        return None
    if not isinstance(ref, dict):
        raise InputError(f"{path}: reference_lla: expected an object with latitude, longitude, altitude")
    lat, lon, alt = (
        json_number(ref.get(k), f"{path}: reference_lla.{k}") for k in ("latitude", "longitude", "altitude")
    )
    if abs(lat) > 90 or abs(lon) > 360:
        raise InputError(f"{path}: reference_lla ({lat}, {lon}) is not a latitude and longitude in degrees")
    return lat, lon, alt


def opensfm_lens(entry: object, *, name: str, pixel_size: float) -> tuple[Camera, Sensor, LensModel]:
    """The camera, pixel grid and lens model of an OpenSfM camera entry.

    Parameters
    ----------
    entry : dict
        ``projection_type`` (one of :data:`OPENSFM_PROJECTIONS`), ``width``, ``height`` and the
        projection's keys; a coefficient left out is 0 (as OpenSfM reads it).
    name : str
        The camera id.
    pixel_size : float
        mm.

    Returns
    -------
    camera, sensor, lens
        f = focal s p, x0 = c_x s p, y0 = -c_y s p (mm, s = max(W, H)).

    Raises
    ------
    InputError
        An unknown projection, a missing focal length or image size, focal_x != focal_y.

    Examples
    --------
    >>> cam, sensor, lens = opensfm_lens({"projection_type": "fisheye", "width": 1000, "height": 800,
    ...                                   "focal": 0.5, "k1": -0.02}, name="fish", pixel_size=0.002)
    >>> cam, lens.coefficients
    (Camera(x0=0.0, y0=0.0, f=1.0, name='fish'), {'k1': -0.02, 'k2': 0.0, 'k3': 0.0, 'k4': 0.0})
    """
    where = f"OpenSfM camera {name!r}"
    if not isinstance(entry, dict):
        raise InputError(f"{where}: expected an object, got {json_text(entry)}")
    proj = entry.get("projection_type", "perspective")
    if proj not in OPENSFM_PROJECTIONS:
        raise InputError(
            f"{where}: projection_type {json_text(proj)} is not one photolib reads "
            f"({', '.join(OPENSFM_PROJECTIONS)}); spherical and dual cameras are not frame cameras"
        )
    for key in ("width", "height", *(k for k in OPENSFM_PROJECTIONS[proj] if k in _REQUIRED)):
        if key not in entry:
            raise InputError(f"{where}: missing key {key!r} of the {proj!r} projection")
    W, H = (int(json_number(entry[k], f"{where}.{k}")) for k in ("width", "height"))
    v = {k: json_number(entry.get(k, 0.0), f"{where}.{k}") for k in OPENSFM_PROJECTIONS[proj]}
    if proj in ("perspective", "brown"):
        lens = from_opensfm({"projection_type": proj, **v}, W, H, pixel_size=pixel_size, name=name)
        return lens.camera, lens.sensor, lens
    if proj in ("simple_radial", "radial"):
        full = {"k2": 0.0, "k3": 0.0, "p1": 0.0, "p2": 0.0, **v}
        lens = from_opensfm({"projection_type": "brown", **full}, W, H, pixel_size=pixel_size, name=name)
        return lens.camera, lens.sensor, lens
    if proj == "fisheye":
        v.update(focal_x=v["focal"], focal_y=v["focal"], c_x=0.0, c_y=0.0)
    if v["focal_x"] != v["focal_y"]:
        raise InputError(f"{where}: focal_x and focal_y differ; photolib's cameras have one focal length")
    unit = max(W, H) * pixel_size
    camera = Camera(v["c_x"] * unit, 0.0 - v["c_y"] * unit, v["focal_x"] * unit, name=name)
    sensor = Sensor(W, H, pixel_size, name=name)
    return camera, sensor, FisheyeModel(camera, sensor, **{k: v.get(k, 0.0) for k in ("k1", "k2", "k3", "k4")})


def read_tracks(path: Path, rec: Reconstruction, cameras: dict[str, ImportedCamera]) -> dict:
    r"""The tie observations of OpenSfM's ``tracks.csv``: track id -> shot id -> (col, row) px.

    Only tracks the reconstruction triangulated (its ``"points"``), in its shots, seen in two or more.

    Raises
    ------
    InputError
        An unknown version line or a malformed row (naming the line).

    Examples
    --------
    >>> import json, math, tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> shot = {"rotation": [math.pi, 0, 0], "translation": [0, 0, 50], "camera": "c"}
    >>> rec = [{"cameras": {"c": {"projection_type": "perspective", "width": 1000, "height": 800, "focal": 1.0}},
    ...         "shots": {"a": shot, "b": shot}, "points": {"7": {}}}]
    >>> _ = (folder / "reconstruction.json").write_text(json.dumps(rec))
    >>> row = "{}\t7\t0\t{}\t0.0\t0.01\t1\t1\t1\t-1\t-1"
    >>> _ = (folder / "tracks.csv").write_text("\n".join(["OPENSFM_TRACKS_VERSION_v2", row.format("a", 0.0), row.format("b", 0.1)]))
    >>> cams = {"c": import_opensfm(folder / "reconstruction.json").cameras["c"]}
    >>> read_tracks(folder / "tracks.csv", read_reconstruction(folder / "reconstruction.json"), cams)
    {'7': {'a': (499.5, 399.5), 'b': (599.5, 399.5)}}
    """
    lines = path.read_text(encoding="utf-8-sig").splitlines()
    fields_per_version = {
        "OPENSFM_TRACKS_VERSION_v0": 8,
        "OPENSFM_TRACKS_VERSION_v1": 9,
        "OPENSFM_TRACKS_VERSION_v2": 11,
    }
    start, n_fields = 0, 8
    if lines and lines[0].startswith("OPENSFM_TRACKS_VERSION"):
        if lines[0].strip() not in fields_per_version:
            raise InputError(f"{path}: unknown tracks version {shorten(lines[0].strip())}")
        start, n_fields = 1, fields_per_version[lines[0].strip()]
    tracks: dict[str, dict[str, tuple[float, float]]] = {}
    for k, line in enumerate(lines[start:], start + 1):
        if not line.strip():
            continue
        f = line.split("\t")
        if len(f) != n_fields:
            raise InputError(f"{path}, line {k}: expected {n_fields} tab-separated fields, got {len(f)}")
        shot, track = f[0], f[1]
        if shot not in rec.shots or track not in rec.point_ids:
            continue
        try:
            x, y = float(f[3]), float(f[4])
        except ValueError:
            raise InputError(f"{path}, line {k}: x, y must be numbers, got {shorten(f[3])}, {shorten(f[4])}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InputError(f"{path}, line {k}: x, y must be finite numbers")
        s = cameras[rec.shots[shot][2]].sensor
        size = max(s.width_px, s.height_px)
        tracks.setdefault(track, {}).setdefault(
            shot, (x * size + (s.width_px - 1) / 2, y * size + (s.height_px - 1) / 2)
        )
    return {t: obs for t, obs in tracks.items() if len(obs) >= 2}


def _cameras(rec: Reconstruction, pixel_size: float | None, folders: list[Path]) -> dict[str, ImportedCamera]:
    """The reconstruction's cameras used by its shots, with their pixel sizes (and where they came from)."""
    out = {}
    for cid in dict.fromkeys(s[2] for s in rec.shots.values()):
        entry = rec.cameras[cid]
        if not isinstance(entry, dict) or "width" not in entry or "height" not in entry:
            raise InputError(f"{rec.path}: camera {shorten(cid)} needs 'width' and 'height' (the image size, px)")
        W, H = (int(json_number(entry[k], f"{rec.path}: cameras[{shorten(cid)}].{k}")) for k in ("width", "height"))
        shot = next(sid for sid, s in rec.shots.items() if s[2] == cid)
        p, why = pixel_size_for(pixel_size, cid, W, H, find_image(folders, shot))
        name = cid[3:] if cid.startswith("v2 ") else cid
        camera, sensor, lens = opensfm_lens(entry, name=name, pixel_size=p)
        out[cid] = ImportedCamera(name, camera, sensor, lens, why)
    return out


def _project(
    rec: Reconstruction, kind: str, cameras: dict, centres: np.ndarray, M: np.ndarray, images: list[Path]
) -> ImportedProject:
    photos = {
        sid: ImportedPhoto(sid, cameras[s[2]].id, m, c, find_image(images, sid))
        for (sid, s), c, m in zip(rec.shots.items(), centres, M)
    }
    project = ImportedProject(kind, str(rec.path), {c.id: c for c in cameras.values()}, photos, crs=None)
    tracks = rec.path.parent / "tracks.csv"
    if tracks.is_file():
        project.points = read_tracks(tracks, rec, cameras)
        project.notes.append(f"Tie observations: the triangulated tracks of {tracks.name} seen in two or more photos.")
    if rec.others:
        project.notes.append(f"The file holds {rec.others} further, smaller reconstruction(s): not imported.")
    return project


def _image_folders(images: str | Path | None, *defaults: Path) -> list[Path]:
    if images is not None:
        folder = Path(images)
        if not folder.is_dir():
            raise InputError(f"--images: no such folder '{images}'")
        return [folder]
    return [d for d in defaults if d.is_dir()]


def import_opensfm(
    path: str | Path, *, crs: str | None = None, pixel_size: float | None = None, images: str | Path | None = None
) -> ImportedProject:
    """Import a plain OpenSfM ``reconstruction.json`` (topocentric at its ``reference_lla``).

    Parameters
    ----------
    path : str or Path
        The file.
    crs : str, optional
        The output CRS (projected, metres; EPSG code, PROJ string or WKT); default the UTM zone of
        ``reference_lla``.  Without ``reference_lla`` the reconstruction's own frame is kept (no CRS).
    pixel_size : float, optional
        mm; default from the photos' EXIF or the camera table (:func:`photolib.exif.pixel_size_for`).
    images : str or Path, optional
        The folder of the images (default ``images/`` beside the file, as in an OpenSfM dataset).

    Returns
    -------
    ImportedProject
        Centres and rotations exactly in the CRS (:func:`photolib.geodesy.reproject_orientation`).

    Examples
    --------
    A camera 50 m above reference_lla on the equator at 3 E (UTM 31's central meridian), looking down:

    >>> import json, math, tempfile
    >>> path = Path(tempfile.mkdtemp()) / "reconstruction.json"
    >>> shot = {"rotation": [math.pi, 0, 0], "translation": [0, 0, 50], "camera": "c"}
    >>> camera = {"projection_type": "perspective", "width": 100, "height": 80, "focal": 1.0}
    >>> ref = {"latitude": 0.0, "longitude": 3.0, "altitude": 0.0}
    >>> _ = path.write_text(json.dumps([{"cameras": {"c": camera}, "shots": {"a": shot}, "reference_lla": ref}]))
    >>> project = import_opensfm(path, pixel_size=0.01)
    >>> p = project.photos["a"]
    >>> project.crs, (p.centre.round(6) + 0.0).tolist(), [round(a, 9) + 0.0 for a in p.angles_deg]
    ('EPSG:32631', [500000.0, 0.0, 50.0], [0.0, 0.0, 0.0])
    """
    rec = read_reconstruction(path)
    folders = _image_folders(images, rec.path.parent / "images", rec.path.parent.parent / "images")
    cameras = _cameras(rec, pixel_size, folders)
    centres = np.array([s[1] for s in rec.shots.values()])
    M = np.array([s[0] for s in rec.shots.values()])
    if rec.reference is None:
        project = _project(rec, "opensfm", cameras, centres, M, folders)
        project.notes.insert(0, "No reference_lla: the reconstruction's own frame is kept (arbitrary scale and axes).")
        return project
    lat, lon, alt = rec.reference
    target = crs or utm_crs_at(lat, lon)
    frame = LocalFrame(lat, lon, alt)
    centres, M = reproject_orientation(frame.to_crs(crs_object(target)), centres, M)
    project = _project(rec, "opensfm", cameras, centres, M, folders)
    project.crs = crs_label(target)
    project.notes.insert(
        0,
        f"Topocentric frame at reference_lla ({lat}, {lon}, {alt} m, WGS 84) moved into {project.crs} through "
        "geocentric coordinates: centres exactly, rotations by the rotation part of the map's Jacobian at each "
        "centre (the grid convergence included); Z is reference_lla's altitude plus the height above its "
        "ellipsoid point (OpenSfM takes GPS altitudes as ellipsoidal heights).",
    )
    if _whole_metres(geographic_to_crs(crs_object(utm_crs_at(lat, lon))), lon, lat, alt) is not None:
        project.notes.append(
            "reference_lla projects to whole metres of its UTM zone, as OpenDroneMap's UTM-aligned "
            "reconstruction.json does: if this file comes from OpenDroneMap, import its dataset folder instead."
        )
    return project


def _whole_metres(to_crs, lon: float, lat: float, alt: float) -> tuple[float, float] | None:
    """The projected (E, N) of a point if both are whole metres (within WHOLE_METRE_TOLERANCE), else None."""
    E, N, _ = to_crs(np.array([[lon, lat, alt]]))[0]
    ok = all(abs(v - round(v)) <= WHOLE_METRE_TOLERANCE for v in (E, N))
    return (float(round(E)), float(round(N))) if ok else None


def geotiff_crs(path: Path) -> str:
    """The projected CRS of a GeoTIFF (photolib's GeoKey reader, header only): ``"EPSG:<code>"`` or a PROJ string.

    Raises
    ------
    InputError
        The header cannot be read, or holds no projected CRS photolib knows.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> geotiff_crs(data_path("ngi/dem.tif"))               # a user-defined transverse Mercator (Lo25)
    '+proj=tmerc +lat_0=0 +lon_0=25 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m'
    """
    import tifffile

    try:
        with tifffile.TiffFile(path) as tif:
            tags = {t.code: t.value for t in tif.pages[0].tags}
    except Exception as e:  # tifffile raises anything for a damaged file
        raise InputError(
            f"{path}: cannot read the GeoTIFF header ({e.__class__.__name__}: {shorten(str(e), 80)})"
        ) from None
    crs = crs_from_geo_keys(geo_keys(tags, path))
    if crs is None:
        raise InputError(
            f"{path}: no projected CRS photolib knows (an EPSG code or a transverse Mercator) in its GeoKeys"
        )
    return f"EPSG:{crs.epsg}" if crs.epsg is not None else crs.to_proj()


def odm_crs(folder: Path, reference: tuple[float, float, float] | None) -> tuple[str, str]:
    """The CRS of an OpenDroneMap dataset and where it came from: the DSM's, coords.txt's, or the UTM zone.

    Raises
    ------
    InputError
        A DSM or coords.txt that cannot be read, or that has no CRS photolib knows.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> odm_crs(data_path("odm/PROVENANCE.md").parent, None)
    ('EPSG:32651', 'the CRS of odm_dem/dsm.tif')
    """
    for name in ("dsm.tif", "dtm.tif"):
        dem = folder / "odm_dem" / name
        if dem.is_file():
            return geotiff_crs(dem), f"the CRS of {dem.relative_to(folder).as_posix()}"
    coords = folder / "odm_georeferencing" / "coords.txt"
    if coords.is_file():
        words = coords.read_text(encoding="utf-8", errors="replace").split()
        if len(words) >= 3 and words[0] == "WGS84" and words[1] == "UTM" and words[2][:-1].isdigit():
            zone, hemisphere = int(words[2][:-1]), words[2][-1].upper()
            return f"EPSG:{(32600 if hemisphere == 'N' else 32700) + zone}", f"{coords.relative_to(folder).as_posix()}"
        raise InputError(
            f"{coords}: expected 'WGS84 UTM <zone><N|S>' on its first line, got {shorten(' '.join(words[:3]))}"
        )
    if reference is None:
        raise InputError(f"{folder}: no odm_dem/dsm.tif, no odm_georeferencing/coords.txt and no reference_lla: no CRS")
    return utm_crs_at(reference[0], reference[1]), "the UTM zone of reference_lla (no DSM found)"


def import_odm(
    folder: str | Path, *, crs: str | None = None, pixel_size: float | None = None, images: str | Path | None = None
) -> ImportedProject:
    """Import an OpenDroneMap dataset folder (``opensfm/reconstruction.json`` in ODM's UTM-aligned frame).

    Parameters
    ----------
    folder : str or Path
        The dataset folder (with ``opensfm/``, ``odm_dem/``, ``images/``).
    crs : str, optional
        The output CRS; default the dataset's (:func:`odm_crs`).  Another CRS is reached exactly
        (:func:`photolib.geodesy.reproject_orientation`).
    pixel_size : float, optional
        mm (see :func:`import_opensfm`).
    images : str or Path, optional
        The images' folder (default ``images/`` of the dataset).

    Returns
    -------
    ImportedProject
        UTM = the whole-metre point of ``reference_lla`` + the local coordinates, rotations as they are.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> project = import_odm(data_path("odm/PROVENANCE.md").parent)
    >>> project.crs, project.photos["100_0005_0140"].centre.round(3).tolist()
    ('EPSG:32651', [292722.239, 2731034.5, 186.505])
    """
    folder = Path(folder)
    rec = read_reconstruction(folder / "opensfm" / "reconstruction.json")
    folders = _image_folders(images, folder / "images")
    cameras = _cameras(rec, pixel_size, folders)
    if rec.reference is None:
        raise InputError(f"{rec.path}: no reference_lla, so not a georeferenced OpenDroneMap reconstruction")
    label, where = odm_crs(folder, rec.reference)
    lat, lon, alt = rec.reference
    E, N, _ = geographic_to_crs(crs_object(label))(np.array([[lon, lat, alt]]))[0]
    whole = _whole_metres(geographic_to_crs(crs_object(label)), lon, lat, alt)
    offset = np.array([*(whole or (E, N)), alt])
    centres = np.array([s[1] for s in rec.shots.values()]) + offset
    M = np.array([s[0] for s in rec.shots.values()])
    notes = [
        f"OpenDroneMap's UTM-aligned frame: {label} ({where}) = ({offset[0]:.3f}, {offset[1]:.3f}, {alt:g}) + the "
        f"local coordinates, rotations unchanged; reference_lla ({lat}, {lon}) projects to ({E:.4f}, {N:.4f})"
        + (", whole metres as ODM writes it (checked to 1 mm)." if whole is not None else ".")
    ]
    if whole is None:
        notes.append(
            f"Warning: reference_lla projects to ({E:.4f}, {N:.4f}) in {label}, not to whole metres as OpenDroneMap "
            "writes it: this reconstruction may not be in ODM's UTM-aligned frame (if it is OpenSfM's topocentric "
            "one, import the reconstruction.json file itself)."
        )
    if crs is not None and crs_label(crs) != label:
        centres, M = reproject_orientation(crs_to_crs(crs_object(label), crs_object(crs)), centres, M)
        notes.append(
            f"Moved from {label} into {crs_label(crs)} exactly (centres, and rotations by the map's Jacobian)."
        )
        label = crs_label(crs)
    project = _project(rec, "odm", cameras, centres, M, folders)
    project.crs = label
    project.notes[:0] = notes
    project.source = str(folder)
    return project
