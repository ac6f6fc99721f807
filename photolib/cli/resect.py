"""``python -m photolib resect``: space resection of one photo from ground control points.

The computations are :func:`photolib.space_resection`, :func:`photolib.dlt_resection`,
:func:`photolib.ransac_resection` and :func:`photolib.data_snooping`; this module only reads
the input, chooses the method and writes the tables (see ``--help``).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from typing import Any, TextIO

import numpy as np

from photolib import (
    InputError,
    ProjectFileError,
    collinearity,
    data_snooping,
    dlt_projection,
    dlt_resection,
    ransac_resection,
    space_resection,
)
from photolib.gcp import MIN_POINTS

from .common import Command, Files, add_sigma0_argument, cells, load_photo, write_results
from .gcps import GCPS, add_gcps_argument, read_gcp_csv, read_gcps

__all__ = ["COMMAND", "add_arguments", "files", "run", "read_gcp_csv", "GCPS", "PARAMETER_COLUMNS", "RESIDUAL_COLUMNS"]

_HELP = """\
Space resection of one photo: its exterior orientation (with --method dlt also its interior
orientation) from ground control points (GCPs).

GCPs come from the project file's "control" entries {"id": [X, Y, Z]} (m) whose image
coordinates on --photo are under "points" {"id": {"PHOTO": [x, y]}} (mm), or from a CSV
file (--gcps) with the header point,x,y,X,Y,Z. The photo must be listed under "photos" with
its "camera" (the calibrated interior orientation); its exterior orientation may be left out
(if given, it is used only by --initial file).

