"""Exercises of the workbook: self-checks for students, and the generator of student copies.

Self-checks
-----------
A student computes an answer and passes it to a check function, e.g.::

    answers = {"2": (X, Y, Z), "3": (X, Y, Z), ...}
    check_exercise_5_1(answers)

The check recomputes the exercise with photolib, says for every point whether the answer
is right or how far off it is, and -- when the answer matches a typical mistake (angles in
degrees taken as radians, millimetres mixed with metres, the photos swapped, M used where
M^T belongs) -- gives a hint. It never prints the correct answer.

Student copies
--------------
Solution notebooks mark the exercise code with nbgrader's markers::

    ### BEGIN SOLUTION
    ...
    ### END SOLUTION

``python -m photolib.workbook.exercises`` writes a student copy of every such notebook into
``notebooks/exercises/``: each marked region becomes ``# YOUR CODE HERE`` and
``raise NotImplementedError()``, outputs are cleared, and the exercise cells are tagged
``raises-exception`` so that "Run All" goes on past an unfinished exercise.
``python -m photolib.workbook.exercises --check`` exits 1 when the copies are out of date.
"""

import argparse
import copy
import functools as _functools
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..dlt import dlt_intersection
from ..errors import PhotolibError
from ..intersection import collinearity_intersection
from ..orientation import Photo
from .datasets import load_lecture5

#: The DEM file of the monoplotting exercise (in the workbook's data folder).
MONOPLOT_DEM = "terrain_dem.asc"

__all__ = [
    "PointFeedback",
    "ExerciseReport",
    "check_points",
    "check_exercise_5_1",
    "check_exercise_5_2",
    "check_exercise_monoplot",
    "MONOPLOT_DEM",
    "EXERCISE_POINTS",
    "student_copy",
    "write_student_copies",
    "NOTEBOOK_DIR",
]

#: Points of lecture exercise 5 (part 1 by DLT, part 2 by collinearity).
EXERCISE_POINTS = ("2", "3", "4", "5", "6", "7", "8")

NOTEBOOK_DIR = Path(__file__).resolve().parents[2] / "notebooks"
BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"


# --------------------------------------------------------------------------- feedback objects


@dataclass
class PointFeedback:
    """Feedback on one point: ``status`` is "correct", "wrong", "invalid" or "missing"."""

    point: str
    status: str
    distance: float
    message: str


class ExerciseReport:
    """Feedback on an exercise; its text form lists every point.

    Attributes
    ----------
    title : str
    points : list of PointFeedback
    """

    def __init__(self, title, points):
        self.title = title
        self.points = points

    @property
    def all_correct(self):
        """True when every point is correct."""
        return all(p.status == "correct" for p in self.points)

    @property
    def attempted(self):
        """True when at least one point has an answer."""
        return any(p.status != "missing" for p in self.points)

    def __getitem__(self, point):
        for p in self.points:
            if p.point == str(point):
                return p
        raise KeyError(point)

    def __repr__(self):
        n_ok = sum(p.status == "correct" for p in self.points)
        if not self.attempted:
            head = f"{self.title}: not attempted yet"
        else:
            head = f"{self.title}: {n_ok} of {len(self.points)} points correct"
        return "\n".join([head] + [f"  point {p.point}: {p.message}" for p in self.points])


# --------------------------------------------------------------------------- typical mistakes


def _as_radians_mistake(photo):
    """The photo with its angles (given in degrees) read as radians."""
    w, p, k = photo.angles_deg
    return Photo(photo.camera, w, p, k, photo.X0, photo.Y0, photo.Z0, unit="rad", name=photo.name)


def _transposed_mistake(photo):
    """The photo with M^T in place of M (a deliberately wrong copy for recognising the mistake)."""
    wrong = copy.copy(photo)
    object.__setattr__(wrong, "M", np.ascontiguousarray(photo.M.T))
    return wrong


_MISTAKES = (
    (
        "radians",
        'the angles are in degrees: convert them (np.radians, or unit="deg") before taking sines and cosines',
        lambda photos, xy: ([_as_radians_mistake(p) for p in photos], xy),
    ),
    (
        "swapped",
        "the photos are swapped: x', y' belong to photo 1 and x'', y'' to photo 2",
        lambda photos, xy: (photos, xy[:, ::-1]),
    ),
    (
        "transpose",
        "M and R = M^T are mixed up: collinearity uses M (ground -> image), inverse collinearity uses M^T",
        lambda photos, xy: ([_transposed_mistake(p) for p in photos], xy),
    ),
)
_UNITS_HINT = "millimetres and metres are mixed: image coordinates, x0, y0 and f are in mm, ground coordinates in m"


def _solve(method, photos, xy, strict=True):
    if method == "dlt":
        return dlt_intersection(photos, xy).ground
    return collinearity_intersection(photos, xy, errors="flag", history=False, check_behind=strict).ground


def _grade_ground_point(pid, answer, reference, tolerance):
    """Parse one (X, Y, Z) answer and compare it with the reference.

    Returns (answer array, distance in m, feedback); the feedback is None when the answer is
    a wrong but valid point, so that the caller can look for a hint.
    """
    if answer is None:
        return None, np.nan, PointFeedback(pid, "missing", np.nan, "not attempted")
    try:
        a = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        a = np.array([])
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        return (
            None,
            np.nan,
            PointFeedback(pid, "invalid", np.nan, "the answer must be three finite numbers (X, Y, Z) in metres"),
        )
    d = float(np.linalg.norm(a - reference))
    if d <= tolerance:
        return a, d, PointFeedback(pid, "correct", d, f"correct (within {tolerance * 1000:g} mm)")
    return a, d, None


def check_points(answers, method, *, points=EXERCISE_POINTS, tolerance=0.01, title="exercise"):
    """Check ground coordinates of lecture points against photolib's own solution.

    Parameters
    ----------
    answers : dict of point id -> (X, Y, Z), or None
        The student's answers in m (keys may be int or str).
    method : {"dlt", "collinearity"}
        How the reference is computed.
    points : sequence of str
        The points the exercise asks for.
    tolerance : float
        Largest distance (m) counted as correct.
    title : str
        Heading of the report.

    Returns
    -------
    ExerciseReport
    """
    answers = {} if answers is None else answers
    if not isinstance(answers, dict):
        return ExerciseReport(
            title, [PointFeedback(p, "invalid", np.nan, "answers must be a dict {point id: (X, Y, Z)}") for p in points]
        )
    answers = {str(k): v for k, v in answers.items()}
    project = load_lecture5()
    photos = [project.photos["1"], project.photos["2"]]
    xy = np.array([[project.points[p]["1"], project.points[p]["2"]] for p in points])
    reference = _solve(method, photos, xy)
    # What the typical mistakes produce, by both methods (a wrong input gives rays that do
    # not meet, and then the two methods disagree). A student's own program does not refuse
    # a point behind the cameras as photolib does, so neither do these solutions.
    variants = []
    for kind, hint, make in _MISTAKES:
        for how in ("collinearity", "dlt"):
            try:
                with np.errstate(all="ignore"):
                    variants.append((kind, hint, _solve(how, *make(photos, xy), strict=False)))
            except PhotolibError:
                continue
    out = []
    for k, pid in enumerate(points):
        a, d, done = _grade_ground_point(pid, answers.get(pid), reference[k], tolerance)
        if done is not None:
            out.append(done)
            continue
        hint = None
        for _kind, text, sol in variants:
            if np.all(np.isfinite(sol[k])) and np.linalg.norm(a - sol[k]) <= max(tolerance, 1e-3 * d):
                hint = text
                break
        if hint is None and any(np.linalg.norm(a * s - reference[k]) <= tolerance for s in (1e-3, 1e3)):
            hint = _UNITS_HINT
        if hint is None and np.linalg.norm(a[:2] - reference[k, :2]) <= tolerance:
            hint = "X and Y are right but Z is not: check the height formula and the sign of f"
        msg = f"off by {d:.3f} m"
        msg += f" -- hint: {hint}" if hint else " -- check each step against the lecture's worked example"
        out.append(PointFeedback(pid, "wrong", d, msg))
    return ExerciseReport(title, out)


