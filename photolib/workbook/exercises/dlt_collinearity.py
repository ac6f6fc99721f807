"""Exercise 5 of the lecture, parts 1 and 2 (notebooks 02 and 03): points 2-8 by DLT and by collinearity.

The student intersects the lecture's points 2-8 from photos 1 and 2 of ``data/lecture5.json``;
the check recomputes them inside the checking function with photolib
(:func:`~photolib.dlt.dlt_intersection`, :func:`~photolib.intersection.collinearity_intersection`)
and with the typical mistakes made on purpose (degrees as radians, the photos swapped, M^T for M,
f or the image coordinates in metres, the signs of f and of the principal point, the principal
point left out, the erratum X02 = 2033 m, the slide's rounded DLT parameters, one iteration only),
and names the mistake an answer matches. Points in the wrong order and X, Y swapped are recognised
from the answers themselves.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence

import numpy as np

from photolib import (
    Camera,
    DltParameters,
    Photo,
    PhotolibError,
    collinearity_intersection,
    dlt_design_matrix,
    dlt_from_orientation,
    parallax_initial_values,
)
from photolib import dlt_intersection as _dlt
from photolib.plausibility import collect_notes

from .feedback import (
    ExerciseReport,
    answer_dict,
    as_vector,
    closest_hint,
    coarse_decimals_hint,
    fixed_tolerance,
    grade_points,
    item_feedback,
    missing,
    same_status,
    unknown_keys,
    wrong_feedback,
)
from .mistakes import RADIANS_HINT, as_radians_mistake, transposed_mistake, units_hint
from .variants import lecture5_exercise

__all__ = [
    "EXERCISE_POINTS",
    "INTERSECTION_HINTS",
    "INTERSECTION_MISTAKES",
    "check_points",
    "points_report",
    "check_exercise_5_1",
    "check_exercise_5_2",
    "check_dlt_vs_collinearity",
    "DLT_VS_COLLINEARITY_TOLERANCE",
]

#: Points of lecture exercise 5 (part 1 by DLT, part 2 by collinearity).
EXERCISE_POINTS = ("2", "3", "4", "5", "6", "7", "8")

Mistake = Callable[[list, np.ndarray], tuple[list, np.ndarray]]

#: The hints of the intersection exercises, by mistake.
INTERSECTION_HINTS = {
    "radians": RADIANS_HINT,
    "swapped": "the photos are swapped: x', y' belong to photo 1 and x'', y'' to photo 2",
    "transposed": "M and R = M^T are mixed up: collinearity uses M (ground -> image), inverse collinearity uses M^T",
    "f_metres": "f is in mm (152.14), like the image coordinates: do not convert it to metres",
    "xy_metres": "the image coordinates are in mm, like x0, y0 and f: do not convert them to metres",
    "f_sign": "the sign of f: the lecture's equations have x = x0 - f * (...) / (...), with f = +152.14 mm",
    "pp_sign": "the sign of the principal point: subtract x0, y0 from the image coordinates (x - x0), do not add them",
    "pp_missing": "the principal point x0 = 0.008 mm, y0 = -0.012 mm is left out: use x - x0 and y - y0",
    "erratum": "photo 2's X0 is 1966 m (the data table's 2033 m is the erratum of notebook 03)",
    "rounded_dlt": "these are the slide's rounded DLT parameters: compute L1..L11 from the orientation at full precision",
    "one_iteration": "this is the estimate after one iteration: iterate until the largest change is below 0.00001 m",
    "order": "the answers are in the wrong order: each point's answer belongs to another point id",
    "xy_swapped": "X and Y are swapped",
    "height": "X and Y are right but Z is not: check the height formula and the sign of f",
    "not_converged": "X and Y are right but Z is not quite: iterate until the largest change is below 0.00001 m "
    "(from the lecture's initial values), and keep 3 decimals",
    "image_xy_swapped": "x and y of the image coordinates are swapped: each measurement is (x, y), x first",
    "L_sign": "L is the known terms on the right-hand side, x - L4 and y - L8, not L4 - x: the point comes out "
    "mirrored",
    "initial": "these are the initial values (the parallax equation and inverse collinearity): iterate A X = L "
    "from them until the largest change is below 0.00001 m",
    "corrections": "this looks like a correction (a few metres or less), not the point: the lecture's system "
    "gives the total coordinates, L = obs - F(X0) + A X0, and the point is the last estimate",
}


def _camera(photo: Photo, x0: float, y0: float, f: float) -> Photo:
    with collect_notes():  # f in metres on purpose (a mistake's variant): no PlausibilityWarning
        cam = Camera(x0, y0, f)
    return Photo(cam, *photo.angles_deg, photo.X0, photo.Y0, photo.Z0, unit="deg", name=photo.name)


def _with_camera(how: Callable[[Camera], tuple[float, float, float]]) -> Mistake:
    return lambda photos, xy: ([_camera(p, *how(p.camera)) for p in photos], xy)


def _f_sign(photos: list, xy: np.ndarray) -> tuple[list, np.ndarray]:
    """-f in place of f: the same as the image vectors (x - x0, y - y0) reflected through the principal point."""
    pp = np.array([[p.camera.x0, p.camera.y0] for p in photos])
    return photos, 2 * pp - xy


def _erratum(photos: list, xy: np.ndarray) -> tuple[list, np.ndarray]:
    p2 = photos[1]
    return [photos[0], Photo(p2.camera, *p2.angles_deg, 2033.0, p2.Y0, p2.Z0, unit="deg", name=p2.name)], xy


def _rounded_dlt(photos: list, xy: np.ndarray) -> tuple[list, np.ndarray]:
    """The DLT parameters as the slide prints them: L1..L8 to 4 decimals, L9..L11 to 5 significant digits."""
    out = []
    for p in photos:
        L = np.array(dlt_from_orientation(p).L)
        L[:8] = np.round(L[:8], 4)
        L[8:] = [float(f"{v:.5g}") for v in L[8:]]
        out.append(DltParameters(L, name=p.name))
    return out, xy


#: The typical mistakes: (hint key, what they do to the photos and the image coordinates (N, 2 photos, 2)).
INTERSECTION_MISTAKES: tuple[tuple[str, Mistake], ...] = (
    ("radians", lambda photos, xy: ([as_radians_mistake(p) for p in photos], xy)),
    ("swapped", lambda photos, xy: (photos, xy[:, ::-1])),
    ("transposed", lambda photos, xy: ([transposed_mistake(p) for p in photos], xy)),
    ("f_metres", _with_camera(lambda c: (c.x0, c.y0, c.f / 1000))),
    ("xy_metres", lambda photos, xy: (photos, xy / 1000)),
    ("f_sign", _f_sign),
    ("pp_sign", _with_camera(lambda c: (-c.x0, -c.y0, c.f))),
    ("pp_missing", _with_camera(lambda c: (0.0, 0.0, c.f))),
    ("erratum", _erratum),
    ("rounded_dlt", _rounded_dlt),
    ("image_xy_swapped", lambda photos, xy: (photos, xy[..., ::-1])),
)


def _mistake_solutions(photos: list[Photo], xy: np.ndarray, solve: Callable) -> list[tuple[str, np.ndarray]]:
    """What the typical mistakes produce, by both methods: list of (hint, ground points (N, 3)).

    A wrong input gives rays that do not meet, and then the two methods disagree. A student's own
    program does not refuse a point behind the cameras as photolib does, so neither do these solutions.
    """
    variants = []
    for key, make in INTERSECTION_MISTAKES:
        for how in ("collinearity", "dlt"):
            try:
                with np.errstate(all="ignore"):
                    variants.append((INTERSECTION_HINTS[key], solve(how, *make(photos, xy), strict=False)))
            except (PhotolibError, AttributeError, TypeError, ValueError):
                continue
    with np.errstate(all="ignore"):
        steps = collinearity_intersection(photos, xy, errors="flag", history=True, check_behind=False).history
    variants.append((INTERSECTION_HINTS["one_iteration"], steps[0].estimate))
    with contextlib.suppress(PhotolibError, ValueError):
        variants.append((INTERSECTION_HINTS["initial"], parallax_initial_values(*photos, xy[:, 0], xy[:, 1]).ground))
    with contextlib.suppress(PhotolibError, ValueError, np.linalg.LinAlgError):
        variants.append((INTERSECTION_HINTS["L_sign"], _dlt_minus_L(photos, xy)))
    return variants


def _dlt_minus_L(photos: list[Photo], xy: np.ndarray) -> np.ndarray:
    """The DLT points solved with L4 - x, L8 - y (the right-hand side's sign wrong), (N, 3)."""
    A, L = dlt_design_matrix([dlt_from_orientation(p) for p in photos], xy)
    return np.array([np.linalg.lstsq(A[k], -L[k], rcond=None)[0] for k in range(len(xy))])


def _intersection_hint(
    a: np.ndarray, d: float, k: int, reference: np.ndarray, variants: list, tolerance: float
) -> str | None:
    """The hint for the wrong answer ``a`` (at distance d) of point k, or None."""
    hint = closest_hint(a, variants, k, max(tolerance, 1e-3 * d))
    if hint is None:
        hint = units_hint(a, reference[k], tolerance)
    if hint is None and np.linalg.norm(a[[1, 0, 2]] - reference[k]) <= tolerance:
        hint = INTERSECTION_HINTS["xy_swapped"]
    if hint is None and any(np.linalg.norm(a - r) <= tolerance for j, r in enumerate(reference) if j != k):
        hint = INTERSECTION_HINTS["order"]
    if hint is None and np.linalg.norm(a) < 100 < np.linalg.norm(reference[k]):
        hint = INTERSECTION_HINTS["corrections"]
    if hint is None and np.linalg.norm(a[:2] - reference[k, :2]) <= tolerance:
        # a Z near the right one is a loop stopped early or rounded, not a wrong height formula
        near = abs(a[2] - reference[k, 2]) < 1.0
        hint = coarse_decimals_hint(a, 3) or INTERSECTION_HINTS["not_converged" if near else "height"]
    return hint


def points_report(
    answers: dict | None,
    method: str,
    *,
    points: Sequence[str] = EXERCISE_POINTS,
    tolerance: float = 0.01,
    title: str = "exercise",
) -> ExerciseReport:
    """Check ground coordinates of lecture points against photolib's own solution.

    Parameters
    ----------
    answers : dict of point id -> (X, Y, Z), or None
        The student's answers in m (keys may be int or str; any array shape holding three numbers).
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
    answers = answer_dict(answers, str_keys=True)
    if answers is None:
        return ExerciseReport(title, same_status(points, "invalid", "answers must be a dict {point id: (X, Y, Z)}"))
    project = lecture5_exercise()
    photos = [project.photos["1"], project.photos["2"]]
    xy = np.array([[project.points[p]["1"], project.points[p]["2"]] for p in points])

    def solve(how: str, photos: list, xy: np.ndarray, strict: bool = True) -> np.ndarray:
        if how == "dlt":
            return _dlt(photos, xy).ground
        return collinearity_intersection(photos, xy, errors="flag", history=False, check_behind=strict).ground

    reference = solve(method, photos, xy)
    variants = _mistake_solutions(photos, xy, solve)

    def hint_for(k: int, a: np.ndarray, d: float) -> str | None:
        return _intersection_hint(a, d, k, reference, variants, tolerance)

    fallback = "check each step against the lecture's worked example"
    items = grade_points(points, answers, reference, tolerance, hint_for, fallback)
    return ExerciseReport(title, items, unknown=unknown_keys(answers, points))


#: :func:`points_report` as students call it: ``tolerance=`` counts in the self-study mode only.
check_points = fixed_tolerance(points_report)


@fixed_tolerance
def check_exercise_5_1(answers: dict | None, tolerance: float = 0.01) -> ExerciseReport:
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
    return points_report(answers, "dlt", tolerance=tolerance, title="exercise 5.1 (DLT)")


@fixed_tolerance
def check_exercise_5_2(answers: dict | None, tolerance: float = 0.01) -> ExerciseReport:
    """Self-check of exercise 5, part 2: the same points 2-8, by collinearity intersection (least squares).

    The reference is :func:`~photolib.intersection.collinearity_intersection` of photos 1 and 2;
    the report is that of :func:`check_exercise_5_1`.

    Parameters
    ----------
    answers : dict of point id -> (X, Y, Z)
        The ground coordinates, m, of as many of the points as done so far.
    tolerance : float
        A point within this distance of the reference (m) is correct; default 0.01 m.

    Returns
    -------
    ExerciseReport
    """
    return points_report(answers, "collinearity", tolerance=tolerance, title="exercise 5.2 (collinearity)")


#: Tolerance of :func:`check_dlt_vs_collinearity`, micrometres: the table's 2 decimals (its rounding is half of it).
DLT_VS_COLLINEARITY_TOLERANCE = 0.01

_52B_HINTS = {
    "sign": "DLT - collinearity, not collinearity - DLT",
    "mm": "the differences are asked in micrometres (um), not mm: multiply by 1000",
    "m": "the differences are asked in micrometres (um): the ground coordinates are in m, multiply by 1e6",
    "tables": "these are differences of the 3-decimal tables (whole mm): the two methods differ by micrometres, "
    "so subtract the full-precision results (answers_dlt, answers_col), not the printed ones",
    "parallax_sign": "the y-parallax is v_y'' - v_y' (photo 2 minus photo 1), not v_y' - v_y''",
    "parallax_unit": "the y-parallax is asked in micrometres: the residuals are in mm, multiply by 1000",
    "parallax_x": "that is the x-parallax of the residuals: the y-parallax is v_y'' - v_y' (residuals[..., 1])",
}


def _52b_hint(a: np.ndarray, ref: np.ndarray, col_res: np.ndarray, tol: float) -> str | None:
    """The hint for a wrong (dX, dY, dZ, py) of one point (µm), or None."""
    d, p = a[:3], a[3]
    right_d, right_p = np.linalg.norm(d - ref[:3]) <= tol, abs(p - ref[3]) <= tol
    if right_d and not right_p:
        for key, v in (("parallax_sign", -ref[3]), ("parallax_unit", ref[3] / 1000)):
            if abs(p - v) <= tol and abs(v - ref[3]) > tol:
                return _52B_HINTS[key]
        if abs(p - (col_res[1, 0] - col_res[0, 0]) * 1000) <= tol:
            return _52B_HINTS["parallax_x"]
        return None
    if np.allclose(d / 1000, np.round(d / 1000), atol=1e-6) and np.linalg.norm(d - ref[:3]) <= 1500:
        return _52B_HINTS["tables"]  # whole mm: the differences of the tables' 3 decimals (m)
    for key, scale in (("sign", -1.0), ("mm", 1e-3), ("m", 1e-6)):
        if np.linalg.norm(d - scale * ref[:3]) <= max(tol, 1e-3 * np.linalg.norm(ref[:3])):
            return _52B_HINTS[key]
    return None


@fixed_tolerance
def check_dlt_vs_collinearity(
    differences: dict | None, tolerance: float = DLT_VS_COLLINEARITY_TOLERANCE
) -> ExerciseReport:
    """Self-check of notebook 03's exercise 5.2b: DLT - collinearity and the y-parallax of points 2-8, micrometres.

    The two methods differ by micrometres (from some 0.07 um to 10 um on the lecture's data, tens to
    hundreds on a student's), so the differences are asked in µm, to 2 decimals: each of the four numbers
    within :data:`DLT_VS_COLLINEARITY_TOLERANCE` (0.01 µm), which is what the full-precision results give
    (the student's own programs of 5.1 and 5.2 agree with photolib's to 1e-5 µm). Hints: the sign
    (collinearity - DLT), mm or m in place of µm, the differences of the 3-decimal tables, the
    y-parallax's sign, unit or axis.

    Parameters
    ----------
    differences : dict of point id -> (dX, dY, dZ, py)
        DLT minus collinearity in X, Y, Z, and the y-parallax ``v_y'' - v_y'`` left by the collinearity
        adjustment, all in µm.
    tolerance : float
        Largest error of each number counted as correct, µm (self-study only; default 0.01 µm).

    Returns
    -------
    ExerciseReport

    Examples
    --------
    >>> check_dlt_vs_collinearity({}).attempted
    False
    """
    title = "exercise 5.2b (DLT - collinearity and the y-parallax, um)"
    answers = answer_dict(differences, str_keys=True)
    if answers is None:
        msg = "must be a dict {point id: (dX, dY, dZ, y-parallax)}"
        return ExerciseReport(title, same_status(EXERCISE_POINTS, "invalid", msg))
    project = lecture5_exercise()
    photos = [project.photos["1"], project.photos["2"]]
    xy = np.array([[project.points[p]["1"], project.points[p]["2"]] for p in EXERCISE_POINTS])
    col = collinearity_intersection(photos, xy, history=False)
    ref = np.column_stack(
        [(_dlt(photos, xy).ground - col.ground) * 1e6, (col.residuals[:, 1, 1] - col.residuals[:, 0, 1]) * 1000]
    )
    items = []
    for k, pid in enumerate(EXERCISE_POINTS):
        if answers.get(pid) is None:
            items.append(missing(pid))
            continue
        a = as_vector(answers[pid], 4)
        if a is None:
            msg = "the answer must be four finite numbers: dX, dY, dZ and the y-parallax, um"
            items.append(item_feedback(pid, "invalid", np.nan, msg))
            continue
        d = float(np.max(np.abs(a - ref[k])))
        if d <= tolerance:
            items.append(item_feedback(pid, "correct", d, f"correct (each within {tolerance:g} um)"))
            continue
        hint = _52b_hint(a, ref[k], col.residuals[k], tolerance)
        items.append(wrong_feedback(pid, d, "um", hint, "compare with your results of exercises 5.1 and 5.2"))
    return ExerciseReport(title, items, unknown=unknown_keys(answers, EXERCISE_POINTS))
