"""Exercises that ask for the steps of the lecture's Examples 1 and 2 (notebooks 02 and 03), point 1.

Notebook 02 (DLT, Example 1): the 11 DLT parameters of each photo from the interior and exterior
orientation (chapter 4's formulas), then A (4 x 3) and L (4) of point 1's linear system
(:func:`check_dlt_steps`). Notebook 03 (collinearity, Example 2): the parallax initial values
Px, B, Z_A0, X_A0, Y_A0 of point 1, A and L and the estimate of iteration 1, the number of
iterations until the largest change is below the lecture's 0.00001 m, and the final point
(:func:`check_collinearity_steps`).

Every reference is computed inside the check from ``data/lecture5.json`` with photolib
(:func:`~photolib.dlt.dlt_from_orientation`, :func:`~photolib.dlt.dlt_design_matrix`,
:func:`~photolib.parallax.parallax_initial_values`, :func:`~photolib.intersection.collinearity_intersection`);
the typical mistakes are made on purpose (the slide's rounded DLT parameters, the principal point
left out or with the wrong sign, the wrong sign of f, degrees as radians, M^T for M, x' and x''
swapped, the erratum X02 = 2033 m, corrections instead of total coordinates, one iteration only)
and an answer that matches one gets its hint. Each answer is accepted in any array shape holding
the right numbers (a 3 x 4 A is read as A^T; 12 DLT numbers ending in 1 as the 3 x 4 matrix).
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence

import numpy as np

from photolib import (
    PhotolibError,
    collinearity_intersection,
    dlt_design_matrix,
    dlt_from_orientation,
    ground_jacobian,
    inverse_collinearity,
    parallax_initial_values,
    rotation_matrix,
)

from .dlt_collinearity import INTERSECTION_HINTS, INTERSECTION_MISTAKES, points_report
from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
    as_vector,
    coarse_decimals_hint,
    count_feedback,
    fixed_tolerance,
    item_feedback,
    missing,
    same_status,
    unknown_keys,
    wrong_feedback,
)
from .variants import lecture5_exercise

__all__ = [
    "DLT_STEPS_TOLERANCE",
    "COLLINEARITY_STEPS_TOLERANCE",
    "STEP_HINTS",
    "check_dlt_steps",
    "check_collinearity_steps",
]

#: Tolerances of :func:`check_dlt_steps`: DLT parameters relative (7 significant digits), A to 6 decimals, L (mm) to 4.
DLT_STEPS_TOLERANCE = {"dlt1": 1e-6, "dlt2": 1e-6, "A": 1e-6, "L": 1e-4}

#: Tolerances of :func:`check_collinearity_steps` (one unit of the last decimal asked): mm, m, mm/m, iterations.
COLLINEARITY_STEPS_TOLERANCE = {
    "Px": 1e-4,
    "B": 1e-4,
    "Z_A0": 1e-3,
    "X_A0": 1e-3,
    "Y_A0": 1e-3,
    "A1": 1e-6,
    "L1": 1e-4,
    "estimate1": 1e-3,
    "iterations": 0,
    "final": 1e-3,
}

#: The hints of the step exercises beyond :data:`~photolib.workbook.exercises.dlt_collinearity.INTERSECTION_HINTS`.
STEP_HINTS = dict(
    INTERSECTION_HINTS,
    rounded_dlt="these are the slide's rounded DLT parameters: compute L1..L11 from the orientation and keep "
    "full precision (the slide prints 4 decimals, which changes A in the 5th)",
    other_photo="these are the other photo's DLT parameters (photo 1 is the left one, the smaller X0)",
    L_sign="L is the known terms moved to the right-hand side: x - L4 and y - L8, not L4 - x",
    B_3d="B is the horizontal air base sqrt((X01 - X02)^2 + (Y01 - Y02)^2), without the Z difference",
    Z_sign="Z_A0 = (Z01 + Z02)/2 - B f / Px with Px = x' - x'' > 0 here: x' and x'' swapped, or the sign of f?",
    Px_swapped="x' and x'' are swapped: Px = x' - x'' (photo 1 minus photo 2), positive here",
    corrections="the lecture solves A X = L for the total coordinates, with L = obs - F(X0) + A X0: this is a "
    "correction (or its right-hand side obs - F(X0)), not the new estimate",
    slide_iterations="the slide stops after 2 iterations, but iteration 2 still moves the point by more than "
    "0.00001 m: keep iterating until the largest change is below the threshold",
    last_counts="count the last iteration too: the one whose largest change falls below 0.00001 m",
    one_more="the iteration whose largest change falls below 0.00001 m is the last one: do not count another",
    one_iteration_count="one iteration is not enough: iterate until the largest change is below 0.00001 m",
    A_sign="the sign of A: its rows are L1 - L9 x, L2 - L10 x, L3 - L11 x (and L5 - L9 y, ...), the partials of "
    "the collinearity equations as the lecture writes them",
    row_order="the rows are in another order: x', y' of photo 1 first, then x'', y'' of photo 2",
    follows="it follows from your {what}: fix {fix} first",
)

# The slide's printed DLT parameters of Example 1 (rounded, as printed), for recognising them.
_SLIDE_DLT = (
    (0.0930, 0.0101, -0.0045, -105.0332, -0.00999, 0.0930, 0.0038, -75.1536, -0.000032205, 0.000021446, -0.00061413),
    (0.0947, 0.0080, -0.0028, -188.9681, -0.0078, 0.0946, 0.0061, -79.8529, -0.000021819, 0.000038143, -0.00062364),
)

Variant = tuple[str, np.ndarray, np.ndarray]  # (hint key, the mistake's result, elementwise match bound)


# --------------------------------------------------------------------------- answers and grading


def _as_array(value: object, size: int, shape: tuple[int, ...]) -> np.ndarray | None:
    """The answer as ``size`` finite numbers in the reference's order (a transposed matrix is turned back)."""
    if value is None:
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if len(shape) == 2 and arr.shape == shape[::-1] and shape[0] != shape[1]:
        arr = arr.T
    if size == 11 and arr.size == 12 and np.isclose(arr.ravel()[-1], 1.0):
        arr = arr.ravel()[:11]
    return as_vector(arr, size)


