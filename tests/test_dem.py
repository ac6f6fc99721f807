"""Tests of photolib.dem: interpolation, domain and no-data handling, file formats, committed data."""

import doctest
import importlib.util
from pathlib import Path

import numpy as np
import pytest
import tifffile

import photolib.dem as dem_module
from photolib.dem import DEM
from photolib.demfile import read_dem, read_esri_ascii, read_geotiff_dem, write_esri_ascii, write_geotiff_dem
from photolib.errors import DemError, DemFileNotFoundError, InputError, OutsideDemError, RasterFormatError

REPO = Path(__file__).resolve().parent.parent
METHODS = ["nearest", "bilinear", "bicubic"]

# A tilted plane on a grid with a non-trivial georeference.
A, B, C = 0.013, -0.021, 180.0
X0, Y0, CELL, SHAPE = 1000.0, 2000.0, 7.5, (12, 15)


def plane(X, Y):
    return A * X + B * Y + C


def quadratic(X, Y):
    return 150.0 + 1e-3 * (X - 1050.0) ** 2 - 2e-3 * (X - 1000.0) * (Y - 1950.0) + 5e-4 * (Y - 1960.0) ** 2


@pytest.fixture(scope="module")
def plane_dem():
    return DEM.from_function(plane, x_origin=X0, y_origin=Y0, cell_size=CELL, shape=SHAPE)


def random_points(dem, n=500, seed=1, edges=False):
    """Random points inside the cell-centre extent (or the cell-edge extent)."""
    xmin, ymin, xmax, ymax = dem.bounds if edges else dem.valid_bounds
    rng = np.random.default_rng(seed)
    return rng.uniform(xmin, xmax, n), rng.uniform(ymin, ymax, n)


def outer_points(dem):
    """The four corner cell centres and points on the outer centre lines."""
    xmin, ymin, xmax, ymax = dem.valid_bounds
    X = np.array([xmin, xmax, xmax, xmin, 0.5 * (xmin + xmax), xmin, xmax, 1013.3])
    Y = np.array([ymin, ymin, ymax, ymax, ymax, 1961.1, 1930.0, ymin])
    return X, Y


# --------------------------------------------------------------------------- #
# Grid, georeference, construction
# --------------------------------------------------------------------------- #


def test_georeference_properties(plane_dem):
    ny, nx = SHAPE
    assert plane_dem.shape == SHAPE
    assert plane_dem.bounds == (X0 - CELL / 2, Y0 - (ny - 0.5) * CELL, X0 + (nx - 0.5) * CELL, Y0 + CELL / 2)
    assert plane_dem.valid_bounds == (X0, Y0 - (ny - 1) * CELL, X0 + (nx - 1) * CELL, Y0)
    x, y = plane_dem.cell_centres()
    assert x.shape == (nx,) and y.shape == (ny,)
    assert x[0] == X0 and y[0] == Y0 and np.all(np.diff(x) > 0) and np.all(np.diff(y) < 0)
    assert plane_dem.heights[0, 0] == pytest.approx(plane(X0, Y0))
    assert plane_dem.heights[-1, 2] == pytest.approx(plane(X0 + 2 * CELL, Y0 - (ny - 1) * CELL))
    Xc, Yc = np.meshgrid(x, y)
    assert plane_dem.min_height == pytest.approx(plane(Xc, Yc).min())
    assert plane_dem.max_height == pytest.approx(plane(Xc, Yc).max())
    assert plane_dem.mean_height == pytest.approx(plane(Xc, Yc).mean())


def test_xy_and_rowcol_are_inverse(plane_dem):
    rng = np.random.default_rng(3)
    row, col = rng.uniform(-1, 13, (4, 5)), rng.uniform(-1, 16, (4, 5))
    X, Y = plane_dem.xy_of(row, col)
    assert X.shape == (4, 5)
    r, c = plane_dem.rowcol_of(X, Y)
    np.testing.assert_allclose(r, row, atol=1e-12)
    np.testing.assert_allclose(c, col, atol=1e-12)
    assert plane_dem.xy_of(2, 3) == (X0 + 3 * CELL, Y0 - 2 * CELL)


