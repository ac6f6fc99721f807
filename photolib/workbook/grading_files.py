"""The files of the grade command: the student folders, their notebooks read safely, the usage checks.

Everything here happens before a kernel starts, so that a file that cannot be a notebook costs no
kernel and can never hang the grader:

- :func:`read_notebook` looks at a notebook with :func:`os.stat` before opening it: a directory, a
  named pipe (FIFO), a device (also behind a symbolic link, such as ``/dev/zero``) or a file over
  :data:`MAX_NOTEBOOK_BYTES` is refused unopened. The bytes must then be UTF-8 JSON that nbformat
  reads as a notebook whose cells can run. Whatever is wrong becomes a :class:`NotebookReadError`
  whose message is the reason given in the CSV, e.g. ``not a notebook (invalid JSON at line 1,
  column 1: Expecting value)``.
- :func:`student_folders` lists the students (the folders in SUBMISSIONS_DIR; hidden ones such as
  ``.ipynb_checkpoints`` are not students, plain files are ignored), :func:`expected_notebooks`
  the notebooks every student is to hand in, and :func:`missing_notebook` says why one is missing,
  with a near-miss name when the folder holds one (``02_intersection_DLT.ipynb``).
- :func:`check_submissions` and :func:`check_grades_output` are the command's usage checks, made
  before any notebook runs (:class:`~photolib.errors.InputError`, exit status 2).

>>> parse_notebook(b'{"cells": [], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}').cells
[]
>>> parse_notebook(b"hello {")
Traceback (most recent call last):
...
photolib.workbook.grading_files.NotebookReadError: not a notebook (invalid JSON at line 1, column 1: Expecting value)
>>> near_miss("02_intersection_dlt.ipynb", ["02_intersection_DLT.ipynb", "notes.txt"])
'02_intersection_DLT.ipynb'
"""

from __future__ import annotations

import contextlib
import difflib
import json
import os
import stat
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from photolib.errors import InputError
from photolib.outputs import check_distinct, check_writable, file_kind

__all__ = [
    "MAX_NOTEBOOK_BYTES",
    "NotebookReadError",
    "read_notebook",
    "parse_notebook",
    "Listing",
    "student_folders",
    "list_folder",
    "expected_notebooks",
    "near_miss",
    "missing_notebook",
    "check_submissions",
    "check_grades_output",
    "describe",
    "one_line",
]

#: The largest notebook the grader reads, bytes (32 MiB; the course's notebooks with outputs are below 2 MB).
MAX_NOTEBOOK_BYTES = 32 * 2**20

#: How many names of a folder a message lists.
_SHOWN = 8


class NotebookReadError(InputError):
    """A submitted notebook cannot be graded: it is not a regular file, too large, not UTF-8 JSON or not a notebook.

    The message is the reason, as the CSV's ``feedback`` column gives it after ``not graded: NAME:``.
    """


def describe(e: BaseException, limit: int = 160) -> str:
    """An exception as one short plain line: ``"ValueError: bad value"`` (its class alone when it says nothing).

    >>> describe(KeyError("cells"))
    "KeyError: 'cells'"
    """
    text = " ".join(str(getattr(e, "message", None) or e).split())
    text = text if len(text) <= limit else text[: limit - 4] + " ..."
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def one_line(text: object, limit: int = 200) -> str:
    """``text`` on one line, cut to ``limit`` characters.

    >>> one_line("a\\n  b" + "c" * 500, 12)
    'a bccccc ...'
    """
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def _mib(size: int) -> str:
    return f"{size / 2**20:.1f} MiB"


def _check_stat(st: os.stat_result) -> None:
    if not stat.S_ISREG(st.st_mode):
        raise NotebookReadError(f"not a notebook ({file_kind(st.st_mode)}, not a file)")
    if st.st_size > MAX_NOTEBOOK_BYTES:
        raise NotebookReadError(
            f"too large to grade ({_mib(st.st_size)}, more than {_mib(MAX_NOTEBOOK_BYTES)}; clear its outputs)"
        )


