"""Running a submitted notebook in a fresh kernel, for the grader: its cells, then its answer variables.

:func:`collect_answers` starts a kernel (``python3``, in the notebook's folder, ``PHOTOLIB_FEEDBACK=graded``),
runs the code cells in order with a time limit each (a cell over it is interrupted, and the
notebook stops there), then runs one more cell that prints the answer variables as JSON, which the
grader reads back as plain data. Whatever happens -- the end, an error, a time-out, the kernel
dying, SIGINT or SIGTERM unwinding the grader (:mod:`photolib.interrupts`) -- the kernel's process
group is killed with SIGKILL and reaped before the next notebook, without the event loop, so that no
kernel (nor anything it started) outlives its notebook. The kernel's own standard streams are
``/dev/null`` (what a cell prints reaches the notebook, not the grader's terminal or its stdin).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import os
import signal
import subprocess
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .grading_files import describe, one_line, read_notebook

__all__ = ["NotRun", "Plan", "Run", "run_submission", "collect_answers", "graded_env"]


_MARK = "@@photolib-answers@@"

# Run in the student's kernel after the notebook: the answer variables as JSON (plain data only),
# printed with the built-in print (a student's own ``print`` changes nothing).
_COLLECT = """
def _photolib_collect(names):
    import builtins as _b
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
    _b.print(MARK + _j.dumps(out, allow_nan=True))
_photolib_collect(NAMES)
del _photolib_collect
"""

#: The ``ename`` of a cell stopped at its time limit (nbclient interrupts the kernel and reports this).
_TIMED_OUT = "PhotolibCellTimeout"

#: nbclient's log lines ("Timeout waiting for execute reply") stay out of the grader's stderr.
_QUIET = logging.getLogger("photolib.workbook.grading.kernel")
_QUIET.addHandler(logging.NullHandler())
_QUIET.propagate = False


class NotRun(Exception):
    """The answers of a notebook cannot be read (its kernel did not start or died): the message says why."""


def graded_env(student: str | None = None) -> dict:
    """The environment of a grading kernel: the process's, with ``PHOTOLIB_FEEDBACK=course`` and the student's id.

    ``PHOTOLIB_STUDENT`` is the submission folder's name (the exercises draw that student's data);
    nbgrader's ``NBGRADER_EXECUTION`` is left out (this is not nbgrader's run).
    """
    env = {k: v for k, v in os.environ.items() if k not in ("NBGRADER_EXECUTION", "PHOTOLIB_STUDENT")}
    env["PHOTOLIB_FEEDBACK"] = "course"
    if student:
        env["PHOTOLIB_STUDENT"] = student
    return env


def _is_probe(cell: Any) -> bool:
    return cell.get("metadata", {}).get("photolib") == "probe"


@contextlib.contextmanager
def _running_kernel(nb: Any, folder: Path, timeout: float, student: str | None = None) -> Iterator[Any]:
    """An nbclient client of ``nb`` with a fresh kernel started in ``folder``; the kernel is killed on leaving."""
    from nbclient import NotebookClient

    probe_limit = min(max(timeout, 10.0), 60.0)
    client = NotebookClient(
        nb,
        kernel_name="python3",
        resources={"metadata": {"path": str(folder)}},
        timeout_func=lambda cell: probe_limit if _is_probe(cell) else timeout,
        interrupt_on_timeout=True,
        error_on_timeout={"ename": _TIMED_OUT, "evalue": f"more than {timeout:g} s", "traceback": []},
        shell_timeout_interval=1,
        log=_QUIET,
    )
    km = client.create_kernel_manager()
    try:
        try:
            quiet = subprocess.DEVNULL  # the kernel's own streams (a student's os.system) are not the grader's
            client.start_new_kernel(env=graded_env(student), stdin=quiet, stdout=quiet, stderr=quiet)
            client.start_new_kernel_client()
        except Exception as e:
            raise NotRun(f"the kernel did not start ({describe(e)})") from None
        yield client
    finally:
        _stop_kernel(km, client)


def _stop_kernel(km: Any, client: Any) -> None:
    """Kill the kernel's process group (the kernel and whatever it started) and reap it; then let
    jupyter_client release the rest (sockets, connection file), also when a signal held back during
    the kill arrives as it ends.

    The kill needs no event loop, so it also works while an interrupt unwinds a half-run cell.
    """
    try:
        _kill(km)
    finally:
        _cancel_pending()
        with contextlib.suppress(Exception):
            if client.kc is not None:
                client.kc.stop_channels()
        with contextlib.suppress(Exception):
            from jupyter_core.utils import run_sync

            run_sync(_shutdown)(km)


def _kill(km: Any) -> None:
    """SIGKILL to the kernel's process group (its own session, as jupyter_client starts it), then reap the
    kernel; SIGINT and SIGTERM are held back meanwhile, so that no interrupt leaves it running."""
    provisioner = getattr(km, "provisioner", None)
    process, group = getattr(provisioner, "process", None), getattr(provisioner, "pgid", None)
    held = {signal.SIGINT, signal.SIGTERM}
    blocked = hasattr(signal, "pthread_sigmask")
    if blocked:
        signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        with contextlib.suppress(OSError):
            if group and group != os.getpgrp():
                os.killpg(group, signal.SIGKILL)
            elif process is not None:
                process.kill()
        if process is not None:
            with contextlib.suppress(Exception):
                process.wait(timeout=5)
    finally:
        if blocked:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, held)


async def _shutdown(km: Any) -> None:
    await km.shutdown_kernel(now=True)


def _cancel_pending() -> None:
    """Cancel what an interrupted cell left on the event loop (no "Task was destroyed" lines at exit)."""
    from jupyter_core.utils import ensure_event_loop

    loop = ensure_event_loop()
    if loop.is_running():
        return
    pending = [t for t in asyncio.all_tasks(loop) if not t.done()]
    for task in pending:
        task.cancel()
    if pending:
        with contextlib.suppress(Exception):
            loop.run_until_complete(asyncio.gather(*pending, return_exceptions=True))


def _cell_error(cell: Any) -> str | None:
    """The error a cell's outputs show (also of a cell tagged raises-exception, which nbclient lets pass)."""
    for out in cell.get("outputs", []):
        if out.get("output_type") == "error":
            ename, evalue = out.get("ename", "Error"), out.get("evalue", "")
            return one_line(f"{ename}: {evalue}" if evalue else ename)
    return None


