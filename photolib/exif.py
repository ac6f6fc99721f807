"""Photos' EXIF and XMP tags (DJI drones): a camera and a *rough* orientation from GPS and gimbal angles.

:func:`read_photo_tags` reads a TIFF's tags with tifffile (the EXIF and GPS directories, GDAL's
``EXIF_*`` metadata items, the XMP packet) or a JPEG's APP1 segments (EXIF through tifffile, the XMP
packet as XML).  DJI writes into XMP (namespace ``drone-dji``) the GPS position
(``GpsLatitude``, ``GpsLongtitude`` [sic], ``AbsoluteAltitude``), the gimbal's
``GimbalRollDegree``, ``GimbalPitchDegree``, ``GimbalYawDegree``, ``CalibratedFocalLength`` and
``CalibratedOpticalCenterX/Y`` (px of the full frame) and ``DewarpData``
(``date;fx,fy,cx,cy,k1,k2,p1,p2,k3``: focal lengths and the principal point's offset from the centre
in px of the full frame, Brown-Conrady coefficients in OpenCV's form).

**Gimbal angles -> omega, phi, kappa** (:func:`gimbal_matrix`).  DJI's angles are aerospace
yaw-pitch-roll of the camera: yaw psi is the heading of the optical axis, degrees clockwise from
north; pitch theta its elevation (0 at the horizon, -90 straight down); roll about the optical axis
(right side down positive).  With the camera's body frame x = optical axis, y = image right, z = image
down, the local north-east-down frame gets R_ned = Rz(psi) Ry(theta) Rx(roll) (active rotations about
z, y, x); then OpenCV's camera axes (x right, y down, z forward) in east-north-up are

    R_enu_from_cam = N Rz(psi) Ry(theta) Rx(roll) B,   N = [[0,1,0],[1,0,0],[0,0,-1]],  B = [[0,0,1],[1,0,0],[0,1,0]],

and photolib's M (local east-north-up -> image, y up, looking along -z) is diag(1, -1, -1) R_enu_from_cam^T.
A nadir photo (pitch -90) with yaw 0 has its image top to the north: omega = phi = kappa = 0.  The
local frame at each photo is then moved into the projected CRS exactly
(:func:`photolib.geodesy.reproject_orientation`: grid convergence and scale), so the result is as
good as the tags: GPS positions of about a metre (RTK: centimetres), gimbal angles of about a degree,
yaw relative to the drone's compass north, roll reported as 0 by stabilised gimbals.  On the
OpenDroneMap example the rough orientation is within 0.05 m and 1.2 degrees of ODM's adjusted one.

orthority's CSV roll, pitch, yaw (Pix4D's convention: the drone's body frame with the camera looking
down at (0, 0, 0)) are :func:`pix4d_matrix`; orthority converts DJI's gimbal angles to it by pitch + 90.

Examples
--------
>>> np.round(gimbal_matrix(0.0, -90.0, 0.0), 12).tolist() == np.eye(3).tolist()   # nadir, image top to the north
True
>>> from photolib.workbook.datasets import data_path
>>> tags = read_photo_tags(data_path("odm/images/100_0005_0018.tif"))
>>> tags.model, tags.gps, tags.gimbal
('FC6310R', (24.68027804, 120.9517016, 186.57), (0.0, -60.0, 92.9))
"""

from __future__ import annotations

import io
import math
import re
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._checks import shorten
from .brown import BrownConrady
from .errors import InputError
from .geodesy import LocalFrame, crs_label, crs_object, ecef_to_crs, reproject_orientation, utm_crs_at
from .imported import (
    DEFAULT_PIXEL_SIZE,
    ImportedCamera,
    ImportedPhoto,
    ImportedProject,
    table_pixel_size,
)
from .orientation import Camera
from .rotation import R1, R2, R3
from .sensor import Sensor

__all__ = [
    "DJI",
    "PhotoTags",
    "read_photo_tags",
    "gimbal_matrix",
    "pix4d_matrix",
    "pixel_size_for",
    "import_exif",
    "IMAGE_SUFFIXES",
]

#: DJI's XMP namespace.
DJI = "http://www.dji.com/drone-dji/1.0/"

#: File endings read as photos.
IMAGE_SUFFIXES = (".jpg", ".jpeg", ".tif", ".tiff")

