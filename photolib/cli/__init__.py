"""Command line of photolib: ``python -m photolib COMMAND ...`` (console script ``photolib``).

Commands
--------
intersect
    Space intersection of every point of a project file that is seen in two or more
    photos, by the collinearity equations (default) or by the DLT; CSV to stdout.
monoplot
    Single-photo intersection with a DEM (the lecture's loop, or the robust ray march);
    CSV to stdout.
resect
    Space resection of one photo from ground control points; three CSV tables to stdout.
rectify, ortho
    Object-space rectification onto a plane (from the orientation, or ``--model homography|dlt``
    fitted to the photo's GCPs), orthophoto on a DEM; a GeoTIFF and its world file.
match, mosaic
    Automatic tie points as a project file for intersect; the orthophoto mosaic of the photos.
import
    Another tool's project (OpenDroneMap, OpenSfM, COLMAP, orthority, photos' EXIF) as a project file.

Each command is one entry of :data:`COMMANDS` (a :class:`~photolib.cli.common.Command`: name,
help texts, arguments, run), in its own module; what they share is in :mod:`photolib.cli.common`
(the error boundary), :mod:`~photolib.cli.project` (project files), :mod:`~photolib.cli.tables`
(CSV in and out), :mod:`~photolib.cli.gcps` (ground control points for resect and rectify),
:mod:`~photolib.outputs` (checked inputs, atomic outputs) and
:mod:`~photolib.interrupts` (Ctrl-C and SIGTERM).

Every command declares its files (:attr:`~photolib.cli.common.Command.files`), which
:func:`~photolib.cli.common.run_command` checks before any work: no output (nor the world file
beside a raster) may be an input or another output, and every output must be replaceable (its
folder exists; no directory, special file or read-only file at it). The writers (``rectify``,
``ortho``, ``match``, ``mosaic``) write through :class:`~photolib.outputs.AtomicOutputs`.

Exit status: 0 when every point was computed (every file written), 1 when some points failed
(each one is reported on stderr with the reason; the others are still printed) or a file was
written without data (``rectify``, ``ortho``, ``mosaic``: no cell has data; ``match``: a pair of
overlapping photos gave no tie point), 2 when the input cannot be used at all (a one- or
two-line message on stderr, never a traceback, nothing written), 130 and 143 when interrupted
by SIGINT (Ctrl-C) and SIGTERM (unfinished outputs removed).

>>> sorted(COMMANDS)
['import', 'intersect', 'match', 'monoplot', 'mosaic', 'ortho', 'rectify', 'resect']
>>> build_parser().parse_args(["ortho", "p.json", "--photo", "1", "--image", "i.png", "--dem", "d.tif",
...                            "--out", "o.tif", "--bounds", "-1e2", "-.5", "1000", "1E3"]).bounds
[-100.0, -0.5, 1000.0, 1000.0]
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import re
import sys
import warnings
from collections.abc import Iterator, Sequence
from typing import TextIO

from photolib.interrupts import Interrupted, handling_interrupts

from . import importer, intersect, match, monoplot, mosaic, raster, resect
from .common import EXIT_FAILED, EXIT_OK, EXIT_UNUSABLE, Command, run_command

__all__ = [
    "main",
    "build_parser",
    "COMMANDS",
    "EXIT_OK",
    "EXIT_FAILED",
    "EXIT_UNUSABLE",
    "EXIT_SIGINT",
    "EXIT_SIGTERM",
]

#: Exit status after SIGINT (Ctrl-C) and SIGTERM: 128 + the signal number.
EXIT_SIGINT, EXIT_SIGTERM = 130, 143

#: The command table: every sub-command, in the order of ``--help``.
COMMANDS: dict[str, Command] = {
    c.name: c
    for c in (intersect.COMMAND, monoplot.COMMAND, resect.COMMAND, raster.RECTIFY, raster.ORTHO)
    + (match.COMMAND, mosaic.COMMAND, importer.COMMAND)
}

#: A negative number as a value (``--bounds -1e2 0 1000 1000``), exponents and leading dots included.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class _Parser(argparse.ArgumentParser):
    """argparse, reading ``-1e2`` or ``-.5`` as a number rather than as an option."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:
        """A usage error in two lines (not the whole usage), exit status 2."""
        self.exit(EXIT_UNUSABLE, f"{self.prog}: error: {message}\nsee: {self.prog} --help\n")


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser of the command line, with a sub-parser per entry of :data:`COMMANDS`."""
    parser = _Parser(prog="python -m photolib", description="Analytical photogrammetry, chapter 5: space intersection.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for command in COMMANDS.values():
        p = sub.add_parser(
            command.name,
            help=command.summary,
            description=command.description,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        command.add_arguments(p)
    return parser


@contextlib.contextmanager
def _quiet_libraries(err: TextIO) -> Iterator[None]:
    """No tifffile log lines and no numpy RuntimeWarnings on stderr; other warnings as one plain line."""
    log = logging.getLogger("tifffile")
    handler, propagate = logging.NullHandler(), log.propagate
    log.addHandler(handler)
    log.propagate = False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            warnings.showwarning = lambda message, *rest, **kw: print(f"warning: {message}", file=err)
            yield
    finally:
        log.removeHandler(handler)
        log.propagate = propagate


def main(argv: Sequence[str] | None = None, *, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """Run the command line; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).
    stdout, stderr : file-like, optional
        Streams (default the process's); argparse's usage and help go to them too.
    """
    out = stdout if stdout is not None else sys.stdout
    err = stderr if stderr is not None else sys.stderr
    with handling_interrupts():
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                args = build_parser().parse_args(argv)
        except SystemExit as e:  # --help (0) or a usage error (2), already printed by argparse
            return int(e.code) if isinstance(e.code, int) else EXIT_OK
        except KeyboardInterrupt as e:
            return _interrupted(e, err)
        try:
            with _quiet_libraries(err):
                return run_command(COMMANDS[args.command], args, out, err)
        except KeyboardInterrupt as e:
            return _interrupted(e, err)


def _interrupted(e: KeyboardInterrupt, err: TextIO) -> int:
    status = e.status if isinstance(e, Interrupted) else EXIT_SIGINT
    with contextlib.suppress(Exception):
        print(f"interrupted ({'SIGTERM' if status == EXIT_SIGTERM else 'SIGINT'})", file=err)
    return status
