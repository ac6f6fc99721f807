"""Atomic file outputs: write into temporaries beside the targets, move them into place when complete.

An output that a run is about to replace (an orthophoto from yesterday, its ``.tfw``) must not
be destroyed the moment a new run starts, nor be left as a truncated stub when the run fails or
is interrupted.  :func:`atomic_outputs` hands out one temporary file per target, in the target's
own folder (so that :func:`os.replace` is an atomic rename on the same file system), and only
when the ``with`` block ends normally moves every temporary onto its target, one right after
the other.  On any exception -- a disk full, a bad input found half-way, ``KeyboardInterrupt`` --
the temporaries are removed and the earlier files are untouched.

Outputs that belong together (an orthophoto and its mask, each with its world file) are
committed together inside one :func:`transaction`: every :func:`atomic_outputs` block in it
(on any thread whose context was copied from it) only registers its moves, which happen when the
transaction ends normally; if anything in it fails, every temporary of every block is removed.

Examples
--------
>>> import pathlib, tempfile
>>> with tempfile.TemporaryDirectory() as d:
...     target = pathlib.Path(d) / "a.txt"
...     _ = target.write_text("old")
...     try:
...         with atomic_outputs(target) as (tmp,):
...             _ = tmp.write_text("half-writ")
...             raise OSError("disk full")
...     except OSError:
...         pass
...     before = target.read_text()
...     with atomic_outputs(target) as (tmp,):
...         _ = tmp.write_text("new")
...     print(before, target.read_text(), sorted(p.name for p in pathlib.Path(d).iterdir()))
old new ['a.txt']
"""

from __future__ import annotations

import contextvars
import os
import secrets
import threading
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from .errors import InputError

__all__ = ["atomic_outputs", "temporary_beside", "transaction", "Transaction"]

PathLike = str | os.PathLike


def temporary_beside(target: Path) -> Path:
    """Create an empty, new temporary file in the folder of ``target`` (mode 0666 less the umask).

    Its name ``.<name>.<random>.tmp<suffix>`` keeps the target's suffix, for writers that choose
    the format by it.

    Raises
    ------
    OSError
        The folder does not exist or is not writable.
    """
    for _ in range(100):
        tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp{target.suffix}")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"cannot create a temporary file beside '{target}'")


class Transaction:
    """The moves (temporary -> target) of the :func:`atomic_outputs` blocks of one :func:`transaction`."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._moves: list[tuple[Path, Path]] = []

    def add(self, moves: list[tuple[Path, Path]]) -> None:
        """Register finished temporaries, to be moved onto their targets at :meth:`commit`."""
        with self._lock:
            self._moves += moves

    def commit(self) -> None:
        """Move every registered temporary onto its target, in order."""
        with self._lock:
            moves, self._moves = self._moves, []
        try:
            while moves:
                tmp, target = moves[0]
                os.replace(tmp, target)
                moves.pop(0)
        finally:
            _remove([tmp for tmp, _ in moves])

    def rollback(self) -> None:
        """Remove every registered temporary."""
        with self._lock:
            moves, self._moves = self._moves, []
        _remove([tmp for tmp, _ in moves])


_current: contextvars.ContextVar[Transaction | None] = contextvars.ContextVar("photolib_transaction", default=None)


@contextmanager
def transaction() -> Iterator[Transaction]:
    """Commit the outputs of every :func:`atomic_outputs` block inside together, or none of them.

    A thread started inside takes part when it runs in a copy of the context
    (``contextvars.copy_context().run``).
    """
    tx = Transaction()
    token = _current.set(tx)
    try:
        yield tx
    except BaseException:
        tx.rollback()
        raise
    finally:
        _current.reset(token)
    tx.commit()


def _remove(paths: list[Path]) -> None:
    for tmp in paths:
        with suppress(OSError):
            tmp.unlink(missing_ok=True)


def _temporary_for(target: Path) -> Path:
    """:func:`temporary_beside`, with a missing, non-folder or read-only folder (or a folder at the target)
    as an :class:`InputError`."""
    if target.is_dir():
        raise InputError(f"cannot write '{target}': it is a folder; give a file name")
    try:
        return temporary_beside(target)
    except OSError as e:
        folder = target.parent
        if not folder.exists():
            why = f"the folder '{folder}' does not exist; create it first or choose another path"
        elif not folder.is_dir():
            why = f"'{folder}' is not a folder"
        elif isinstance(e, PermissionError):
            why = f"the folder '{folder}' is not writable"
        else:
            why = e.strerror or str(e)
        raise InputError(f"cannot write '{target}': {why}") from None


@contextmanager
def atomic_outputs(*targets: PathLike) -> Iterator[tuple[Path, ...]]:
    """Temporary paths for ``targets``, moved onto them (:func:`os.replace`) when the block succeeds.

    Parameters
    ----------
    *targets : str or os.PathLike
        The final files; an earlier file at a target stays as it is until the block succeeds
        (until the enclosing :func:`transaction` ends, inside one).

    Yields
    ------
    tuple of pathlib.Path
        One temporary file per target, created empty, in the target's folder.

    Raises
    ------
    InputError
        A target is a folder, or its folder does not exist, is not a folder or is not writable
        (before anything is written; the message names the target and its folder).
    """
    paths = [Path(t) for t in targets]
    temps: list[Path] = []
    try:
        for path in paths:
            temps.append(_temporary_for(path))
        yield tuple(temps)
        tx = _current.get()
        if tx is not None:
            tx.add(list(zip(temps, paths)))
            temps = []
        else:
            while temps:
                os.replace(temps[0], paths[len(paths) - len(temps)])
                temps.pop(0)
    finally:
        _remove(temps)
