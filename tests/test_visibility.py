"""Visibility: the angle-based polar test and the exact cell walk against the ray march, cell for cell."""

import numpy as np
import pytest

from photolib.dem import DEM
from photolib.grid import Georeference
from photolib.gridmap import DemHeights
from photolib.horizon import MARGIN, diamond, polar_horizon
from photolib.orientation import Camera, Photo
from photolib.ortho import orthophoto
from photolib.sensor import Sensor
from photolib.visibility import Occlusion, hidden_exact, hidden_from_camera
from photolib.workbook.scene import ridge_dem

CAMERA = Camera(0.008, -0.012, 152.14)
RIDGE = ridge_dem()  # crest X = 1000 m at 250 m, steep eastern flank (10 m), ground 100 m


def mountains(holes: bool = False) -> DEM:
    """Steep synthetic relief: slopes up to about 65 degrees, 10 m cells, optionally with no-data holes."""

    def z(X, Y):
        return (
            300.0
            + 120.0 * np.sin(X / 150.0) * np.cos(Y / 170.0)
            + 30.0 * np.sin((X + 2 * Y) / 70.0)
            + 10.0 * np.cos((3 * X - Y) / 40.0)
        )

    h = DEM.from_function(z, x_origin=0.0, y_origin=1500.0, cell_size=10.0, shape=(151, 161)).heights.copy()
    if holes:
        h[40:44, 50:57] = np.nan
        h[100, 20:90] = np.nan
    return DEM(h, x_origin=0.0, y_origin=1500.0, cell_size=10.0)


#: (photo, DEM, ground area): nadir inside the area, oblique with the nadir outside the DEM, rough terrain.
CASES = {
    "ridge, vertical": (Photo(CAMERA, 0, 0, 0, 700.0, 750.0, 1100.0), RIDGE, (600, 300, 1400, 1200)),
    "ridge, oblique, nadir outside the DEM": (
        Photo(CAMERA, 0, -40, 0, -400.0, 750.0, 900.0, unit="deg"),
        RIDGE,
        (300, 300, 1500, 1200),
    ),
    "mountains, oblique": (
        Photo(CAMERA, 4, -12, 30, 700.0, 700.0, 1300.0, unit="deg"),
        mountains(),
        (50, 50, 1550, 1450),
    ),
    "mountains with holes, vertical": (
        Photo(CAMERA, 0, 0, 0, 900.0, 600.0, 1200.0),
        mountains(True),
        (50, 50, 1550, 1450),
    ),
}


def _cells(georef, dem):
    """Every cell of ``georef`` with a DEM height: X, Y, Z (float32, as the orthophoto has them) and the grid."""
    X, Y = georef.cell_centres()
    Z = DemHeights(dem, georef)(X, Y, None, None)
    return X, Y, Z


def _truth(photo, dem, X, Y, Z, tolerance=1.0):
    """The ray march with a fine step, for every cell with a height (bool grid; False elsewhere)."""
    ok = np.isfinite(Z)
    jr, jc = np.nonzero(ok)
    ground = np.column_stack([X[jc], Y[jr], Z[ok].astype(float)])
    truth = np.zeros(Z.shape, dtype=bool)
    truth[ok], _ = hidden_from_camera(photo, dem, ground, tolerance=tolerance, step=dem.cell_size / 200)
    return truth, ok


@pytest.mark.parametrize("name", list(CASES))
def test_the_polar_test_and_the_exact_walk_agree_with_the_ray_march(name):
    photo, dem, area = CASES[name]
    grid = Georeference.from_bounds(*area, 4.0)
    X, Y, Z = _cells(grid, dem)
    truth, ok = _truth(photo, dem, X, Y, Z)
    assert 0 < truth.sum() < ok.sum()
    # the fast decisions are bounds: never wrong
    horizon = polar_horizon(photo, dem, grid.bounds)
    far_clear, near_clear, hidden = horizon.classify(X, Y, np.where(ok, Z, np.float32(0)))
    assert not (truth & far_clear & near_clear & ok).any()
    assert not (~truth & hidden & ok).any()
    assert ((far_clear & near_clear) | hidden)[ok].mean() > 0.7
    # the mask of the block engine's test (fast test + exact walk) is the ray march's, cell for cell
    occlusion = Occlusion(photo, dem, horizon, 1.0)
    mask = occlusion(X, Y, np.where(ok, Z, np.float32(0)), None, None, ok)
    assert np.array_equal(mask, truth)
    assert 0 < occlusion.exact < 0.2 * ok.sum()  # the mountains are steep: median slope 45 degrees


