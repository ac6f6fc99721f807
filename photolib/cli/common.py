"""What every command of the command line shares.

The exit codes, the :class:`Command` entry of the command table, the argparse number types
(built on :mod:`photolib._checks`), the options checked once before any work
(:func:`check_options`), the one way to open a project file and select a photo in it, the
output of the results, and the error boundary (:func:`run_command`): whatever goes wrong
becomes one or two plain lines on stderr and exit status 2, never a traceback.

>>> import io
>>> out, err = io.StringIO(), io.StringIO()
>>> write_results(out, err, [(["point", "X"], [["1", *cells([1260.00001], 4)]])], ["point 2: no DEM height"])
1
>>> print(out.getvalue() + err.getvalue(), end="")
point,X
1,1260.0000
point 2: no DEM height
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import math
import os
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, TextIO

from photolib import InputError, PhotolibError, Project, ProjectFileError
from photolib._checks import finite_number, positive_number, shorten
from photolib.adjustment import DEFAULT_SIGMA0_MM
from photolib.report import csv_number

from .project import Observations, read_project
from .tables import Table, write_table

__all__ = [
    "EXIT_OK",
    "EXIT_FAILED",
    "EXIT_UNUSABLE",
    "Command",
    "positive_float",
    "finite_float",
    "add_sigma0_argument",
    "check_options",
    "naming_file",
    "reading",
    "load_photo",
    "load_project_file",
    "cells",
    "write_results",
    "plain",
    "run_command",
]

#: Everything was computed.
EXIT_OK = 0
#: Some results failed (points, GCPs); each one is reported on stderr, the others are printed.
EXIT_FAILED = 1
#: The input cannot be used at all (one or two plain lines on stderr, never a traceback).
EXIT_UNUSABLE = 2

#: The longest message line written on stderr (longer ones are cut).
MESSAGE_LIMIT = 400


# --------------------------------------------------------------------------- argument types and checks


def positive_float(text: str) -> float:
    """argparse type: a positive finite number.

    >>> positive_float("2.5")
    2.5
    >>> positive_float("-1")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: value must be a positive finite number, got '-1'
    """
    return positive_number(text, "value", error=argparse.ArgumentTypeError)


def finite_float(text: str) -> float:
    """argparse type: a finite number.

    >>> finite_float("-9999")
    -9999.0
    >>> finite_float("nan")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: value must be a finite number, got nan
    """
    return finite_number(text, "value", error=argparse.ArgumentTypeError)


def add_sigma0_argument(p: argparse.ArgumentParser, scales: str) -> None:
    """The option ``--sigma0``: the a-priori sigma of an image coordinate (mm), which scales ``scales``."""
    p.add_argument(
        "--sigma0",
        type=float,
        default=DEFAULT_SIGMA0_MM,
        help=f"a-priori sigma of an image coordinate, mm (default {DEFAULT_SIGMA0_MM}); scales the {scales}",
    )


#: The options that must be positive and finite, with their units.
_POSITIVE = (("tol", "m"), ("sigma0", "mm"), ("threshold", "mm"))


def check_options(args: argparse.Namespace) -> None:
    """Check the numeric options every command may have, once, before any work.

    >>> check_options(argparse.Namespace(tol=float("nan"), max_iter=20))
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: --tol must be positive and finite (m), got nan
    >>> check_options(argparse.Namespace(max_iter=0))
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: --max-iter must be at least 1, got 0
    """
    for name, unit in _POSITIVE:
        value = getattr(args, name, None)
        if value is not None and not (math.isfinite(value) and value > 0):
            raise InputError(f"--{name} must be positive and finite ({unit}), got {value}")
    max_iter = getattr(args, "max_iter", None)
    if max_iter is not None and max_iter < 1:
        raise InputError(f"--max-iter must be at least 1, got {max_iter}")


# --------------------------------------------------------------------------- reading files


@contextlib.contextmanager
def naming_file(path: str, errors: type[Exception] | tuple[type[Exception], ...] = ProjectFileError) -> Iterator[None]:
    """Re-raise ``errors`` raised inside as a :class:`~photolib.ProjectFileError` that names the file ``path``.

    >>> with naming_file("p.json"):
    ...     raise ProjectFileError("no photo '9'")
    Traceback (most recent call last):
    ...
    photolib.errors.ProjectFileError: p.json: no photo '9'
    """
    try:
        yield
    except errors as e:
        raise ProjectFileError(f"{path}: {e}") from None


@contextlib.contextmanager
def reading(path: str | os.PathLike, what: str) -> Iterator[None]:
    """Turn whatever a reader raises inside, other than a :class:`~photolib.PhotolibError`, into an
    :class:`~photolib.InputError` that names the file and says what is wrong.

    >>> with reading("d.tif", "the DEM"):
    ...     raise ZeroDivisionError("division by zero")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: d.tif: cannot read the DEM (ZeroDivisionError: division by zero)
    """
    try:
        yield
    except PhotolibError:
        raise
    except MemoryError:
        raise InputError(f"{path}: {what} does not fit in memory") from None
    except RecursionError:
        raise InputError(f"{path}: cannot read {what} (nested too deeply)") from None
    except Exception as e:
        raise InputError(f"{path}: cannot read {what} ({_described(e)})") from None


def _described(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return f"{e.__class__.__name__}: {text}" if text else e.__class__.__name__


#: What :func:`load_photo` can look up for ``--photo``.
_PHOTO_ENTRIES: dict[str, Callable[[Project, str], Any]] = {
    "photo": Project.photo,
    "camera": Project.camera,
    "sensor": Project.sensor,
}


def load_photo(args: argparse.Namespace, *entries: str) -> tuple[Any, ...]:
    """The project file ``args.file``, its image points, and the entries of the photo ``args.photo`` in it.

    Parameters
    ----------
    args : argparse.Namespace
        With ``file`` (the project file) and ``photo`` (a photo id).
    *entries : {"photo", "camera", "sensor"}
        What to look up: the oriented :class:`~photolib.Photo`, its :class:`~photolib.Camera`
        (also of a photo still to be oriented), the camera's :class:`~photolib.Sensor`.

    Returns
    -------
    tuple
        ``(project, observations, *looked_up)`` (:func:`photolib.cli.project.read_project`).

    Raises
    ------
    ProjectFileError
        The file cannot be used, or the photo or an entry is missing (the message names the file).
    """
    project, observations = load_project_file(args.file)
    with naming_file(args.file):
        found = [_PHOTO_ENTRIES[entry](project, args.photo) for entry in entries]
    return (project, observations, *found)


def load_project_file(path: str) -> tuple[Project, Observations]:
    """:func:`photolib.cli.project.read_project` inside the error boundary of a reader."""
    with reading(path, "the project file"):
        return read_project(path)


# --------------------------------------------------------------------------- output


def cells(values: Iterable[Any], decimals: int) -> list[str]:
    """CSV cells of numbers with ``decimals`` decimals (:func:`photolib.report.csv_number`)."""
    return [csv_number(v, decimals) for v in values]


def write_results(
    out: TextIO,
    err: TextIO,
    tables: Iterable[Table | tuple[Sequence[str], Iterable[Sequence[Any]]]],
    failures: Sequence[str],
) -> int:
    """Write the CSV ``tables`` to ``out``, then each of the ``failures`` on ``err``; return the exit status.

    Parameters
    ----------
    out, err : file-like
    tables : iterable of Table or (header, rows)
        A :class:`~photolib.cli.tables.Table` of columns, or a header row and its rows of cells;
        ``\\n`` line ends; one blank line between tables.
    failures : sequence of str
        Messages about what could not be computed (points, GCPs), one line each.

    Returns
    -------
    int
        :data:`EXIT_FAILED` if there was a failure, else :data:`EXIT_OK`.
    """
    writer = csv.writer(out, lineterminator="\n")
    for k, table in enumerate(tables):
        if k:
            out.write("\n")
        if isinstance(table, Table):
            write_table(out, table)
        else:
            header, rows = table
            writer.writerow(header)
            writer.writerows(rows)
    if failures:
        err.write("\n".join(failures) + "\n")
        return EXIT_FAILED
    return EXIT_OK


# --------------------------------------------------------------------------- commands and the error boundary


@dataclass(frozen=True)
class Command:
    """One entry of the command table of :mod:`photolib.cli`.

    Attributes
    ----------
    name : str
        The sub-command, e.g. ``"intersect"``.
    summary : str
        One line in the list of commands of ``python -m photolib --help``.
    description : str
        The text of ``python -m photolib NAME --help`` above the options (kept as written).
    add_arguments : callable
        ``add_arguments(parser)`` adds the command's arguments to its argparse parser.
    run : callable
        ``run(args, out, err)`` runs the command and returns its exit status; it raises
        :class:`~photolib.PhotolibError` when the input cannot be used.
    """

    name: str
    summary: str
    description: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace, TextIO, TextIO], int]


def plain(message: str, limit: int = MESSAGE_LIMIT) -> str:
    """``message`` on one line, cut to ``limit`` characters.

    >>> plain("a\\n  b" + "c" * 500, 12)
    'a bccccc ...'
    """
    text = " ".join(message.split())
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def run_command(command: Command, args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``command`` inside the error boundary: any exception becomes ``error: ...`` on ``err`` and exit 2.

    A :class:`~photolib.PhotolibError` says what is wrong with the input; anything else is
    named by its class (an unexpected failure, but still no traceback). A closed output pipe
    (``python -m photolib intersect FILE | head``) stops the command quietly.
    """
    try:
        check_options(args)
        return command.run(args, out, err)
    except PhotolibError as e:
        message = str(e)
    except BrokenPipeError:  # the reader closed the pipe (e.g. `| head`): stop quietly
        with contextlib.suppress(OSError):
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (kept open until the process exits)
        return EXIT_OK
    except MemoryError:
        message = "out of memory: the input is too large for this machine (use fewer points or a smaller area)"
    except UnicodeEncodeError as e:
        message = (
            f"cannot write {shorten(e.object[e.start : e.end])} as {e.encoding}: the input holds text that is not valid"
        )
    except OSError as e:
        message = f"{e.filename + ': ' if e.filename else ''}{e.strerror or _described(e)}"
    except Exception as e:
        message = f"unexpected {_described(e)}"
    print(f"error: {plain(message)}", file=err)
    return EXIT_UNUSABLE
