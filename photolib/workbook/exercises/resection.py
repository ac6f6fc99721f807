"""The space resection exercise (notebook 08): the exterior orientation of photo "2" of the scene.

:func:`resection_exercise_data` makes the exercise's data (nine GCPs on the course terrain and their
measured pixel positions, deterministic); :func:`check_exercise_resection` compares an answer with
photolib's least-squares resection of them and names the typical mistake whose data the answer
solves (found by a Gauss-Newton step from the answer that is practically zero).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from photolib import (
    Camera,
    Photo,
    PhotolibError,
    Sensor,
    collinearity,
    eop_jacobian,
    load_project,
    monoplot_robust,
    space_resection,
)

from ..datasets import data_path
from ..scene import scene_photo
from .feedback import ExerciseReport, PointFeedback, feedback_mode, fixed_tolerance, missing, same_status, scoring_now
from .students import student_id, variant_seed

__all__ = [
    "RESECTION_EXERCISE_PHOTO",
    "RESECTION_EXERCISE_SIGMA_PX",
    "RESECTION_TOLERANCE",
    "ResectionExercise",
    "resection_exercise_data",
    "resection_variants",
    "RESECTION_HINTS",
    "ResectionReport",
    "check_exercise_resection",
]

#: Photo of ``data/scene.json`` whose exterior orientation the resection exercise asks for.
RESECTION_EXERCISE_PHOTO = "2"

#: Standard deviation of the exercise's image measurements, px (0.05 mm on the 0.5 mm pixels of camera "small").
RESECTION_EXERCISE_SIGMA_PX = 0.1

#: Tolerances of :func:`check_exercise_resection`: largest angle difference (deg), centre distance (m).
RESECTION_TOLERANCE = {"angle_deg": 0.01, "centre_m": 0.1}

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
    camera: Camera
    sensor: Sensor
    control: dict
    measurements: dict
    sigma_px: float

    @property
    def sigma_mm(self) -> float:
        """Standard deviation of an image coordinate, mm."""
        return self.sigma_px * self.sensor.pixel_size


def _resection_exercise_tables() -> tuple:
    """The exercise data of the student in force (:func:`~photolib.workbook.exercises.students.student_id`)."""
    return _exercise_tables_of(variant_seed(student_id(), "resection"))


@functools.lru_cache(maxsize=8)
def _exercise_tables_of(seed: int | None) -> tuple:
    """Exercise data (computed once per variant): ids, ground (N, 3), measured (row, col) (N, 2), measuring
    order, sensor, camera. A student's variant (``seed``) turns and moves the photo (up to 1-2 deg, 25-30 m)
    and draws the GCPs and the noise anew; None is the lecture's own exercise."""
    photo, sensor, dem = scene_photo(RESECTION_EXERCISE_PHOTO)
    rng = np.random.default_rng(_RESECTION_SEED if seed is None else seed)
    if seed is not None:
        w, p, k = np.array(photo.angles_deg) + rng.uniform([-1, -1, -2], [1, 1, 2])
        X0, Y0, Z0 = np.array(photo.centre) + rng.uniform([-25, -25, -30], [25, 25, 30])
        photo = Photo(photo.camera, w, p, k, X0, Y0, Z0, unit="deg", name=photo.name)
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


