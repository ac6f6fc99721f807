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
    Object-space rectification onto a plane, orthophoto on a DEM; a GeoTIFF and its world file.

Each command is one entry of :data:`COMMANDS` (a :class:`~photolib.cli.common.Command`: name,
help texts, arguments, run), in its own module; what they share is in :mod:`photolib.cli.common`.

Exit status: 0 when every point was computed, 1 when some points failed (each one is
reported on stderr with the reason; the others are still printed), 2 when the input
cannot be used at all (a one- or two-line message on stderr, never a traceback).

>>> sorted(COMMANDS)
['intersect', 'monoplot', 'ortho', 'rectify', 'resect']
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TextIO

from . import intersect, monoplot, raster, resect
from .common import EXIT_FAILED, EXIT_OK, EXIT_UNUSABLE, Command, run_command

__all__ = ["main", "build_parser", "COMMANDS", "EXIT_OK", "EXIT_FAILED", "EXIT_UNUSABLE"]

#: The command table: every sub-command, in the order of ``--help``.
COMMANDS: dict[str, Command] = {
    c.name: c for c in (intersect.COMMAND, monoplot.COMMAND, resect.COMMAND, raster.RECTIFY, raster.ORTHO)
}


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser of the command line, with a sub-parser per entry of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(
        prog="python -m photolib", description="Analytical photogrammetry, chapter 5: space intersection."
    )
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


def main(argv: Sequence[str] | None = None, *, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """Run the command line; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).
    stdout, stderr : file-like, optional
        Streams (default the process's).
    """
    out = stdout if stdout is not None else sys.stdout
    err = stderr if stderr is not None else sys.stderr
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:  # --help (0) or a usage error (2), already printed by argparse
        return int(e.code) if e.code is not None else EXIT_OK
    return run_command(COMMANDS[args.command], args, out, err)
