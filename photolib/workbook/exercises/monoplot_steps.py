"""The steps exercise of notebook 05: the lecture's DEM loop written by hand for one point, pass by pass.

The student monoplots exercise point :data:`MONOPLOT_STEPS_POINT` on photo 2 with a loop of their
own: the start height (the DEM's mean height), then in every pass the ray's point (X, Y) on the
plane at the current Z (inverse collinearity) and the new Z = the DEM's bilinear height there,
until the planimetric and the height change are both below 0.001 m (:func:`check_monoplot_steps`).

The reference is photolib's lecture loop (:func:`~photolib.monoplot.monoplot_lecture`, its
``history``) on the workbook's DEM. The typical mistakes are recomputed with a student's loop
written here (the lecture's formula X = X0 + (Z - Z0) dX/dZ, no visibility check): the start at
Z = 0, at the camera's Z0 or at (lowest + highest) / 2, nearest-cell heights, X and Y swapped in
the DEM lookup, degrees as radians, M in place of M^T, the principal point left out, f with the
wrong sign (:data:`~photolib.workbook.exercises.dlt_collinearity.INTERSECTION_MISTAKES`). An answer
that follows correctly from the student's own wrong start height (or wrong history) says so.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from photolib import DEM, Photo, image_ray, monoplot_lecture, read_dem

from ..datasets import data_path
from .dlt_collinearity import INTERSECTION_HINTS, INTERSECTION_MISTAKES
from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
    as_vector,
    count_feedback,
    fixed_tolerance,
    grade_number,
    item_feedback,
    missing,
    same_status,
    unknown_keys,
    wrong_feedback,
)
from .mistakes import RADIANS_HINT
from .monoplot import MONOPLOT_DEM, MONOPLOT_HINTS, ray_or_terrain_hint
from .variants import lecture5_exercise

__all__ = ["MONOPLOT_STEPS_PHOTO", "MONOPLOT_STEPS_POINT", "MONOPLOT_STEPS_TOLERANCE", "check_monoplot_steps"]

#: The photo and the exercise point of the steps exercise (its image coordinates: ``project.points["5"]["2"]``).
MONOPLOT_STEPS_PHOTO, MONOPLOT_STEPS_POINT = "2", "5"

#: Tolerances of :func:`check_monoplot_steps`: m (each coordinate, each row of the history); passes exactly.
MONOPLOT_STEPS_TOLERANCE = {"Z_start": 1e-3, "first": 1e-3, "history": 1e-3, "passes": 0, "final": 1e-3}

_KEYS = tuple(MONOPLOT_STEPS_TOLERANCE)
_LABELS = {
    "Z_start": "Z_start (start height)",
    "first": "first (pass 1)",
    "history": "history (every pass)",
    "passes": "passes",
    "final": "final",
}
_RULE = "the planimetric change (from the previous pass's X, Y) and the height change |new Z - Z used|"
_HINTS = {
    "start": "the lecture's loop starts on the plane at the DEM's mean height (dem.mean_height), not at "
    "Z = 0 or at the camera's height Z0",
    "midrange": "(lowest + highest) / 2 is not the mean height: the loop starts at the mean of all the DEM's "
    "heights (dem.mean_height)",
    "plane Z": "pass 1's Z is the new height read from the DEM at its X, Y (the lecture's point 2), not the "
    "height of the plane the ray was intersected with (point 1)",
    "Z used": "each row's Z is the new height read from the DEM at that pass's X, Y (the lecture's points 2, "
    "4, 6, ...), not the height of the plane the pass started on",
    "converged": "that is the converged point: 'first' is pass 1, the ray on the mean-height plane and the "
    "DEM height there",
    "one pass": "the loop stopped after one pass: pass 1 cannot meet the stopping rule (there is no earlier "
    f"X, Y to compare with); go on until {_RULE} are both below 0.001 m",
    "too few": f"one pass too few: the loop stops at the first pass where {_RULE} are BOTH below 0.001 m "
    "(1 mm, not 1 cm), and that pass counts",
    "too many": "one pass too many: the pass where both changes first fall below 0.001 m is the last one "
    "(the threshold is 0.001 m, not 0.0001 m; do not count another pass)",
    "early": f"your rows are the loop's first passes, but it stopped too early: go on until {_RULE} are both "
    "below 0.001 m",
    "late": "your rows go on after the loop has stopped: stop at the first pass where both changes are below 0.001 m",
    "swapped read": "X and Y are swapped when reading the DEM: dem.height(X, Y) takes the easting X first",
    "nearest": MONOPLOT_HINTS["nearest"],
    "radians": RADIANS_HINT,
    "transposed": MONOPLOT_HINTS["transpose"],
    "pp_missing": INTERSECTION_HINTS["pp_missing"],
    "f_sign": "the sign of f: the image vector is (x - x0, y - y0, -f) with f = +152.14 mm (the lecture's "
    "formula has - r13 f above and - r33 f below the fraction)",
    "swapped": MONOPLOT_HINTS["swapped"],
    "first pass": MONOPLOT_HINTS["first pass"],
    "follows": "it follows from your {what}: fix that first",
}
_RAY_MISTAKES = ("radians", "transposed", "pp_missing", "f_sign")

Lookup = Callable[[float, float], float]
Run = tuple[str, np.ndarray]  # (hint key, the passes (k, 3) of a mistaken loop)


# --------------------------------------------------------------------------- a student's loop, made wrong on purpose


def _lookup(dem: DEM, method: str = "bilinear", swapped: bool = False) -> Lookup:
    """The DEM height at (X, Y) as a student's loop reads it (NaN outside the DEM)."""

    def height(X: float, Y: float) -> float:
        h = dem.height(*((Y, X) if swapped else (X, Y)), method=method, outside="mask")
        return np.nan if np.ma.is_masked(h) else float(h)

    return height


