"""Exercise 5 of the lecture, parts 1 and 2 (notebooks 02 and 03): points 2-8 by DLT and by collinearity.

The student intersects the lecture's points 2-8 from photos 1 and 2 of ``data/lecture5.json``;
the check recomputes them with photolib (:func:`~photolib.dlt.dlt_intersection`,
:func:`~photolib.intersection.collinearity_intersection`) and with the typical mistakes made on
purpose (degrees as radians, the photos swapped, M^T for M, by both methods), and names the
mistake an answer matches.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from photolib import Photo, PhotolibError, collinearity_intersection, dlt_intersection

from ..datasets import load_lecture5
from .feedback import ExerciseReport, answer_dict, closest_hint, grade_points, same_status
from .mistakes import RADIANS_HINT, as_radians_mistake, transposed_mistake, units_hint

__all__ = ["EXERCISE_POINTS", "check_points", "check_exercise_5_1", "check_exercise_5_2"]

#: Points of lecture exercise 5 (part 1 by DLT, part 2 by collinearity).
EXERCISE_POINTS = ("2", "3", "4", "5", "6", "7", "8")

Mistake = Callable[[list, np.ndarray], tuple[list, np.ndarray]]

#: The typical mistakes: (hint, what they do to the photos and the image coordinates (N, 2 photos, 2)).
_MISTAKES: tuple[tuple[str, Mistake], ...] = (
    (RADIANS_HINT, lambda photos, xy: ([as_radians_mistake(p) for p in photos], xy)),
    (
        "the photos are swapped: x', y' belong to photo 1 and x'', y'' to photo 2",
        lambda photos, xy: (photos, xy[:, ::-1]),
    ),
    (
        "M and R = M^T are mixed up: collinearity uses M (ground -> image), inverse collinearity uses M^T",
        lambda photos, xy: ([transposed_mistake(p) for p in photos], xy),
    ),
)


def _solve(method: str, photos: list[Photo], xy: np.ndarray, strict: bool = True) -> np.ndarray:
    if method == "dlt":
        return dlt_intersection(photos, xy).ground
    return collinearity_intersection(photos, xy, errors="flag", history=False, check_behind=strict).ground


def _mistake_solutions(photos: list[Photo], xy: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """What the typical mistakes produce, by both methods: list of (hint, ground points (N, 3)).

    A wrong input gives rays that do not meet, and then the two methods disagree. A student's own
    program does not refuse a point behind the cameras as photolib does, so neither do these solutions.
    """
    variants = []
    for hint, make in _MISTAKES:
        for how in ("collinearity", "dlt"):
            try:
                with np.errstate(all="ignore"):
                    variants.append((hint, _solve(how, *make(photos, xy), strict=False)))
            except PhotolibError:
                continue
    return variants


def _intersection_hint(
    a: np.ndarray, d: float, k: int, reference: np.ndarray, variants: list, tolerance: float
) -> str | None:
    """The hint for the wrong answer ``a`` (at distance d) of point k, or None."""
    hint = closest_hint(a, variants, k, max(tolerance, 1e-3 * d))
    if hint is None:
        hint = units_hint(a, reference[k], tolerance)
    if hint is None and np.linalg.norm(a[:2] - reference[k, :2]) <= tolerance:
        hint = "X and Y are right but Z is not: check the height formula and the sign of f"
    return hint


def check_points(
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
    answers = answer_dict(answers, str_keys=True)
    if answers is None:
        return ExerciseReport(title, same_status(points, "invalid", "answers must be a dict {point id: (X, Y, Z)}"))
    project = load_lecture5()
    photos = [project.photos["1"], project.photos["2"]]
    xy = np.array([[project.points[p]["1"], project.points[p]["2"]] for p in points])
    reference = _solve(method, photos, xy)
    variants = _mistake_solutions(photos, xy)

    def hint_for(k: int, a: np.ndarray, d: float) -> str | None:
        return _intersection_hint(a, d, k, reference, variants, tolerance)

    fallback = "check each step against the lecture's worked example"
    return ExerciseReport(title, grade_points(points, answers, reference, tolerance, hint_for, fallback))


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
    return check_points(answers, "dlt", tolerance=tolerance, title="exercise 5.1 (DLT)")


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
    return check_points(answers, "collinearity", tolerance=tolerance, title="exercise 5.2 (collinearity)")
