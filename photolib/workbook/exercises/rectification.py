"""The exercise of notebook 06: the image corners of a photo on the mean-height plane, and its nominal GSD.

The reference is photolib's :func:`~photolib.rectify.image_footprint` and
:func:`~photolib.rectify.nominal_gsd` for a photo of ``data/scene.json`` with the scene's DEM. The
typical mistakes are recomputed with a student's plane-intersection formula (:func:`_plane_hits`)
and recognised in an answer.
"""

from __future__ import annotations

import numpy as np

from photolib import Photo, Sensor, image_footprint, load_project, nominal_gsd

from ..datasets import data_path
from ..scene import scene_photo
from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
    fixed_tolerance,
    grade_number,
    item_feedback,
    missing,
    same_status,
    wrong_feedback,
)
from .mistakes import RADIANS_HINT, as_radians_mistake
from .variants import scene_exercise_photo

__all__ = ["RECTIFY_CORNERS_EXERCISE", "check_exercise_rectify_corners"]

#: Exercise of notebook 06: the photo whose corners go onto the mean-height plane.
RECTIFY_CORNERS_EXERCISE = {"photo": "2", "project": "scene.json"}

_CORNER_IDS = ("UL", "UR", "LR", "LL")
_CORNER_NAMES = {"UL": "upper left", "UR": "upper right", "LR": "lower right", "LL": "lower left"}

_RECT_HINTS = {
    "radians": RADIANS_HINT,
    "transpose": "M and R = M^T are mixed up: inverse collinearity turns the image vector (x - x0, y - y0, -f) "
    "into a ground direction with R = M^T",
    "pixel centres": "these are the centres of the corner pixels: the image's corners are the outer corners of "
    "the pixel area, half a pixel further out (Sensor.corners)",
    "pixels": "the corner coordinates went in as pixels: photo coordinates are in mm (pixels x pixel size, "
    "from the image centre)",
    "f in m": "f was taken in metres: x, y, x0, y0 and f all have to be in mm",
    "principal point": "the principal point is missing: the image vector is (x - x0, y - y0, -f)",
    "plus f": "the sign of f is wrong: the image vector is (x - x0, y - y0, -f), the image plane lies at "
    "z = -f below the perspective centre",
    "pp sign": "the principal point has the wrong sign: the image vector is (x - x0, y - y0, -f), not "
    "(x + x0, y + y0, -f)",
    "corners in m": "the corner coordinates went in as metres (mm / 1000): x, y, x0, y0 and f all have to be "
    "in mm (the corners are at +-100 mm)",
    "height zero": "that is the plane Z = 0: the lecture's plane is at the mean terrain height (dem.mean_height)",
    "swapped": "X and Y are swapped: X is the easting, Y the northing",
    "flying height": "that uses the flying height above Z = 0: the GSD needs the height above the plane, "
    "Z0 - Z (mean terrain height)",
    "units": "a unit is off by a factor of 1000: pixel size and f both in mm (0.5 mm and 152.14 mm), heights in m",
    "frame": "that is the width of the whole footprint (frame size x scale): the GSD is one pixel's share of it",
}


def _plane_hits(
    M: np.ndarray, centre: np.ndarray, camera_xyf: tuple[float, float, float], xy: np.ndarray, Z: float
) -> np.ndarray:
    """Where image rays meet the plane Z, as a student's formula gives them: no check of the ray's direction.

    X = X0 + (Z - Z0) (R v)_X / (R v)_Z with v = (x - x0, y - y0, -f) and R = M^T; NaN where (R v)_Z = 0.
    """
    x0, y0, f = camera_xyf
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    v = np.column_stack([xy[:, 0] - x0, xy[:, 1] - y0, np.full(len(xy), -f)]) @ np.asarray(M)  # rows: (M^T v)^T
    with np.errstate(all="ignore"):
        t = (float(Z) - centre[2]) / v[:, 2]
        return np.column_stack([centre[0] + t * v[:, 0], centre[1] + t * v[:, 1]])


def _corner_array(corners: object) -> np.ndarray | None:
    """The answer's corners as a (4, 2) or (4, 3) finite float array, or None."""
    try:
        arr = np.asarray(corners, dtype=float)
    except (TypeError, ValueError):
        return None
    if arr.ndim != 2 or arr.shape[0] != 4 or arr.shape[1] not in (2, 3) or not np.all(np.isfinite(arr)):
        return None
    return arr