_N = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # north-east-down -> east-north-up
_B = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # camera (right, down, forward) -> body
_C_BB = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # Pix4D: image (x right, y up, z back) -> body
_FLIP = np.diag([1.0, -1.0, -1.0])

#: EXIF focal-plane resolution units (tag 41488) -> mm.
_RESOLUTION_UNIT_MM = {2: 25.4, 3: 10.0, 4: 1.0}


@dataclass(frozen=True)
class PhotoTags:
    """What a photo's EXIF and XMP tags say about its camera and orientation (None where a tag is absent).

    Attributes
    ----------
    path : Path
    width_px, height_px : int
        The image's size.
    make, model : str or None
    full_size : (int, int) or None
        EXIF PixelXDimension, PixelYDimension: the size the calibration tags refer to (DJI: the full frame).
    focal_mm, focal_35mm : float or None
        EXIF FocalLength (mm), FocalLengthIn35mmFilm.
    focal_plane_px_per_mm : float or None
        EXIF FocalPlaneXResolution in pixels per mm (of ``full_size``).
    gps : (float, float, float) or None
        Latitude, longitude (degrees, WGS 84) and altitude (m): DJI's XMP, else EXIF GPS.
    gimbal : (float, float, float) or None
        DJI's gimbal roll, pitch, yaw, degrees.
    calibrated : (float, float, float) or None
        DJI's CalibratedFocalLength, CalibratedOpticalCenterX, Y (px of ``full_size``).
    dewarp : tuple of 9 float or None
        DJI's DewarpData fx, fy, cx, cy, k1, k2, p1, p2, k3.
    dewarped : bool
        DJI's DewarpFlag = 1: the image was already undistorted.
    xmp : dict
        Every XMP property, ``{namespace}name`` -> text.

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> tags = read_photo_tags(data_path("odm/images/100_0005_0140.tif"))
    >>> tags.full_size, tags.calibrated, tags.dewarp[:4]
    ((5472, 3648), (3666.666504, 2736.0, 1824.0), (3657.02, 3650.62, -4.03, 23.1))
    """

    path: Path
    width_px: int
    height_px: int
    make: str | None = None
    model: str | None = None
    full_size: tuple[int, int] | None = None
    focal_mm: float | None = None
    focal_35mm: float | None = None
    focal_plane_px_per_mm: float | None = None
    gps: tuple[float, float, float] | None = None
    gimbal: tuple[float, float, float] | None = None
    calibrated: tuple[float, float, float] | None = None
    dewarp: tuple[float, ...] | None = None
    dewarped: bool = False
    xmp: dict = field(default_factory=dict, repr=False)


# --------------------------------------------------------------------------- reading the tags


def _number(value: object) -> float | None:
    """A tag value as one float: a number, a rational (num, den), GDAL's ``"(8.8)"``, a text number."""
    values = _numbers(value)
    return values[0] if values and len(values) == 1 else None


