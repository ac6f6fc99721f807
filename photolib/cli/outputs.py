"""The files of a command: inputs checked up front, outputs written atomically.

Before anything is opened, :func:`check_inputs` refuses an input that exists but is not a
regular file (a directory, a FIFO, a device such as ``/dev/zero``), and :func:`check_distinct`
refuses an output -- or the world file written beside it -- that is an input or another
output, comparing real paths (symbolic links resolved) and, for existing files, the files
themselves (hard links).

:class:`AtomicOutputs` gives the library writer a temporary file beside each output (same
folder, same suffix, so that its world file goes beside it too) and moves all of them into
place with :func:`os.replace` only when every output of the run is complete; on an error or an
interrupt the temporaries are removed and a file already at an output's path stays as it was.

>>> import os, tempfile
>>> folder = tempfile.mkdtemp()
>>> final = os.path.join(folder, "a.tif")
>>> with AtomicOutputs() as outputs:
...     tmp = outputs.temporary(final)
...     _ = tmp.write_bytes(b"data"), world_file_path(tmp).write_text("1")
...     outputs.commit()
>>> sorted(os.listdir(folder))
['a.tfw', 'a.tif']
>>> check_distinct({"--image": final}, {"--out": final})
Traceback (most recent call last):
...
photolib.errors.InputError: --out is the same file as --image (...a.tif): refusing to overwrite an input; choose another output name
"""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from types import TracebackType

from photolib import InputError, world_file_path

__all__ = [
    "check_inputs",
    "check_distinct",
    "AtomicOutputs",
    "remove_temporaries",
    "leftover_temporaries",
    "TEMPORARY_MARK",
]

#: Part of the name of every temporary output (``.NAME.XXXXXXXX.partial.tif``).
TEMPORARY_MARK = ".partial"

#: The temporaries of unfinished outputs in this process (removed on interrupts, see :func:`remove_temporaries`).
_LIVE: set[Path] = set()

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def check_inputs(inputs: Mapping[str, str | os.PathLike | None]) -> None:
    """Refuse an input that exists but is not a regular file (a missing one is left to its reader).

    Parameters
    ----------
    inputs : mapping of str -> path or None
        What each input is for the message (e.g. ``"the project file"``, ``"--dem"``) -> its path.

    Raises
    ------
    InputError
        ``"<path>: <what> must be a regular file, not a directory"`` and the like.
    """
    for what, path in inputs.items():
        if path is None:
            continue
        try:
            mode = os.stat(path).st_mode
        except (FileNotFoundError, NotADirectoryError):
            continue
        except (OSError, ValueError) as e:
            raise InputError(f"{path}: cannot read {what} ({getattr(e, 'strerror', None) or e})") from None
        if not stat.S_ISREG(mode):
            raise InputError(f"{path}: {what} must be a regular file, not {_kind(mode)}")


def _same(a: str, b: str) -> bool:
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def check_distinct(
    inputs: Mapping[str, str | os.PathLike | None], outputs: Mapping[str, str | os.PathLike | None]
) -> None:
    """Refuse an output (or its world file) that is one of the inputs or another output.

    Parameters
    ----------
    inputs, outputs : mapping of str -> path or None
        The option (or what the file is) -> its path; None entries are skipped. Each output
        ``X.tif`` also stands for its world file ``X.tfw``.

    Raises
    ------
    InputError
        Naming both files.
    """
    ins = [(what, os.fspath(p)) for what, p in inputs.items() if p is not None]
    outs = []  # (option, what, path)
    for option, p in outputs.items():
        if p is not None:
            outs += [
                (option, option, os.fspath(p)),
                (option, f"the world file of {option}", os.fspath(world_file_path(p))),
            ]
    for k, (option, what, path) in enumerate(outs):
        for in_what, in_path in ins:
            if _same(path, in_path):
                raise InputError(
                    f"{what} is the same file as {in_what} ({in_path}): refusing to overwrite an input; "
                    "choose another output name"
                )
        for other_option, other, other_path in outs[:k]:
            if other_option != option and _same(path, other_path):
                raise InputError(f"{what} and {other} are the same file ({path}); give them different names")


def _default_mode(final: Path) -> int:
    """The permissions of the output: those of the file it replaces, else what a new file gets (umask)."""
    try:
        return stat.S_IMODE(os.stat(final).st_mode)
    except OSError:
        mask = os.umask(0o022)
        os.umask(mask)
        return 0o666 & ~mask


def _reserve(path: Path) -> bool:
    try:
        os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
    except FileExistsError:
        return False
    return True


def remove_temporaries() -> None:
    """Remove the temporaries of every unfinished output of this process (also from a signal handler),
    with those a library writer made beside them (``.<temporary's name>.*``, see :mod:`photolib.atomic`)."""
    for path in list(_LIVE):
        with contextlib.suppress(OSError):
            nested = [e.path for e in os.scandir(path.parent) if e.name.startswith(f".{path.name}.")]
            for p in [path, *nested]:
                with contextlib.suppress(OSError):
                    os.remove(p)
        _LIVE.discard(path)


class AtomicOutputs(contextlib.AbstractContextManager):
    """The temporaries of one run's outputs, moved into place together by :meth:`commit`.

    Leaving the ``with`` block removes every temporary still there (after an error, an
    interrupt, or when :meth:`commit` was not reached).
    """

    def __init__(self) -> None:
        self._pairs: list[tuple[Path, Path]] = []

    def temporary(self, final: str | os.PathLike, *, world: bool = True) -> Path:
        """A new empty file beside ``final`` (real path) with its suffix, for the writer; with
        ``world``, also the world file the writer puts beside it (:func:`photolib.world_file_path`)."""
        target = Path(os.path.realpath(final))
        while True:
            fd, name = tempfile.mkstemp(
                prefix=f".{target.name}.", suffix=TEMPORARY_MARK + target.suffix, dir=target.parent
            )
            os.close(fd)
            tmp = Path(name)
            _LIVE.add(tmp)
            pairs = [(tmp, target)]
            if world:
                tmp_world = world_file_path(tmp)
                if not _reserve(tmp_world):  # taken by someone else: try another name
                    os.remove(tmp)
                    _LIVE.discard(tmp)
                    continue
                _LIVE.add(tmp_world)
                pairs.append((tmp_world, Path(os.path.realpath(world_file_path(final)))))
            self._pairs += pairs
            return tmp

    def commit(self) -> None:
        """Move every temporary into place (signals held back meanwhile, so that the outputs stay together)."""
        held = {signal.SIGINT, signal.SIGTERM}
        blocked = hasattr(signal, "pthread_sigmask")
        if blocked:
            signal.pthread_sigmask(signal.SIG_BLOCK, held)
        try:
            for tmp, final in self._pairs:
                os.chmod(tmp, _default_mode(final))
            for tmp, final in self._pairs:
                os.replace(tmp, final)
                _LIVE.discard(tmp)
            self._pairs = []
        finally:
            if blocked:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, held)

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None) -> None:
        for tmp, _ in self._pairs:
            with contextlib.suppress(OSError):
                os.remove(tmp)
            _LIVE.discard(tmp)
        self._pairs = []


def leftover_temporaries(folder: str | os.PathLike) -> Iterator[Path]:
    """The temporaries of this module in ``folder`` (for tests)."""
    return (p for p in Path(folder).iterdir() if TEMPORARY_MARK in p.name and p.name.startswith("."))
