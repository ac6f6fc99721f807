"""``python -m photolib rectify|ortho``: rectification and orthophotos.

Both commands read the photo's orientation and its camera's ``"sensor"`` entry from a project
file, read the image, and write a tiled, deflate-compressed GeoTIFF with an ESRI world file
beside it (:func:`photolib.rectify_object_space`, :func:`photolib.orthophoto`). ``rectify
--model homography|dlt`` fits the photo-to-ground transformation to the photo's ground control
points instead of using an orientation (:func:`photolib.rectify_with_homography`,
:func:`photolib.rectify_with_dlt`; the GCPs as ``resect`` reads them, :mod:`photolib.cli.gcps`)
and reports the fit on stdout; nonsense is refused, not rectified: GCP image coordinates
outside the photo's format (pixels given as mm), a fit that mirrors the photo (X and Y swapped),
a DLT plane at or above the DLT's projection centre. A one-line summary goes to stdout. The
files are checked before any work (:func:`files`, :func:`photolib.cli.common.check_files`), the
outputs written atomically (:mod:`photolib.outputs`), and the grid's size and cell size are
checked before the library allocates it. Exit status 0 on success, 1 when no cell of the output has data, 2 when the input
cannot be used (one or two lines on stderr, never a traceback).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple, TextIO

import numpy as np

from photolib import (
    RESAMPLING,
    CriticalConfigurationError,
    GeometryError,
    Georeference,
    ImageFileError,
    InputError,
    InsufficientControlError,
    PhotolibError,
    dlt_resection,
    image_footprint,
    image_header,
    nominal_gsd,
    orthophoto,
    projective_transformation,
    read_dem,
    read_image,
    rectify_object_space,
    rectify_with_dlt,
    rectify_with_homography,
)
from photolib.dlt_resection import MIRRORED_AXES
from photolib.gcp import MIN_POINTS
from photolib.outputs import AtomicOutputs
from photolib.plausibility import check_heights
from photolib.rectify_control import dlt_footprint

from .common import (
    EXIT_OK,
    MAX_CELLS,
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
    load_photo,
    no_data,
    raster_output,
    reading,
)
from .gcps import add_gcps_argument, read_gcps

__all__ = [
    "RECTIFY",
    "ORTHO",
    "MODELS",
    "MAX_CELLS",
    "FORMAT_MARGIN",
    "add_rectify_arguments",
    "add_ortho_arguments",
    "files",
    "run_rectify",
    "run_ortho",
]

_COMMON = """
The photo's camera needs a "sensor" entry in the project file:
  "cameras": {"cam": {"x0": ..., "y0": ..., "f": ...,
                      "sensor": {"width_px": W, "height_px": H, "pixel_size": MM}}}
(pixel (row r, col c) has its centre at x = (c + 0.5 - W/2) p, y = (H/2 - (r + 0.5)) p mm).
A "lens" entry beside it (e.g. {"model": "brown", "k1": ..., ...}, written by python -m photolib
import) maps the ground through the lens's distortion: ground -> ideal photo mm -> pixel.
The image (TIFF, PNG, JPEG; grey or RGB, 8 or 16 bit) must be W x H pixels.

Output: OUT.tif (GeoTIFF: ModelPixelScale/ModelTiepoint, PixelIsArea, the project's
"crs" as ProjectedCSTypeGeoKey, GDAL_NODATA, tiled, deflate) and OUT.tfw (world file,
pixel-centre convention). With --mask, a uint8 GeoTIFF of cell codes:
  0 valid, 1 outside the photo, 2 hidden from the camera, 3 no DEM height, 4 no source data.

Resampling: nearest; bilinear (default); bicubic = Keys' cubic convolution (a = -1/2).
Outputs are written to temporary files beside them and moved into place only when complete
(all of them, after checking every target once more).
Refused (exit 2) before anything is computed or written: an output (or its .tfw) that is an
input or another output (links resolved), a missing folder, a directory or a read-only file at
an output or its .tfw; a project "crs" that is not a projected CRS in metres (EPSG:4326 is
degrees) or a DEM in another CRS; a --gsd over 10 km; a grid of more than --max-cells cells.
Exit status: 0 written; 1 written, but no cell has data (the area misses the photo);
2 the input cannot be used (message on stderr, nothing written); 130/143 interrupted (nothing replaced).
"""

_RECTIFY_HELP = (
    """\
