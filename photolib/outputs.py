"""The files of a run: inputs checked up front, outputs checked and written atomically.

Every command of the command line and the grade command of the workbook go through this one
module, so that they keep the same promises:

- :func:`check_inputs` refuses an input that exists but is not a regular file (a directory, a
  FIFO, a device such as ``/dev/zero``);
- :func:`check_distinct` refuses an output -- or, for a raster, the world file written beside it --
  that is an input or another output, comparing real paths (symbolic links resolved) and, for
  existing files, the files themselves (hard links);
- :func:`check_writable` refuses, before any work, an output whose folder is missing, that is a
  directory or a special file, or that is read-only (by its mode bits: a user who can write
  anything, such as root, is still refused a file marked read-only);
- :class:`AtomicOutputs` gives the writer a temporary file beside each output (same folder, same
  suffix, so that its world file goes beside it too) and moves all of them into place with
  :func:`os.replace` only when every output of the run is complete, after checking every target
  once more; on an error or an interrupt the temporaries are removed and a file already at an
  output's path stays as it was.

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
>>> os.chmod(final, 0o444)
>>> check_writable({"--out": final})
Traceback (most recent call last):
...
photolib.errors.InputError: cannot write --out '...a.tif': it is read-only; refusing to replace it (choose another name, or make it writable)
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

from .errors import InputError
from .rasterfile import world_file_path

__all__ = [
    "RASTER_SUFFIXES",
    "has_world_file",
    "file_kind",
    "check_inputs",
    "check_distinct",
    "check_writable",
    "AtomicOutputs",
    "remove_temporaries",
    "leftover_temporaries",
    "TEMPORARY_MARK",
]

#: Outputs with these endings get a world file beside them (``X.tif`` -> ``X.tfw``); JSON, CSV do not.
RASTER_SUFFIXES = (".tif", ".tiff")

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


def file_kind(mode: int) -> str:
    """What a file of ``st_mode`` ``mode`` is, for a message: ``"a directory"``, ``"a named pipe (FIFO)"``, ...

    >>> file_kind(stat.S_IFIFO | 0o644)
    'a named pipe (FIFO)'
    """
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
            raise InputError(f"{path}: {what} must be a regular file, not {file_kind(mode)}")


def has_world_file(path: str | os.PathLike) -> bool:
    """Whether an output at ``path`` is a raster written with a world file beside it (:data:`RASTER_SUFFIXES`).

    >>> has_world_file("o.TIF"), has_world_file("ties.json"), has_world_file("grades.csv")
    (True, False, False)
    """
    return Path(path).suffix.lower() in RASTER_SUFFIXES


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
        The option (or what the file is) -> its path; None entries are skipped. Each raster
        output ``X.tif`` also stands for its world file ``X.tfw`` (:func:`has_world_file`).

    Raises
    ------
    InputError
        Naming both files.
    """
    ins = [(what, os.fspath(p)) for what, p in inputs.items() if p is not None]
    outs = []  # (option, what, path)
    for option, p in outputs.items():
        if p is not None:
            outs.append((option, option, os.fspath(p)))
            if has_world_file(p):
                outs.append((option, f"the world file of {option}", os.fspath(world_file_path(p))))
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


def _writable_problem(path: str) -> str | None:
    """Why ``path`` cannot be replaced by a new file, or None (see :func:`check_writable`)."""
    real = os.path.realpath(path)
    folder = os.path.dirname(real) or "."
    if not os.path.isdir(folder):
        return f"the folder '{os.path.dirname(path) or '.'}' does not exist"
    try:
        st = os.stat(real)
    except FileNotFoundError:
        st = None
    except (OSError, ValueError) as e:
        return f"cannot look at it ({getattr(e, 'strerror', None) or e})"
    if st is not None and not stat.S_ISREG(st.st_mode):
        return f"it exists and is {file_kind(st.st_mode)}, not a file"
    if st is not None and not st.st_mode & 0o222:
        return "it is read-only; refusing to replace it (choose another name, or make it writable)"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"the folder '{os.path.dirname(path) or '.'}' is not writable"
    return None


def check_writable(outputs: Mapping[str, str | os.PathLike | None]) -> None:
    """Refuse, before any work, an output that cannot be replaced: a missing folder, a directory or a
    special file at its path, a read-only file (its mode bits, whoever runs), a folder not writable.

    Parameters
    ----------
    outputs : mapping of str -> path or None
        The option -> its path; None entries are skipped. A raster output's world file is checked too.

    Raises
    ------
    InputError
        ``"cannot write --out 'o.tif': it is read-only; ..."`` and the like.
    """
    for option, p in outputs.items():
        if p is None:
            continue
        paths = [(option, os.fspath(p))]
        if has_world_file(p):
            paths.append((f"the world file of {option}", os.fspath(world_file_path(p))))
        for what, path in paths:
            problem = _writable_problem(path)
            if problem is not None:
                raise InputError(f"cannot write {what} '{path}': {problem}")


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

    def temporary(self, final: str | os.PathLike, *, world: bool | None = None) -> Path:
        """A new empty file beside ``final`` (real path) with its suffix, for the writer; with
        ``world`` (default: for a raster, :func:`has_world_file`), also the world file the writer
        puts beside it (:func:`photolib.world_file_path`)."""
        if world is None:
            world = has_world_file(final)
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
        """Move every temporary into place (signals held back meanwhile, so that the outputs stay together).

        Every target is checked first (:func:`check_writable`'s rules): if one of them cannot be
        replaced, nothing is moved and :class:`~photolib.errors.InputError` says which.
        """
        for _, final in self._pairs:
            problem = _writable_problem(os.fspath(final))
            if problem is not None:
                raise InputError(f"cannot write '{final}': {problem}")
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
