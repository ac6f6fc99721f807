import numpy as np
import pytest
from scipy import ndimage
from skimage.registration import phase_cross_correlation

from photolib.dem import DEM
from photolib.demfile import read_dem
from photolib.errors import BehindCameraError, ImageSizeError, MemoryBudgetError, OutsideDemError
from photolib.grid import Georeference
from photolib.gridmap import DemHeights as _DemHeights
from photolib.io import load_project
from photolib.orientation import Camera, Photo
from photolib.ortho import orthophoto
from photolib.rasterfile import read_geotiff
from photolib.rectify import rectify_object_space
from photolib.sensor import Sensor
from photolib.visibility import depth_map, first_surface_distance
from photolib.workbook.datasets import data_path
from photolib.workbook.scene import ground_texture, load_scene, ridge_dem, synthetic_photo

SENSOR = Sensor(400, 400, 0.5, name="small")


@pytest.fixture(scope="module")
def scene():
    """Photo 1 of data/scene.json (400 x 400 px) rendered over the course terrain (no cache)."""
    return load_scene("1", cache=False)


def _truth(scene, georef):
    X, Y = georef.cell_centres()
    r, c = scene.texture_georef.rowcol_of(X[None, :], Y[:, None])
    r, c = np.broadcast_arrays(r, c)
    return ndimage.map_coordinates(scene.texture.astype(np.float32), [r, c], order=1)


def _tile_shifts(a, b, valid, size=48, n=6):
    """Sub-pixel shifts (rows, cols) between a and b on the fully valid tiles of an n x n layout."""
    out = []
    H, W = a.shape
    for i in range(n):
        for j in range(n):
            r0, c0 = (H - size) * i // (n - 1), (W - size) * j // (n - 1)
            sl = (slice(r0, r0 + size), slice(c0, c0 + size))
            if valid[sl].all():
                shift, _, _ = phase_cross_correlation(a[sl].astype(float), b[sl].astype(float), upsample_factor=100)
                out.append(shift)
    return np.array(out)


def test_closed_loop_orthophoto_matches_the_texture(scene):
    o = orthophoto(scene.photo, scene.sensor, scene.image, scene.dem)
    assert o.counts["valid"] > 0.75 * o.georef.size and o.counts["occluded"] == 0
    truth = _truth(scene, o.georef)
    shifts = _tile_shifts(truth, o.image, o.valid)
    assert len(shifts) >= 12
    assert np.abs(shifts).max() < 0.1  # px
    # the negative control: the mean-height plane leaves relief displacement of several pixels
    plane = rectify_object_space(scene.photo, scene.sensor, scene.image, dem=scene.dem, grid=o.georef)
    assert np.abs(_tile_shifts(truth, plane.image, plane.valid & o.valid)).max() > 1.0
    # the grey values agree too (double resampling blurs a little)
    v = o.valid
    assert np.corrcoef(truth[v], o.image[v])[0, 1] > 0.93


def test_orthophoto_steps_and_files(scene, tmp_path):
    o = orthophoto(scene.photo, scene.sensor, scene.image, scene.dem)
    t = o.trace(200, 230)
    assert t.value == o.image[200, 230] and t.code == 0
    assert t.ground[2] == pytest.approx(float(scene.dem.height(t.ground[0], t.ground[1])))
    assert o.gsd == pytest.approx(0.5 * (1600 - o.dem.height(*o.footprint[:, :2].T).mean()) / 152.14, rel=0.02)
    assert np.isfinite(o.corners_ground).all() and o.depth is not None
    f = orthophoto(
        scene.photo,
        scene.sensor,
        scene.image,
        scene.dem,
        out=tmp_path / "o.tif",
        mask_out=tmp_path / "m.tif",
        epsg=32639,
    )
    back = read_geotiff(f.path)
    assert np.array_equal(back.data, o.image) and back.georef.bounds == pytest.approx(o.georef.bounds)
    assert np.array_equal(read_geotiff(tmp_path / "m.tif").data, o.codes)
    assert f.counts == o.counts and (tmp_path / "o.tfw").is_file()


