"""The machinery every self-check shares: feedback entries, reports, answer parsing, typical mistakes.

A check compares each of a student's answers with photolib's own solution and makes one
:class:`PointFeedback` of it ("correct", "wrong", "invalid" or "missing", with a message that never
contains the correct answer); an :class:`ExerciseReport` collects them and prints one line per entry.
The typical mistakes themselves are in :mod:`~photolib.workbook.exercises.mistakes`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "FEEDBACK_MODES",
    "feedback_mode",
    "set_feedback_mode",
    "unknown_keys",
    "without_distance",
    "MODE_VARIABLE",
    "PointFeedback",
    "ExerciseReport",
    "ItemizedReport",
    "NOT_ATTEMPTED",
    "answer_dict",
    "same_status",
    "missing",
    "item_feedback",
    "wrong_feedback",
    "count_feedback",
    "as_vector",
    "as_number",
    "grade_number",
    "grade_ground_point",
    "grade_points",
    "closest_hint",
]

#: The message of an entry without an answer.
NOT_ATTEMPTED = "not attempted"

#: "self-study" says how far off a wrong answer is; "graded" says only right / wrong / which step (no oracle).
FEEDBACK_MODES = ("self-study", "graded")

#: The environment variable that chooses the mode (the grading command sets it to "graded").
MODE_VARIABLE = "PHOTOLIB_FEEDBACK"

_mode: list[str] = []


def set_feedback_mode(mode: str | None) -> None:
    """Choose the feedback of every check: "self-study", "graded", or None (from ``$PHOTOLIB_FEEDBACK``)."""
    if mode is not None and mode not in FEEDBACK_MODES:
        raise ValueError(f"mode must be one of {FEEDBACK_MODES}, not {mode!r}")
    _mode[:] = [] if mode is None else [mode]


def feedback_mode() -> str:
    """The feedback mode in force: set by :func:`set_feedback_mode`, else ``$PHOTOLIB_FEEDBACK``, else "self-study".

    Examples
    --------
    >>> set_feedback_mode("graded"); feedback_mode()
    'graded'
    >>> set_feedback_mode(None)
    """
    if _mode:
        return _mode[0]
    env = os.environ.get(MODE_VARIABLE, "self-study")
    return env if env in FEEDBACK_MODES else "graded"


_OFF_BY = re.compile(r"off by (up to )?[-+0-9.e]+ ?\S*( \(most in [^)]*\))?( -- )?")


def without_distance(entry: PointFeedback) -> PointFeedback:
    """The entry as the graded mode shows it: "wrong", the hint, no distance."""
    if entry.status != "wrong":
        return PointFeedback(entry.point, entry.status, np.nan, entry.message)
    msg = _OFF_BY.sub("wrong -- ", entry.message).rstrip(" -")
    return PointFeedback(entry.point, entry.status, np.nan, msg if msg.startswith("wrong") else "wrong -- " + msg)


def unknown_keys(answers: Mapping, known: Iterable[str]) -> list[str]:
    """The keys of ``answers`` that the exercise does not ask for (as str, in their order).

    Examples
    --------
    >>> unknown_keys({"gsd": 1, "GSD": 2, "corners": 3}, ("corners", "gsd"))
    ['GSD']
    """
    known = {str(k) for k in known}
    return [str(k) for k in answers if str(k) not in known]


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

    #: What the heading counts ("3 of 7 points correct").
    noun = "points"

    def __init__(self, title: str, points: list[PointFeedback], *, unknown: Sequence[str] = ()) -> None:
        self.title = title
        self.mode = feedback_mode()
        self.points = points if self.mode == "self-study" else [without_distance(p) for p in points]
        self.unknown = list(unknown)

    def score(self, points: float = 1.0) -> float:
        """The share of correct entries times ``points`` (what an nbgrader test cell returns for partial credit)."""
        n_ok = sum(p.status == "correct" for p in self.points)
        return round(points * n_ok / max(len(self.points), 1), 4)

    def warnings(self) -> list[str]:
        """The report's warnings: the unknown keys (a misspelt key is not an answer)."""
        return [
            f"warning: {k!r} is not an answer this exercise asks for (misspelt? keys are case-sensitive)"
            for k in self.unknown
        ]

    @property
    def all_correct(self) -> bool:
        """True when every point is correct."""
        return all(p.status == "correct" for p in self.points)

    @property
    def attempted(self) -> bool:
        """True when at least one point has an answer."""
        return any(p.status != "missing" for p in self.points)

    def __getitem__(self, point: object) -> PointFeedback:
        for p in self.points:
            if p.point == str(point):
                return p
        raise KeyError(point)

    def label(self, entry: PointFeedback) -> str:
        """How an entry is named in the text form."""
        return f"point {entry.point}"

    def headline(self) -> str:
        """The first line of the text form: the title and how many entries are correct."""
        if not self.attempted:
            return f"{self.title}: not attempted yet"
        n_ok = sum(p.status == "correct" for p in self.points)
        return f"{self.title}: {n_ok} of {len(self.points)} {self.noun} correct"

    def __repr__(self) -> str:
        lines = [self.headline()] + [f"  {self.label(p)}: {p.message}" for p in self.points]
        return "\n".join(lines + [f"  {w}" for w in self.warnings()])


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

    noun = "answers"

    def __init__(
        self,
        title: str,
        points: list[PointFeedback],
        labels: Mapping[str, str] | None = None,
        *,
        unknown: Sequence[str] = (),
    ) -> None:
        super().__init__(title, points, unknown=unknown)
        self.labels = dict(labels or {})

    def label(self, entry: PointFeedback) -> str:
        return self.labels.get(entry.point, entry.point)


