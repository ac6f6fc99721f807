"""Lens-distortion models: forward models against the OpenCV documentation's formulas written here in NumPy,
the Newton inverse over whole frames, the generated Jacobians against finite differences, the OpenSfM
conversion on the ODM drone camera, the fold, and bad input."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from photolib.brown import BrownConrady, Perspective, from_opensfm, to_opensfm
from photolib.camera_matrix import camera_from_matrix
from photolib.distortion import STATUS, LensKind, PixelGeometry, fold_radius
from photolib.errors import ConvergenceError, DistortionFoldError, InputError, ProjectFileError
from photolib.fisheye import FisheyeModel
from photolib.lenses import LENS_MODELS, lens_model, lens_model_from_dict
from photolib.orientation import Camera
from photolib.radial_table import RadialTable
from photolib.rational import RationalModel
from photolib.sensor import Sensor, fiducial_transformation

ROOT = Path(__file__).resolve().parents[1]
RECONSTRUCTION = ROOT / "data" / "odm" / "opensfm" / "reconstruction.json"
W, H = 1368, 912
#: A 100 x 100 px camera of focal length 1000 px (5 mm at the nominal pixel size), for the refusals.
K100 = [[1000.0, 0.0, 49.5], [0.0, 1000.0, 49.5], [0.0, 0.0, 1.0]]


# --------------------------------------------------------------------------- independent reference (OpenCV docs)


def opencv_pinhole(x, y, K, dist):
    """cv::projectPoints' distortion for points (x, y, 1): calib3d docs, (k1, k2, p1, p2[, k3[, k4, k5, k6]])."""
    d = np.zeros(8)
    d[: len(dist)] = dist
    k1, k2, p1, p2, k3, k4, k5, k6 = d
    r2 = x**2 + y**2
    radial = (1 + k1 * r2 + k2 * r2**2 + k3 * r2**3) / (1 + k4 * r2 + k5 * r2**2 + k6 * r2**3)
    xpp = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x**2)
    ypp = y * radial + p1 * (r2 + 2 * y**2) + 2 * p2 * x * y
    return K[0, 0] * xpp + K[0, 1] * ypp + K[0, 2], K[1, 1] * ypp + K[1, 2]  # u (col), v (row)


def opencv_fisheye(x, y, K, dist):
    """cv::fisheye::projectPoints for points (x, y, 1): theta = atan(r), theta_d = theta (1 + k1 theta^2 + ...)."""
    k1, k2, k3, k4 = dist
    r = np.sqrt(x**2 + y**2)
    theta = np.arctan(r)
    theta_d = theta * (1 + k1 * theta**2 + k2 * theta**4 + k3 * theta**6 + k4 * theta**8)
    scale = np.where(r > 1e-8, theta_d / np.where(r > 1e-8, r, 1.0), 1.0)
    return K[0, 0] * x * scale + K[0, 2], K[1, 1] * y * scale + K[1, 2]


def odm_camera_dict():
    return next(iter(json.loads(RECONSTRUCTION.read_text())[0]["cameras"].values()))


def odm_matrix(cam):
    """OpenSfM's geometry documentation: pixel = max(W, H) * normalised + (size - 1) / 2."""
    s = max(W, H)
    return np.array(
        [
            [cam["focal_x"] * s, 0, (W - 1) / 2 + cam["c_x"] * s],
            [0, cam["focal_y"] * s, (H - 1) / 2 + cam["c_y"] * s],
            [0, 0, 1],
        ]
    )


@pytest.fixture(scope="module")
def odm():
    return from_opensfm(odm_camera_dict(), W, H, name="fc6310r")


def frame_grid(lens, n_rows=181, n_cols=271):
    """A dense grid over the whole frame, outer edges and corners included."""
    r, c = np.meshgrid(
        np.linspace(-0.5, lens.height_px - 0.5, n_rows), np.linspace(-0.5, lens.width_px - 0.5, n_cols), indexing="ij"
    )
    return r, c


