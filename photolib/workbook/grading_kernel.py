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
from pathlib import Path
from typing import Any

from .grading_files import describe, one_line, read_notebook

__all__ = ["collect_answers", "graded_env"]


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


class _NotRun(Exception):
    """The answers of a notebook cannot be read (its kernel did not start or died): the message says why."""


def graded_env() -> dict:
    """The environment of a grading kernel: the process's, with ``PHOTOLIB_FEEDBACK=graded``."""
    return dict(os.environ, PHOTOLIB_FEEDBACK="graded")


def _is_probe(cell: Any) -> bool:
    return cell.get("metadata", {}).get("photolib") == "probe"


@contextlib.contextmanager
def _running_kernel(nb: Any, folder: Path, timeout: float) -> Iterator[Any]:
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
            client.start_new_kernel(env=graded_env(), stdin=quiet, stdout=quiet, stderr=quiet)
            client.start_new_kernel_client()
        except Exception as e:
            raise _NotRun(f"the kernel did not start ({describe(e)})") from None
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


def _run_cells(client: Any, nb: Any) -> tuple[bool, str]:
    """Run the code cells in order until one fails: (whether all ran, why not)."""
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        try:
            client.execute_cell(cell, i)
        except CellExecutionError as e:
            if e.ename == _TIMED_OUT:
                return False, f"cell {i}: time-out ({e.evalue})"
            return False, f"cell {i}: " + one_line(f"{e.ename}: {e.evalue}" if e.evalue else e.ename)
        except CellTimeoutError:
            return False, f"cell {i}: time-out"
        except DeadKernelError:
            raise _NotRun(f"the kernel died in cell {i}") from None
    return True, ""


def _read_answers(client: Any, nb: Any, names: Sequence[str]) -> dict:
    """Run the probe cell: the answer variables as plain data (a dict; empty when the probe printed none)."""
    import nbformat
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    code = _COLLECT.replace("MARK", repr(_MARK)).replace("NAMES", repr(list(names)))
    probe = nbformat.v4.new_code_cell(code, metadata={"photolib": "probe"})
    nb.cells.append(probe)
    try:
        client.execute_cell(probe, len(nb.cells) - 1)
    except DeadKernelError:
        raise _NotRun("the kernel died while its answers were read") from None
    except (CellExecutionError, CellTimeoutError) as e:
        busy = isinstance(e, CellTimeoutError) or getattr(e, "ename", "") == _TIMED_OUT
        raise _NotRun(
            "the kernel was still busy: its answers could not be read" if busy else "its answers could not be read"
        ) from None
    text = "".join(o.get("text", "") for o in probe.outputs if o.get("output_type") == "stream")
    found = [line[len(_MARK) :] for line in text.splitlines() if line.startswith(_MARK)]
    try:
        answers = json.loads(found[-1]) if found else {}
    except (ValueError, RecursionError):
        answers = {}
    return answers if isinstance(answers, dict) else {}


def collect_answers(path: Path, names: Sequence[str], timeout: float, nb: Any = None) -> tuple[dict | None, bool, str]:
    """Execute the notebook in a fresh kernel and read the answer variables it left.

    Parameters
    ----------
    path : Path
        The notebook; it runs in its folder.
    names : sequence of str
        The answer variables to read.
    timeout : float
        The time limit of each cell, s: a cell over it is interrupted and the notebook stops there
        (the answers reached are still read).
    nb : nbformat.NotebookNode, optional
        The notebook already read (:func:`~photolib.workbook.grading_files.read_notebook`).

    Returns
    -------
    answers : dict or None
        Each name -> its value as plain data (None if it is not defined or not plain data); None
        itself when no answers could be read (the kernel did not start, died, or stayed busy).
    ran : bool
        Whether every cell ran.
    problem : str
        Why not (``"cell 3: RuntimeError: broken"``, ``"the kernel died in cell 3"``), else ``""``.

    Raises
    ------
    NotebookReadError
        The notebook cannot be read; no kernel is started for it.
    """
    nb = read_notebook(path) if nb is None else nb
    if not any(c.cell_type == "code" for c in nb.cells):
        return {}, True, ""
    ran, problem = True, ""
    try:
        with _running_kernel(nb, Path(path).parent, timeout) as client:
            ran, problem = _run_cells(client, nb)
            answers = _read_answers(client, nb, names)
    except _NotRun as e:
        return None, False, f"{problem}; then {e}" if problem else str(e)
    return answers, ran, problem