def _corner_variants(ph: Photo, sensor: Sensor, Zm: float) -> list[tuple[str, np.ndarray]]:
    """The corners (4, 2) as the typical mistakes put them on the plane: list of (hint key, corners)."""
    cam = (ph.camera.x0, ph.camera.y0, ph.camera.f)
    img = sensor.corners
    centres = np.column_stack(
        sensor.pixel_to_photo(
            np.array([0, 0, sensor.height_px - 1, sensor.height_px - 1]),
            np.array([0, sensor.width_px - 1, sensor.width_px - 1, 0]),
        )
    )
    half_px = np.array([[-1, 1], [1, 1], [1, -1], [-1, -1]]) * np.array(sensor.shape[::-1]) / 2.0
    return [
        ("radians", _plane_hits(as_radians_mistake(ph).M, ph.centre, cam, img, Zm)),
        ("transpose", _plane_hits(ph.M.T, ph.centre, cam, img, Zm)),
        ("pixel centres", _plane_hits(ph.M, ph.centre, cam, centres, Zm)),
        ("pixels", _plane_hits(ph.M, ph.centre, cam, half_px, Zm)),
        ("f in m", _plane_hits(ph.M, ph.centre, (cam[0], cam[1], cam[2] / 1000.0), img, Zm)),
        ("principal point", _plane_hits(ph.M, ph.centre, (0.0, 0.0, cam[2]), img, Zm)),
        ("height zero", _plane_hits(ph.M, ph.centre, cam, img, 0.0)),
        ("plus f", _plane_hits(ph.M, ph.centre, (cam[0], cam[1], -cam[2]), img, Zm)),
        ("pp sign", _plane_hits(ph.M, ph.centre, (-cam[0], -cam[1], cam[2]), img, Zm)),
        ("corners in m", _plane_hits(ph.M, ph.centre, cam, img / 1000.0, Zm)),
    ]


def _corner_hint(k: int, a: np.ndarray, d: float, ref: np.ndarray, variants: list, tolerance: float) -> str | None:
    """The hint for the wrong corner k at (X, Y) = a, distance d from the reference, or None."""
    others = [j for j in range(4) if j != k and np.hypot(*(a - ref[j])) <= tolerance]
    if others:
        return (
            f"this is where the {_CORNER_NAMES[_CORNER_IDS[others[0]]]} image corner goes: give the "
            f"corners in the order upper left, upper right, lower right, lower left of the image "
            f"(x, y of Sensor.corners), not of the ground"
        )
    for kind, sol in variants:
        if np.all(np.isfinite(sol[k])) and np.hypot(*(a - sol[k])) <= max(tolerance, 1e-4 * d):
            return _RECT_HINTS[kind]
    if np.hypot(*(a[::-1] - ref[k])) <= tolerance:
        return _RECT_HINTS["swapped"]
    return None


def _grade_corners(
    corners: object, ref: np.ndarray, variants: list, Zm: float, tolerance: float
) -> list[PointFeedback]:
    """The entries UL, UR, LR, LL of the answer ``corners`` against the reference corners ``ref`` (4, 2)."""
    if corners is None:
        return [missing(k) for k in _CORNER_IDS]
    arr = _corner_array(corners)
    if arr is None:
        msg = '"corners" must be 4 rows of finite (X, Y) or (X, Y, Z) in m, in the order UL, UR, LR, LL'
        return same_status(_CORNER_IDS, "invalid", msg)
    out = []
    for k, key in enumerate(_CORNER_IDS):
        a = arr[k, :2]
        d = float(np.hypot(*(a - ref[k])))
        z_note = ""
        if arr.shape[1] == 3 and abs(arr[k, 2] - Zm) > tolerance:
            z_note = "; and Z of a corner is the plane's height, the mean terrain height"
        if d <= tolerance:
            if z_note:
                out.append(item_feedback(key, "wrong", abs(arr[k, 2] - Zm), "X and Y are right" + z_note))
            else:
                out.append(item_feedback(key, "correct", d, f"correct (within {tolerance * 100:g} cm)"))
            continue
        hint = _corner_hint(k, a, d, ref, variants, tolerance)
        fallback = "check the image corner (mm), the image vector and the plane height" + z_note
        out.append(wrong_feedback(key, d, "m", hint + z_note if hint else None, fallback))
    return out