def random_models(seed=0):
    """Cameras of each kind with random, realistic coefficients: {kind: (model, K, distortion vector)}."""
    rng = np.random.default_rng(seed)

    def matrix(f):
        c = [959.5 + rng.uniform(-20, 20), 539.5 + rng.uniform(-20, 20)]
        return np.array([[f, 0, c[0]], [0, f, c[1]], [0, 0, 1]])

    brown = [rng.uniform(-0.3, 0.1), rng.uniform(-0.05, 0.1), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)]
    brown.append(rng.uniform(-0.03, 0.03))
    rational = [rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)]
    rational += [rng.uniform(-0.02, 0.02), rng.uniform(-0.2, 0.2), rng.uniform(-0.05, 0.05), rng.uniform(-0.01, 0.01)]
    fish = [rng.uniform(-0.05, 0.05), rng.uniform(-0.01, 0.01), rng.uniform(-0.005, 0.005), rng.uniform(-1e-3, 1e-3)]
    out = {}
    for kind, cls, dist, f in (
        ("brown", BrownConrady, brown, 1200.0),
        ("rational", RationalModel, rational, 1200.0),
        ("fisheye", FisheyeModel, fish, 800.0),
    ):
        K = matrix(f + rng.uniform(-50, 50))
        out[kind] = (cls.from_opencv(K, dist, 1920, 1080, pixel_size=0.0024), K, dist)
    return out


# --------------------------------------------------------------------------- forward models


def test_odm_forward_matches_opencv_formulas(odm):
    cam = odm_camera_dict()
    K = odm_matrix(cam)
    dist = [cam["k1"], cam["k2"], cam["p1"], cam["p2"], cam["k3"]]
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-1.0, 1.0, 20000), rng.uniform(-0.7, 0.7, 20000)  # ideal rays over the whole frame
    u, v = opencv_pinhole(x, y, K, dist)
    row, col = odm.photo_to_pixel(*odm.normalised_to_photo(x, y))
    assert np.abs(col - u).max() < 1e-9 and np.abs(row - v).max() < 1e-9
    row2, col2 = odm.normalised_to_pixel(*odm.distort(x, y))
    assert np.abs(col2 - u).max() < 1e-9 and np.abs(row2 - v).max() < 1e-9
    assert np.allclose(odm.camera_matrix, K, rtol=1e-15, atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("kind", ["brown", "rational", "fisheye"])
def test_forward_matches_opencv_formulas(kind, seed):
    lens, K, dist = random_models(seed)[kind]
    rng = np.random.default_rng(10 + seed)
    x, y = rng.uniform(-0.9, 0.9, 5000), rng.uniform(-0.5, 0.5, 5000)
    if kind == "fisheye":
        x, y = x * 2, y * 2  # up to about 65 degrees off the axis
        x[0] = y[0] = 0.0  # the axis itself (r = 0)
    u, v = (opencv_fisheye if kind == "fisheye" else opencv_pinhole)(x, y, K, dist)
    row, col = lens.photo_to_pixel(*lens.normalised_to_photo(x, y))
    assert np.abs(col - u).max() < 1e-9 and np.abs(row - v).max() < 1e-9
    K2, d2 = lens.to_opencv()
    assert np.allclose(K2, K, rtol=1e-14) and np.allclose(d2[: len(dist)], dist, rtol=0, atol=0)


def test_zero_coefficients_are_the_sensor(odm):
    plain = BrownConrady(odm.camera, odm.sensor)
    r, c = frame_grid(plain, 31, 41)
    x, y = plain.pixel_to_photo(r, c)
    xs, ys = odm.sensor.pixel_to_photo(r, c)
    tol = 4 * np.finfo(float).eps * odm.sensor.pixel_size * max(odm.sensor.shape)  # rounding of mm coordinates
    assert np.abs(x - xs).max() < tol and np.abs(y - ys).max() < tol
    assert plain.undistort_points(*plain.pixel_to_normalised(r, c)).max_iterations == 0


def test_radial_table_is_a_natural_spline_continued_linearly():
    radius = np.array([20, 40, 60, 80, 100, 120, 140, 160.0])
    dr = np.array([1.0, 2.4, 3.1, 2.2, 0.3, -1.9, -3.8, -3.5])
    cam = Camera(0.002, -0.004, 153.124)
    lens = RadialTable(cam, Sensor(11500, 11500, 0.02), radius_mm=tuple(radius), distortion_um=tuple(dr))
    ref = CubicSpline(np.r_[0.0, radius], np.r_[0.0, dr], bc_type="natural")
    r = np.linspace(0, 160, 3201)
    assert np.abs(lens.distortion_at(r) - ref(r)).max() < 1e-12
    assert np.allclose(lens.distortion_at(radius), dr, atol=1e-12, rtol=0)
    beyond = np.array([170.0, 200.0])
    assert np.allclose(lens.distortion_at(beyond), ref(160) + ref(160, 1) * (beyond - 160), atol=1e-12, rtol=0)
    # forward: r_d = r + dr(r), along the ray, in photo mm
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-110, 110, 2000) + cam.x0, rng.uniform(-110, 110, 2000) + cam.y0
    rho = np.hypot(x - cam.x0, y - cam.y0)
    scale = 1 + ref(rho) / 1000 / rho
    row, col = lens.photo_to_pixel(x, y)
    xs, ys = lens.sensor.pixel_to_photo(row, col)
    assert np.abs((xs - cam.x0) - (x - cam.x0) * scale).max() / 0.02 < 1e-9
    assert np.abs((ys - cam.y0) - (y - cam.y0) * scale).max() / 0.02 < 1e-9