def _grade(
    key: str,
    value: object,
    ref: np.ndarray,
    tol: float,
    variants: Sequence[Variant],
    *,
    unit: str,
    relative: bool = False,
    what: str = "",
) -> PointFeedback:
    """One answer against its reference (elementwise within ``tol``, relative to |ref| if ``relative``)."""
    if value is None:
        return missing(key)
    a = _as_array(value, ref.size, ref.shape)
    if a is None:
        return item_feedback(key, "invalid", np.nan, f"the answer must be {ref.size} finite numbers ({what})")
    r = ref.ravel()
    scale = np.abs(r) if relative else 1.0
    d = float(np.max(np.abs(a - r) / scale))
    if d <= tol:
        return item_feedback(key, "correct", d, f"correct (within {tol:g}{' relative' if relative else ' ' + unit})")
    hint = next(
        (STEP_HINTS[h] for h, v, b in variants if v.size == a.size and np.all(np.abs(a - v.ravel()) <= np.ravel(b))),
        None,
    )
    if hint is None:
        hint = _layout_hint(a, ref, tol * (np.abs(r) if relative else 1.0))
    if hint is None and not relative:
        hint = coarse_decimals_hint(a, int(round(-np.log10(tol))))
    return wrong_feedback(key, d, "(relative)" if relative else unit, hint, "check this step against the lecture")


def _layout_hint(a: np.ndarray, ref: np.ndarray, bound: object) -> str | None:
    """The hint for the right numbers in another layout: the rows of a 4-row A or L in another order, A negated."""
    if ref.shape[:1] == (4,):
        for order in ([0, 2, 1, 3], [1, 0, 3, 2], [2, 3, 0, 1]):
            if np.all(np.abs(a - ref[order].ravel()) <= np.ravel(bound)):
                return STEP_HINTS["row_order"]
    if ref.ndim == 2 and np.all(np.abs(a + ref.ravel()) <= np.ravel(bound)):
        return STEP_HINTS["A_sign"]
    return None


def _variant(key: str, value: object, bound: float) -> list[Variant]:
    """A variant (empty when the mistake gives no finite result)."""
    v = np.asarray(value, dtype=float)
    return [(key, v, np.full(v.shape, bound))] if np.all(np.isfinite(v)) else []


