"""``python -m photolib mosaic``: the orthophoto mosaic of the photos of a project file.

Every photo's orthophoto (occlusion masked) on one common grid, each cell from the photo that
sees it closest to nadir (:func:`photolib.mosaic.mosaic`), written as one tiled GeoTIFF with its
world file; a one-line summary goes to stdout.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TextIO

from photolib import RESAMPLING, ImageFileError, InputError, read_dem
from photolib.mosaic import NO_PHOTO, mosaic
from photolib.outputs import AtomicOutputs

from .common import EXIT_OK, Command, finite_float, positive_float, reading
from .match import IMAGES_HELP, project_photos

__all__ = ["COMMAND", "add_arguments", "run"]

_BOUNDS = ("XMIN", "YMIN", "XMAX", "YMAX")

_HELP = (
    """\
Orthophoto mosaic of the photos of a project file on a DEM (lecture 5, section 6).

Each photo is made into an orthophoto on one common grid, with ground the camera cannot see
masked; each cell then takes its value from the photo that sees it closest to nadir (the
smallest angle between the ray and the plumb line: a DEM error dZ moves an orthophoto cell by
dZ tan(angle), so that photo is the least affected). Default area: the photos' footprints on
the DEM; default cell size: the finest nominal GSD of the photos at the DEM's mean height.
The photos' cameras need a "sensor" entry (see `python -m photolib ortho --help`); all images
must have one sample type and band count.

"""
    + IMAGES_HELP
    + f"""
Output: OUT.tif (GeoTIFF with the project's "crs", GDAL_NODATA, tiled, deflate) and OUT.tfw;
with --source, a uint8 GeoTIFF of the photo each cell comes from (0, 1, ... in the order of
--photos or of the project file; {NO_PHOTO} where no photo sees the ground). Memory stays bounded:
the orthophotos go through temporary files (in --workdir), one row of tiles at a time.

Exit status: 0 written; 2 the input cannot be used (message on stderr).
"""
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mosaic``."""
    p.add_argument("file", metavar="FILE", help="project file (JSON) with the oriented photos and their sensors")
    p.add_argument("--images", metavar="DIR", help="folder of the photos' images (see above)")
    p.add_argument("--photos", nargs="+", metavar="ID", help="the photos of the mosaic (default: all)")
    p.add_argument("--dem", required=True, metavar="DEM", help="DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif)")
    p.add_argument("--out", required=True, metavar="OUT.tif", help="output GeoTIFF (a .tfw is written beside it)")
    p.add_argument("--gsd", type=positive_float, metavar="G", help="cell size, m (default: the finest nominal GSD)")
    p.add_argument("--bounds", type=finite_float, nargs=4, metavar=_BOUNDS, help="ground area, m (default: footprints)")
    p.add_argument("--resampling", choices=RESAMPLING, default="bilinear", help="default bilinear")
    p.add_argument("--nodata", type=finite_float, metavar="V", help="value of cells no photo sees (default 0)")
    p.add_argument(
        "--tolerance", type=positive_float, default=1.0, metavar="M", help="depth tolerance of the visibility test, m"
    )
    p.add_argument("--source", metavar="SRC.tif", help="also write the photo index of every cell")
    p.add_argument("--workdir", metavar="DIR", help="folder of the temporary orthophotos (default: the system's)")


def _check_out(path: str | None, what: str) -> Path | None:
    if path is None:
        return None
    p = Path(path)
    if p.suffix.lower() not in (".tif", ".tiff"):
        raise InputError(f"the {what} must be a GeoTIFF file name ending in .tif, got '{path}'")
    if not p.parent.is_dir():
        raise InputError(f"cannot write '{path}': the folder '{p.parent}' does not exist")
    return p


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``mosaic``; returns the exit status (unusable input is raised as PhotolibError)."""
    target, source = _check_out(args.out, "output"), _check_out(args.source, "source map")
    if args.workdir is not None and not Path(args.workdir).is_dir():
        raise InputError(f"--workdir: no such folder '{args.workdir}'")
    project, ids, images = project_photos(args)
    with reading(args.dem, "the DEM"):
        dem = read_dem(args.dem)
    options = dict(gsd=args.gsd, bounds=args.bounds, resampling=args.resampling, tolerance=args.tolerance)
    try:
        with AtomicOutputs() as outputs:  # the files replace OUT (and SRC) only when complete
            tmp = outputs.temporary(target)
            tmp_source = outputs.temporary(source) if source else None
            m = mosaic(project, images, dem, photo_ids=ids, nodata=args.nodata, crs=project.crs, out=tmp,
                       source_out=tmp_source, workdir=args.workdir, **options)  # fmt: skip
            outputs.commit()
    except OSError as e:
        raise ImageFileError(f"cannot write '{target}': {e.strerror or e}") from None
    rows, cols = m.georef.shape
    shares = ", ".join(f"{pid} {100.0 * n / (rows * cols):.1f} %" for pid, n in m.counts.items())
    print(
        f"wrote {target} and {target.with_suffix('.tfw').name}: {cols} x {rows} cells of {m.georef.cell_size:g} m; "
        f"cells from {shares}",
        file=out,
    )
    return EXIT_OK


#: The ``mosaic`` entry of the command table.
COMMAND = Command("mosaic", "orthophoto mosaic of the photos on a DEM", _HELP, add_arguments, run)
