"""``python -m photolib resect``: space resection of one photo from ground control points.

Picked up by :mod:`photolib.cli` (``COMMANDS``, ``register``, ``run``). The computations are
:func:`photolib.control.space_resection`, :func:`~photolib.control.dlt_resection`,
:func:`~photolib.control.ransac_resection` and :func:`~photolib.control.data_snooping`; this module
only reads the input, chooses the method and writes the tables (see ``--help``).
"""

import argparse
import csv
import math

import numpy as np

from .adjustment import DEFAULT_SIGMA0_MM
from .collinearity import collinearity
from .control import MIN_POINTS, data_snooping, dlt_resection, ransac_resection, space_resection
from .dlt import dlt_projection
from .errors import InputError, ProjectFileError
from .io import load_project
from .report import csv_number as _csv

__all__ = ["COMMANDS", "register", "run", "read_gcp_csv"]

COMMANDS = ("resect",)

EXIT_OK, EXIT_SUSPECT, EXIT_UNUSABLE = 0, 1, 2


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


def register(subparsers):
    """Add the ``resect`` command to the argparse ``subparsers``."""
    p = subparsers.add_parser(
        "resect",
        help="space resection of one photo from ground control points",
        description=_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="project file (JSON, see photolib.io) with the photo's camera")
    p.add_argument("--photo", required=True, metavar="ID", help="id of the photo to orient")
    p.add_argument(
        "--gcps",
        metavar="CSV",
        help="GCPs as CSV with columns point,x,y,X,Y,Z (mm, m); default: the file's control points observed on --photo",
    )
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
    p.add_argument(
        "--sigma0",
        type=float,
        default=DEFAULT_SIGMA0_MM,
        help=f"a-priori sigma of an image coordinate, mm (default {DEFAULT_SIGMA0_MM}); scales the w-test",
    )
    p.add_argument("--max-iter", type=int, default=20, help="collinearity: iteration limit (default 20)")
    p.add_argument(
        "--threshold",
        type=float,
        default=None,
        help="--robust: RANSAC inlier threshold on a GCP's image residual, mm (default 20 * sigma0)",
    )
    p.add_argument("--seed", type=int, default=0, help="--robust: seed of the RANSAC sampling (default 0)")


def read_gcp_csv(path):
    """GCPs from a CSV file with the header point,x,y,X,Y,Z.

    Returns
    -------
    ids : list of str
    xy : ndarray, shape (N, 2)
        Image coordinates, mm.
    ground : ndarray, shape (N, 3)
        Ground coordinates, m.

    Raises
    ------
    InputError
        Missing file or columns, a non-numeric or non-finite value (with its line), a repeated id.

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as fh:
    ...     print("point,x,y,X,Y,Z", file=fh)
    ...     print("A,10.5,-3.25,1200.0,800.0,95.5", file=fh)
    >>> ids, xy, ground = read_gcp_csv(fh.name)
    >>> ids, xy.tolist(), ground.tolist()
    (['A'], [[10.5, -3.25]], [[1200.0, 800.0, 95.5]])
    >>> os.remove(fh.name)
    """
    cols = ("point", "x", "y", "X", "Y", "Z")
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            if reader.fieldnames is None or not set(cols) <= {c.strip() for c in reader.fieldnames}:
                raise InputError(
                    f"{path}: the GCP CSV must have a header with the columns point,x,y,X,Y,Z "
                    f"(image mm, ground m); got {','.join(reader.fieldnames or [])!r}"
                )
            ids, rows = [], []
            for line, row in enumerate(reader, start=2):
                row = {(k or "").strip(): v for k, v in row.items()}
                try:
                    vals = [float(row[c]) for c in cols[1:]]
                except (TypeError, ValueError):
                    raise InputError(f"{path}, line {line}: x, y, X, Y, Z must be numbers") from None
                if not all(math.isfinite(v) for v in vals):
                    raise InputError(f"{path}, line {line}: x, y, X, Y, Z must be finite numbers")
                pid = (row["point"] or "").strip()
                if not pid:
                    raise InputError(f"{path}, line {line}: empty point id")
                if pid in ids:
                    raise InputError(f"{path}, line {line}: point {pid!r} occurs twice")
                ids.append(pid)
                rows.append(vals)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text (UTF-8) CSV file") from None
    except csv.Error as e:
        raise InputError(f"{path}: malformed CSV ({e})") from None
    if not ids:
        raise InputError(f"{path}: no GCPs in the CSV")
    a = np.array(rows)
    return ids, a[:, :2], a[:, 2:]


def _gcps_from_project(project, args):
    photo = args.photo
    ids = [p for p in project.control if p in project.points and photo in project.points[p]]
    if not ids:
        raise ProjectFileError(
            f"{args.file}: no control points observed on photo {photo!r} ({len(project.control)} 'control' "
            "entries); give their image coordinates under 'points' or use --gcps CSV"
        )
    xy = np.array([project.points[p][photo] for p in ids])
    ground = np.array([project.control[p] for p in ids])
    return ids, xy, ground


def run(args, out, err):
    """Run ``resect``; returns the exit status (errors are raised as PhotolibError for the caller)."""
    project = load_project(args.file)
    try:
        camera = project.camera(args.photo)
    except ProjectFileError as e:
        raise ProjectFileError(f"{args.file}: {e}") from None
    if args.gcps:
        ids, xy, ground = read_gcp_csv(args.gcps)
    else:
        ids, xy, ground = _gcps_from_project(project, args)
    if not args.sigma0 > 0:
        raise InputError(f"--sigma0 must be positive (mm), got {args.sigma0}")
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


