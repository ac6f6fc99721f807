import importlib

import numpy as np
import pytest

from photolib.collinearity import collinearity, inverse_collinearity
from photolib.dem import DEM
from photolib.errors import BehindCameraError, ConvergenceError, InputError, OutsideDemError
from photolib.monoplot import lecture_convergence_factor, monoplot, monoplot_lecture, monoplot_robust
from photolib.orientation import Camera, Photo

CAM = Camera(0.0, 0.0, 150.0)
VERTICAL = Photo(CAM, 0.5, -0.3, 10, 500, 500, 1200, unit="deg", name="v")


def grid(func, x0=-500.0, y0=1500.0, cell=10.0, shape=(201, 201)):
    return DEM.from_function(func, x_origin=x0, y_origin=y0, cell_size=cell, shape=shape)


def ground_points(dem, n, rng, lo=200, hi=800):
    X, Y = rng.uniform(lo, hi, n), rng.uniform(lo, hi, n)
    return np.column_stack([X, Y, dem.height(X, Y)])


@pytest.mark.parametrize(
    "func",
    [
        lambda X, Y: 0 * X + 150.0,
        lambda X, Y: 100 + 0.1 * X - 0.05 * Y,
        lambda X, Y: 150 + 30 * np.sin(X / 150) * np.cos(Y / 200),
    ],
)
@pytest.mark.parametrize("method", ["lecture", "robust"])
def test_project_then_monoplot_back(func, method):
    dem = grid(func)
    truth = ground_points(dem, 500, np.random.default_rng(1))
    xy = collinearity(VERTICAL, truth)
    tol = 1e-4
    r = monoplot(VERTICAL, dem, xy, method=method, tol=tol)
    assert r.converged.all() and r.method == method
    assert np.abs(r.ground - truth).max() < 1e-3


def test_flat_ground_is_inverse_collinearity_and_the_history(capsys):
    dem = grid(lambda X, Y: 0 * X + 150.0)
    xy = np.array([[10.0, -20.0], [50.0, 60.0]])
    r = monoplot_lecture(VERTICAL, dem, xy)
    assert np.allclose(r.ground, inverse_collinearity(VERTICAL, xy, 150.0), atol=1e-9)
    assert r.iterations.tolist() == [2, 2]  # the plane height, then the confirmation pass
    first = r.history[0]
    assert np.allclose(first.on_ray[:, 2], dem.mean_height)
    assert np.allclose(first.on_dem[:, 2], 150.0) and np.isinf(first.change_xy).all()


def test_history_follows_the_lecture_steps():
    dem = grid(lambda X, Y: 150 + 30 * np.sin(X / 150) * np.cos(Y / 200))
    xy = collinearity(VERTICAL, ground_points(dem, 3, np.random.default_rng(2)))
    r = monoplot_lecture(VERTICAL, dem, xy)
    for k, step in enumerate(r.history):
        live = np.isfinite(step.on_ray[:, 0])  # points that had converged earlier are NaN
        assert live.any()
        # point 2k+1 lies on the ray at the previous DEM height; point 2k+2 is the DEM under it
        back = collinearity(VERTICAL, step.on_ray[live])
        assert np.allclose(back, xy[live], atol=1e-9)
        assert np.allclose(step.on_dem[live, 2], dem.height(step.on_dem[live, 0], step.on_dem[live, 1]))
        if k:
            assert np.allclose(step.on_ray[live, 2], r.history[k - 1].on_dem[live, 2])
    last = [np.flatnonzero(np.isfinite(s.change_z)) for s in r.history]
    for i in range(3):
        final = max(k for k, idx in enumerate(last) if i in idx)
        assert r.history[final].change_z[i] < 1e-3 and final + 1 == r.iterations[i]


def _oblique_case():
    """An oblique view of a plane rising away from the camera: k = tan(off-nadir) tan(slope) > 1."""
    dem = grid(lambda X, Y: 100 + 1.5 * np.clip(X - 300, 0, None), x0=-200, y0=1200, cell=5, shape=(281, 281))
    photo = Photo(CAM, 0, -55, 0, -300, 500, 900, unit="deg", name="oblique")
    truth = np.array([[420.0, 510.0, 0.0], [450.0, 480.0, 0.0], [380.0, 530.0, 0.0]])
    truth[:, 2] = dem.height(truth[:, 0], truth[:, 1])
    return dem, photo, truth


def test_steep_facing_slope_lecture_fails_robust_succeeds():
    dem, photo, truth = _oblique_case()
    assert np.all(lecture_convergence_factor(photo, dem, truth) > 1)
    xy = collinearity(photo, truth)
    r = monoplot_lecture(photo, dem, xy, errors="flag")
    assert not r.converged.any()
    assert set(r.status) <= {"oscillating", "no convergence"}
    assert np.isnan(r.ground).all()  # never a wrong point returned as converged
    with pytest.raises(ConvergenceError, match="robust"):
        monoplot_lecture(photo, dem, xy)
    q = monoplot_robust(photo, dem, xy, tol=1e-4)
    assert np.abs(q.ground - truth).max() < 1e-3


def test_gentle_terrain_has_small_convergence_factor():
    dem = grid(lambda X, Y: 100 + 0.1 * X - 0.05 * Y)
    truth = ground_points(dem, 100, np.random.default_rng(3))
    k = lecture_convergence_factor(VERTICAL, dem, truth)
    assert np.all(k < 0.2)