# --------------------------------------------------------------------------- the Newton inverse


def test_odm_round_trip_over_the_whole_frame(odm):
    r, c = frame_grid(odm)
    res = odm.undistort_points(*odm.pixel_to_normalised(r, c))
    assert res.converged.all() and res.residual_px.max() <= 1e-9
    assert res.max_iterations <= 8
    row, col = odm.photo_to_pixel(*odm.normalised_to_photo(res.x, res.y))
    assert np.abs(row - r).max() < 1e-6 and np.abs(col - c).max() < 1e-6
    # the corners move by about 24 % of their (ideal) radius: strong distortion
    xs, ys = odm.pixel_to_normalised(-0.5, -0.5)
    xi, yi = odm.undistort(xs, ys)
    assert 0.2 < 1 - np.hypot(xs, ys) / np.hypot(xi, yi) < 0.3


@pytest.mark.parametrize("kind", ["brown", "rational", "fisheye", "table"])
def test_round_trip_over_the_whole_frame(kind):
    if kind == "table":
        fid = fiducial_transformation(
            [[10, 20], [10, 11470], [11480, 11475], [11485, 15]], [[-113, 113], [113, 113], [113, -113], [-113, -113]]
        )
        sensor = Sensor(11500, 11500, 0.02, fiducials=fid)  # a scan: pixels -> mm by the fiducial marks
        lens = RadialTable(
            Camera(0.01, -0.02, 153.1), sensor, radius_mm=(40, 80, 120, 160), distortion_um=(3, -2, 4, 6)
        )
    else:
        lens = random_models(4)[kind][0]
    r, c = frame_grid(lens)
    x, y = lens.pixel_to_photo(r, c)
    row, col = lens.photo_to_pixel(x, y)
    assert np.abs(row - r).max() < 1e-6 and np.abs(col - c).max() < 1e-6


def test_blocks_and_threads_give_the_direct_result(odm):
    rng = np.random.default_rng(5)
    r, c = rng.uniform(-0.5, H - 0.5, 100_003), rng.uniform(-0.5, W - 0.5, 100_003)  # several blocks
    xd, yd = odm.pixel_to_normalised(r, c)
    x, y = odm.undistort(xd, yd)
    assert x.shape == r.shape
    i = np.array([0, 16383, 16384, 50000, 100_002])
    x1, y1 = odm.undistort(xd[i], yd[i])
    assert np.array_equal(x1, x[i]) and np.array_equal(y1, y[i])
    xd2, yd2, J = odm.jacobian(x[:700].reshape(7, 100), y[:700].reshape(7, 100))
    assert J.shape == (7, 100, 2, 2) and xd2.shape == (7, 100)


def test_not_converged_is_a_convergence_error(odm):
    xd, yd = odm.pixel_to_normalised(np.array([0.0, 456.0]), np.array([0.0, 684.0]))
    with pytest.raises(ConvergenceError, match="did not converge for 1 point"):
        odm.undistort(xd, yd, max_iter=2)
    res = odm.undistort_points(xd, yd, max_iter=2, errors="flag")
    assert [STATUS[s] for s in res.status] == ["not converged", "converged"]
    assert np.isnan(res.x[0]) and np.isfinite(res.x[1])


