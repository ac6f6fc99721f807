import numpy as np
import pytest
from scipy import ndimage

from photolib.collinearity import collinearity, inverse_collinearity
from photolib.dem import DEM
from photolib.errors import BehindCameraError, ImageSizeError, InputError, MemoryBudgetError
from photolib.grid import Georeference
from photolib.gridmap import collinearity_grid
from photolib.kernels import resample
from photolib.orientation import Camera, Photo
from photolib.rasterfile import read_geotiff
from photolib.rectify import (
    image_footprint,
    nominal_gsd,
    rectification_homography,
    rectify_image_space,
    rectify_object_space,
)
from photolib.sensor import Sensor
from photolib.workbook.scene import ground_texture, synthetic_photo

CAM = Camera(0.008, -0.012, 152.14, name="cam")
SENSOR = Sensor(400, 400, 0.5, name="cam")
Z_FLAT = 160.0
FLAT = DEM.from_function(
    lambda X, Y: 0 * X + Z_FLAT, x_origin=-1000.0, y_origin=3000.0, cell_size=20.0, shape=(201, 201)
)
TILTED = Photo(CAM, 3.0, -4.0, 25.0, 1000.0, 1000.0, 1600.0, name="tilted")


# --------------------------------------------------------------------------- formulas


def test_homography_is_the_vertical_photo():
    rng = np.random.default_rng(0)
    ground = np.column_stack([rng.uniform(300, 1700, 50), rng.uniform(300, 1700, 50), rng.uniform(0, 300, 50)])
    vertical = Photo(CAM, 0, 0, 0, TILTED.X0, TILTED.Y0, TILTED.Z0)
    x = collinearity(TILTED, ground)
    xv = np.column_stack([x, np.ones(50)]) @ rectification_homography(TILTED).T
    assert np.allclose(xv[:, :2] / xv[:, 2:], collinearity(vertical, ground), atol=1e-9)
    assert np.all(xv[:, 2] > 0)


def test_nominal_gsd_and_footprint():
    assert nominal_gsd(TILTED, SENSOR, 160.0) == pytest.approx(0.5 * 1440 / 152.14)
    corners = image_footprint(TILTED, SENSOR, 160.0)
    assert np.allclose(collinearity(TILTED, corners), SENSOR.corners, atol=1e-9)
    assert np.allclose(corners[:, 2], 160.0)
    with pytest.raises(BehindCameraError, match="not below the camera"):
        nominal_gsd(TILTED, SENSOR, 1600.0)
    with pytest.raises(BehindCameraError, match="horizon"):
        image_footprint(TILTED.replace(phi=70.0), SENSOR, 160.0)


def test_grid_collinearity_matches_collinearity():
    rng = np.random.default_rng(1)
    X, Y = np.linspace(200, 1800, 37), np.linspace(1900, 100, 23)
    Z = rng.uniform(100, 250, (23, 37))
    x, y = collinearity_grid(TILTED, X, Y, Z)
    assert x.dtype == np.float32
    ref = collinearity(TILTED, np.stack(np.broadcast_arrays(X[None, :], Y[:, None], Z), axis=-1))
    assert np.abs(x - ref[..., 0]).max() < 5e-5 and np.abs(y - ref[..., 1]).max() < 5e-5  # mm: 1e-4 px here


def test_resampling_kernels():
    rr, cc = np.meshgrid(np.arange(30.0), np.arange(40.0), indexing="ij")
    ramp = (3.0 * rr - 2.0 * cc + 100).astype(np.float32)
    rng = np.random.default_rng(2)
    r, c = rng.uniform(2, 27, 500), rng.uniform(2, 37, 500)
    for method in ("bilinear", "bicubic"):  # both reproduce a plane exactly
        v, ok = resample(ramp, r, c, method)
        assert ok.all() and np.allclose(v, 3 * r - 2 * c + 100, atol=1e-3)
    quad = (0.05 * (rr - 10) ** 2 + 0.02 * cc**2).astype(np.float32)
    v, _ = resample(quad, r, c, "bicubic")  # Keys (a = -1/2) is exact for quadratics, bilinear is not
    assert np.allclose(v, 0.05 * (r - 10) ** 2 + 0.02 * c**2, atol=1e-3)
    v, _ = resample(quad, r, c, "bilinear")
    assert np.abs(v - (0.05 * (r - 10) ** 2 + 0.02 * c**2)).max() > 0.005
    # the DEM's bicubic (the same Keys kernel, written independently in photolib.dem)
    noise = rng.normal(0, 10, (30, 40))
    dem = DEM(noise, x_origin=0.0, y_origin=29.0, cell_size=1.0)
    v, _ = resample(noise.astype(np.float32), r, c, "bicubic")
    assert np.allclose(v, dem.height(c, 29.0 - r, method="bicubic"), atol=1e-4)
    # nearest: the pixel that contains the point; outside the image area: not ok
    img = np.arange(12, dtype=np.uint8).reshape(3, 4)
    v, ok = resample(img, np.array([0.4, 1.6, -0.49, 2.6]), np.array([2.6, -0.4, 3.49, 0.0]), "nearest")
    assert v.tolist() == [3, 8, 3, 0] and ok.tolist() == [True, True, True, False]


