"""What every command of the command line shares.

The exit codes, the :class:`Command` entry of the command table, the argparse number types
(built on :mod:`photolib._checks`), the one way to open a project file and select a photo in
it, the CSV input and output, and the error boundary that turns a :class:`~photolib.PhotolibError`
into a plain message on stderr and exit status 2.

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

import numpy as np

from photolib import InputError, PhotolibError, Project, ProjectFileError, load_project
from photolib._checks import finite_number, positive_number
from photolib.adjustment import DEFAULT_SIGMA0_MM
from photolib.report import csv_number

__all__ = [
    "EXIT_OK",
    "EXIT_FAILED",
    "EXIT_UNUSABLE",
    "Command",
    "positive_float",
    "finite_float",
    "add_sigma0_argument",
    "naming_file",
    "load_photo",
    "PointTable",
    "read_points_csv",
    "cells",
    "write_results",
    "run_command",
]

#: Everything was computed.
EXIT_OK = 0
#: Some results failed (points, GCPs); each one is reported on stderr, the others are printed.
EXIT_FAILED = 1
#: The input cannot be used at all (one or two plain lines on stderr, never a traceback).
EXIT_UNUSABLE = 2


# --------------------------------------------------------------------------- argument types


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


# --------------------------------------------------------------------------- the project file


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


#: What :func:`load_photo` can look up for ``--photo``.
_PHOTO_ENTRIES: dict[str, Callable[[Project, str], Any]] = {
    "photo": Project.photo,
    "camera": Project.camera,
    "sensor": Project.sensor,
}


def load_photo(args: argparse.Namespace, *entries: str) -> tuple[Any, ...]:
    """The project file ``args.file`` and the entries of the photo ``args.photo`` in it.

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
        ``(project, *looked_up)``.

    Raises
    ------
    ProjectFileError
        The file cannot be used, or the photo or an entry is missing (the message names the file).
    """
    project = load_project(args.file)
    with naming_file(args.file):
        found = [_PHOTO_ENTRIES[entry](project, args.photo) for entry in entries]
    return (project, *found)


# --------------------------------------------------------------------------- CSV input


@dataclass(frozen=True)
class PointTable:
    """What a CSV file of points must hold, for :func:`read_points_csv` and its messages.

    Attributes
    ----------
    kind : str
        What a row is, e.g. ``"point"`` or ``"GCP"``.
    columns : tuple of str
        The point id column first, then the number columns.
    units : str
        The number columns' units, for the message about a missing header.
    strict : bool
        Strip blanks around column names and ids; refuse an empty or repeated id.
    """

    kind: str
    columns: tuple[str, ...]
    units: str
    strict: bool = False


def read_points_csv(path: str, table: PointTable) -> tuple[list[str], np.ndarray]:
    """The ids and the numbers of a CSV file of points with a header row.

    Returns
    -------
    ids : list of str
    values : ndarray, shape (N, len(table.columns) - 1)

    Raises
    ------
    InputError
        Missing file or columns, a non-numeric or non-finite value (with its line), not text,
        malformed CSV, no rows; with ``table.strict`` also an empty or repeated id.
    """
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            ids, rows = _read_rows(path, csv.DictReader(fh), table)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text (UTF-8) CSV file") from None
    except csv.Error as e:
        raise InputError(f"{path}: malformed CSV ({e})") from None
    if not ids:
        raise InputError(f"{path}: no {table.kind}s in the CSV")
    return ids, np.array(rows, dtype=float)


def _read_rows(path: str, reader: csv.DictReader, table: PointTable) -> tuple[list[str], list[list[float]]]:
    id_column, *number_columns = table.columns
    names = reader.fieldnames or []
    if not set(table.columns) <= {c.strip() if table.strict else c for c in names}:
        raise InputError(
            f"{path}: the {table.kind} CSV must have a header with the columns {','.join(table.columns)} "
            f"({table.units}); got {','.join(names)!r}"
        )
    numbers = ", ".join(number_columns)
    ids, rows = [], []
    for line, row in enumerate(reader, start=2):
        if table.strict:
            row = {(k or "").strip(): v for k, v in row.items()}
        try:
            values = [float(row[c]) for c in number_columns]
        except (TypeError, ValueError):
            raise InputError(f"{path}, line {line}: {numbers} must be numbers") from None
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{path}, line {line}: {numbers} must be finite numbers")
        pid = row[id_column]
        if table.strict:
            pid = (pid or "").strip()
            if not pid:
                raise InputError(f"{path}, line {line}: empty {id_column} id")
            if pid in ids:
                raise InputError(f"{path}, line {line}: {id_column} {pid!r} occurs twice")
        ids.append(pid)
        rows.append(values)
    return ids, rows


# --------------------------------------------------------------------------- CSV output


def cells(values: Iterable[Any], decimals: int) -> list[str]:
    """CSV cells of numbers with ``decimals`` decimals (:func:`photolib.report.csv_number`)."""
    return [csv_number(v, decimals) for v in values]


def write_results(
    out: TextIO, err: TextIO, tables: Iterable[tuple[Sequence[str], Iterable[Sequence[Any]]]], failures: Iterable[str]
) -> int:
    """Write the CSV ``tables`` to ``out``, then each of the ``failures`` on ``err``; return the exit status.

    Parameters
    ----------
    out, err : file-like
    tables : iterable of (header, rows)
        Each table is its header row and its rows, with ``\\n`` line ends; one blank line between tables.
    failures : iterable of str
        Messages about what could not be computed (points, GCPs), one line each.

    Returns
    -------
    int
        :data:`EXIT_FAILED` if there was a failure, else :data:`EXIT_OK`.
    """
    writer = csv.writer(out, lineterminator="\n")
    for k, (header, rows) in enumerate(tables):
        if k:
            out.write("\n")
        writer.writerow(header)
        writer.writerows(rows)
    status = EXIT_OK
    for message in failures:
        print(message, file=err)
        status = EXIT_FAILED
    return status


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


def run_command(command: Command, args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``command``; a :class:`~photolib.PhotolibError` becomes ``error: ...`` on ``err`` and exit 2.

    A closed output pipe (``python -m photolib intersect FILE | head``) stops the command quietly.
    """
    try:
        return command.run(args, out, err)
    except PhotolibError as e:
        print(f"error: {e}", file=err)
        return EXIT_UNUSABLE
    except BrokenPipeError:  # the reader closed the pipe (e.g. `| head`): stop quietly
        with contextlib.suppress(OSError):
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (kept open until the process exits)
        return EXIT_OK
