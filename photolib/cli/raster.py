"""``python -m photolib rectify|ortho``: rectification and orthophotos.

Both commands read the photo's orientation and its camera's ``"sensor"`` entry from a project
file, read the image, and write a tiled, deflate-compressed GeoTIFF with an ESRI world file
beside it (:func:`photolib.rectify_object_space`, :func:`photolib.orthophoto`). A one-line
summary goes to stdout. Exit status 0 on success, 2 when the input cannot be used (one or two
lines on stderr, never a traceback).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple, TextIO

from photolib import (
    RESAMPLING,
    ImageFileError,
    InputError,
    orthophoto,
    read_dem,
    read_image,
    rectify_object_space,
)
from photolib.grid import epsg_from_crs

from .common import EXIT_OK, Command, finite_float, load_photo, naming_file, positive_float

__all__ = ["RECTIFY", "ORTHO", "add_rectify_arguments", "add_ortho_arguments", "run_rectify", "run_ortho"]

_COMMON = """
The photo's camera needs a "sensor" entry in the project file:
  "cameras": {"cam": {"x0": ..., "y0": ..., "f": ...,
                      "sensor": {"width_px": W, "height_px": H, "pixel_size": MM}}}
(pixel (row r, col c) has its centre at x = (c + 0.5 - W/2) p, y = (H/2 - (r + 0.5)) p mm).
The image (TIFF, PNG, JPEG; grey or RGB, 8 or 16 bit) must be W x H pixels.

Output: OUT.tif (GeoTIFF: ModelPixelScale/ModelTiepoint, PixelIsArea, the project's
"crs" as ProjectedCSTypeGeoKey, GDAL_NODATA, tiled, deflate) and OUT.tfw (world file,
pixel-centre convention). With --mask, a uint8 GeoTIFF of cell codes:
  0 valid, 1 outside the photo, 2 hidden from the camera, 3 no DEM height, 4 no source data.

Resampling: nearest; bilinear (default); bicubic = Keys' cubic convolution (a = -1/2).
Exit status: 0 written; 2 the input cannot be used (message on stderr).
"""

_RECTIFY_HELP = (
    """\
Object-space rectification of one photo onto a horizontal plane (lecture 5, section 5):
the grid's cell size is the GSD (default: pixel size x (Z0 - Z) / f), its extent the
image corners on the plane; every cell is mapped into the photo by the collinearity
equations and resampled. The plane height is --height, or the mean height of --dem.
"""
    + _COMMON
)

_ORTHO_HELP = (
    """\