def _lecture5(point: str = "1") -> tuple[list, np.ndarray]:
    project = lecture5_exercise()
    photos = [project.photos["1"], project.photos["2"]]
    return photos, np.array([[project.points[point]["1"], project.points[point]["2"]]])


# --------------------------------------------------------------------------- notebook 02: the DLT steps


def _dlt_of(M: np.ndarray, C: np.ndarray, x0: float, y0: float, f: float) -> np.ndarray:
    """L1..L11 of a (possibly deliberately wrong) orientation: rows x0 m3 - f m1, y0 m3 - f m2, m3; scaled to L12 = 1."""
    P = np.vstack([x0 * M[2] - f * M[0], y0 * M[2] - f * M[1], M[2]])
    P = np.column_stack([P, -P @ C])
    return (P / P[2, 3]).ravel()[:11]


def _dlt_mistakes(photo: object, k: int) -> list[tuple[str, np.ndarray]]:
    """The DLT parameters of photo k (0, 1) as the typical mistakes make them."""
    c, M, C = photo.camera, photo.M, np.array(photo.centre, dtype=float)
    x0, y0, f = c.x0, c.y0, c.f
    out = [
        ("radians", _dlt_of(rotation_matrix(*photo.angles_deg, unit="rad"), C, x0, y0, f)),
        ("transposed", _dlt_of(M.T, C, x0, y0, f)),
        ("pp_missing", _dlt_of(M, C, 0.0, 0.0, f)),
        ("pp_sign", _dlt_of(M, C, -x0, -y0, f)),
        ("f_sign", _dlt_of(M, C, x0, y0, -f)),
        ("f_metres", _dlt_of(M, C, x0, y0, f / 1000)),
    ]
    if k == 1:
        out.append(("erratum", _dlt_of(M, np.array([2033.0, C[1], C[2]]), x0, y0, f)))
    return out


def _rounded(L: np.ndarray) -> np.ndarray:
    """L1..L8 to 4 decimals, L9..L11 to 5 significant digits (how the slide prints them)."""
    return np.concatenate([np.round(L[:8], 4), [float(f"{v:.5g}") for v in L[8:]]])


def _rounding_bound(L: np.ndarray) -> np.ndarray:
    """How far the slide's printing may move each parameter (half a unit of its last printed digit, and a bit)."""
    return np.concatenate([np.full(8, 5.01e-5), 5.01e-5 * np.abs(L[8:])])


def _dlt_param_variants(refs: list[np.ndarray], photos: list, k: int, tol: float) -> list[Variant]:
    slide = np.array(_SLIDE_DLT[k])
    out: list[Variant] = [("rounded_dlt", refs[k], _rounding_bound(refs[k])), ("rounded_dlt", slide, 1e-7 * abs(slide))]
    out += [("other_photo", refs[1 - k], tol * np.abs(refs[1 - k]))]
    out += [(h, v, tol * np.abs(v)) for h, v in _dlt_mistakes(photos[k], k)]
    return out


def _system_variants(refs: list[np.ndarray], photos: list, xy: np.ndarray, tols: Mapping) -> dict[str, list[Variant]]:
    """The A and L of point 1 as the typical mistakes make them: {"A": [...], "L": [...]}."""
    rounded, slide = [_rounded(r) for r in refs], [np.array(s) for s in _SLIDE_DLT]
    made: list[tuple[str, list, np.ndarray]] = [
        ("rounded_dlt", Ls, xy) for Ls in (rounded, slide, [rounded[0], refs[1]], [refs[0], rounded[1]])
    ]
    made += [("rounded_dlt", [slide[0], refs[1]], xy), ("rounded_dlt", [refs[0], slide[1]], xy)]
    made += [
        ("swapped", refs, xy[:, ::-1]),
        ("image_xy_swapped", refs, xy[..., ::-1]),
    ]
    m0, m1 = dict(_dlt_mistakes(photos[0], 0)), dict(_dlt_mistakes(photos[1], 1))
    made += [(h, [m0.get(h, refs[0]), m1[h]], xy) for h in m1]
    out: dict[str, list[Variant]] = {"A": [], "L": []}
    for hint, Ls, pts in made:
        A, L = dlt_design_matrix([np.append(v, 1.0).reshape(3, 4) for v in Ls], pts)
        out["A"] += _variant(hint, A[0], tols["A"])
        out["L"] += _variant(hint, L[0], tols["L"])
    A, L = dlt_design_matrix([np.append(v, 1.0).reshape(3, 4) for v in refs], xy)
    out["L"] += _variant("L_sign", -L[0], tols["L"])
    return out