def check_exercise_5_1(answers, tolerance=0.01):
    """Self-check of exercise 5, part 1: points 2-8 by DLT intersection.

    Parameters
    ----------
    answers : dict of point id -> (X, Y, Z)
        Ground coordinates in m.
    tolerance : float
        Largest distance (m) counted as correct (default 1 cm).

    Returns
    -------
    ExerciseReport

    Examples
    --------
    >>> check_exercise_5_1({})
    exercise 5.1 (DLT): not attempted yet
      point 2: not attempted
      point 3: not attempted
      point 4: not attempted
      point 5: not attempted
      point 6: not attempted
      point 7: not attempted
      point 8: not attempted
    """
    return check_points(answers, "dlt", tolerance=tolerance, title="exercise 5.1 (DLT)")


def check_exercise_5_2(answers, tolerance=0.01):
    """Self-check of exercise 5, part 2: points 2-8 by collinearity intersection.

    Parameters
    ----------
    answers : dict of point id -> (X, Y, Z)
        Ground coordinates in m.
    tolerance : float
        Largest distance (m) counted as correct (default 1 cm).

    Returns
    -------
    ExerciseReport
    """
    return check_points(answers, "collinearity", tolerance=tolerance, title="exercise 5.2 (collinearity)")


# --------------------------------------------------------------------------- monoplotting exercise