Orthophoto of one photo on a DEM (lecture 5, section 6): as rectify, with the DEM's
height in every cell, and ground the camera cannot see (behind ridges) masked as
nodata instead of filled with a ghost copy of what hides it. Default area: the photo's
footprint on the terrain; default cell size: the nominal GSD at the mean DEM height.
"""
    + _COMMON
)


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="project file (JSON) with the photo's orientation and sensor")
    p.add_argument("--photo", required=True, metavar="ID", help="id of the photo in the project file")
    p.add_argument("--image", required=True, metavar="IMG", help="the photo's image file")
    p.add_argument("--gsd", type=positive_float, metavar="M", help="cell size, m (default: the nominal GSD)")
    p.add_argument("--resampling", choices=RESAMPLING, default="bilinear", help="default bilinear")
    p.add_argument(
        "--bounds",
        type=finite_float,
        nargs=4,
        metavar=("XMIN", "YMIN", "XMAX", "YMAX"),
        help="ground area, m (default: the photo's footprint)",
    )
    p.add_argument(
        "--nodata",
        type=finite_float,
        metavar="V",
        help="value of cells without data (default 0; "
        "-9999 for float images); valid cells equal to it are raised by one",
    )
    p.add_argument("--out", required=True, metavar="OUT.tif", help="output GeoTIFF (a .tfw is written beside it)")
    p.add_argument("--mask", metavar="MASK.tif", help="also write the cell codes as a uint8 GeoTIFF")


def add_rectify_arguments(r: argparse.ArgumentParser) -> None:
    """The arguments of ``rectify``."""
    _add_common(r)
    r.add_argument("--height", type=finite_float, metavar="Z", help="plane height, m (default: mean height of --dem)")
    r.add_argument("--dem", metavar="DEM", help="DEM (.asc or .tif) whose mean height is the plane height")


def add_ortho_arguments(o: argparse.ArgumentParser) -> None:
    """The arguments of ``ortho``."""
    _add_common(o)
    o.add_argument("--dem", required=True, metavar="DEM", help="DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif)")
    o.add_argument("--no-occlusion", action="store_true", help="do not mask hidden ground")
    o.add_argument(
        "--tolerance",
        type=positive_float,
        default=1.0,
        metavar="M",
        help="depth tolerance of the visibility test, m (default 1)",
    )


class _Inputs(NamedTuple):
    """The checked inputs of ``rectify`` and ``ortho``."""

    target: Path
    mask: Path | None
    photo: Any
    sensor: Any
    image: Any
    epsg: int | None
    dem: Any


def _inputs(args: argparse.Namespace) -> _Inputs:
    target = _check_out(args.out)
    mask = _check_out(args.mask, "mask") if args.mask else None
    project, photo, sensor = load_photo(args, "photo", "sensor")
    image = read_image(args.image)
    sensor.check_image(image, what=f"image '{args.image}'")
    with naming_file(args.file, InputError):
        epsg = epsg_from_crs(project.crs)
    dem = read_dem(args.dem) if args.dem else None
    if dem is not None and epsg is not None and dem.epsg is not None and dem.epsg != epsg:
        raise InputError(f"the DEM is in EPSG:{dem.epsg} but the project file says {project.crs}")
    return _Inputs(target, mask, photo, sensor, image, epsg, dem)


def _check_out(path: str, what: str = "output") -> Path:
    p = Path(path)
    if p.suffix.lower() not in (".tif", ".tiff"):
        raise InputError(f"the {what} must be a GeoTIFF file name ending in .tif, got '{path}'")
    if not p.parent.is_dir():
        raise InputError(f"cannot write '{path}': the folder '{p.parent}' does not exist")
    return p


def _write(
    args: argparse.Namespace, i: _Inputs, out: TextIO, make: Callable[..., Any], *extra: Any, **options: Any
) -> int:
    """``make(photo, sensor, image, *extra, **options, ...)`` writes the GeoTIFF; print its one-line summary."""
    try:
        result = make(
            i.photo,
            i.sensor,
            i.image,
            *extra,
            gsd=args.gsd,
            bounds=args.bounds,
            resampling=args.resampling,
            nodata=args.nodata,
            epsg=i.epsg,
            out=i.target,
            mask_out=i.mask,
            **options,
        )
    except OSError as e:
        raise ImageFileError(f"cannot write '{i.target}': {e.strerror or e}") from None
    print(f"wrote {result.path} and {result.path.with_suffix('.tfw').name}: {result.summary()}", file=out)
    return EXIT_OK


def run_rectify(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``rectify``; returns the exit status (unusable input is raised as PhotolibError)."""
    i = _inputs(args)
    if args.height is None and i.dem is None:
        raise InputError("rectify needs the plane height: give --height Z (m) or --dem DEM (its mean height)")
    return _write(args, i, out, rectify_object_space, height=args.height, dem=i.dem)


def run_ortho(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``ortho``; returns the exit status (unusable input is raised as PhotolibError)."""
    i = _inputs(args)
    return _write(args, i, out, orthophoto, i.dem, occlusion=not args.no_occlusion, tolerance=args.tolerance)


#: The ``rectify`` entry of the command table.
RECTIFY = Command(
    "rectify", "object-space rectification onto a horizontal plane", _RECTIFY_HELP, add_rectify_arguments, run_rectify
)
#: The ``ortho`` entry of the command table.
ORTHO = Command("ortho", "orthophoto on a DEM with occlusion masking", _ORTHO_HELP, add_ortho_arguments, run_ortho)
