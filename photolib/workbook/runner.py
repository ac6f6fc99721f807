"""Maintenance of the workbook's notebooks (needs nbclient, from requirements.txt).

``python -m photolib.workbook [NOTEBOOK ...]`` re-executes solution notebooks in place,
top to bottom in a fresh kernel started in the notebook's folder, without timing metadata,
and then regenerates the student copies (:mod:`photolib.workbook.student_copies`). With no arguments it
runs every ``notebooks/*.ipynb``. Run it after a change to photolib that alters outputs.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .student_copies import NOTEBOOK_DIR, notebook_text, write_student_copies

__all__ = ["execute_notebook", "main"]


def execute_notebook(path: str | Path, timeout: float = 600) -> None:
    """Execute one notebook in place (fresh kernel, cwd = its folder, no timing metadata)."""
    import nbformat
    from nbclient import NotebookClient

    path = Path(path).resolve()
    nb = nbformat.read(path, as_version=4)
    nb.metadata["kernelspec"] = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name="python3",
        record_timing=False,
        coalesce_streams=True,  # how the kernel splits one print into outputs is timing, not content
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
    nb.metadata.pop("widgets", None)
    path.write_text(notebook_text(nb), encoding="utf-8")


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: execute the given (or all) solution notebooks, then write student copies."""
    parser = argparse.ArgumentParser(prog="python -m photolib.workbook", description=__doc__.split("\n\n")[1])
    parser.add_argument("notebooks", nargs="*", help="notebooks to execute (default: notebooks/*.ipynb)")
    parser.add_argument(
        "--no-student-copies",
        action="store_true",
        help="do not regenerate the student copies afterwards (python -m photolib.workbook.exercises does)",
    )
    args = parser.parse_args(argv)
    paths = [Path(p) for p in args.notebooks] or sorted(NOTEBOOK_DIR.glob("*.ipynb"))
    for p in paths:
        print(f"executing {p.name}", flush=True)
        execute_notebook(p)
    if not args.no_student_copies:
        stale = write_student_copies()
        print(f"student copies written: {', '.join(stale) if stale else 'none changed'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
