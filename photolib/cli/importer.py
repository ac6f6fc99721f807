"""``python -m photolib import``: another tool's project (OpenDroneMap, OpenSfM, COLMAP, orthority, EXIF) as a project file.

The source kind is found from the path(s) (:func:`photolib.importing.detect_source`); the import is
:func:`photolib.importing.import_source`.  Before any work, the files the import reads are compared
with ``--out`` (:func:`photolib.outputs.check_distinct`) and ``--out`` is checked writable; the project
file is written atomically (:class:`photolib.outputs.AtomicOutputs`).  A summary goes to stdout:
photos, cameras, the CRS, the source kind and, for EXIF, that the orientation is rough.
(The module is not called ``import``: a keyword.)
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TextIO

from photolib.imported import DEFAULT_PIXEL_SIZE, write_project_document
from photolib.importing import detect_source, import_source
from photolib.outputs import AtomicOutputs, check_distinct, check_inputs, check_writable

from .common import EXIT_OK, Command, Files, positive_float, reading

__all__ = ["COMMAND", "add_arguments", "files", "run", "source_files"]

_HELP = f"""\
Import another tool's project (cameras, oriented photos, tie observations) into a photolib project file.

SOURCE (the kind is found from the path):
  DIR with opensfm/reconstruction.json   an OpenDroneMap dataset. ODM writes the reconstruction in
                  its UTM-aligned frame: east/north/up offsets from a UTM point with whole-metre
                  coordinates whose geodetic position is reference_lla. UTM = that point + the local
                  coordinates; the CRS is odm_dem/dsm.tif's (else odm_georeferencing/coords.txt's, else
                  the UTM zone of reference_lla).
  reconstruction.json                    a plain OpenSfM reconstruction: topocentric east-north-up at
                  reference_lla (WGS 84). Centres and rotations are moved exactly into --crs (default the
                  UTM zone of reference_lla) through geocentric coordinates, the grid convergence included.
                  Tie observations from tracks.csv beside it, if present.
  DIR with cameras.txt, images.txt       a COLMAP text model (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL,
                  RADIAL, OPENCV, FULL_OPENCV, OPENCV_FISHEYE). Its world frame is COLMAP's own unless the
                  model was georegistered: the output gets a "crs" only with --crs. COLMAP's pixel
                  coordinates have the top-left pixel's centre at (0.5, 0.5): 0.5 px is subtracted.
                  images.txt's POINTS2D with a 3D point become tie observations.
  CAMERAS.yaml EXTERIOR.csv|.geojson      orthority's interior parameters and exterior parameters (CSV:
                  x y z or latitude longitude altitude, omega phi kappa or roll pitch yaw, degrees unless
                  --radians, the CRS from --crs or a .prj file beside it; GeoJSON: world_crs, opk in radians).
  photos, or a DIR of photos (.jpg, .tif)  EXIF/XMP tags (DJI): GPS position, gimbal roll/pitch/yaw and
                  DJI's calibration (DewarpData) as a ROUGH orientation (metres, degrees), in --crs
                  (default the UTM zone). Yaw is the heading of the optical axis clockwise from north,
                  pitch its elevation (-90 = nadir), roll about the optical axis.

The output (JSON, read by the other commands): cameras with x0, y0, f in mm, "sensor" (width_px,
height_px, pixel_size in mm) and "lens" (brown k1 k2 k3 p1 p2, rational, fisheye; see
photolib.lenses); "pixel_size_from" says where the pixel size came from: --pixel-size, the EXIF
focal-plane resolution, a small camera table (DJI FC6310R: 13.2 mm / 5472 px, scaled to downsampled
frames), or the default {DEFAULT_PIXEL_SIZE} mm (the rays do not depend on it, mm values do). Photos: omega,
phi, kappa in degrees (photolib's convention: M = R3(kappa) R2(phi) R1(omega) maps ground vectors
into the image frame, x right, y up, the camera looking along -z; other tools' world-to-camera R with
y down, z forward gives M = diag(1, -1, -1) R), X0, Y0, Z0 in m and "image" relative to the output's
folder. Tie observations in pixels ("units": {{"image": "px"}}), each [col, row] with (0, 0) the centre
of the top-left pixel. "crs" as "EPSG:<code>" where the CRS has one; "note" and "source" say what
was done.

Exit status: 0 written; 2 the input cannot be used (one or two lines on stderr, nothing written).
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``import``."""
    p.add_argument("source", nargs="+", metavar="SOURCE", help="the folder or file(s) to import (see above)")
    p.add_argument("--out", required=True, metavar="PROJECT.json", help="the project file to write")
    p.add_argument("--crs", metavar="CRS", help="output CRS (EPSG:<code>, PROJ string or WKT; COLMAP: the model's)")
    p.add_argument(
        "--pixel-size",
        type=positive_float,
        metavar="MM",
        help=f"pixel size of the images, mm (default: the EXIF tags, the camera table or {DEFAULT_PIXEL_SIZE} mm)",
    )
    p.add_argument("--images", metavar="DIR", help="folder of the photos' images (default: the source's own)")
    p.add_argument("--radians", action="store_true", help="orthority CSV angles are in radians")


#: Sub-folders of a source folder whose files an import may read.
_READ_FOLDERS = ("", "opensfm", "odm_dem", "odm_georeferencing", "images")


def source_files(paths: list[Path]) -> dict[str, Path]:
    """The files an import of ``paths`` may read (the paths, and the regular files in and under a folder)."""
    out = {}
    for path in paths:
        if not path.is_dir():
            out[f"SOURCE {path}"] = path
            continue
        for sub in _READ_FOLDERS:
            folder = path / sub
            if folder.is_dir():
                for entry in os.scandir(folder):
                    if entry.is_file():
                        out[f"the input {entry.path}"] = Path(entry.path)
    return out


def files(args: argparse.Namespace) -> Files:
    """The files of an ``import`` run known before the source is read (:attr:`photolib.cli.common.Command.files`):
    the SOURCE files given (a folder's files are checked in :func:`run`, once its kind is known), and --out."""
    files = [p for p in args.source if not Path(p).is_dir()]
    return {("SOURCE" if len(files) == 1 else f"SOURCE {k + 1}"): p for k, p in enumerate(files)}, {"--out": args.out}


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``import``; returns the exit status (unusable input is raised as PhotolibError)."""
    given = [Path(p) for p in args.source]
    check_inputs({f"SOURCE {p}": p for p in given if not p.is_dir()})
    kind, found = detect_source(given)
    inputs = source_files(found) | source_files(given)
    if args.images is not None and Path(args.images).is_dir():
        inputs |= source_files([Path(args.images)])
    check_distinct(inputs, {"--out": args.out})
    check_writable({"--out": args.out})
    with reading(" ".join(args.source), f"the {kind} source"):
        project = import_source(
            given, crs=args.crs, pixel_size=args.pixel_size, images=args.images, radians=args.radians
        )
        doc = project.document(Path(os.path.realpath(args.out)).parent)
    with AtomicOutputs() as outputs:
        write_project_document(doc, outputs.temporary(args.out))
        outputs.commit()
    for line in project.summary():
        print(line, file=out)
    for note in project.notes:
        print(f"note: {note}", file=out)
    rough = " (ROUGH orientation)" if project.rough else ""
    print(f"wrote {args.out}: {len(project.photos)} photos, {len(project.points)} tie points{rough}", file=out)
    return EXIT_OK


#: The ``import`` entry of the command table.
COMMAND = Command(
    "import",
    "another tool's project (ODM, OpenSfM, COLMAP, orthority, EXIF) as a project file",
    _HELP,
    add_arguments,
    run,
    files,
)