def test_resampling_respects_invalid_source_pixels():
    img = np.full((10, 10), 100, dtype=np.uint8)
    invalid = np.zeros((10, 10), bool)
    invalid[5, 5] = True
    r = np.array([5.0, 4.5, 4.0, 5.0, 3.2])
    c = np.array([6.0, 4.5, 5.0, 7.5, 3.2])
    _, ok = resample(img, r, c, "bilinear", invalid=invalid)
    assert ok.tolist() == [True, False, True, True, True]  # only a non-zero weight on (5, 5) spoils a value
    _, ok = resample(img, r, c, "bicubic", invalid=invalid)
    # Keys weights vanish at whole-pixel offsets; at (3.2, 3.2) the 4 x 4 stencil reaches (5, 5)
    assert ok.tolist() == [True, False, True, True, False]
    _, ok = resample(img, np.array([4.6, 3.7]), np.array([4.6, 4.0]), "bicubic", invalid=invalid)
    assert ok.tolist() == [False, True]


# --------------------------------------------------------------------------- scenes on flat ground


def _grid_texture(georef):
    """White ground with dark lines every 100 m along X and Y (Gaussian profile, sigma 4 m)."""
    X, Y = georef.cell_centres()
    dx = np.abs(X - 100 * np.round(X / 100))[None, :]
    dy = np.abs(Y - 100 * np.round(Y / 100))[:, None]
    dark = np.maximum(np.exp(-0.5 * (dx / 4) ** 2), np.exp(-0.5 * (dy / 4) ** 2))
    return np.rint(220 - 190 * dark).astype(np.uint8)


@pytest.fixture(scope="module")
def tilted_grid_photo():
    tex_ref = Georeference.from_bounds(-500, -500, 2500, 2500, 1.5)
    tex = _grid_texture(tex_ref)
    return synthetic_photo(TILTED, SENSOR, FLAT, tex, tex_ref).image


def test_nadir_photo_over_flat_ground_maps_to_itself():
    cam = Camera(0.0, 0.0, 152.14)
    Z0 = Z_FLAT + 5.0 * 152.14 / 0.5  # GSD exactly 5 m
    nadir = Photo(cam, 0, 0, 0, 1000.0, 1000.0, Z0)
    tex_ref = Georeference.from_bounds(-50, -50, 2050, 2050, 5.0)
    tex = ground_texture(tex_ref, detail=10.0)
    img = synthetic_photo(nadir, SENSOR, FLAT, tex, tex_ref).image
    tex = tex[10:-10, 10:-10]  # the 2000 m x 2000 m under the photo
    assert np.abs(img.astype(int) - tex).max() <= 1  # the photo is the texture, pixel for pixel
    for method in ("nearest", "bilinear", "bicubic"):
        r = rectify_object_space(nadir, SENSOR, img, height=Z_FLAT, resampling=method)
        assert r.gsd == pytest.approx(5.0) and r.georef.bounds == pytest.approx((0, 0, 2000, 2000))
        assert r.counts["valid"] == 400 * 400
        assert np.abs(r.image.astype(int) - img).max() <= 1 and np.mean(r.image != img) < 0.001
        assert np.abs(r.image.astype(int) - tex).max() <= 1


def _centroids(image, centres, axis, half=4):
    """Darkness-weighted centroid of a line near each expected position along ``axis`` (1: columns)."""
    a = image if axis == 1 else image.T
    out = []
    for k in centres:
        lo = int(round(k)) - half
        win = a[:, lo : lo + 2 * half + 1].astype(float)
        w = np.clip(220.0 - win, 0, None)
        out.append((w * np.arange(lo, lo + 2 * half + 1)).sum(axis=1) / w.sum(axis=1))
    return np.array(out)