def _passes(C: np.ndarray, d: np.ndarray, z: float, height: Lookup, max_passes: int = 50) -> np.ndarray | None:
    """The passes (k, 3) of a student's loop from the plane at height z: each pass's X, Y and the DEM height there.

    The lecture's formula X = X0 + (Z - Z0) dX/dZ (no check that the plane lies below the camera);
    None when the loop leaves the DEM or does not stop within ``max_passes``.
    """
    rows: list[tuple[float, float, float]] = []
    with np.errstate(all="ignore"):
        while len(rows) < max_passes:
            X, Y = C[:2] + (z - C[2]) * d[:2] / d[2]
            h = height(float(X), float(Y))
            if not np.isfinite(h):
                return None
            dxy = np.hypot(X - rows[-1][0], Y - rows[-1][1]) if rows else np.inf
            rows.append((float(X), float(Y), h))
            if dxy < 1e-3 and abs(h - z) < 1e-3:
                return np.array(rows)
            z = h
    return None


def _mistaken_runs(photo: Photo, dem: DEM, xy: np.ndarray) -> list[Run]:
    """What the typical mistakes give: (hint key, passes) for each mistaken loop that stops."""
    C, d, mean = photo.centre, image_ray(photo, xy), dem.mean_height
    bilinear = _lookup(dem)
    made = [("start", d, 0.0, bilinear), ("start", d, photo.Z0, bilinear)]
    made += [("midrange", d, 0.5 * (dem.min_height + dem.max_height), bilinear)]
    made += [("nearest", d, mean, _lookup(dem, "nearest")), ("swapped read", d, mean, _lookup(dem, swapped=True))]
    for key, make in INTERSECTION_MISTAKES:
        if key in _RAY_MISTAKES:
            photos, pts = make([photo], xy[None, None, :])
            made.append((key, image_ray(photos[0], pts[0, 0]), mean, bilinear))
    runs = [(key, _passes(C, dd, z, h)) for key, dd, z, h in made]
    return [(key, rows) for key, rows in runs if rows is not None]


# --------------------------------------------------------------------------- reading and comparing answers