# --------------------------------------------------------------------------- the fold


def test_fold_of_a_single_k1_is_where_theory_puts_it():
    k1 = -0.3
    lens = BrownConrady(Camera(0, 0, 5.0), Sensor(1000, 1000, 0.005), k1=k1)
    r_fold = 1 / np.sqrt(-3 * k1)  # d/dr r (1 + k1 r^2) = 1 + 3 k1 r^2 = 0
    assert abs(lens.fold_radius - r_fold) < 1e-12
    assert abs(lens.max_distorted_radius - 2 / 3 * r_fold) < 1e-12
    inside = np.array([0.5, 0.99 * 2 / 3 * r_fold])
    x, _ = lens.undistort(inside, np.zeros(2))
    assert np.all(x < r_fold) and np.allclose(lens.distort(x, np.zeros(2))[0], inside, atol=1e-13, rtol=0)
    with pytest.raises(DistortionFoldError, match="beyond the largest distorted radius"):
        lens.undistort(np.array([0.5, 0.71]), np.zeros(2))
    res = lens.undistort_points(np.array([0.5, 0.71]), np.zeros(2), errors="flag")
    assert [STATUS[s] for s in res.status] == ["converged", "beyond the fold"] and np.isnan(res.x[1])
    # forward: an ideal point beyond the fold has no image (the polynomial would fold it back into the frame)
    row, col = lens.photo_to_pixel(np.array([1.0, 5.0 * 1.2 * r_fold]), np.zeros(2))
    assert np.isfinite(col[0]) and np.isnan(col[1]) and np.isnan(row[1])


def test_odm_fold_lies_outside_the_frame(odm):
    fpx = odm.focal_px
    assert 1.40 < odm.fold_radius < 1.43  # ideal radius, normalised: 1292 px
    assert 860 < odm.max_distorted_radius * fpx < 875  # px from the principal point
    corners = odm.pixel_to_normalised(
        np.array([-0.5, -0.5, H - 0.5, H - 0.5]), np.array([-0.5, W - 0.5, W - 0.5, -0.5])
    )
    assert np.hypot(*corners).max() * fpx < odm.max_distorted_radius * fpx - 30  # 822 px: inside, 45 px to spare
    with pytest.raises(DistortionFoldError, match="fc6310r"):
        odm.pixel_to_photo(-100.0, -100.0)  # outside the frame, beyond the fold
    x, y = odm.pixel_to_photo(np.array([-100.0, 0.0]), np.array([-100.0, 0.0]), errors="flag")
    assert np.isnan(x[0]) and np.isfinite(x[1])


def test_fisheye_beyond_ninety_degrees():
    lens = FisheyeModel(Camera(0, 0, 1.8), Sensor(1280, 960, 0.003), k1=-0.02, k2=0.003)
    assert np.isinf(lens.fold_radius)
    with pytest.raises(DistortionFoldError, match="89.99 degree"):
        lens.undistort(1.6, 0.0)
    x, _ = lens.undistort(1.5, 0.0)  # theta_d = 1.5 rad: theta = 88.66 degrees
    assert abs(np.degrees(np.arctan(x)) - 88.665) < 1e-3 and abs(lens.distort(x, 0.0)[0] - 1.5) < 1e-14


def test_fold_radius_finds_poles_and_dips():
    r_fold, _ = fold_radius(lambda r: (r / (1 - r**2), (1 + r**2) / (1 - r**2) ** 2))  # a pole at r = 1
    assert abs(r_fold - 1) < 1e-9
    lens = RationalModel(Camera(0, 0, 4.0), Sensor(1920, 1080, 0.003), k4=-0.5)  # 1 - 0.5 r^2 = 0 at sqrt(2)
    assert lens.fold_radius <= np.sqrt(2) + 1e-9


# --------------------------------------------------------------------------- the generated Jacobian


