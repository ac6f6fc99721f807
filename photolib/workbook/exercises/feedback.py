"""The machinery every self-check shares: feedback entries, reports, answer parsing, typical mistakes.

A check compares each of a student's answers with photolib's own solution and makes one
:class:`PointFeedback` of it ("correct", "wrong", "invalid" or "missing", with a message that never
contains the correct answer); an :class:`ExerciseReport` collects them and prints one line per entry.
The typical mistakes themselves are in :mod:`~photolib.workbook.exercises.mistakes`.
"""

from __future__ import annotations

import contextlib
import functools
import inspect
import os
import re
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "FEEDBACK_MODES",
    "MODE_ALIASES",
    "RECORDED",
    "feedback_mode",
    "set_feedback_mode",
    "instructor_mode",
    "scoring",
    "scoring_now",
    "fixed_tolerance",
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
    "decimals_given",
    "coarse_decimals_hint",
]

#: The message of an entry without an answer.
NOT_ATTEMPTED = "not attempted"

#: The message of an answer in the exam mode (and of a guessable answer in the course mode).
RECORDED = "recorded"

#: "self-study" says how far off a wrong answer is; "course" only right / wrong / the hint (no oracle),
#: a count or choice only once the steps it follows from are right; "exam" only "recorded".
FEEDBACK_MODES = ("self-study", "course", "exam")

#: Other names of the modes: "graded" (the course mode's name before the exam mode came).
MODE_ALIASES = {"graded": "course"}

#: The environment variable that chooses the mode (the instructor's; the grade command scores in its own process).
MODE_VARIABLE = "PHOTOLIB_FEEDBACK"

_STRICTNESS = {m: k for k, m in enumerate(FEEDBACK_MODES)}

_mode: list[str] = []
_scoring: list[bool] = []


def _mode_name(value: str | None, *, default: str = "self-study") -> str:
    """A mode from a name or alias; an unknown name is the course mode (never looser than asked)."""
    if value is None or not value.strip():
        return default
    value = MODE_ALIASES.get(value.strip(), value.strip())
    return value if value in _STRICTNESS else "course"


def _stricter(a: str, b: str) -> str:
    return a if _STRICTNESS[a] >= _STRICTNESS[b] else b


#: The mode the environment gave when photolib was imported: a later change of ``os.environ`` in a
#: kernel cannot loosen it.
_MODE_AT_IMPORT = _mode_name(os.environ.get(MODE_VARIABLE))


def instructor_mode() -> str:
    """The mode of ``$PHOTOLIB_FEEDBACK`` (the stricter of its value at import and now; unset: "self-study")."""
    return _stricter(_MODE_AT_IMPORT, _mode_name(os.environ.get(MODE_VARIABLE)))


def set_feedback_mode(mode: str | None) -> None:
    """Choose the feedback of every check: "self-study", "course" (alias "graded"), "exam", or None (the instructor's).

    A mode looser than the instructor's (``$PHOTOLIB_FEEDBACK``) has no effect: a student in the course
    mode cannot switch back to self-study.
    """
    if mode is not None and mode not in FEEDBACK_MODES and mode not in MODE_ALIASES:
        raise ValueError(f"mode must be one of {FEEDBACK_MODES}, not {mode!r}")
    _mode[:] = [] if mode is None else [_mode_name(mode)]


def feedback_mode() -> str:
    """The feedback mode in force: the stricter of :func:`set_feedback_mode`'s and the instructor's.

    Examples
    --------
    >>> set_feedback_mode("graded"); feedback_mode()
    'course'
    >>> set_feedback_mode(None)
    """
    return _stricter(_mode[0], instructor_mode()) if _mode else instructor_mode()


def scoring_now() -> bool:
    """Whether a grader is scoring (:func:`scoring`): every verdict is given, never a distance."""
    return bool(_scoring)


