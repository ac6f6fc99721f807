"""What a course hands out: ``python -m photolib.workbook.exercises release OUT [--student ID]``.

The repository holds the solution notebooks (``notebooks/*.ipynb``, stored with their outputs); a
course must never hand those out. :func:`write_release` writes a folder that holds only what a
student needs::

    OUT/README.md              how to set up, open the lessons, the self-checks and their modes
    OUT/requirements.txt       the workbook's pinned versions, without the instructor's tools
    OUT/pyproject.toml         so that ``pip install -e .`` installs photolib from OUT
    OUT/photolib/              the library and its workbook helpers (no notebook, no cache)
    OUT/notebooks/*.ipynb      the student copies (solutions stubbed, outputs cleared); lessons
                               without exercises as they are
    OUT/notebooks/student.json with ``--student ID``: the id whose exercise data the notebooks use
    OUT/data/                  the data files the notebooks read

No solution notebook, no stored output of an exercise, and no reference value: the checks compute
their references from the data when they are called, and the data files hold the exercises'
inputs only. ``tests/test_release.py`` searches OUT for every line of every solution region and for
the numbers the solution notebooks print in their exercise cells.
"""

from __future__ import annotations

import json
import os
import re
import shutil
from collections.abc import Sequence
from pathlib import Path

from photolib.errors import InputError

from ..datasets import DATA_DIR
from ..student_copies import NOTEBOOK_DIR, notebook_text, student_copy
from .students import STUDENT_FILE, check_student_id

__all__ = ["DEV_REQUIREMENTS", "RELEASE_README", "write_release", "release_main"]

#: Packages of the requirements that only the instructor and the developers need (tests, grading, the book).
DEV_REQUIREMENTS = (
    "nbgrader",
    "nbval",
    "pytest",
    "pytest-xdist",
    "hypothesis",
    "ruff",
    "sphinx",
    "docutils",
    "myst-parser",
    "myst-nb",
    "sphinx-book-theme",
    "pydata-sphinx-theme",
    "numpydoc",
    "sphinx-mathjax-offline",
)

#: The README of a release.
RELEASE_README = """# Analytical photogrammetry, chapter 5 — the workbook

The lessons of the course as Jupyter notebooks, with the exercises for you to do, and `photolib`,
the Python library they use.

## Set up

Python 3.10 or newer, in this folder:

    python3 -m venv .venv && .venv/bin/python -m pip install -r requirements.txt
    .venv/bin/jupyter lab notebooks/

## The exercises

Each lesson ends with exercises: write your code in the cell that says `# YOUR CODE HERE` (delete
the `raise NotImplementedError()` line), then run the check cell after it. The check says which of
your answers are right and gives hints for the usual mistakes, never the answer itself. Its task
text names the functions you may use and the tolerance of every answer.

Your exercise data are your own: they are drawn for your student id, which the notebooks read from
`notebooks/student.json` (or the variable `PHOTOLIB_STUDENT`). If there is no such file, run once,
in a notebook:

    from photolib.workbook.exercises import register_student
    register_student("YOUR-ID")

and restart the kernel. The worked examples keep the lecture's numbers.

How much a check tells depends on the mode your instructor chose (`PHOTOLIB_FEEDBACK`):
`self-study` (right or wrong, how far off, a hint), `course` (right / wrong / a hint) or `exam`
(your answers are recorded; they are scored when graded).

Hand in the notebooks as they are (names unchanged).
"""


def _student_requirements(text: str) -> str:
    """The requirements without :data:`DEV_REQUIREMENTS` (and without the comments above those)."""
    keep, comments = [], []
    for line in text.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            comments.append(line)
            continue
        name = re.split(r"[=<>!~\[; ]", line.strip(), maxsplit=1)[0].lower()
        if name not in DEV_REQUIREMENTS:
            keep += comments + [line]
        comments = []
    return "\n".join(keep).rstrip("\n") + "\n"


def _copy_package(target: Path) -> None:
    import photolib

    source = Path(photolib.__file__).resolve().parent
    shutil.copytree(source, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))


def _release_notebooks(notebook_dir: Path, target: Path) -> list[str]:
    target.mkdir(parents=True)
    written = []
    for path in sorted(notebook_dir.glob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        copy = student_copy(nb)
        if copy is None and any(c.get("metadata", {}).get("nbgrader") for c in nb["cells"]):
            raise InputError(f"{path.name} has nbgrader cells but no solution to take out: not released")
        (target / path.name).write_text(notebook_text(copy if copy is not None else nb), encoding="utf-8")
        written.append(path.name)
    return written


def write_release(
    out: str | os.PathLike,
    *,
    student: str | None = None,
    notebook_dir: str | os.PathLike = NOTEBOOK_DIR,
    data_dir: str | os.PathLike = DATA_DIR,
) -> list[str]:
    """Write the release of the workbook into the folder ``out`` (missing, or empty).

    Parameters
    ----------
    out : path
        The folder to write; it must not exist or be empty (a release is never written over anything).
    student : str, optional
        The student id whose exercise data the notebooks use (``notebooks/student.json``).
    notebook_dir, data_dir : path
        The solution notebooks and the data (default: the repository's).

    Returns
    -------
    list of str
        The notebooks released.

    Raises
    ------
    InputError
        ``out`` is a file or a folder with something in it; the student id is not usable.
    """
    out, notebook_dir, data_dir = Path(out), Path(notebook_dir), Path(data_dir)
    if student is not None:
        student = check_student_id(student)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise InputError(f"'{out}' exists and is not an empty folder: a release is written into a new folder")
    root = notebook_dir.resolve().parent
    out.mkdir(parents=True, exist_ok=True)
    written = _release_notebooks(notebook_dir, out / "notebooks")
    if student is not None:
        (out / "notebooks" / STUDENT_FILE).write_text(json.dumps({"student": student}) + "\n", encoding="utf-8")
    shutil.copytree(data_dir, out / "data", ignore=shutil.ignore_patterns("__pycache__", ".*"))
    _copy_package(out / "photolib")
    if (root / "pyproject.toml").is_file():
        shutil.copy(root / "pyproject.toml", out / "pyproject.toml")
    requirements = root / "requirements.txt"
    text = requirements.read_text(encoding="utf-8") if requirements.is_file() else "-e .\n"
    (out / "requirements.txt").write_text(_student_requirements(text), encoding="utf-8")
    (out / "README.md").write_text(RELEASE_README, encoding="utf-8")
    return written


def release_main(argv: Sequence[str]) -> int:
    """``release OUT [--student ID]``: exit status 0, or 2 when OUT or the id cannot be used."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(
        prog="python -m photolib.workbook.exercises release",
        description="Write what a course hands out: the student copies, the data, photolib, requirements, a README "
        "(no solution notebook, no stored answer).",
    )
    parser.add_argument("out", metavar="OUT", help="a new (or empty) folder")
    parser.add_argument("--student", metavar="ID", help="the student whose exercise data the notebooks use")
    args = parser.parse_args(argv)
    try:
        names = write_release(args.out, student=args.student)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    who = f" for student {args.student}" if args.student else ""
    print(f"released {len(names)} notebooks{who} into {args.out}")
    return 0