def _numbers(value: object) -> tuple[float, ...] | None:
    """A tag value as floats: rationals (num, den, num, den, ...) as tifffile gives them, GDAL's ``"(24) (40) (49.0009)"``."""
    if isinstance(value, bytes):
        value = value.decode("ascii", "replace")
    if isinstance(value, str):
        found = re.findall(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", value)
        return tuple(float(v) for v in found) or None
    if isinstance(value, (int, float)):
        return (float(value),)
    if isinstance(value, (tuple, list)) and value and all(isinstance(v, (int, float)) for v in value):
        if len(value) % 2 == 0 and all(isinstance(v, int) for v in value):  # rationals
            return tuple(n / d if d else math.nan for n, d in zip(value[::2], value[1::2]))
        return tuple(float(v) for v in value)
    return None


def _text(value: object) -> str | None:
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    return value.strip("\x00 ").strip() or None if isinstance(value, str) else None


def _xmp_properties(packet: str) -> dict[str, str]:
    """Every property of an XMP packet (attributes and simple elements), ``{namespace}name`` -> text."""
    start, end = packet.find("<x:xmpmeta"), packet.rfind("</x:xmpmeta>")
    if start < 0 or end < 0:
        return {}
    try:
        root = ElementTree.fromstring(packet[start : end + len("</x:xmpmeta>")])
    except ElementTree.ParseError:
        return {}
    out = {}
    for element in root.iter():
        for key, value in element.attrib.items():
            out.setdefault(key, value.strip())
        if element.text and element.text.strip() and not list(element):
            out.setdefault(element.tag, element.text.strip())
    return out


def _gdal_exif(text: str) -> dict[str, str]:
    """GDAL's ``EXIF_*`` metadata items (a TIFF written by GDAL keeps EXIF there): name -> text."""
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError:
        return {}
    return {
        item.get("name", "")[5:]: item.text or ""
        for item in root.iter("Item")
        if item.get("name", "").startswith("EXIF_") and item.get("role") is None
    }


def _tiff_tags(path: Path) -> tuple[int, int, dict, str]:
    """(width, height, EXIF name -> value, XMP packet) of a TIFF file, from its first page's tags."""
    import tifffile

    with tifffile.TiffFile(path) as tif:
        page = tif.pages[0]
        tags = {t.name: t.value for t in page.tags}
        height, width = page.shape[:2]
    exif: dict = {}
    gdal = tags.get("GDAL_METADATA")
    if isinstance(gdal, str):
        exif.update(_gdal_exif(gdal))
    for key in ("Make", "Model"):
        if key in tags:
            exif[key] = tags[key]
    for directory in ("ExifTag", "GPSTag"):
        if isinstance(tags.get(directory), dict):
            exif.update(tags[directory])
    xmp = tags.get("XMP", b"")
    return width, height, exif, xmp.decode("utf-8", "replace") if isinstance(xmp, bytes) else str(xmp)


def _jpeg_tags(path: Path) -> tuple[int, int, dict, str]:
    """(width, height, EXIF name -> value, XMP packet) of a JPEG file, from its APP1 segments and frame header."""
    data = path.read_bytes()
    if data[:2] != b"\xff\xd8":
        raise InputError(f"{path}: not a JPEG file (no start-of-image marker)")
    width = height = 0
    exif: dict = {}
    xmp, k = "", 2
    while k + 4 <= len(data) and data[k] == 0xFF:
        marker, size = data[k + 1], int.from_bytes(data[k + 2 : k + 4], "big")
        body = data[k + 4 : k + 2 + size]
        if marker == 0xE1 and body.startswith(b"Exif\x00\x00"):
            exif.update(_exif_block(body[6:]))
        elif marker == 0xE1 and body.startswith(b"http://ns.adobe.com/xap/1.0/\x00"):
            xmp = body[29:].decode("utf-8", "replace")
        elif 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC) and len(body) >= 5:
            height, width = int.from_bytes(body[1:3], "big"), int.from_bytes(body[3:5], "big")
        if marker == 0xDA:  # start of scan: no more headers
            break
        k += 2 + size
    if not (width and height):
        raise InputError(f"{path}: no JPEG frame header (image size) found")
    return width, height, exif, xmp


def _exif_block(tiff: bytes) -> dict:
    """The tags of a JPEG's EXIF block (a TIFF structure): IFD0's make and model, the EXIF and GPS directories."""
    import logging

    import tifffile

    log = logging.getLogger("tifffile")
    level = log.level
    log.setLevel(logging.CRITICAL)
    try:
        with tifffile.TiffFile(io.BytesIO(tiff)) as tif:
            tags = {t.name: t.value for t in tif.pages[0].tags}
    except Exception:  # a damaged EXIF block: the XMP may still say everything
        return {}
    finally:
        log.setLevel(level)
    out = {k: tags[k] for k in ("Make", "Model") if k in tags}
    for directory in ("ExifTag", "GPSTag"):
        if isinstance(tags.get(directory), dict):
            out.update(tags[directory])
    return out


