"""Command line of photolib: ``python -m photolib COMMAND ...``.

Commands
--------
intersect
    Space intersection of every point of a project file that is seen in two or more
    photos, by the collinearity equations (default) or by the DLT; CSV to stdout.
monoplot
    Single-photo intersection with a DEM (the lecture's loop, or the robust ray march);
    CSV to stdout.

Exit status: 0 when every point was computed, 1 when some points failed (each one is
reported on stderr with the reason; the others are still printed), 2 when the input
cannot be used at all (a one- or two-line message on stderr, never a traceback).
"""

import argparse
import contextlib
import csv
import os
import sys

import numpy as np

from .adjustment import DEFAULT_SIGMA0_MM
from .dlt import dlt_from_orientation, dlt_intersection
from .errors import InputError, PhotolibError, ProjectFileError
from .intersection import collinearity_intersection
from .io import load_project
from .report import csv_number as _csv

__all__ = ["main", "build_parser"]

EXIT_OK, EXIT_SOME_FAILED, EXIT_UNUSABLE = 0, 1, 2

_INTERSECT_HELP = """\
Intersect the points of a project file (JSON, see photolib.io) and write CSV to stdout.

Columns, collinearity method:
  point                 point id
  X, Y, Z               ground coordinates, m
  sigma_X/Y/Z           a-posteriori standard deviations, m
  sigma0                a-posteriori standard deviation of unit weight, mm
  redundancy            2n - 3 for n photos
  n_photos              number of photos the point is seen in
  iterations            iterations until the largest change < --tol
  initial               initial values: parallax (lecture) or linear (closest point to the rays)
  max_residual          largest |image residual|, mm
  suspect               observation named by Baarda's data snooping (photo:x or photo:y), or empty
Columns, DLT method:
  point, X, Y, Z, n_photos, max_residual (mm), condition (of A^T A)

Exit status: 0 all points intersected; 1 some points failed (reported on stderr);
2 the file cannot be used.
"""


_MONOPLOT_HELP = """\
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
stderr with the reason. Exit status: 0 all points; 1 some failed; 2 unusable input.
"""


