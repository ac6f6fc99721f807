"""Which photolib functions a student's cells ran: the grade command's runtime trace.

The grade command runs each of the student's cells (the exercise cells, and any cell the student
added or changed) between two probe cells: :func:`begin` installs a profiler (:func:`sys.setprofile`)
that records every photolib function *entered from outside photolib* -- the student's own calls,
however they were reached (an alias, ``getattr(photolib, "collinearity_" + "intersection")``, a
callback handed to numpy, a cell of their own before the check) -- and :func:`end` removes it.
photolib's calls inside photolib are not recorded: an allowed function may use a forbidden one.

What it catches and what not, plainly: a call of a photolib function (public, or private such as
``photolib.dlt._...``) is recorded by its code object, so no renaming hides it, and a student's
variable named like a function (``R1``, ``R2``, ``R3``) is never flagged. Not caught: photolib's
code copied into a cell (it runs as the student's own code); reading an attribute that is not a
function (``photo.M``: that one is still found in the cell's source, :data:`ATTRIBUTES`). The trace
is a deterrent, not a sandbox: a cell that calls ``sys.setprofile(None)`` switches it off, and the
grade command then says that the trace was switched off in that cell.

:func:`begin`, :func:`end` and :func:`record` run in the student's kernel; :func:`cell_plan` and
:func:`used_rows` in the grader.
"""

from __future__ import annotations

import ast
import os
import sys
import types
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["ATTRIBUTES", "begin", "end", "record", "cell_plan", "forbidden_used", "attributes_used"]

#: Names in :data:`~photolib.workbook.grading.NOT_ALLOWED` that are attributes, not functions: a trace cannot see
#: them being read, so the exercise's cells are searched for them (``photo.M``; never a plain name).
ATTRIBUTES = frozenset({".M"})

_PHOTOLIB = str(Path(__file__).resolve().parents[1]) + os.sep
_HERE = str(Path(__file__).resolve())
#: Code that is not a notebook cell's: the standard library and the installed packages.
_LIBRARY = tuple({sys.prefix, sys.base_prefix, sys.exec_prefix, os.path.dirname(os.__file__)})

_state: dict[str, Any] = {"exercise": None, "calls": {}, "off": {}, "cell": None}


def _profile(frame: types.FrameType, event: str, arg: object) -> None:
    if event != "call":
        return
    code = frame.f_code
    if not code.co_filename.startswith(_PHOTOLIB) or code.co_filename == _HERE:
        return
    caller = frame.f_back
    if caller is not None and caller.f_code.co_filename.startswith(_PHOTOLIB):
        return
    module = frame.f_globals.get("__name__", "?")
    qualname = getattr(code, "co_qualname", code.co_name)
    private = any(p.startswith("_") and not p.startswith("__") for p in f"{module}.{qualname}".split("."))
    if private and (caller is None or caller.f_code.co_filename.startswith(_LIBRARY)):
        return  # a private function called back by numpy or scipy, not by the student
    _state["calls"].setdefault(_state["exercise"], set()).add(f"{module}:{qualname}")


def begin(exercise: str, cell: int) -> None:
    """Start recording for ``exercise`` (the student's cell ``cell`` runs next)."""
    _state["exercise"], _state["cell"] = exercise, cell
    sys.setprofile(_profile)


def end() -> None:
    """Stop recording; note when the cell switched the profiler off (or replaced it)."""
    if sys.getprofile() is not _profile:
        _state["off"].setdefault(_state["exercise"], []).append(_state["cell"])
    sys.setprofile(None)
    _state["exercise"] = None


def record() -> dict:
    """What was recorded, as plain data: ``{exercise: {"calls": [module:qualname, ...], "off": [cell, ...]}}``."""
    names = set(_state["calls"]) | set(_state["off"])
    return {
        str(e): {"calls": sorted(_state["calls"].get(e, ())), "off": list(_state["off"].get(e, []))}
        for e in names
        if e is not None
    }


# --------------------------------------------------------------------------- in the grader


def cell_plan(
    nb: Any, lesson_sources: set[str] | None, check_cells: Mapping[str, str]
) -> tuple[dict[int, str], dict[int, str]]:
    """The student's cells and the check cells of a notebook, each with its exercise.

    Parameters
    ----------
    nb : NotebookNode
        The submitted notebook.
    lesson_sources : set of str or None
        The sources of the lesson's own code cells (the student copy's cells that are not solution cells);
        a code cell whose source is not among them is the student's. None: only solution cells are.
    check_cells : dict
        nbgrader grade_id of each check cell -> its exercise.

    Returns
    -------
    student : dict of int -> str
        Cell index -> the exercise of the next check cell (cells after the last check cell are left out).
    checks : dict of int -> str
        Cell index of each check cell -> its exercise.
    """
    student, checks, pending = {}, {}, []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        meta = cell.get("metadata", {}).get("nbgrader", {})
        meta = meta if isinstance(meta, dict) else {}
        grade_id = meta.get("grade_id")
        if grade_id in check_cells and not meta.get("solution"):
            checks[i] = check_cells[grade_id]
            student.update({k: checks[i] for k in pending})
            pending = []
        elif meta.get("solution") or (lesson_sources is not None and cell.source not in lesson_sources):
            pending.append(i)
    return student, checks


def _matches(entry: str, name: str) -> bool:
    module, qualname = entry.split(":", 1)
    if name.startswith("."):
        return qualname.endswith(name)
    if qualname == name:
        return True
    return module == f"photolib.{name}" and name in _MODULE_NAMES


#: Names in NOT_ALLOWED that stand for a whole module (every function of ``photolib.derive``).
_MODULE_NAMES = frozenset({"derive"})


def forbidden_used(calls: Sequence[str], names: Sequence[str]) -> list[str]:
    """The names of ``names`` (NOT_ALLOWED) that the recorded ``calls`` ran, and private photolib functions.

    >>> forbidden_used(["photolib.dlt:dlt_intersection", "photolib.rotation:R1"], ("dlt_intersection", "R2"))
    ['dlt_intersection']
    >>> forbidden_used(["photolib.dlt:_solve_block"], ("dlt_intersection",))
    ['photolib.dlt._solve_block (private)']
    """
    found = [n.lstrip(".") for n in names if n not in ATTRIBUTES and any(_matches(c, n) for c in calls)]
    private = [
        c.replace(":", ".") + " (private)"
        for c in calls
        if any(part.startswith("_") and not part.startswith("__") for part in c.replace(":", ".").split("."))
    ]
    return found + private


def attributes_used(sources: Sequence[str], names: Sequence[str]) -> list[str]:
    """The attribute-only names of ``names`` (:data:`ATTRIBUTES`) read in ``sources`` (``x.M``; never a plain ``M``)."""
    wanted = [n for n in names if n in ATTRIBUTES]
    if not wanted:
        return []
    seen = set()
    for src in sources:
        try:
            tree = ast.parse(src)
        except (SyntaxError, ValueError, RecursionError, MemoryError):
            continue
        seen |= {"." + node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)}
    return [n.lstrip(".") for n in wanted if n in seen]