def test_hidden_exact_and_the_ray_march_on_random_points():
    rng = np.random.default_rng(7)
    for photo, dem, _ in CASES.values():
        x0, y0, x1, y1 = dem.valid_bounds
        X, Y = rng.uniform(x0, x1, 3000), rng.uniform(y0, y1, 3000)
        Z = np.ma.filled(dem.height(X, Y, outside="mask"), np.nan)
        ok = np.isfinite(Z)
        ground = np.column_stack([X, Y, Z])[ok]
        march, _ = hidden_from_camera(photo, dem, ground, step=dem.cell_size / 200)
        exact, _ = hidden_exact(photo, dem, ground)
        assert np.array_equal(exact, march) and 0 < exact.sum() < exact.size
        # reach: only the first 30 m behind each point (horizontally) counts
        near, _ = hidden_exact(photo, dem, ground, reach=30.0)
        assert not (near & ~exact).any() and near.sum() < exact.sum()


def test_tolerance_keeps_ground_hidden_by_less():
    photo, dem, area = CASES["ridge, vertical"]
    grid = Georeference.from_bounds(990, 700, 1070, 800, 1.0)
    X, Y, Z = _cells(grid, dem)
    masks = []
    for tol in (1.0, 40.0):
        truth, ok = _truth(photo, dem, X, Y, Z, tolerance=tol)
        occlusion = Occlusion(photo, dem, polar_horizon(photo, dem, grid.bounds, tolerance=tol), tol)
        masks.append(occlusion(X, Y, Z, None, None, ok))
        assert np.array_equal(masks[-1], truth)
    # 40 m along the ray: ground just behind the crest is hidden by less than that, and kept
    kept = masks[0] & ~masks[1]
    assert not (masks[1] & ~masks[0]).any() and kept.sum() > 100 and X[kept.any(axis=0)].max() < 1020


def test_orthophoto_masks_exactly_what_the_ray_march_hides():
    photo, dem, area = CASES["mountains, oblique"]
    sensor = Sensor(300, 300, 0.6)
    image = np.full(sensor.shape, 99, dtype=np.uint8)
    o = orthophoto(photo, sensor, image, dem, bounds=area, gsd=6.0, block_rows=29)
    X, Y, Z = _cells(o.georef, dem)
    truth, _ = _truth(photo, dem, X, Y, Z)
    seen = (o.codes == 0) | (o.codes == 2)
    assert (o.codes == 2).sum() > 1000
    assert np.array_equal(o.codes[seen] == 2, truth[seen])
    off = orthophoto(photo, sensor, image, dem, bounds=area, gsd=6.0, occlusion=False)
    assert np.array_equal(off.codes == 0, seen)  # masking changes only hidden cells, and all of them
    assert o.exact_tests < 0.1 * seen.sum() and o.horizon is o.depth


def test_diamond_angle_increases_with_the_polar_angle():
    rng = np.random.default_rng(3)
    u, v = rng.normal(size=(2, 5000))
    r, D = diamond(u, v)
    order = np.argsort(np.arctan2(v, u))
    assert np.all(np.diff(D[order]) >= 0) and np.allclose(r, np.abs(u) + np.abs(v))
    assert D.min() >= -2 and D.max() <= 2


def test_polar_tables_bracket_the_running_maximum():
    photo, dem, area = CASES["mountains, oblique"]
    hz = polar_horizon(photo, dem, area)
    assert np.all(hz.lower <= hz.upper) and np.all(np.diff(hz.upper, axis=0) >= 0)
    # along radial j the true running maximum of r / (Z0 - Z), sampled finely, lies between the bounds
    j = hz.upper.shape[1] // 3
    D = hz.d0 + j * hz.dd
    e = np.array([1 - abs(D), D if abs(D) <= 1 else np.sign(D) * 2 - D])
    u, v = {0: e, 1: [-e[1], e[0]], 2: -e, 3: [e[1], -e[0]]}[hz.quarter]
    r = np.arange(hz.r0, hz.r0 + (hz.upper.shape[0] - 1) * hz.dr, hz.dr / 20)
    X, Y = photo.X0 + r * u, photo.Y0 + r * v
    r = r[: np.argmin((area[0] < X) & (area[2] > X) & (area[1] < Y) & (area[3] > Y))]  # up to the area's edge
    assert r.size > 1000
    Z = np.ma.filled(dem.height(photo.X0 + r * u, photo.Y0 + r * v, outside="mask"), -np.inf)
    running = np.maximum.accumulate(r / (photo.Z0 - Z))
    k = np.minimum(((r - hz.r0) / hz.dr + 0.5).astype(int), hz.upper.shape[0] - 2)  # the ring of each point
    assert np.all(running <= hz.upper[k + 1, j] * (1 + MARGIN))
    at_rings = np.isclose((r - hz.r0) / hz.dr, np.round((r - hz.r0) / hz.dr))
    assert np.all(hz.lower[k[at_rings] + 1, j] <= running[at_rings] * (1 + MARGIN))