def test_dem_heights_on_the_grid_are_the_dem_bilinear_surface():
    rng = np.random.default_rng(4)
    h = rng.uniform(100, 200, (40, 50))
    h[20, 30] = np.nan
    dem = DEM(h, x_origin=1000.0, y_origin=5000.0, cell_size=10.0)
    grid = Georeference(1003.3, 4998.1, 0.7, (300, 560))  # reaches beyond the last cell centre
    Z = _DemHeights(dem, grid)(*grid.cell_centres(), 0, 300)
    X, Y = grid.cell_centres()
    ref = dem.height(X[None, :], Y[:, None], outside="mask")
    assert np.array_equal(np.isnan(Z), np.ma.getmaskarray(ref))
    ok = ~np.isnan(Z)
    assert np.abs(Z[ok] - ref.data[ok]).max() < 1e-4


# --------------------------------------------------------------------------- occlusion on a ridge

RIDGE = ridge_dem()  # crest X = 1000 m at 250 m, steep eastern flank (10 m), ground 100 m
RIDGE_PHOTO = Photo(Camera(0.008, -0.012, 152.14), 0.0, 0.0, 0.0, 700.0, 750.0, 1100.0, name="ridge")


@pytest.fixture(scope="module")
def ridge_shot():
    tex_ref = Georeference.from_bounds(0, 0, 2000, 1500, 2.0)
    tex = ground_texture(tex_ref, detail=4.0)
    return synthetic_photo(RIDGE_PHOTO, SENSOR, RIDGE, tex, tex_ref), tex, tex_ref


def _hidden_by_hand(georef):
    """Ground east of the crest whose ray to the camera passes below the crest (plane geometry)."""
    X, Y = georef.cell_centres()
    X = np.broadcast_to(X[None, :], georef.shape)
    Z = RIDGE.height(X, np.broadcast_to(Y[:, None], georef.shape))
    C = RIDGE_PHOTO.centre
    z_at_crest = Z + (C[2] - Z) * (1000.0 - X) / (C[0] - X)
    return (X > 1000.0) & (z_at_crest < 250.0), X


def test_hidden_ground_behind_a_ridge_is_masked(ridge_shot):
    shot, tex, tex_ref = ridge_shot
    o = orthophoto(RIDGE_PHOTO, SENSOR, shot.image, RIDGE, gsd=2.0)
    truth, X = _hidden_by_hand(o.georef)
    seen = o.codes != 1
    occluded = o.codes == 2
    assert truth[seen].sum() > 15000  # a 53 m wide strip behind the crest
    # exact, except within the tolerance right behind the crest (hidden by less than 1 m)
    near_crest = (X > 1000) & (1000 + 2 * o.gsd > X)
    assert np.array_equal(occluded[seen & ~near_crest], truth[seen & ~near_crest])
    # without the test, the hidden strip shows a ghost copy of the ridge's face instead of the ground
    ghost = orthophoto(RIDGE_PHOTO, SENSOR, shot.image, RIDGE, gsd=2.0, occlusion=False)
    assert ghost.counts["occluded"] == 0 and ghost.valid[truth & seen].all()
    X1, Y1 = o.georef.cell_centres()
    r, c = np.broadcast_arrays(*tex_ref.rowcol_of(X1[None, :], Y1[:, None]))
    ground = ndimage.map_coordinates(tex.astype(np.float32), [r, c], order=1)
    vis = o.valid
    hid = truth & seen
    assert np.corrcoef(ground[vis], o.image[vis])[0, 1] > 0.9
    assert abs(np.corrcoef(ground[hid], ghost.image[hid])[0, 1]) < 0.2