def _probe(client: Any, nb: Any, code: str) -> str:
    """Run a probe cell (added to the notebook for the time it runs): what it printed, or "" when it failed."""
    import nbformat
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    probe = nbformat.v4.new_code_cell(code, metadata={"photolib": "probe"})
    nb.cells.append(probe)
    try:
        client.execute_cell(probe, len(nb.cells) - 1)
    except DeadKernelError:
        raise NotRun("the kernel died while its answers were read") from None
    except (CellExecutionError, CellTimeoutError) as e:
        busy = isinstance(e, CellTimeoutError) or getattr(e, "ename", "") == _TIMED_OUT
        if busy:
            raise NotRun("the kernel was still busy: its answers could not be read") from None
        return ""
    finally:
        nb.cells.pop()
    return "".join(o.get("text", "") for o in probe.outputs if o.get("output_type") == "stream")


def _marked(text: str) -> object:
    found = [line[len(_MARK) :] for line in text.splitlines() if line.startswith(_MARK)]
    try:
        return json.loads(found[-1]) if found else None
    except (ValueError, RecursionError):
        return None


_BEGIN = "import photolib.workbook.grading_trace as _pt\n_pt.begin({exercise!r}, {cell})\ndel _pt"
_END = "import photolib.workbook.grading_trace as _pt\n_pt.end()\ndel _pt"
_RECORD = "import photolib.workbook.grading_trace as _pt\nimport builtins as _b\nimport json as _j\n"
_RECORD += "_b.print({mark!r} + _j.dumps(_pt.record()))\ndel _pt, _b, _j"


@dataclass
class Plan:
    """What the grader does around the cells: traces the student's, reads the answers after each check cell.

    Attributes
    ----------
    student : dict of int -> str
        The student's cells (index) and the exercise each belongs to (traced, :mod:`~photolib.workbook.grading_trace`).
    checks : dict of int -> list of str
        Each check cell (index) and the answer variables read right after it (as nbgrader scores it there).
    exercises : dict of int -> str
        Each check cell (index) and its exercise: not run (it plays no part), its answers read instead.
    """

    student: dict[int, str] = field(default_factory=dict)
    checks: dict[int, list[str]] = field(default_factory=dict)
    exercises: dict[int, str] = field(default_factory=dict)


@dataclass
class Run:
    """What running a submitted notebook gave.

    Attributes
    ----------
    answers : dict
        Each answer variable -> its value as plain data (None when undefined or not plain data).
    ran : bool
        Whether every cell ran without an error or a time-out.
    problem : str
        The first error (``"cell 3: RuntimeError: broken"``) or the time-out, else "".
    errors : dict of int -> str
        Every cell that raised (the notebook goes on past an error, as nbgrader does; not past a time-out).
    trace : dict
        The trace of the student's cells: exercise -> ``{"calls": [...], "off": [cell, ...]}``.
    """

    answers: dict
    ran: bool
    problem: str = ""
    errors: dict[int, str] = field(default_factory=dict)
    trace: dict = field(default_factory=dict)