@fixed_tolerance
def check_dlt_steps(answers: dict | None, tolerance: Mapping[str, float] | None = None) -> ItemizedReport:
    """Self-check of notebook 02's steps of Example 1: the DLT parameters of both photos, A and L of point 1.

    Parameters
    ----------
    answers : dict
        ``"dlt1"``, ``"dlt2"``: L1..L11 of photo 1 and photo 2 (11 numbers, or the 3 x 4 matrix
        [[L1..L4], [L5..L8], [L9, L10, L11, 1]]); ``"A"``: the 4 x 3 design matrix of point 1
        (rows x', y', x'', y''); ``"L"``: its 4 right-hand sides x' - L4', y' - L8', x'' - L4'', y'' - L8'', mm.
    tolerance : dict, optional
        Overrides of :data:`DLT_STEPS_TOLERANCE` (DLT parameters relative; A absolute; L in mm).

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_dlt_steps({}).attempted
    False
    """
    tol = dict(DLT_STEPS_TOLERANCE, **(tolerance or {}))
    title = "exercise 5.1, the steps of Example 1 (DLT)"
    keys = ("dlt1", "dlt2", "A", "L")
    labels = {"dlt1": "DLT parameters of photo 1", "dlt2": "DLT parameters of photo 2", "A": "A (4 x 3)", "L": "L (4)"}
    answers = answer_dict(answers)
    if answers is None:
        return ItemizedReport(title, same_status(keys, "invalid", "answers must be a dict"), labels)
    photos, xy = _lecture5()
    refs = [np.array(dlt_from_orientation(p).L) for p in photos]
    A, L = dlt_design_matrix([dlt_from_orientation(p) for p in photos], xy)
    system = _system_variants(refs, photos, xy, tol)
    items = [
        _grade(f"dlt{k + 1}", answers.get(f"dlt{k + 1}"), refs[k], tol[f"dlt{k + 1}"],
               _dlt_param_variants(refs, photos, k, tol[f"dlt{k + 1}"]), unit="", relative=True, what="L1..L11")
        for k in range(2)
    ]  # fmt: skip
    items.append(_grade("A", answers.get("A"), A[0], tol["A"], system["A"], unit="mm/m", what="4 x 3"))
    items.append(_grade("L", answers.get("L"), L[0], tol["L"], system["L"], unit="mm", what="4 values, mm"))
    return ItemizedReport(title, items, labels, unknown=unknown_keys(answers, keys))


# --------------------------------------------------------------------------- notebook 03: the collinearity steps


def _initial_variants(photos: list, xy: np.ndarray, ref_Z: float, tols: Mapping) -> dict[str, list[Variant]]:
    """Px, B, Z_A0, X_A0, Y_A0 as the typical mistakes make them."""
    p1, p2 = photos
    Px = xy[0, 0, 0] - xy[0, 1, 0]
    B = float(np.hypot(p1.X0 - p2.X0, p1.Y0 - p2.Y0))
    out: dict[str, list[Variant]] = {k: [] for k in ("Px", "B", "Z_A0", "X_A0", "Y_A0")}
    out["Px"] += _variant("Px_swapped", -Px, tols["Px"]) + _variant("xy_metres", Px / 1000, tols["Px"] / 1000)
    out["B"] += _variant("erratum", np.hypot(p1.X0 - 2033.0, p1.Y0 - p2.Y0), tols["B"])
    out["B"] += _variant("B_3d", np.sqrt(B**2 + (p1.Z0 - p2.Z0) ** 2), tols["B"])
    mean, f = (p1.Z0 + p2.Z0) / 2, p1.camera.f
    out["Z_A0"] += _variant("Z_sign", mean + B * f / Px, tols["Z_A0"])
    for hint, make in INTERSECTION_MISTAKES:
        ph, pts = make(photos, xy)
        for gk in _mistaken_initial_values(ph, pts, ref_Z):
            out["X_A0"] += _variant(hint, gk[0], tols["X_A0"])
            out["Y_A0"] += _variant(hint, gk[1], tols["Y_A0"])
            out["Z_A0"] += _variant(hint, gk[2], tols["Z_A0"]) if hint != "swapped" else []
    return out


