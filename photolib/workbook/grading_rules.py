"""The grade command's rules beyond the checks: which cells are the student's, the functions they used, errors.

- :func:`grading_plan`: the student's cells of a submitted notebook -- its solution cells, and every
  code cell that is not the lesson's own (added or changed by the student) -- each with the exercise of
  the next check cell, and the answer variables to read right after each check cell (where nbgrader
  scores them).
- :func:`functions_rows`: the "functions used" row (0 of 0) of each exercise whose cells ran a
  function its task does not allow (:data:`NOT_ALLOWED`), from the runtime trace
  (:mod:`~photolib.workbook.grading_trace`), or whose trace was switched off.
- :func:`error_note`: the policy both graders share for errors: a cell that raises costs the exercises
  that depend on it, not the rest of the notebook; an item it cost says ``error in cell N: ...``.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Mapping
from typing import Any

from .grading_kernel import Plan, Run
from .grading_trace import attributes_used, cell_plan, forbidden_used
from .student_copies import NOTEBOOK_DIR, is_solution_cell, student_copy

__all__ = ["NOT_ALLOWED", "CHECK_CELLS", "lesson_sources", "grading_plan", "functions_rows", "error_note"]

#: Per solution cell (nbgrader grade_id): the exercise and the photolib functions its task does not allow
#: (found by the runtime trace, :mod:`~photolib.workbook.grading_trace`). A name with a leading dot is a
#: method or attribute (``.photo_to_pixel``, ``photo1.M``); ``derive`` stands for that whole module.
NOT_ALLOWED: dict[str, tuple[str, tuple[str, ...]]] = {
    "ex1_rotation_solution": (
        "rotation-steps",
        ("rotation_matrix", "R1", "R2", "R3", ".M", ".R", "derive", "collinearity", "ground_jacobian"),
    ),
    "ex5_1_solution": ("5.1", ("dlt_intersection", "collinearity_intersection")),
    "ex5_1a_solution": (
        "5.1-steps",
        ("dlt_from_orientation", "dlt_design_matrix", "dlt_intersection", "collinearity_intersection"),
    ),
    "ex5_2_solution": ("5.2", ("collinearity_intersection", "dlt_intersection")),
    "ex5_2a_solution": (
        "5.2-steps",
        (
            "parallax_initial_values",
            "inverse_collinearity",
            "collinearity",
            "collinearity_intersection",
            "ground_jacobian",
            "dlt_intersection",
        ),
    ),
    "ex_multiphoto_solution": (
        "multiphoto",
        (
            "collinearity_intersection",
            "error_ellipsoid",
            "prior_covariance",
            "minimal_detectable_blunder",
            "data_snooping",
            "ransac_resection",
        ),
    ),
    "monoplot_steps_solution": (
        "monoplot-steps",
        ("monoplot_lecture", "monoplot", "monoplot_robust", "inverse_collinearity"),
    ),
    "monoplot_solution": ("monoplot", ("monoplot_lecture", "monoplot", "monoplot_robust", "inverse_collinearity")),
    "image_rectification_solution": (
        "image-rectification",
        (
            "rectification_homography",
            "rectify_image_space",
            ".photo_to_pixel",
            ".pixel_to_photo",
            "resample",
            "keys_weights",
        ),
    ),
    "ortho_cell_solution": ("ortho-cell", ("orthophoto", ".trace")),
    "resection_solution": (
        "resection-steps",
        (
            "space_resection",
            "similarity_initial_values",
            "dlt_initial_values",
            "dlt_resection",
            "data_snooping",
            "ransac_resection",
            ".pixel_to_photo",
        ),
    ),
    "real_photos_solution": ("real-photos", (".pixel_to_photo",)),
}


#: Per check cell (nbgrader grade_id): its exercise.
CHECK_CELLS: dict[str, str] = {
    "ex1_rotation_check": "rotation-steps",
    "ex5_1_check": "5.1",
    "ex5_1a_check": "5.1-steps",
    "ex5_2_check": "5.2",
    "ex5_2a_check": "5.2-steps",
    "ex5_2b_check": "5.2b",
    "ex_multiphoto_check": "multiphoto",
    "monoplot_steps_check": "monoplot-steps",
    "monoplot_check": "monoplot",
    "rectify_corners_check": "rectify-corners",
    "image_rectification_check": "image-rectification",
    "ortho_cell_check": "ortho-cell",
    "resection_steps_check": "resection-steps",
    "resection_check": "resection",
    "real_photos_check": "real-photos",
}


@functools.lru_cache(maxsize=16)
def lesson_sources(notebook: str) -> frozenset[str] | None:
    """The sources of the lesson's own code cells in the student copy of ``notebook`` (None without the solution)."""
    path = NOTEBOOK_DIR / notebook
    if not path.is_file():
        return None
    copy = student_copy(json.loads(path.read_text(encoding="utf-8")))
    if copy is None:
        return None
    return frozenset(
        "".join(c["source"]) if isinstance(c["source"], list) else c["source"]
        for c in copy["cells"]
        if c["cell_type"] == "code" and not is_solution_cell(c)
    )


def grading_plan(nb: Any, notebook: str, variables: Mapping[str, str]) -> Plan:
    """The :class:`~photolib.workbook.grading_kernel.Plan` of a submitted notebook (``variables``: exercise -> its variable)."""
    sources = lesson_sources(notebook)
    student, checks = cell_plan(nb, None if sources is None else set(sources), CHECK_CELLS)
    return Plan(student, {i: [variables[e]] for i, e in checks.items() if e in variables}, checks)


def _exercise_cells(plan: Plan, exercise: str) -> list[int]:
    return sorted(i for i, e in plan.student.items() if e == exercise)


def functions_rows(student: str, notebook: str, nb: Any, plan: Plan, run: Run) -> list[dict]:
    """A row (score 0 of 0) for each exercise whose cells ran what its task does not allow, or switched the trace off.

    The scores stay as the checks give them: the row tells the instructor, who decides.
    """
    rows = []
    for exercise, names in NOT_ALLOWED.values():
        cells = _exercise_cells(plan, exercise)
        if not cells:
            continue
        record = run.trace.get(exercise, {}) if isinstance(run.trace, dict) else {}
        calls = [c for c in record.get("calls", []) if isinstance(c, str) and ":" in c]
        found = forbidden_used(calls, names) + attributes_used([nb.cells[i].source for i in cells], names)
        said = []
        if found:
            said.append(f"uses {', '.join(dict.fromkeys(found))}, which this exercise does not allow")
        off = [c for c in record.get("off", []) if isinstance(c, int)]
        if off:
            said.append(f"the trace of the functions used was switched off in cell {', '.join(map(str, off))}")
        if said:
            rows.append(
                dict(
                    student=student, notebook=notebook, exercise=exercise, item="functions used",
                    score=0, max_score=0, feedback="; ".join(said),
                )
            )  # fmt: skip
    return rows


def error_note(exercise: str, plan: Plan, run: Run) -> str | None:
    """The error that cost ``exercise`` its missing or wrong answers: in its own cells, else the last one before its check.

    Returns ``"error in cell N: NAME: message"`` (or None when no cell that it depends on raised).
    """
    own = [i for i in _exercise_cells(plan, exercise) if i in run.errors]
    if own:
        return f"error in cell {own[0]}: {run.errors[own[0]]}"
    check = min((i for i, e in plan.exercises.items() if e == exercise), default=None)
    before = [i for i in run.errors if check is None or i < check]
    if before:
        return f"error in cell {max(before)}: {run.errors[max(before)]}"
    return None