@pytest.mark.parametrize("kind", ["odm", "brown", "rational", "fisheye", "table"])
def test_jacobian_matches_finite_differences(kind, odm):
    if kind == "odm":
        lens = odm
    elif kind == "table":
        lens = RadialTable(
            Camera(0, 0, 153.0), Sensor(11500, 11500, 0.02), radius_mm=(40, 80, 120), distortion_um=(3, -2, 4)
        )
    else:
        lens = random_models(7)[kind][0]
    rng = np.random.default_rng(11)
    x, y = rng.uniform(-1.2, 1.2, 3000), rng.uniform(-0.8, 0.8, 3000)
    x[:3], y[:3] = [0.0, 1e-9, 0.0], [0.0, 0.0, -1e-7]  # the axis and next to it
    _, _, J = lens.jacobian(x, y)
    h = 1e-6
    for j, (dx, dy) in enumerate(((h, 0.0), (0.0, h))):
        fp, fm = lens.distort(x + dx, y + dy), lens.distort(x - dx, y - dy)
        for i in range(2):
            fd = (fp[i] - fm[i]) / (2 * h)
            assert np.abs(J[:, i, j] - fd).max() < 1e-8, (kind, i, j)


# --------------------------------------------------------------------------- OpenSfM


def test_opensfm_conversion_of_the_odm_camera(odm):
    cam = odm_camera_dict()
    assert odm.focal_px == pytest.approx(cam["focal_x"] * max(W, H), rel=1e-15)  # 911.72 px
    K = odm.camera_matrix
    assert K[0, 2] == pytest.approx((W - 1) / 2 + cam["c_x"] * W, abs=1e-12)
    assert K[1, 2] == pytest.approx((H - 1) / 2 + cam["c_y"] * W, abs=1e-12)
    back = to_opensfm(odm)
    for key, value in cam.items():
        if isinstance(value, float):
            assert back[key] == pytest.approx(value, rel=1e-15, abs=1e-18), key
        else:
            assert back[key] == value, key
    # with the real pixel size (13.2 mm / 1368: the 4 x downsampled FC6310R) the same rays in mm
    real = from_opensfm(cam, W, H, pixel_size=13.2 / 1368)
    assert real.camera.f == pytest.approx(cam["focal_x"] * 13.2, rel=1e-15) and real.focal_px == pytest.approx(
        odm.focal_px, rel=1e-14
    )
    assert from_opensfm(to_opensfm(real), W, H, pixel_size=13.2 / 1368) == real  # exactly, both ways, here
    assert to_opensfm(odm) == cam


def test_opensfm_perspective_round_trip():
    doc = {"projection_type": "perspective", "width": 4000, "height": 3000, "focal": 0.85, "k1": -0.05, "k2": 0.01}
    lens = from_opensfm(doc, 4000, 3000)
    assert isinstance(lens, Perspective) and lens.kind == LensKind.PERSPECTIVE
    assert to_opensfm(lens) == pytest.approx(doc)
    assert from_opensfm(doc, 2000, 1500).focal_px == pytest.approx(0.85 * 2000)  # same aspect, half the size


@pytest.mark.parametrize(
    "change, message",
    [
        ({"projection_type": "spherical"}, "projection_type must be one of"),
        ({"k1": None}, r"\.k1: expected a number"),
        ({"k1": float("nan")}, r"\.k1: expected a finite number"),
        ({"focal_y": 0.7}, "focal_x = .* and focal_y = 0.7 differ"),
        ({"width": 1000}, "another aspect"),
    ],
)
def test_opensfm_bad_entries(change, message):
    cam = {**odm_camera_dict(), **change}
    with pytest.raises(InputError, match=message):
        from_opensfm(cam, W, H)


def test_opensfm_missing_key():
    cam = odm_camera_dict()
    del cam["p2"]
    with pytest.raises(InputError, match="missing key.*p2"):
        from_opensfm(cam, W, H)


