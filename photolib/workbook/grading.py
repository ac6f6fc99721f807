"""Grading a folder of submissions without nbgrader: ``python -m photolib.workbook.exercises grade DIR --out grades.csv``.

``DIR`` holds one folder per student with notebooks named as the student copies
(``DIR/alice/02_intersection_dlt.ipynb``, ...). Each notebook is executed in a fresh kernel
(every cell with a time limit, in the notebook's folder). Then the grader reads the student's answer
variables (``answers_dlt``, ...) from the kernel's namespace as plain data (JSON: numbers, lists,
dicts; anything else counts as no answer) and evaluates them in its own process with the pristine
checks of :mod:`photolib.workbook.exercises`, in the "graded" feedback mode (right / wrong / which
step, never how far off). The notebook's own check cells play no part: a student who edits or
deletes them, or defines a fake check function, gains nothing. A notebook that fails to run (an
error outside the exercise cells, a time-out) scores what it reached.

One CSV row per checked item: ``student,notebook,exercise,item,score,max_score,feedback``. In addition,
an exercise whose solution cell calls a function its task does not allow (:data:`NOT_ALLOWED`, e.g.
``dlt_intersection`` in exercise 5.1) gets a row "functions used" worth 0 of 0 that names it: the
scores stay as the checks give them, and the instructor decides.
"""

from __future__ import annotations

import csv
import json
import os
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .exercises import (
    check_collinearity_steps,
    check_dlt_steps,
    check_dlt_vs_collinearity,
    check_exercise_5_1,
    check_exercise_5_2,
    check_exercise_image_rectification,
    check_exercise_monoplot,
    check_exercise_multiphoto,
    check_exercise_ortho_cell,
    check_exercise_real_photos,
    check_exercise_rectify_corners,
    check_exercise_resection,
    check_monoplot_steps,
    check_resection_steps,
    check_rotation_steps,
)
from .exercises.feedback import ExerciseReport, set_feedback_mode

__all__ = [
    "GRADED",
    "NOT_ALLOWED",
    "COLUMNS",
    "Graded",
    "names_used",
    "not_allowed_rows",
    "collect_answers",
    "grade_notebook",
    "grade_folder",
    "main",
]

#: Per notebook: the exercises (name, the answer variable, the check).
GRADED: dict[str, tuple[tuple[str, str, Callable[[object], ExerciseReport]], ...]] = {
    "01_rotation_and_collinearity.ipynb": (("rotation-steps", "answers_rotation", check_rotation_steps),),
    "02_intersection_dlt.ipynb": (
        ("5.1", "answers_dlt", check_exercise_5_1),
        ("5.1-steps", "answers_dlt_steps", check_dlt_steps),
    ),
    "03_intersection_collinearity.ipynb": (
        ("5.2", "answers_col", check_exercise_5_2),
        ("5.2-steps", "answers_col_steps", check_collinearity_steps),
        ("5.2b", "differences", check_dlt_vs_collinearity),
    ),
    "04_multiphoto_precision.ipynb": (("multiphoto", "answers_precision", check_exercise_multiphoto),),
    "05_monoplotting_dem.ipynb": (
        ("monoplot", "answers_mono", check_exercise_monoplot),
        ("monoplot-steps", "answers_mono_steps", check_monoplot_steps),
    ),
    "06_analytical_rectification.ipynb": (
        ("rectify-corners", "answers", check_exercise_rectify_corners),
        ("image-rectification", "answers_resampling", check_exercise_image_rectification),
    ),
    "07_orthophoto.ipynb": (("ortho-cell", "answers", check_exercise_ortho_cell),),
    "08_rectification_from_gcps.ipynb": (
        ("resection", "answer", check_exercise_resection),
        ("resection-steps", "answers_resection_steps", check_resection_steps),
    ),
    "09_real_photos.ipynb": (("real-photos", "answers", check_exercise_real_photos),),
}

#: Per solution cell (nbgrader grade_id): the exercise and the names its task does not allow. A name
#: with a leading dot is an attribute only (``photo1.M``: a student's own variable ``M`` is fine).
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
    "ortho_cell_solution": ("ortho-cell", ("orthophoto",)),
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


def names_used(source: str) -> set[str]:
    """The names a cell's code uses: plain names (``f``, imported ``from x import f``) and attributes (``.f``).

    Examples
    --------
    >>> sorted(names_used("from photolib import dlt_intersection as d\\nx = photo1.M @ v"))
    ['.M', 'dlt_intersection', 'photo1', 'v', 'x']
    """
    import ast

    try:
        tree = ast.parse(source)
    except SyntaxError:  # not Python (a %magic, a typo): look for the words themselves
        words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", source))
        return words | {"." + w for w in re.findall(r"\.([A-Za-z_][A-Za-z0-9_]*)", source)}
    used = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            used.add(node.id)
        elif isinstance(node, ast.Attribute):
            used.add("." + node.attr)
        elif isinstance(node, ast.alias):
            used.add(node.name.split(".")[-1])
    return used