def test_heights_are_a_read_only_copy_with_nan_for_nodata():
    raw = np.array([[1.0, 2.0, 3.0], [4.0, -32768.0, 6.0]])
    dem = DEM(raw, 0.0, 10.0, 10.0, nodata=-32768.0)
    raw[0, 0] = 99.0
    assert dem.heights[0, 0] == 1.0
    assert np.isnan(dem.heights[1, 1]) and dem.nodata_count == 1
    assert dem.valid_mask.tolist() == [[True, True, True], [True, False, True]]
    assert (dem.min_height, dem.max_height, dem.mean_height) == (1.0, 6.0, 3.2)
    with pytest.raises(ValueError):
        dem.heights[0, 0] = 5.0
    masked = DEM(np.ma.masked_array(raw, mask=[[0, 0, 1], [0, 0, 0]]), 0.0, 10.0, 10.0, nodata=-32768.0)
    assert masked.nodata_count == 2


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        (dict(heights=np.zeros(5)), DemError, "2-D grid"),
        (dict(heights=np.zeros((1, 5))), DemError, "at least 2 x 2"),
        (dict(heights=np.full((2, 2), -9999.0)), DemError, "no valid cell"),
        (dict(heights=np.array([[1.0, np.inf], [1.0, 1.0]])), DemError, "infinite"),
        (dict(cell_size=0.0), InputError, "cell_size must be > 0"),
        (dict(cell_size=-5.0), InputError, "cell_size must be > 0"),
        (dict(x_origin=np.nan), InputError, "x_origin must be finite"),
        (dict(y_origin="north"), InputError, "y_origin must be a number"),
        (dict(epsg=3.5), InputError, "EPSG"),
    ],
)
def test_bad_dem_construction(kwargs, error, text):
    args = dict(heights=np.zeros((2, 2)), x_origin=0.0, y_origin=0.0, cell_size=1.0) | kwargs
    with pytest.raises(error, match=text):
        DEM(**args)


# --------------------------------------------------------------------------- #
# Interpolation
# --------------------------------------------------------------------------- #