def build_parser():
    """The argparse parser of the command line."""
    parser = argparse.ArgumentParser(
        prog="python -m photolib", description="Analytical photogrammetry, chapter 5: space intersection."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    p = sub.add_parser(
        "intersect",
        help="space intersection of the points in a project file",
        description=_INTERSECT_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="project file (JSON)")
    p.add_argument(
        "--method",
        choices=("collinearity", "dlt"),
        default="collinearity",
        help="collinearity: iterative least squares (default); dlt: the linear DLT system",
    )
    p.add_argument("--normalize", action="store_true", help="DLT only: solve in normalised coordinates")
    p.add_argument(
        "--tol",
        type=float,
        default=1e-5,
        help="collinearity: stop when the largest change < TOL m (default 1e-5, as the lecture)",
    )
    p.add_argument("--max-iter", type=int, default=20, help="collinearity: iteration limit (default 20)")
    p.add_argument(
        "--sigma0",
        type=float,
        default=DEFAULT_SIGMA0_MM,
        help=f"a-priori sigma of an image coordinate, mm (default {DEFAULT_SIGMA0_MM}); scales the blunder test",
    )
    p.add_argument("--points", metavar="ID", nargs="+", help="only these point ids")

    m = sub.add_parser(
        "monoplot",
        help="single-photo intersection with a DEM",
        description=_MONOPLOT_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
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
    for module in _command_modules():
        module.register(sub)
    return parser


#: Further commands, each a module with ``register(subparsers)`` and ``run(args, out, err)``.
_COMMAND_MODULES = ("photolib.cli_resect", "photolib.cli_raster")


def _command_modules():
    import importlib

    found = []
    for name in _COMMAND_MODULES:
        try:
            found.append(importlib.import_module(name))
        except ModuleNotFoundError as e:
            if e.name != name:
                raise
    return found


def _intersect(args, out, err):
    project = load_project(args.file)
    ids = list(project.points)
    if args.points:
        missing = [i for i in args.points if i not in project.points]
        if missing:
            raise ProjectFileError(f"{args.file}: no point(s) {', '.join(missing)} in the file")
        ids = list(args.points)
    if not ids:
        raise ProjectFileError(f"{args.file}: the file has no points to intersect")
    if args.normalize and args.method != "dlt":
        raise ProjectFileError("--normalize applies to --method dlt only")

    rows, failures = {}, {}
    groups = {}
    for pid in ids:
        photo_ids = [i for i in project.points[pid] if i in project.photos]  # oriented photos only
        if len(photo_ids) < 2:
            failures[pid] = f"seen in {len(photo_ids)} oriented photo(s); intersection needs at least two"
            continue
        groups.setdefault(tuple(photo_ids), []).append(pid)
    for photo_ids, pts in groups.items():
        photos = [project.photos[i] for i in photo_ids]
        xy = np.array([[project.points[p][i] for i in photo_ids] for p in pts])
        try:
            _intersect_group(args, photos, pts, xy, rows, failures)
        except PhotolibError as e:  # a problem of the whole group, e.g. coinciding photos
            for pid in pts:
                failures[pid] = str(e)
    if args.method == "dlt":
        header = ["point", "X", "Y", "Z", "n_photos", "max_residual", "condition"]
    else:
        header = [
            "point",
            "X",
            "Y",
            "Z",
            "sigma_X",
            "sigma_Y",
            "sigma_Z",
            "sigma0",
            "redundancy",
            "n_photos",
            "iterations",
            "initial",
            "max_residual",
            "suspect",
        ]
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    for pid in ids:
        if pid in rows:
            writer.writerow(rows[pid])
    for pid in ids:
        if pid in failures:
            print(f"point {pid}: {failures[pid]}", file=err)
    return EXIT_SOME_FAILED if failures else EXIT_OK


def _intersect_group(args, photos, pts, xy, rows, failures):
    """Intersect the points ``pts`` seen in the same ``photos``; fill ``rows`` and ``failures``."""
    if args.method == "dlt":
        for k, pid in enumerate(pts):  # point by point, so that one bad point does not stop the rest
            try:
                r = dlt_intersection([dlt_from_orientation(ph) for ph in photos], xy[k], normalize=args.normalize)
            except PhotolibError as e:
                failures[pid] = str(e)
                continue
            X = r.ground[0]
            rows[pid] = [
                pid,
                _csv(X[0], 4),
                _csv(X[1], 4),
                _csv(X[2], 4),
                str(len(photos)),
                _csv(float(np.abs(r.residuals[0]).max()), 6),
                _csv(float(r.condition[0]), 3),
            ]
    else:
        r = collinearity_intersection(
            photos, xy, errors="flag", tol=args.tol, max_iter=args.max_iter, sigma0_prior=args.sigma0, history=False
        )
        for k, pid in enumerate(pts):
            if r.status[k] != "ok":
                failures[pid] = str(r.errors[k]).split(": ", 1)[-1]
                continue
            X, s = r.ground[k], r.sigma[k]
            sus = r.suspect[k]
            rows[pid] = [
                pid,
                _csv(X[0], 4),
                _csv(X[1], 4),
                _csv(X[2], 4),
                _csv(s[0], 6),
                _csv(s[1], 6),
                _csv(s[2], 6),
                _csv(r.sigma0[k], 6),
                str(r.redundancy),
                str(len(photos)),
                str(int(r.iterations[k])),
                r.initial_method,
                _csv(float(np.abs(r.residuals[k]).max()), 6),
                f"{sus[0]}:{sus[1]}" if sus else "",
            ]


def _read_points_csv(path):
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            if reader.fieldnames is None or not {"point", "x", "y"} <= set(reader.fieldnames):
                raise InputError(f"{path}: the CSV must have a header with columns point,x,y (mm)")
            ids, xy = [], []
            for line, row in enumerate(reader, start=2):
                try:
                    x, y = float(row["x"]), float(row["y"])
                except (TypeError, ValueError):
                    raise InputError(f"{path}, line {line}: x and y must be numbers (mm)") from None
                if not (np.isfinite(x) and np.isfinite(y)):
                    raise InputError(f"{path}, line {line}: x and y must be finite")
                ids.append(row["point"])
                xy.append((x, y))
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    if not ids:
        raise InputError(f"{path}: no points in the CSV")
    return ids, np.array(xy)


def _monoplot(args, out, err):
    from .dem import read_dem
    from .monoplot import monoplot

    project = load_project(args.file)
    try:
        photo = project.photo(args.photo)
    except ProjectFileError as e:
        raise ProjectFileError(f"{args.file}: {e}") from None
    if args.points:
        ids, xy = _read_points_csv(args.points)
    else:
        ids = [p for p, obs in project.points.items() if args.photo in obs]
        if not ids:
            raise ProjectFileError(f"{args.file}: no observations on photo {args.photo!r}; give --points CSV")
        xy = np.array([project.points[p][args.photo] for p in ids])
    dem = read_dem(args.dem)
    kwargs = dict(tol=args.tol, interpolation=args.interpolation, errors="flag")
    if args.method == "lecture":
        kwargs.update(max_iter=args.max_iter, history=False)
    r = monoplot(photo, dem, xy, method=args.method, **kwargs)
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["point", "X", "Y", "Z", "iterations", "converged", "method"])
    for k, pid in enumerate(ids):
        if r.converged[k]:
            X = r.ground[k]
            writer.writerow(
                [pid, _csv(X[0], 4), _csv(X[1], 4), _csv(X[2], 4), str(int(r.iterations[k])), "true", r.method]
            )
    for k, pid in enumerate(ids):
        if not r.converged[k]:
            print(f"point {pid}: {str(r.errors[k]).split(': ', 1)[-1]}", file=err)
    return EXIT_OK if r.converged.all() else EXIT_SOME_FAILED


def main(argv=None, *, stdout=None, stderr=None):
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
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if e.code is not None else 0
    try:
        if args.command == "intersect":
            return _intersect(args, out, err)
        if args.command == "monoplot":
            return _monoplot(args, out, err)
        for module in _command_modules():
            if args.command in getattr(module, "COMMANDS", ()):
                return module.run(args, out, err)
    except PhotolibError as e:
        print(f"error: {e}", file=err)
        return EXIT_UNUSABLE
    except BrokenPipeError:  # the reader closed the pipe (e.g. `| head`): stop quietly
        with contextlib.suppress(OSError):
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (kept open until the process exits)
        return EXIT_OK
    parser.error(f"unknown command {args.command!r}")  # pragma: no cover
    return EXIT_UNUSABLE  # pragma: no cover