def resection_exercise_data() -> ResectionExercise:
    """The data of the space resection exercise of notebook 08 (photo "2" of ``data/scene.json``).

    Nine ground control points on the course terrain, seen in photo "2" (camera "small", 400 x 400 px
    of 0.5 mm): their ground coordinates (m) and their measured pixel positions with a standard
    deviation of 0.1 px. The true orientation of the photo is that of ``data/scene.json`` (a student's
    own is turned and moved a little, and their GCPs and noise are drawn for their id); the exercise
    asks for the least-squares estimate from these data, which differs from it by the measuring noise.
    Deterministic (seeded); a fresh copy on every call.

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


def _measured_xy(sensor: Sensor, rc: np.ndarray) -> np.ndarray:
    """Image coordinates (N, 2), mm, of the measured pixel positions (row, col)."""
    return np.column_stack(sensor.pixel_to_photo(rc[:, 0], rc[:, 1]))


def resection_variants() -> list[tuple[str, Camera, np.ndarray, np.ndarray]]:
    """The exercise's data as the typical mistakes turn them: list of (key, camera, xy mm (N, 2), ground (N, 3)).

    The first is "right" (the data as the exercise means them); every other key names its hint in
    :data:`RESECTION_HINTS` ("without G03" that of "without").
    """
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
        ("pp sign", Camera(-camera.x0, -camera.y0, camera.f, name=camera.name), xy, ground),
        ("swapped XY", camera, xy, ground[:, [1, 0, 2]]),
        ("paired by position", camera, xy[order], ground),
    ]
    for k, pid in enumerate(ids):
        keep = np.arange(len(ids)) != k
        out.append((f"without {pid}", camera, xy[keep], ground[keep]))
    return out


#: The hints of the typical mistakes (keys of :func:`resection_variants` and a few more), with format fields
#: {p} (pixel size), {x0}, {y0} (principal point), {n} (GCPs), {pid}, {names}, {at}, {ct}.
RESECTION_HINTS = {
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
    "pp sign": "the sign of the principal point: the collinearity equations use x - x0 and y - y0 with the camera's "
    "x0 = {x0:g} mm, y0 = {y0:g} mm: subtract them, do not add them",
    "signs": "flipped angle signs ({names} with the wrong sign): the lecture's M = R3(kappa) R2(phi) R1(omega) has "
    "R1 = [[1, 0, 0], [0, cos, sin], [0, -sin, cos]], R2 = [[cos, 0, -sin], [0, 1, 0], [sin, 0, cos]], "
    "R3 = [[cos, sin, 0], [-sin, cos, 0], [0, 0, 1]]: check the signs of the sines, and that you report the "
    "angles of M (ground -> image), not of R = M^T",
    "kappa180": "kappa is 180 deg off: your image axes are turned by half a turn (x must point right and y up: "
    "x = (col + 0.5 - W/2) p, y = (H/2 - row - 0.5) p), or the iteration started from a kappa on the other side; "
    "start kappa from a 2D similarity transformation of the image to the ground coordinates",
    "rounded": "your answer is rounded too coarsely: the tolerance is {at:g} deg for the angles and {ct:g} m for the "
    "centre, so give the angles to 0.001 deg and the centre to 0.01 m",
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

    noun = "parts"
    _NAMES = {"angles": "angles (omega, phi, kappa)", "centre": "centre (X0, Y0, Z0)"}

    def __init__(
        self, title: str, points: list[PointFeedback], hint: str | None = None, rms: float = float("nan")
    ) -> None:
        super().__init__(title, points)
        self.hint = hint
        self.rms = rms

    def label(self, entry: PointFeedback) -> str:
        return self._NAMES.get(entry.point, entry.point)

    def headline(self) -> str:
        if self.attempted and self.all_correct:
            return f"{self.title}: correct"
        return super().headline()

    def __repr__(self) -> str:
        text = super().__repr__()
        return text + f"\n  hint: {self.hint}" if self.hint else text


def _resection_answer(answer: object) -> tuple[np.ndarray | None, np.ndarray | None, str | None]:
    """(angles deg (3,) or None, centre m (3,) or None, problem text or None) of an answer."""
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

    def group(keys: tuple[str, ...]) -> tuple[np.ndarray | None, str | None]:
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


def _gauss_newton_step(camera: Camera, xy: np.ndarray, ground: np.ndarray, p: np.ndarray) -> np.ndarray:
    """One Gauss-Newton correction of the collinearity equations at p (rad, m); NaN if undefined."""
    try:
        with np.errstate(all="ignore"):
            photo = Photo(camera, *p, unit="rad")
            F, J = eop_jacobian(photo, ground, check=False)
            A = J.reshape(-1, 6)
            dp = np.linalg.lstsq(A, (xy - F).ravel(), rcond=None)[0]
    except (PhotolibError, np.linalg.LinAlgError, ValueError):
        return np.full(6, np.nan)
    return dp


def _wrap_deg(a: object) -> np.ndarray:
    return (np.asarray(a, dtype=float) + 180.0) % 360.0 - 180.0


def _grade_parts(
    angles: np.ndarray | None,
    centre: np.ndarray | None,
    ref: np.ndarray,
    angle_tolerance: float,
    centre_tolerance: float,
) -> list[PointFeedback]:
    """The entries "angles" and "centre" of an answer against photolib's least-squares solution."""
    items = []
    if angles is None:
        items.append(missing("angles"))
    else:
        diff = np.abs(_wrap_deg(angles - np.degrees(ref[:3])))
        da = float(diff.max())
        if da <= angle_tolerance:
            items.append(PointFeedback("angles", "correct", da, f"correct (within {angle_tolerance:g} deg)"))
        else:
            worst = _ANGLE_KEYS[int(np.argmax(diff))]
            items.append(PointFeedback("angles", "wrong", da, f"off by up to {da:.4f} deg (most in {worst})"))
    if centre is None:
        items.append(missing("centre"))
    else:
        dc = float(np.linalg.norm(centre - ref[3:]))
        if dc <= centre_tolerance:
            items.append(PointFeedback("centre", "correct", dc, f"correct (within {centre_tolerance * 100:g} cm)"))
        else:
            items.append(PointFeedback("centre", "wrong", dc, f"off by {dc:.3f} m"))
    return items