@pytest.mark.parametrize("method", ["bilinear", "bicubic"])
def test_interpolation_is_exact_on_a_plane(plane_dem, method):
    X, Y = random_points(plane_dem)
    np.testing.assert_allclose(plane_dem.height(X, Y, method=method), plane(X, Y), rtol=0, atol=1e-9)
    X, Y = outer_points(plane_dem)
    np.testing.assert_allclose(plane_dem.height(X, Y, method=method), plane(X, Y), rtol=0, atol=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_every_method_returns_the_cell_heights_at_cell_centres(plane_dem, method):
    Xc, Yc = np.meshgrid(*plane_dem.cell_centres())
    np.testing.assert_allclose(plane_dem.height(Xc, Yc, method=method), plane_dem.heights, rtol=0, atol=1e-9)


def test_bicubic_is_exact_on_a_quadratic_and_bilinear_is_not():
    dem = DEM.from_function(quadratic, x_origin=X0, y_origin=Y0, cell_size=CELL, shape=SHAPE)
    X, Y = random_points(dem, seed=7)
    expected = quadratic(X, Y)
    np.testing.assert_allclose(dem.height(X, Y, method="bicubic"), expected, rtol=0, atol=1e-9)
    assert np.abs(dem.height(X, Y, method="bilinear") - expected).max() > 1e-3


def test_nearest_picks_the_cell_that_contains_the_point():
    ny, nx = 6, 9
    dem = DEM(np.arange(ny * nx, dtype=float).reshape(ny, nx), x_origin=-20.0, y_origin=40.0, cell_size=5.0)
    X, Y = random_points(dem, n=1000, seed=11, edges=True)
    xmin, ymin, xmax, ymax = dem.bounds
    col = np.floor((X - xmin) / 5.0)
    row = np.floor((ymax - Y) / 5.0)
    np.testing.assert_array_equal(dem.height(X, Y, method="nearest"), row * nx + col)
    # The outer cell edges belong to the grid; on an inner edge the east/south cell is taken.
    assert dem.height([xmin, xmax, -17.5], [ymax, ymin, 37.5], method="nearest").tolist() == [0.0, 53.0, 10.0]


@pytest.mark.parametrize("method", METHODS)
def test_shapes_broadcast_and_scalars_give_scalars(plane_dem, method):
    X = np.linspace(1010.0, 1090.0, 5)[:, None]
    Y = np.array([1930.0, 1950.0, 1990.0])
    Z = plane_dem.height(X, Y, method=method)
    assert Z.shape == (5, 3)
    z = plane_dem.height(1040.0, 1970.0, method=method)
    assert np.ndim(z) == 0 and isinstance(z, float)


def test_gradient_and_slope_of_a_plane_are_exact(plane_dem):
    X, Y = random_points(plane_dem, seed=5)
    X = np.r_[X, outer_points(plane_dem)[0]]
    Y = np.r_[Y, outer_points(plane_dem)[1]]
    gx, gy = plane_dem.gradient(X, Y)
    np.testing.assert_allclose(gx, A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(gy, B, rtol=0, atol=1e-12)  # sign: Y points north, rows run south
    np.testing.assert_allclose(plane_dem.slope(X, Y), np.arctan(np.hypot(A, B)), rtol=0, atol=1e-12)


def test_gradient_follows_the_terrain():
    dem = DEM.from_function(quadratic, x_origin=X0, y_origin=Y0, cell_size=1.0, shape=(60, 80))
    X, Y = np.array([1020.0, 1050.5, 1071.2]), np.array([1960.0, 1985.3, 1950.0])
    gx, gy = dem.gradient(X, Y)
    np.testing.assert_allclose(gx, 2e-3 * (X - 1050.0) - 2e-3 * (Y - 1950.0), atol=1e-9)
    np.testing.assert_allclose(gy, -2e-3 * (X - 1000.0) + 1e-3 * (Y - 1960.0), atol=1e-9)


# --------------------------------------------------------------------------- #
# Outside the DEM and no-data cells
# --------------------------------------------------------------------------- #


@pytest.fixture(scope="module")
def holed_dem():
    """10 x 10 plane with one no-data cell at row 4, col 5 (cell centre X 50, Y 50)."""
    heights = plane(*np.meshgrid(10.0 * np.arange(10), 90.0 - 10.0 * np.arange(10)))
    heights[4, 5] = -9999.0
    return DEM(heights, x_origin=0.0, y_origin=90.0, cell_size=10.0)


def test_raise_mode_reports_count_first_point_and_bounds(plane_dem):
    xmin, ymin, xmax, ymax = plane_dem.valid_bounds
    X = np.array([1050.0, xmax + 0.01, 1050.0, 900.0, 1060.0])
    Y = np.array([1950.0, 1950.0, ymax + 1.0, 1950.0, 1960.0])
    with pytest.raises(OutsideDemError) as info:
        plane_dem.height(X, Y)
    message = str(info.value)
    assert "3 of 5 points are outside the DEM" in message
    assert f"first: X = {xmax + 0.01:.3f} m, Y = 1950.000 m at index (1,)" in message
    assert f"X {xmin:.3f}..{xmax:.3f} m" in message and f"Y {ymin:.3f}..{ymax:.3f} m" in message
    assert "outside='mask'" in message
    assert info.value.mask.tolist() == [False, True, True, True, False]
    assert info.value.n_outside == 3 and info.value.n_nodata == 0


def test_raise_mode_names_nodata(holed_dem):
    with pytest.raises(OutsideDemError, match=r"1 of 1 point is .*1 using no-data cells.*uses a no-data cell"):
        holed_dem.height(45.0, 45.0)


@pytest.mark.parametrize("method", METHODS)
def test_points_just_beyond_the_domain_are_outside(plane_dem, method):
    xmin, ymin, xmax, ymax = plane_dem.bounds if method == "nearest" else plane_dem.valid_bounds
    eps = 1e-6
    X = np.array([xmin - eps, xmax + eps, 1050.0, 1050.0, xmin, xmax])
    Y = np.array([1950.0, 1950.0, ymin - eps, ymax + eps, ymin, ymax])
    Z = plane_dem.height(X, Y, method=method, outside="mask")
    assert isinstance(Z, np.ma.MaskedArray)
    assert Z.mask.tolist() == [True, True, True, True, False, False]
    assert np.all(np.isnan(Z.data[Z.mask]))


def test_mask_mode_masks_exactly_the_points_touching_nodata(holed_dem):
    # Bilinear: every point strictly inside the four cells around the hole centre (40..60 m) is
    # masked; points on the valid neighbour centres (weight 0 on the hole) are not.
    X = np.array([45.0, 55.0, 59.9, 40.1, 40.0, 60.0, 50.0, 50.0, 30.0, 50.0, 120.0])
    Y = np.array([45.0, 55.0, 40.1, 59.9, 50.0, 50.0, 40.0, 60.0, 30.0, 50.0, 50.0])
    expect = [True, True, True, True, False, False, False, False, False, True, True]
    Z = holed_dem.height(X, Y, outside="mask")
    assert Z.mask.tolist() == expect
    np.testing.assert_allclose(Z.compressed(), plane(X, Y)[~np.array(expect)], atol=1e-9)
    # Nearest: only the points in the hole cell itself (45 <= X < 55, 45 < Y <= 55).
    nearest = holed_dem.height(X, Y, method="nearest", outside="mask")
    assert nearest.mask.tolist() == [False, False, False, False, False, False, False, False, False, True, True]
    # Bicubic reaches one more cell: a point 1.5 cells from the hole centre is masked only there.
    bicubic = holed_dem.height([35.0, 25.0], [50.0, 50.0], method="bicubic", outside="mask")
    bilinear = holed_dem.height([35.0, 25.0], [50.0, 50.0], method="bilinear", outside="mask")
    assert bicubic.mask.tolist() == [True, False] and bilinear.mask.tolist() == [False, False]


def test_gradient_masks_like_height(holed_dem):
    gx, gy = holed_dem.gradient([45.0, 20.0, 95.0], [45.0, 20.0, 20.0], outside="mask")
    assert gx.mask.tolist() == gy.mask.tolist() == [True, False, True]
    assert gx[1] == pytest.approx(A) and gy[1] == pytest.approx(B)
    # Next to the hole the central difference falls back to a one-sided one (still exact on a plane).
    gx, gy = holed_dem.gradient(40.0, 50.0)
    assert (gx, gy) == (pytest.approx(A), pytest.approx(B))
    with pytest.raises(OutsideDemError):
        holed_dem.slope(50.0, 50.0)


def test_masked_input_coordinates_stay_masked(plane_dem):
    X = np.ma.masked_array([1020.0, 1030.0, np.nan], mask=[False, True, True])
    Z = plane_dem.height(X, 1950.0, outside="mask")
    assert Z.mask.tolist() == [False, True, True]
    assert Z[0] == pytest.approx(plane(1020.0, 1950.0))
    with pytest.raises(InputError, match="outside='mask'"):
        plane_dem.height(X, 1950.0)


@pytest.mark.parametrize(
    "call, text",
    [
        (lambda d: d.height(1020.0, 1950.0, method="cubic"), "method must be one of"),
        (lambda d: d.height(1020.0, 1950.0, outside="clip"), "outside must be one of"),
        (lambda d: d.height([1020.0, np.nan], 1950.0), "must be finite"),
        (lambda d: d.height(np.zeros(3), np.zeros(4)), "do not broadcast"),
        (lambda d: d.height("a", 1950.0), "numbers"),
    ],
)
def test_bad_lookup_arguments(plane_dem, call, text):
    with pytest.raises(InputError, match=text):
        call(plane_dem)


# --------------------------------------------------------------------------- #
# ESRI ASCII grid
# --------------------------------------------------------------------------- #


def assert_same_dem(a, b, atol=1e-9):
    assert a.shape == b.shape
    for name in ("x_origin", "y_origin", "cell_size", "nodata"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=0, abs=atol), name
    np.testing.assert_array_equal(a.valid_mask, b.valid_mask)
    np.testing.assert_allclose(a.heights, b.heights, rtol=0, atol=atol)


@pytest.mark.parametrize("header", ["corner", "center"])
def test_esri_ascii_round_trip(tmp_path, holed_dem, header):
    path = tmp_path / "dem.asc"
    write_esri_ascii(holed_dem, path, fmt="%.6f", header=header)
    text = path.read_text()
    assert ("xllcorner" in text) == (header == "corner") and ("xllcenter" in text) == (header == "center")
    assert "\n-9999.0 " in text or " -9999.0 " in text
    back = read_dem(path)
    assert_same_dem(back, holed_dem, atol=5e-7)


def test_corner_and_centre_headers_give_the_same_georeference(tmp_path):
    rows = "1 2 3\n4 5 6\n"
    (tmp_path / "corner.asc").write_text(
        "ncols 3\nnrows 2\nxllcorner 995\nyllcorner 1985\ncellsize 10\nNODATA_value -1\n" + rows
    )
    # Keys in another order, in other letter cases, with blank lines.
    (tmp_path / "centre.asc").write_text(
        "CELLSIZE 10\n\nnodata_VALUE -1\nYllCenter 1990\nNROWS 2\nxllcenter 1000\nNcols 3\n" + rows
    )
    corner, centre = read_esri_ascii(tmp_path / "corner.asc"), read_esri_ascii(tmp_path / "centre.asc")
    for dem in (corner, centre):
        assert (dem.x_origin, dem.y_origin, dem.cell_size, dem.nodata) == (1000.0, 2000.0, 10.0, -1.0)
        assert dem.bounds == (995.0, 1985.0, 1025.0, 2005.0)
        assert dem.heights.tolist() == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]


def test_ascii_values_may_wrap_and_default_nodata(tmp_path):
    path = tmp_path / "wrapped.asc"
    path.write_text("ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4 -9999\n6\n")
    dem = read_esri_ascii(path)
    assert dem.nodata == -9999.0 and dem.nodata_count == 1 and dem.heights[0].tolist() == [1.0, 2.0, 3.0]


GOOD_HEADER = {"ncols": "3", "nrows": "2", "xllcorner": "0", "yllcorner": "0", "cellsize": "10"}
GOOD_DATA = "1 2 3\n4 5 6\n"


def asc_text(drop=(), data=GOOD_DATA, **changes):
    header = {k: v for k, v in (GOOD_HEADER | changes).items() if k not in drop}
    return "".join(f"{key} {value}\n" for key, value in header.items()) + data


@pytest.mark.parametrize(
    "text, message",
    [
        (asc_text(drop=["ncols"]), r"missing header key 'ncols'"),
        (asc_text(drop=["nrows"]), r"missing header key 'nrows'"),
        (asc_text(drop=["cellsize"]), r"missing header key 'cellsize'"),
        (asc_text(drop=["yllcorner"]), r"missing header key 'yllcorner'"),
        (asc_text(drop=["xllcorner", "yllcorner"], xllcenter="5"), r"missing header key 'yllcenter'"),
        (asc_text(xllcenter="5"), r"mixes"),
        (asc_text(cellsize="ten"), r"line 5: header key 'cellsize' has a non-numeric value 'ten'"),
        (asc_text(cellsize="0"), r"cellsize must be > 0"),
        (asc_text(cellsize="-10"), r"cellsize must be > 0"),
        (asc_text(cellsize="nan"), r"must be finite"),
        (asc_text(ncols="3.5"), r"ncols must be a positive integer"),
        (asc_text(nrows="0", data=""), r"nrows must be a positive integer"),
        (asc_text(xllcorner="1e3x"), r"non-numeric value '1e3x'"),
        (asc_text(data="1 2 3\n4 5\n"), r"expected nrows x ncols = 2 x 3 = 6 heights after the header, found 5"),
        (asc_text(data="1 2 3\n4 5 6 7\n"), r"= 6 heights after the header, found 7"),
        (asc_text(data="1 2 3\n4 x 6\n"), r"line 7: non-numeric height 'x'"),
        (asc_text(data="1 2 3\n4 nan 6\n"), r"non-finite height 'nan'"),
        (asc_text(data="1 2 3\n4 5 6\n").replace("cellsize 10", "cellsize 10 m"), r"line 5: a header line must be"),
        (asc_text(dx="10"), r"unknown header key 'dx'"),
        ("ncols 3\nNCOLS 3\n" + asc_text(drop=["ncols"]), r"line 2: header key 'NCOLS' appears twice"),
        (asc_text(ncols="1", nrows="1", data="5\n"), r"at least 2 x 2"),
    ],
)
def test_malformed_ascii_grids(tmp_path, text, message):
    path = tmp_path / "bad.asc"
    path.write_text(text)
    with pytest.raises(RasterFormatError, match=message) as info:
        read_dem(path)
    assert str(path) in str(info.value)


def test_ascii_with_non_ascii_bytes(tmp_path):
    path = tmp_path / "binary.asc"
    path.write_bytes(b"ncols \xff\x00\n")
    with pytest.raises(RasterFormatError, match="non-ASCII"):
        read_esri_ascii(path)


@pytest.mark.parametrize("reader", [read_dem, read_esri_ascii, read_geotiff_dem])
def test_missing_file_names_the_path(tmp_path, reader):
    path = tmp_path / "nowhere" / "dem.asc"
    with pytest.raises(DemFileNotFoundError, match="DEM file not found") as info:
        reader(path)
    assert str(path) in str(info.value)
    assert isinstance(info.value, FileNotFoundError) and isinstance(info.value, DemError)


def test_unknown_suffix_and_directory(tmp_path):
    (tmp_path / "dem.xyz").write_text("1 2 3\n")
    with pytest.raises(RasterFormatError, match=r"suffix '\.xyz'"):
        read_dem(tmp_path / "dem.xyz")
    (tmp_path / "folder.asc").mkdir()
    with pytest.raises(RasterFormatError, match="not a file"):
        read_dem(tmp_path / "folder.asc")


# --------------------------------------------------------------------------- #
# GeoTIFF
# --------------------------------------------------------------------------- #


def tiff_tags(path):
    with tifffile.TiffFile(path) as tif:
        page = tif.pages[0]
        return {tag.code: tag.value for tag in page.tags}, page.dtype


def geo_key_dict(directory):
    return {directory[i]: directory[i + 3] for i in range(4, len(directory), 4)}


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_geotiff_round_trip(tmp_path, holed_dem, dtype):
    path = tmp_path / "dem.tif"
    write_geotiff_dem(holed_dem, path, crs_epsg=32639, dtype=dtype)
    tags, stored = tiff_tags(path)
    assert stored == np.dtype(dtype)
    assert tags[33550] == (10.0, 10.0, 0.0)
    assert tags[33922] == (0.0, 0.0, 0.0, -5.0, 95.0, 0.0)
    keys = geo_key_dict(tags[34735])
    assert tags[34735][:4] == (1, 1, 0, 4)
    assert keys == {1024: 1, 1025: 1, 3072: 32639, 3076: 9001}  # ProjLinearUnits = metre
    assert float(tags[42113]) == -9999.0
    back = read_geotiff_dem(path)
    assert back.epsg == 32639
    assert_same_dem(back, holed_dem, atol=0.0 if dtype == "float64" else 1e-4)


def test_geotiff_without_epsg_and_write_is_reproducible(tmp_path, plane_dem):
    write_geotiff_dem(plane_dem, tmp_path / "a.tif")
    write_geotiff_dem(plane_dem, tmp_path / "b.tif")
    assert (tmp_path / "a.tif").read_bytes() == (tmp_path / "b.tif").read_bytes()
    tags, _ = tiff_tags(tmp_path / "a.tif")
    assert 3072 not in geo_key_dict(tags[34735])
    back = read_dem(tmp_path / "a.tif")
    assert back.epsg is None
    assert_same_dem(back, plane_dem, atol=1e-12)


def write_raw_tiff(
    path,
    data,
    *,
    scale=(10.0, 10.0, 0.0),
    tiepoint=None,
    raster_type=1,
    model_type=1,
    transformation=None,
    nodata=None,
    extra_keys=(),
):
    keys = [(1024, model_type), (1025, raster_type), *extra_keys]
    directory = [1, 1, 0, len(keys)] + [v for key, value in keys for v in (key, 0, 1, value)]
    tags = [(34735, "H", len(directory), directory, True)]
    if scale is not None:
        tags.append((33550, "d", 3, scale, True))
    if tiepoint is not None:
        tags.append((33922, "d", len(tiepoint), tiepoint, True))
    if transformation is not None:
        tags.append((34264, "d", 16, transformation, True))
    if nodata is not None:
        tags.append((42113, "s", 0, nodata, True))
    tifffile.imwrite(path, data, photometric="minisblack", metadata=None, extratags=tags)


DATA = np.arange(12, dtype=np.float32).reshape(3, 4)


def test_tiepoint_anywhere_and_pixel_is_point(tmp_path):
    # One ground georeference (upper-left cell centre at X 505, Y 995, 10 m cells) written three ways.
    variants = {
        "area_origin.tif": dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0)),
        "area_elsewhere.tif": dict(tiepoint=(3, 2, 0, 530.0, 980.0, 0)),
        "point_origin.tif": dict(tiepoint=(0, 0, 0, 505.0, 995.0, 0), raster_type=2),
        "point_elsewhere.tif": dict(tiepoint=(1.5, 1, 0, 520.0, 985.0, 0), raster_type=2),
        "transformation.tif": dict(scale=None, transformation=(10, 0, 0, 500, 0, -10, 0, 1000, 0, 0, 0, 0, 0, 0, 0, 1)),
    }
    for name, kwargs in variants.items():
        write_raw_tiff(tmp_path / name, DATA, **kwargs)
        dem = read_geotiff_dem(tmp_path / name)
        assert (dem.x_origin, dem.y_origin, dem.cell_size) == (505.0, 995.0, 10.0), name
        assert dem.heights.dtype == np.float64 and dem.heights.tolist() == DATA.tolist()


