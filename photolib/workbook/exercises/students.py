"""Whose exercise data: the student id, and the seed of each exercise's variant.

Every exercise draws its data from a variant seeded by the student's id (the worked examples keep
the lecture's data). :func:`student_id` finds the id, in this order:

1. under nbgrader's autograde (``NBGRADER_EXECUTION=autograde``), the kernel's working directory
   ``.../autograded/<student>/<assignment>``: nbgrader exposes the id only there. Without it the
   exercise refuses to run (:class:`StudentUnknown`): it never falls back to the shared data;
2. the grade command's own (:func:`grading_student`: the submission folder's name);
3. ``$PHOTOLIB_STUDENT``;
4. ``student.json`` beside the notebooks (the working directory): written by
   ``python -m photolib.workbook.exercises release OUT --student ID`` or :func:`register_student`;
5. none: the lecture's own exercise data (self-study).

>>> variant_seed("alice", "5.1") == variant_seed("alice", "5.1"), variant_seed("alice", "5.1") == variant_seed("bob", "5.1")
(True, False)
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
from collections.abc import Iterator
from pathlib import Path

from photolib.errors import InputError

__all__ = [
    "STUDENT_VARIABLE",
    "STUDENT_FILE",
    "StudentUnknown",
    "check_student_id",
    "student_id",
    "register_student",
    "grading_student",
    "variant_seed",
]

#: The environment variable that names the student.
STUDENT_VARIABLE = "PHOTOLIB_STUDENT"

#: The file beside the notebooks that names the student.
STUDENT_FILE = "student.json"

_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._@+-]{0,63}")

_grading: list[str] = []


class StudentUnknown(InputError):
    """Under nbgrader's autograde no student id can be found: the exercise data cannot be chosen."""


def check_student_id(value: object) -> str:
    """The id as given, or :class:`~photolib.errors.InputError`: 1-64 letters, digits and ``._@+-``.

    >>> check_student_id("s12345")
    's12345'
    """
    text = str(value).strip() if isinstance(value, (str, int)) else ""
    if not _ID.fullmatch(text):
        raise InputError(
            f"a student id is 1-64 letters, digits or . _ @ + - (starting with a letter or digit), not {value!r}"
        )
    return text


def _autograde_id(cwd: Path) -> str:
    parts = cwd.parts
    for k in range(len(parts) - 2, 0, -1):
        if parts[k - 1] == "autograded":
            return parts[k]
    raise StudentUnknown(
        f"nbgrader's autograde runs this notebook in '{cwd}', not in autograded/<student>/<assignment>: "
        "the student's exercise data cannot be chosen"
    )


def _file_id(folder: Path) -> str | None:
    path = folder / STUDENT_FILE
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return check_student_id(data["student"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise InputError(f"{path} does not name a student ({e}); write it again with register_student(ID)") from None


def student_id(cwd: str | os.PathLike | None = None) -> str | None:
    """The student whose exercise data are used, or None (the lecture's own data).

    Parameters
    ----------
    cwd : path, optional
        The notebooks' folder (default: the working directory, where a kernel runs its notebook).

    Raises
    ------
    StudentUnknown
        Under nbgrader's autograde, when the working directory does not name the student.
    """
    folder = Path.cwd() if cwd is None else Path(cwd)
    if os.environ.get("NBGRADER_EXECUTION") == "autograde":
        return _autograde_id(folder.resolve())
    if _grading:
        return _grading[-1] or None
    env = os.environ.get(STUDENT_VARIABLE, "").strip()
    if env:
        return check_student_id(env)
    return _file_id(folder)


def register_student(student: str, folder: str | os.PathLike | None = None) -> Path:
    """Write ``student.json`` naming ``student`` into ``folder`` (default: the working directory).

    Restart the kernel afterwards, so that every exercise of the notebook uses the same data.
    """
    path = Path.cwd() if folder is None else Path(folder)
    path = path / STUDENT_FILE
    path.write_text(json.dumps({"student": check_student_id(student)}) + "\n", encoding="utf-8")
    return path


@contextlib.contextmanager
def grading_student(student: str | None) -> Iterator[None]:
    """The grade command's student for the checks run inside it (the submission folder's name)."""
    _grading.append(str(student or ""))
    try:
        yield
    finally:
        _grading.pop()


def variant_seed(student: str | None, exercise: str) -> int | None:
    """The seed of a student's variant of an exercise (None: no student, the lecture's data)."""
    if not student:
        return None
    digest = hashlib.sha256(f"photolib:{exercise}:{student}".encode()).digest()
    return int.from_bytes(digest[:8], "little")