def _run_collinearity(args, camera, ids, xy, ground, initial, unit, out, err):
    kw = dict(sigma0_prior=args.sigma0, max_iter=args.max_iter, initial=initial, name=args.photo)
    messages, rejected = [], []
    if args.robust:
        rr = ransac_resection(camera, xy, ground, ids=ids, threshold=args.threshold, seed=args.seed, **kw)
        messages += _ransac_messages(rr, ids)
        rejected += rr.outliers
        keep = [i for i in range(len(ids)) if ids[i] not in rejected]
        ds = data_snooping(camera, xy[keep], ground[keep], ids=[ids[i] for i in keep], **kw)
        for j in ds.rejected:
            messages.append(
                f"point {j.point}: rejected by data snooping (w_{j.axis} = {j.w:.2f}, "
                f"critical {ds.resection.w_critical:.2f})"
            )
        rejected += [j.point for j in ds.rejected]
        r = ds.resection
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
        params.append([name, _csv(value, d), _csv(sigma, d), u])
    keys = [
        ("photo", args.photo),
        ("method", "collinearity"),
        ("n_gcps", len(ids)),
        ("n_used", len(r.point_ids)),
        ("redundancy", r.redundancy),
        ("sigma0", _csv(r.sigma0, 6)),
        ("sigma0_prior", _csv(r.sigma0_prior, 6)),
        ("iterations", r.iterations),
        ("initial", "file" if r.initial_method == "given" else r.initial_method),
        ("w_critical", _csv(r.w_critical, 3)),
        ("suspect", f"{r.suspect[0]}:{r.suspect[1]}" if r.suspect else ""),
        ("rejected", ";".join(rejected)),
        ("max_residual", _csv(r.max_residual, 6)),
    ]
    v_all = collinearity(r.photo, ground, check=False) - xy
    rows = []
    for k, pid in enumerate(ids):
        if pid in r.point_ids:
            j = r.point_ids.index(pid)
            w, rn = r.w[j], r.redundancy_numbers[j]
            rows.append(
                [
                    pid,
                    _csv(v_all[k, 0], 6),
                    _csv(v_all[k, 1], 6),
                    _csv(w[0], 3),
                    _csv(w[1], 3),
                    _csv(rn[0], 3),
                    _csv(rn[1], 3),
                    "used",
                ]
            )
        else:
            rows.append([pid, _csv(v_all[k, 0], 6), _csv(v_all[k, 1], 6), "", "", "", "", "rejected"])
    _write_tables(out, params, keys, rows)
    for m in messages:
        print(m, file=err)
    return EXIT_SUSPECT if messages else EXIT_OK


def _ransac_messages(rr, ids):
    return [
        f"point {pid}: rejected by RANSAC (image residual {rr.residual_norms[ids.index(pid)]:.4f} mm "
        f"> threshold {rr.threshold:g} mm)"
        for pid in rr.outliers
    ]


def _run_dlt(args, ids, xy, ground, unit, out, err):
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
    d = r.decompose(name=args.photo)
    conv = math.degrees if unit == "deg" else float
    ad = 6 if unit == "deg" else 8
    params = [[n, _csv(conv(a), ad), "", unit] for n, a in zip(("omega", "phi", "kappa"), (d.omega, d.phi, d.kappa))]
    params += [[n, _csv(c, 4), "", "m"] for n, c in zip(("X0", "Y0", "Z0"), d.centre)]
    params += [
        ["x0", _csv(d.x0, 4), "", "mm"],
        ["y0", _csv(d.y0, 4), "", "mm"],
        ["f", _csv(d.f, 4), "", "mm"],
        ["affinity", _csv(d.affinity, 6), "", "1"],
        ["skew", _csv(d.skew, 6), "", "mm"],
        ["non_orthogonality", _csv(conv(math.radians(d.non_orthogonality_deg)), ad), "", unit],
    ]
    keys = [
        ("photo", args.photo),
        ("method", "dlt"),
        ("n_gcps", len(ids)),
        ("n_used", len(r.point_ids)),
        ("redundancy", r.redundancy),
        ("sigma0", _csv(r.sigma0, 6)),
        ("sigma0_prior", _csv(args.sigma0, 6)),
        ("iterations", ""),
        ("initial", ""),
        ("w_critical", ""),
        ("suspect", ""),
        ("rejected", ";".join(rejected)),
        ("max_residual", _csv(float(np.abs(r.residuals).max()), 6)),
    ]
    v_all = dlt_projection(r.params, ground) - xy
    rows = [
        [pid, _csv(v_all[k, 0], 6), _csv(v_all[k, 1], 6), "", "", "", "", "used" if pid in r.point_ids else "rejected"]
        for k, pid in enumerate(ids)
    ]
    _write_tables(out, params, keys, rows)
    for m in messages:
        print(m, file=err)
    return EXIT_SUSPECT if messages else EXIT_OK


def _write_tables(out, params, keys, rows):
    """The three CSV tables of --help, separated by one blank line."""
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["parameter", "value", "sigma", "unit"])
    writer.writerows(params)
    out.write("\n")
    writer.writerow(["key", "value"])
    writer.writerows([k, str(v)] for k, v in keys)
    out.write("\n")
    writer.writerow(["point", "vx", "vy", "w_x", "w_y", "r_x", "r_y", "status"])
    writer.writerows(rows)
