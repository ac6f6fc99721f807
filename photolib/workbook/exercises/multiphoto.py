"""The multi-photo precision exercise (notebook 04): one point in four photos, its precision, and a blunder.

:func:`multiphoto_exercise_data` gives the exercise's data: the four photos of notebook 04's block
(the lecture's pair and two photos of the neighbouring strip), the measured image coordinates of
point C in all four (seeded noise of 5 micrometres, rounded to 0.1 micrometre, and one planted blunder of
a few tens of micrometres in one coordinate) and initial values. The student writes the lecture's
least-squares steps with numpy: the adjusted point, A (8 x 3) and N = A^T A there, the redundancy,
sigma0 and sigma_X, sigma_Y, sigma_Z from sigma0^2 N^-1; then Baarda's w-test, the observation that
holds the blunder, and the point adjusted again without it.

:func:`check_exercise_multiphoto` computes every reference inside the check with photolib's own
solver (:func:`~photolib.intersection.collinearity_intersection`: the point, sigma0, sigma, w and the
suspect of data snooping), compares each answer (any array shape holding the right numbers) and,
when an answer matches a typical mistake made on purpose here (N = A A^T, the wrong redundancy,
sigma without sigma0^2, mm for m, the largest plain residual taken for the blunder, ...), gives
its hint. It never prints a reference value.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from photolib import Photo, PhotolibError, collinearity, collinearity_intersection, ground_jacobian

from ..datasets import load_lecture5
from . import feedback
from .feedback import ItemizedReport, PointFeedback, fixed_tolerance, item_feedback, missing
from .mistakes import RADIANS_HINT, UNITS_HINT, as_radians_mistake, transposed_mistake
from .students import student_id, variant_seed

__all__ = [
    "MULTIPHOTO_SIGMA_MM",
    "MULTIPHOTO_TOLERANCE",
    "MULTIPHOTO_HINTS",
    "MultiphotoExercise",
    "multiphoto_exercise_data",
    "check_exercise_multiphoto",
]

#: A-priori standard deviation of a measured image coordinate, mm (5 micrometres; the w-test's sigma).
MULTIPHOTO_SIGMA_MM = 0.005

#: Tolerances of :func:`check_exercise_multiphoto` (one unit of the last decimal asked): m, mm/m, mm^2/m^2,
#: observations, mm, m, (none), m. The blunder (photo, "x" or "y") is right or wrong.
MULTIPHOTO_TOLERANCE = {
    "X": 1e-3,
    "A": 1e-6,
    "N": 1e-6,
    "redundancy": 0,
    "sigma0": 1e-5,
    "sigma": 1e-4,
    "w": 0.01,
    "readjusted": 1e-3,
}

_KEYS = ("X", "A", "N", "redundancy", "sigma0", "sigma", "w", "blunder", "readjusted")
_LABELS = {
    "X": "adjusted point (X, Y, Z)",
    "A": "A (2n x 3) at the adjusted point",
    "N": "N = A^T A (3 x 3)",
    "redundancy": "redundancy r",
    "sigma0": "sigma0 (a posteriori)",
    "sigma": "sigma_X, sigma_Y, sigma_Z",
    "w": "w-test statistics",
    "blunder": "the blunder (photo, coordinate)",
    "readjusted": "point without the blunder",
}
_UNITS = {"X": "m", "A": "mm/m", "N": "mm^2/m^2", "sigma0": "mm", "sigma": "m", "w": "", "readjusted": "m"}

#: The hints of :func:`check_exercise_multiphoto`, by mistake.
MULTIPHOTO_HINTS = {
    "radians": RADIANS_HINT,
    "transposed": "M and R = M^T are mixed up: the collinearity equations (and their partials) use M, ground -> image",
    "units": UNITS_HINT + " (sigma0 in mm, N^-1 in m^2/mm^2, so sigma0^2 N^-1 is in m^2)",
    "initial_copied": "these are the initial values: iterate the lecture's A X = L until the largest change is "
    "below 0.00001 m",
    "one_iteration": "this is the estimate after one iteration: iterate until the largest change is below 0.00001 m",
    "all_observations": "step 1 uses all 2n observations (the blunder is still in them); only step 2 leaves it out",
    "initial_A": "A is evaluated at the initial values: linearise at the adjusted point (after the last iteration)",
    "row_order": "the rows are in the wrong order: photo by photo, x1, y1, x2, y2, ... (the order of the observations)",
    "A_sign": "A holds the partials of F and G (dx/dX, ...), not their negatives",
    "AAt": "N = A^T A is 3 x 3 (one row and column per unknown); A A^T is 2n x 2n",
    "elementwise": "N = A^T A is a matrix product (A.T @ A), not the elementwise square of A (A**2 or its column sums)",
    "inverse": "this is N^-1 (the cofactor matrix Q), not N = A^T A",
    "redundancy": "the redundancy is the number of observations (two per photo, all of them in step 1) minus the "
    "number of unknowns (3): r = 2n - u, not 2n or 2n - 1",
    "sigma0_squared": "this is sigma0^2 = v^T v / r (mm^2): take the square root",
    "sigma0_prior": "this is the a-priori sigma (0.005 mm); the a-posteriori sigma0 = sqrt(v^T v / r) comes from "
    "the residuals v = F(X) - observed at the adjusted point",
    "no_sigma0": "sqrt(diag(N^-1)) alone is not the standard deviation: the covariance is sigma0^2 N^-1",
    "sigma0_not_squared": "the covariance is sigma0^2 N^-1: square sigma0 (this used sigma0 itself)",
    "variance": "these are variances (the diagonal of sigma0^2 N^-1, m^2): sigma_X, sigma_Y, sigma_Z are their "
    "square roots",
    "not_inverted": "the covariance is sigma0^2 N^-1, with the inverse of N (np.linalg.inv), not N itself",
    "w_sign": "the residuals are v = F(X) - observed (computed minus observed, as notebook 04 and photolib define "
    "them): yours have the opposite sign",
    "w_posterior": "the w-test uses the a-priori sigma (0.005 mm, the measuring precision), not the a-posteriori "
    "sigma0, which the blunder itself inflates",
    "w_no_qvv": "divide each residual by its own standard deviation sigma sqrt(q_vv,ii), with "
    "Q_vv = I - A N^-1 A^T (equal weights): v / sigma alone ignores how much of a blunder each residual shows",
    "w_qvv_not_sqrt": "divide by sigma sqrt(q_vv,ii): take the square root of q_vv,ii",
    "w_aqa": "Q_vv = P^-1 - A N^-1 A^T (here I - A N^-1 A^T); A N^-1 A^T alone is the cofactor matrix of the "
    "adjusted observations, not of the residuals",
    "w_is_v": "these are the residuals v (mm): standardise them, w_i = v_i / (sigma sqrt(q_vv,ii))",
    "plain_residual": "this observation has the largest plain residual |v|, but residuals of well-checked "
    "observations (large redundancy numbers r_i) are larger anyway: the blunder is where the "
    "standardised |w| is largest",
    "wrong_coordinate": "the right photo, but the other coordinate: compare the |w| of its x and its y",
    "still_blunder": "this is still the adjustment with all observations: leave the blunder's observation out "
    "(its row of A and L) and adjust again",
    "whole_photo": "you left out the whole photo: only one of its coordinates holds the blunder; keep the other "
    "one (2n - 1 observations)",
    "plain_removed": "you left out the observation with the largest plain residual |v|, not the one with the "
    "largest |w|",
    "wrong_coordinate_removed": "you left out the other coordinate of that photo: leave out the one with the "
    "largest |w|",
}

# Point C of notebook 04's block, its true position (m); the second strip's photos: omega, phi, kappa (deg), centre (m).
_POINT, _TRUE = "C", (1090.0, 1720.0, 205.0)
_STRIP_2 = (("3", (-1.5, 2.5, 3.8), (1120.0, 2297.0, 1605.0)), ("4", (2.8, -1.2, 5.3), (1975.0, 2310.0, 1595.0)))
_INITIAL = (1100.0, 1700.0, 200.0)
_SEED = 282
_BLUNDER = (3, 0, 0.030)  # photo index, coordinate (0 = x), size in mm: 30 micrometres
_LEFT_OUT = 1e-9  # the weight of a left-out observation (the solver takes positive weights only)
_ALPHA = 0.001  # significance level of each w-test (critical |w| = 3.29)


@dataclass(frozen=True)
class MultiphotoExercise:
    """The data of the multi-photo exercise (:func:`multiphoto_exercise_data`).

    Attributes
    ----------
    point : str
        The point's id in notebook 04's block.
    photos : tuple of Photo
        The n = 4 oriented photos ("1", "2": the lecture's pair; "3", "4": the neighbouring strip).
    xy : ndarray, shape (n, 2)
        The measured image coordinates of the point, mm: row k is (x, y) in ``photos[k]``.
    initial : ndarray, shape (3,)
        Initial values (X, Y, Z), m.
    sigma_image : float
        A-priori standard deviation of one image coordinate, mm (equal weights).
    alpha : float
        Significance level of each w-test.
    """

    point: str
    photos: tuple[Photo, ...]
    xy: np.ndarray
    initial: np.ndarray
    sigma_image: float
    alpha: float

    @property
    def labels(self) -> list[tuple[str, str]]:
        """(photo id, "x" or "y") of the 2n observations in their order x1, y1, x2, y2, ..."""
        return [(p.name, axis) for p in self.photos for axis in ("x", "y")]


@functools.lru_cache(maxsize=8)
def _exercise_tables(seed: int | None = None) -> tuple[tuple[Photo, ...], np.ndarray]:
    """The block's photos and the measured image coordinates (n, 2), mm (computed once per variant).

    ``seed`` None is the lecture's own exercise; a student's seed moves point C by up to 30 m, draws the
    noise anew and plants the blunder (25-40 micrometres, either sign) in an observation of its own,
    drawn again until the w-test finds it (its |w| the largest, above the critical value).
    """
    lecture = load_lecture5()
    pair = [lecture.photos["1"], lecture.photos["2"]]
    cam = pair[0].camera
    photos = tuple(pair + [Photo(cam, *angles, *centre, unit="deg", name=name) for name, angles, centre in _STRIP_2])
    if seed is None:
        exact = np.stack([collinearity(p, np.array(_TRUE)) for p in photos])
        rng = np.random.default_rng(_SEED)
        xy = np.round(exact + rng.normal(0.0, MULTIPHOTO_SIGMA_MM, exact.shape), 4)
        k, j, size = _BLUNDER
        xy[k, j] = round(xy[k, j] + size, 4)
        return photos, xy
    rng = np.random.default_rng(seed)
    true = np.array(_TRUE) + rng.uniform([-30, -30, -10], [30, 30, 10])
    exact = np.stack([collinearity(p, true) for p in photos])
    for _ in range(100):
        xy = np.round(exact + rng.normal(0.0, MULTIPHOTO_SIGMA_MM, exact.shape), 4)
        k, j = int(rng.integers(0, len(photos))), int(rng.integers(0, 2))
        xy[k, j] = round(xy[k, j] + rng.choice([-1.0, 1.0]) * rng.uniform(0.025, 0.040), 4)
        w = _w_statistics(photos, xy)
        if int(np.argmax(np.abs(w))) == 2 * k + j and np.max(np.abs(w)) > 3.29:
            break
    return photos, xy


def _w_statistics(photos: Sequence[Photo], xy: np.ndarray) -> np.ndarray:
    """Baarda's w of the 2n observations (equal weights, sigma of :data:`MULTIPHOTO_SIGMA_MM`)."""
    X = collinearity_intersection(list(photos), xy[None], history=False).ground[0]
    F, A = _linearise(photos, X)
    qvv = np.diag(np.eye(len(F)) - A @ np.linalg.inv(A.T @ A) @ A.T)
    return (F - xy.ravel()) / (MULTIPHOTO_SIGMA_MM * np.sqrt(qvv))


def multiphoto_exercise_data() -> MultiphotoExercise:
    """The data of notebook 04's exercise: point C of the block measured in four photos, with one blunder.

    The photos are those of notebook 04's block. The image coordinates were made from point C with
    seeded noise of 0.005 mm and rounded to 0.0001 mm; one of the eight holds a blunder of a few tens
    of micrometres (the exercise is to find it). Each student's point, noise and blunder are their own
    (seeded by the id, :func:`~photolib.workbook.exercises.students.student_id`); without an id, the
    lecture's. Deterministic; a fresh copy on every call.

    Returns
    -------
    MultiphotoExercise

    Examples
    --------
    >>> ex = multiphoto_exercise_data()
    >>> ex.point, [p.name for p in ex.photos], ex.xy.shape, ex.sigma_image
    ('C', ['1', '2', '3', '4'], (4, 2), 0.005)
    >>> ex.labels[:3]
    [('1', 'x'), ('1', 'y'), ('2', 'x')]
    """
    photos, xy = _exercise_tables(variant_seed(student_id(), "multiphoto"))
    return MultiphotoExercise(_POINT, photos, xy.copy(), np.array(_INITIAL), MULTIPHOTO_SIGMA_MM, _ALPHA)


# --------------------------------------------------------------------------- the mistakes, made on purpose

Variant = tuple[str, np.ndarray]  # (hint key, the mistake's numbers in the reference's layout)


def _linearise(photos: Sequence[Photo], X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F, G (2n,), mm, and A (2n, 3), mm/m, at the point X (rows x1, y1, x2, y2, ...)."""
    parts = [ground_jacobian(p, X, check=False) for p in photos]
    values, partials = zip(*parts)
    return np.concatenate(values), np.concatenate(partials)


def _solve(
    photos: Sequence[Photo], xy: np.ndarray, start: np.ndarray, weights: np.ndarray | None = None
) -> np.ndarray | None:
    """The least-squares point of (possibly deliberately wrong) data, or None when there is none."""
    try:
        with np.errstate(all="ignore"):
            res = collinearity_intersection(
                photos, xy, initial=start[None], weights=weights, errors="flag", check_behind=False, history=False
            )
    except (PhotolibError, ValueError):
        return None
    g = res.ground[0]
    return g if np.all(np.isfinite(g)) else None


def _without(i: int, n: int) -> np.ndarray:
    """Weights (n, 2) that leave observation i out."""
    w = np.ones(2 * n)
    w[i] = _LEFT_OUT
    return w.reshape(n, 2)


def _x_first(a: np.ndarray) -> np.ndarray:
    """Rows (or entries) x1, y1, x2, y2, ... reordered to x1, x2, ..., y1, y2, ... (the row-order mistake)."""
    return np.concatenate([a[0::2], a[1::2]])


def _wrong_photo_variants(ex: MultiphotoExercise, answered: np.ndarray | None) -> dict[str, list[Variant]]:
    """X, A and N from photos with the angles read as radians, or with M^T.

    Such photos make a least-squares problem whose minimum depends on where the iteration starts, so
    the answered point is tested instead: it is that mistake's solution when one Gauss-Newton step of
    the mistaken equations from it changes nothing (the variant is the point after that step); A and
    N are the mistaken photos' at the answered point and at the solver's solution of the mistake.
    """
    out: dict[str, list[Variant]] = {"X": [], "A": [], "N": []}
    obs = ex.xy.ravel()
    for hint, make in (("radians", as_radians_mistake), ("transposed", transposed_mistake)):
        photos = [make(p) for p in ex.photos]
        points = [X for X in (answered, _solve(photos, ex.xy, ex.initial)) if X is not None]
        for k, X in enumerate(points):
            with np.errstate(all="ignore"):
                F, A = _linearise(photos, X)
                step = np.linalg.lstsq(A, obs - F, rcond=None)[0] if np.all(np.isfinite(A)) else np.full(3, np.nan)
            if not np.all(np.isfinite(step)):
                continue
            if k == 0:
                out["X"].append((hint, X + step))
            out["A"].append((hint, A))
            out["N"].append((hint, A.T @ A))
    return out


def _system_variants(
    ex: MultiphotoExercise, answered: object, first: np.ndarray, clean: np.ndarray, A: np.ndarray, bad: int
) -> dict:
    """The typical mistakes of the adjusted point, A and N (``answered``: the answer's X; ``first``: the estimate
    of iteration 1; ``clean``: the point without the blunder, whose row of A is ``bad``)."""
    _, A0 = _linearise(ex.photos, ex.initial)
    _, Ac = _linearise(ex.photos, clean)
    keep = np.arange(A.shape[0]) != bad
    out = _wrong_photo_variants(ex, feedback.as_vector(answered, 3))
    out["X"] += [("initial_copied", ex.initial), ("one_iteration", first), ("all_observations", clean)]
    out["A"] += [("initial_A", A0), ("row_order", _x_first(A)), ("A_sign", -A), ("all_observations", Ac[keep])]
    out["A"] += [("units", A * 1e3), ("units", A * 1e-3)]
    N = A.T @ A
    out["N"] += [("AAt", A @ A.T), ("elementwise", A**2), ("elementwise", (A**2).sum(axis=0))]
    out["N"] += [("elementwise", np.diag((A**2).sum(axis=0))), ("inverse", np.linalg.inv(N))]
    out["N"] += [("initial_A", A0.T @ A0), ("all_observations", Ac[keep].T @ Ac[keep])]
    out["N"] += [("units", N * 1e6), ("units", N * 1e-6)]
    return out


def _precision_variants(v: np.ndarray, A: np.ndarray, clean_v: np.ndarray, prior: float) -> dict:
    """The typical mistakes of the redundancy, sigma0 and sigma (v: residuals, clean_v: those without the blunder)."""
    m, u = A.shape
    vv = float(v @ v)
    Q = np.linalg.inv(A.T @ A)
    q = np.diag(Q)
    s0 = np.sqrt(vv / (m - u))
    wrong_r = [np.sqrt(vv / d) for d in (m, m - 1, m // 2)]
    s0_clean = np.sqrt(float(clean_v @ clean_v) / (clean_v.size - u))
    out: dict[str, list] = {"redundancy": [("redundancy", d) for d in (m, m - 1, m // 2, u)]}
    out["sigma0"] = [("redundancy", s) for s in wrong_r]
    out["sigma0"] += [("sigma0_squared", vv / (m - u)), ("sigma0_prior", prior), ("all_observations", s0_clean)]
    out["sigma0"] += [("units", s0 * 1e3), ("units", s0 * 1e-3)]
    sigma = s0 * np.sqrt(q)
    out["sigma"] = [("no_sigma0", np.sqrt(q)), ("sigma0_not_squared", np.sqrt(s0 * q)), ("variance", sigma**2)]
    out["sigma"] += [("variance", s0**2 * Q), ("not_inverted", s0 * np.sqrt(np.diag(A.T @ A)))]
    out["sigma"] += [("units", sigma * 1e3), ("units", sigma * 1e-3), ("sigma0_prior", prior * np.sqrt(q))]
    out["sigma"] += [("redundancy", s * np.sqrt(q)) for s in wrong_r]
    out["sigma"] += [("all_observations", s0_clean * np.sqrt(q))]
    return out


def _w_variants(v: np.ndarray, A: np.ndarray, prior: float) -> list[Variant]:
    """The typical mistakes of the w-test statistics (and each with the opposite sign)."""
    m, u = A.shape
    aqa = np.diag(A @ np.linalg.inv(A.T @ A) @ A.T)
    qvv = 1.0 - aqa
    s0 = np.sqrt(float(v @ v) / (m - u))
    w = v / (prior * np.sqrt(qvv))
    made = [
        ("w_posterior", v / (s0 * np.sqrt(qvv))),
        ("w_no_qvv", v / prior),
        ("w_qvv_not_sqrt", v / (prior * qvv)),
        ("w_aqa", v / (prior * np.sqrt(aqa))),
        ("w_is_v", v),
        ("row_order", _x_first(w)),
    ]
    return [("w_sign", -w)] + made + [(h, -x) for h, x in made]


def _readjusted_variants(ex: MultiphotoExercise, X: np.ndarray, bad: int, plain: int) -> list[Variant]:
    """The point "without the blunder" as the typical mistakes make it (bad, plain: observation indices)."""
    n = len(ex.photos)
    k = bad // 2
    out: list[Variant] = [("still_blunder", X)]
    made = [
        ("whole_photo", [p for i, p in enumerate(ex.photos) if i != k], np.delete(ex.xy, k, axis=0), None),
        ("plain_removed", ex.photos, ex.xy, _without(plain, n)),
        ("wrong_coordinate_removed", ex.photos, ex.xy, _without(bad ^ 1, n)),
    ]
    for hint, photos, xy, weights in made:
        if hint == "plain_removed" and plain == bad:
            continue
        g = _solve(photos, xy, X, weights)
        if g is not None:
            out.append((hint, g))
    return out


# --------------------------------------------------------------------------- grading


def _numbers(value: object) -> np.ndarray | None:
    """The answer as a finite float array (its own shape), or None."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return a if a.size and np.all(np.isfinite(a)) else None


def _flat(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """The answer's numbers in the order of an array of ``shape`` (a transposed 2-D answer is turned back)."""
    if a.ndim == 2 and len(shape) == 2 and a.shape == shape[::-1] and shape[0] != shape[1]:
        a = a.T
    return a.ravel()


def _bound(ref: np.ndarray, variant: np.ndarray, tol: float) -> float:
    """How close an answer must be to a mistake's numbers: the tolerance, scaled up for a larger variant."""
    big = float(np.max(np.abs(ref))) or 1.0
    return tol * max(1.0, float(np.max(np.abs(variant))) / big)


def _wrong(key: str, distance: float, unit: str, hint: str | None, fallback: str) -> PointFeedback:
    """:func:`~photolib.workbook.exercises.feedback.wrong_feedback` (no double space for a unitless answer)."""
    entry = feedback.wrong_feedback(key, distance, unit, hint, fallback)
    return PointFeedback(entry.point, entry.status, entry.distance, entry.message.replace("  ", " "))


def _grade(key: str, value: object, ref: np.ndarray, tol: float, variants: Sequence[Variant]) -> PointFeedback:
    """One numeric answer against its reference (elementwise within ``tol``), with the hint of a matching mistake."""
    if value is None:
        return missing(key)
    a = _numbers(value)
    what = f"{ref.size} finite numbers" + (f" ({' x '.join(map(str, ref.shape))})" if ref.ndim > 1 else "")
    if a is None:
        return item_feedback(key, "invalid", np.nan, f"the answer must be {what}")
    d = float(np.max(np.abs(_flat(a, ref.shape) - ref.ravel()))) if a.size == ref.size else np.nan
    if d <= tol:
        return item_feedback(key, "correct", d, f"correct (within {tol:g} {_UNITS[key]})".replace(" )", ")"))
    hint = None
    for h, v in variants:
        v = np.asarray(v, dtype=float)
        if v.size == a.size and np.max(np.abs(_flat(a, v.shape) - v.ravel())) <= _bound(ref, v, tol):
            hint = MULTIPHOTO_HINTS[h]
            break
    if a.size != ref.size:
        if hint is None:
            return item_feedback(key, "invalid", np.nan, f"the answer must be {what}")
        return item_feedback(key, "wrong", np.nan, f"wrong shape -- hint: {hint}")
    return _wrong(key, d, _UNITS[key], hint, "check this step against the lecture's formulas")


def _redundancy_item(value: object, ref: int, variants: Sequence[tuple[str, int]]) -> PointFeedback:
    """The redundancy: a whole number."""
    if value is None:
        return missing("redundancy")
    v = feedback.as_number(value)
    if v is None or v != round(v):
        return item_feedback("redundancy", "invalid", np.nan, "the answer must be a whole number")
    if int(v) == ref:
        return item_feedback("redundancy", "correct", 0.0, "correct")
    hint = next((MULTIPHOTO_HINTS[h] for h, r in variants if r == int(v)), None)
    return feedback.count_feedback("redundancy", hint, "count the observations and the unknowns")


def _observation(value: object, names: Sequence[str]) -> tuple[str, str] | None:
    """An observation given as ("4", "x"), ("x", 4), "x4", "4x" or "4 x", as (photo id, axis); None if unreadable."""
    if isinstance(value, str):
        s = "".join(c for c in value.lower() if c not in " ,()[]'\"_-")
        parts = (s[1:], s[0]) if s[:1] in ("x", "y") else (s[:-1], s[-1:])
    elif isinstance(value, (list, tuple)) and len(value) == 2:
        parts = tuple(value)
        if str(parts[0]).lower() in ("x", "y"):
            parts = parts[::-1]
    else:
        return None
    photo, axis = parts
    if isinstance(photo, (int, float, np.integer, np.floating)) and float(photo) == round(float(photo)):
        photo = int(photo)
    photo, axis = str(photo).strip(), str(axis).strip().lower()
    return (photo, axis) if photo in names and axis in ("x", "y") else None


def _blunder_item(value: object, ref: tuple[str, str], plain: tuple[str, str], names: Sequence[str]) -> PointFeedback:
    """The observation that holds the blunder, against the suspect of photolib's data snooping."""
    if value is None:
        return missing("blunder")
    obs = _observation(value, names)
    if obs is None:
        return item_feedback(
            "blunder", "invalid", np.nan, f"the answer must be (photo, 'x' or 'y') with photo one of {', '.join(names)}"
        )
    if obs == ref:
        return item_feedback("blunder", "correct", 0.0, "correct")
    if obs == plain:
        return item_feedback("blunder", "wrong", np.nan, "wrong -- hint: " + MULTIPHOTO_HINTS["plain_residual"])
    if obs[0] == ref[0]:
        return item_feedback("blunder", "wrong", np.nan, "wrong -- hint: " + MULTIPHOTO_HINTS["wrong_coordinate"])
    return item_feedback("blunder", "wrong", np.nan, "wrong -- the blunder is where |w| is largest")


@fixed_tolerance
def check_exercise_multiphoto(answers: dict | None) -> ItemizedReport:
    """Self-check of notebook 04's exercise: the precision of point C from four photos, and its blunder.

    Parameters
    ----------
    answers : dict
        Step 1 (all 2n = 8 observations of :func:`multiphoto_exercise_data`): ``"X"`` the adjusted
        (X, Y, Z), m; ``"A"`` the 8 x 3 design matrix at it (rows x1, y1, ..., y4), mm/m; ``"N"``
        A^T A (3 x 3); ``"redundancy"`` r; ``"sigma0"`` the a-posteriori sigma0, mm; ``"sigma"``
        (sigma_X, sigma_Y, sigma_Z) from sigma0^2 N^-1, m. Step 2: ``"w"`` Baarda's w-statistics
        v_i / (sigma sqrt(q_vv,ii)) (8, with the a-priori sigma = 0.005 mm and v = F(X) - observed);
        ``"blunder"`` (photo id, "x" or "y"); ``"readjusted"`` the (X, Y, Z) adjusted without that
        observation, m. Tolerances: :data:`MULTIPHOTO_TOLERANCE`; any array shape holding the numbers.

    Returns
    -------
    ItemizedReport
        One entry per key above, in that order ("not attempted" for a key not given).

    Examples
    --------
    >>> report = check_exercise_multiphoto({"redundancy": 5})
    >>> report["redundancy"].status, report["X"].status
    ('correct', 'missing')
    """
    title = "exercise 04, multi-photo precision and a blunder (point C, 4 photos)"
    answers = feedback.answer_dict(answers)
    if answers is None:
        return ItemizedReport(title, feedback.same_status(_KEYS, "invalid", "answers must be a dict"), _LABELS)
    ex, tol = multiphoto_exercise_data(), MULTIPHOTO_TOLERANCE
    names = [p.name for p in ex.photos]
    res = collinearity_intersection(ex.photos, ex.xy, initial=ex.initial[None], sigma0_prior=ex.sigma_image,
                                    alpha=ex.alpha, history=True)  # fmt: skip
    X, v, labels = res.ground[0], res.residuals[0].ravel(), res.observation_labels
    bad = labels.index(res.suspect[0])
    plain = int(np.argmax(np.abs(v)))
    clean = collinearity_intersection(ex.photos, ex.xy, initial=X[None], weights=_without(bad, len(names)),
                                      sigma0_prior=ex.sigma_image)  # fmt: skip
    _, A = _linearise(ex.photos, X)
    refs = {"X": X, "A": A, "N": A.T @ A, "sigma0": np.array(res.sigma0[0]), "sigma": res.sigma[0],
            "w": res.w[0].reshape(-1, 2), "readjusted": clean.ground[0]}  # fmt: skip
    clean_v = np.delete(clean.residuals[0].ravel(), bad)
    variants = _system_variants(ex, answers.get("X"), res.history[0].estimate[0], clean.ground[0], A, bad)
    variants |= _precision_variants(v, A, clean_v, ex.sigma_image)
    variants |= {"w": _w_variants(v, A, ex.sigma_image), "readjusted": _readjusted_variants(ex, X, bad, plain)}
    items = []
    for key in _KEYS:
        if key == "redundancy":
            items.append(_redundancy_item(answers.get(key), res.redundancy, variants["redundancy"]))
        elif key == "blunder":
            items.append(_blunder_item(answers.get(key), labels[bad], labels[plain], names))
        else:
            items.append(_grade(key, answers.get(key), refs[key], tol[key], variants[key]))
    unknown = feedback.unknown_keys(answers, _KEYS)
    return ItemizedReport(
        title, items, _LABELS, unknown=unknown, guessable={"redundancy": ("sigma0",), "blunder": ("w",)}
    )