def test_image_space_rectification_makes_a_flat_grid_straight_and_square(tilted_grid_photo):
    v = rectify_image_space(TILTED, SENSOR, tilted_grid_photo)
    g = v.georeference_at(Z_FLAT)
    assert g.cell_size == pytest.approx(0.5 * (1600 - Z_FLAT) / 152.14)
    rows, cols = g.shape
    lines = np.arange(-1000, 3100, 100.0)
    _, col_of_x = g.rowcol_of(lines, 0.0)
    row_of_y, _ = g.rowcol_of(0.0, lines)
    col_of_x = col_of_x[(col_of_x > 40) & (col_of_x < cols - 40)]
    row_of_y = row_of_y[(row_of_y > 40) & (row_of_y < rows - 40)]
    # measure away from the crossing lines and from the frame's edge
    keep_r = np.all(np.abs(np.arange(rows)[:, None] - row_of_y[None, :]) > 6, axis=1)
    keep_c = np.all(np.abs(np.arange(cols)[:, None] - col_of_x[None, :]) > 6, axis=1)
    inside = ndimage.binary_erosion(v.valid, np.ones((3, 3), bool), iterations=12)
    dev = []
    for k, c in zip(col_of_x, _centroids(v.image, col_of_x, 1)):
        sel = keep_r & inside[:, int(round(k))]
        dev.append(c[sel] - k)  # an X = const line: one column, all the way down
    for k, r in zip(row_of_y, _centroids(v.image, row_of_y, 0)):
        sel = keep_c & inside[int(round(k)), :]
        dev.append(r[sel] - k)  # a Y = const line: one row
    dev = np.concatenate(dev)
    assert dev.size > 3000
    assert np.abs(dev).max() < 0.15 and np.abs(dev.mean()) < 0.02  # px: straight, parallel, equally spaced

    # without rectification, no similarity transformation puts the grid nodes where the tilted photo has them
    X, Y = np.meshgrid(np.arange(500.0, 1600, 100), np.arange(500.0, 1600, 100))
    nodes = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, Z_FLAT)])
    pix = np.column_stack(SENSOR.photo_to_pixel(*collinearity(TILTED, nodes).T))
    one, zero = np.ones(len(nodes)), np.zeros(len(nodes))
    design = np.vstack(
        [
            np.column_stack([nodes[:, 0], -nodes[:, 1], one, zero]),  # row = a X - b Y + t1
            np.column_stack([nodes[:, 1], nodes[:, 0], zero, one]),
        ]
    )  # col = b X + a Y + t2
    obs = np.concatenate([pix[:, 0], pix[:, 1]])
    sol, *_ = np.linalg.lstsq(design, obs, rcond=None)
    assert np.abs(design @ sol - obs).max() > 2.0  # tilt displacement, px


def test_image_space_and_object_space_agree_on_flat_ground(tilted_grid_photo):
    v = rectify_image_space(TILTED, SENSOR, tilted_grid_photo)
    r = rectify_object_space(TILTED, SENSOR, tilted_grid_photo, height=Z_FLAT, grid=v.georeference_at(Z_FLAT))
    both = v.valid & r.valid
    assert both.sum() > 0.97 * v.valid.sum() and abs(int(v.valid.sum()) - int(r.valid.sum())) < 0.005 * v.valid.size
    assert np.abs(v.image[both].astype(int) - r.image[both]).max() <= 1