# --------------------------------------------------------------------------- reading answers


def answer_dict(answers: object, *, str_keys: bool = False) -> dict | None:
    """The answers as a dict (``None`` gives an empty one), or None when they are not a dict.

    Examples
    --------
    >>> answer_dict(None), answer_dict({2: (1, 2, 3)}, str_keys=True), answer_dict([1, 2, 3])
    ({}, {'2': (1, 2, 3)}, None)
    """
    if answers is None:
        return {}
    if not isinstance(answers, dict):
        return None
    return {str(k): v for k, v in answers.items()} if str_keys else answers


def same_status(keys: Iterable[str], status: str, message: str) -> list[PointFeedback]:
    """One entry per key, all with the same status and message (no distance)."""
    return [PointFeedback(str(k), status, np.nan, message) for k in keys]


def missing(key: str) -> PointFeedback:
    """The entry of an answer not given."""
    return PointFeedback(str(key), "missing", np.nan, NOT_ATTEMPTED)


def item_feedback(key: str, status: str, distance: float, message: str) -> PointFeedback:
    """A :class:`PointFeedback` with the distance as a plain float."""
    return PointFeedback(key, status, float(distance), message)


def wrong_feedback(key: str, distance: float, unit: str, hint: str | None, fallback: str) -> PointFeedback:
    """The entry of a wrong answer: how far off it is (in ``unit``), and the hint or else the ``fallback`` advice."""
    msg = f"off by {distance:.4g} {unit}"
    msg += f" -- hint: {hint}" if hint else f" -- {fallback}"
    return item_feedback(key, "wrong", distance, msg)


def count_feedback(key: str, hint: str | None, fallback: str) -> PointFeedback:
    """The entry of a wrong whole-number answer (iterations, passes, a redundancy): "wrong" and the hint.

    Unlike :func:`wrong_feedback` it never says by how much (nor in which direction) the count is off,
    in either mode: with a whole number, "off by 3" would be the answer itself.

    Examples
    --------
    >>> count_feedback("passes", None, "count the passes of your loop").message
    'wrong -- count the passes of your loop'
    """
    return item_feedback(key, "wrong", np.nan, f"wrong -- hint: {hint}" if hint else f"wrong -- {fallback}")


def as_vector(value: object, n: int) -> np.ndarray | None:
    """``value`` as a finite float array of n numbers, or None."""
    try:
        a = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        return None
    if a.size != n or not np.all(np.isfinite(a)):
        return None
    return a


def as_number(value: object) -> float | None:
    """``value`` as one finite float, or None."""
    a = as_vector(value, 1)
    return None if a is None else float(a[0])


def grade_number(
    key: str, value: object, reference: float, tolerance: float, *, invalid: str, correct: str
) -> tuple[float | None, PointFeedback | None]:
    """Parse one numeric answer and compare it with the reference.

    Returns
    -------
    value : float or None
        The parsed answer (None when missing or invalid).
    feedback : PointFeedback or None
        "missing", "invalid" (message ``invalid``) or "correct" (message ``correct``); None when
        the answer is a wrong number, so that the caller can look for a hint.
    """
    if value is None:
        return None, missing(key)
    v = as_number(value)
    if v is None:
        return None, item_feedback(key, "invalid", np.nan, invalid)
    if abs(v - reference) <= tolerance:
        return v, item_feedback(key, "correct", abs(v - reference), correct)
    return v, None


def grade_ground_point(
    pid: str, answer: object, reference: np.ndarray, tolerance: float
) -> tuple[np.ndarray | None, float, PointFeedback | None]:
    """Parse one (X, Y, Z) answer and compare it with the reference.

    Returns
    -------
    answer : ndarray, shape (3,), or None
        The parsed answer (None when missing or invalid).
    distance : float
        From the reference, m (NaN when missing or invalid).
    feedback : PointFeedback or None
        None when the answer is a wrong but valid point, so that the caller can look for a hint.
    """
    if answer is None:
        return None, np.nan, missing(pid)
    a = as_vector(answer, 3)
    if a is None:
        return (
            None,
            np.nan,
            PointFeedback(pid, "invalid", np.nan, "the answer must be three finite numbers (X, Y, Z) in metres"),
        )
    d = float(np.linalg.norm(a - reference))
    if d <= tolerance:
        return a, d, PointFeedback(pid, "correct", d, f"correct (within {tolerance * 100:g} cm)")
    return a, d, None


def grade_points(
    points: Sequence[str],
    answers: Mapping,
    reference: np.ndarray,
    tolerance: float,
    hint_for: Callable[[int, np.ndarray, float], str | None],
    fallback: str,
) -> list[PointFeedback]:
    """Grade the (X, Y, Z) answers of ``points`` against ``reference`` (N, 3), m.

    ``hint_for(k, answer, distance)`` gives the hint for a wrong but valid answer of point k (or
    None: then the message gives the ``fallback`` advice).
    """
    out = []
    for k, pid in enumerate(points):
        a, d, done = grade_ground_point(pid, answers.get(pid), reference[k], tolerance)
        if done is None:
            hint = hint_for(k, a, d)
            done = PointFeedback(pid, "wrong", d, f"off by {d:.3f} m -- " + (f"hint: {hint}" if hint else fallback))
        out.append(done)
    return out


def closest_hint(
    answer: np.ndarray, variants: Sequence[tuple[str, np.ndarray]], k: int, tolerance: float
) -> str | None:
    """The key of the first variant whose point k lies within ``tolerance`` of ``answer`` (finite variants only)."""
    for key, sol in variants:
        if np.all(np.isfinite(sol[k])) and np.linalg.norm(answer - sol[k]) <= tolerance:
            return key
    return None