def _read_regular(path: Path) -> bytes:
    """The bytes of a regular file, at most :data:`MAX_NOTEBOOK_BYTES`; the file opened is checked again
    (never blocking: a FIFO put in its place meanwhile is opened without waiting and then refused)."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    fd = os.open(path, flags)
    try:
        _check_stat(os.fstat(fd))
        chunks, size = [], 0
        while size <= MAX_NOTEBOOK_BYTES:
            chunk = os.read(fd, min(2**20, MAX_NOTEBOOK_BYTES + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    finally:
        os.close(fd)
    if size > MAX_NOTEBOOK_BYTES:
        raise NotebookReadError(f"too large to grade (more than {_mib(MAX_NOTEBOOK_BYTES)}; clear its outputs)")
    return b"".join(chunks)


def read_notebook(path: str | os.PathLike) -> Any:
    """Read a submitted notebook, refusing before it is opened what is not a regular file of a sane size.

    Parameters
    ----------
    path : path
        The notebook (a symbolic link is followed, and what it points to is checked).

    Returns
    -------
    nbformat.NotebookNode
        The notebook, as nbformat version 4.

    Raises
    ------
    NotebookReadError
        With the reason (:func:`parse_notebook` for the contents).
    """
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        broken = os.path.islink(path)
        raise NotebookReadError("a symbolic link to a missing file" if broken else "it does not exist") from None
    except (OSError, ValueError) as e:
        raise NotebookReadError(f"cannot read it ({getattr(e, 'strerror', None) or describe(e)})") from None
    _check_stat(st)
    try:
        data = _read_regular(path)
    except OSError as e:
        raise NotebookReadError(f"cannot read it ({e.strerror or describe(e)})") from None
    return parse_notebook(data)


def parse_notebook(data: bytes) -> Any:
    """The notebook in ``data`` (UTF-8 JSON, a byte-order mark allowed), as nbformat version 4.

    A notebook that nbformat's schema finds fault with is still accepted when its cells can run (a
    list of cells, each with a type, its source text and a metadata object), as Jupyter opens it.

    Raises
    ------
    NotebookReadError
        ``not a notebook (...)``: empty, not UTF-8, not JSON, JSON that is not a notebook.
    """
    if not data.strip():
        raise NotebookReadError("not a notebook (the file is empty)")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise NotebookReadError(f"not a notebook (not UTF-8 text: byte 0x{data[e.start]:02x} at {e.start})") from None
    try:
        content = json.loads(text)
    except json.JSONDecodeError as e:
        raise NotebookReadError(
            f"not a notebook (invalid JSON at line {e.lineno}, column {e.colno}: {e.msg})"
        ) from None
    except RecursionError:
        raise NotebookReadError("not a notebook (JSON nested too deeply)") from None
    except ValueError as e:
        raise NotebookReadError(f"not a notebook (invalid JSON: {describe(e)})") from None
    return _as_notebook(content)


def _as_notebook(content: object) -> Any:
    import nbformat

    if not isinstance(content, dict) or not ({"cells", "worksheets"} & set(content)):
        kind = "an object" if isinstance(content, dict) else f"a JSON {type(content).__name__}"
        raise NotebookReadError(f"not a notebook ({kind} without 'cells')")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            major, minor = nbformat.reader.get_version(content)
            if not isinstance(major, int) or major not in nbformat.versions:
                raise NotebookReadError(f"not a notebook (unknown nbformat version {major!r})")
            nb = nbformat.convert(nbformat.versions[major].to_notebook_json(content, minor=minor), 4)
        except NotebookReadError:
            raise
        except Exception as e:
            raise NotebookReadError(f"not a notebook ({describe(e)})") from None
        try:
            nbformat.validate(nb)
        except Exception as e:
            problem = _unrunnable(nb)
            if problem:
                raise NotebookReadError(f"not a notebook ({problem}; {describe(e)})") from None
    return nb


def _unrunnable(nb: Any) -> str | None:
    """Why the cells of ``nb`` cannot be run, or None."""
    if not isinstance(nb.get("metadata"), dict):
        return "its metadata is not an object"
    cells = nb.get("cells")
    if not isinstance(cells, list):
        return "'cells' is not a list"
    for i, cell in enumerate(cells):
        ok = (
            isinstance(cell, dict)
            and isinstance(cell.get("cell_type"), str)
            and isinstance(cell.get("source"), str)
            and isinstance(cell.get("metadata"), dict)
            and isinstance(cell["metadata"].get("tags", []), list)
        )
        if not ok:
            return f"cell {i} has no type, source text or metadata"
    return None


# --------------------------------------------------------------------------- the students and their notebooks


@dataclass
class Listing:
    """What a student's folder holds: its entries (hidden ones left out) and the files one folder down.

    Attributes
    ----------
    names : list of str
        The entries of the folder, sorted (files, folders, links of any kind).
    below : list of str
        ``"sub/name"`` for the entries of each folder in it (the first 200 of each), for near-miss hints.
    problem : str
        Why the folder could not be listed ("" when it could).
    """

    names: list[str] = field(default_factory=list)
    below: list[str] = field(default_factory=list)
    problem: str = ""


def _visible(folder: Path) -> list[os.DirEntry]:
    with os.scandir(folder) as entries:
        return sorted((e for e in entries if not e.name.startswith(".")), key=lambda e: e.name)


def _is_dir(entry: os.DirEntry) -> bool:
    try:
        return entry.is_dir()
    except OSError:
        return False


def student_folders(root: str | os.PathLike) -> list[Path]:
    """The students' folders in ``root``, by name: each folder (or link to one) whose name does not start
    with a dot. Plain files beside them (a grades CSV, a README) are not students."""
    return [Path(e.path) for e in _visible(Path(root)) if _is_dir(e)]


def list_folder(folder: Path) -> Listing:
    """What ``folder`` holds (:class:`Listing`); a folder that cannot be listed gives its reason instead."""
    try:
        entries = _visible(folder)
    except OSError as e:
        return Listing(problem=f"cannot list the folder ({e.strerror or describe(e)})")
    below = []
    for e in entries:
        if _is_dir(e):
            with contextlib.suppress(OSError):
                below += [f"{e.name}/{f.name}" for f in _visible(Path(e.path))[:200]]
    return Listing([e.name for e in entries], below)


def near_miss(name: str, candidates: Iterable[str], taken: Iterable[str] = ()) -> str | None:
    """The candidate (a name, or ``"sub/name"``) that looks like the notebook ``name``, or None.

    The same name in another case or one folder down, else the closest name by :mod:`difflib`
    (ratio at least 0.8: ``"02_intersection_dlt (1).ipynb"``); names in ``taken`` (the other graded
    notebooks, correctly named) are never suggested.
    """
    taken = set(taken)
    found = [c for c in candidates if c not in taken]
    for c in found:
        if c.rsplit("/", 1)[-1].casefold() == name.casefold():
            return c
    close = difflib.get_close_matches(name, [c for c in found if "/" not in c], n=1, cutoff=0.8)
    return close[0] if close else None


def expected_notebooks(listings: Iterable[Listing], graded: Sequence[str]) -> list[str]:
    """The notebooks the class is to hand in: each of ``graded`` that some student handed in, under its
    name or a near-miss of it (:func:`near_miss`), in the order of ``graded``."""
    wanted = set()
    for listing in listings:
        names = set(listing.names)
        for name in graded:
            if name in names or near_miss(name, listing.names + listing.below, graded):
                wanted.add(name)
    return [n for n in graded if n in wanted]


def missing_notebook(student: str, name: str, listing: Listing, graded: Sequence[str]) -> tuple[str, str]:
    """Why ``student`` has no ``name``: the line for stderr and the reason for the CSV.

    >>> line, reason = missing_notebook("bob", "a.ipynb", Listing(["A.ipynb"]), ["a.ipynb"])
    >>> print(line)
    bob: no a.ipynb (found: A.ipynb; A.ipynb looks like it: rename it to be graded)
    >>> reason
    'not submitted (A.ipynb looks like it: rename it to be graded)'
    """
    if listing.problem:
        return f"{student}: no {name} ({listing.problem})", f"not submitted ({listing.problem})"
    names = listing.names
    shown = ", ".join(names[:_SHOWN]) + (f", ... ({len(names) - _SHOWN} more)" if len(names) > _SHOWN else "")
    found = f"found: {shown}" if names else "the folder is empty"
    like = near_miss(name, names + listing.below, graded)
    if like is None:
        return f"{student}: no {name} ({found})", "not submitted"
    hint = f"{like} looks like it: {'move it up' if '/' in like else 'rename it'} to be graded"
    return f"{student}: no {name} ({found}; {hint})", f"not submitted ({hint})"


# --------------------------------------------------------------------------- usage checks


def check_submissions(root: str | os.PathLike, graded: Sequence[str]) -> list[Path]:
    """The student folders of SUBMISSIONS_DIR ``root`` (:func:`student_folders`), or the usage error.

    Raises
    ------
    InputError
        ``root`` is missing, not a folder, cannot be listed, or holds no student folder (with a hint
        when it holds the graded notebooks itself: the folder of one student was given).
    """
    what = "SUBMISSIONS_DIR must be the folder that holds one folder per student"
    try:
        mode = os.stat(root).st_mode
    except FileNotFoundError:
        raise InputError(f"no folder '{root}': {what}") from None
    except (OSError, ValueError) as e:
        raise InputError(f"cannot read the folder '{root}' ({getattr(e, 'strerror', None) or describe(e)})") from None
    if not stat.S_ISDIR(mode):
        kind = "a file" if stat.S_ISREG(mode) else file_kind(mode)
        raise InputError(f"'{root}' is {kind}, not a folder: {what}")
    try:
        folders = student_folders(root)
    except OSError as e:
        raise InputError(f"cannot list the folder '{root}' ({e.strerror or describe(e)})") from None
    if not folders:
        own = [n for n in graded if os.path.lexists(os.path.join(root, n))]
        hint = f" (it holds {own[0]} itself: give the folder above it)" if own else ""
        raise InputError(f"no student folders in '{root}'{hint}: {what}")
    return folders


def check_grades_output(out: str | os.PathLike, listings: dict[Path, Listing]) -> None:
    """Refuse, before any notebook runs, a ``--out`` that cannot be written or that is a submitted file.

    Parameters
    ----------
    out : path
        The CSV file to write.
    listings : dict of Path -> Listing
        Each student folder and what it holds: none of these files may be ``--out`` (real path or hard link).

    Raises
    ------
    InputError
        A missing folder, a directory or a read-only file at ``out`` (:func:`photolib.outputs.check_writable`),
        the same file as a submitted one (:func:`photolib.outputs.check_distinct`), or a notebook name.
    """
    inputs = {
        f"the submitted file {folder.name}/{name}": folder / name
        for folder, listing in listings.items()
        for name in listing.names
    }
    check_distinct(inputs, {"--out": out})
    check_writable({"--out": out})
    if os.fspath(out).lower().endswith(".ipynb"):
        raise InputError(f"--out '{out}' is a notebook's name: the grades are a CSV file (e.g. grades.csv)")