def test_object_space_steps_for_the_notebook(tilted_grid_photo, tmp_path):
    r = rectify_object_space(TILTED, SENSOR, tilted_grid_photo, dem=FLAT)
    assert r.height == Z_FLAT and r.gsd == pytest.approx(nominal_gsd(TILTED, SENSOR, Z_FLAT))
    xmin, ymin, xmax, ymax = r.georef.bounds  # step 2: the extent covers the corners on the plane
    c = r.corners_ground
    assert xmin <= c[:, 0].min() < xmin + r.gsd and xmax - r.gsd < c[:, 0].max() <= xmax
    assert ymin <= c[:, 1].min() < ymin + r.gsd and ymax - r.gsd < c[:, 1].max() <= ymax
    assert sum(r.counts.values()) == r.georef.size and r.counts["valid"] == int(r.valid.sum())
    t = r.trace(150, 200)
    assert t.code == 0 and t.value == r.image[150, 200]
    assert np.allclose(t.ground, [*r.georef.xy_of(150, 200), Z_FLAT])
    assert np.allclose(inverse_collinearity(TILTED, t.image_xy, Z_FLAT), t.ground, atol=1e-6)
    assert np.allclose(SENSOR.pixel_to_photo(*t.pixel), t.image_xy)
    assert "photo x =" in str(t) and "valid" in r.summary()
    # streamed to a GeoTIFF block by block: the same cells
    f = rectify_object_space(
        TILTED,
        SENSOR,
        tilted_grid_photo,
        dem=FLAT,
        out=tmp_path / "r.tif",
        mask_out=tmp_path / "m.tif",
        block_rows=7,
        epsg=32639,
    )
    assert f.image is None and f.counts == r.counts
    back = read_geotiff(f.path)
    assert np.array_equal(back.data, r.image) and back.georef.bounds == pytest.approx(r.georef.bounds)
    assert back.georef.epsg == 32639 and back.nodata == 0
    assert np.array_equal(read_geotiff(tmp_path / "m.tif").data, r.codes)


def test_rgb_and_block_size(tilted_grid_photo):
    rgb = np.stack([tilted_grid_photo, 255 - tilted_grid_photo, tilted_grid_photo // 2], axis=-1)
    a = rectify_object_space(TILTED, SENSOR, rgb, height=Z_FLAT, resampling="bicubic")
    b = rectify_object_space(TILTED, SENSOR, rgb, height=Z_FLAT, resampling="bicubic", block_rows=3, threads=1)
    g = rectify_object_space(TILTED, SENSOR, tilted_grid_photo, height=Z_FLAT, resampling="bicubic")
    assert a.image.shape == g.image.shape + (3,)
    assert np.array_equal(a.image, b.image) and np.array_equal(a.codes, b.codes)
    assert np.array_equal(a.image[..., 0][g.valid], g.image[g.valid])
    v1 = rectify_image_space(TILTED, SENSOR, rgb, block_rows=5)
    v2 = rectify_image_space(TILTED, SENSOR, rgb)
    assert np.array_equal(v1.image, v2.image)


def test_bad_inputs(tilted_grid_photo):
    img = tilted_grid_photo
    with pytest.raises(ImageSizeError, match="is 399 x 400 px"):
        rectify_object_space(TILTED, SENSOR, img[:, :399], height=Z_FLAT)
    with pytest.raises(InputError, match="give the plane height"):
        rectify_object_space(TILTED, SENSOR, img)
    with pytest.raises(BehindCameraError, match="not below the camera"):
        rectify_object_space(TILTED, SENSOR, img, height=1700.0)
    with pytest.raises(BehindCameraError, match="horizon"):
        rectify_object_space(TILTED.replace(omega=80.0), SENSOR, img, height=Z_FLAT)
    with pytest.raises(BehindCameraError, match="sees the horizon"):
        rectify_image_space(TILTED.replace(omega=80.0), SENSOR, img)
    with pytest.raises(InputError, match="resampling must be one of"):
        rectify_object_space(TILTED, SENSOR, img, height=Z_FLAT, resampling="cubic")
    with pytest.raises(InputError, match="positive number of metres"):
        rectify_object_space(TILTED, SENSOR, img, height=Z_FLAT, gsd=0)
    with pytest.raises(InputError, match="nodata 300"):
        rectify_object_space(TILTED, SENSOR, img, height=Z_FLAT, nodata=300)
    with pytest.raises(MemoryBudgetError, match="write it to a GeoTIFF"):
        rectify_object_space(TILTED, SENSOR, img, height=Z_FLAT, gsd=0.01, max_bytes=10**8)
    # an explicit area works even when the photo sees the horizon
    oblique = TILTED.replace(omega=60.0)
    X, Y, _ = inverse_collinearity(oblique, [0.0, 0.0], Z_FLAT)  # where the optical axis meets the plane
    r = rectify_object_space(oblique, SENSOR, img, height=Z_FLAT, gsd=10.0, bounds=(X - 500, Y - 500, X + 500, Y + 500))
    assert r.counts["valid"] > 0 and np.isnan(r.corners_ground).all()
