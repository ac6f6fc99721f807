"""The monoplotting exercise (notebook 05): the lecture's points on one photo, heights from the DEM.

The reference is photolib's lecture loop (:func:`~photolib.monoplot.monoplot_lecture`) on the
workbook's DEM; the typical mistakes (stopping after the first pass, the DEM height without a new
intersection, degrees as radians or converted twice, M^T for M, the other photo's coordinates, the
two-photo intersection, nearest-cell heights) are recomputed with a student's loop -- no visibility
check, no protection against a ray leaving the DEM -- and recognised in an answer.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from photolib import (
    DEM,
    Photo,
    PhotolibError,
    Project,
    collinearity_intersection,
    image_ray,
    inverse_collinearity,
    monoplot_lecture,
    monoplot_robust,
    read_dem,
)

from ..datasets import data_path
from .dlt_collinearity import EXERCISE_POINTS
from .feedback import ExerciseReport, answer_dict, closest_hint, fixed_tolerance, grade_points, missing, same_status
from .mistakes import RADIANS_HINT, as_radians_mistake, transposed_mistake, units_hint
from .variants import lecture5_exercise

__all__ = ["MONOPLOT_DEM", "MONOPLOT_HINTS", "ray_or_terrain_hint", "check_exercise_monoplot"]

#: The DEM file of the monoplotting exercise (in the workbook's data folder).
MONOPLOT_DEM = "terrain_dem.asc"

#: The hints of the monoplotting exercises, by mistake (notebook 05; shared with its steps exercise).
MONOPLOT_HINTS = {
    "first pass": "this is point 1 of the lecture's loop, where the ray meets the plane at the mean height: "
    "read the DEM height there, intersect the ray again at that height, and repeat until the "
    "planimetric and the height change are both below 0.001 m",
    "dem height only": "X and Y are still those of the mean-height plane and only Z was read from the DEM "
    "(point 2 of the loop): intersect the ray again at that height (inverse collinearity) "
    "and repeat until the changes are below 0.001 m",
    "radians": RADIANS_HINT,
    "double conversion": "the angles were converted to radians twice (or radians were passed where degrees "
    'are expected): photolib\'s Photo takes degrees by default (unit="deg")',
    "transpose": "M and R = M^T are mixed up: inverse collinearity uses R = M^T to turn the image vector "
    "(x - x0, y - y0, -f) into a ground direction",
    "other photo": "the exercise asks for photo {photo} with its image coordinates {coords}",
    "other coordinates": "the image coordinates do not belong to the photo: use x', y' with photo 1 and "
    "x'', y'' with photo 2",
    "stereo": "this is the two-photo intersection of exercise 5.2: here the height comes from the DEM, "
    "with one photo only",
    "nearest": "interpolate the DEM bilinearly between the four surrounding cell centres (dem.height's "
    "default), not the height of the nearest cell",
    "swapped": "X and Y are swapped: X is the easting, Y the northing",
    "on ray": "your point lies on the image ray but not on the terrain: the loop stopped too early; go on "
    "until the planimetric and the height change are both below 0.001 m",
    "on terrain": "your point lies on the terrain but not on the ray of this image point: check the ray "
    "(x0, y0, f, the angles) and intersect it again at each new height before the next DEM "
    "lookup",
}


def _monoplot_reference(photo: Photo, dem: DEM, xy: np.ndarray) -> np.ndarray:
    """The lecture loop's answer; the robust method where the loop fails (not on the lecture photos)."""
    ref = monoplot_lecture(photo, dem, xy, errors="flag", history=False).ground
    bad = ~np.isfinite(ref).all(axis=1)
    if bad.any():
        ref[bad] = monoplot_robust(photo, dem, xy[bad], errors="flag").ground
    return ref


def _student_loop(photo: Photo, dem: DEM, xy: np.ndarray, **kw: object) -> np.ndarray:
    """The lecture loop as a student writes it: no visibility check, no protection against a ray leaving the DEM."""
    try:
        with np.errstate(all="ignore"):
            return monoplot_lecture(photo, dem, xy, errors="flag", history=False, check_visibility=False, **kw).ground
    except PhotolibError:
        return np.full((len(xy), 3), np.nan)


def _monoplot_variants(
    photo_id: str, photos: dict, dem: DEM, xy: np.ndarray, project: Project, points: Sequence[str]
) -> list[tuple[str, np.ndarray]]:
    """What the typical mistakes give: list of (hint key, ground points (N, 3), NaN where none)."""
    photo = photos[photo_id]
    other = "1" if photo_id == "2" else "2"
    out = []
    try:
        first = inverse_collinearity(photo, xy, dem.mean_height)
    except PhotolibError:
        first = np.full((len(xy), 3), np.nan)
    out.append(("first pass", first))
    h = np.full(len(xy), np.nan)
    seen = np.isfinite(first).all(axis=1)
    h[seen] = dem.height(first[seen, 0], first[seen, 1], outside="mask").filled(np.nan)
    out.append(("dem height only", np.column_stack([first[:, :2], h])))
    out.append(("radians", _student_loop(as_radians_mistake(photo), dem, xy)))
    w, p, k = photo.angles_deg
    twice = Photo(photo.camera, *np.radians([w, p, k]), photo.X0, photo.Y0, photo.Z0, unit="deg", name=photo.name)
    out.append(("double conversion", _student_loop(twice, dem, xy)))
    out.append(("transpose", _student_loop(transposed_mistake(photo), dem, xy)))
    xy_other = np.array([project.points[q][other] for q in points])
    out.append(("other photo", _student_loop(photos[other], dem, xy_other)))
    out.append(("other coordinates", _student_loop(photo, dem, xy_other)))
    both = np.array([[project.points[q]["1"], project.points[q]["2"]] for q in points])
    out.append(
        ("stereo", collinearity_intersection([photos["1"], photos["2"]], both, errors="flag", history=False).ground)
    )
    out.append(("nearest", _student_loop(photo, dem, xy, interpolation="nearest")))
    return out