def _run_cells(client: Any, nb: Any, plan: Plan, names: Sequence[str]) -> Run:
    """Run the code cells in order, past errors (not past a time-out), with the plan's probes around them.

    The check cells are not run: in their place the answers they would check are read (as plain data).
    """
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    run = Run({}, True)
    cells = list(enumerate(nb.cells))
    for i, cell in cells:
        if cell.cell_type != "code":
            continue
        if i in plan.exercises:  # a check cell plays no part: its answers are read and checked here
            run.answers.update(_read_answers(client, nb, plan.checks.get(i, [])))
            continue
        traced = i in plan.student
        if traced:
            _probe(client, nb, _BEGIN.format(exercise=plan.student[i], cell=i))
        try:
            client.execute_cell(cell, i)
        except CellExecutionError as e:
            if e.ename == _TIMED_OUT:
                run.ran, run.problem = False, f"cell {i}: time-out ({e.evalue})"
                return run
        except CellTimeoutError:
            run.ran, run.problem = False, f"cell {i}: time-out"
            return run
        except DeadKernelError:
            raise NotRun(f"the kernel died in cell {i}") from None
        if traced:
            _probe(client, nb, _END)
        error = _cell_error(cell)
        if error is not None and error != "NotImplementedError":  # an exercise not done yet is not an error
            run.errors[i] = error
            run.ran = False
            run.problem = run.problem or f"cell {i}: {error}"
    return run


def _read_answers(client: Any, nb: Any, names: Sequence[str]) -> dict:
    """Run the probe cell: the answer variables as plain data (a dict; empty when the probe printed none)."""
    code = _COLLECT.replace("MARK", repr(_MARK)).replace("NAMES", repr(list(names)))
    text = _probe(client, nb, code)
    if not text and names:
        raise NotRun("its answers could not be read")
    answers = _marked(text)
    return answers if isinstance(answers, dict) else {}


def run_submission(
    path: Path,
    names: Sequence[str],
    timeout: float,
    nb: Any = None,
    plan: Plan | None = None,
    student: str | None = None,
) -> Run:
    """Execute the notebook in a fresh kernel: its cells (past errors), the plan's probes, then its answer variables.

    Parameters
    ----------
    path : Path
        The notebook; it runs in its folder.
    names : sequence of str
        The answer variables to read (after their check cells, as the ``plan`` says; the others at the end).
    timeout : float
        The time limit of each cell, s: a cell over it is interrupted and the notebook stops there
        (the answers reached are still read).
    nb : nbformat.NotebookNode, optional
        The notebook already read (:func:`~photolib.workbook.grading_files.read_notebook`).
    plan : Plan, optional
        Which cells to trace and after which cells to read which answers (default: none; all at the end).
    student : str, optional
        The student's id, for the kernel (``PHOTOLIB_STUDENT``: whose exercise data).

    Returns
    -------
    Run

    Raises
    ------
    NotebookReadError
        The notebook cannot be read; no kernel is started for it.
    NotRun
        No answers could be read (the kernel did not start, died, or stayed busy).
    """
    nb = read_notebook(path) if nb is None else nb
    plan = plan or Plan()
    if not any(c.cell_type == "code" for c in nb.cells):
        return Run({}, True)
    with _running_kernel(nb, Path(path).parent, timeout, student) as client:
        run = _run_cells(client, nb, plan, names)
        late = [n for n in names if n not in run.answers]
        if late:
            run.answers.update(_read_answers(client, nb, late))
        if plan.student:
            trace = _marked(_probe(client, nb, _RECORD.format(mark=_MARK)))
            run.trace = trace if isinstance(trace, dict) else {}
    return run


def collect_answers(path: Path, names: Sequence[str], timeout: float, nb: Any = None) -> tuple[dict | None, bool, str]:
    """Execute the notebook in a fresh kernel and read the answer variables it left (:func:`run_submission`).

    Returns
    -------
    answers : dict or None
        Each name -> its value as plain data (None if it is not defined or not plain data); None
        itself when no answers could be read (the kernel did not start, died, or stayed busy).
    ran : bool
        Whether every cell ran without an error.
    problem : str
        Why not (``"cell 3: RuntimeError: broken"``, ``"the kernel died in cell 3"``), else ``""``.

    Raises
    ------
    NotebookReadError
        The notebook cannot be read; no kernel is started for it.
    """
    try:
        run = run_submission(path, names, timeout, nb)
    except NotRun as e:
        return None, False, str(e)
    return run.answers, run.ran, run.problem