Output on stdout: three CSV tables separated by one blank line; the first column names each.
  parameter,value,sigma,unit
      omega, phi, kappa (in the file's angle unit), X0, Y0, Z0 (m). --method dlt adds
      x0, y0, f (mm), affinity (1), skew (mm), non_orthogonality (angle unit) and leaves
      sigma empty (the DLT gives no covariance of the orientation).
  key,value
      photo, method, n_gcps, n_used, redundancy, sigma0 (a-posteriori, mm), sigma0_prior (mm),
      iterations, initial (similarity, dlt or file), w_critical, suspect (GCP:x or GCP:y, or
      empty), rejected (GCP ids separated by ';'), max_residual (mm).
  point,vx,vy,w_x,w_y,r_x,r_y,status
      per GCP: residuals v = computed - observed (mm), Baarda's w-test statistics, redundancy
      numbers; status "used" or "rejected" (a rejected GCP's residuals are those of the final
      orientation; its w and r are empty). DLT: w and r empty.
  A script reads them with  blocks = out.strip().split("\\n\\n")  and csv.DictReader per block.

--robust: RANSAC over minimal sets of GCPs (3 for collinearity, 6 for the DLT; every set when
there are at most 500, else a seeded sample) rejects GCPs whose image residual exceeds
--threshold, then (collinearity) Baarda's data snooping rejects GCPs one at a time while a
w-test fails; the tables show the fit without them.

Exit status: 0 orientation computed, every GCP passes the w-test; 1 orientation computed, but a
GCP is a suspected blunder (w-test above w_critical, without --robust) or was rejected (--robust),
each reported on stderr; 2 the input cannot be used (unknown photo, fewer GCPs than the method
needs, collinear or coplanar GCPs for the DLT, no convergence, malformed file or CSV).
"""

#: Columns of the first and the third table (the second is key,value).
PARAMETER_COLUMNS = ("parameter", "value", "sigma", "unit")
RESIDUAL_COLUMNS = ("point", "vx", "vy", "w_x", "w_y", "r_x", "r_y", "status")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``resect``."""
    p.add_argument("file", metavar="FILE", help="project file (JSON, see photolib.io) with the photo's camera")
    p.add_argument("--photo", required=True, metavar="ID", help="id of the photo to orient")
    add_gcps_argument(p)
    p.add_argument(
        "--method",
        choices=("collinearity", "dlt"),
        default="collinearity",
        help="collinearity: Gauss-Newton with the calibrated camera, >= 3 GCPs (default); "
        "dlt: the 11-parameter DLT, >= 6 non-coplanar GCPs, no camera needed",
    )
    p.add_argument("--robust", action="store_true", help="find and reject wrong GCPs (RANSAC, data snooping)")
    p.add_argument(
        "--initial",
        choices=("auto", "similarity", "dlt", "file"),
        default="auto",
        help="collinearity: initial values from the DLT and/or a 2D similarity (auto, default), "
        "or the photo's orientation in the file",
    )
    add_sigma0_argument(p, "w-test")
    p.add_argument("--max-iter", type=int, default=20, help="collinearity: iteration limit (default 20)")
    p.add_argument(
        "--threshold",
        type=float,
        default=None,
        help="--robust: RANSAC inlier threshold on a GCP's image residual, mm (default 20 * sigma0)",
    )
    p.add_argument("--seed", type=int, default=0, help="--robust: seed of the RANSAC sampling (default 0)")


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``resect``; returns the exit status (unusable input is raised as PhotolibError)."""
    project, points, camera = load_photo(args, "camera")
    ids, xy, ground = read_gcps(args, project, points)
    need = MIN_POINTS[args.method] + (1 if args.robust else 0)
    if len(ids) < need:
        raise InputError(
            f"--method {args.method}{' --robust' if args.robust else ''} needs at least {need} "
            f"GCPs, got {len(ids)} on photo {args.photo!r}"
        )
    unit = project.angle_unit
    if args.method == "dlt":
        if args.initial != "auto":
            raise InputError("--initial applies to --method collinearity only")
        return _run_dlt(args, ids, xy, ground, unit, out, err)
    initial = args.initial
    if initial == "file":
        if args.photo in project.unoriented:
            raise ProjectFileError(f"{args.file}: photo {args.photo!r} has no exterior orientation for --initial file")
        initial = project.photos[args.photo]
    return _run_collinearity(args, camera, ids, xy, ground, initial, unit, out, err)


# --------------------------------------------------------------------------- collinearity


def _run_collinearity(args, camera, ids, xy, ground, initial, unit, out, err) -> int:
    kw = dict(sigma0_prior=args.sigma0, max_iter=args.max_iter, initial=initial, name=args.photo)
    messages, rejected = [], []
    if args.robust:
        r = _robust_collinearity(args, camera, ids, xy, ground, kw, messages, rejected)
    else:
        r = space_resection(camera, xy, ground, ids=ids, **kw)
    if r.suspect is not None:
        pid, axis, w = r.suspect
        messages.append(
            f"point {pid}: suspected blunder in {axis} (w = {w:.2f}, critical {r.w_critical:.2f})"
            + ("" if args.robust else "; rerun with --robust to reject it")
        )
    params = []
    for name, value, sigma, u in r.parameter_table(unit):
        d = 4 if u == "m" else (6 if u == "deg" else 8)
        params.append([name, *cells([value, sigma], d), u])
    keys = _summary(
        args,
        "collinearity",
        ids,
        r,
        sigma0_prior=r.sigma0_prior,
        iterations=r.iterations,
        initial="file" if r.initial_method == "given" else r.initial_method,
        w_critical=cells([r.w_critical], 3)[0],
        suspect=f"{r.suspect[0]}:{r.suspect[1]}" if r.suspect else "",
        rejected=rejected,
        max_residual=r.max_residual,
    )
    v_all = collinearity(r.photo, ground, check=False) - xy
    used = {pid: j for j, pid in enumerate(r.point_ids)}
    rows = []
    for k, pid in enumerate(ids):
        if pid in used:
            j = used[pid]
            rows.append([pid, *cells(v_all[k], 6), *cells([*r.w[j], *r.redundancy_numbers[j]], 3), "used"])
        else:
            rows.append(_residual_row(pid, v_all[k], "rejected"))
    return _finish(out, err, params, keys, rows, messages)


def _robust_collinearity(args, camera, ids, xy, ground, kw, messages, rejected):
    """RANSAC, then data snooping on the GCPs RANSAC kept; extends ``messages`` and ``rejected``."""
    rr = ransac_resection(camera, xy, ground, ids=ids, threshold=args.threshold, seed=args.seed, **kw)
    messages += _ransac_messages(rr, ids)
    rejected += rr.outliers
    out = set(rejected)
    keep = [i for i in range(len(ids)) if ids[i] not in out]
    ds = data_snooping(camera, xy[keep], ground[keep], ids=[ids[i] for i in keep], **kw)
    for j in ds.rejected:
        messages.append(
            f"point {j.point}: rejected by data snooping (w_{j.axis} = {j.w:.2f}, critical {ds.resection.w_critical:.2f})"
        )
    rejected += [j.point for j in ds.rejected]
    return ds.resection


def _ransac_messages(rr, ids: list[str]) -> list[str]:
    at = {pid: k for k, pid in enumerate(ids)}
    return [
        f"point {pid}: rejected by RANSAC (image residual {rr.residual_norms[at[pid]]:.4f} mm "
        f"> threshold {rr.threshold:g} mm)"
        for pid in rr.outliers
    ]


# --------------------------------------------------------------------------- DLT


def _run_dlt(args, ids, xy, ground, unit, out, err) -> int:
    messages, rejected = [], []
    if args.robust:
        rr = ransac_resection(
            None, xy, ground, ids=ids, method="dlt", threshold=args.threshold, seed=args.seed, sigma0_prior=args.sigma0
        )
        messages += _ransac_messages(rr, ids)
        rejected = list(rr.outliers)
        r = rr.resection
    else:
        r = dlt_resection(xy, ground, ids=ids, name=args.photo)
    params = _dlt_parameters(r.decompose(name=args.photo), unit)
    keys = _summary(
        args,
        "dlt",
        ids,
        r,
        sigma0_prior=args.sigma0,
        rejected=rejected,
        max_residual=float(np.abs(r.residuals).max()),
    )
    v_all = dlt_projection(r.params, ground) - xy
    used = set(r.point_ids)
    rows = [_residual_row(pid, v_all[k], "used" if pid in used else "rejected") for k, pid in enumerate(ids)]
    return _finish(out, err, params, keys, rows, messages)


def _dlt_parameters(d, unit: str) -> list[list[str]]:
    """The parameter table of a decomposed DLT: angles in ``unit``, centre (m), interior orientation."""
    conv = math.degrees if unit == "deg" else float
    ad = 6 if unit == "deg" else 8
    params = [
        [n, *cells([conv(a)], ad), "", unit] for n, a in zip(("omega", "phi", "kappa"), (d.omega, d.phi, d.kappa))
    ]
    params += [[n, *cells([c], 4), "", "m"] for n, c in zip(("X0", "Y0", "Z0"), d.centre)]
    params += [[n, *cells([v], 4), "", "mm"] for n, v in (("x0", d.x0), ("y0", d.y0), ("f", d.f))]
    params += [
        ["affinity", *cells([d.affinity], 6), "", "1"],
        ["skew", *cells([d.skew], 6), "", "mm"],
        ["non_orthogonality", *cells([conv(math.radians(d.non_orthogonality_deg))], ad), "", unit],
    ]
    return params


# --------------------------------------------------------------------------- output


def _summary(
    args: argparse.Namespace,
    method: str,
    ids: list[str],
    r: Any,
    *,
    sigma0_prior: float,
    rejected: Sequence[str],
    max_residual: float,
    iterations: Any = "",
    initial: str = "",
    w_critical: str = "",
    suspect: str = "",
) -> list[tuple[str, Any]]:
    """The key,value table (see ``--help``)."""
    return [
        ("photo", args.photo),
        ("method", method),
        ("n_gcps", len(ids)),
        ("n_used", len(r.point_ids)),
        ("redundancy", r.redundancy),
        ("sigma0", cells([r.sigma0], 6)[0]),
        ("sigma0_prior", cells([sigma0_prior], 6)[0]),
        ("iterations", iterations),
        ("initial", initial),
        ("w_critical", w_critical),
        ("suspect", suspect),
        ("rejected", ";".join(rejected)),
        ("max_residual", cells([max_residual], 6)[0]),
    ]


def _residual_row(pid: str, v: np.ndarray, status: str) -> list[str]:
    """A GCP's row with its residuals and empty w and r."""
    return [pid, *cells(v, 6), "", "", "", "", status]


def _finish(out: TextIO, err: TextIO, params: list, keys: list, rows: list, messages: list[str]) -> int:
    """Write the three CSV tables of ``--help``, separated by one blank line, and report ``messages``."""
    tables = [(PARAMETER_COLUMNS, params), (("key", "value"), [[k, str(v)] for k, v in keys]), (RESIDUAL_COLUMNS, rows)]
    return write_results(out, err, tables, messages)


def files(args: argparse.Namespace) -> Files:
    """The files of a run (:attr:`photolib.cli.common.Command.files`): only inputs, the results go to stdout."""
    return ({"the project file": args.file, "--gcps": args.gcps}, {})


#: The ``resect`` entry of the command table.
COMMAND = Command("resect", "space resection of one photo from ground control points", _HELP, add_arguments, run, files)
