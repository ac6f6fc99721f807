"""Command line for rectification and orthophotos: ``python -m photolib rectify|ortho ...``.

Picked up by :mod:`photolib.cli` (see ``_COMMAND_MODULES``).  Both commands read the
photo's orientation and its camera's ``"sensor"`` entry from a project file, read the
image, and write a tiled, deflate-compressed GeoTIFF with an ESRI world file beside it.
A one-line summary goes to stdout.  Exit status 0 on success, 2 when the input cannot
be used (one or two lines on stderr, never a traceback).
"""

import argparse
import math
from pathlib import Path

from .errors import ImageFileError, InputError, ProjectFileError
from .io import load_project
from .raster import epsg_from_crs, read_image
from .rectify import RESAMPLING

__all__ = ["COMMANDS", "register", "run"]

COMMANDS = ("rectify", "ortho")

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


def _positive(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def _finite(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def _add_common(p):
    p.add_argument("file", metavar="FILE", help="project file (JSON) with the photo's orientation and sensor")
    p.add_argument("--photo", required=True, metavar="ID", help="id of the photo in the project file")
    p.add_argument("--image", required=True, metavar="IMG", help="the photo's image file")
    p.add_argument("--gsd", type=_positive, metavar="M", help="cell size, m (default: the nominal GSD)")
    p.add_argument("--resampling", choices=RESAMPLING, default="bilinear", help="default bilinear")
    p.add_argument(
        "--bounds",
        type=_finite,
        nargs=4,
        metavar=("XMIN", "YMIN", "XMAX", "YMAX"),
        help="ground area, m (default: the photo's footprint)",
    )
    p.add_argument(
        "--nodata",
        type=_finite,
        metavar="V",
        help="value of cells without data (default 0; "
        "-9999 for float images); valid cells equal to it are raised by one",
    )
    p.add_argument("--out", required=True, metavar="OUT.tif", help="output GeoTIFF (a .tfw is written beside it)")
    p.add_argument("--mask", metavar="MASK.tif", help="also write the cell codes as a uint8 GeoTIFF")


def register(subparsers):
    """Add the ``rectify`` and ``ortho`` sub-commands."""
    r = subparsers.add_parser(
        "rectify",
        help="object-space rectification onto a horizontal plane",
        description=_RECTIFY_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_common(r)
    r.add_argument("--height", type=_finite, metavar="Z", help="plane height, m (default: mean height of --dem)")
    r.add_argument("--dem", metavar="DEM", help="DEM (.asc or .tif) whose mean height is the plane height")
    o = subparsers.add_parser(
        "ortho",
        help="orthophoto on a DEM with occlusion masking",
        description=_ORTHO_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_common(o)
    o.add_argument("--dem", required=True, metavar="DEM", help="DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif)")
    o.add_argument("--no-occlusion", action="store_true", help="do not mask hidden ground")
    o.add_argument(
        "--tolerance",
        type=_positive,
        default=1.0,
        metavar="M",
        help="depth tolerance of the visibility test, m (default 1)",
    )


def _inputs(args):
    project = load_project(args.file)
    try:
        photo = project.photo(args.photo)
    except ProjectFileError as e:
        raise ProjectFileError(f"{args.file}: {e}") from None
    try:
        sensor = project.sensor(args.photo)
    except ProjectFileError as e:
        raise ProjectFileError(f"{args.file}: {e}") from None
    image = read_image(args.image)
    sensor.check_image(image, what=f"image '{args.image}'")
    try:
        epsg = epsg_from_crs(project.crs)
    except InputError as e:
        raise ProjectFileError(f"{args.file}: {e}") from None
    return project, photo, sensor, image, epsg


def _check_out(path, what="output"):
    p = Path(path)
    if p.suffix.lower() not in (".tif", ".tiff"):
        raise InputError(f"the {what} must be a GeoTIFF file name ending in .tif, got '{path}'")
    if not p.parent.is_dir():
        raise InputError(f"cannot write '{path}': the folder '{p.parent}' does not exist")
    return p


def _report(result, out):
    print(f"wrote {result.path} and {result.path.with_suffix('.tfw').name}: {result.summary()}", file=out)


def run(args, out, err):
    """Run ``rectify`` or ``ortho``; returns the exit status (errors are raised as PhotolibError)."""
    from .dem import read_dem

    target = _check_out(args.out)
    mask = _check_out(args.mask, "mask") if args.mask else None
    project, photo, sensor, image, epsg = _inputs(args)
    dem = read_dem(args.dem) if args.dem else None
    if dem is not None and epsg is not None and dem.epsg is not None and dem.epsg != epsg:
        raise InputError(f"the DEM is in EPSG:{dem.epsg} but the project file says {project.crs}")
    try:
        if args.command == "rectify":
            from .rectify import rectify_object_space

            if args.height is None and dem is None:
                raise InputError("rectify needs the plane height: give --height Z (m) or --dem DEM (its mean height)")
            result = rectify_object_space(
                photo,
                sensor,
                image,
                height=args.height,
                dem=dem,
                gsd=args.gsd,
                bounds=args.bounds,
                resampling=args.resampling,
                nodata=args.nodata,
                epsg=epsg,
                out=target,
                mask_out=mask,
            )
        else:
            from .ortho import orthophoto

            result = orthophoto(
                photo,
                sensor,
                image,
                dem,
                gsd=args.gsd,
                bounds=args.bounds,
                resampling=args.resampling,
                occlusion=not args.no_occlusion,
                tolerance=args.tolerance,
                nodata=args.nodata,
                epsg=epsg,
                out=target,
                mask_out=mask,
            )
    except OSError as e:
        raise ImageFileError(f"cannot write '{target}': {e.strerror or e}") from None
    _report(result, out)
    return 0