def test_geotiff_nodata_tag_and_nan_pixels(tmp_path):
    data = DATA.astype(np.float64)
    data[0, 1], data[2, 3] = -32767.0, np.nan
    write_raw_tiff(tmp_path / "nd.tif", data, tiepoint=(0, 0, 0, 0.0, 30.0, 0), nodata="-32767")
    dem = read_geotiff_dem(tmp_path / "nd.tif")
    assert dem.nodata == -32767.0 and dem.nodata_count == 2
    assert not dem.valid_mask[0, 1] and not dem.valid_mask[2, 3]
    ints = np.arange(12, dtype=np.int16).reshape(3, 4)
    write_raw_tiff(tmp_path / "int.tif", ints, tiepoint=(0, 0, 0, 0.0, 30.0, 0), nodata="nan")
    assert read_geotiff_dem(tmp_path / "int.tif").heights.tolist() == ints.tolist()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (
            dict(scale=None, transformation=(10, 0.5, 0, 500, 0.5, -10, 0, 1000, 0, 0, 0, 0, 0, 0, 0, 1)),
            "rotated or sheared",
        ),
        (dict(tiepoint=None), "no georeference"),
        (dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0, 4, 3, 0, 540.0, 970.0, 0)), "2 tiepoints"),
        (dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0), scale=(10.0, 20.0, 0.0)), "non-square"),
        (dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0), scale=(10.0, -10.0, 0.0)), "must be positive"),
        (dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0), model_type=2), "geographic"),
        (dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0), raster_type=7), "GTRasterTypeGeoKey"),
        (dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0), extra_keys=[(3076, 9002)]), "ProjLinearUnitsGeoKey = 9002"),
        (dict(tiepoint=(0, 0, 0, 500.0, 1000.0, 0), nodata="none"), "GDAL_NODATA"),
    ],
)
def test_unsupported_geotiffs(tmp_path, kwargs, message):
    path = tmp_path / "bad.tif"
    write_raw_tiff(path, DATA, **kwargs)
    with pytest.raises(RasterFormatError, match=message) as info:
        read_dem(path)
    assert str(path) in str(info.value)