def read_photo_tags(path: str | Path) -> PhotoTags:
    """Read a photo's EXIF and XMP tags (TIFF or JPEG).

    Raises
    ------
    InputError
        The file is missing or not a readable TIFF or JPEG (naming it).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> read_photo_tags(data_path("odm/images/100_0005_0136.tif")).gimbal     # roll, pitch, yaw
    (0.0, -60.0, -175.8)
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such photo")
    try:
        if path.suffix.lower() in (".jpg", ".jpeg"):
            width, height, exif, packet = _jpeg_tags(path)
        else:
            width, height, exif, packet = _tiff_tags(path)
    except InputError:
        raise
    except Exception as e:  # tifffile raises anything for a damaged file
        raise InputError(
            f"{path}: cannot read the photo's tags ({e.__class__.__name__}: {shorten(str(e), 80)})"
        ) from None
    xmp = _xmp_properties(packet)
    return _photo_tags(path, width, height, exif, xmp)


def _photo_tags(path: Path, width: int, height: int, exif: dict, xmp: dict) -> PhotoTags:
    dji = {k[len(DJI) + 2 :]: v for k, v in xmp.items() if k.startswith("{" + DJI + "}")}
    full = [_number(exif.get(k)) for k in ("PixelXDimension", "PixelYDimension")]
    unit = _RESOLUTION_UNIT_MM.get(int(_number(exif.get("FocalPlaneResolutionUnit")) or 0))
    res = _number(exif.get("FocalPlaneXResolution"))
    make = _text(exif.get("Make")) or _text(xmp.get("{http://ns.adobe.com/tiff/1.0/}Make"))
    model = _text(exif.get("Model")) or _text(xmp.get("{http://ns.adobe.com/tiff/1.0/}Model"))
    return PhotoTags(
        path=path,
        width_px=int(width),
        height_px=int(height),
        make=make,
        model=model,
        full_size=(int(full[0]), int(full[1])) if all(full) else None,
        focal_mm=_number(exif.get("FocalLength")),
        focal_35mm=_number(exif.get("FocalLengthIn35mmFilm")),
        focal_plane_px_per_mm=res / unit if res and unit else None,
        gps=_dji_gps(dji) or _exif_gps(exif),
        gimbal=_three(dji, "GimbalRollDegree", "GimbalPitchDegree", "GimbalYawDegree"),
        calibrated=_three(dji, "CalibratedFocalLength", "CalibratedOpticalCenterX", "CalibratedOpticalCenterY"),
        dewarp=_dewarp(dji.get("DewarpData")),
        dewarped=(dji.get("DewarpFlag") or "").strip() == "1",
        xmp=xmp,
    )


def _three(props: dict, *keys: str) -> tuple[float, float, float] | None:
    values = [_number(props.get(k)) for k in keys]
    return tuple(values) if all(v is not None and math.isfinite(v) for v in values) else None


def _dji_gps(dji: dict) -> tuple[float, float, float] | None:
    return _three(dji, "GpsLatitude", "GpsLongtitude", "AbsoluteAltitude") or _three(
        dji, "GpsLatitude", "GpsLongitude", "AbsoluteAltitude"
    )


def _exif_gps(exif: dict) -> tuple[float, float, float] | None:
    lat, lon = _numbers(exif.get("GPSLatitude")), _numbers(exif.get("GPSLongitude"))
    alt = _number(exif.get("GPSAltitude"))
    if not (lat and lon and alt is not None and len(lat) == len(lon) == 3):
        return None
    sign = {"N": 1, "E": 1, "S": -1, "W": -1}
    lat_ref, lon_ref = (_text(exif.get(k)) or "?" for k in ("GPSLatitudeRef", "GPSLongitudeRef"))
    below = _text(exif.get("GPSAltitudeRef")) in ("\x01", "0x01", "1") or exif.get("GPSAltitudeRef") in (1, b"\x01")
    if lat_ref[:1] not in sign or lon_ref[:1] not in sign:
        return None
    dms = [sign[r[:1]] * (v[0] + v[1] / 60 + v[2] / 3600) for r, v in ((lat_ref, lat), (lon_ref, lon))]
    return dms[0], dms[1], -alt if below else alt


def _dewarp(text: str | None) -> tuple[float, ...] | None:
    if not text:
        return None
    values = _numbers(text.split(";")[-1])
    return values if values and len(values) == 9 and any(values) else None


# --------------------------------------------------------------------------- angles


def _rz(a: float) -> np.ndarray:
    return R3(-a, "deg")  # photolib's R3 is the passive rotation: R3(-a) is the active one about z


def gimbal_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """photolib's M (local east-north-up -> image) of DJI's gimbal roll, pitch, yaw (degrees; see the module).

    Examples
    --------
    >>> M = gimbal_matrix(0.0, -60.0, 90.0)          # 60 degrees below the horizon (30 off nadir), looking east
    >>> [round(float(v), 6) + 0.0 for v in -M[2]]    # the viewing direction (-z of the image) in east, north, up
    [0.5, 0.0, -0.866025]
    """
    R_ned = _rz(yaw) @ R2(-pitch, "deg") @ R1(-roll, "deg")  # active rotations about z, y, x
    return _FLIP @ (_N @ R_ned @ _B).T


def pix4d_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """photolib's M (local east-north-up -> image) of Pix4D's (and orthority's) roll, pitch, yaw, degrees.

    The drone's body frame (x forward, y right, z down) turned by Rz(yaw) Ry(pitch) Rx(roll) into
    north-east-down, the camera looking down at (0, 0, 0) with its image top forward.  DJI's gimbal
    angles are these with pitch + 90 when the roll is 0.

    Examples
    --------
    >>> np.allclose(pix4d_matrix(0.0, 30.0, 92.9), gimbal_matrix(0.0, -60.0, 92.9))
    True
    """
    R_ned = _rz(yaw) @ R2(-pitch, "deg") @ R1(-roll, "deg")
    return (_N @ R_ned @ _C_BB).T


# --------------------------------------------------------------------------- cameras


def pixel_size_for(
    pixel_size: float | None, model: str | None, width_px: int, height_px: int, image: Path | None = None
) -> tuple[float, str]:
    """The pixel size (mm) of a camera's images and where it came from.

    In this order: ``pixel_size`` (the user's ``--pixel-size``); the EXIF FocalPlaneXResolution of
    ``image`` (scaled from the tags' frame to the image); the camera table
    (:func:`photolib.imported.table_pixel_size`) by ``model`` or the image's EXIF model;
    :data:`photolib.imported.DEFAULT_PIXEL_SIZE`.

    Examples
    --------
    >>> pixel_size_for(None, "unknown camera", 4000, 3000)
    (0.005, 'default 0.005 mm (no --pixel-size, no EXIF focal-plane resolution, camera not in the table)')
    """
    if pixel_size is not None:
        return float(pixel_size), "--pixel-size"
    tags = None
    if image is not None:
        try:
            tags = read_photo_tags(image)
        except InputError:
            tags = None
    if tags is not None and tags.focal_plane_px_per_mm:
        full_w = tags.full_size[0] if tags.full_size else tags.width_px
        p = full_w / tags.focal_plane_px_per_mm / width_px
        return p, f"EXIF FocalPlaneXResolution of {image.name} ({tags.focal_plane_px_per_mm:g} px/mm at {full_w} px)"
    found = table_pixel_size(model, width_px, height_px) or table_pixel_size(tags and tags.model, width_px, height_px)
    if found is not None:
        return found
    return DEFAULT_PIXEL_SIZE, (
        f"default {DEFAULT_PIXEL_SIZE} mm (no --pixel-size, no EXIF focal-plane resolution, camera not in the table)"
    )


def _exif_camera(tags: PhotoTags, cid: str, pixel_size: float | None) -> tuple[ImportedCamera, list[str]]:
    """The camera of a photo's tags: DJI's DewarpData (Brown-Conrady), its calibrated focal length, or EXIF's."""
    W, H = tags.width_px, tags.height_px
    fw, fh = tags.full_size or (W, H)
    s_tag, s = max(fw, fh), max(W, H)
    notes = []
    p, why = pixel_size_for(pixel_size, tags.model, W, H, tags.path)
    if tags.dewarp is not None:
        fx, fy, cx, cy, k1, k2, p1, p2, k3 = tags.dewarp
        f_n, c = (fx + fy) / 2 / s_tag, (cx / s_tag, cy / s_tag)
        if fx != fy:
            notes.append(f"DJI DewarpData's fx = {fx:g} and fy = {fy:g} px differ: their mean is taken.")
        coefs = {} if tags.dewarped else {"k1": k1, "k2": k2, "p1": p1, "p2": p2, "k3": k3}
        source = "DJI DewarpData"
    elif tags.calibrated is not None:
        f_px, cx, cy = tags.calibrated
        f_n, c, coefs, source = (
            f_px / s_tag,
            ((cx - fw / 2) / s_tag, (cy - fh / 2) / s_tag),
            None,
            "DJI CalibratedFocalLength",
        )
    elif tags.focal_mm and not why.startswith("default"):
        f_n, c, coefs, source = tags.focal_mm / (s * p), (0.0, 0.0), None, "EXIF FocalLength"
    elif tags.focal_35mm:
        f_n, c, coefs, source = (
            tags.focal_35mm / 36.0,
            (0.0, 0.0),
            None,
            "EXIF FocalLengthIn35mmFilm / 36 mm (approximate)",
        )
    else:
        raise InputError(
            f"{tags.path}: no focal length in its tags (DJI DewarpData, CalibratedFocalLength, EXIF FocalLength)"
        )
    unit = s * p
    camera = Camera(c[0] * unit, 0.0 - c[1] * unit, f_n * unit, name=cid)
    sensor = Sensor(W, H, p, name=cid)
    lens = BrownConrady(camera, sensor, **coefs) if coefs else None
    notes.append(
        f"Camera {cid!r}: interior orientation from {source}{' (image already dewarped)' if tags.dewarped else ''}."
    )
    return ImportedCamera(cid, camera, sensor, lens, why), notes


def import_exif(paths: list[str | Path], *, crs: str | None = None, pixel_size: float | None = None) -> ImportedProject:
    """A ROUGH project from photos' EXIF/XMP tags: GPS positions and gimbal angles, DJI's calibration.

    Parameters
    ----------
    paths : list of path
        The photos (TIFF or JPEG).
    crs : str, optional
        The output CRS; default the UTM zone of the photos' mean position.
    pixel_size : float, optional
        mm (see :func:`pixel_size_for`).

    Returns
    -------
    ImportedProject
        ``rough=True``; X0, Y0 from the GPS, Z0 its altitude as the drone writes it.

    Raises
    ------
    InputError
        A photo without a GPS position, gimbal angles or a focal length (naming it).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> project = import_exif(sorted((data_path("odm/PROVENANCE.md").parent / "images").glob("*.tif")))
    >>> project.rough, project.crs, [round(a, 2) for a in project.photos["100_0005_0018"].angles_deg]
    (True, 'EPSG:32651', [-2.17, -29.93, -94.33])
    """
    tags = [read_photo_tags(p) for p in paths]
    for t in tags:
        if t.gps is None:
            raise InputError(f"{t.path}: no GPS position in its tags (DJI XMP GpsLatitude/GpsLongtitude or EXIF GPS)")
        if t.gimbal is None:
            raise InputError(f"{t.path}: no gimbal angles in its tags (DJI XMP GimbalRoll/Pitch/YawDegree)")
    lat, lon = (float(np.mean([t.gps[k] for t in tags])) for k in (0, 1))
    target = crs or utm_crs_at(lat, lon)
    ecef = ecef_to_crs(crs_object(target))
    cameras: dict[str, ImportedCamera] = {}
    photos, notes = {}, []
    for t in tags:
        cid = " ".join(v for v in (t.make, t.model, f"{t.width_px}x{t.height_px}") if v)
        if cid not in cameras:
            cameras[cid], camera_notes = _exif_camera(t, cid, pixel_size)
            notes += camera_notes
        frame = LocalFrame(*t.gps)
        centre, M = reproject_orientation(
            lambda xyz, f=frame: ecef(f.to_ecef(xyz)), np.zeros((1, 3)), gimbal_matrix(*t.gimbal)[None]
        )
        if t.path.stem in photos:
            raise InputError(f"{t.path}: two photos are called {t.path.stem!r}; photo ids must differ")
        photos[t.path.stem] = ImportedPhoto(t.path.stem, cid, M[0], centre[0], t.path)
    label = crs_label(target)
    notes[:0] = [
        "ROUGH orientation from the photos' tags, not adjusted: GPS latitude, longitude and altitude (as the drone "
        f"writes it) and DJI's gimbal roll, pitch, yaw (yaw from the drone's compass north), moved into {label} "
        "exactly (grid convergence included). Expect errors of metres and degrees; refine by resection or bundle "
        "adjustment before measuring."
    ]
    title = f"ROUGH orientation of {len(photos)} photos from EXIF/XMP (GPS and gimbal angles)"
    source = str(Path(paths[0]).parent) if len(paths) > 1 else str(paths[0])
    return ImportedProject("exif", source, cameras, photos, label, rough=True, notes=notes, title=title)