def _mistaken_initial_values(photos: list, xy: np.ndarray, ref_Z: float) -> list[np.ndarray]:
    """Point 1's initial values (X, Y, Z) from mistaken inputs: by the parallax, and at the right Z (those that exist)."""
    out = []
    for how in (
        lambda: parallax_initial_values(photos[0], photos[1], xy[:, 0], xy[:, 1]).ground[0],
        lambda: inverse_collinearity(photos[0], xy[0, 0], ref_Z),
    ):
        try:
            with np.errstate(all="ignore"):
                out.append(how())
        except (PhotolibError, AttributeError, TypeError, ValueError):
            continue
    return out


def _iteration_variants(photos: list, xy: np.ndarray, first: object, tols: Mapping) -> dict[str, list[Variant]]:
    """A, L and the estimate of iteration 1 as the typical mistakes make them (and corrections for totals)."""
    out: dict[str, list[Variant]] = {"A1": [], "L1": [], "estimate1": []}
    for hint, make in INTERSECTION_MISTAKES:
        try:
            with np.errstate(all="ignore"):
                step = collinearity_intersection(*make(photos, xy), errors="flag", history=True, check_behind=False)
                step = step.history[0]
        except (PhotolibError, AttributeError, TypeError, ValueError, IndexError):
            continue
        out["A1"] += _variant(hint, step.A[0], tols["A1"])
        out["L1"] += _variant(hint, step.L[0], tols["L1"])
        out["estimate1"] += _variant(hint, step.estimate[0], tols["estimate1"])
    out["L1"] += _variant("corrections", first.misclosure[0], tols["L1"])
    out["estimate1"] += _variant("corrections", first.change[0], tols["estimate1"])
    return out


def _iterations_item(value: object, n: int) -> PointFeedback:
    """The number of iterations (an integer) against n."""
    if value is None:
        return missing("iterations")
    v = as_vector(value, 1)
    if v is None or v[0] != round(v[0]) or v[0] < 1:
        return item_feedback("iterations", "invalid", np.nan, "the answer must be a whole number of iterations >= 1")
    k = int(v[0])
    if k == n:
        return item_feedback("iterations", "correct", 0.0, "correct")
    hints = {1: "one_iteration_count", 2: "slide_iterations", n - 1: "last_counts", n + 1: "one_more"}
    hint = STEP_HINTS[hints[k]] if k in hints else None
    return count_feedback("iterations", hint, "count the iterations of your loop")


def _final_item(value: object, tol: float) -> PointFeedback:
    """The final point 1, graded as exercise 5.2 grades a point (with its hints)."""
    entry = points_report({"1": value}, "collinearity", points=("1",), tolerance=tol).points[0]
    return PointFeedback("final", entry.status, entry.distance, entry.message)


@fixed_tolerance
def check_collinearity_steps(answers: dict | None, tolerance: Mapping[str, float] | None = None) -> ItemizedReport:
    """Self-check of notebook 03's steps of Example 2 for point 1: initial values, iteration 1, iterations, result.

    Parameters
    ----------
    answers : dict
        ``"Px"`` (mm), ``"B"`` (m), ``"Z_A0"``, ``"X_A0"``, ``"Y_A0"`` (m): the parallax initial values;
        ``"A1"`` (4 x 3, mm/m), ``"L1"`` (4, mm), ``"estimate1"`` ((X, Y, Z), m): iteration 1 of the
        lecture's system (total coordinates); ``"iterations"``: how many iterations until the largest
        change is below 0.00001 m; ``"final"``: the converged (X, Y, Z), m.
    tolerance : dict, optional
        Overrides of :data:`COLLINEARITY_STEPS_TOLERANCE`.

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_collinearity_steps({}).attempted
    False
    """
    tol = dict(COLLINEARITY_STEPS_TOLERANCE, **(tolerance or {}))
    title = "exercise 5.2, the steps of Example 2 (collinearity, point 1)"
    keys = tuple(COLLINEARITY_STEPS_TOLERANCE)
    answers = answer_dict(answers)
    if answers is None:
        return ItemizedReport(title, same_status(keys, "invalid", "answers must be a dict"))
    photos, xy = _lecture5()
    iv = parallax_initial_values(photos[0], photos[1], xy[:, 0], xy[:, 1])
    result = collinearity_intersection(photos, xy, history=True)
    first = result.history[0]
    refs = {
        "Px": iv.Px[0], "B": iv.B, "Z_A0": iv.Z[0], "X_A0": iv.ground[0, 0], "Y_A0": iv.ground[0, 1],
        "A1": first.A[0], "L1": first.L[0], "estimate1": first.estimate[0],
    }  # fmt: skip
    variants = _initial_variants(photos, xy, float(iv.Z[0]), tol) | _iteration_variants(photos, xy, first, tol)
    units = {"Px": "mm", "B": "m", "Z_A0": "m", "X_A0": "m", "Y_A0": "m", "A1": "mm/m", "L1": "mm", "estimate1": "m"}
    items = [
        _grade(k, answers.get(k), np.atleast_1d(np.asarray(refs[k], dtype=float)), tol[k], variants[k], unit=units[k])
        for k in units
    ]
    items = _follows_from_own(dict(zip(units, items)), answers, photos, xy, tol, units)
    items.append(_iterations_item(answers.get("iterations"), len(result.history)))
    items.append(_final_item(answers.get("final"), tol["final"]))
    return ItemizedReport(title, items, unknown=unknown_keys(answers, keys), guessable={"iterations": ("final",)})


