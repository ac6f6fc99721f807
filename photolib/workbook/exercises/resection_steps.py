"""The steps of notebook 08's space resection exercise: photo coordinates, initial values, iteration 1, the count.

:func:`check_resection_steps` grades the lecture's steps of a space resection of photo "2" (the data of
:func:`~photolib.workbook.exercises.resection.resection_exercise_data`), written with numpy: the photo
coordinates (mm) of the measured pixel positions, the initial values of the 2D similarity start
(omega = phi = 0), the design matrix A (2n x 6), the misclosures L (2n), the normal matrix N = A^T A and
the corrections of iteration 1, and the number of iterations. The final orientation is graded by
:func:`~photolib.workbook.exercises.resection.check_exercise_resection`.

Every reference is computed inside the check from the exercise data with photolib
(:meth:`~photolib.sensor.Sensor.pixel_to_photo`, :func:`~photolib.resection.similarity_initial_values`,
:func:`~photolib.resection.space_resection` with its history). A wrong answer that is what the step gives
from the student's own (wrong) earlier answers "follows from your ..."; one that matches a typical mistake
gets its hint: the pixel convention (half a pixel off, y not flipped, rows and columns swapped, pixels not
mm, measuring order), kappa's sign, Z0 without the mean height, A's columns in another order, degrees in the
sines, L as computed - observed, N = A A^T, corrections with the wrong sign, one iteration only.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np

from photolib import Camera, Photo, PhotolibError, eop_jacobian, similarity_initial_values, space_resection

from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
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
from .resection import RESECTION_EXERCISE_PHOTO, RESECTION_HINTS, resection_exercise_data, resection_variants

__all__ = ["RESECTION_STEPS_TOLERANCE", "RESECTION_STEPS_THRESHOLDS", "RESECTION_STEP_HINTS", "check_resection_steps"]

#: Tolerances of :func:`check_resection_steps`, elementwise; a pair is (angles, centre): xy mm; initial values deg, m;
#: A mm/rad, mm/m (its angle and centre columns); L mm; N relative to sqrt(N_ii N_jj); corrections rad, m.
RESECTION_STEPS_TOLERANCE = {
    "xy": 1e-4,
    "initial": (1e-4, 1e-3),
    "A1": (1e-4, 1e-7),
    "L1": 1e-4,
    "N1": 1e-6,
    "corrections1": (1e-6, 1e-3),
    "iterations": 0,
}

#: The convergence test the exercise states: every angle correction below 1e-8 rad and every centre
#: correction below 1e-5 m (those of :func:`~photolib.resection.space_resection`); the last iteration counts.
RESECTION_STEPS_THRESHOLDS = {"angle_rad": 1e-8, "centre_m": 1e-5}

#: The hints of the steps beyond :data:`~photolib.workbook.exercises.resection.RESECTION_HINTS`.
RESECTION_STEP_HINTS = {
    "kappa_sign": "kappa has the wrong sign: it turns the image vectors onto the ground, "
    "X - X0 = s [(x - x0) cos kappa - (y - y0) sin kappa], Y - Y0 = s [(x - x0) sin kappa + (y - y0) cos kappa]",
    "mean_height": "Z0 = s f + the mean height of the GCPs: s f is the height of the camera above the GCPs, not above Z = 0",
    "columns": "the columns of A are in another order than the task's (omega, phi, kappa, X0, Y0, Z0): "
    "keep that order (it is the order of the corrections too)",
    "rows": "the rows of A and L go x, y of the first GCP, x, y of the second, ... (GCPs in the order of ex.control)",
    "per_degree": "A's angle columns are per radian (mm/rad), not per degree",
    "L_sign": "L is observed - computed (the measured x, y minus F, G at the initial values), not computed - observed",
    "AAT": "the normal matrix is N = A^T A (6 x 6), not A A^T (2n x 2n)",
    "correction_sign": "the corrections have the wrong sign: with L = observed - computed, delta = N^-1 A^T L is "
    "added (p1 = p0 + delta); is your L computed - observed, or do you subtract delta?",
    "correction_degrees": "the angle corrections are in radians (A's angle columns are per radian): do not convert them",
    "one_iteration": "one iteration is not enough: linearise again at the new estimate and repeat until every "
    "correction is below the thresholds (1e-8 rad, 1e-5 m)",
    "last_counts": "count the last iteration too: the one whose corrections fall below the thresholds",
    "one_more": "the iteration whose corrections fall below the thresholds is the last one: do not count another",
    "diverged": "so many iterations mean the loop did not converge: add the corrections (p1 = p0 + delta, "
    "delta = N^-1 A^T L, L = observed - computed), with the angles in radians",
}

_PARAMS = ("omega", "phi", "kappa", "X0", "Y0", "Z0")
_STEPS = ("xy", "initial", "A1", "L1", "N1", "corrections1")
_LABELS = {
    "xy": "xy (n x 2, mm)",
    "initial": "initial values",
    "A1": "A of iteration 1 (2n x 6)",
    "L1": "L of iteration 1 (2n)",
    "N1": "N = A^T A of iteration 1",
    "corrections1": "corrections of iteration 1",
    "iterations": "number of iterations",
}
# the earlier answers each step is computed from
_UPSTREAM = {
    "initial": ("xy",),
    "A1": ("initial",),
    "L1": ("xy", "initial"),
    "N1": ("A1",),
    "corrections1": ("A1", "L1"),
}

Variant = tuple[str, np.ndarray]  # (hint text, what the mistake gives)


# --------------------------------------------------------------------------- the steps, from any data


def _as_rad(initial: np.ndarray) -> np.ndarray:
    """Initial values as an answer gives them (deg, m) -> the parameters (rad, m)."""
    return np.concatenate([np.radians(initial[:3]), initial[3:]])


def _similarity(camera: Camera, xy: np.ndarray, ground: np.ndarray) -> np.ndarray | None:
    """The similarity start (deg, m) of these data, or None when there is none."""
    try:
        with np.errstate(all="ignore"):
            p = similarity_initial_values(camera, xy, ground).parameters
    except (PhotolibError, ValueError):
        return None
    return np.concatenate([np.degrees(p[:3]), p[3:]])


def _system(camera: Camera, ground: np.ndarray, xy: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A (2n x 6: omega, phi, kappa per rad, X0, Y0, Z0 per m) and L = observed - computed (2n, mm) at p (rad, m)."""
    with np.errstate(all="ignore"):
        F, J = eop_jacobian(Photo(camera, *p, unit="rad"), ground, check=False)
    return J.reshape(-1, 6), (xy - F).ravel()