Object-space rectification of one photo onto a horizontal plane (lecture 5, section 5):
the grid's cell size is the GSD (default: pixel size x (Z0 - Z) / f), its extent the
image corners on the plane; every cell is mapped into the photo by the collinearity
equations and resampled. The plane height is --height, or the mean height of --dem.

--model chooses how a ground cell goes into the photo (lecture 5, exercise 5.3):
  collinearity  the photo's orientation in the project file (default);
  homography    a 2D projective transformation fitted to >= 4 GCPs (method 1): onto the
                GCPs' own plane, no height (--height and --dem do not apply); relief off
                that plane stays in the result;
  dlt           the 11-parameter DLT fitted to >= 6 GCPs not in one plane (method 2), onto
                the plane --height (or the mean height of --dem).
homography and dlt need no orientation (the photo may have its camera only). GCPs as resect reads
them: --gcps CSV (point,x,y,X,Y,Z: mm, m), or the project file's "control" points measured on
--photo under "points" (the others are left out). Default cell size: the footprint's area
divided by the pixel count, square-rooted. One line on stdout reports the fit: the number of
GCPs, the RMS of the GCPs' residual vectors (m on the ground for the homography, mm in the
image for the DLT) and the GCP with the largest. Refused (exit 2): fewer GCPs than the model
needs, GCPs on a line (or, for the DLT, in one plane), no GCP measured on --photo; GCP image
coordinates outside the photo's format (the sensor's, with a 2 % margin: pixels given as mm?);
a fit that mirrors the photo (X and Y swapped, or an image axis flipped); for the DLT, a plane
--height at or above the projection centre that the fit puts the camera at.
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


#: GCP image coordinates may lie this share of the format's half size outside the frame (``rectify --model``).
FORMAT_MARGIN = 0.02


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="project file (JSON) with the photo's orientation and sensor")
    p.add_argument("--photo", required=True, metavar="ID", help="id of the photo in the project file")
    p.add_argument("--image", required=True, metavar="IMG", help="the photo's image file")
    p.add_argument("--gsd", type=cell_size, metavar="M", help="cell size, m (default: the nominal GSD; at most 1e4)")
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
    add_max_cells_argument(p)


#: The ``rectify --model`` choices: the photo's orientation, or a transformation fitted to GCPs.
MODELS = ("collinearity", "homography", "dlt")


def add_rectify_arguments(r: argparse.ArgumentParser) -> None:
    """The arguments of ``rectify``."""
    _add_common(r)
    r.add_argument("--height", type=finite_float, metavar="Z", help="plane height, m (default: mean height of --dem)")
    r.add_argument("--dem", metavar="DEM", help="DEM (.asc or .tif) whose mean height is the plane height")
    models = "collinearity: the photo's orientation (default); homography: fitted to >= 4 GCPs, no height; dlt: >= 6"
    r.add_argument("--model", choices=MODELS, default="collinearity", help=models + " GCPs not in one plane")
    add_gcps_argument(r, "--model homography|dlt: ")


def add_ortho_arguments(o: argparse.ArgumentParser) -> None:
    """The arguments of ``ortho``."""
    _add_common(o)
    o.add_argument("--dem", required=True, metavar="DEM", help="DEM: ESRI ASCII grid (.asc) or GeoTIFF (.tif)")
    o.add_argument("--no-occlusion", action="store_true", help="do not mask hidden ground")
    o.add_argument(
        "--tolerance",
        type=depth_tolerance,
        default=1.0,
        metavar="M",
        help="depth tolerance of the visibility test, m (default 1; at most 1000)",
    )


class _Inputs(NamedTuple):
    """The checked inputs of ``rectify`` and ``ortho``."""

    target: Path
    mask: Path | None
    photo: Any
    sensor: Any
    image: Any
    crs: Any
    dem: Any
    gcps: Any = None


