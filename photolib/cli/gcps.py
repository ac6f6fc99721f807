"""The ground control points (GCPs) of one photo, for ``resect`` and ``rectify --model homography|dlt``.

GCPs come from a CSV file (``--gcps``, header point,x,y,X,Y,Z: image mm, ground m), or else from
the project file: its ``"control"`` entries ``{"id": [X, Y, Z]}`` whose image coordinates on
``--photo`` are under ``"points"`` (control points not measured on the photo are left out).
"""

from __future__ import annotations

import argparse

import numpy as np

from photolib import Project, ProjectFileError

from .project import Observations
from .tables import PointTable, read_points_csv

__all__ = ["GCPS", "add_gcps_argument", "read_gcp_csv", "gcps_from_project", "read_gcps"]

#: The ``--gcps`` CSV file.
GCPS = PointTable("GCP", ("point", "x", "y", "X", "Y", "Z"), "image mm, ground m")


def add_gcps_argument(p: argparse.ArgumentParser, use: str = "") -> None:
    """The option ``--gcps CSV``; ``use`` is added to its help (for which methods it applies)."""
    p.add_argument(
        "--gcps",
        metavar="CSV",
        help=f"{use}GCPs as CSV with columns point,x,y,X,Y,Z (mm, m); "
        "default: the file's control points observed on --photo",
    )


def read_gcp_csv(path: str) -> tuple[list[str], np.ndarray, np.ndarray]:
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
    ids, a = read_points_csv(path, GCPS)
    return ids, a[:, :2], a[:, 2:]


def gcps_from_project(
    project: Project, points: Observations, args: argparse.Namespace
) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The project's control points measured on the photo ``args.photo`` (file ``args.file``).

    Returns
    -------
    ids, xy, ground
        As :func:`read_gcp_csv`, in the order of the file's ``"control"``.

    Raises
    ------
    ProjectFileError
        No control point is measured on the photo.
    """
    photo = args.photo
    at, xy_all = points.on_photo(photo)
    row = {points.ids[k]: j for j, k in enumerate(at.tolist())}
    ids = [p for p in project.control if p in row]
    if not ids:
        raise ProjectFileError(
            f"{args.file}: no control points observed on photo {photo!r} ({len(project.control)} 'control' "
            "entries); give their image coordinates under 'points' or use --gcps CSV"
        )
    xy = xy_all[[row[p] for p in ids]]
    ground = np.array([project.control[p] for p in ids])
    return ids, xy, ground


def read_gcps(
    args: argparse.Namespace, project: Project, points: Observations
) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The GCPs of ``args.photo``: from ``args.gcps`` (a CSV file) if given, else from the project file."""
    return read_gcp_csv(args.gcps) if args.gcps else gcps_from_project(project, points, args)
