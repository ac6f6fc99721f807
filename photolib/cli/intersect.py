"""``python -m photolib intersect``: space intersection of the points of a project file.

Every point seen in two or more oriented photos is intersected by the collinearity equations
(iterative least squares, default) or by the DLT; the points seen in the same photos are
computed together, by one call of the vectorised library per block of :data:`CHUNK` points
(the points come as arrays from :mod:`photolib.cli.project`, the CSV goes out in blocks through
:mod:`photolib.cli.tables`: no Python object per point on the way). CSV to stdout (see ``--help``).
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator, Sequence
from typing import TextIO

import numpy as np

from photolib import (
    PhotolibError,
    Project,
    ProjectFileError,
    collinearity_intersection,
    dlt_from_orientation,
    dlt_intersection,
)

from .common import Command, Files, add_sigma0_argument, load_project_file, write_results
from .project import Observations
from .tables import Count, Number, Table, Text

__all__ = ["COMMAND", "add_arguments", "files", "run", "DLT_COLUMNS", "COLLINEARITY_COLUMNS"]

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
    p.add_argument(
        "--normalize",
        action="store_true",
        help="DLT only: solve in normalised coordinates (Hartley's, over the points seen in the same photos)",
    )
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
    project, points = load_project_file(args.file)
    order, unique = _selection(args, points)
    if args.normalize and args.method != "dlt":
        raise ProjectFileError("--normalize applies to --method dlt only")
    results = _Results(unique.size, args.method)
    for photo_ids, at, xy in _groups(project, points, unique, results):
        photos = [project.photos[i] for i in photo_ids]
        try:
            if args.method == "dlt":
                _dlt(args, photos, at, xy, results)
            else:
                _collinearity(args, photos, at, xy, results)
        except PhotolibError as e:  # a problem of the whole group, e.g. coinciding photos
            results.ok[at] = False
            results.fail(at, str(e))
    ids = points.ids if not args.points else [points.ids[k] for k in unique.tolist()]
    return results.write(out, err, ids, order)


def _selection(args: argparse.Namespace, points: Observations) -> tuple[np.ndarray, np.ndarray]:
    """The points to intersect, ``--points`` or all of the file's: the output order as positions in
    ``unique`` (repeats allowed), and ``unique``, the distinct points' positions in the file."""
    n = len(points.ids)
    if not args.points:
        if not n:
            raise ProjectFileError(f"{args.file}: the file has no points to intersect")
        return np.arange(n), np.arange(n)
    index = points.index()
    missing = [i for i in args.points if i not in index]
    if missing:
        raise ProjectFileError(f"{args.file}: no point(s) {', '.join(missing)} in the file")
    wanted = list(dict.fromkeys(args.points))
    position = {pid: k for k, pid in enumerate(wanted)}
    return np.array([position[i] for i in args.points]), np.array([index[i] for i in wanted])


def _groups(
    project: Project, points: Observations, unique: np.ndarray, results: _Results
) -> Iterator[tuple[tuple[str, ...], np.ndarray, np.ndarray]]:
    """Per tuple of oriented photos: its photo ids, the points seen in them (positions in ``unique``)
    and their image coordinates (M, n, 2); points in fewer than two oriented photos fail."""
    group = points.group[unique]
    by_group = np.argsort(group, kind="stable")
    first, starts = np.unique(group[by_group], return_index=True)
    merged: dict[tuple[str, ...], list[tuple[np.ndarray, int, list[int]]]] = {}
    for g, at in zip(first.tolist(), np.split(by_group, starts[1:])):
        columns = [k for k, pid in enumerate(points.groups[g]) if pid in project.photos]  # oriented photos only
        if len(columns) < 2:
            results.fail(at, f"seen in {len(columns)} oriented photo(s); intersection needs at least two")
            continue
        merged.setdefault(tuple(points.groups[g][k] for k in columns), []).append((at, g, columns))
    for photo_ids, parts in merged.items():
        at = np.concatenate([a for a, _, _ in parts])
        xy = np.concatenate([points.xy(unique[a], g, columns) for a, g, columns in parts])
        yield photo_ids, at, xy


class _Results:
    """The columns of the output of the points ``0..n-1`` (positions in ``unique``), filled group by group."""

    def __init__(self, n: int, method: str) -> None:
        self.method = method
        self.ground = np.full((n, 3), np.nan)
        self.ok = np.zeros(n, dtype=bool)
        self.failures: dict[int, str] = {}
        self.n_photos = np.zeros(n, dtype=np.int64)
        self.max_residual = np.full(n, np.nan)
        if method == "dlt":
            self.condition = np.full(n, np.nan)
        else:
            self.sigma = np.full((n, 4), np.nan)  # sigma_X, sigma_Y, sigma_Z, sigma0
            self.redundancy = np.zeros(n, dtype=np.int64)
            self.iterations = np.zeros(n, dtype=np.int64)
            self.initial = np.full(n, "", dtype=object)
            self.suspect = np.full(n, "", dtype=object)

    def fail(self, at: np.ndarray, message: str | Sequence[str]) -> None:
        """The points ``at`` failed with ``message`` (one for all, or one each)."""
        messages = [message] * len(at) if isinstance(message, str) else message
        self.failures.update(zip(np.asarray(at).tolist(), messages))

    def table(self, ids: list[str], rows: np.ndarray) -> Table:
        ground = [Number(self.ground[rows, k], 4) for k in range(3)]
        common = dict(point=Text([ids[k] for k in rows.tolist()]), n_photos=Count(self.n_photos[rows]))
        if self.method == "dlt":
            extra = [Number(self.max_residual[rows], 6), Number(self.condition[rows], 3)]
            return Table(DLT_COLUMNS, [common["point"], *ground, common["n_photos"], *extra])
        sigma = [Number(self.sigma[rows, k], 6) for k in range(4)]
        counts = [Count(self.redundancy[rows]), common["n_photos"], Count(self.iterations[rows])]
        tail = [Text(self.initial[rows]), Number(self.max_residual[rows], 6), Text(self.suspect[rows])]
        return Table(COLLINEARITY_COLUMNS, [common["point"], *ground, *sigma, *counts, *tail])

    def write(self, out: TextIO, err: TextIO, ids: list[str], order: np.ndarray) -> int:
        """The CSV of the points in ``order`` that were intersected, then the failures on ``err``."""
        rows = order[self.ok[order]]
        failed = [f"point {ids[k]}: {self.failures[k]}" for k in order[~self.ok[order]].tolist()]
        return write_results(out, err, [self.table(ids, rows)], failed)


