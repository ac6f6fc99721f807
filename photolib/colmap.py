"""COLMAP text models (``cameras.txt``, ``images.txt``) as photolib projects.

``cameras.txt``: one line per camera, ``CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]``; the models read here
(:data:`COLMAP_MODELS`) and the lens each becomes:

============== ========================================= ==========================================
model          params                                    photolib lens
============== ========================================= ==========================================
SIMPLE_PINHOLE f, cx, cy                                 none
PINHOLE        fx, fy, cx, cy                            none
SIMPLE_RADIAL  f, cx, cy, k                              brown (k1 = k)
RADIAL         f, cx, cy, k1, k2                         brown (k1, k2)
OPENCV         fx, fy, cx, cy, k1, k2, p1, p2            brown (k1, k2, p1, p2)
FULL_OPENCV    fx, fy, cx, cy, k1, k2, p1, p2, k3..k6    rational (k1..k6, p1, p2)
OPENCV_FISHEYE fx, fy, cx, cy, k1, k2, k3, k4            fisheye (k1..k4)
============== ========================================= ==========================================

Pixels: COLMAP puts the *centre* of the top-left pixel at (0.5, 0.5) (its image coordinates run from
the pixel grid's corner); photolib's array positions put it at (0, 0).  So the principal point is at
array position (cx - 0.5, cy - 0.5) and an observation (x, y) at ``[col, row] = [x - 0.5, y - 0.5]``.
A camera with fx != fy takes their mean (photolib's pixels are square) and says how far that moves
the image's corners.

``images.txt``: two lines per image, ``IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME``, then the
``POINTS2D[]`` as ``(X, Y, POINT3D_ID)`` triples.  The unit quaternion (qw, qx, qy, qz) and t are
the world-to-camera motion camera = R world + t (OpenCV's camera axes), so the centre is -R^T t
and photolib's M = diag(1, -1, -1) R.  The photo id is NAME without its extension.  Every
POINT3D_ID other than -1 seen in two or more images becomes a tie point.

COLMAP's world frame is its own (arbitrary scale, origin and axes) unless the model was
georegistered (``colmap model_aligner``): the output has no ``"crs"`` unless ``crs`` is given, and
its note says so.  Binary models (``cameras.bin``) are refused with the command that converts them.

Examples
--------
>>> camera = parse_camera_line("1 SIMPLE_RADIAL 1000 800 900.0 500.0 400.0 -0.05", pixel_size=0.004)
>>> camera.camera, camera.lens.coefficients["k1"]     # COLMAP's (W/2, H/2) is the centre: array position (499.5, 399.5)
(Camera(x0=0.0, y0=0.0, f=3.6, name='1'), -0.05)
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ._checks import shorten
from .brown import BrownConrady
from .camera_matrix import camera_from_matrix
from .errors import InputError
from .exif import pixel_size_for
from .fisheye import FisheyeModel
from .geodesy import crs_label
from .imported import ImportedCamera, ImportedPhoto, ImportedProject, find_image, matrix_from_opencv
from .rational import RationalModel

__all__ = [
    "COLMAP_MODELS",
    "COLMAP_PIXEL_OFFSET",
    "quaternion_matrix",
    "parse_camera_line",
    "read_cameras_txt",
    "read_images_txt",
    "import_colmap",
]

#: Model -> (parameter names, lens class or None, {photolib coefficient: COLMAP parameter}).
COLMAP_MODELS: dict[str, tuple[tuple[str, ...], type | None, dict[str, str]]] = {
    "SIMPLE_PINHOLE": (("f", "cx", "cy"), None, {}),
    "PINHOLE": (("fx", "fy", "cx", "cy"), None, {}),
    "SIMPLE_RADIAL": (("f", "cx", "cy", "k"), BrownConrady, {"k1": "k"}),
    "RADIAL": (("f", "cx", "cy", "k1", "k2"), BrownConrady, {"k1": "k1", "k2": "k2"}),
    "OPENCV": (
        ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"),
        BrownConrady,
        {"k1": "k1", "k2": "k2", "p1": "p1", "p2": "p2"},
    ),
    "FULL_OPENCV": (
        ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"),
        RationalModel,
        {k: k for k in ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6")},
    ),
    "OPENCV_FISHEYE": (
        ("fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"),
        FisheyeModel,
        {k: k for k in ("k1", "k2", "k3", "k4")},
    ),
}

#: COLMAP's image coordinates minus photolib's array positions, px (pixel centres at 0.5 vs 0).
COLMAP_PIXEL_OFFSET = 0.5

#: COLMAP's other models, named in the message that refuses them.
_OTHER_MODELS = ("FOV", "SIMPLE_RADIAL_FISHEYE", "RADIAL_FISHEYE", "THIN_PRISM_FISHEYE", "RAD_TAN_THIN_PRISM_FISHEYE")


def quaternion_matrix(q: object) -> np.ndarray:
    """The rotation matrix of a unit quaternion (qw, qx, qy, qz) (COLMAP's order, normalised here).

    Examples
    --------
    >>> np.round(quaternion_matrix([math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]), 12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    w, x, y, z = np.asarray(q, dtype=float)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if not (math.isfinite(n) and n > 0):
        raise InputError(f"quaternion {list(np.asarray(q, dtype=float))} is not a rotation (zero or not finite)")
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _floats(words: list[str], where: str) -> list[float]:
    try:
        values = [float(w) for w in words]
    except ValueError:
        raise InputError(f"{where}: expected numbers, got {shorten(' '.join(words))}") from None
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{where}: the numbers must be finite, got {shorten(' '.join(words))}")
    return values


def parse_camera_line(line: str, *, pixel_size: float, where: str = "cameras.txt") -> ImportedCamera:
    """One camera of ``cameras.txt`` (``CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]``) with pixels of ``pixel_size`` mm.

    Raises
    ------
    InputError
        An unknown model, a wrong number of parameters, a size or parameter that is not a number.

    Examples
    --------
    >>> cam = parse_camera_line("3 OPENCV 800 600 700 700 410.5 300 -0.1 0.01 0 0", pixel_size=0.005)
    >>> cam.camera, cam.lens.kind.value                 # x0 = (410 - 399.5) px x 0.005 mm
    (Camera(x0=0.0525, y0=0.0, f=3.5, name='3'), 'brown')
    """
    words = line.split()
    if len(words) < 4:
        raise InputError(f"{where}: expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[], got {shorten(line)}")
    cid, model = words[0], words[1].upper()
    if model not in COLMAP_MODELS:
        other = " (not a model photolib has)" if model in _OTHER_MODELS else ""
        raise InputError(
            f"{where}: unknown camera model {shorten(words[1])}{other}; photolib reads {', '.join(COLMAP_MODELS)}"
        )
    names, cls, coefficients = COLMAP_MODELS[model]
    if len(words) != 4 + len(names):
        raise InputError(
            f"{where}: a {model} camera has {len(names)} parameters ({', '.join(names)}), got {len(words) - 4}"
        )
    size = _floats(words[2:4], where)
    if not all(v.is_integer() and v > 0 for v in size):
        raise InputError(
            f"{where}: WIDTH and HEIGHT must be positive whole numbers of pixels, got {words[2]} {words[3]}"
        )
    W, H = int(size[0]), int(size[1])
    v = dict(zip(names, _floats(words[4:], where)))
    fx, fy = v.get("fx", v.get("f")), v.get("fy", v.get("f"))
    f, note = fx, ""
    if fx != fy:
        f = (fx + fy) / 2
        corner = abs(fx - fy) / 2 * max(W, H) / 2 / f
        note = f"; fx = {fx:g}, fy = {fy:g} px: their mean taken (up to {corner:.2g} px at the image's edge)"
    K = [[f, 0.0, v["cx"] - COLMAP_PIXEL_OFFSET], [0.0, f, v["cy"] - COLMAP_PIXEL_OFFSET], [0.0, 0.0, 1.0]]
    camera, sensor = camera_from_matrix(K, W, H, pixel_size=pixel_size, name=cid)
    lens = cls(camera, sensor, **{k: v[c] for k, c in coefficients.items()}) if cls is not None else None
    return ImportedCamera(cid, camera, sensor, lens, f"COLMAP {model}{note}")


def _lines(path: Path) -> list[tuple[int, str]]:
    """The lines of a COLMAP text file, numbered from 1, comments (#) left out (empty lines kept)."""
    if not path.is_file():
        raise InputError(f"{path}: no such file (a COLMAP text model has cameras.txt and images.txt)")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: not UTF-8 text (byte {e.start}); is it a binary model?") from None
    return [(k, line) for k, line in enumerate(text.splitlines(), 1) if not line.lstrip().startswith("#")]


def read_cameras_txt(
    path: str | Path, *, pixel_size: float | None = None, images: dict[str, Path] | None = None
) -> dict[str, ImportedCamera]:
    r"""The cameras of a COLMAP ``cameras.txt``: id -> :class:`~photolib.imported.ImportedCamera`.

    ``pixel_size`` (mm) for all; default :func:`photolib.exif.pixel_size_for` (the images' EXIF, the camera
    table, the default), the EXIF read from ``images`` (camera id -> one of its images) when given.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "cameras.txt"
    >>> _ = path.write_text("# CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n1 SIMPLE_PINHOLE 800 600 700 400 300\n")
    >>> read_cameras_txt(path)["1"].pixel_size_from
    'default 0.005 mm (no --pixel-size, no EXIF focal-plane resolution, camera not in the table); COLMAP SIMPLE_PINHOLE'
    """
    path = Path(path)
    out = {}
    for k, line in _lines(path):
        if not line.strip():
            continue
        words = line.split()
        where = f"{path}, line {k}"
        size = words[2:4] if len(words) >= 4 and words[2].isdigit() and words[3].isdigit() else ("1", "1")
        image = (images or {}).get(words[0])
        p, why = pixel_size_for(pixel_size, None, int(size[0]), int(size[1]), image)
        camera = parse_camera_line(line, pixel_size=p, where=where)
        if camera.id in out:
            raise InputError(f"{where}: camera {camera.id!r} is listed twice")
        out[camera.id] = ImportedCamera(
            camera.id, camera.camera, camera.sensor, camera.lens, f"{why}; {camera.pixel_size_from}"
        )
    if not out:
        raise InputError(f"{path}: no camera")
    return out


def read_images_txt(path: str | Path) -> list[tuple[str, str, np.ndarray, np.ndarray, str, list]]:
    r"""The images of a COLMAP ``images.txt``: (image id, camera id, M, centre, name, points2D) each.

    ``M`` is photolib's rotation (diag(1, -1, -1) R), ``centre`` = -R^T t, ``points2D`` the list of
    (x, y, point3D id) as COLMAP writes them (x, y from the pixel grid's corner).

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "images.txt"
    >>> _ = path.write_text("1 0 1 0 0 0 0 10 1 a.jpg\n400.5 300.5 7 10 10 -1\n")   # 180 deg about x: looking down
    >>> image_id, camera_id, M, centre, name, points = read_images_txt(path)[0]
    >>> (centre + 0.0).tolist(), (M.round(12) + 0.0).tolist(), points
    ([0.0, 0.0, 10.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [(400.5, 300.5, '7'), (10.0, 10.0, '-1')])
    """
    path = Path(path)
    lines = _lines(path)
    while lines and not lines[-1][1].strip():
        lines.pop()
    out = []
    for i in range(0, len(lines), 2):
        k, line = lines[i]
        where = f"{path}, line {k}"
        words = line.split()
        if len(words) < 10:
            raise InputError(f"{where}: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, got {shorten(line)}")
        values = _floats(words[1:8], where)
        R = quaternion_matrix(values[:4])
        centre = -R.T @ np.array(values[4:7])
        name = " ".join(words[9:])
        obs = lines[i + 1][1].split() if i + 1 < len(lines) else []
        if len(obs) % 3:
            raise InputError(f"{path}, line {lines[i + 1][0]}: POINTS2D must be (X, Y, POINT3D_ID) triples")
        triples = [(float(x), float(y), p) for x, y, p in zip(obs[::3], obs[1::3], obs[2::3])]
        out.append((words[0], words[8], matrix_from_opencv(R), centre, name, triples))
    if not out:
        raise InputError(f"{path}: no image")
    return out


def _tie_points(images: list, photo_ids: dict[str, str]) -> dict[str, dict[str, tuple[float, float]]]:
    """POINT3D_ID -> photo id -> [col, row] (COLMAP's x, y minus half a pixel), seen in two or more photos."""
    points: dict[str, dict[str, tuple[float, float]]] = {}
    for image_id, _, _, _, _, triples in images:
        pid = photo_ids[image_id]
        for x, y, point in triples:
            if point != "-1":
                points.setdefault(point, {}).setdefault(pid, (x - COLMAP_PIXEL_OFFSET, y - COLMAP_PIXEL_OFFSET))
    return {q: obs for q, obs in points.items() if len(obs) >= 2}


def import_colmap(
    folder: str | Path, *, crs: str | None = None, pixel_size: float | None = None, images: str | Path | None = None
) -> ImportedProject:
    r"""Import a COLMAP text model folder (``cameras.txt``, ``images.txt``).

    Parameters
    ----------
    folder : str or Path
        The model folder (e.g. ``sparse/0`` after ``colmap model_converter --output_type TXT``).
    crs : str, optional
        The CRS the model was georegistered in (then written as the output's ``"crs"``); default none:
        COLMAP's own frame.
    pixel_size : float, optional
        mm (see :func:`photolib.exif.pixel_size_for`).
    images : str or Path, optional
        The images' folder (default: ``images/`` beside the model, its parent's or grandparent's).

    Returns
    -------
    ImportedProject

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = (folder / "cameras.txt").write_text("1 SIMPLE_PINHOLE 800 600 700 400 300\n")
    >>> _ = (folder / "images.txt").write_text("1 0 1 0 0 0 0 10 1 a.jpg\n400.5 300.5 7\n2 0 1 0 0 -5 0 10 1 b.jpg\n300 300.5 7\n")
    >>> project = import_colmap(folder)
    >>> project.crs, project.points                     # COLMAP's pixel coordinates minus 0.5
    (None, {'7': {'a': (400.0, 300.0), 'b': (299.5, 300.0)}})
    """
    folder = Path(folder)
    if not (folder / "cameras.txt").is_file() and (folder / "cameras.bin").is_file():
        raise InputError(
            f"{folder}: a binary COLMAP model: convert it with "
            f"colmap model_converter --input_path {folder} --output_path {folder} --output_type TXT"
        )
    image_rows = read_images_txt(folder / "images.txt")
    if images is not None and not Path(images).is_dir():
        raise InputError(f"--images: no such folder '{images}'")
    folders = (
        [Path(images)] if images is not None else [p / "images" for p in (folder, folder.parent, folder.parent.parent)]
    )
    folders = [f for f in folders if f.is_dir()]
    found = {row[4]: find_image(folders, row[4]) for row in image_rows}
    by_camera = {row[1]: found[row[4]] for row in reversed(image_rows) if found[row[4]] is not None}
    cameras = read_cameras_txt(folder / "cameras.txt", pixel_size=pixel_size, images=by_camera)
    photos, ids = {}, {}
    for image_id, cid, M, centre, name, _ in image_rows:
        if cid not in cameras:
            raise InputError(f"{folder / 'images.txt'}: image {name!r} has the camera id {cid}, not in cameras.txt")
        pid = Path(name).stem if Path(name).stem not in photos else name
        if pid in photos:
            raise InputError(f"{folder / 'images.txt'}: the image name {name!r} is listed twice")
        ids[image_id] = pid
        photos[pid] = ImportedPhoto(pid, cid, M, centre, found[name])
    label = crs_label(crs) if crs is not None else None
    frame = (
        f"the model is taken as georegistered in {label} (--crs)"
        if label
        else "COLMAP's own world frame (arbitrary scale, origin and axes unless the model was georegistered): no CRS"
    )
    notes = [
        f"COLMAP text model; {frame}. Pixel coordinates: COLMAP's minus 0.5 px (its top-left pixel centre is "
        "at (0.5, 0.5), photolib's at (0, 0))."
    ]
    project = ImportedProject("colmap", str(folder), cameras, photos, label, _tie_points(image_rows, ids), notes=notes)
    if project.points:
        project.notes.append(
            "Tie observations: the POINTS2D of images.txt with a POINT3D_ID, seen in two or more images."
        )
    return project