@contextlib.contextmanager
def scoring() -> Iterator[None]:
    """The graders' mode, in their own process: each answer right or wrong, with the hint, never how far off."""
    _scoring.append(True)
    try:
        yield
    finally:
        _scoring.pop()


_OFF_BY = re.compile(r"^(wrong: )?off by (up to )?[-+0-9.e]+ ?[^\s,;:]*( \(relative\))?( \(most in [^)]*\))?( -- )?")


def without_distance(entry: PointFeedback) -> PointFeedback:
    """The entry as the course mode shows it: "wrong", the hint, no distance.

    Only the leading "off by ..." of a message is a distance; a hint that says "off by a factor of 1000"
    or "a unit is off by 1000: ..." is kept whole.

    >>> without_distance(PointFeedback("x", "wrong", 0.5, "off by 0.5 mm -- hint: a unit is off by 1000: mm")).message
    'wrong -- hint: a unit is off by 1000: mm'
    """
    if entry.status != "wrong":
        return PointFeedback(entry.point, entry.status, np.nan, entry.message, entry.guessable)
    msg = _OFF_BY.sub("wrong -- ", entry.message).rstrip(" -")
    msg = msg if msg.startswith("wrong") else "wrong -- " + msg
    return PointFeedback(entry.point, entry.status, np.nan, msg, entry.guessable)


def fixed_tolerance(check: Callable) -> Callable:
    """A check whose ``tolerance...`` arguments count only in the self-study mode.

    In the course and exam modes (and when a grader scores) the task's tolerances hold: an argument
    ``tolerance=`` is left out, and the report says so. (A tolerance that could be chosen would make
    the check an oracle: bisection on it finds the answer.)
    """
    signature = inspect.signature(check)
    names = [n for n in signature.parameters if n.startswith("tolerance")]

    @functools.wraps(check)
    def checked(*args: object, **kwargs: object) -> ExerciseReport:
        if feedback_mode() == "self-study" and not scoring_now():
            return check(*args, **kwargs)
        bound = signature.bind(*args, **kwargs)
        given = [n for n in names if n in bound.arguments]
        for n in given:
            del bound.arguments[n]
        report = check(*bound.args, **bound.kwargs)
        if given:
            report.notes.append(f"{', '.join(given)} ignored: the task's tolerances hold in the {feedback_mode()} mode")
        return report

    return checked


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
    """Feedback on one point: ``status`` is "correct", "wrong", "invalid", "missing" or "recorded".

    ``guessable`` marks a count or a choice (the number of iterations, which observation is the
    blunder): the course mode tells it right or wrong only once the other answers of the exercise,
    the steps it follows from, are right.
    """

    point: str
    status: str
    distance: float
    message: str
    guessable: bool = False


def recorded(entry: PointFeedback, why: str = "") -> PointFeedback:
    """The entry with its verdict withheld ("recorded"; missing and invalid answers stay as they are)."""
    if entry.status in ("missing", "invalid"):
        return entry
    return PointFeedback(entry.point, "recorded", np.nan, RECORDED + why, entry.guessable)


def _unsupported(points: Sequence[PointFeedback], depends: Mapping[str, Sequence[str]]) -> set[str]:
    """The guessable entries whose steps are not all right (``depends``: key -> the keys it follows from;
    a guessable key not in it follows from every entry that is not guessable)."""
    status = {p.point: p.status for p in points}
    others = [p.point for p in points if not p.guessable]
    out = set()
    for p in points:
        if p.guessable and not all(status.get(k) == "correct" for k in depends.get(p.point, others)):
            out.add(p.point)
    return out