def _solve(N: np.ndarray, b: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(N, b)
    except np.linalg.LinAlgError:
        return np.full(len(b), np.nan)


def _chain(camera: Camera, ground: np.ndarray, xy: np.ndarray, p: np.ndarray | None = None) -> dict:
    """Every step from these data (p: the parameters to linearise at, rad; default the similarity start)."""
    initial = _similarity(camera, xy, ground)
    if p is None and initial is None:
        return {"xy": xy}
    A, L = _system(camera, ground, xy, _as_rad(initial) if p is None else p)
    return {"xy": xy, "initial": initial, "A1": A, "L1": L, "N1": A.T @ A, "corrections1": _solve(A.T @ A, A.T @ L)}


# --------------------------------------------------------------------------- references and mistakes


def _exercise() -> tuple[Camera, list[str], np.ndarray, np.ndarray, dict]:
    """Camera, GCP ids, ground (n, 3), xy (n, 2) mm by id, and the format fields of the hints."""
    ex = resection_exercise_data()
    ids = list(ex.control)
    pixels = np.array([ex.measurements[i] for i in ids])
    xy = np.column_stack(ex.sensor.pixel_to_photo(pixels[:, 0], pixels[:, 1]))
    fields = dict(p=ex.sensor.pixel_size, x0=ex.camera.x0, y0=ex.camera.y0, n=len(ids))
    return ex.camera, ids, np.array([ex.control[i] for i in ids]), xy, fields


def _tolerances(tol: Mapping, refs: dict) -> dict[str, np.ndarray]:
    """Elementwise tolerances, shaped like the references (N relative to sqrt(N_ii N_jj))."""
    pair = {k: np.repeat(tol[k], 3) for k in ("initial", "A1", "corrections1")}
    d = np.sqrt(np.abs(np.diag(refs["N1"])))
    return {
        "xy": np.full(refs["xy"].shape, float(tol["xy"])),
        "initial": pair["initial"],
        "A1": np.broadcast_to(pair["A1"], refs["A1"].shape),
        "L1": np.full(refs["L1"].shape, float(tol["L1"])),
        "N1": float(tol["N1"]) * np.outer(d, d),
        "corrections1": pair["corrections1"],
    }


def _variants(camera: Camera, ground: np.ndarray, xy: np.ndarray, refs: dict, fields: dict) -> dict[str, list[Variant]]:
    """Every step as the typical mistakes make it: {key: [(hint, value), ...]}."""
    out: dict[str, list[Variant]] = {k: [] for k in _STEPS}
    for key, cam, xy_v, g_v in resection_variants():
        if key != "right" and not key.startswith("without"):
            for k, v in _chain(cam, g_v, xy_v).items():
                out[k].append((RESECTION_HINTS[key].format(**fields), v))
    p0, initial = _as_rad(refs["initial"]), refs["initial"]
    in_degrees = np.concatenate([initial[:3], p0[3:]])  # the angles in degrees taken as radians
    for k, v in _chain(camera, ground, xy, in_degrees).items():
        if k not in ("xy", "initial"):
            out[k].append((RADIANS_HINT, v))
    hints = RESECTION_STEP_HINTS
    z = np.array([0.0, 0.0, 0.0, 0.0, 0.0, ground[:, 2].mean()])
    out["initial"] += [(hints["kappa_sign"], initial * [1, 1, -1, 1, 1, 1]), (hints["mean_height"], initial - z)]
    out["initial"].append((RESECTION_HINTS["radians"], np.concatenate([p0[:3], initial[3:]])))
    A, L = refs["A1"], refs["L1"]
    by_axis = np.r_[0 : len(L) : 2, 1 : len(L) : 2]  # all x rows, then all y rows
    out["A1"] += [(hints["per_degree"], A * np.repeat([np.pi / 180, 1.0], 3)), (hints["rows"], A[by_axis])]
    out["L1"] += [(hints["L_sign"], -L), (hints["rows"], L[by_axis])]
    out["N1"].append((hints["AAT"], A @ A.T))
    d = refs["corrections1"]
    out["corrections1"] += [
        (hints["correction_sign"], -d),
        (hints["correction_degrees"], np.r_[np.degrees(d[:3]), d[3:]]),
    ]
    out["corrections1"].append((hints["columns"], np.r_[d[3:], d[:3]]))
    return out


# --------------------------------------------------------------------------- grading one step


def _shaped(value: object, shape: tuple[int, ...]) -> np.ndarray | None:
    """The answer's numbers (finite floats, flattened in the reference's order; a transposed matrix turned back)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if len(shape) == 2 and a.shape == shape[::-1] and shape[0] != shape[1]:
        a = a.T
    return a.ravel() if np.all(np.isfinite(a)) else None


def _difference(key: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| elementwise (the angles of the initial values compared modulo 360 deg)."""
    d = a - np.ravel(b)
    if key == "initial":
        d[:3] = (d[:3] + 180.0) % 360.0 - 180.0
    return np.abs(d)


def _matches(key: str, a: np.ndarray, v: np.ndarray, tol: np.ndarray) -> bool:
    """Whether ``a`` is ``v`` within ``tol`` (for a value of another size than the step's: 1e-6 of its largest)."""
    if v.size != a.size:
        return False
    t = tol.ravel() if tol.size == v.size else 1e-6 * np.abs(v).max()
    return bool(np.all(_difference(key, a, v) <= t))


def _permuted_columns(a: np.ndarray, ref: np.ndarray, tol: np.ndarray) -> bool:
    """Whether A (flattened) is the reference's columns in another order."""
    cols, refcols, t = a.reshape(ref.shape).T, ref.T, tol.reshape(ref.shape).T
    for perm in itertools.permutations(range(ref.shape[1])):
        if perm != tuple(range(ref.shape[1])) and all(
            np.all(np.abs(c - refcols[j]) <= t[j]) for c, j in zip(cols, perm)
        ):
            return True
    return False


def _where(key: str, k: int, ids: Sequence[str], shape: tuple[int, ...]) -> tuple[str, str]:
    """(unit, name) of the element k of a step."""
    if key == "xy":
        return "mm", f"{'xy'[k % 2]} of {ids[k // 2]}"
    if key in ("initial", "corrections1"):
        return ("deg" if key == "initial" else "rad") if k < 3 else "m", _PARAMS[k]
    if key == "L1":
        return "mm", f"{'xy'[k % 2]} of {ids[k // 2]}"
    r, c = divmod(k, shape[1])
    if key == "N1":
        return "(relative)", f"N[{_PARAMS[r]}, {_PARAMS[c]}]"
    return "mm/rad" if c < 3 else "mm/m", f"row {'xy'[r % 2]} of {ids[r // 2]}, column {_PARAMS[c]}"


def _follows(key: str, upstream: Sequence[str], distance: float, unit: str) -> PointFeedback:
    names = " and ".join([", ".join(upstream[:-1]), upstream[-1]] if len(upstream) > 1 else upstream)
    one = len(upstream) == 1
    text = f"follows from your {names}, which {'is' if one else 'are'} wrong: this step is right for "
    return wrong_feedback(key, distance, unit, None, text + f"{'it' if one else 'them'}; correct {names} first")


def _grade(
    key: str, value: object, ref: np.ndarray, tol: np.ndarray, ctx: dict
) -> tuple[PointFeedback, np.ndarray | None]:
    """One step against its reference, then against what the student's earlier answers give, then the mistakes."""
    if value is None:
        return missing(key), None
    a, tol = _shaped(value, ref.shape), tol.ravel()
    if a is None or a.size != ref.size:
        hint = None if a is None else next((h for h, v in ctx["variants"][key] if _matches(key, a, v, tol)), None)
        if hint is not None:
            return item_feedback(key, "wrong", np.nan, f"wrong -- hint: {hint}"), None
        return item_feedback(
            key, "invalid", np.nan, f"the answer must be {ref.size} finite numbers ({_LABELS[key]})"
        ), None
    d = _difference(key, a, ref)
    worst = int(np.argmax(d / tol))
    unit, name = _where(key, worst, ctx["ids"], ref.shape)
    scale = np.sqrt(np.outer(np.diag(ref), np.diag(ref))).ravel()[worst] if key == "N1" else 1.0
    distance, unit = float(d[worst] / scale), f"{unit} (most in {name})"
    if np.all(d <= tol):
        return item_feedback(key, "correct", distance, f"correct (within {ctx['tol_text'][key]})"), a
    for upstream, v in _own(key, ctx):
        if _matches(key, a, v, tol):
            wrong = [u for u in upstream if ctx["status"].get(u) == "wrong"]
            if wrong:
                return _follows(key, wrong, distance, unit), a
            text = f"correct (within {ctx['tol_text'][key]} of what your {' and '.join(upstream)} give)"
            return item_feedback(key, "correct", distance, text), a
    hint = next((h for h, v in ctx["variants"][key] if _matches(key, a, v, tol)), None)
    if key == "A1" and hint is None and _permuted_columns(a, ref, tol):
        hint = RESECTION_STEP_HINTS["columns"]
    return wrong_feedback(key, distance, unit, hint, "check this step against the task"), a


def _own(key: str, ctx: dict) -> list[tuple[tuple[str, ...], np.ndarray]]:
    """What the step gives from the student's own earlier answers (the reference for those not given).

    Returns (the earlier answers given, the value) pairs; none when no earlier answer was given.
    """
    given, refs, camera, ground = ctx["given"], ctx["refs"], ctx["camera"], ctx["ground"]
    mine = {k: refs[k] if given.get(k) is None else given[k].reshape(refs[k].shape) for k in _STEPS}

    def used(*names: str) -> tuple[str, ...]:
        return tuple(k for k in names if given.get(k) is not None)

    if key == "initial":
        v = _similarity(camera, mine["xy"], ground)
        out = [] if v is None else [(used("xy"), v)]
    elif key in ("A1", "L1"):
        A, L = _system(camera, ground, mine["xy"], _as_rad(mine["initial"]))
        out = [(used(*_UPSTREAM[key]), A if key == "A1" else L)]
    elif key == "N1":
        out = [(used("A1"), mine["A1"].T @ mine["A1"])]
    else:
        A, L, N = mine["A1"], mine["L1"], mine["N1"]
        out = [(used("N1", "A1", "L1"), _solve(N, A.T @ L)), (used("A1", "L1"), _solve(A.T @ A, A.T @ L))]
    return [(u, v) for u, v in out if u]


# --------------------------------------------------------------------------- the number of iterations and the check


def _iterations_item(value: object, n: int) -> PointFeedback:
    """The number of iterations (a whole number >= 1) against n, with the hint of a miscount."""
    whole = "the answer must be a whole number of iterations >= 1"
    k, done = grade_number("iterations", value, n, 0, invalid=whole, correct="correct")
    if done is not None:
        return done
    if k != round(k) or k < 1:
        return item_feedback("iterations", "invalid", np.nan, whole)
    named = {1: "one_iteration", n - 1: "last_counts", n + 1: "one_more"}
    hint = "diverged" if k >= 3 * n else named.get(int(k))
    return count_feedback("iterations", hint and RESECTION_STEP_HINTS[hint], "count the iterations of your loop")


def _tolerance_texts(tol: Mapping) -> dict[str, str]:
    return {
        "xy": f"{tol['xy']:g} mm",
        "initial": f"{tol['initial'][0]:g} deg, {tol['initial'][1]:g} m",
        "A1": f"{tol['A1'][0]:g} mm/rad, {tol['A1'][1]:g} mm/m",
        "L1": f"{tol['L1']:g} mm",
        "N1": f"{tol['N1']:g} relative",
        "corrections1": f"{tol['corrections1'][0]:g} rad, {tol['corrections1'][1]:g} m",
    }


@fixed_tolerance
def check_resection_steps(answers: dict | None, tolerance: Mapping[str, object] | None = None) -> ItemizedReport:
    """Self-check of the steps of notebook 08's space resection exercise (photo "2", the similarity start).

    Parameters
    ----------
    answers : dict
        ``"xy"``: the photo coordinates of the measurements, mm, one (x, y) per GCP in the order of
        ``ex.control`` (n x 2); ``"initial"``: omega, phi, kappa (deg), X0, Y0, Z0 (m) of the 2D similarity
        start; ``"A1"``: the design matrix of iteration 1 (2n x 6, rows x, y of each GCP, columns omega, phi,
        kappa per rad, X0, Y0, Z0 per m), ``"L1"``: observed - computed (2n, mm), ``"N1"``: A^T A (6 x 6),
        ``"corrections1"``: N^-1 A^T L (rad, m); ``"iterations"``: until every correction is below
        :data:`RESECTION_STEPS_THRESHOLDS`, the last one included. Any array shape holding the numbers.
    tolerance : dict, optional
        Overrides of :data:`RESECTION_STEPS_TOLERANCE`.

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_resection_steps({}).attempted
    False
    >>> check_resection_steps({"iterations": 1})["iterations"].message.startswith("wrong")
    True
    """
    tol = dict(RESECTION_STEPS_TOLERANCE, **(tolerance or {}))
    title = f"space resection exercise, the steps (photo {RESECTION_EXERCISE_PHOTO} of the scene)"
    keys = (*_STEPS, "iterations")
    answers = answer_dict(answers)
    if answers is None:
        return ItemizedReport(title, same_status(keys, "invalid", "answers must be a dict"), _LABELS)
    camera, ids, ground, xy, fields = _exercise()
    # the references: photolib's resection from the similarity start (its first iteration and its count)
    t = RESECTION_STEPS_THRESHOLDS
    r = space_resection(camera, xy, ground, ids=ids, initial="similarity", tol=t["centre_m"], tol_angle=t["angle_rad"])
    first = r.history[0]
    refs = {"xy": xy, "initial": np.r_[np.degrees(r.initial[:3]), r.initial[3:]], "A1": first.A, "L1": first.l}
    refs |= {"N1": first.A.T @ first.A, "corrections1": first.correction}
    tols = _tolerances(tol, refs)
    ctx = dict(camera=camera, ids=ids, ground=ground, refs=refs, given={}, status={}, tol_text=_tolerance_texts(tol))
    ctx["variants"] = _variants(camera, ground, xy, refs, fields)
    items = []
    for key in _STEPS:
        entry, ctx["given"][key] = _grade(key, answers.get(key), refs[key], tols[key], ctx)
        ctx["status"][key] = entry.status
        items.append(entry)
    items.append(_iterations_item(answers.get("iterations"), r.iterations))
    return ItemizedReport(
        title,
        items,
        _LABELS,
        unknown=unknown_keys(answers, keys),
        guessable={"iterations": ("initial", "corrections1")},
    )