def files(args: argparse.Namespace) -> Files:
    """The files of a ``rectify`` or ``ortho`` run (:attr:`photolib.cli.common.Command.files`)."""
    inputs = {"the project file": args.file, "--image": args.image, "--dem": args.dem}
    inputs["--gcps"] = getattr(args, "gcps", None)
    return inputs, {"--out": raster_output(args.out), "--mask": raster_output(args.mask, "mask")}


def _inputs(args: argparse.Namespace) -> _Inputs:
    if _fitted(args):  # no orientation needed: the GCPs (read before the image) fix the transformation
        project, points, sensor = load_photo(args, "sensor")
        photo, gcps = None, _gcps(args, project, points)
        _check_in_format(args, sensor, gcps)
    else:
        project, _, photo, sensor = load_photo(args, "photo", "sensor")
        gcps = None
    crs = ground_crs(project, args.file)
    dem = None
    if args.dem:
        with reading(args.dem, "the DEM"):
            dem = read_dem(args.dem)
        ground_crs(project, args.file, dem, args.dem)
    with reading(args.image, "the image"):
        sensor.check_image(image_header(args.image), what=f"image '{args.image}'")  # its size, before decoding
        image = read_image(args.image)
    mask = Path(args.mask) if args.mask else None
    return _Inputs(Path(args.out), mask, photo, sensor, image, crs, dem, gcps)


def _grid_size(args: argparse.Namespace, i: _Inputs, height: float | None) -> tuple[float, float, float] | None:
    """(columns, rows, cell size) of the output grid from --gsd, --bounds and the defaults, before
    anything is allocated; an estimate (the library's own defaults follow the DEM), or None when the
    library will refuse the geometry itself."""
    if height is None:  # an orthophoto: the mean terrain height, and the footprint between the lowest and highest
        top = min(i.dem.max_height, i.photo.Z0 - 1.0)
        z, levels = min(i.dem.mean_height, i.photo.Z0 - 1.0), (min(i.dem.min_height, top), top)
    else:
        z, levels = height, (height,)
    try:
        gsd = args.gsd or nominal_gsd(i.photo, i.sensor, z)
    except PhotolibError:
        return None
    if not args.gsd:
        plane = f"the plane Z = {z:g} m" if height is not None else f"the DEM's mean height, {z:g} m,"
        check_cell_size(gsd, f"{plane} is {i.photo.Z0 - z:.3g} m below the camera; give the height of the ground")
    try:
        if args.bounds:
            xmin, ymin, xmax, ymax = args.bounds
        else:
            corners = np.concatenate([image_footprint(i.photo, i.sensor, level)[:, :2] for level in levels])
            (xmin, ymin), (xmax, ymax) = corners.min(axis=0), corners.max(axis=0)
            if i.dem is not None and height is None:
                dx0, dy0, dx1, dy1 = i.dem.valid_bounds
                xmin, ymin, xmax, ymax = max(xmin, dx0), max(ymin, dy0), min(xmax, dx1), min(ymax, dy1)
    except PhotolibError:
        return None
    return (*cell_counts(xmin, ymin, xmax, ymax, gsd), gsd)


def _check_size(args: argparse.Namespace, i: _Inputs, height: float | None) -> None:
    """Refuse an output grid of more than --max-cells cells, saying what it would need."""
    size = _grid_size(args, i, height)
    if size is None:
        return
    _refuse_size(args, i, *size)


def _refuse_size(args: argparse.Namespace, i: _Inputs, cols: float, rows: float, gsd: float) -> None:
    image = np.asarray(i.image)
    check_grid_size(cols, rows, gsd, args.max_cells, image.dtype.itemsize * (image.shape[2] if image.ndim == 3 else 1))


