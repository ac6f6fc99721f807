"""The exercise of notebook 01: M from omega, phi, kappa step by step, and one ground point into the photo.

The student writes the lecture's steps with numpy alone for photo 1 of ``data/lecture5.json``:
the elementary rotations ``"M_omega"`` = R1(omega), ``"M_phi"`` = R2(phi), ``"M_kappa"`` = R3(kappa)
(the conventions slide), their product ``"M"`` = R3(kappa) R2(phi) R1(omega), and ``"xy"``, the photo
coordinates (mm) of the ground point of :data:`ROTATION_EXERCISE` by the collinearity equations.

Every reference is computed inside the check from the data with photolib
(:func:`~photolib.rotation.R1`, :func:`~photolib.rotation.R2`, :func:`~photolib.rotation.R3`,
:func:`~photolib.rotation.rotation_matrix`, :func:`~photolib.collinearity.collinearity`). The answers
are graded in the order of the steps: a wrong M that is the product of the student's own (wrong)
elementary matrices, or a wrong xy that follows from the student's own M, says so; otherwise the
typical mistakes are made on purpose (degrees as radians or converted twice, an elementary matrix
with its sine signs flipped, i.e. its transpose, the product in another order, M^T for M, the values
rounded to the slide's 4 decimals, the other photo; for xy also the sign of f, the principal point
left out or with the wrong sign, mm and m, x and y swapped) and an answer matching one gets its hint.
A matrix is accepted in any shape holding its 9 numbers row by row, xy as any shape holding 2.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from itertools import permutations

import numpy as np

from photolib import R1, R2, R3, Photo, collinearity, rotation_matrix

from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
    as_vector,
    coarse_decimals_hint,
    fixed_tolerance,
    item_feedback,
    missing,
    unknown_keys,
)
from .mistakes import RADIANS_HINT
from .variants import ROTATION_GROUND, lecture5_exercise, rotation_exercise

__all__ = ["ROTATION_EXERCISE", "ROTATION_STEPS_TOLERANCE", "ROTATION_HINTS", "check_rotation_steps"]

#: The task of notebook 01's exercise: the photo of ``data/lecture5.json`` and the ground point (X, Y, Z), m,
#: projected into it ("other_photo" is only for recognising answers computed with the other photo's data).
ROTATION_EXERCISE = {"photo": "1", "other_photo": "2", "ground": (1500.0, 1300.0, 180.0)}

#: Tolerances of :func:`check_rotation_steps`: every matrix element to 1e-6; x and y each to 0.001 mm.
ROTATION_STEPS_TOLERANCE = {"M_omega": 1e-6, "M_phi": 1e-6, "M_kappa": 1e-6, "M": 1e-6, "xy": 1e-3}

#: The elementary matrices: answer key -> (photolib's matrix, index of its angle, the lecture's name).
_ELEMENTARY: dict[str, tuple[Callable[..., np.ndarray], int, str]] = {
    "M_omega": (R1, 0, "R1(omega)"),
    "M_phi": (R2, 1, "R2(phi)"),
    "M_kappa": (R3, 2, "R3(kappa)"),
}
_KEYS = (*_ELEMENTARY, "M", "xy")
_LABELS = {
    "M_omega": "M_omega = R1(omega)",
    "M_phi": "M_phi = R2(phi)",
    "M_kappa": "M_kappa = R3(kappa)",
    "M": "M = M_kappa M_phi M_omega",
    "xy": "xy of the ground point (mm)",
}
_UNIT = {k: "mm" if k == "xy" else "(element-wise)" for k in _KEYS}

#: The hints of :func:`check_rotation_steps`, by mistake.
ROTATION_HINTS = {
    "radians": RADIANS_HINT,
    "radians_twice": "the angles were converted to radians twice: photo.omega, photo.phi and photo.kappa are "
    "already in radians (a Photo stores radians); np.radians is for the degrees of photo.angles_deg",
    "sign_M_omega": "the sines of R1(omega) have the wrong signs (that is its transpose, the rotation in the other "
    "sense): the lecture's R1(omega) = [[1, 0, 0], [0, cos, sin], [0, -sin, cos]]",
    "sign_M_phi": "the sines of R2(phi) have the wrong signs (that is its transpose, the rotation in the other "
    "sense): the lecture's R2(phi) = [[cos, 0, -sin], [0, 1, 0], [sin, 0, cos]]",
    "sign_M_kappa": "the sines of R3(kappa) have the wrong signs (that is its transpose, the rotation in the other "
    "sense): the lecture's R3(kappa) = [[cos, sin, 0], [-sin, cos, 0], [0, 0, 1]]",
    "swapped": "that is the matrix of another angle: M_omega = R1(omega) keeps the x axis, M_phi = R2(phi) the y "
    "axis, M_kappa = R3(kappa) the z axis",
    "rounded": "these are rounded (the slide prints 4 decimals): keep full precision",
    "other_photo": "these are the other photo's values: the exercise is about photo 1 (my_photo)",
    "order": "the order of the product: M = M_kappa @ M_phi @ M_omega (R3 R2 R1: R1(omega) acts first on a "
    "ground vector, so it stands rightmost)",
    "transposed": "M and R = M^T are mixed up: the collinearity equations use M = R3 R2 R1, which turns the ground "
    "vector (X - X0, Y - Y0, Z - Z0) into the image frame",
    "f_sign": "the sign of f: x = x0 - f u/q, y = y0 - f v/q with f > 0 (the image vector is (x - x0, y - y0, -f))",
    "pp_missing": "the principal point is missing: x = x0 - f u/q, y = y0 - f v/q",
    "pp_sign": "the principal point has the wrong sign: x = x0 - f u/q, y = y0 - f v/q (add x0 and y0)",
    "metres": "a unit is off by 1000: photo coordinates, x0, y0 and f are in mm, the ground coordinates in m",
    "swapped_xy": "x and y are swapped: x comes from the first row of M (u), y from the second (v)",
    "lecture_point": "that is the lecture's point (1500, 1300, 180) m: project your own point (my_point)",
    "follows": "it follows from your {what}: fix {fix} first",
}

_FALLBACK = {
    "M_omega": "write R1(omega) from the conventions slide, with omega in radians",
    "M_phi": "write R2(phi) from the conventions slide, with phi in radians",
    "M_kappa": "write R3(kappa) from the conventions slide, with kappa in radians",
    "M": "M = M_kappa @ M_phi @ M_omega",
    "xy": "(u, v, q) = M (X - X0, Y - Y0, Z - Z0), x = x0 - f u/q, y = y0 - f v/q (mm)",
}

Variant = tuple[str, np.ndarray, float]  # (hint key, the mistake's result, elementwise match bound)


# --------------------------------------------------------------------------- the mistakes, made on purpose


def _elementary(angles_rad: Sequence[float]) -> list[np.ndarray]:
    """R1(omega), R2(phi), R3(kappa) of angles in radians."""
    return [make(angles_rad[i], "rad") for make, i, _ in _ELEMENTARY.values()]


def _product(mats: Sequence[np.ndarray], order: Sequence[int] = (2, 1, 0)) -> np.ndarray:
    """The product of the three matrices (R1, R2, R3) in ``order`` (left to right), default R3 R2 R1."""
    a, b, c = (mats[i] for i in order)
    return a @ b @ c


def _project(M: np.ndarray, centre: np.ndarray, ground: np.ndarray, x0: float, y0: float, f: float) -> np.ndarray:
    """The collinearity equations as a student writes them (any M, any signs; no check of the point's side)."""
    with np.errstate(all="ignore"):
        u, v, q = np.asarray(M, dtype=float).reshape(3, 3) @ (ground - centre)
        return np.array([x0 - f * u / q, y0 - f * v / q])


def _angle_mistakes(photo: Photo, other: Photo) -> dict[str, list[np.ndarray]]:
    """R1, R2, R3 of the mistaken angles: degrees read as radians, radians converted twice, the other photo."""
    deg = np.array(photo.angles_deg)
    return {
        "radians": _elementary(deg),
        "radians_twice": _elementary(np.radians([photo.omega, photo.phi, photo.kappa])),
        "other_photo": _elementary([other.omega, other.phi, other.kappa]),
    }


def _elementary_variants(key: str, refs: list[np.ndarray], wrong: Mapping, tol: float) -> list[Variant]:
    """One elementary matrix as the typical mistakes make it."""
    i = _ELEMENTARY[key][1]
    out: list[Variant] = [(h, mats[i], tol) for h, mats in wrong.items()]
    out += [(f"sign_{key}", refs[i].T, tol), ("rounded", refs[i], 5.01e-5)]
    return out + [("swapped", refs[j], tol) for j in range(3) if j != i]


def _M_variants(refs: list[np.ndarray], own: list[np.ndarray], wrong: Mapping, tol: float) -> list[Variant]:
    """M as the typical mistakes make it (the wrong orders with the student's own elementary matrices too)."""
    M = _product(refs)
    out: list[Variant] = [(h, _product(mats), tol) for h, mats in wrong.items()]
    orders = [order for order in permutations(range(3)) if order != (2, 1, 0)]
    out += [("order", _product(mats, order), tol) for mats in (own, refs) for order in orders]
    out += [("transposed", M.T, tol), ("rounded", M, 5.01e-5)]
    for i, key in enumerate(_ELEMENTARY):
        flipped = list(refs)
        flipped[i] = refs[i].T
        out.append((f"sign_{key}", _product(flipped), tol))
    return out


def _xy_variants(
    photo: Photo, other: Photo, ground: np.ndarray, m_variants: list[Variant], tol: float
) -> list[Variant]:
    """xy as the typical mistakes make it: xy's own mistakes first, then those of M carried through."""
    c, C, M = photo.camera, photo.centre, photo.M
    out: list[Variant] = [
        ("transposed", _project(M.T, C, ground, c.x0, c.y0, c.f), tol),
        ("f_sign", _project(M, C, ground, c.x0, c.y0, -c.f), tol),
        ("pp_missing", _project(M, C, ground, 0.0, 0.0, c.f), tol),
        ("pp_sign", _project(M, C, ground, -c.x0, -c.y0, c.f), tol),
        ("metres", _project(M, C, ground, c.x0, c.y0, c.f) / 1000.0, tol / 1000.0),
        ("metres", _project(M, C, ground, c.x0, c.y0, c.f / 1000.0), tol),
        ("swapped_xy", _project(M, C, ground, c.x0, c.y0, c.f)[::-1], tol),
        ("other_photo", collinearity(other, ground, check=False), tol),
        ("lecture_point", _project(M, C, np.array(ROTATION_GROUND), c.x0, c.y0, c.f), tol),
    ]
    return out + [(h, _project(v, C, ground, c.x0, c.y0, c.f), tol) for h, v, _ in m_variants if h != "rounded"]


# --------------------------------------------------------------------------- grading


def _matches(answer: np.ndarray, value: np.ndarray, bound: float) -> bool:
    v = np.ravel(value)
    return v.size == answer.size and bool(np.all(np.isfinite(v))) and bool(np.max(np.abs(answer - v)) <= bound)


def _wrong(key: str, answer: np.ndarray, ref: np.ndarray, hint: str | None) -> PointFeedback:
    """A wrong answer: how far off it is (largest element), and the hint or else the step's advice."""
    d = float(np.max(np.abs(answer - np.ravel(ref))))
    advice = f"hint: {hint}" if hint else _FALLBACK[key]
    return item_feedback(key, "wrong", d, f"off by up to {d:.4g} {_UNIT[key]} -- {advice}")


def _first_hint(answer: np.ndarray, variants: Sequence[Variant]) -> str | None:
    return next((ROTATION_HINTS[h] for h, v, b in variants if _matches(answer, v, b)), None)


def _follows(names: Sequence[str]) -> str:
    """The hint for an answer consistent with the student's own wrong earlier answers ``names``."""
    fix = "it" if len(names) == 1 else "them"
    return ROTATION_HINTS["follows"].format(what=", ".join(names), fix=fix)


class _Steps:
    """The parsed answers: ``given`` holds the valid ones, ``out`` the entries decided so far."""

    def __init__(self, answers: Mapping, refs: Mapping[str, np.ndarray], tol: Mapping[str, float]) -> None:
        self.refs, self.tol = refs, tol
        self.given: dict[str, np.ndarray] = {}
        self.out: dict[str, PointFeedback] = {}
        for key in _KEYS:
            value, ref = answers.get(key), np.ravel(refs[key])
            a = None if value is None else as_vector(value, ref.size)
            if value is None:
                self.out[key] = missing(key)
            elif a is None:
                what = "the 3 x 3 matrix, any shape, row by row" if ref.size == 9 else "x, y in mm"
                self.out[key] = item_feedback(key, "invalid", np.nan, f"the answer must be {ref.size} numbers ({what})")
            else:
                self.given[key] = a
                d = float(np.max(np.abs(a - ref)))
                if d <= tol[key]:
                    unit = " per element" if ref.size == 9 else " mm"
                    self.out[key] = item_feedback(key, "correct", d, f"correct (within {tol[key]:g}{unit})")

    def is_wrong(self, key: str) -> bool:
        """Whether ``key`` was answered with numbers that are not correct."""
        return key in self.given and key not in self.out

    def own(self, key: str) -> np.ndarray:
        """The student's value of ``key`` (as a matrix for a matrix) where given, else the reference."""
        return self.given.get(key, np.ravel(self.refs[key])).reshape(np.shape(self.refs[key]))

    def grade(self, key: str, variants: Sequence[Variant], follows: str | None = None) -> None:
        """Grade a wrong answer of ``key``: the ``follows`` hint if given, else the first matching variant's,
        else the hint for fewer decimals than asked."""
        if self.is_wrong(key):
            a = self.given[key]
            asked = 3 if key == "xy" else 6
            hint = follows or _first_hint(a, variants) or coarse_decimals_hint(a, asked)
            self.out[key] = _wrong(key, a, self.refs[key], hint)

    def report(self, title: str, unknown: Sequence[str]) -> ItemizedReport:
        return ItemizedReport(title, [self.out[k] for k in _KEYS], _LABELS, unknown=unknown)


def _grade_M(s: _Steps, refs: list[np.ndarray], wrong: Mapping) -> list[Variant]:
    """M: the product of the student's own elementary matrices, else a typical mistake; returns M's variants."""
    own = [s.own(k) for k in _ELEMENTARY]
    variants = _M_variants(refs, own, wrong, s.tol["M"])
    upstream = [k for k in _ELEMENTARY if s.out[k].status == "wrong"]
    follows = None
    if upstream and s.is_wrong("M") and _matches(s.given["M"], _product(own), s.tol["M"]):
        follows = _follows(upstream)
    s.grade("M", variants, follows)
    return variants


def _grade_xy(s: _Steps, photo: Photo, other: Photo, ground: np.ndarray, m_variants: list[Variant]) -> None:
    """xy: consistent with the student's own (wrong) M, else a typical mistake of xy or of M."""
    c = photo.camera
    if "M" in s.given:
        own_M, names = s.given["M"], ["M"]
    else:
        own_M = _product([s.own(k) for k in _ELEMENTARY]).ravel()
        names = [k for k in _ELEMENTARY if s.out[k].status == "wrong"]
    follows = None
    own_xy = _project(own_M, photo.centre, ground, c.x0, c.y0, c.f)
    differs = not _matches(own_M, s.refs["M"], s.tol["M"])
    if names and differs and s.is_wrong("xy") and _matches(s.given["xy"], own_xy, s.tol["xy"]):
        follows = _follows(names)
    s.grade("xy", _xy_variants(photo, other, ground, m_variants, s.tol["xy"]), follows)


@fixed_tolerance
def check_rotation_steps(answers: dict | None, tolerance: Mapping[str, float] | None = None) -> ItemizedReport:
    """Self-check of notebook 01's exercise: M of photo 1 from omega, phi, kappa, and one ground point into it.

    Parameters
    ----------
    answers : dict
        ``"M_omega"``, ``"M_phi"``, ``"M_kappa"``: the elementary rotations R1(omega), R2(phi),
        R3(kappa) of photo 1 (3 x 3, or any shape holding the 9 numbers row by row); ``"M"``: their
        product R3(kappa) R2(phi) R1(omega); ``"xy"``: the photo coordinates (x, y), mm, of the ground
        point ``ROTATION_EXERCISE["ground"]`` (m) by the collinearity equations. Missing keys are
        "not attempted"; keys the exercise does not ask for are warned about.
    tolerance : dict, optional
        Overrides of :data:`ROTATION_STEPS_TOLERANCE` (matrix elements absolute; x and y in mm).

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_rotation_steps({}).attempted
    False
    >>> print(check_rotation_steps({"M": [[1, 0, 0], [0, 1, 0], [0, 0]]})["M"].message)
    the answer must be 9 numbers (the 3 x 3 matrix, any shape, row by row)
    """
    tol = dict(ROTATION_STEPS_TOLERANCE, **(tolerance or {}))
    spec = ROTATION_EXERCISE
    title = f"exercise: M from omega, phi, kappa and the collinearity equations (photo {spec['photo']})"
    answers = answer_dict(answers)
    if answers is None:
        return ItemizedReport(
            title, [item_feedback(k, "invalid", np.nan, "answers must be a dict") for k in _KEYS], _LABELS
        )
    photo, point = rotation_exercise()  # the student's own photo and point (the lecture's without an id)
    other = lecture5_exercise().photos[spec["other_photo"]]
    ground = np.array(point, dtype=float)
    refs = [make(a, "deg") for (make, _, _), a in zip(_ELEMENTARY.values(), photo.angles_deg)]
    references = dict(zip(_ELEMENTARY, refs))
    references["M"] = rotation_matrix(*photo.angles_deg, unit="deg")
    references["xy"] = collinearity(photo, ground)
    s = _Steps(answers, references, tol)
    wrong = _angle_mistakes(photo, other)
    for key in _ELEMENTARY:
        s.grade(key, _elementary_variants(key, refs, wrong, tol[key]))
    m_variants = _grade_M(s, refs, wrong)
    _grade_xy(s, photo, other, ground, m_variants)
    return s.report(title, unknown_keys(answers, _KEYS))