# --------------------------------------------------------------------------- bad parameters, the registry


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda c, s: BrownConrady(c, s, k1=float("nan")), "k1 must be a finite number"),
        (lambda c, s: RationalModel(c, s, k6="x"), "k6 must be a finite number"),
        (lambda c, s: Perspective(c, s, k3=0.1), "perspective form has k1 and k2 only"),
        (lambda c, s: BrownConrady.from_opencv(K100, [0.1, 0, 0], 100, 100), "must have 4 or 5 values, got 3"),
        (lambda c, s: RationalModel.from_opencv(K100, [0.1] * 5, 100, 100), "must have 8 values, got 5"),
        (lambda c, s: FisheyeModel.from_opencv(K100, [0.1, np.nan, 0, 0], 100, 100), "NaN or infinite"),
        (lambda c, s: BrownConrady.from_opencv([[1, 0, 0], [0, 2, 0], [0, 0, 1]], [0] * 5, 10, 10), "one f > 0"),
        (lambda c, s: RadialTable(c, s, radius_mm=(10, 20), distortion_um=(1,)), "radius_mm has 2 values"),
        (lambda c, s: RadialTable(c, s, radius_mm=(20, 10), distortion_um=(1, 2)), "strictly increasing"),
        (lambda c, s: RadialTable(c, s, radius_mm=(10, 20), distortion_um=(1, np.nan)), "NaN"),
        (lambda c, s: RadialTable(c, s, radius_mm=(10, 20), distortion_um=(1, 4000)), "implausibly large"),
        (lambda c, s: RadialTable(c, s), "at least one radius"),
        (lambda c, s: BrownConrady("cam", s), "camera must be a photolib Camera"),
        (lambda c, s: lens_model("division", c, s), "lens model must be one of"),
        (lambda c, s: lens_model("fisheye", c, s, p1=0.1), "unknown 'p1'"),
    ],
)
def test_bad_parameters(make, message):
    with pytest.raises(InputError, match=message):
        make(Camera(0, 0, 100.0), Sensor(1000, 1000, 0.1))


def test_undistort_rejects_nan_and_bad_options(odm):
    with pytest.raises(InputError, match="NaN"):
        odm.undistort(np.array([0.1, np.nan]), 0.0)
    with pytest.raises(InputError, match="errors must be one of"):
        odm.undistort(0.1, 0.0, errors="ignore")
    with pytest.raises(InputError, match="tol_px"):
        odm.undistort(0.1, 0.0, tol_px=0)


def test_registry_and_files(odm):
    assert set(LENS_MODELS) == {k.value for k in LensKind}
    for lens in [odm, *(m[0] for m in random_models(2).values())]:
        again = lens_model_from_dict(json.loads(json.dumps(lens.to_dict())), lens.camera, lens.sensor)
        assert again == lens
    table = RadialTable(Camera(0, 0, 153.0), Sensor(100, 100, 0.1), radius_mm=(40, 80), distortion_um=(3, -2))
    assert lens_model_from_dict(table.to_dict(), table.camera, table.sensor) == table
    with pytest.raises(ProjectFileError, match=r'cameras\["x"\].lens.k1: expected a number, got "0.1"'):
        lens_model_from_dict({"model": "brown", "k1": "0.1"}, odm.camera, odm.sensor, where='cameras["x"].lens')
    with pytest.raises(ProjectFileError, match="missing key 'model'"):
        lens_model_from_dict({"k1": 0.1}, odm.camera, odm.sensor)
    with pytest.raises(ProjectFileError, match="lens: .*strictly increasing"):
        lens_model_from_dict(
            {"model": "radial_table", "radius_mm": [2, 1], "distortion_um": [0, 0]}, odm.camera, odm.sensor
        )


def test_camera_from_matrix_default_unit():
    from photolib.camera_matrix import NOMINAL_PIXEL_SIZE_MM

    cam, sensor = camera_from_matrix([[911.7, 0, 683.5], [0, 911.7, 455.5], [0, 0, 1]], W, H)
    assert sensor.pixel_size == NOMINAL_PIXEL_SIZE_MM and cam.x0 == cam.y0 == 0
    assert cam.f == pytest.approx(911.7 * NOMINAL_PIXEL_SIZE_MM)  # mm, above the 1 mm plausibility limit


def test_sensor_and_lens_models_share_the_pixel_geometry(odm):
    models = [odm, odm.sensor, *(m[0] for m in random_models(1).values())]
    assert all(isinstance(m, PixelGeometry) for m in models)
    assert odm.shape == odm.sensor.shape and odm.corners.shape == (4, 2)
    # the ideal corners lie further out than the sensor's (barrel distortion pulled them in)
    assert np.all(np.abs(odm.corners) > np.abs(odm.sensor.corners))
