#!/usr/bin/env python
"""Make the course terrain model data/terrain_dem.asc and data/terrain_dem.tif.

The terrain is real: a window of the Jacksboro fault DEM that ships with
matplotlib as sample data (3 arc-second cells, Tennessee), resampled to a
10 m grid in the local ground system of the lecture's two photos and with its
relief scaled linearly to about 100-250 m (see data/README.md, section
"terrain_dem").

Usage::

    python scripts/make_terrain.py             # (re)write the two files in data/
    python scripts/make_terrain.py --out DIR   # write them into DIR instead
    python scripts/make_terrain.py --check     # exit 1 if data/ differs from a fresh generation

The result depends only on the sample file and on the constants below, so two
runs give identical bytes.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

import numpy as np
from matplotlib import cbook
from scipy import ndimage

REPO = Path(__file__).resolve().parent.parent
try:
    from photolib.dem import DEM
    from photolib.demfile import read_esri_ascii, read_geotiff_dem, write_esri_ascii, write_geotiff_dem
except ImportError:  # running from a checkout without photolib installed
    sys.path.insert(0, str(REPO))
    from photolib.dem import DEM
    from photolib.demfile import read_esri_ascii, read_geotiff_dem, write_esri_ascii, write_geotiff_dem

DATA_DIR = REPO / "data"
ASC_NAME = "terrain_dem.asc"
TIF_NAME = "terrain_dem.tif"

SOURCE = "jacksboro_fault_dem.npz"
EARTH_RADIUS = 6_371_008.8  # m, mean radius: metres per radian of latitude

# Output grid: cell centres X -600..3400 m, Y 2500..-700 m (north row first).
X_ORIGIN, Y_ORIGIN = -600.0, 2500.0
CELL_SIZE = 10.0
SHAPE = (321, 401)  # (rows, columns)
NODATA = -9999.0
HEIGHT_FORMAT = "%.3f"  # 1 mm

# Source cell (row, column of the sample grid, row 0 = north) under the
# centre of the output's upper-left cell. Chosen by looking at candidate
# windows: a ridge with steep flanks between two valleys under the photos.
SOURCE_ROW, SOURCE_COL = 220, 326

# Linear height scaling: the lowest cell becomes Z_MIN, and the cell at
# (X, Y) = PIN_XY gets PIN_Z, so that point 1 of the lecture's Example 1
# (X 1260, Y 1410, Z 210 m) lies on the terrain. The top comes out at ~250 m.
Z_MIN = 100.0
PIN_XY = (1260.0, 1410.0)
PIN_Z = 210.0


def load_source() -> tuple[np.ndarray, float, float]:
    """The sample elevations (m) and their cell sizes east and north (m)."""
    with np.load(cbook.get_sample_data(SOURCE, asfileobj=False)) as npz:
        elevation = npz["elevation"].astype(np.float64)
        dx_deg, dy_deg = float(npz["dx"]), float(npz["dy"])
        latitude = 0.5 * (float(npz["ymin"]) + float(npz["ymax"]))
    metres_per_degree = EARTH_RADIUS * np.pi / 180.0
    return elevation, dx_deg * metres_per_degree * np.cos(np.radians(latitude)), dy_deg * metres_per_degree


def generate() -> DEM:
    """Compute the terrain DEM (heights rounded to the precision written to the .asc file)."""
    elevation, dx_m, dy_m = load_source()
    ny, nx = SHAPE
    X, Y = np.meshgrid(X_ORIGIN + CELL_SIZE * np.arange(nx), Y_ORIGIN - CELL_SIZE * np.arange(ny))
    rows = SOURCE_ROW + (Y_ORIGIN - Y) / dy_m
    cols = SOURCE_COL + (X - X_ORIGIN) / dx_m
    margin = 2  # source cells kept clear of the sample's edge
    if (
        min(rows.min(), cols.min()) < margin
        or rows.max() > elevation.shape[0] - 1 - margin
        or cols.max() > elevation.shape[1] - 1 - margin
    ):
        raise SystemExit("the window is too close to the edge of the sample DEM")
    # Cubic B-spline interpolation (prefiltered over the whole sample grid): smooth and deterministic.
    relief = ndimage.map_coordinates(elevation, [rows, cols], order=3, mode="nearest")

    pin_row = round((Y_ORIGIN - PIN_XY[1]) / CELL_SIZE)
    pin_col = round((PIN_XY[0] - X_ORIGIN) / CELL_SIZE)
    low = relief.min()
    heights = Z_MIN + (relief - low) * ((PIN_Z - Z_MIN) / (relief[pin_row, pin_col] - low))
    # Round exactly as the .asc file will store them, so that both files hold the same numbers.
    heights = np.char.mod(HEIGHT_FORMAT, heights).astype(np.float64)
    return DEM(heights, X_ORIGIN, Y_ORIGIN, CELL_SIZE, nodata=NODATA)


def write(dem: DEM, out_dir: Path) -> tuple[Path, Path]:
    """Write the .asc and the .tif (float64, same grid) into `out_dir`."""
    out_dir.mkdir(parents=True, exist_ok=True)
    asc, tif = out_dir / ASC_NAME, out_dir / TIF_NAME
    write_esri_ascii(dem, asc, fmt=HEIGHT_FORMAT)
    write_geotiff_dem(dem, tif, dtype="float64")
    return asc, tif


def _differences(name: str, found: DEM, expected: DEM, tolerance: float = 1e-9) -> list[str]:
    problems = []
    if found.shape != expected.shape:
        return [f"{name}: shape {found.shape}, expected {expected.shape}"]
    for attribute in ("x_origin", "y_origin", "cell_size", "nodata"):
        a, b = getattr(found, attribute), getattr(expected, attribute)
        if abs(a - b) > tolerance:
            problems.append(f"{name}: {attribute} = {a!r}, expected {b!r}")
    if not np.array_equal(found.valid_mask, expected.valid_mask):
        problems.append(f"{name}: no-data cells differ")
    else:
        worst = float(np.nanmax(np.abs(found.heights - expected.heights)))
        if worst > tolerance:
            problems.append(f"{name}: heights differ by up to {worst:.6g} m")
    return problems


def check(data_dir: Path = DATA_DIR) -> list[str]:
    """Compare the files in `data_dir` with a fresh generation; return the problems found (empty: up to date)."""
    expected = generate()
    problems = []
    for name, reader in ((ASC_NAME, read_esri_ascii), (TIF_NAME, read_geotiff_dem)):
        path = Path(data_dir) / name
        if not path.is_file():
            problems.append(f"{name}: missing in {data_dir}")
            continue
        problems += _differences(name, reader(path), expected)
    return problems


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="only compare the files with a fresh generation")
    parser.add_argument("--out", type=Path, default=DATA_DIR, help=f"output folder (default {DATA_DIR})")
    args = parser.parse_args(argv)

    if args.check:
        problems = check(args.out)
        for problem in problems:
            print(f"OUT OF DATE: {problem}", file=sys.stderr)
        if problems:
            print("regenerate with: python scripts/make_terrain.py", file=sys.stderr)
            return 1
        print(f"{ASC_NAME} and {TIF_NAME} in {args.out} are up to date")
        return 0

    dem = generate()
    for path in write(dem, args.out):
        print(f"wrote {path} ({path.stat().st_size} bytes, sha256 {sha256(path)})")
    xmin, ymin, xmax, ymax = dem.bounds
    print(
        f"grid {dem.shape[0]} x {dem.shape[1]} cells of {dem.cell_size} m, edges X {xmin}..{xmax} m, "
        f"Y {ymin}..{ymax} m; Z {dem.min_height:.3f}..{dem.max_height:.3f} m (mean {dem.mean_height:.3f} m)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