@fixed_tolerance
def check_exercise_resection(
    answer: Mapping | Photo | object,
    *,
    angle_tolerance: float = RESECTION_TOLERANCE["angle_deg"],
    centre_tolerance: float = RESECTION_TOLERANCE["centre_m"],
) -> ResectionReport:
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
    forgotten or added, X and Y swapped, GCPs paired by position instead of by id, a GCP left out, the true
    orientation copied from the project file, another local minimum; and from the answer itself: angle
    signs flipped, kappa 180 deg off, an answer rounded too coarsely. The correct answer is never printed.

    Parameters
    ----------
    answer : dict, Photo or SpaceResection
        ``{"omega": deg, "phi": deg, "kappa": deg, "X0": m, "Y0": m, "Z0": m}``; a Photo or a
        SpaceResection result is read in its own units.
    angle_tolerance : float
        Largest angle difference counted as correct, deg (default 0.01; sigma is about 0.03).
    centre_tolerance : float
        Largest centre distance counted as correct, m (default 0.1; sigma is about 1 m).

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
        return ResectionReport(title, same_status(("angles", "centre"), "invalid", problem))
    if angles is None and centre is None:
        return ResectionReport(title, [missing("angles"), missing("centre")])
    ids, ground, rc, _, sensor, camera = _resection_exercise_tables()
    sigma = RESECTION_EXERCISE_SIGMA_PX * sensor.pixel_size
    xy = _measured_xy(sensor, rc)
    ref = space_resection(camera, xy, ground, ids=list(ids), history=False, sigma0_prior=sigma).parameters
    report = ResectionReport(title, _grade_parts(angles, centre, ref, angle_tolerance, centre_tolerance))
    if report.all_correct or angles is None or centre is None:
        return report
    report.hint = _resection_hint(angles, centre, ref, angle_tolerance, centre_tolerance)
    return report


def _mistake_hint(angles: np.ndarray, centre: np.ndarray, tol: np.ndarray) -> str | None:
    """The typical mistake whose data the answer solves (a practically zero Gauss-Newton step), or None."""
    ids, _, _, _, sensor, camera = _resection_exercise_tables()
    readings = [("deg", np.concatenate([np.radians(angles), centre])), ("rad", np.concatenate([angles, centre]))]
    fmt_args = dict(p=sensor.pixel_size, x0=camera.x0, y0=camera.y0, n=len(ids))
    for reading, p in readings:
        for key, cam, xy, g in resection_variants():
            step = _gauss_newton_step(cam, xy, g, p)
            if not (np.all(np.isfinite(step)) and np.all(np.abs(step) <= tol)):
                continue
            if key.startswith("without"):
                hint = RESECTION_HINTS["without"].format(pid=key.split()[1], **fmt_args)
            elif key == "right" and reading == "rad":
                return RESECTION_HINTS["radians"]
            else:
                hint = RESECTION_HINTS[key].format(**fmt_args)
            return hint + ("; and " + RESECTION_HINTS["radians"] if reading == "rad" else "")
    return None


