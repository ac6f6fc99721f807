"""``python -m photolib monoplot``: single-photo intersection with a DEM.

The image points of one photo (the project file's observations, or a CSV file) are intersected
with a DEM by the lecture's loop or the robust ray march (:func:`photolib.monoplot`); CSV to
stdout (see ``--help``).
"""

from __future__ import annotations

import argparse
from typing import TextIO

import numpy as np

from photolib import ProjectFileError, monoplot, read_dem

from .common import Command, Files, ground_crs, load_photo, reading, write_results
from .project import Observations
from .tables import Constant, Count, Number, PointTable, Table, Text, read_points_csv

__all__ = ["COMMAND", "add_arguments", "files", "run", "COLUMNS", "IMAGE_POINTS"]

_HELP = """\
Monoplotting: intersect image rays of one photo with a DEM and write CSV to stdout.

Image points come from the project file's observations on --photo, or from a CSV file
with the header point,x,y (image coordinates in mm).

Columns:
  point          point id
  X, Y, Z        ground coordinates, m
  iterations     passes of the lecture loop, or refinement steps of the robust march
  converged      true/false
  method         lecture or robust

Points that fail (the loop oscillates on a steep slope facing the camera, lands on a
hidden surface, the ray leaves the DEM or points above the horizon) are reported on
stderr with the reason. Refused: a project "crs" that is not a projected CRS in metres, a DEM
in another CRS. Exit status: 0 all points; 1 some failed; 2 unusable input.
"""

#: CSV columns of the output.
COLUMNS = ("point", "X", "Y", "Z", "iterations", "converged", "method")
#: The ``--points`` CSV file (as strict as resect's ``--gcps``: ids stripped, none empty or repeated).
IMAGE_POINTS = PointTable("point", ("point", "x", "y"), "mm")


def add_arguments(m: argparse.ArgumentParser) -> None:
    """The arguments of ``monoplot``."""
    m.add_argument("file", metavar="FILE", help="project file (JSON) with the photo's orientation")
    m.add_argument("--photo", required=True, metavar="ID", help="id of the photo in the project file")
    m.add_argument("--dem", required=True, metavar="DEM", help="DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif)")
    m.add_argument(
        "--points", metavar="CSV", help="CSV with columns point,x,y (mm); default: the file's observations on --photo"
    )
    m.add_argument(
        "--method",
        choices=("lecture", "robust"),
        default="lecture",
        help="lecture: iterate inverse collinearity and DEM height (default); robust: march along "
        "the ray to the first surface crossing",
    )
    m.add_argument("--tol", type=float, default=0.001, help="convergence tolerance, m (default 0.001)")
    m.add_argument("--max-iter", type=int, default=50, help="lecture loop: iteration limit (default 50)")
    m.add_argument(
        "--interpolation",
        choices=("bilinear", "bicubic", "nearest"),
        default="bilinear",
        help="DEM interpolation (default bilinear)",
    )


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``monoplot``; returns the exit status (unusable input is raised as PhotolibError)."""
    project, points, photo = load_photo(args, "photo")
    ids, xy = read_points_csv(args.points, IMAGE_POINTS) if args.points else _observations(args, points)
    with reading(args.dem, "the DEM"):
        dem = read_dem(args.dem)
    ground_crs(project, args.file, dem, args.dem)  # the DEM's heights at the project's X, Y
    kwargs = dict(tol=args.tol, interpolation=args.interpolation, errors="flag")
    if args.method == "lecture":
        kwargs.update(max_iter=args.max_iter, history=False)
    r = monoplot(photo, dem, xy, method=args.method, **kwargs)
    done = np.flatnonzero(r.converged)
    table = Table(
        COLUMNS,
        [
            Text([ids[k] for k in done.tolist()]),
            *(Number(r.ground[done, c], 4) for c in range(3)),
            Count(np.asarray(r.iterations)[done].astype(np.int64)),
            Constant("true"),
            Constant(r.method),
        ],
    )
    failed = [f"point {ids[k]}: {str(r.errors[k]).split(': ', 1)[-1]}" for k in np.flatnonzero(~r.converged).tolist()]
    return write_results(out, err, [table], failed)


def _observations(args: argparse.Namespace, points: Observations) -> tuple[list[str], np.ndarray]:
    """The ids and image coordinates (mm) of the project file's points observed on ``--photo``."""
    at, xy = points.on_photo(args.photo)
    if not at.size:
        raise ProjectFileError(f"{args.file}: no observations on photo {args.photo!r}; give --points CSV")
    return [points.ids[k] for k in at.tolist()], xy


def files(args: argparse.Namespace) -> Files:
    """The files of a run (:attr:`photolib.cli.common.Command.files`): only inputs, the results go to stdout."""
    return ({"the project file": args.file, "--dem": args.dem, "--points": args.points}, {})


#: The ``monoplot`` entry of the command table.
COMMAND = Command("monoplot", "single-photo intersection with a DEM", _HELP, add_arguments, run, files)