def _write(
    args: argparse.Namespace,
    i: _Inputs,
    out: TextIO,
    err: TextIO,
    make: Callable[..., Any],
    *extra: Any,
    report: str | None = None,
    **options: Any,
) -> int:
    """``make(photo, sensor, image, *extra, **options, ...)`` writes the GeoTIFF into temporaries that
    replace the outputs only when complete; print ``report`` (if any) and its one-line summary."""
    try:
        with AtomicOutputs() as outputs:
            target = outputs.temporary(i.target)
            mask = outputs.temporary(i.mask) if i.mask else None
            result = make(
                i.photo,
                i.sensor,
                i.image,
                *extra,
                gsd=args.gsd,
                bounds=args.bounds,
                resampling=args.resampling,
                nodata=args.nodata,
                crs=i.crs,
                out=target,
                mask_out=mask,
                **options,
            )
            outputs.commit()
    except OSError as e:
        raise ImageFileError(f"cannot write '{i.target}': {e.strerror or e}") from None
    if report:
        print(report, file=out)
    print(f"wrote {i.target} and {i.target.with_suffix('.tfw').name}: {result.summary()}", file=out)
    if not result.counts.get("valid"):
        shares = ", ".join(
            f"{name} {100.0 * k / max(1, sum(result.counts.values())):.1f} %" for name, k in result.counts.items() if k
        )
        return no_data(err, i.target, shares)
    return EXIT_OK


# --------------------------------------------------------------------------- rectify --model homography|dlt

#: The library's name (:data:`photolib.gcp.MIN_POINTS`) of each model fitted to GCPs.
_METHOD = {"homography": "projective", "dlt": "dlt"}


def _fitted(args: argparse.Namespace) -> bool:
    """Whether the transformation is fitted to GCPs (``rectify --model homography|dlt``; ``ortho`` has no --model)."""
    return getattr(args, "model", "collinearity") != "collinearity"


def _check_model_options(args: argparse.Namespace) -> None:
    """Refuse options that do not apply to ``--model``, before anything is read."""
    if args.model == "collinearity" and args.gcps:
        raise InputError(
            "--gcps applies to --model homography and dlt only: --model collinearity (the default) "
            "uses the photo's orientation in the project file"
        )
    if args.model == "homography" and (args.height is not None or args.dem):
        raise InputError(
            "--model homography maps the photo onto the GCPs' own plane: --height and --dem do not apply "
            "(--model dlt rectifies onto the plane --height)"
        )


def _gcps(args: argparse.Namespace, project: Any, points: Any) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The photo's GCPs (:func:`photolib.cli.gcps.read_gcps`), at least as many as ``--model`` needs."""
    ids, xy, ground = read_gcps(args, project, points)
    need = MIN_POINTS[_METHOD[args.model]]
    if len(ids) < need:
        unmeasured = 0 if args.gcps else len(project.control) - len(ids)
        raise InsufficientControlError(
            f"--model {args.model} needs at least {need} GCPs, got {len(ids)} on photo {args.photo!r}"
            + (
                f" (the other {unmeasured} 'control' points of {args.file} are not measured on it)"
                if unmeasured
                else ""
            )
        )
    return ids, xy, ground


def _gcp_source(args: argparse.Namespace) -> str:
    return args.gcps or f"{args.file} (its 'control' points on photo {args.photo!r})"


def _check_in_format(args: argparse.Namespace, sensor: Any, gcps: tuple[list[str], np.ndarray, np.ndarray]) -> None:
    """Refuse GCP image coordinates outside the photo's format (the sensor's, :data:`FORMAT_MARGIN` more):
    pixels given as mm, or the coordinates of another camera."""
    ids, xy, _ = gcps
    half = np.array([sensor.width_px, sensor.height_px]) * sensor.pixel_size / 2
    outside = np.flatnonzero(np.any(np.abs(xy) > half * (1 + FORMAT_MARGIN), axis=1))
    if outside.size:
        k = int(outside[np.argmax(np.abs(xy[outside]).max(axis=1))])
        raise InputError(
            f"{_gcp_source(args)}: {outside.size} of {len(ids)} GCPs lie outside photo {args.photo!r}, e.g. "
            f"{ids[k]!r} at x, y = {xy[k, 0]:.6g}, {xy[k, 1]:.6g} mm, but the format is +-{half[0]:.4g} x "
            f"+-{half[1]:.4g} mm (the camera's sensor): image coordinates are mm from the frame's centre, x right, "
            f"y up; pixel column c, row r is x = (c + 0.5 - {sensor.width_px / 2:g}) {sensor.pixel_size:g}, "
            f"y = ({sensor.height_px / 2:g} - r - 0.5) {sensor.pixel_size:g}"
        )