def _rows(value: object) -> np.ndarray | None:
    """A history answer as a (k, 3) array of finite numbers (a 3 x k array is read as its transpose), or None."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if a.ndim == 2 and a.shape[0] == 3 and a.shape[1] != 3:
        a = a.T
    if a.size == 0 or a.size % 3 or not np.all(np.isfinite(a)):
        return None
    return a.reshape(-1, 3)


def _near(a: np.ndarray | None, b: np.ndarray | None, tol: float) -> bool:
    """Whether a and b have the same shape and agree elementwise within tol."""
    return a is not None and b is not None and a.shape == b.shape and bool(np.all(np.abs(a - b) <= tol))


def _first_match(answer: np.ndarray, candidates: Sequence[tuple[str, np.ndarray | None]], tol: float) -> str | None:
    """The hint of the first candidate (hint, value) that the answer equals within tol (the variants' 2 x tol)."""
    return next((hint for hint, value in candidates if _near(answer, value, 2 * tol)), None)


def _follows(what: str) -> str:
    return _HINTS["follows"].format(what=what)


class _Steps:
    """The reference, the mistaken loops and the student's own upstream answers of one check."""

    def __init__(self, answers: Mapping, photo: Photo, dem: DEM, xy: np.ndarray, tol: Mapping[str, float]) -> None:
        self.answers, self.photo, self.dem, self.xy, self.tol = answers, photo, dem, xy, tol
        done = monoplot_lecture(photo, dem, xy, history=True)
        self.rows = np.array([step.on_dem[0] for step in done.history])
        self.on_plane = np.array([step.on_ray[0] for step in done.history])
        self.n, self.final, self.z_start = int(done.iterations[0]), done.ground[0], dem.mean_height
        self.runs = _mistaken_runs(photo, dem, xy)
        self.own_start = None  # the student's loop from their own wrong start height
        z = as_vector(answers.get("Z_start"), 1)
        if z is not None and abs(z[0] - self.z_start) > tol["Z_start"]:
            self.own_start = _passes(photo.centre, image_ray(photo, xy), float(z[0]), _lookup(dem))
        self.own_rows = _rows(answers.get("history"))
        self.history_wrong = self.own_rows is not None and not _near(self.own_rows, self.rows, tol["history"])
        self.history_hint: str | None = None  # the mistake the student's history was recognised as

    def candidates(self, pick: Callable[[np.ndarray], np.ndarray]) -> list[tuple[str, np.ndarray | None]]:
        """(hint, value) of "follows from your Z_start" and of each mistaken loop, for one answer (``pick``)."""
        own = [] if self.own_start is None else [(_follows("Z_start"), pick(self.own_start))]
        return own + [(_HINTS[key], pick(rows)) for key, rows in self.runs]


# --------------------------------------------------------------------------- the answers, one by one


def _grade_start(s: _Steps) -> PointFeedback:
    tol = s.tol["Z_start"]
    v, done = grade_number(
        "Z_start",
        s.answers.get("Z_start"),
        s.z_start,
        tol,
        invalid="Z_start must be one finite number, m",
        correct=f"correct (within {tol:g} m)",
    )
    if done is not None:
        return done
    hint = None
    if min(abs(v), abs(v - s.photo.Z0)) <= tol:
        hint = _HINTS["start"]
    elif abs(v - 0.5 * (s.dem.min_height + s.dem.max_height)) <= tol:
        hint = _HINTS["midrange"]
    return wrong_feedback("Z_start", abs(v - s.z_start), "m", hint, "the loop starts at the DEM's mean height")


def _point(key: str, value: object) -> np.ndarray | PointFeedback:
    """An (X, Y, Z) answer as 3 numbers, or its "missing" / "invalid" entry."""
    if value is None:
        return missing(key)
    a = as_vector(value, 3)
    if a is None:
        return item_feedback(key, "invalid", np.nan, f"{key} must be three finite numbers (X, Y, Z) in metres")
    return a


def _grade_point(
    key: str, a: np.ndarray, ref: np.ndarray, tol: float, candidates: list, fallback: str, extra: str | None = None
) -> PointFeedback:
    """One (X, Y, Z) answer: correct within tol (each coordinate), else the first matching candidate's hint."""
    d = float(np.max(np.abs(a - ref)))
    if d <= tol:
        return item_feedback(key, "correct", d, f"correct (within {tol:g} m)")
    hint = _first_match(a, candidates, tol)
    if hint is None and _near(a[[1, 0, 2]], ref, tol):
        hint = _HINTS["swapped"]
    return wrong_feedback(key, d, "m", hint or extra, fallback)


def _grade_first(s: _Steps) -> PointFeedback:
    a = _point("first", s.answers.get("first"))
    if isinstance(a, PointFeedback):
        return a
    plane = np.array([*s.rows[0, :2], s.z_start])
    candidates = s.candidates(lambda rows: rows[0]) + [(_HINTS["plane Z"], plane), (_HINTS["converged"], s.final)]
    fallback = "pass 1: X, Y on the plane at the start height (inverse collinearity), Z = dem.height(X, Y)"
    return _grade_point("first", a, s.rows[0], s.tol["first"], candidates, fallback)


def _length_message(s: _Steps, rows: np.ndarray, hint: str | None) -> PointFeedback:
    """A history with another number of rows than the loop has passes (``hint``: the mistake it was recognised as)."""
    k, n, tol = len(rows), s.n, s.tol["history"]
    if hint is None and k == 1:
        hint = _HINTS["one pass"]
    elif hint is None and k < n and _near(rows, s.rows[:k], tol):
        hint = _HINTS["too few" if k == n - 1 else "early"]
    elif hint is None and k > n and _near(rows[:n], s.rows, tol):
        hint = _HINTS["too many" if k == n + 1 else "late"]
    elif hint is None:
        hint = "one row per pass, from pass 1 to the first pass where both changes are below 0.001 m"
    return item_feedback("history", "wrong", abs(k - n), f"wrong number of rows ({k}) -- hint: {hint}")


def _grade_history(s: _Steps) -> PointFeedback:
    value = s.answers.get("history")
    if value is None:
        return missing("history")
    rows, tol = s.own_rows, s.tol["history"]
    if rows is None:
        return item_feedback("history", "invalid", np.nan, "history must be k rows of three finite numbers (X, Y, Z)")
    if not s.history_wrong:
        return item_feedback("history", "correct", float(np.max(np.abs(rows - s.rows))), f"correct (within {tol:g} m)")
    z_used = [(_HINTS["Z used"], s.on_plane)]
    s.history_hint = _first_match(rows, s.candidates(lambda r: r) + z_used, tol)
    if len(rows) != s.n:
        return _length_message(s, rows, s.history_hint)
    off = np.max(np.abs(rows - s.rows), axis=1) > tol
    fallback = (
        f"pass {int(np.argmax(off)) + 1} is the first that differs: X, Y on the plane at the Z of the "
        "pass before (inverse collinearity), then Z = dem.height(X, Y)"
    )
    return wrong_feedback("history", float(np.max(np.abs(rows - s.rows))), "m", s.history_hint, fallback)


def _grade_passes(s: _Steps) -> PointFeedback:
    value = s.answers.get("passes")
    if value is None:
        return missing("passes")
    v = as_vector(value, 1)
    if v is None or v[0] != round(v[0]) or v[0] < 1:
        return item_feedback("passes", "invalid", np.nan, "passes must be a whole number >= 1")
    k, n = int(v[0]), s.n
    if k == n:
        return item_feedback("passes", "correct", 0.0, "correct")
    hint = None
    if s.own_start is not None and k == len(s.own_start):
        hint = _follows("Z_start")
    elif s.history_hint is not None and k == len(s.own_rows):
        hint = s.history_hint
    elif k in (1, n - 1, n + 1):
        hint = _HINTS[{1: "one pass", n - 1: "too few", n + 1: "too many"}[k]]
    elif s.history_wrong and k == len(s.own_rows):
        hint = _follows("history (one row per pass)")
    return count_feedback("passes", hint, "count the passes of your loop, the last one included")


def _grade_final(s: _Steps) -> PointFeedback:
    a = _point("final", s.answers.get("final"))
    if isinstance(a, PointFeedback):
        return a
    tol = s.tol["final"]
    candidates = s.candidates(lambda rows: rows[-1])
    candidates += [(_HINTS["one pass"], s.rows[0]), (_HINTS["first pass"], s.on_plane[0])]
    if s.history_wrong:
        candidates.append((_follows("history (its last pass)"), s.own_rows[-1]))
    C, ray = s.photo.centre, image_ray(s.photo, s.xy)
    extra = ray_or_terrain_hint(a, C, ray, s.dem, tol)
    fallback = "the final point is the last pass's X, Y and its DEM height"
    return _grade_point("final", a, s.final, tol, candidates, fallback, extra)


@fixed_tolerance
def check_monoplot_steps(answers: dict | None, tolerance: Mapping[str, float] | None = None) -> ItemizedReport:
    """Self-check of notebook 05's steps exercise: the lecture's DEM loop by hand for point 5 on photo 2.

    The reference is photolib's lecture loop (:func:`photolib.monoplot.monoplot_lecture`) on the
    workbook's DEM (:data:`~photolib.workbook.exercises.monoplot.MONOPLOT_DEM`) with the image
    coordinates ``project.points["5"]["2"]``: the start on the plane at the DEM's mean height, then
    in each pass X, Y on the plane at the current Z and the new Z = the DEM's bilinear height there,
    until the planimetric change (from the previous pass) and the height change are both below
    0.001 m. Wrong answers get a hint when they match a typical mistake (see the module), or say
    that they follow from the student's own wrong start height or history. The correct answer is
    never printed.

    Parameters
    ----------
    answers : dict
        ``"Z_start"``: the start height, m; ``"first"``: (X, Y, Z) of pass 1, m; ``"history"``:
        every pass's (X, Y, Z), k x 3 (any shape holding the numbers in that order), m;
        ``"passes"``: the number of passes (an integer, the last one included); ``"final"``: the
        result (X, Y, Z), m.
    tolerance : dict, optional
        Overrides of :data:`MONOPLOT_STEPS_TOLERANCE` (m for each coordinate; passes exactly).

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_monoplot_steps({}).attempted
    False
    """
    tol = dict(MONOPLOT_STEPS_TOLERANCE, **(tolerance or {}))
    title = f"monoplotting steps (point {MONOPLOT_STEPS_POINT} on photo {MONOPLOT_STEPS_PHOTO}, the lecture's loop)"
    answers = answer_dict(answers)
    if answers is None:
        return ItemizedReport(title, same_status(_KEYS, "invalid", "answers must be a dict"), _LABELS)
    unknown = unknown_keys(answers, _KEYS)
    if all(answers.get(k) is None for k in _KEYS):
        return ItemizedReport(title, [missing(k) for k in _KEYS], _LABELS, unknown=unknown)
    project = lecture5_exercise()  # the student's own data (the lecture's without an id)
    photo = project.photos[MONOPLOT_STEPS_PHOTO]
    xy = np.array(project.points[MONOPLOT_STEPS_POINT][MONOPLOT_STEPS_PHOTO], dtype=float)
    s = _Steps(answers, photo, read_dem(data_path(MONOPLOT_DEM)), xy, tol)
    history = _grade_history(s)  # before passes and final, which use what the history was recognised as
    items = [_grade_start(s), _grade_first(s), history, _grade_passes(s), _grade_final(s)]
    # the start height is the shared DEM's mean (the same for every student): evidence only with pass 1 that uses it
    depends = {"passes": ("history",), "Z_start": ("first",)}
    return ItemizedReport(title, items, _LABELS, unknown=unknown, guessable=depends)