def _own(answers: Mapping, key: str, size: int) -> np.ndarray | None:
    return _as_array(answers.get(key), size, (4, 3) if size == 12 else (size,))


def _own_expected(answers: Mapping, photos: list, xy: np.ndarray) -> dict[str, tuple[np.ndarray, list[str]]]:
    """What each step gives from the student's own earlier answers: key -> (value, the answers it follows from)."""
    p1, p2 = photos
    f, out = p1.camera.f, {}
    Px, B, Z = _own(answers, "Px", 1), _own(answers, "B", 1), _own(answers, "Z_A0", 1)
    if Px is not None and B is not None and Px[0] != 0:
        out["Z_A0"] = (np.array([(p1.Z0 + p2.Z0) / 2 - B[0] * f / Px[0]]), ["Px", "B"])
    if Z is not None:
        with contextlib.suppress(PhotolibError, ValueError):
            g = np.ravel(np.asarray(inverse_collinearity(p1, xy[0, 0], float(Z[0])), dtype=float))
            out["X_A0"], out["Y_A0"] = (g[:1], ["Z_A0"]), (g[1:2], ["Z_A0"])
    X0 = [_own(answers, k, 1) for k in ("X_A0", "Y_A0", "Z_A0")]
    if all(v is not None for v in X0):
        start = np.concatenate(X0)
        parts = [ground_jacobian(ph, start, check=False) for ph in photos]
        A = np.concatenate([J for _, J in parts])
        L = xy[0].ravel() - np.concatenate([F for F, _ in parts]) + A @ start
        out["A1"], out["L1"] = (A.ravel(), ["X_A0", "Y_A0", "Z_A0"]), (L, ["X_A0", "Y_A0", "Z_A0"])
    A1, L1 = _own(answers, "A1", 12), _own(answers, "L1", 4)
    if A1 is not None and L1 is not None:
        with contextlib.suppress(np.linalg.LinAlgError):
            out["estimate1"] = (np.linalg.lstsq(A1.reshape(4, 3), L1, rcond=None)[0], ["A1", "L1"])
    return out


def _follows_from_own(
    items: dict[str, PointFeedback], answers: Mapping, photos: list, xy: np.ndarray, tol: Mapping, units: Mapping
) -> list[PointFeedback]:
    """The items, a wrong one that follows correctly from the student's own wrong earlier answers saying so."""
    for key, (value, sources) in _own_expected(answers, photos, xy).items():
        wrong = [k for k in sources if items[k].status == "wrong"]
        a = _own(answers, key, value.size)
        if items[key].status != "wrong" or not wrong or a is None or "hint:" in items[key].message:
            continue  # a mistake recognised on its own says more than where it came from
        if np.all(np.abs(a - value.ravel()) <= tol[key]):
            what = ", ".join(wrong)
            hint = STEP_HINTS["follows"].format(what=what, fix="it" if len(wrong) == 1 else "them")
            items[key] = wrong_feedback(key, items[key].distance, units[key], hint, "")
    return list(items.values())
