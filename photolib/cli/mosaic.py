"""``python -m photolib mosaic``: the orthophoto mosaic of the photos of a project file.

Every photo's orthophoto (occlusion masked) on one common grid, each cell from the photo that
sees it closest to nadir (:func:`photolib.mosaic.mosaic`), written as one tiled GeoTIFF with its
world file, atomically (:class:`photolib.outputs.AtomicOutputs`); a one-line summary goes to
stdout. The grid's size is checked before anything is computed (``--max-cells``, as ``ortho``),
the project's ``"crs"`` and the DEM's as in ``ortho`` (:func:`photolib.cli.common.ground_crs`).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TextIO

from photolib import RESAMPLING, Georeference, ImageFileError, InputError, image_header, read_dem
from photolib.mosaic import NO_PHOTO, mosaic, mosaic_extent
from photolib.outputs import AtomicOutputs

from .common import (
    EXIT_OK,
    Command,
    Files,
    add_max_cells_argument,
    cell_counts,
    cell_size,
    check_cell_size,
    check_grid_size,
    depth_tolerance,
    finite_float,
    ground_crs,
    no_data,
    raster_output,
    reading,
)
from .match import IMAGES_HELP, check_images, project_photos

__all__ = ["COMMAND", "add_arguments", "files", "run"]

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
the orthophotos go through temporary files (in --workdir), one row of tiles at a time. The
outputs are written to temporary files beside them and moved into place only when all are
complete (after checking every target once more).

Refused (exit 2) before anything is computed or written: OUT.tif or SRC.tif (or their .tfw)
that is the project file, the DEM, an image or the other output (links resolved), a missing
folder, a directory or a read-only file there; a photo named twice in --photos; a project
"crs" that is not a projected CRS in metres (EPSG:4326 is degrees) or a DEM in another CRS; a
--gsd over 10 km, a --tolerance over 1000 m; a grid of more than --max-cells cells (the message
gives its size).

Exit status: 0 written; 1 written, but no photo sees any cell (the area misses the photos or the
DEM); 2 the input cannot be used (message on stderr, nothing written); 130/143 interrupted
(nothing replaced).
"""
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mosaic``."""
    p.add_argument("file", metavar="FILE", help="project file (JSON) with the oriented photos and their sensors")
    p.add_argument("--images", metavar="DIR", help="folder of the photos' images (see above)")
    p.add_argument("--photos", nargs="+", metavar="ID", help="the photos of the mosaic (default: all)")
    p.add_argument("--dem", required=True, metavar="DEM", help="DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif)")
    p.add_argument("--out", required=True, metavar="OUT.tif", help="output GeoTIFF (a .tfw is written beside it)")
    p.add_argument(
        "--gsd", type=cell_size, metavar="G", help="cell size, m (default: the finest nominal GSD; at most 1e4)"
    )
    p.add_argument("--bounds", type=finite_float, nargs=4, metavar=_BOUNDS, help="ground area, m (default: footprints)")
    p.add_argument("--resampling", choices=RESAMPLING, default="bilinear", help="default bilinear")
    p.add_argument("--nodata", type=finite_float, metavar="V", help="value of cells no photo sees (default 0)")
    p.add_argument(
        "--tolerance",
        type=depth_tolerance,
        default=1.0,
        metavar="M",
        help="depth tolerance of the visibility test, m (default 1; at most 1000)",
    )
    p.add_argument("--source", metavar="SRC.tif", help="also write the photo index of every cell")
    p.add_argument("--workdir", metavar="DIR", help="folder of the temporary orthophotos (default: the system's)")
    add_max_cells_argument(p)


def files(args: argparse.Namespace) -> Files:
    """The files of a ``mosaic`` run known before the project is read (:attr:`photolib.cli.common.Command.files`);
    the images are checked once found (:func:`photolib.cli.match.check_images`)."""
    outputs = {"--out": raster_output(args.out), "--source": raster_output(args.source, "source map")}
    return {"the project file": args.file, "--dem": args.dem}, outputs


def _bytes_per_cell(image: Path) -> int:
    """Bytes of one mosaic cell: the first image's sample size times its bands (from its header, for the message)."""
    with reading(image, "the image"):
        header = image_header(image)
    return header.dtype.itemsize * (header.shape[2] if len(header.shape) == 3 else 1)


def _grid(
    args: argparse.Namespace, project: object, ids: list[str], images: dict, dem: object, crs: object
) -> Georeference:
    """The common grid, refused above --max-cells before anything is allocated or computed."""
    area, gsd = mosaic_extent(project, ids, dem, gsd=args.gsd, bounds=args.bounds)
    if not args.gsd:
        check_cell_size(gsd, "the photos' finest nominal GSD at the DEM's mean height; check the DEM's heights")
    check_grid_size(*cell_counts(*area, gsd), gsd, args.max_cells, lambda: _bytes_per_cell(images[ids[0]]))
    return (
        Georeference.from_bounds(*area, gsd, crs=crs)
        if crs is not None
        else Georeference.from_bounds(*area, gsd, epsg=dem.epsg, crs=dem.crs)
    )


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``mosaic``; returns the exit status (unusable input is raised as PhotolibError)."""
    target, source = Path(args.out), Path(args.source) if args.source else None
    if args.workdir is not None and not Path(args.workdir).is_dir():
        raise InputError(f"--workdir: no such folder '{args.workdir}'")
    project, ids, images = project_photos(args)
    check_images(images, {"--out": args.out, "--source": args.source})
    crs = ground_crs(project, args.file)
    with reading(args.dem, "the DEM"):
        dem = read_dem(args.dem)
    ground_crs(project, args.file, dem, args.dem)
    grid = _grid(args, project, ids, images, dem, crs)
    options = dict(grid=grid, resampling=args.resampling, tolerance=args.tolerance, nodata=args.nodata)
    try:
        with AtomicOutputs() as outputs:  # the files replace OUT (and SRC) only when complete
            tmp = outputs.temporary(target)
            tmp_source = outputs.temporary(source) if source else None
            m = mosaic(project, images, dem, photo_ids=ids, out=tmp, source_out=tmp_source, workdir=args.workdir,
                       **options)  # fmt: skip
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
    if m.counts["none"] == rows * cols:
        return no_data(err, target, "no photo sees any cell", "the photos")
    return EXIT_OK


#: The ``mosaic`` entry of the command table.
COMMAND = Command("mosaic", "orthophoto mosaic of the photos on a DEM", _HELP, add_arguments, run, files)