def ray_or_terrain_hint(a: np.ndarray, centre: np.ndarray, ray: np.ndarray, dem: DEM, tolerance: float) -> str | None:
    """The "on ray" hint (on the image ray, not on the terrain) or the "on terrain" hint (the other way round), or None.

    ``a`` is the answer (X, Y, Z), ``centre`` the perspective centre, ``ray`` the image ray's direction
    (ground frame, unit length), all in m; both tests use ``tolerance``, m.
    """
    off_ray = float(np.linalg.norm(np.cross(a - centre, ray)))
    h = dem.height(a[0], a[1], outside="mask")
    off_terrain = np.inf if np.ma.is_masked(h) else abs(float(h) - a[2])
    in_front = float(np.dot(a - centre, ray)) > 0
    if in_front and off_ray <= tolerance and off_terrain > tolerance:
        return MONOPLOT_HINTS["on ray"]
    if off_terrain <= tolerance and off_ray > tolerance:
        return MONOPLOT_HINTS["on terrain"]
    return None


@fixed_tolerance
def check_exercise_monoplot(
    answers: dict | None, photo: str = "2", *, points: Sequence[str] = EXERCISE_POINTS, tolerance: float = 0.01
) -> ExerciseReport:
    """Self-check of the monoplotting exercise: the lecture's points on one photo with the DEM.

    The reference is photolib's lecture loop (:func:`photolib.monoplot.monoplot_lecture`:
    start on the plane at the DEM's mean height, bilinear DEM heights, stop when the
    planimetric and the height change are below 0.001 m) on the workbook's DEM
    (:data:`MONOPLOT_DEM`), with the photo's image coordinates of each point. Wrong answers
    get a hint when they match a typical mistake: stopping after the first pass on the
    mean-height plane, taking the DEM height without intersecting the ray again, a loop
    that stopped too early (on the ray but not on the terrain) or a point on the terrain
    but off the ray, degrees taken as radians (or converted twice), M in place of M^T, the
    other photo's image coordinates, the two-photo intersection instead, nearest-cell
    heights, X and Y swapped, millimetres for metres. The correct answer is never printed.

    Parameters
    ----------
    answers : dict of point id -> (X, Y, Z)
        Ground coordinates in m (keys may be int or str).
    photo : {"1", "2"}
        The photo the points are monoplotted on (default "2", as in the workbook).
    points : sequence of str
        The points the exercise asks for (default: 2-8).
    tolerance : float
        An answer within this distance of the reference is correct, m (default 0.01).

    Returns
    -------
    ExerciseReport

    Examples
    --------
    >>> print(check_exercise_monoplot({}, points=("2", "3")))
    monoplotting exercise (photo 2, lecture loop): not attempted yet
      point 2: not attempted
      point 3: not attempted
    """
    photo = str(photo)
    points = tuple(str(p) for p in points)
    title = f"monoplotting exercise (photo {photo}, lecture loop)"
    if photo not in ("1", "2"):
        raise ValueError(f"photo must be '1' or '2', got {photo!r}")
    answers = answer_dict(answers, str_keys=True)
    if answers is None:
        return ExerciseReport(title, same_status(points, "invalid", "answers must be a dict {point id: (X, Y, Z)}"))
    if not any(answers.get(p) is not None for p in points):
        return ExerciseReport(title, [missing(p) for p in points])
    project = lecture5_exercise()  # the student's own data (the lecture's without an id)
    photos = {"1": project.photos["1"], "2": project.photos["2"]}
    dem = read_dem(data_path(MONOPLOT_DEM))
    xy = np.array([project.points[p][photo] for p in points])
    reference = _monoplot_reference(photos[photo], dem, xy)
    variants = _monoplot_variants(photo, photos, dem, xy, project, points)
    rays = image_ray(photos[photo], xy)
    coords = "x', y'" if photo == "1" else "x'', y''"

    def hint_for(k: int, a: np.ndarray, d: float) -> str | None:
        key = closest_hint(a, variants, k, max(tolerance, 1e-3 * d))
        if key is not None:
            return MONOPLOT_HINTS[key].format(photo=photo, coords=coords)
        if np.linalg.norm(a[[1, 0, 2]] - reference[k]) <= tolerance:
            return MONOPLOT_HINTS["swapped"]
        return units_hint(a, reference[k], tolerance) or ray_or_terrain_hint(
            a, photos[photo].centre, rays[k], dem, tolerance
        )

    fallback = "check each step against the lecture's loop (points 1, 2, 3, ...)"
    return ExerciseReport(title, grade_points(points, answers, reference, tolerance, hint_for, fallback))
