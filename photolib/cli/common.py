"""What every command of the command line shares.

The exit codes, the :class:`Command` entry of the command table, the argparse number types
(built on :mod:`photolib._checks`), the options checked once before any work
(:func:`check_options`), the files checked once before any work (:func:`check_files`: each
command's :attr:`Command.files`), the one way to open a project file and select a photo in it,
the ground CRS of a run (:func:`ground_crs`, the same check of the project's ``"crs"`` and the
DEM's in every command), the output grid's size limit (:data:`MAX_CELLS`,
:func:`check_grid_size`), the output of the results, and the error boundary
(:func:`run_command`): whatever goes wrong becomes one or two plain lines on stderr and exit
status 2, never a traceback.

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

from photolib import InputError, PhotolibError, Project, ProjectFileError
from photolib._checks import finite_number, positive_number, shorten
from photolib.adjustment import DEFAULT_SIGMA0_MM
from photolib.crs import CRS, parse_crs
from photolib.outputs import check_distinct, check_inputs, check_writable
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
    "MAX_GSD",
    "MAX_TOLERANCE",
    "cell_size",
    "depth_tolerance",
    "add_sigma0_argument",
    "check_options",
    "Files",
    "check_files",
    "raster_output",
    "ground_crs",
    "MAX_CELLS",
    "add_max_cells_argument",
    "cell_counts",
    "check_grid_size",
    "check_cell_size",
    "no_data",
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


#: The largest --gsd, m: a cell of 10 km is no picture of anything, and a larger one makes the
#: visibility test's frame (the grid widened to whole cells) grow without bound.
MAX_GSD = 1e4

#: The largest --tolerance, m: the depth tolerance of the visibility test is the DEM's accuracy, a few metres.
MAX_TOLERANCE = 1e3


def _bounded(text: str, limit: float, unit_text: str) -> float:
    value = positive_float(text)
    if value > limit:
        raise argparse.ArgumentTypeError(f"value must be at most {limit:g} m ({unit_text}), got {text!r}")
    return value


def cell_size(text: str) -> float:
    """argparse type of ``--gsd``: a positive number of metres, at most :data:`MAX_GSD`.

    >>> cell_size("1e308")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: value must be at most 10000 m (cells of 10 km), got '1e308'
    """
    return _bounded(text, MAX_GSD, "cells of 10 km")


def depth_tolerance(text: str) -> float:
    """argparse type of ``--tolerance``: a positive number of metres, at most :data:`MAX_TOLERANCE`."""
    return _bounded(text, MAX_TOLERANCE, "the visibility test's depth tolerance is the DEM's accuracy, a few m")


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


# --------------------------------------------------------------------------- the files of a run

#: What :attr:`Command.files` gives: (inputs, outputs), each option (or what the file is) -> its path or None.
Files = tuple[dict[str, Any], dict[str, Any]]


def check_files(inputs: dict[str, Any], outputs: dict[str, Any]) -> None:
    """The files of a run, before any work (:mod:`photolib.outputs`): inputs must be regular files,
    no output (nor its world file) may be an input or another output, and every output must be
    replaceable (its folder exists, no directory or read-only file at its path or its world file's).

    Raises
    ------
    InputError
        What is wrong, naming the option and the file.
    """
    check_inputs(inputs)
    check_distinct(inputs, outputs)
    check_writable(outputs)


def raster_output(path: str | None, what: str = "output") -> str | None:
    """``path`` if it names a GeoTIFF (``.tif``, ``.tiff``; None passes), else :class:`~photolib.InputError`.

    >>> raster_output("o.png")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: the output must be a GeoTIFF file name ending in .tif, got 'o.png'
    """
    if path is not None and os.path.splitext(path)[1].lower() not in (".tif", ".tiff"):
        raise InputError(f"the {what} must be a GeoTIFF file name ending in .tif, got '{path}'")
    return path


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


def ground_crs(project: Project, file: str, dem: Any = None, dem_path: str | None = None) -> CRS | None:
    """The CRS of the ground coordinates: the project file's ``"crs"`` (:func:`photolib.crs.parse_crs`,
    so a geographic or unknown one is refused), which a DEM in another CRS contradicts.

    Raises
    ------
    ProjectFileError
        The ``"crs"`` cannot be used (the message names the file).
    InputError
        The DEM is in another CRS.
    """
    with naming_file(file, InputError):
        crs = parse_crs(project.crs)
    dem_crs = getattr(dem, "crs", None)
    if crs is not None and dem_crs is not None and dem_crs != crs:
        raise InputError(
            f'{dem_path}: the DEM is in {dem_crs} but {file} says "crs": {shorten(project.crs)}: '
            "give the DEM in the project's CRS (or correct the project's \"crs\")"
        )
    return crs


# --------------------------------------------------------------------------- the output grid

#: The largest output grid made without --max-cells (a 31623 x 31623 grid).
MAX_CELLS = 1e9


def add_max_cells_argument(p: argparse.ArgumentParser) -> None:
    """The option ``--max-cells N`` (default :data:`MAX_CELLS`)."""
    p.add_argument(
        "--max-cells",
        type=positive_float,
        default=MAX_CELLS,
        metavar="N",
        help=f"refuse an output grid of more than N cells (default {MAX_CELLS:.0e})",
    )


def cell_counts(xmin: float, ymin: float, xmax: float, ymax: float, gsd: float) -> tuple[float, float]:
    """(columns, rows) of a grid over the area, as floats: a size beyond any integer is infinity, still refused.

    >>> cell_counts(0, 0, 1e308, 1e308, 1e-3)
    (inf, inf)
    """
    with np.errstate(over="ignore", invalid="ignore"):
        cols, rows = (float(np.ceil(max(extent, 0.0) / gsd)) + 1.0 for extent in (xmax - xmin, ymax - ymin))
    return cols, rows


def check_grid_size(
    cols: float, rows: float, gsd: float, max_cells: float, bytes_per_cell: int | Callable[[], int]
) -> None:
    """Refuse an output grid of more than ``max_cells`` cells (``--max-cells``), before it is allocated,
    saying what it would need (``bytes_per_cell``: a number, or a function asked only then).

    >>> check_grid_size(40000.0, 30000.0, 0.05, MAX_CELLS, 3)
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: the output grid would have 40000 x 30000 cells of 0.05 m (1.2e+09 cells, about 3.6 GB of pixels), more than --max-cells 1e+09: give a larger --gsd or smaller --bounds (or raise --max-cells)
    """
    cells = cols * rows
    if not math.isfinite(cells):
        raise InputError(
            f"the output grid would have more cells than can be counted (cells of {gsd:g} m): "
            "give smaller --bounds or a larger --gsd"
        )
    if cells > max_cells:
        per_cell = bytes_per_cell() if callable(bytes_per_cell) else bytes_per_cell
        raise InputError(
            f"the output grid would have {cols:.0f} x {rows:.0f} cells of {gsd:g} m ({cells:.3g} cells, about "
            f"{cells * per_cell / 1e9:.3g} GB of pixels), more than --max-cells {max_cells:.3g}: "
            "give a larger --gsd or smaller --bounds (or raise --max-cells)"
        )


def check_cell_size(gsd: float, why: str) -> None:
    """Refuse a default cell size (one the command derived) that is not finite or is over :data:`MAX_GSD`,
    saying ``why`` it came out so (a plane far from the camera, a footprint too large).

    >>> check_cell_size(3.3e305, "the plane Z = -1e+308 m is 1e+308 m below the camera; give the height of the ground")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: the output's cell size would be 3.3e+305 m, more than 10000 m: the plane Z = -1e+308 m is 1e+308 m below the camera; give the height of the ground
    """
    if not (math.isfinite(gsd) and gsd <= MAX_GSD):
        raise InputError(f"the output's cell size would be {gsd:.3g} m, more than {MAX_GSD:g} m: {why}")


def no_data(err: TextIO, target: object, shares: str, missed: str = "the photo") -> int:
    """Say on ``err`` that no cell of the written ``target`` has data (``shares``: why, per cell code);
    returns :data:`EXIT_FAILED`, the exit status of ``rectify``, ``ortho`` and ``mosaic`` then."""
    print(f"{target}: every cell is nodata ({shares}): the area misses {missed} or the DEM; check --bounds", file=err)
    return EXIT_FAILED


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
    files : callable
        ``files(args)`` gives the run's (inputs, outputs) (:data:`Files`), which
        :func:`run_command` checks (:func:`check_files`) before ``run`` does any work; it raises
        :class:`~photolib.PhotolibError` for an output of the wrong kind. Files found only while
        the command runs (``match`` and ``mosaic``'s images) are checked by the command then,
        before anything is computed.
    """

    name: str
    summary: str
    description: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace, TextIO, TextIO], int]
    files: Callable[[argparse.Namespace], Files]


def plain(message: str, limit: int = MESSAGE_LIMIT) -> str:
    """``message`` on one line, cut to ``limit`` characters.

    >>> plain("a\\n  b" + "c" * 500, 12)
    'a bccccc ...'
    """
    text = " ".join(message.split())
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def run_command(command: Command, args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``command`` inside the error boundary: any exception becomes ``error: ...`` on ``err`` and exit 2.

    First its options (:func:`check_options`) and its files (:attr:`Command.files`,
    :func:`check_files`) are checked, before any work. A :class:`~photolib.PhotolibError` says
    what is wrong with the input; anything else is named by its class (an unexpected failure, but
    still no traceback). A closed output pipe (``python -m photolib intersect FILE | head``) stops
    the command quietly.
    """
    try:
        check_options(args)
        check_files(*command.files(args))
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