def _angle_hint(angles: np.ndarray, ref: np.ndarray, tol: float) -> str | None:
    """The hint when the angles are the reference's with some signs flipped, or kappa + 180 deg (angles deg, ref rad)."""
    right = np.degrees(ref[:3])
    if np.abs(_wrap_deg(angles - right - [0.0, 0.0, 180.0])).max() <= tol:
        return RESECTION_HINTS["kappa180"]
    for signs in ((-1, -1, -1), (-1, 1, 1), (1, -1, 1), (1, 1, -1), (-1, -1, 1), (-1, 1, -1), (1, -1, -1)):
        if np.abs(_wrap_deg(angles - np.array(signs) * right)).max() <= tol:
            names = ", ".join(n for n, s in zip(_ANGLE_KEYS, signs) if s < 0)
            return RESECTION_HINTS["signs"].format(names=names)
    return None


def _decimals(v: float) -> int:
    """The decimals a number was given with (0..6; 7 when it has more)."""
    return next((d for d in range(7) if abs(v - round(v, d)) <= 1e-9 * max(1.0, abs(v))), 7)


def _rounding_hint(angles: np.ndarray, centre: np.ndarray, ref: np.ndarray, tolerances: tuple) -> str | None:
    """The hint when the answer is the reference rounded to the decimals it was given with (and more coarsely than asked).

    Only in the self-study mode: elsewhere it would tell how close the answer is (an oracle, digit by digit).
    """
    if feedback_mode() != "self-study" or scoring_now():
        return None
    given = np.concatenate([angles, centre])
    right = np.concatenate([np.degrees(ref[:3]), ref[3:]])
    steps = np.array([0.5 * 10.0 ** -_decimals(v) for v in given])
    diff = np.abs(np.concatenate([_wrap_deg(angles - right[:3]), centre - right[3:]]))
    if np.all(diff <= steps * 1.001 + 1e-12) and np.any(steps > 0.5e-7):
        return RESECTION_HINTS["rounded"].format(at=tolerances[0], ct=tolerances[1])
    return None


def _resection_hint(
    angles: np.ndarray, centre: np.ndarray, ref: np.ndarray, angle_tolerance: float, centre_tolerance: float
) -> str:
    """The hint for a complete but wrong answer (angles deg, centre m; ref: the least-squares solution, rad and m)."""
    tolerances = (angle_tolerance, centre_tolerance)
    _, ground, rc, _, sensor, camera = _resection_exercise_tables()
    truth = load_project(data_path("scene.json")).photos[RESECTION_EXERCISE_PHOTO]
    # a mistake is recognised more tightly than an answer is accepted (the accepted rounding is far coarser)
    angle_tolerance, centre_tolerance = min(angle_tolerance, 0.001), min(centre_tolerance, 0.01)
    d_truth = np.abs(_wrap_deg(angles - np.array(truth.angles_deg)))
    if d_truth.max() <= angle_tolerance and np.linalg.norm(centre - truth.centre) <= centre_tolerance:
        return RESECTION_HINTS["truth"]
    hint = _angle_hint(angles, ref, tolerances[0]) or _rounding_hint(angles, centre, ref, tolerances)
    if hint is not None:
        return hint
    tol = np.concatenate([np.full(3, np.radians(angle_tolerance)), np.full(3, centre_tolerance)])
    hint = _mistake_hint(angles, centre, tol)
    if hint is not None:
        return hint
    with np.errstate(all="ignore"):
        photo = Photo(camera, *np.radians(angles), *centre, unit="rad")
        v = collinearity(photo, ground, check=False) - _measured_xy(sensor, rc)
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
        "iterate until the corrections are negligible, with all GCPs at equal weights, the calibrated camera "
        "(x - x0, y - y0) and the image coordinates in mm; give the angles to 0.001 deg and the centre to 0.01 m"
    )