_MONOPLOT_HINTS = {
    "first pass": "this is point 1 of the lecture's loop, where the ray meets the plane at the mean height: "
    "read the DEM height there, intersect the ray again at that height, and repeat until the "
    "planimetric and the height change are both below 0.001 m",
    "dem height only": "X and Y are still those of the mean-height plane and only Z was read from the DEM "
    "(point 2 of the loop): intersect the ray again at that height (inverse collinearity) "
    "and repeat until the changes are below 0.001 m",
    "radians": 'the angles are in degrees: convert them (np.radians, or unit="deg") before taking sines and cosines',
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


def _monoplot_reference(photo, dem, xy):
    """The lecture loop's answer; the robust method where the loop fails (not on the lecture photos)."""
    from ..monoplot import monoplot_lecture, monoplot_robust

    ref = monoplot_lecture(photo, dem, xy, errors="flag", history=False).ground
    bad = ~np.isfinite(ref).all(axis=1)
    if bad.any():
        ref[bad] = monoplot_robust(photo, dem, xy[bad], errors="flag").ground
    return ref


def _monoplot_variants(photo_id, photos, dem, xy, project, points):
    """What the typical mistakes give: list of (hint key, ground points (N, 3), NaN where none)."""
    from ..collinearity import inverse_collinearity
    from ..monoplot import monoplot_lecture

    photo = photos[photo_id]
    other = "1" if photo_id == "2" else "2"

    def loop(ph, pts, **kw):
        # a student's own loop has no visibility check and no protection against a ray leaving the DEM
        try:
            with np.errstate(all="ignore"):
                return monoplot_lecture(ph, dem, pts, errors="flag", history=False, check_visibility=False, **kw).ground
        except PhotolibError:
            return np.full((len(pts), 3), np.nan)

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
    out.append(("radians", loop(_as_radians_mistake(photo), xy)))
    w, p, k = photo.angles_deg
    twice = Photo(photo.camera, *np.radians([w, p, k]), photo.X0, photo.Y0, photo.Z0, unit="deg", name=photo.name)
    out.append(("double conversion", loop(twice, xy)))
    out.append(("transpose", loop(_transposed_mistake(photo), xy)))
    xy_other = np.array([project.points[q][other] for q in points])
    out.append(("other photo", loop(photos[other], xy_other)))
    out.append(("other coordinates", loop(photo, xy_other)))
    both = np.array([[project.points[q]["1"], project.points[q]["2"]] for q in points])
    out.append(
        ("stereo", collinearity_intersection([photos["1"], photos["2"]], both, errors="flag", history=False).ground)
    )
    out.append(("nearest", loop(photo, xy, interpolation="nearest")))
    return out


def check_exercise_monoplot(answers, photo="2", *, points=EXERCISE_POINTS, tolerance=0.01):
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
        Largest distance (m) counted as correct (default 1 cm).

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
    from ..collinearity import image_ray
    from ..dem import read_dem
    from .datasets import data_path

    photo = str(photo)
    points = tuple(str(p) for p in points)
    title = f"monoplotting exercise (photo {photo}, lecture loop)"
    if photo not in ("1", "2"):
        raise ValueError(f"photo must be '1' or '2', got {photo!r}")
    answers = {} if answers is None else answers
    if not isinstance(answers, dict):
        return ExerciseReport(
            title, [PointFeedback(p, "invalid", np.nan, "answers must be a dict {point id: (X, Y, Z)}") for p in points]
        )
    answers = {str(k): v for k, v in answers.items()}
    if not any(answers.get(p) is not None for p in points):
        return ExerciseReport(title, [PointFeedback(p, "missing", np.nan, "not attempted") for p in points])
    project = load_lecture5()
    photos = {"1": project.photos["1"], "2": project.photos["2"]}
    dem = read_dem(data_path(MONOPLOT_DEM))
    xy = np.array([project.points[p][photo] for p in points])
    reference = _monoplot_reference(photos[photo], dem, xy)
    variants = _monoplot_variants(photo, photos, dem, xy, project, points)
    centre = photos[photo].centre
    rays = image_ray(photos[photo], xy)
    out = []
    for k, pid in enumerate(points):
        a, d, done = _grade_ground_point(pid, answers.get(pid), reference[k], tolerance)
        if done is not None:
            out.append(done)
            continue
        hint = None
        for key, sol in variants:
            if np.all(np.isfinite(sol[k])) and np.linalg.norm(a - sol[k]) <= max(tolerance, 1e-3 * d):
                hint = _MONOPLOT_HINTS[key].format(photo=photo, coords="x', y'" if photo == "1" else "x'', y''")
                break
        if hint is None and np.linalg.norm(a[[1, 0, 2]] - reference[k]) <= tolerance:
            hint = _MONOPLOT_HINTS["swapped"]
        if hint is None and any(np.linalg.norm(a * s - reference[k]) <= tolerance for s in (1e-3, 1e3)):
            hint = _UNITS_HINT
        if hint is None:
            off_ray = float(np.linalg.norm(np.cross(a - centre, rays[k])))
            h = dem.height(a[0], a[1], outside="mask")
            off_terrain = np.inf if np.ma.is_masked(h) else abs(float(h) - a[2])
            in_front = float(np.dot(a - centre, rays[k])) > 0
            if in_front and off_ray <= tolerance and off_terrain > tolerance:
                hint = _MONOPLOT_HINTS["on ray"]
            elif off_terrain <= tolerance and off_ray > tolerance:
                hint = _MONOPLOT_HINTS["on terrain"]
        msg = f"off by {d:.3f} m"
        msg += f" -- hint: {hint}" if hint else " -- check each step against the lecture's loop (points 1, 2, 3, ...)"
        out.append(PointFeedback(pid, "wrong", d, msg))
    return ExerciseReport(title, out)


# --------------------------------------------------------------------------- student copies


def _strip_solution(source):
    """Replace every BEGIN/END SOLUTION region of a cell's source; returns (new source, changed)."""
    lines = source.split("\n")
    out, inside, changed, indent = [], False, False, ""
    for line in lines:
        stripped = line.strip()
        if stripped == BEGIN:
            if inside:
                raise ValueError("nested '### BEGIN SOLUTION'")
            inside, changed = True, True
            indent = line[: len(line) - len(line.lstrip())]
            out.append(f"{indent}# YOUR CODE HERE")
            out.append(f"{indent}raise NotImplementedError()")
        elif stripped == END:
            if not inside:
                raise ValueError("'### END SOLUTION' without BEGIN")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise ValueError("'### BEGIN SOLUTION' without END")
    return "\n".join(out), changed


def student_copy(nb):
    """The student version of a solution notebook (a dict in nbformat 4 layout).

    Solution regions are replaced, all outputs and execution counts are cleared, and
    the exercise cells get the ``raises-exception`` tag.

    Returns
    -------
    dict or None
        None when the notebook has no solution regions.
    """
    nb = copy.deepcopy(nb)
    any_changed = False
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        src = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
        new, changed = _strip_solution(src)
        cell["source"] = new
        cell["outputs"] = []
        cell["execution_count"] = None
        cell.setdefault("metadata", {})
        cell["metadata"].pop("execution", None)
        if changed:
            any_changed = True
            tags = cell["metadata"].setdefault("tags", [])
            if "raises-exception" not in tags:
                tags.append("raises-exception")
    return nb if any_changed else None


def _dump(nb):
    return json.dumps(nb, indent=1, ensure_ascii=False, sort_keys=True) + "\n"


def write_student_copies(notebook_dir=NOTEBOOK_DIR, check=False):
    """Write (or, with ``check``, compare) the student copies of all solution notebooks.

    Returns
    -------
    list of str
        The student copies that were written (or that are out of date, with ``check``).
    """
    notebook_dir = Path(notebook_dir)
    target = notebook_dir / "exercises"
    expected = {}
    for path in sorted(notebook_dir.glob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        sc = student_copy(nb)
        if sc is not None:
            expected[path.name] = _dump(sc)
    stale = []
    for name, text in expected.items():
        dest = target / name
        if not dest.exists() or dest.read_text(encoding="utf-8") != text:
            stale.append(name)
            if not check:
                target.mkdir(exist_ok=True)
                dest.write_text(text, encoding="utf-8")
    extra = [p.name for p in target.glob("*.ipynb") if p.name not in expected] if target.is_dir() else []
    for name in extra:
        stale.append(name)
        if not check:
            (target / name).unlink()
    return stale


def main(argv=None):
    """``python -m photolib.workbook.exercises [--check]``."""
    parser = argparse.ArgumentParser(
        prog="python -m photolib.workbook.exercises",
        description="Generate the student copies of the solution notebooks.",
    )
    parser.add_argument("--check", action="store_true", help="exit 1 if the student copies are out of date")
    args = parser.parse_args(argv)
    stale = write_student_copies(check=args.check)
    if args.check:
        if stale:
            print(
                "student copies out of date: " + ", ".join(stale) + "; run  python -m photolib.workbook.exercises",
                file=sys.stderr,
            )
            return 1
        print("student copies are up to date")
        return 0
    print(
        f"wrote {len(stale)} student cop{'y' if len(stale) == 1 else 'ies'}"
        + (": " + ", ".join(stale) if stale else " (all were up to date)")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())


# --------------------------------------------------------------------------- space resection exercise (notebook 08)


#: Photo of ``data/scene.json`` whose exterior orientation the resection exercise asks for.
RESECTION_EXERCISE_PHOTO = "2"

#: Standard deviation of the exercise's image measurements, px (0.05 mm on the 0.5 mm pixels of camera "small").
RESECTION_EXERCISE_SIGMA_PX = 0.1

#: Tolerances of :func:`check_exercise_resection`: largest angle difference (deg), centre distance (m).
RESECTION_TOLERANCE = {"angle_deg": 0.001, "centre_m": 0.01}

_RESECTION_SEED = 530803
_ANGLE_KEYS = ("omega", "phi", "kappa")
_CENTRE_KEYS = ("X0", "Y0", "Z0")


@dataclass(frozen=True)
class ResectionExercise:
    """The data of the space resection exercise (:func:`resection_exercise_data`).

    Attributes
    ----------
    photo_id : str
        The photo of ``data/scene.json`` (its 400 x 400 px image is ``photolib.workbook.scene.load_scene(photo_id)``).
    camera : Camera
        Calibrated interior orientation (x0, y0, f in mm).
    sensor : Sensor
        The pixel grid: pixel (row r, col c) has its centre at x = (c + 0.5 - W/2) p,
        y = (H/2 - (r + 0.5)) p mm (:meth:`~photolib.sensor.Sensor.pixel_to_photo`).
    control : dict of str -> tuple (X, Y, Z)
        Ground control points, m, ordered by id.
    measurements : dict of str -> tuple (row, col)
        The GCPs measured in the photo, fractional pixel positions (pixel centres at whole numbers),
        in the order they were measured (top to bottom of the photo), not in the order of ``control``.
    sigma_px : float
        Standard deviation of a measured pixel coordinate, px.
    """

    photo_id: str
    camera: object
    sensor: object
    control: dict
    measurements: dict
    sigma_px: float

    @property
    def sigma_mm(self):
        """Standard deviation of an image coordinate, mm."""
        return self.sigma_px * self.sensor.pixel_size


@_functools.lru_cache(maxsize=1)
def _resection_exercise_tables():
    """Exercise data (computed once): ids, ground (N, 3), measured (row, col) (N, 2), measuring order."""
    from ..collinearity import collinearity
    from ..dem import read_dem
    from ..io import load_project
    from ..monoplot import monoplot_robust
    from .datasets import data_path

    project = load_project(data_path("scene.json"))
    photo = project.photos[RESECTION_EXERCISE_PHOTO]
    sensor = project.sensor(RESECTION_EXERCISE_PHOTO)
    dem = read_dem(data_path(project.raw.get("scene", {}).get("dem", MONOPLOT_DEM)))
    rng = np.random.default_rng(_RESECTION_SEED)
    # nine GCPs spread over the photo: a 3 x 3 pattern of image points, jittered, found on the terrain,
    # with surveyed coordinates rounded to 1 cm (X, Y) and 1 mm (Z, on the DEM)
    pattern = np.array([[x, y] for y in (70.0, 0.0, -70.0) for x in (-70.0, 0.0, 70.0)])
    seen = monoplot_robust(photo, dem, pattern + rng.uniform(-15.0, 15.0, pattern.shape)).ground
    XY = np.round(seen[:, :2], 2)
    ground = np.column_stack([XY, np.round(dem.height(XY[:, 0], XY[:, 1]), 3)])
    xy = collinearity(photo, ground) + rng.normal(0.0, RESECTION_EXERCISE_SIGMA_PX * sensor.pixel_size, XY.shape)
    rows, cols = sensor.photo_to_pixel(xy[:, 0], xy[:, 1])
    rc = np.round(np.column_stack([rows, cols]), 3)
    ids = [f"G{k + 1:02d}" for k in rng.permutation(len(ground))]
    by_id = sorted(range(len(ids)), key=lambda k: ids[k])
    ids = [ids[k] for k in by_id]
    ground, rc = ground[by_id], rc[by_id]
    measured = sorted(range(len(ids)), key=lambda k: (rc[k, 0], rc[k, 1]))
    return tuple(ids), ground, rc, tuple(measured), sensor, photo.camera


def resection_exercise_data():
    """The data of the space resection exercise of notebook 08 (photo "2" of ``data/scene.json``).

    Nine ground control points on the course terrain, seen in photo "2" (camera "small", 400 x 400 px
    of 0.5 mm): their ground coordinates (m) and their measured pixel positions with a standard
    deviation of 0.1 px. The true orientation of the photo is that of ``data/scene.json``; the
    exercise asks for the least-squares estimate from these data, which differs from it by the
    measuring noise. Deterministic (fixed seed); a fresh copy on every call.

    Returns
    -------
    ResectionExercise

    Examples
    --------
    >>> ex = resection_exercise_data()
    >>> len(ex.control), list(ex.control)[:3], ex.sensor.shape, ex.sigma_mm
    (9, ['G01', 'G02', 'G03'], (400, 400), 0.05)
    """
    ids, ground, rc, measured, sensor, camera = _resection_exercise_tables()
    control = {i: tuple(float(v) for v in ground[k]) for k, i in enumerate(ids)}
    measurements = {ids[k]: (float(rc[k, 0]), float(rc[k, 1])) for k in measured}
    return ResectionExercise(
        RESECTION_EXERCISE_PHOTO, camera, sensor, control, measurements, RESECTION_EXERCISE_SIGMA_PX
    )


@_functools.lru_cache(maxsize=1)
def _resection_reference():
    """photolib's least-squares solution of the exercise: (parameters (6,) rad/m, sigma0 mm)."""
    from ..control import space_resection

    ids, ground, rc, _, sensor, camera = _resection_exercise_tables()
    xy = np.column_stack(sensor.pixel_to_photo(rc[:, 0], rc[:, 1]))
    r = space_resection(
        camera, xy, ground, ids=list(ids), history=False, sigma0_prior=RESECTION_EXERCISE_SIGMA_PX * sensor.pixel_size
    )
    return r.parameters.copy(), float(r.sigma0)


def _resection_variants():
    """The exercise's data as the typical mistakes turn them: list of (key, camera, xy mm (N, 2), ground (N, 3))."""
    from ..orientation import Camera

    ids, ground, rc, measured, sensor, camera = _resection_exercise_tables()
    r, c = rc[:, 0], rc[:, 1]
    x, y = sensor.pixel_to_photo(r, c)
    xy = np.column_stack([x, y])
    H, W, p = sensor.height_px, sensor.width_px, sensor.pixel_size
    order = np.array(measured)
    out = [
        ("right", camera, xy, ground),
        ("pixels", camera, xy / p, ground),
        ("raw pixels", camera, np.column_stack([c, r]), ground),
        ("row col swapped", camera, np.column_stack(sensor.pixel_to_photo(c, r)), ground),
        ("y down", camera, np.column_stack([x, -y]), ground),
        ("half pixel", camera, np.column_stack([(c - W / 2) * p, (H / 2 - r) * p]), ground),
        ("no principal point", Camera(0.0, 0.0, camera.f, name=camera.name), xy, ground),
        ("swapped XY", camera, xy, ground[:, [1, 0, 2]]),
        ("paired by position", camera, xy[order], ground),
    ]
    for k, pid in enumerate(ids):
        keep = np.arange(len(ids)) != k
        out.append((f"without {pid}", camera, xy[keep], ground[keep]))
    return out


_RESECTION_HINTS = {
    "right": "your orientation is a least-squares solution of the data, but another one (for example with the "
    "camera below the terrain or turned by 180 deg): start from better initial values (Z0 above the "
    "terrain, kappa from a 2D similarity transformation)",
    "pixels": "the image coordinates must be in mm: multiply the pixel offsets from the frame centre by the pixel "
    "size ({p:g} mm), e.g. with sensor.pixel_to_photo(row, col)",
    "raw pixels": "the measurements are (row, col) pixel positions, origin at the top-left pixel and rows going down; "
    "convert them to image coordinates in mm (x right, y up, origin at the frame centre): "
    "x = (col + 0.5 - W/2) p, y = (H/2 - row - 0.5) p, or sensor.pixel_to_photo(row, col)",
    "row col swapped": "row and column are swapped: the measurements are (row, col) and x comes from the column "
    "(sensor.pixel_to_photo(row, col) takes the row first)",
    "y down": "the image y axis points up: y = (H/2 - row - 0.5) p, not (row + 0.5 - H/2) p",
    "half pixel": "half a pixel off: whole pixel positions are pixel centres, so x = (col + 0.5 - W/2) p and "
    "y = (H/2 - row - 0.5) p (sensor.pixel_to_photo does this)",
    "no principal point": "the principal point is missing: the collinearity equations use x - x0 and y - y0 with the "
    "camera's x0 = {x0:g} mm, y0 = {y0:g} mm (pass the exercise's camera)",
    "swapped XY": "X and Y of the GCPs are swapped: X is the easting (first ground coordinate), Y the northing",
    "paired by position": "image and ground coordinates are paired by position, not by GCP id: the measurements are "
    "listed in the order they were measured, not in the order of the control points; look "
    "each GCP's measurement up by its id",
    "without": "your orientation fits the GCPs without {pid}: use all {n} GCPs",
    "radians": "the angles are in radians: give omega, phi, kappa in degrees (np.degrees)",
    "truth": "this is the true orientation the data were made from (data/scene.json); the exercise asks for your "
    "least-squares estimate from the GCPs, which differs from it by the measuring noise",
}


class ResectionReport(ExerciseReport):
    """Feedback of :func:`check_exercise_resection`: entries "angles" and "centre", and a hint.

    Attributes
    ----------
    title : str
    points : list of PointFeedback
        ``point`` is "angles" or "centre"; ``distance`` is the largest angle difference (deg) or the
        centre distance (m).
    hint : str or None
    rms : float
        RMS image residual (mm) the answer leaves at the GCPs (NaN when not computed).
    """

    def __init__(self, title, points, hint=None, rms=float("nan")):
        super().__init__(title, points)
        self.hint = hint
        self.rms = rms

    def __repr__(self):
        names = {"angles": "angles (omega, phi, kappa)", "centre": "centre (X0, Y0, Z0)"}
        if not self.attempted:
            head = f"{self.title}: not attempted yet"
        elif self.all_correct:
            head = f"{self.title}: correct"
        else:
            n_ok = sum(p.status == "correct" for p in self.points)
            head = f"{self.title}: {n_ok} of {len(self.points)} parts correct"
        lines = [head] + [f"  {names.get(p.point, p.point)}: {p.message}" for p in self.points]
        if self.hint:
            lines.append(f"  hint: {self.hint}")
        return "\n".join(lines)


def _resection_answer(answer):
    """(angles deg (3,) or None, centre m (3,) or None, problem text or None) of an answer."""
    from ..orientation import Photo

    if answer is None:
        return None, None, None
    if isinstance(getattr(answer, "photo", None), Photo):
        answer = answer.photo
    if isinstance(answer, Photo):
        return np.array(answer.angles_deg), answer.centre, None
    if not isinstance(answer, dict):
        return (
            None,
            None,
            (
                "the answer must be a dict {'omega': deg, 'phi': deg, 'kappa': deg, "
                "'X0': m, 'Y0': m, 'Z0': m} (or a Photo / the result of space_resection)"
            ),
        )

    def group(keys):
        have = [k for k in keys if answer.get(k) is not None]
        if not have:
            return None, None
        if len(have) < 3:
            return None, f"give all of {', '.join(keys)}"
        try:
            v = np.array([float(answer[k]) for k in keys])
        except (TypeError, ValueError):
            return None, f"{', '.join(keys)} must be numbers"
        if not np.all(np.isfinite(v)):
            return None, f"{', '.join(keys)} must be finite numbers"
        return v, None

    angles, bad_a = group(_ANGLE_KEYS)
    centre, bad_c = group(_CENTRE_KEYS)
    unknown = [k for k in answer if k not in _ANGLE_KEYS + _CENTRE_KEYS]
    problem = bad_a or bad_c
    if problem is None and angles is None and centre is None and unknown:
        problem = f"unknown key(s) {', '.join(map(str, unknown))}: use omega, phi, kappa (deg) and X0, Y0, Z0 (m)"
    return angles, centre, problem


def _gauss_newton_step(camera, xy, ground, p):
    """One Gauss-Newton correction of the collinearity equations at p (rad, m); NaN if undefined."""
    from ..collinearity import eop_jacobian
    from ..orientation import Photo

    try:
        with np.errstate(all="ignore"):
            photo = Photo(camera, *p, unit="rad")
            F, J = eop_jacobian(photo, ground, check=False)
            A = J.reshape(-1, 6)
            dp = np.linalg.lstsq(A, (xy - F).ravel(), rcond=None)[0]
    except (PhotolibError, np.linalg.LinAlgError, ValueError):
        return np.full(6, np.nan)
    return dp


def _wrap_deg(a):
    return (np.asarray(a, dtype=float) + 180.0) % 360.0 - 180.0


def check_exercise_resection(
    answer, *, angle_tolerance=RESECTION_TOLERANCE["angle_deg"], centre_tolerance=RESECTION_TOLERANCE["centre_m"]
):
    """Self-check of the space resection exercise (notebook 08): the exterior orientation of photo "2".

    The reference is photolib's least-squares space resection (:func:`photolib.control.space_resection`)
    of :func:`resection_exercise_data`: the measured pixel positions converted to mm by the sensor,
    paired with the GCPs by id, the calibrated camera, equal weights. The answer is right when every
    angle is within ``angle_tolerance`` (deg, compared modulo 360) and the perspective centre within
    ``centre_tolerance`` (m). Otherwise the report says how far off the angles (largest difference)
    and the centre (distance) are, and -- when the answer is the least-squares solution of the data as a
    typical mistake turns them (found by a Gauss-Newton step from the answer that is practically
    zero) -- names the mistake: angles in radians, image coordinates in pixels (or raw, with rows
    going down, row and column swapped, y pointing down, half a pixel off), the principal point
    forgotten, X and Y swapped, GCPs paired by position instead of by id, a GCP left out, the true
    orientation copied from the project file, another local minimum. The correct answer is never printed.

    Parameters
    ----------
    answer : dict, Photo or SpaceResection
        ``{"omega": deg, "phi": deg, "kappa": deg, "X0": m, "Y0": m, "Z0": m}``; a Photo or a
        SpaceResection result is read in its own units.
    angle_tolerance : float
        Largest angle difference counted as correct, deg (default 0.001).
    centre_tolerance : float
        Largest centre distance counted as correct, m (default 0.01).

    Returns
    -------
    ResectionReport

    Examples
    --------
    >>> check_exercise_resection({})
    space resection exercise (photo 2 of the scene): not attempted yet
      angles (omega, phi, kappa): not attempted
      centre (X0, Y0, Z0): not attempted
    """
    title = f"space resection exercise (photo {RESECTION_EXERCISE_PHOTO} of the scene)"
    angles, centre, problem = _resection_answer(answer)
    if problem:
        return ResectionReport(title, [PointFeedback(k, "invalid", np.nan, problem) for k in ("angles", "centre")])
    if angles is None and centre is None:
        return ResectionReport(
            title, [PointFeedback(k, "missing", np.nan, "not attempted") for k in ("angles", "centre")]
        )
    ref, _ = _resection_reference()
    ref_deg, ref_c = np.degrees(ref[:3]), ref[3:]
    items = []
    da = dc = np.nan
    if angles is None:
        items.append(PointFeedback("angles", "missing", np.nan, "not attempted"))
    else:
        diff = np.abs(_wrap_deg(angles - ref_deg))
        da = float(diff.max())
        if da <= angle_tolerance:
            items.append(PointFeedback("angles", "correct", da, f"correct (within {angle_tolerance:g} deg)"))
        else:
            worst = _ANGLE_KEYS[int(np.argmax(diff))]
            items.append(PointFeedback("angles", "wrong", da, f"off by up to {da:.4f} deg (most in {worst})"))
    if centre is None:
        items.append(PointFeedback("centre", "missing", np.nan, "not attempted"))
    else:
        dc = float(np.linalg.norm(centre - ref_c))
        if dc <= centre_tolerance:
            items.append(PointFeedback("centre", "correct", dc, f"correct (within {centre_tolerance * 100:g} cm)"))
        else:
            items.append(PointFeedback("centre", "wrong", dc, f"off by {dc:.3f} m"))
    report = ResectionReport(title, items)
    if report.all_correct or angles is None or centre is None:
        return report
    report.hint = _resection_hint(angles, centre, angle_tolerance, centre_tolerance)
    return report


def _resection_hint(angles, centre, angle_tolerance, centre_tolerance):
    """The hint for a complete but wrong answer (angles deg, centre m)."""
    from ..io import load_project
    from ..orientation import Photo
    from .datasets import data_path

    ids, ground, rc, _, sensor, camera = _resection_exercise_tables()
    tol = np.concatenate([np.full(3, np.radians(angle_tolerance)), np.full(3, centre_tolerance)])
    readings = [("deg", np.concatenate([np.radians(angles), centre])), ("rad", np.concatenate([angles, centre]))]
    truth = load_project(data_path("scene.json")).photos[RESECTION_EXERCISE_PHOTO]
    d_truth = np.abs(_wrap_deg(angles - np.array(truth.angles_deg)))
    if d_truth.max() <= angle_tolerance and np.linalg.norm(centre - truth.centre) <= centre_tolerance:
        return _RESECTION_HINTS["truth"]
    fmt_args = dict(p=sensor.pixel_size, x0=camera.x0, y0=camera.y0, n=len(ids))
    for reading, p in readings:
        for key, cam, xy, g in _resection_variants():
            step = _gauss_newton_step(cam, xy, g, p)
            if not (np.all(np.isfinite(step)) and np.all(np.abs(step) <= tol)):
                continue
            if key.startswith("without"):
                hint = _RESECTION_HINTS["without"].format(pid=key.split()[1], **fmt_args)
            elif key == "right" and reading == "rad":
                return _RESECTION_HINTS["radians"]
            else:
                hint = _RESECTION_HINTS[key].format(**fmt_args)
            return hint + ("; and " + _RESECTION_HINTS["radians"] if reading == "rad" else "")
    p = readings[0][1]
    with np.errstate(all="ignore"):
        photo = Photo(camera, *p, unit="rad")
        from ..collinearity import collinearity

        xy = np.column_stack(sensor.pixel_to_photo(rc[:, 0], rc[:, 1]))
        v = collinearity(photo, ground, check=False) - xy
    rms = float(np.sqrt(np.mean(v**2))) if np.all(np.isfinite(v)) else float("inf")
    sigma = RESECTION_EXERCISE_SIGMA_PX * sensor.pixel_size
    if rms > 5 * sigma:
        return (
            f"your orientation leaves image residuals of {rms:.3g} mm RMS at the GCPs, far more than the "
            f"measuring accuracy ({sigma:g} mm): check the pairing of image and ground coordinates by GCP id, "
            "X and Y, the image coordinates (mm, x right, y up, origin at the frame centre), the units of the "
            "angles, and that the iteration converged"
        )
    return (
        f"your orientation fits the GCPs (RMS residual {rms:.3g} mm) but is not their least-squares solution: "
        "use all GCPs with equal weights and iterate until the corrections are negligible"
    )


__all__ += [
    "RESECTION_EXERCISE_PHOTO",
    "RESECTION_EXERCISE_SIGMA_PX",
    "RESECTION_TOLERANCE",
    "ResectionExercise",
    "resection_exercise_data",
    "ResectionReport",
    "check_exercise_resection",
]


# --------------------------------------------------------------------------- rectification and orthophoto exercises
# (notebooks 06_analytical_rectification and 07_orthophoto; the scene of data/scene.json)

#: Exercise of notebook 06: the photo whose corners go onto the mean-height plane.
RECTIFY_CORNERS_EXERCISE = {"photo": "2", "project": "scene.json"}

#: Exercise of notebook 07: one cell of the 5 m orthophoto grid of photo 2 (cell centre of [0, 0] at
#: (x_origin, y_origin), rows to the south), followed through the differential rectification.
ORTHO_CELL_EXERCISE = {
    "photo": "2",
    "project": "scene.json",
    "x_origin": 787.5,
    "y_origin": 2032.5,
    "cell_size": 5.0,
    "shape": (403, 420),
    "cell": (250, 150),
}

_CORNER_IDS = ("UL", "UR", "LR", "LL")
_CORNER_NAMES = {"UL": "upper left", "UR": "upper right", "LR": "lower right", "LL": "lower left"}


class ItemizedReport(ExerciseReport):
    """An :class:`ExerciseReport` whose entries are named answers (a corner, the GSD, X, ...), not points.

    Parameters
    ----------
    title : str
    points : list of PointFeedback
        One per answer; ``point`` is the answer's key.
    labels : dict of str -> str, optional
        How each key is printed (default: the key).
    """

    def __init__(self, title, points, labels=None):
        super().__init__(title, points)
        self.labels = dict(labels or {})

    def __repr__(self):
        n_ok = sum(p.status == "correct" for p in self.points)
        if not self.attempted:
            head = f"{self.title}: not attempted yet"
        else:
            head = f"{self.title}: {n_ok} of {len(self.points)} answers correct"
        return "\n".join([head] + [f"  {self.labels.get(p.point, p.point)}: {p.message}" for p in self.points])


def _scene_inputs(photo_id, project="scene.json"):
    """Photo, sensor and DEM of a photo of the scene project (data/scene.json)."""
    from ..dem import read_dem
    from ..io import load_project
    from .datasets import data_path

    proj = load_project(data_path(project))
    dem = read_dem(data_path(proj.raw.get("scene", {}).get("dem", "terrain_dem.asc")))
    return proj.photos[photo_id], proj.sensor(photo_id), dem


def _as_vector(value, n):
    """``value`` as a finite float array of n numbers, or None."""
    try:
        a = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        return None
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        return None
    return a


def _as_number(value):
    a = _as_vector(value, 1)
    return None if a is None else float(a[0])


def _plane_hits(M, centre, camera_xyf, xy, Z):
    """Where image rays meet the plane Z, as a student's formula gives them: no check of the ray's direction.

    X = X0 + (Z - Z0) (R v)_X / (R v)_Z with v = (x - x0, y - y0, -f) and R = M^T; NaN where (R v)_Z = 0.
    """
    x0, y0, f = camera_xyf
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    v = np.column_stack([xy[:, 0] - x0, xy[:, 1] - y0, np.full(len(xy), -f)]) @ np.asarray(M)  # rows: (M^T v)^T
    with np.errstate(all="ignore"):
        t = (float(Z) - centre[2]) / v[:, 2]
        return np.column_stack([centre[0] + t * v[:, 0], centre[1] + t * v[:, 1]])


def _feedback(key, status, distance, message):
    return PointFeedback(key, status, float(distance), message)


def _wrong(key, distance, unit, hint, fallback):
    msg = f"off by {distance:.4g} {unit}"
    msg += f" -- hint: {hint}" if hint else f" -- {fallback}"
    return _feedback(key, "wrong", distance, msg)


_RECT_HINTS = {
    "radians": 'the angles are in degrees: convert them (np.radians, or unit="deg") before taking sines and cosines',
    "transpose": "M and R = M^T are mixed up: inverse collinearity turns the image vector (x - x0, y - y0, -f) "
    "into a ground direction with R = M^T",
    "pixel centres": "these are the centres of the corner pixels: the image's corners are the outer corners of "
    "the pixel area, half a pixel further out (Sensor.corners)",
    "pixels": "the corner coordinates went in as pixels: photo coordinates are in mm (pixels x pixel size, "
    "from the image centre)",
    "f in m": "f was taken in metres: x, y, x0, y0 and f all have to be in mm",
    "principal point": "the principal point is missing: the image vector is (x - x0, y - y0, -f)",
    "height zero": "that is the plane Z = 0: the lecture's plane is at the mean terrain height (dem.mean_height)",
    "swapped": "X and Y are swapped: X is the easting, Y the northing",
    "flying height": "that uses the flying height above Z = 0: the GSD needs the height above the plane, "
    "Z0 - Z (mean terrain height)",
    "units": "a unit is off by a factor of 1000: pixel size and f both in mm (0.5 mm and 152.14 mm), heights in m",
    "frame": "that is the width of the whole footprint (frame size x scale): the GSD is one pixel's share of it",
}


def check_exercise_rectify_corners(answers, *, photo=None, tolerance=0.01, gsd_tolerance=1e-4):
    """Self-check of notebook 06's exercise: the image corners on the mean-height plane and the nominal GSD.

    The reference is photolib's :func:`~photolib.rectify.image_footprint` (the outer corners of the
    pixel area, :attr:`~photolib.sensor.Sensor.corners`, by inverse collinearity onto the plane at the
    DEM's mean height, ``dem.mean_height``) and :func:`~photolib.rectify.nominal_gsd` for a photo of
    ``data/scene.json`` (default: :data:`RECTIFY_CORNERS_EXERCISE`, photo "2") with the scene's DEM.
    A wrong answer gets a hint when it matches a typical mistake: degrees taken as radians, M in place
    of M^T, the corner pixels' centres instead of the outer corners, pixels used as mm, f in metres,
    the principal point left out, the plane Z = 0, X and Y swapped, the corners in another order; for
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
        Largest error (m) counted as correct for the GSD (default 0.1 mm).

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
    from ..rectify import image_footprint, nominal_gsd

    photo_id = str(photo or RECTIFY_CORNERS_EXERCISE["photo"])
    keys = list(_CORNER_IDS) + ["gsd"]
    labels = {k: f"corner {k} ({_CORNER_NAMES[k]})" for k in _CORNER_IDS}
    labels["gsd"] = "nominal GSD"
    title = f"exercise: corners on the mean-height plane (photo {photo_id})"
    answers = {} if answers is None else answers
    if not isinstance(answers, dict):
        return ItemizedReport(
            title,
            [_feedback(k, "invalid", np.nan, 'answers must be a dict {"corners": ..., "gsd": ...}') for k in keys],
            labels,
        )
    ph, sensor, dem = _scene_inputs(photo_id, RECTIFY_CORNERS_EXERCISE["project"])
    Zm = dem.mean_height
    ref = image_footprint(ph, sensor, Zm)[:, :2]
    gsd = nominal_gsd(ph, sensor, Zm)
    out = []

    # ---- corners
    corners = answers.get("corners")
    arr = None
    if corners is not None:
        try:
            arr = np.asarray(corners, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is not None and (
            arr.ndim != 2 or arr.shape[0] != 4 or arr.shape[1] not in (2, 3) or not np.all(np.isfinite(arr))
        ):
            arr = None
    if corners is None:
        out += [_feedback(k, "missing", np.nan, "not attempted") for k in _CORNER_IDS]
    elif arr is None:
        out += [
            _feedback(
                k,
                "invalid",
                np.nan,
                '"corners" must be 4 rows of finite (X, Y) or (X, Y, Z) in m, in the order UL, UR, LR, LL',
            )
            for k in _CORNER_IDS
        ]
    else:
        cam = (ph.camera.x0, ph.camera.y0, ph.camera.f)
        img = sensor.corners
        centres = np.column_stack(
            sensor.pixel_to_photo(
                np.array([0, 0, sensor.height_px - 1, sensor.height_px - 1]),
                np.array([0, sensor.width_px - 1, sensor.width_px - 1, 0]),
            )
        )
        half_px = np.array([[-1, 1], [1, 1], [1, -1], [-1, -1]]) * np.array(sensor.shape[::-1]) / 2.0
        variants = [
            ("radians", _plane_hits(_as_radians_mistake(ph).M, ph.centre, cam, img, Zm)),
            ("transpose", _plane_hits(ph.M.T, ph.centre, cam, img, Zm)),
            ("pixel centres", _plane_hits(ph.M, ph.centre, cam, centres, Zm)),
            ("pixels", _plane_hits(ph.M, ph.centre, cam, half_px, Zm)),
            ("f in m", _plane_hits(ph.M, ph.centre, (cam[0], cam[1], cam[2] / 1000.0), img, Zm)),
            ("principal point", _plane_hits(ph.M, ph.centre, (0.0, 0.0, cam[2]), img, Zm)),
            ("height zero", _plane_hits(ph.M, ph.centre, cam, img, 0.0)),
        ]
        for k, key in enumerate(_CORNER_IDS):
            a = arr[k, :2]
            d = float(np.hypot(*(a - ref[k])))
            z_note = ""
            if arr.shape[1] == 3 and abs(arr[k, 2] - Zm) > tolerance:
                z_note = "; and Z of a corner is the plane's height, the mean terrain height"
            if d <= tolerance:
                if z_note:
                    out.append(_feedback(key, "wrong", abs(arr[k, 2] - Zm), "X and Y are right" + z_note))
                else:
                    out.append(_feedback(key, "correct", d, f"correct (within {tolerance * 100:g} cm)"))
                continue
            hint = None
            others = [j for j in range(4) if j != k and np.hypot(*(a - ref[j])) <= tolerance]
            if others:
                hint = (
                    f"this is where the {_CORNER_NAMES[_CORNER_IDS[others[0]]]} image corner goes: give the "
                    f"corners in the order upper left, upper right, lower right, lower left of the image "
                    f"(x, y of Sensor.corners), not of the ground"
                )
            for kind, sol in variants:
                if hint is None and np.all(np.isfinite(sol[k])) and np.hypot(*(a - sol[k])) <= max(tolerance, 1e-4 * d):
                    hint = _RECT_HINTS[kind]
            if hint is None and np.hypot(*(a[::-1] - ref[k])) <= tolerance:
                hint = _RECT_HINTS["swapped"]
            out.append(
                _wrong(
                    key,
                    d,
                    "m",
                    hint + z_note if hint else None,
                    "check the image corner (mm), the image vector and the plane height" + z_note,
                )
            )

    # ---- GSD
    g = answers.get("gsd")
    if g is None:
        out.append(_feedback("gsd", "missing", np.nan, "not attempted"))
    else:
        v = _as_number(g)
        if v is None:
            out.append(_feedback("gsd", "invalid", np.nan, "the GSD must be one finite number, m"))
        else:
            d = abs(v - gsd)
            if d <= gsd_tolerance:
                out.append(_feedback("gsd", "correct", d, f"correct (within {gsd_tolerance * 1000:g} mm)"))
            else:
                p, f = sensor.pixel_size, ph.camera.f

                def near(w):
                    return abs(v - w) <= max(gsd_tolerance, 1e-6 * abs(w))

                hint = None
                if near(p * ph.Z0 / f):
                    hint = _RECT_HINTS["flying height"]
                elif near(gsd * 1000) or near(gsd / 1000):
                    hint = _RECT_HINTS["units"]
                elif near(gsd * sensor.width_px) or near(gsd * sensor.height_px):
                    hint = _RECT_HINTS["frame"]
                out.append(
                    _wrong("gsd", d, "m", hint, "GSD = pixel size x (Z0 - Z) / f with the mean terrain height Z")
                )
    return ItemizedReport(title, out, labels)


_ORTHO_KEYS = ("X", "Y", "Z", "x", "y", "row", "col")
_ORTHO_HINTS = {
    "corner": "that is the cell's upper-left corner: x_origin, y_origin is the centre of cell [0, 0], so the "
    "centre of [row, col] is X = x_origin + col x cell size, Y = y_origin - row x cell size",
    "swapped cell": "row and column are swapped: the column counts along X (east), the row along -Y (south)",
    "north": "rows count southwards: Y = y_origin - row x cell size",
    "mean": "that is the mean terrain height: an orthophoto takes each cell's own height from the DEM "
    "(differential rectification)",
    "nearest": "that is the height of the nearest DEM cell: interpolate bilinearly between the four "
    "surrounding cell centres (dem.height's default)",
    "bicubic": "that is the bicubic height: the orthophoto uses the DEM's bilinear surface (dem.height's default)",
    "plane": "those are the image coordinates of the cell on the mean-height plane: with the DEM height of the "
    "cell they move by the relief displacement",
    "radians": 'the angles are in degrees: convert them (np.radians, or unit="deg") before taking sines and cosines',
    "transpose": "M and R = M^T are mixed up: collinearity (ground -> image) uses M",
    "principal point": "the principal point is missing: x = x0 - f ..., y = y0 - f ...",
    "swapped xy": "x and y are swapped",
    "units": "a unit is off by a factor of 1000: image coordinates and f in mm, ground coordinates in m",
    "half pixel": "that is half a pixel off: pixel centres are at whole numbers, col = (x / p) + W/2 - 1/2, "
    "row = H/2 - (y / p) - 1/2 (photolib.sensor)",
    "y down": "rows run downwards while y runs upwards: row = H/2 - y/p - 1/2",
    "mm": "that is still in mm: divide by the pixel size (mm per pixel)",
    "swapped rc": "row and column are swapped: the column follows x, the row follows -y",
    "follows": "it follows from your {what}: fix {fix} first",
}


def check_exercise_ortho_cell(answers, *, tolerance_ground=0.001, tolerance_image=0.001, tolerance_pixel=0.005):
    """Self-check of notebook 07's exercise: one orthophoto cell followed to the photo.

    The task (:data:`ORTHO_CELL_EXERCISE`): on the 5 m orthophoto grid of photo "2" of
    ``data/scene.json`` (centre of cell [0, 0] at (787.5, 2032.5) m, 403 x 420 cells), take the cell
    (row 250, col 150) and give its centre X, Y (m), its terrain height Z from the scene's DEM
    (bilinear, m), its photo coordinates x, y by the collinearity equations (mm) and its pixel
    position row, col in the photo (px, pixel centres at whole numbers, :mod:`photolib.sensor`).

    Each answer is compared with photolib (:meth:`~photolib.raster.Georeference.xy_of`,
    :meth:`~photolib.dem.DEM.height`, :func:`~photolib.collinearity.collinearity`,
    :meth:`~photolib.sensor.Sensor.photo_to_pixel`). A wrong answer that follows correctly from the
    student's own (wrong) earlier answers says so; otherwise the typical mistakes get a hint: the
    cell's corner instead of its centre, row and column swapped, rows counted northwards, the mean
    height or the nearest/bicubic DEM height, degrees as radians, M^T for M, no principal point,
    the plane's image point, x and y swapped, mm/m, half a pixel, row not flipped, mm not divided by
    the pixel size. The correct answer is never printed.

    Parameters
    ----------
    answers : dict
        Keys "X", "Y", "Z" (m), "x", "y" (mm), "row", "col" (px); missing keys are "not attempted".
    tolerance_ground, tolerance_image, tolerance_pixel : float
        Largest errors counted as correct: m, mm, px.

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_exercise_ortho_cell(None)
    exercise: orthophoto cell (250, 150) of photo 2: not attempted yet
      X: not attempted
      Y: not attempted
      Z: not attempted
      x: not attempted
      y: not attempted
      row: not attempted
      col: not attempted
    """
    from ..collinearity import collinearity
    from ..orientation import Camera
    from ..raster import Georeference

    spec = ORTHO_CELL_EXERCISE
    r, c = spec["cell"]
    title = f"exercise: orthophoto cell ({r}, {c}) of photo {spec['photo']}"
    labels = {"X": "X", "Y": "Y", "Z": "Z", "x": "x", "y": "y", "row": "row", "col": "col"}
    answers = {} if answers is None else answers
    if not isinstance(answers, dict):
        return ItemizedReport(
            title,
            [_feedback(k, "invalid", np.nan, 'answers must be a dict {"X": ..., "Y": ..., ...}') for k in _ORTHO_KEYS],
            labels,
        )
    ph, sensor, dem = _scene_inputs(spec["photo"], spec["project"])
    grid = Georeference(spec["x_origin"], spec["y_origin"], spec["cell_size"], spec["shape"])
    cell = grid.cell_size
    X, Y = grid.xy_of(r, c)
    Z = float(dem.height(X, Y))
    xy = collinearity(ph, [X, Y, Z])
    prow, pcol = sensor.photo_to_pixel(*xy)
    ref = {"X": X, "Y": Y, "Z": Z, "x": xy[0], "y": xy[1], "row": prow, "col": pcol}
    tol = {
        "X": tolerance_ground,
        "Y": tolerance_ground,
        "Z": tolerance_ground,
        "x": tolerance_image,
        "y": tolerance_image,
        "row": tolerance_pixel,
        "col": tolerance_pixel,
    }
    unit = {"X": "m", "Y": "m", "Z": "m", "x": "mm", "y": "mm", "row": "px", "col": "px"}
    given = {}
    out = {}
    for k in _ORTHO_KEYS:
        if answers.get(k) is None:
            out[k] = _feedback(k, "missing", np.nan, "not attempted")
            continue
        v = _as_number(answers[k])
        if v is None:
            out[k] = _feedback(k, "invalid", np.nan, f"{k} must be one finite number, {unit[k]}")
            continue
        given[k] = v
        if abs(v - ref[k]) <= tol[k]:
            out[k] = _feedback(k, "correct", abs(v - ref[k]), f"correct (within {tol[k]:g} {unit[k]})")

    def close(k, w):
        return w is not None and np.isfinite(w) and abs(given[k] - w) <= tol[k]

    def wrong(*keys):
        return any(k in out and out[k].status == "wrong" for k in keys)

    def fail(k, hint, fallback):
        out[k] = _wrong(k, abs(given[k] - ref[k]), unit[k], hint, fallback)

    # X, Y: the cell centre
    xmin, _, _, ymax = grid.bounds
    cell_variants = {
        "corner": (xmin + c * cell, ymax - r * cell),
        "swapped cell": grid.xy_of(c, r),
        "north": (X, spec["y_origin"] + r * cell),
    }
    for i, k in enumerate(("X", "Y")):
        if k in given and k not in out:
            hint = next((_ORTHO_HINTS[n] for n, v in cell_variants.items() if close(k, v[i])), None)
            fail(k, hint, "the cell centre is X = x_origin + col x cell, Y = y_origin - row x cell")

    # Z: the DEM at the cell centre (or at the student's own X, Y)
    def dem_at(XY, method="bilinear"):
        h = dem.height(XY[0], XY[1], method=method, outside="mask")
        return None if np.ma.is_masked(h) else float(h)

    if "Z" in given and "Z" not in out:
        hint = None
        own = (given.get("X", X), given.get("Y", Y))
        if wrong("X", "Y") and close("Z", dem_at(own)):
            hint = _ORTHO_HINTS["follows"].format(what="X, Y", fix="them")
        elif close("Z", dem.mean_height):
            hint = _ORTHO_HINTS["mean"]
        elif close("Z", dem_at((X, Y), "nearest")):
            hint = _ORTHO_HINTS["nearest"]
        elif close("Z", dem_at((X, Y), "bicubic")):
            hint = _ORTHO_HINTS["bicubic"]
        fail("Z", hint, "Z = the DEM's bilinear height at the cell centre")

    # x, y: collinearity of the cell's ground point
    def project(photo, ground):
        with np.errstate(all="ignore"):
            return collinearity(photo, ground, check=False)

    if any(k in given and k not in out for k in ("x", "y")):
        own = np.array([given.get("X", X), given.get("Y", Y), given.get("Z", Z)])
        own_xy = project(ph, own) if wrong("X", "Y", "Z") else None
        f_m = Photo(
            Camera(ph.camera.x0, ph.camera.y0, ph.camera.f / 1000.0),
            ph.omega,
            ph.phi,
            ph.kappa,
            ph.X0,
            ph.Y0,
            ph.Z0,
            unit="rad",
        )
        no_pp = Photo(Camera(0.0, 0.0, ph.camera.f), ph.omega, ph.phi, ph.kappa, ph.X0, ph.Y0, ph.Z0, unit="rad")
        variants = [
            ("radians", project(_as_radians_mistake(ph), [X, Y, Z])),
            ("transpose", project(_transposed_mistake(ph), [X, Y, Z])),
            ("principal point", project(no_pp, [X, Y, Z])),
            ("plane", project(ph, [X, Y, dem.mean_height])),
            ("units", project(f_m, [X, Y, Z])),
        ]
        for i, k in enumerate(("x", "y")):
            if k not in given or k in out:
                continue
            hint = None
            if own_xy is not None and close(k, own_xy[i]):
                hint = _ORTHO_HINTS["follows"].format(what="X, Y, Z", fix="them")
            if hint is None:
                hint = next((_ORTHO_HINTS[n] for n, v in variants if close(k, v[i])), None)
            if hint is None and close(k, xy[1 - i]):
                hint = _ORTHO_HINTS["swapped xy"]
            fail(k, hint, "x, y = the collinearity equations of (X, Y, Z), in mm")

    # row, col: the sensor's pixel position
    if any(k in given and k not in out for k in ("row", "col")):
        p = sensor.pixel_size
        H, W = sensor.shape
        own = (given.get("x", xy[0]), given.get("y", xy[1]))
        own_rc = sensor.photo_to_pixel(*own) if wrong("x", "y") else None
        variants = [
            ("half pixel", (prow + 0.5, pcol + 0.5)),
            ("half pixel", (prow - 0.5, pcol - 0.5)),
            ("y down", (H / 2 + xy[1] / p - 0.5, pcol)),
            ("mm", (prow * p, pcol * p)),
            ("mm", (-xy[1], xy[0])),
            ("mm", (H / 2 * p - xy[1], W / 2 * p + xy[0])),
        ]
        for i, k in enumerate(("row", "col")):
            if k not in given or k in out:
                continue
            hint = None
            if own_rc is not None and close(k, own_rc[i]):
                hint = _ORTHO_HINTS["follows"].format(what="x, y", fix="them")
            if hint is None:
                hint = next((_ORTHO_HINTS[n] for n, v in variants if close(k, v[i])), None)
            if hint is None and close(k, (prow, pcol)[1 - i]):
                hint = _ORTHO_HINTS["swapped rc"]
            fail(k, hint, "row, col from x, y by the sensor (Sensor.photo_to_pixel)")
    return ItemizedReport(title, [out[k] for k in _ORTHO_KEYS], labels)


__all__ += [
    "ItemizedReport",
    "RECTIFY_CORNERS_EXERCISE",
    "ORTHO_CELL_EXERCISE",
    "check_exercise_rectify_corners",
    "check_exercise_ortho_cell",
]
