"""Grading a folder of submissions without nbgrader: ``python -m photolib.workbook.exercises grade DIR --out grades.csv``.

``DIR`` holds one folder per student with notebooks named as the student copies
(``DIR/alice/02_intersection_dlt.ipynb``, ...). Each notebook is executed in a fresh kernel
(every cell with a time limit, in the notebook's folder). Then the grader reads the student's answer
variables (``answers_dlt``, ...) from the kernel's namespace as plain data (JSON: numbers, lists,
dicts; anything else counts as no answer) right after each check cell -- where nbgrader scores them
-- and evaluates them in its own process with the pristine checks of
:mod:`photolib.workbook.exercises`, as graders score (:func:`~photolib.workbook.exercises.feedback.scoring`:
right / wrong / the hint, never how far off), with the exercise data of the student (the submission
folder's name, also ``PHOTOLIB_STUDENT`` in the kernel). The notebook's own check cells play no part:
a student who edits or deletes them, or defines a fake check function, gains nothing.

Errors are treated as nbgrader treats them: the notebook runs past a cell that raises, and the
error costs the exercises that depend on it (their items that scored 0 say ``error in cell N: ...``),
not the rest of the notebook. A time-out interrupts the cell and stops the notebook there; it scores
what it reached.

One CSV row per checked item: ``student,notebook,exercise,item,score,max_score,feedback``. In addition,
an exercise whose cells ran a function its task does not allow (:data:`NOT_ALLOWED`, e.g.
``dlt_intersection`` in exercise 5.1), found by a runtime trace of the student's cells
(:mod:`~photolib.workbook.grading_trace`), gets a row "functions used" worth 0 of 0 that names it:
the scores stay as the checks give them, and the instructor decides.

The command keeps the promises of the command line (:mod:`photolib.cli`), with the same
:mod:`photolib.outputs` and :mod:`photolib.interrupts`:

- **Usage errors first.** Before any notebook runs, one or two plain lines ``error: ...`` on
  stderr and exit status 2, nothing written: a SUBMISSIONS_DIR that is missing, not a folder or
  holds no student folder; a ``--timeout`` that is not a positive finite number; an ``--out`` in a
  missing folder, that is a directory, read-only, a notebook's name, or the same file as a
  submitted one (real path or hard link).
- **One notebook never stops the class.** A notebook that cannot be read or run -- not UTF-8, not
  JSON, not a notebook, a directory, a FIFO or a device (refused by :func:`os.stat` before it is
  opened, so nothing hangs), larger than :data:`~photolib.workbook.grading_files.MAX_NOTEBOOK_BYTES`,
  its kernel died or did not start -- is named on stderr and scores 0 on every item of its exercises,
  the feedback saying ``not graded: NAME: why``; the other notebooks and students are graded.
- **Missing notebooks are named.** The notebooks expected are those of ``--notebooks``, else each
  graded notebook that some student handed in. A student without one of them (none, or misnamed:
  a near-miss name such as ``02_intersection_DLT.ipynb`` is pointed out) is named on stderr and
  scores 0 on its items with ``not submitted``; an empty student folder thus scores 0 on all of them.
- **Atomic CSV.** The CSV is written beside ``--out`` and moved into place when complete
  (:class:`~photolib.outputs.AtomicOutputs`): a grades file already there is replaced whole or not at all.
- **Interrupts.** SIGINT (Ctrl-C) and SIGTERM kill the running kernel (its process group), write
  nothing, print ``interrupted (SIGINT)`` / ``interrupted (SIGTERM)`` and exit with 130 / 143.
- **One error boundary.** Anything unexpected is one line ``error: unexpected ...``, exit status 2,
  never a traceback.

Exit status: 0 every expected notebook was graded and ran to its end; 1 some notebook did not run
to its end, was not graded or was not submitted (each named on stderr, the CSV written with every
row); 2 the input cannot be used (nothing written); 130 / 143 interrupted by SIGINT / SIGTERM.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import os
import re
import signal
import sys
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from photolib._checks import positive_number
from photolib.errors import InputError, PhotolibError
from photolib.interrupts import Interrupted, handling_interrupts
from photolib.outputs import AtomicOutputs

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
from .exercises.feedback import ExerciseReport, scoring
from .exercises.students import grading_student
from .grading_files import (
    Listing,
    NotebookReadError,
    check_grades_output,
    check_submissions,
    describe,
    expected_notebooks,
    list_folder,
    missing_notebook,
    near_miss,
    one_line,
    read_notebook,
)
from .grading_kernel import NotRun, Plan, Run, collect_answers, run_submission
from .grading_rules import NOT_ALLOWED, error_note, functions_rows, grading_plan

__all__ = [
    "GRADED",
    "NOT_ALLOWED",
    "COLUMNS",
    "EXIT_OK",
    "EXIT_FAILED",
    "EXIT_UNUSABLE",
    "Graded",
    "names_used",
    "functions_rows",
    "zero_rows",
    "collect_answers",
    "grade_notebook",
    "grade_folder",
    "write_grades",
    "main",
]

#: Every expected notebook was graded and ran to its end.
EXIT_OK = 0
#: Some notebook did not run to its end, was not graded or was not submitted (each named on stderr).
EXIT_FAILED = 1
#: The input cannot be used (one or two plain lines on stderr, nothing written).
EXIT_UNUSABLE = 2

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
    except (SyntaxError, ValueError, RecursionError, MemoryError):  # not Python (a %magic, a typo): the words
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


#: The CSV columns.
COLUMNS = ("student", "notebook", "exercise", "item", "score", "max_score", "feedback")


@dataclass
class Graded:
    """The grading of one notebook.

    Attributes
    ----------
    rows : list of dict
        The CSV rows (:data:`COLUMNS`).
    ran : bool
        Whether the notebook ran to its end (False also when it was not graded or not submitted).
    problem : str
        Why not ("cell 3: RuntimeError: broken", "not a notebook (...)"), else "".
    graded : bool
        False when its items scored 0 without its answers: not submitted, unreadable, its kernel died.
    """

    rows: list[dict]
    ran: bool
    problem: str = ""
    graded: bool = True


def _row(student: str, notebook: str, exercise: str, item: str, score: int, feedback: str) -> dict:
    return dict(
        student=student, notebook=notebook, exercise=exercise, item=item, score=score, max_score=1, feedback=feedback
    )


def zero_rows(student: str, notebook: str, reason: str) -> list[dict]:
    """The rows of a notebook graded without its answers: each item of its exercises, score 0, ``reason`` as feedback.

    The items are those a check gives for no answer (the same rows as an untouched copy).
    """
    rows = []
    with scoring():
        for exercise, _, check in GRADED[notebook]:
            report = check(None)
            rows += [_row(student, notebook, exercise, report.label(p), 0, reason) for p in report.points]
    return rows


def _checked_rows(student: str, notebook: str, run: Run, plan: Plan) -> tuple[list[dict], list[str]]:
    """The rows of the checked answers, and the exercises whose check failed on the answer (scored 0 with the reason).

    An item that scored 0 says what cost it: ``error in cell N: ...`` (a cell it depends on raised), or
    where the notebook stopped (a time-out).
    """
    rows, failed = [], []
    stopped = run.problem if "time-out" in run.problem else ""
    with scoring(), grading_student(student):
        for exercise, var, check in GRADED[notebook]:
            try:
                report = check(run.answers.get(var))
            except Exception as e:  # an answer the check cannot take: this exercise alone is not graded
                failed.append(f"the check of {exercise} failed ({describe(e)})")
                rows += [
                    r for r in zero_rows(student, notebook, f"not graded: {failed[-1]}") if r["exercise"] == exercise
                ]
                continue
            error = error_note(exercise, plan, run)
            for entry in report.points:
                score = int(entry.status == "correct")
                note = entry.message
                if not score and error:
                    note = error if entry.status == "missing" else f"{note}; {error}"
                if not score and stopped:
                    note = f"{note}; the notebook stopped at {stopped}"
                rows.append(_row(student, notebook, exercise, report.label(entry), score, note))
    return rows, failed


def grade_notebook(student: str, path: Path, timeout: float = 300) -> Graded:
    """Grade one student's notebook: one row per checked item of its exercises (:data:`GRADED`).

    The notebook runs past a cell that raises (as nbgrader runs it): the error costs the exercises
    that depend on it, whose items say ``error in cell N: ...``. A notebook that cannot be read
    (:class:`~photolib.workbook.grading_files.NotebookReadError`: refused before any kernel starts) or
    whose answers cannot be read (its kernel died) scores 0 on every item, with ``not graded: NAME: why``
    as feedback; so does a notebook the grader fails to run for a reason of its own. A notebook that
    times out scores what it reached.
    """
    path = Path(path)
    variables = {exercise: var for exercise, var, _ in GRADED[path.name]}
    try:
        nb = read_notebook(path)
        plan = grading_plan(nb, path.name, variables)
        run = run_submission(path, list(variables.values()), timeout, nb=nb, plan=plan, student=student)
    except NotebookReadError as e:
        run, problem = None, str(e)
    except NotRun as e:
        run, problem = None, str(e)
    except Exception as e:  # this notebook alone is not graded; the class goes on
        run, problem = None, f"the grader could not run it ({describe(e)})"
    if run is None:
        return Graded(zero_rows(student, path.name, f"not graded: {path.name}: {problem}"), False, problem, False)
    rows, failed = _checked_rows(student, path.name, run, plan)
    with contextlib.suppress(Exception):
        rows += functions_rows(student, path.name, nb, plan, run)
    if failed:
        return Graded(rows, False, "; ".join(([run.problem] if run.problem else []) + failed), False)
    return Graded(rows, run.ran, run.problem)


def _grade_listed(
    listings: dict[Path, Listing], expected: Sequence[str], timeout: float, report: Callable[[str], None] | None
) -> tuple[list[dict], list[str]]:
    rows, failed = [], []
    for folder, listing in listings.items():
        student = folder.name
        for name in (n for n in GRADED if n in expected):
            if name in listing.names:
                g = grade_notebook(student, folder / name, timeout)
                how = (
                    "not graded"
                    if not g.graded
                    else "did not run to the end"
                    if "time-out" in g.problem
                    else "had errors"
                )
                line = f"{student}/{name}: {how}: {g.problem}"
            else:
                line, reason = missing_notebook(student, name, listing, list(GRADED))
                g = Graded(zero_rows(student, name, reason), False, reason, False)
            rows += g.rows
            if not g.ran:
                failed.append(line)
                if report is not None:
                    report(line)
    return rows, failed


def _expected(listings: dict[Path, Listing], notebooks: Sequence[str] | None, root: str | os.PathLike) -> list[str]:
    if notebooks is not None:
        unknown = [n for n in notebooks if n not in GRADED]
        if unknown:
            like = near_miss(unknown[0], GRADED)
            hint = f"; did you mean {like}?" if like else f" (the graded notebooks: {', '.join(GRADED)})"
            raise InputError(f"{unknown[0]} is not a graded notebook{hint}")
        return list(notebooks)
    expected = expected_notebooks(listings.values(), list(GRADED))
    if not expected:
        raise InputError(
            f"none of the {len(listings)} student folders in '{root}' holds a graded notebook "
            f"(such as {next(iter(GRADED))}): is it the folder of the submissions?"
        )
    return expected


def grade_folder(
    submissions: str | Path,
    timeout: float = 300,
    *,
    notebooks: Sequence[str] | None = None,
    report: Callable[[str], None] | None = None,
) -> tuple[list[dict], list[str]]:
    """Grade every student's notebooks.

    Parameters
    ----------
    submissions : path
        One folder per student (:func:`~photolib.workbook.grading_files.student_folders`).
    timeout : float
        The time limit of a cell, s.
    notebooks : sequence of str, optional
        The notebooks each student is to hand in (names in :data:`GRADED`); default: each graded
        notebook that some student handed in (:func:`~photolib.workbook.grading_files.expected_notebooks`).
    report : callable, optional
        Called with each line of ``failed`` as soon as it is known.

    Returns
    -------
    rows : list of dict
        The CSV rows (:data:`COLUMNS`): by student, then notebook in the order of :data:`GRADED`.
    failed : list of str
        One line per notebook that did not run to its end (``"bob/02_intersection_dlt.ipynb: did not
        run to the end: ..."``), was not graded (``"...: not graded: ..."``) or was not submitted
        (``"bob: no 03_intersection_collinearity.ipynb (found: ...)"``).

    Raises
    ------
    InputError
        ``submissions`` is not a folder of student folders, or none of them holds a graded notebook.
    """
    listings = {folder: list_folder(folder) for folder in check_submissions(submissions, list(GRADED))}
    return _grade_listed(listings, _expected(listings, notebooks, submissions), timeout, report)


def write_grades(path: str | os.PathLike, rows: Sequence[dict]) -> None:
    """Write the CSV of ``rows`` (:data:`COLUMNS`, UTF-8) atomically: a temporary beside ``path``, moved into place.

    Text that UTF-8 cannot hold (a folder name that is not UTF-8) is written with backslash escapes.
    """
    with AtomicOutputs() as outputs:
        tmp = outputs.temporary(path)
        with open(tmp, "w", newline="", encoding="utf-8", errors="backslashreplace") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(rows)
        outputs.commit()


# --------------------------------------------------------------------------- the command


_DESCRIPTION = """Grade a folder of submissions without nbgrader: each student's notebooks run in a fresh kernel,
their answer variables are checked with the pristine checks, one CSV row per checked item.
A notebook that cannot be read or run, or that is missing, scores 0 with the reason in the
feedback column and is named on stderr; the other notebooks are graded all the same."""

_EPILOG = """exit status:
  0    every expected notebook was graded and ran to its end
  1    some notebook did not run to its end, was not graded or was not submitted
       (each named on stderr; the CSV is written with every row)
  2    the input cannot be used: one or two lines on stderr, nothing written
  130  interrupted by SIGINT (Ctrl-C), 143 by SIGTERM: nothing written, no kernel left"""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:
        """A usage error in two lines (not the whole usage), exit status 2."""
        self.exit(EXIT_UNUSABLE, f"{self.prog}: error: {message}\nsee: {self.prog} --help\n")


def _timeout(text: str) -> float:
    return positive_number(text, "value", unit="s", error=argparse.ArgumentTypeError)


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser of ``grade``."""
    parser = _Parser(
        prog="python -m photolib.workbook.exercises grade",
        description=_DESCRIPTION,
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "submissions", metavar="SUBMISSIONS_DIR", help="one folder per student, notebooks named as the student copies"
    )
    parser.add_argument("--out", required=True, help="the CSV file to write (replaced only when complete)")
    parser.add_argument(
        "--timeout", type=_timeout, default=300.0, metavar="S", help="time limit of one cell, s (default 300)"
    )
    parser.add_argument(
        "--notebooks",
        nargs="+",
        metavar="NAME",
        help="the notebooks every student is to hand in (default: each graded notebook some student handed in)",
    )
    return parser


def _grade_command(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    listings = {folder: list_folder(folder) for folder in check_submissions(args.submissions, list(GRADED))}
    check_grades_output(args.out, listings)
    expected = _expected(listings, args.notebooks, args.submissions)
    rows, failed = _grade_listed(listings, expected, args.timeout, lambda line: print(line, file=err, flush=True))
    write_grades(args.out, rows)
    print(f"{len(rows)} rows written to {args.out}", file=out)
    return EXIT_FAILED if failed else EXIT_OK


def _boundary(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run the command: whatever goes wrong becomes ``error: ...`` on ``err`` and exit status 2."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return _grade_command(args, out, err)
    except PhotolibError as e:
        message = str(e)
    except MemoryError:
        message = "out of memory"
    except OSError as e:
        message = f"{str(e.filename) + ': ' if e.filename else ''}{e.strerror or describe(e)}"
    except Exception as e:
        message = f"unexpected {describe(e)}"
    print(f"error: {one_line(message, 400)}", file=err)
    return EXIT_UNUSABLE


def main(argv: Sequence[str] | None = None, *, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """``grade SUBMISSIONS_DIR --out grades.csv [--timeout S] [--notebooks NAME ...]``; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``grade`` (default ``sys.argv[2:]``).
    stdout, stderr : file-like, optional
        Streams (default the process's).

    Returns
    -------
    int
        :data:`EXIT_OK`, :data:`EXIT_FAILED`, :data:`EXIT_UNUSABLE`, or 130 / 143 when interrupted.
    """
    out = stdout if stdout is not None else sys.stdout
    err = stderr if stderr is not None else sys.stderr
    with handling_interrupts():
        try:
            try:
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    args = build_parser().parse_args(sys.argv[2:] if argv is None else argv)
            except SystemExit as e:  # --help (0) or a usage error (2), already printed by argparse
                return int(e.code) if isinstance(e.code, int) else EXIT_OK
            return _boundary(args, out, err)
        except KeyboardInterrupt as e:
            status = e.status if isinstance(e, Interrupted) else 128 + signal.SIGINT
            with contextlib.suppress(Exception):
                print(f"interrupted ({signal.Signals(status - 128).name})", file=err, flush=True)
            return status
