"""``python -m photolib intersect``: space intersection of the points of a project file.

Every point seen in two or more oriented photos is intersected by the collinearity equations
(iterative least squares, default) or by the DLT; the points seen in the same photos are
computed together. CSV to stdout (see ``--help``).
"""

from __future__ import annotations

import argparse
from typing import TextIO

import numpy as np

from photolib import (
    PhotolibError,
    Project,
    ProjectFileError,
    collinearity_intersection,
    dlt_from_orientation,
    dlt_intersection,
    load_project,
)

from .common import Command, add_sigma0_argument, cells, write_results

__all__ = ["COMMAND", "add_arguments", "run", "DLT_COLUMNS", "COLLINEARITY_COLUMNS"]

_HELP = """\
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

#: CSV columns of ``--method dlt``.
DLT_COLUMNS = ("point", "X", "Y", "Z", "n_photos", "max_residual", "condition")
#: CSV columns of ``--method collinearity``.
COLLINEARITY_COLUMNS = (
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
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``intersect``."""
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
    add_sigma0_argument(p, "blunder test")
    p.add_argument("--points", metavar="ID", nargs="+", help="only these point ids")


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``intersect``; returns the exit status (unusable input is raised as PhotolibError)."""
    project = load_project(args.file)
    ids = _point_ids(args, project)
    if args.normalize and args.method != "dlt":
        raise ProjectFileError("--normalize applies to --method dlt only")
    rows: dict[str, list[str]] = {}
    failures: dict[str, str] = {}
    for photo_ids, pts in _groups(project, ids, failures).items():
        photos = [project.photos[i] for i in photo_ids]
        xy = np.array([[project.points[p][i] for i in photo_ids] for p in pts])
        try:
            compute = _dlt_rows if args.method == "dlt" else _collinearity_rows
            compute(args, photos, pts, xy, rows, failures)
        except PhotolibError as e:  # a problem of the whole group, e.g. coinciding photos
            for pid in pts:
                failures[pid] = str(e)
    columns = DLT_COLUMNS if args.method == "dlt" else COLLINEARITY_COLUMNS
    table = [rows[pid] for pid in ids if pid in rows]
    failed = [f"point {pid}: {failures[pid]}" for pid in ids if pid in failures]
    return write_results(out, err, [(columns, table)], failed)


def _point_ids(args: argparse.Namespace, project: Project) -> list[str]:
    """The points to intersect: ``--points``, or all of the file's."""
    if args.points:
        missing = [i for i in args.points if i not in project.points]
        if missing:
            raise ProjectFileError(f"{args.file}: no point(s) {', '.join(missing)} in the file")
        return list(args.points)
    if not project.points:
        raise ProjectFileError(f"{args.file}: the file has no points to intersect")
    return list(project.points)


def _groups(project: Project, ids: list[str], failures: dict[str, str]) -> dict[tuple[str, ...], list[str]]:
    """The points by the tuple of oriented photos they are seen in; those in fewer than two go to ``failures``."""
    groups: dict[tuple[str, ...], list[str]] = {}
    for pid in ids:
        photo_ids = [i for i in project.points[pid] if i in project.photos]  # oriented photos only
        if len(photo_ids) < 2:
            failures[pid] = f"seen in {len(photo_ids)} oriented photo(s); intersection needs at least two"
            continue
        groups.setdefault(tuple(photo_ids), []).append(pid)
    return groups


def _dlt_rows(args, photos, pts, xy, rows, failures) -> None:
    """DLT intersection of the points ``pts`` seen in ``photos``, point by point (one bad point does not stop the rest)."""
    dlts = [dlt_from_orientation(ph) for ph in photos]
    for k, pid in enumerate(pts):
        try:
            r = dlt_intersection(dlts, xy[k], normalize=args.normalize)
        except PhotolibError as e:
            failures[pid] = str(e)
            continue
        max_residual, condition = float(np.abs(r.residuals[0]).max()), float(r.condition[0])
        rows[pid] = [pid, *cells(r.ground[0], 4), str(len(photos)), *cells([max_residual], 6), *cells([condition], 3)]


def _collinearity_rows(args, photos, pts, xy, rows, failures) -> None:
    """Collinearity intersection of the points ``pts`` seen in ``photos``, all at once."""
    r = collinearity_intersection(
        photos, xy, errors="flag", tol=args.tol, max_iter=args.max_iter, sigma0_prior=args.sigma0, history=False
    )
    for k, pid in enumerate(pts):
        if r.status[k] != "ok":
            failures[pid] = str(r.errors[k]).split(": ", 1)[-1]
            continue
        sus = r.suspect[k]
        rows[pid] = [
            pid,
            *cells(r.ground[k], 4),
            *cells([*r.sigma[k], r.sigma0[k]], 6),
            str(r.redundancy),
            str(len(photos)),
            str(int(r.iterations[k])),
            r.initial_method,
            *cells([float(np.abs(r.residuals[k]).max())], 6),
            f"{sus[0]}:{sus[1]}" if sus else "",
        ]


#: The ``intersect`` entry of the command table.
COMMAND = Command("intersect", "space intersection of the points in a project file", _HELP, add_arguments, run)