def test_block_size_threads_and_prepass_do_not_change_the_result(ridge_shot):
    shot, _, _ = ridge_shot
    area = dict(gsd=1.0, bounds=(900, 300, 1150, 1200))  # around the crest
    a = orthophoto(RIDGE_PHOTO, SENSOR, shot.image, RIDGE, **area)  # pre-pass every 2nd cell
    b = orthophoto(RIDGE_PHOTO, SENSOR, shot.image, RIDGE, prepass=1, block_rows=37, threads=1, **area)
    assert a.counts["occluded"] > 40000
    assert np.array_equal(a.codes, b.codes) and np.array_equal(a.image, b.image)


def test_depth_map(ridge_shot):
    d = depth_map(RIDGE_PHOTO, SENSOR, RIDGE, spacing=4)
    assert d.distance.shape == (101, 101) and d.ambiguous.shape == (100, 100)
    g = d.ground.reshape(-1, 3)
    assert np.allclose(np.linalg.norm(g - RIDGE_PHOTO.centre, axis=1), d.distance.ravel(), rtol=1e-6)
    # the depth jumps at the crest's silhouette: those cells are ambiguous, the smooth flanks are not
    assert 0 < d.ambiguous.mean() < 0.2
    x, y = SENSOR.pixel_to_photo(np.full(2, d.rows[50]), d.cols[[12, 75]])
    dist, _ = first_surface_distance(RIDGE_PHOTO, RIDGE, np.column_stack([x, y]))
    assert np.allclose(dist, d.distance[50, [12, 75]], rtol=1e-6)


# --------------------------------------------------------------------------- bad input


def test_bad_inputs(scene):
    ph, img, dem = scene.photo, scene.image, scene.dem
    with pytest.raises(ImageSizeError):
        orthophoto(ph, Sensor(401, 400, 0.5, name="small"), img, dem)
    small = DEM(
        dem.heights[100:200, 100:200],
        x_origin=dem.x_origin + 1000,
        y_origin=dem.y_origin - 1000,
        cell_size=dem.cell_size,
    )
    with pytest.raises(OutsideDemError, match="does not cover the photo's footprint: .* rays along the image edge"):
        orthophoto(ph, scene.sensor, img, small)
    with pytest.raises(BehindCameraError, match="whole DEM .* at or above the camera"):
        orthophoto(ph.replace(Z0=90.0), scene.sensor, img, dem)
    with pytest.raises(BehindCameraError, match="the DEM reaches above the camera"):
        orthophoto(ph.replace(Z0=140.0), scene.sensor, img, dem)
    with pytest.raises(BehindCameraError, match="reaches .* at or above the camera"):
        orthophoto(ph.replace(Z0=200.0), scene.sensor, img, dem, bounds=(1000, 800, 1400, 1200), gsd=5.0)
    with pytest.raises(BehindCameraError, match="sees the horizon"):
        orthophoto(ph.replace(phi=75.0), scene.sensor, img, dem)
    with pytest.raises(MemoryBudgetError, match="the orthophoto .* needs about"):
        orthophoto(ph, scene.sensor, img, dem, gsd=0.05, max_bytes=10**8)
    # bounds beyond the DEM: those cells have no height, and say so
    o = orthophoto(ph, scene.sensor, img, dem, bounds=(-900, 0, 500, 1000), gsd=10.0)
    assert o.counts["no DEM height"] > 0 and (o.image[o.codes == 3] == 0).all()


def test_the_scene_project_and_cache(tmp_path, monkeypatch, scene):
    monkeypatch.setenv("PHOTOLIB_CACHE", str(tmp_path))
    project = load_project(data_path("scene.json"))
    assert project.sensor("1") == SENSOR
    s1 = load_scene("1", project=project)
    assert s1.paths["image"].is_file() and np.array_equal(s1.image, scene.image)
    s2 = load_scene("1", project=project)  # from the cache
    assert np.array_equal(s2.image, s1.image) and np.array_equal(s2.texture, s1.texture)
    assert s2.texture_georef == s1.texture_georef
    assert read_dem(data_path("terrain_dem.asc")).shape == scene.dem.shape