def test_not_a_tiff_and_multiband(tmp_path):
    (tmp_path / "text.tif").write_text("not a tiff")
    with pytest.raises(RasterFormatError, match="not a readable TIFF"):
        read_dem(tmp_path / "text.tif")
    tifffile.imwrite(tmp_path / "rgb.tif", np.zeros((3, 4, 3), np.uint8), photometric="rgb")
    with pytest.raises(RasterFormatError, match="one band"):
        read_dem(tmp_path / "rgb.tif")


# --------------------------------------------------------------------------- #
# The committed terrain model
# --------------------------------------------------------------------------- #


@pytest.fixture(scope="module")
def make_terrain():
    spec = importlib.util.spec_from_file_location("make_terrain", REPO / "scripts" / "make_terrain.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_terrain_files_are_up_to_date(make_terrain):
    assert make_terrain.check(REPO / "data") == []


def test_terrain_generation_is_byte_reproducible(make_terrain, tmp_path):
    dem = make_terrain.generate()
    first = make_terrain.write(dem, tmp_path / "a")
    second = make_terrain.write(make_terrain.generate(), tmp_path / "b")
    for p, q in zip(first, second):
        assert p.read_bytes() == q.read_bytes()
        assert p.stat().st_size < 2_000_000


def test_check_detects_a_stale_file(make_terrain, tmp_path):
    asc, tif = make_terrain.write(make_terrain.generate(), tmp_path)
    text = asc.read_text().splitlines()
    text[10] = text[10].replace(" ", " 1", 1)  # changes one height by >= 1 m
    asc.write_text("\n".join(text) + "\n")
    tif.unlink()
    problems = make_terrain.check(tmp_path)
    assert any("terrain_dem.asc: heights differ" in p for p in problems)
    assert any("terrain_dem.tif: missing" in p for p in problems)
    assert make_terrain.main(["--check", "--out", str(tmp_path)]) == 1


def test_terrain_covers_the_photos_and_holds_lecture_point_1():
    dem = read_dem(REPO / "data" / "terrain_dem.tif")
    xmin, ymin, xmax, ymax = dem.valid_bounds
    # Union of both photos' 23 cm frames on the ground at Z = 100 m (the lowest terrain).
    assert xmin <= -320 and xmax >= 3060 and ymin <= -350 and ymax >= 2260
    assert dem.cell_size == 10.0 and dem.nodata_count == 0
    assert dem.min_height == 100.0 and 245.0 < dem.max_height < 255.0
    assert float(dem.height(1260.0, 1410.0)) == 210.0
    X, Y = np.meshgrid(*dem.cell_centres())
    assert np.degrees(dem.slope(X, Y)).max() > 30.0  # real, partly steep terrain


def test_module_examples_run():
    result = doctest.testmod(dem_module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 10 and result.failed == 0


def test_grid_heights_equal_bilinear_lookup():
    dem = DEM.from_function(
        lambda X, Y: 150 + 30 * np.sin(X / 70.0) * np.cos(Y / 90.0),
        x_origin=0.0,
        y_origin=500.0,
        cell_size=10.0,
        shape=(51, 61),
    )
    X = np.linspace(3.0, 597.0, 37)
    Y = np.linspace(497.0, 4.0, 23)
    fast = dem.grid_heights(X)(Y)
    XX, YY = np.meshgrid(X, Y)
    assert fast.shape == (23, 37) and fast.dtype == np.float32
    assert np.allclose(fast, dem.height(XX, YY), atol=1e-3)
    outside = dem.grid_heights(np.array([-5.0, 10.0]))(np.array([600.0, 250.0]))
    assert np.isnan(outside[0]).all() and np.isnan(outside[:, 0]).all() and np.isfinite(outside[1, 1])