#: Points per call of the library (its temporaries and results stay small; a multiple of its blocks).
CHUNK = 1 << 17


def _collinearity(args: argparse.Namespace, photos: list, at: np.ndarray, xy: np.ndarray, results: _Results) -> None:
    """Collinearity intersection of the points ``at`` seen in ``photos``, block by block of points."""
    for a in range(0, at.size, CHUNK):
        k, obs = at[a : a + CHUNK], xy[a : a + CHUNK]
        r = collinearity_intersection(
            photos, obs, errors="flag", tol=args.tol, max_iter=args.max_iter, sigma0_prior=args.sigma0, history=False
        )
        ok = r.status == "ok"
        bad = np.flatnonzero(~ok)
        results.fail(k[bad], [str(r.errors[i]).split(": ", 1)[-1] for i in bad.tolist()])
        good, g = k[ok], np.flatnonzero(ok)
        results.ok[good] = True
        results.ground[good] = r.ground[g]
        results.sigma[good, :3] = r.sigma[g]
        results.sigma[good, 3] = r.sigma0[g]
        results.redundancy[good] = r.redundancy
        results.n_photos[good] = len(photos)
        results.iterations[good] = r.iterations[g]
        results.initial[good] = r.initial_method
        results.max_residual[good] = np.abs(r.residuals[g]).max(axis=(1, 2))
        results.suspect[good] = [f"{s[0]}:{s[1]}" if s else "" for s in (r.suspect[i] for i in g.tolist())]


def _dlt(args: argparse.Namespace, photos: list, at: np.ndarray, xy: np.ndarray, results: _Results) -> None:
    """DLT intersection of the points ``at`` seen in ``photos``, block by block of points (with
    ``--normalize`` all at once: the normalisation is that of the group's points)."""
    dlts = [dlt_from_orientation(ph) for ph in photos]
    if _coinciding(dlts):
        dlt_intersection(dlts, xy[:1], normalize=args.normalize)  # raises the library's message for the group
    step = max(1, at.size) if args.normalize else CHUNK
    for a in range(0, at.size, step):
        _dlt_block(dlts, args.normalize, at[a : a + step], xy[a : a + step], results)


def _dlt_block(dlts: list, normalize: bool, at: np.ndarray, xy: np.ndarray, results: _Results) -> None:
    """One call of the library for the points ``at``; a point that cannot be intersected does not stop
    the others (it is found by halving and reported with its own message)."""
    good = np.arange(at.size)
    try:
        r = dlt_intersection(dlts, xy, normalize=normalize)
    except PhotolibError:
        half = at.size // 2
        failed = {**_dlt_failures(dlts, xy, normalize, good[:half]), **_dlt_failures(dlts, xy, normalize, good[half:])}
        keys = np.array(sorted(failed), dtype=np.int64)
        results.fail(at[keys], [failed[k] for k in keys.tolist()])
        good = np.setdiff1d(good, keys, assume_unique=True)
        if not good.size:
            return
        r = dlt_intersection(dlts, xy[good], normalize=normalize)
    k = at[good]
    results.ok[k] = True
    results.ground[k] = r.ground
    results.n_photos[k] = len(dlts)
    results.max_residual[k] = np.abs(r.residuals).max(axis=(1, 2))
    results.condition[k] = r.condition


def _coinciding(dlts: list) -> bool:
    """Two photos with the same perspective centre (the test of :func:`photolib.dlt_intersection`)."""
    centres = np.stack([d.centre for d in dlts])
    gaps = np.linalg.norm(centres[:, None] - centres[None], axis=-1)[np.triu_indices(len(dlts), 1)]
    return bool(np.any(gaps < 1e-6 * (1 + np.abs(centres).max())))


def _dlt_failures(dlts: list, xy: np.ndarray, normalize: bool, which: np.ndarray) -> dict[int, str]:
    """The points among ``which`` that the DLT cannot intersect, with the message of each alone."""
    if not which.size:
        return {}
    try:
        dlt_intersection(dlts, xy[which], normalize=normalize)
        return {}
    except PhotolibError as e:
        if which.size == 1:
            return {int(which[0]): str(e)}
    half = which.size // 2
    return {**_dlt_failures(dlts, xy, normalize, which[:half]), **_dlt_failures(dlts, xy, normalize, which[half:])}


def files(args: argparse.Namespace) -> Files:
    """The files of a run (:attr:`photolib.cli.common.Command.files`): only inputs, the results go to stdout."""
    return ({"the project file": args.file}, {})


#: The ``intersect`` entry of the command table.
COMMAND = Command("intersect", "space intersection of the points in a project file", _HELP, add_arguments, run, files)