def _grade_gsd(g: object, gsd: float, ph: Photo, sensor: Sensor, gsd_tolerance: float) -> PointFeedback:
    """The entry "gsd" of the answer ``g`` against the nominal GSD ``gsd`` (m)."""
    v, done = grade_number(
        "gsd",
        g,
        gsd,
        gsd_tolerance,
        invalid="the GSD must be one finite number, m",
        correct=f"correct (within {gsd_tolerance * 100:g} cm)",
    )
    if done is not None:
        return done
    d = abs(v - gsd)

    def near(w: float) -> bool:
        return abs(v - w) <= max(gsd_tolerance, 1e-6 * abs(w))

    hint = None
    if near(sensor.pixel_size * ph.Z0 / ph.camera.f):
        hint = _RECT_HINTS["flying height"]
    elif near(gsd * 1000) or near(gsd / 1000):
        hint = _RECT_HINTS["units"]
    elif near(gsd * sensor.width_px) or near(gsd * sensor.height_px):
        hint = _RECT_HINTS["frame"]
    return wrong_feedback("gsd", d, "m", hint, "GSD = pixel size x (Z0 - Z) / f with the mean terrain height Z")


@fixed_tolerance
def check_exercise_rectify_corners(
    answers: dict | None, *, photo: str | None = None, tolerance: float = 0.01, gsd_tolerance: float = 0.005
) -> ItemizedReport:
    """Self-check of notebook 06's exercise: the image corners on the mean-height plane and the nominal GSD.

    The reference is photolib's :func:`~photolib.rectify.image_footprint` (the outer corners of the
    pixel area, :attr:`~photolib.sensor.Sensor.corners`, by inverse collinearity onto the plane at the
    DEM's mean height, ``dem.mean_height``) and :func:`~photolib.rectify.nominal_gsd` for a photo of
    ``data/scene.json`` (default: :data:`RECTIFY_CORNERS_EXERCISE`, photo "2") with the scene's DEM.
    A wrong answer gets a hint when it matches a typical mistake: degrees taken as radians, M in place
    of M^T, the corner pixels' centres instead of the outer corners, pixels used as mm, f in metres,
    the principal point left out or with the wrong sign (x + x0), the wrong sign of f (+f in the image
    vector), the corners in metres (mm / 1000), the plane Z = 0, X and Y swapped, the corners in another order; for
    the GSD the flying height above Z = 0, a factor of 1000 (units) or the footprint's width. The
    correct answer is never printed.

    Parameters
    ----------
    answers : dict
        ``"corners"``: 4 x 2 (X, Y) or 4 x 3 (X, Y, Z) ground coordinates, m, of the upper-left,
        upper-right, lower-right and lower-left image corners; ``"gsd"``: the nominal GSD, m.
        Missing keys are "not attempted".
    photo : str, optional
        Photo id of the scene project (default "2").
    tolerance : float
        Largest distance (m) counted as correct for a corner (default 1 cm).
    gsd_tolerance : float
        Largest error (m) counted as correct for the GSD (default 5 mm: the GSD to the cm).

    Returns
    -------
    ItemizedReport
        Entries "UL", "UR", "LR", "LL", "gsd".

    Examples
    --------
    >>> check_exercise_rectify_corners({})
    exercise: corners on the mean-height plane (photo 2): not attempted yet
      corner UL (upper left): not attempted
      corner UR (upper right): not attempted
      corner LR (lower right): not attempted
      corner LL (lower left): not attempted
      nominal GSD: not attempted
    """
    photo_id = str(photo or RECTIFY_CORNERS_EXERCISE["photo"])
    labels = {k: f"corner {k} ({_CORNER_NAMES[k]})" for k in _CORNER_IDS}
    labels["gsd"] = "nominal GSD"
    title = f"exercise: corners on the mean-height plane (photo {photo_id})"
    answers = answer_dict(answers)
    if answers is None:
        msg = 'answers must be a dict {"corners": ..., "gsd": ...}'
        return ItemizedReport(title, same_status(labels, "invalid", msg), labels)
    project = load_project(data_path(RECTIFY_CORNERS_EXERCISE["project"]))
    ph, sensor, dem = scene_photo(photo_id, project=project)
    if photo_id == RECTIFY_CORNERS_EXERCISE["photo"]:
        ph = scene_exercise_photo(photo_id)  # the student's own photo 2 (the scene's without an id)
    Zm = dem.mean_height
    ref = image_footprint(ph, sensor, Zm)[:, :2]
    variants = _corner_variants(ph, sensor, Zm) if answers.get("corners") is not None else []
    out = _grade_corners(answers.get("corners"), ref, variants, Zm, tolerance)
    out.append(_grade_gsd(answers.get("gsd"), nominal_gsd(ph, sensor, Zm), ph, sensor, gsd_tolerance))
    return ItemizedReport(title, out, labels)
