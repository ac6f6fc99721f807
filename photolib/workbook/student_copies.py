"""The student copies of the solution notebooks, the same as nbgrader's ``generate_assignment`` makes.

Solution notebooks are nbgrader source notebooks: the exercise cells carry nbgrader metadata
(``solution: true``) and mark the exercise code with nbgrader's markers::

    ### BEGIN SOLUTION
    ...
    ### END SOLUTION

the check cells are locked autograded test cells (``grade: true``, with points; each ends with the
report's ``score(points)``, nbgrader's partial credit), and written answers are manually graded
answer cells (markdown, ``solution: true, grade: true``).

``python -m photolib.workbook.exercises`` writes a student copy of every such notebook into
``notebooks/exercises/``, as nbgrader's ClearSolutions does: each marked region becomes
``# YOUR CODE HERE`` and ``raise NotImplementedError()``, a solution cell without markers becomes
that stub (code) or ``YOUR ANSWER HERE`` (markdown), outputs are cleared; in addition the
exercise cells and check cells are tagged ``raises-exception`` so that "Run All" goes on past an
unfinished exercise.
``python -m photolib.workbook.exercises --check`` exits 1 when the copies are out of date.
Notebooks are never executed here.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from collections.abc import Sequence
from pathlib import Path

__all__ = [
    "NOTEBOOK_DIR",
    "BEGIN",
    "END",
    "CODE_STUB",
    "TEXT_STUB",
    "is_solution_cell",
    "is_check_cell",
    "student_copy",
    "notebook_text",
    "write_student_copies",
    "main",
]

#: The solution notebooks' folder (photolib is installed in editable mode from the repository).
NOTEBOOK_DIR = Path(__file__).resolve().parents[2] / "notebooks"

#: The markers of a solution region (each on a line of its own).
BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"

#: What replaces a solution (nbgrader's default stubs).
CODE_STUB, TEXT_STUB = "# YOUR CODE HERE\nraise NotImplementedError()", "YOUR ANSWER HERE"


def is_solution_cell(cell: dict) -> bool:
    """Whether nbgrader's metadata marks the cell as a solution (an exercise or a written answer)."""
    return bool(cell.get("metadata", {}).get("nbgrader", {}).get("solution", False))


def _strip_solution(source: str, stub: str = CODE_STUB) -> tuple[str, bool]:
    """Replace every BEGIN/END SOLUTION region of a cell's source by ``stub``; returns (new source, changed)."""
    lines = source.split("\n")
    out, inside, changed, indent = [], False, False, ""
    for line in lines:
        stripped = line.strip()
        if stripped == BEGIN:
            if inside:
                raise ValueError("nested '### BEGIN SOLUTION'")
            inside, changed = True, True
            indent = line[: len(line) - len(line.lstrip())]
            out.extend(indent + s for s in stub.split("\n"))
        elif stripped == END:
            if not inside:
                raise ValueError("'### END SOLUTION' without BEGIN")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise ValueError("'### BEGIN SOLUTION' without END")
    return "\n".join(out), changed


def is_check_cell(cell: dict) -> bool:
    """Whether nbgrader's metadata marks the cell as an autograded test cell (a check cell)."""
    meta = cell.get("metadata", {}).get("nbgrader", {})
    return cell.get("cell_type") == "code" and bool(meta.get("grade")) and not meta.get("solution")


def student_copy(nb: dict) -> dict | None:
    """The student version of a solution notebook (a dict in nbformat 4 layout).

    Solution regions and solution cells are replaced (as nbgrader's ``generate_assignment`` does), all
    outputs and execution counts are cleared, and the exercise cells and the check cells (which fail until
    their exercise has full marks, :mod:`photolib.workbook.grading_cell`) get the ``raises-exception`` tag.

    Returns
    -------
    dict or None
        None when the notebook has no solution regions.

    Raises
    ------
    ValueError
        If the markers do not pair up (nested, or BEGIN without END or END without BEGIN), or a
        solution region is in a cell not marked as a solution (nbgrader refuses that too).
    """
    nb = copy.deepcopy(nb)
    any_changed = False
    for cell in nb["cells"]:
        src = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
        code = cell["cell_type"] == "code"
        new, changed = _strip_solution(src, CODE_STUB if code else TEXT_STUB)
        if changed and not is_solution_cell(cell):
            raise ValueError(f"solution region in a cell without nbgrader's solution metadata: {src[:60]!r}")
        if is_solution_cell(cell) and not changed:
            new, changed = (CODE_STUB if code else TEXT_STUB), True
        cell["source"] = new
        if not code:
            any_changed |= changed
            continue
        cell["outputs"] = []
        cell["execution_count"] = None
        cell.setdefault("metadata", {})
        cell["metadata"].pop("execution", None)
        if changed or is_check_cell(cell):  # a check cell fails until its exercise has full marks
            any_changed |= changed
            tags = cell["metadata"].setdefault("tags", [])
            if "raises-exception" not in tags:
                tags.append("raises-exception")
    return nb if any_changed else None


def notebook_text(nb: dict) -> str:
    """A notebook as stored in the repository: JSON, indent 1, keys sorted, UTF-8 text, final newline."""
    return json.dumps(nb, indent=1, ensure_ascii=False, sort_keys=True) + "\n"


def write_student_copies(notebook_dir: str | Path = NOTEBOOK_DIR, check: bool = False) -> list[str]:
    """Write (or, with ``check``, compare) the student copies of all solution notebooks.

    Parameters
    ----------
    notebook_dir : str or Path
        The folder of the solution notebooks; the copies go into its ``exercises/`` subfolder.
    check : bool
        Only compare, write nothing.

    Returns
    -------
    list of str
        The student copies that were written or deleted (or that are out of date, with ``check``).
    """
    notebook_dir = Path(notebook_dir)
    target = notebook_dir / "exercises"
    expected = {}
    for path in sorted(notebook_dir.glob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        sc = student_copy(nb)
        if sc is not None:
            expected[path.name] = notebook_text(sc)
    stale = []
    for name, text in expected.items():
        dest = target / name
        if not dest.exists() or dest.read_text(encoding="utf-8") != text:
            stale.append(name)
            if not check:
                target.mkdir(exist_ok=True)
                dest.write_text(text, encoding="utf-8")
    extra = [p.name for p in target.glob("*.ipynb") if p.name not in expected] if target.is_dir() else []
    for name in extra:
        stale.append(name)
        if not check:
            (target / name).unlink()
    return stale


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m photolib.workbook.exercises [--check]``: exit status 0, or 1 when ``--check`` finds stale copies."""
    parser = argparse.ArgumentParser(
        prog="python -m photolib.workbook.exercises",
        description="Generate the student copies of the solution notebooks.",
    )
    parser.add_argument("--check", action="store_true", help="exit 1 if the student copies are out of date")
    args = parser.parse_args(argv)
    stale = write_student_copies(check=args.check)
    if args.check:
        if stale:
            print(
                "student copies out of date: " + ", ".join(stale) + "; run  python -m photolib.workbook.exercises",
                file=sys.stderr,
            )
            return 1
        print("student copies are up to date")
        return 0
    print(
        f"wrote {len(stale)} student cop{'y' if len(stale) == 1 else 'ies'}"
        + (": " + ", ".join(stale) if stale else " (all were up to date)")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