def _ridge_case():
    """A floor at 100 m and a 20 m wide wall 200 m high at X = 700..720 (camera at X = 500)."""

    def heights(X, Y):
        return np.where((X >= 700) & (X <= 720), 300.0, 100.0) + 0 * Y

    dem = grid(heights, cell=5, shape=(401, 401))
    photo = Photo(CAM, 0, 0, 0, 500, 500, 1000, unit="deg", name="v")
    floor_point = np.array([[770.0, 500.0, 100.0]])  # behind the wall, seen from the camera: hidden
    return dem, photo, floor_point


def test_ridge_hides_the_floor():
    dem, photo, floor_point = _ridge_case()
    xy = collinearity(photo, floor_point)
    r = monoplot_lecture(photo, dem, xy, errors="flag")
    assert r.status.tolist() == ["hidden surface"]
    naive = monoplot_lecture(photo, dem, xy, check_visibility=False)
    assert np.allclose(naive.ground, floor_point, atol=1e-3)  # what the plain loop would report
    q = monoplot_robust(photo, dem, xy, tol=1e-4)
    hit = q.ground[0]
    assert 700 <= hit[0] <= 720 and abs(hit[2] - 300) < 1e-3  # on top of the wall
    assert np.allclose(collinearity(photo, q.ground), xy, atol=1e-6)
    # no earlier crossing: every point of the ray between the camera and the hit is above ground
    t = np.linspace(0, 1, 20001)[:-1, None]
    ray = photo.centre + t * (hit - photo.centre)
    assert np.all(ray[:, 2] > dem.height(ray[:, 0], ray[:, 1], outside="mask").filled(-np.inf) - 1e-3)


def test_ray_above_horizon_and_outside():
    dem = grid(lambda X, Y: 0 * X + 150.0)
    tilted = Photo(CAM, 0, 100, 0, 500, 500, 1200, unit="deg", name="t")
    xy = np.array([[0.0, 0.0]])  # a 100 deg tilt: the optical axis points 10 deg above the horizon
    for method in ("lecture", "robust"):
        with pytest.raises(BehindCameraError, match="horizon"):
            monoplot(tilted, dem, xy, method=method)
        with pytest.raises(OutsideDemError, match="leaves the DEM"):
            monoplot(VERTICAL, dem, [[140.0, 140.0]], method=method)  # ground far off the DEM


def test_flag_mode_keeps_good_points():
    dem = grid(lambda X, Y: 0 * X + 150.0)
    r = monoplot_robust(VERTICAL, dem, [[10.0, 10.0], [140.0, 140.0]], errors="flag")
    assert r.status.tolist() == ["ok", "outside DEM"]
    assert np.isfinite(r.ground[0]).all() and np.isnan(r.ground[1]).all()
    assert "point index 1" in str(r.errors[1])


def test_blocks_equal_one_batch(monkeypatch):
    # photolib.monoplot is also the name of the function re-exported by photolib: take the module
    mp = importlib.import_module("photolib.monoplot")

    dem = grid(lambda X, Y: 150 + 30 * np.sin(X / 150) * np.cos(Y / 200))
    xy = collinearity(VERTICAL, ground_points(dem, 50, np.random.default_rng(4)))
    a = monoplot_robust(VERTICAL, dem, xy)
    b_lect = monoplot_lecture(VERTICAL, dem, xy, history=False)
    monkeypatch.setattr(mp, "BLOCK", 7)
    assert np.array_equal(monoplot_robust(VERTICAL, dem, xy).ground, a.ground)
    assert np.array_equal(monoplot_lecture(VERTICAL, dem, xy, history=False).ground, b_lect.ground)


def test_bad_inputs():
    dem = grid(lambda X, Y: 0 * X + 150.0)
    with pytest.raises(InputError, match="DEM"):
        monoplot_lecture(VERTICAL, np.zeros((3, 3)), [[0.0, 0.0]])
    with pytest.raises(InputError, match="shape"):
        monoplot_lecture(VERTICAL, dem, [[0.0, 0.0, 0.0]])
    with pytest.raises(InputError, match="method"):
        monoplot(VERTICAL, dem, [[0.0, 0.0]], method="magic")
    with pytest.raises(BehindCameraError, match="above the camera"):
        monoplot_robust(VERTICAL, grid(lambda X, Y: 0 * X + 2000.0), [[0.0, 0.0]])


def test_convergence_factor_masks_failed_points():
    dem = grid(lambda X, Y: 100 + 0.1 * X - 0.05 * Y)
    truth = ground_points(dem, 3, np.random.default_rng(5))
    truth[1] = np.nan
    k = lecture_convergence_factor(VERTICAL, dem, truth)
    assert k.mask.tolist() == [False, True, False] and np.all(k.compressed() < 0.2)


def test_a_ray_into_a_dem_hole_is_named_as_such():
    """A ray whose ground point lies in a no-data hole gets "DEM hole", not "outside DEM"."""
    flat = grid(lambda X, Y: 100.0 + 0 * X)
    truth = np.array([[500.0, 500.0, 100.0], [300.0, 700.0, 100.0]])
    xy = collinearity(VERTICAL, truth)
    heights = flat.heights.copy()
    r, c = flat.rowcol_of(500.0, 500.0)
    heights[int(r) - 5 : int(r) + 6, int(c) - 5 : int(c) + 6] = np.nan  # a 110 m hole under point 0
    holed = DEM(heights, flat.x_origin, flat.y_origin, flat.cell_size)
    res = monoplot_robust(VERTICAL, holed, xy, errors="flag")
    assert res.status.tolist() == ["DEM hole", "ok"]
    assert isinstance(res.errors[0], OutsideDemError) and "no-data hole" in str(res.errors[0])
    np.testing.assert_allclose(res.ground[1], truth[1], atol=1e-3)