def _mirrored(args: argparse.Namespace) -> InputError:
    return InputError(
        f"--model {args.model} fitted to the GCPs of {_gcp_source(args)} mirrors the photo (the image would come out "
        "as its mirror image): their X and Y are swapped, or an image axis is flipped; the columns are "
        "point,x,y,X,Y,Z with x right, y up (mm) and X east, Y north (m)"
    )


def _check_homography(args: argparse.Namespace, transform: Any, sensor: Any) -> None:
    """Refuse a homography that mirrors the photo: the sign of its Jacobian, det(H) / w^3, in the frame (one sign
    there unless the horizon crosses the frame, which the library refuses with its own message)."""
    H = transform.matrix
    w = np.column_stack([sensor.corners, np.ones(4)]) @ H[2]
    if (np.all(w > 0) or np.all(w < 0)) and np.linalg.det(H) * w[0] < 0:
        raise _mirrored(args)


def _check_dlt(args: argparse.Namespace, fit: Any, height: float) -> None:
    """Refuse a DLT that mirrors the photo (the GCPs behind its camera), or a plane at or above its centre."""
    try:
        centre = fit.decompose(args.photo).centre
    except GeometryError as e:
        if str(e).startswith(MIRRORED_AXES):
            raise _mirrored(args) from None
        raise GeometryError(f"--model dlt, {len(fit.point_ids)} GCPs of photo {args.photo!r}: {e}") from None
    if height >= centre[2]:
        plane = f"--height {height:g} m" if args.height is not None else f"the mean height of --dem, {height:g} m,"
        raise InputError(
            f"{plane} is at or above the camera: the DLT fitted to the GCPs puts its projection centre at "
            f"Z = {centre[2]:.6g} m; give the height of the ground below it (the GCPs' heights are "
            f"{fit.ground[:, 2].min():.6g} to {fit.ground[:, 2].max():.6g} m)"
        )


def _fit(args: argparse.Namespace, i: _Inputs) -> Any:
    """The homography (:func:`photolib.projective_transformation`) or the DLT (:func:`photolib.dlt_resection`)."""
    ids, xy, ground = i.gcps
    try:
        if args.model == "homography":
            return projective_transformation(xy, ground, ids=ids)
        return dlt_resection(xy, ground, ids=ids, name=args.photo)
    except CriticalConfigurationError as e:
        raise CriticalConfigurationError(
            f"--model {args.model}, {len(ids)} GCPs of photo {args.photo!r}: {e}"
        ) from None


def _fit_report(args: argparse.Namespace, fit: Any, height: float | None) -> str:
    """One line: the GCPs, the RMS of their residual vectors and the largest (m on the ground, or mm in the image)."""
    ids, v = fit.point_ids, np.hypot(fit.residuals[:, 0], fit.residuals[:, 1])
    k, unit = int(np.argmax(v)), "m" if args.model == "homography" else "mm"
    line = (
        f"{args.model} fitted to {len(ids)} GCPs of photo {args.photo} (redundancy {fit.redundancy}): "
        f"RMS residual {float(np.sqrt(np.mean(v**2))):.4g} {unit}, largest {v[k]:.4g} {unit} at GCP {ids[k]}"
    )
    if args.model == "homography":
        return line + f"; the GCPs' heights scatter {fit.plane_rms:.3g} m RMS about their plane"
    return line + f"; plane Z = {height:g} m"


def _homography_corners(transform: Any, sensor: Any) -> np.ndarray | None:
    """Ground X, Y of the image corners; None when the horizon crosses the frame (the library refuses it)."""
    w = np.column_stack([sensor.corners, np.ones(4)]) @ transform.matrix[2]
    return transform.apply(sensor.corners) if np.all(w > 0) else None