def not_allowed_rows(student: str, path: Path) -> list[dict]:
    """A row (score 0 of 0) for each exercise whose solution cell uses a name its task does not allow.

    The check of the answers is not changed by it: the row tells the instructor, who decides.
    """
    import nbformat

    nb = nbformat.read(path, as_version=4)
    rows = []
    for cell in nb.cells:
        grade_id = cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")
        if cell.cell_type != "code" or grade_id not in NOT_ALLOWED:
            continue
        exercise, names = NOT_ALLOWED[grade_id]
        used = names_used(cell.source)
        found = [n for n in names if n in used or ("." + n) in used and not n.startswith(".")]
        if found:
            shown = ", ".join(n.lstrip(".") for n in found)
            rows.append(
                dict(
                    student=student,
                    notebook=path.name,
                    exercise=exercise,
                    item="functions used",
                    score=0,
                    max_score=0,
                    feedback=f"uses {shown}, which this exercise does not allow",
                )
            )
    return rows


#: The CSV columns.
COLUMNS = ("student", "notebook", "exercise", "item", "score", "max_score", "feedback")

_MARK = "@@photolib-answers@@"

# Run in the student's kernel after the notebook: the answer variables as JSON (plain data only).
_COLLECT = """
def _photolib_collect(names):
    import json as _j
    def plain(v, depth=0):
        if depth > 6:
            raise TypeError
        if v is None or type(v) in (bool, int, float, str):
            return v
        if type(v).__module__ == "numpy" and hasattr(v, "tolist"):
            return plain(v.tolist(), depth + 1)
        if type(v) in (list, tuple):
            return [plain(x, depth + 1) for x in v]
        if type(v) is dict:
            return {str(k): plain(x, depth + 1) for k, x in v.items()}
        raise TypeError
    out = {}
    for n in names:
        try:
            out[n] = plain(globals()[n])
        except Exception:
            out[n] = None
    print(MARK + _j.dumps(out, allow_nan=True))
_photolib_collect(NAMES)
del _photolib_collect
"""


@dataclass
class Graded:
    """The grading of one notebook: the CSV rows and whether the notebook ran to its end."""

    rows: list[dict]
    ran: bool
    problem: str = ""


def collect_answers(path: Path, names: Sequence[str], timeout: float) -> tuple[dict, bool, str]:
    """Execute the notebook in a fresh kernel; the answer variables it left (dict), whether it ran, and why not."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    ran, problem = True, ""
    with client.setup_kernel(env=_graded_env()):
        for i, cell in enumerate(nb.cells):
            if cell.cell_type != "code":
                continue
            try:
                client.execute_cell(cell, i)
            except (CellExecutionError, CellTimeoutError) as e:
                ran, problem = False, f"cell {i}: {type(e).__name__}: {str(e).strip().splitlines()[-1][:200]}"
                break
            except DeadKernelError as e:
                return {}, False, f"cell {i}: the kernel died ({e})"
        code = _COLLECT.replace("MARK", repr(_MARK)).replace("NAMES", repr(list(names)))
        probe = nbformat.v4.new_code_cell(code)
        nb.cells.append(probe)
        try:
            client.execute_cell(probe, len(nb.cells) - 1)
        except (CellExecutionError, CellTimeoutError, DeadKernelError) as e:
            return {}, False, problem or f"the answers could not be read: {type(e).__name__}"
    text = "".join(o.get("text", "") for o in probe.outputs if o.get("output_type") == "stream")
    found = [line[len(_MARK) :] for line in text.splitlines() if line.startswith(_MARK)]
    return (json.loads(found[-1]) if found else {}), ran, problem


def _graded_env() -> dict:
    return dict(os.environ, PHOTOLIB_FEEDBACK="graded")


def grade_notebook(student: str, path: Path, timeout: float = 300) -> Graded:
    """Grade one student's notebook: one row per checked item (all zero when it has no graded exercise)."""
    exercises = GRADED[path.name]
    answers, ran, problem = collect_answers(path, [var for _, var, _ in exercises], timeout)
    rows = []
    set_feedback_mode("graded")
    try:
        for exercise, var, check in exercises:
            report = check(answers.get(var))
            for entry in report.points:
                rows.append(
                    dict(
                        student=student,
                        notebook=path.name,
                        exercise=exercise,
                        item=report.label(entry),
                        score=int(entry.status == "correct"),
                        max_score=1,
                        feedback=entry.message,
                    )
                )
    finally:
        set_feedback_mode(None)
    rows += not_allowed_rows(student, path)
    return Graded(rows, ran, problem)


def grade_folder(submissions: str | Path, timeout: float = 300) -> tuple[list[dict], list[str]]:
    """Grade every student's notebooks: (rows, the notebooks that did not run as "student/notebook: why")."""
    rows, failed = [], []
    for folder in sorted(p for p in Path(submissions).iterdir() if p.is_dir()):
        for name in GRADED:
            path = folder / name
            if not path.exists():
                continue
            g = grade_notebook(folder.name, path, timeout)
            rows += g.rows
            if not g.ran:
                failed.append(f"{folder.name}/{name}: {g.problem}")
    return rows, failed


def main(argv: Sequence[str]) -> int:
    """``grade SUBMISSIONS_DIR --out grades.csv [--timeout S]``: exit 0 when every notebook ran, 1 otherwise."""
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m photolib.workbook.exercises grade", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("submissions", help="one folder per student, notebooks named as the student copies")
    parser.add_argument("--out", required=True, help="the CSV file to write")
    parser.add_argument("--timeout", type=float, default=300, help="time limit of one cell, s (default 300)")
    args = parser.parse_args(argv)
    rows, failed = grade_folder(args.submissions, args.timeout)
    with open(args.out, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    for line in failed:
        print(f"did not run to the end: {line}", file=sys.stderr)
    print(f"{len(rows)} rows written to {args.out}")
    return 1 if failed else 0