def shown(
    points: Sequence[PointFeedback], mode: str, depends: Mapping[str, Sequence[str]] | None = None
) -> list[PointFeedback]:
    """The entries as the ``mode`` shows them (see :data:`FEEDBACK_MODES`).

    A count or a choice (a guessable entry) is evidence only with the steps it follows from
    (``depends``): until those are right the course mode shows it as recorded, and a grader's scoring
    counts it wrong (a copied or guessed "4 iterations" is no step done); otherwise a grader's scoring
    shows every verdict, never a distance.
    """
    depends = depends or {}
    if mode == "self-study" and not scoring_now():
        return list(points)
    if mode == "exam" and not scoring_now():
        return [recorded(p, " (scored when graded)") for p in points]
    unsupported = _unsupported(points, depends)
    if scoring_now():
        why = "; it counts once the steps it follows from are right"
        return [
            PointFeedback(p.point, "wrong", np.nan, without_distance(p).message + why, True)
            if p.point in unsupported and p.status == "correct"
            else without_distance(p)
            for p in points
        ]
    why = " (right or wrong is shown once the steps it follows from are right)"
    return [recorded(p, why) if p.point in unsupported else without_distance(p) for p in points]


class ExerciseReport:
    """Feedback on an exercise; its text form lists every point.

    Attributes
    ----------
    title : str
    points : list of PointFeedback
    """

    #: What the heading counts ("3 of 7 points correct").
    noun = "points"

    def __init__(
        self,
        title: str,
        points: list[PointFeedback],
        *,
        unknown: Sequence[str] = (),
        guessable: Sequence[str] | Mapping[str, Sequence[str]] = (),
    ) -> None:
        self.title = title
        self.mode = "scoring" if scoring_now() else feedback_mode()
        for p in points:
            p.guessable = p.guessable or p.point in guessable
        depends = dict(guessable) if isinstance(guessable, Mapping) else {}
        self.points = shown(points, self.mode, depends)
        self.unknown = list(unknown)
        self.notes: list[str] = []

    def score(self, points: float = 1.0) -> float:
        """The share of correct entries times ``points`` (0 for what is only recorded: the grader scores it)."""
        n_ok = sum(p.status == "correct" for p in self.points)
        return round(points * n_ok / max(len(self.points), 1), 4)

    def warnings(self) -> list[str]:
        """The report's warnings: the unknown keys (a misspelt key is not an answer), and its notes."""
        return [
            f"warning: {k!r} is not an answer this exercise asks for (misspelt? keys are case-sensitive)"
            for k in self.unknown
        ] + [f"note: {n}" for n in self.notes]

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
        if self.mode == "exam":
            n = sum(p.status == "recorded" for p in self.points)
            return f"{self.title}: {n} of {len(self.points)} {self.noun} recorded (exam: scored when graded)"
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
        guessable: Sequence[str] | Mapping[str, Sequence[str]] = (),
    ) -> None:
        super().__init__(title, points, unknown=unknown, guessable=guessable)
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
    entry = item_feedback(key, "wrong", np.nan, f"wrong -- hint: {hint}" if hint else f"wrong -- {fallback}")
    entry.guessable = True
    return entry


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


def decimals_given(values: object) -> int:
    """The most decimals any of ``values`` was given with (0..7; 7 when more).

    >>> decimals_given([1.25, 3.0]), decimals_given(1 / 3)
    (2, 7)
    """
    a = np.ravel(np.asarray(values, dtype=float))
    return max(
        (next((d for d in range(7) if abs(v - round(v, d)) <= 1e-9 * max(1.0, abs(v))), 7) for v in a), default=0
    )


def coarse_decimals_hint(answer: object, asked: int) -> str | None:
    """The hint for a wrong answer given with fewer decimals than the task asks (``asked``), else None.

    It looks at the answer alone, never at the reference, so it tells nothing of how close the answer is
    (it is given in every mode).

    >>> coarse_decimals_hint([12.5, 3.25], 4)
    'your numbers have at most 2 decimals: the task asks for 4 (keep full precision, round only to print)'
    """
    d = decimals_given(answer)
    if d >= asked:
        return None
    return (
        f"your numbers have at most {d} decimals: the task asks for {asked} (keep full precision, round only to print)"
    )