def _fitted_grid(args: argparse.Namespace, i: _Inputs, corners: np.ndarray | None) -> Georeference | None:
    """The output grid as the library makes it (the corners' bounding box, or --bounds, at --gsd or the
    cell size that keeps the pixel count), with the project's CRS; refused above --max-cells. None
    when a corner does not reach the ground (the library says why)."""
    if corners is None:
        return None
    far = "the plane is far from the camera: give the height of the ground" if args.model == "dlt" else "check the GCPs"
    if not np.all(np.isfinite(corners)):
        raise InputError(f"the photo's corners on the ground are not finite numbers ({far})")
    x, y = corners[:, 0], corners[:, 1]
    with np.errstate(over="ignore", invalid="ignore"):
        area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    gsd = args.gsd or float(np.sqrt(area / (i.sensor.width_px * i.sensor.height_px)))
    if not args.gsd:
        check_cell_size(gsd, f"the photo's footprint on the ground is {np.ptp(x):.3g} x {np.ptp(y):.3g} m; {far}")
    xmin, ymin, xmax, ymax = args.bounds or (*corners.min(axis=0), *corners.max(axis=0))
    _refuse_size(args, i, *cell_counts(xmin, ymin, xmax, ymax, gsd), gsd)
    return Georeference.from_bounds(xmin, ymin, xmax, ymax, gsd, crs=i.crs)


def _rectify_fitted(args: argparse.Namespace, i: _Inputs, out: TextIO, err: TextIO, height: float | None) -> int:
    """``rectify --model homography|dlt``: fit, report the fit, write the GeoTIFF on the grid of :func:`_fitted_grid`."""
    fit = _fit(args, i)
    if args.model == "homography":
        _check_homography(args, fit, i.sensor)
        corners = _homography_corners(fit, i.sensor)

        def make(photo: None, sensor: Any, image: Any, *, crs: Any, **options: Any) -> Any:  # crs: the grid's
            return rectify_with_homography(image, fit, sensor, **options)

    else:
        _check_dlt(args, fit, height)
        corners = dlt_footprint(fit.params, i.sensor.corners, height)[:, :2]

        def make(photo: None, sensor: Any, image: Any, *, crs: Any, **options: Any) -> Any:
            return rectify_with_dlt(image, fit, sensor, height, **options)

    grid = _fitted_grid(args, i, corners)
    return _write(args, i, out, err, make, grid=grid, report=_fit_report(args, fit, height))


def run_rectify(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``rectify``; returns the exit status (unusable input is raised as PhotolibError)."""
    _check_model_options(args)
    if args.height is not None:  # the library's plausibility rule, before anything is read, for every --model
        check_heights(args.height, "--height", hint="give the plane's height in metres")
    i = _inputs(args)
    if args.model == "homography":
        return _rectify_fitted(args, i, out, err, None)
    if args.height is None and i.dem is None:
        raise InputError("rectify needs the plane height: give --height Z (m) or --dem DEM (its mean height)")
    height = args.height if args.height is not None else i.dem.mean_height
    if args.model == "dlt":
        return _rectify_fitted(args, i, out, err, height)
    _check_size(args, i, height)
    return _write(args, i, out, err, rectify_object_space, height=args.height, dem=i.dem)


def run_ortho(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``ortho``; returns the exit status (unusable input is raised as PhotolibError)."""
    i = _inputs(args)
    _check_size(args, i, None)
    return _write(args, i, out, err, orthophoto, i.dem, occlusion=not args.no_occlusion, tolerance=args.tolerance)


#: The ``rectify`` entry of the command table.
RECTIFY = Command(
    "rectify",
    "rectification onto a plane, by the orientation or a homography/DLT fitted to GCPs",
    _RECTIFY_HELP,
    add_rectify_arguments,
    run_rectify,
    files,
)
#: The ``ortho`` entry of the command table.
ORTHO = Command(
    "ortho", "orthophoto on a DEM with occlusion masking", _ORTHO_HELP, add_ortho_arguments, run_ortho, files
)
