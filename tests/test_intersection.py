import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from printed import mismatches
from reference import intersect_lsq, project

from photolib.collinearity import collinearity
from photolib.errors import BehindCameraError, ConvergenceError, InputError, ParallelRaysError, ZeroParallaxError
from photolib.intersection import collinearity_intersection
from photolib.orientation import Camera, Photo
from photolib.parallax import parallax_applicable, parallax_initial_values
from photolib.rays import ray_intersection

# Lecture 5, Example 2 as printed on the slides.
A1_SLIDE = [
    ["0.1110", "0.0112", "0.0161"],
    ["-0.0098", "0.1087", "0.0418"],
    ["0.1060", "0.0119", "-0.0499"],
    ["-0.0076", "0.1053", "0.0425"],
]
F1_SLIDE = ["29.5181", "51.4376", "-67.398", "50.2993"]
L1_SLIDE = ["159.06", "149.65", "139.9", "147.93"]
A2_SLIDE = [
    ["0.1091", "0.011", "0.0158"],
    ["-0.0096", "0.1068", "0.0411"],
    ["0.1042", "0.0117", "-0.049"],
    ["-0.0075", "0.1035", "0.0418"],
]


def _ref(photo):
    return (photo.camera.x0, photo.camera.y0, photo.camera.f), (
        photo.omega,
        photo.phi,
        photo.kappa,
        photo.X0,
        photo.Y0,
        photo.Z0,
    )


def test_example2_initial_values(pair, lecture_xy):
    iv = parallax_initial_values(pair[0], pair[1], lecture_xy[0, 0], lecture_xy[0, 1])
    assert f"{iv.Px[0]:.4f}" == "95.3479"
    assert f"{iv.B:.4f}" == "853.0346"
    assert f"{iv.Z[0]:.3f}" == "233.872"
    assert f"{iv.ground[0, 0]:.1f}" == "1257.5" and f"{iv.ground[0, 1]:.1f}" == "1400.6"
    # inverse collinearity is the inverse of the (independent) projection
    c, eo = _ref(pair[0])
    assert np.allclose(project(c, eo, iv.ground[0]), lecture_xy[0, 0], atol=1e-9)


def test_example2_iterations_against_slides(pair, lecture_xy):
    r = collinearity_intersection(pair, lecture_xy[0])
    s1, s2 = r.history[0], r.history[1]
    assert mismatches(s1.F[0], F1_SLIDE) == []
    # Rows 1, 2, 4 of the first A match the slide; row 3 (photo 2, x) does not: the printed
    # (0.1060, 0.0119, -0.0499) disagrees with the printed initial values, which give
    # (0.1060, 0.0120, -0.0510) -- checked independently by central differences below.
    assert sorted(m[0] for m in mismatches(s1.A[0], A1_SLIDE)) == [(2, 1), (2, 2)]
    c, eo = _ref(pair[1])
    X = s1.previous[0]
    fd = [(project(c, eo, X + h)[0] - project(c, eo, X - h)[0]) / 2e-3 for h in np.eye(3) * 1e-3]
    assert np.allclose(s1.A[0, 2], fd, rtol=1e-7)
    # L: entries 1 and 2 match; 3 and 4 follow from the slide's inconsistent row 3 / F2.
    assert sorted(m[0] for m in mismatches(s1.L[0], L1_SLIDE)) == [(2,), (3,)]
    # The second A is printed correctly.
    assert mismatches(s2.A[0], A2_SLIDE, slack=1) == []
    assert np.array_equal(np.round(r.ground[0]), [1260, 1410, 210])
    assert r.initial_method == "parallax"
    assert np.abs(r.history[-1].change).max() < 1e-5 <= np.abs(r.history[-2].change).max()


def test_points_1_to_8_against_independent_least_squares(pair, lecture_xy):
    r = collinearity_intersection(pair, lecture_xy)
    cams, eos = zip(*(_ref(p) for p in pair))
    for k in range(8):
        ref = intersect_lsq(cams, eos, lecture_xy[k], [1300, 1200, 150])
        assert np.allclose(r.ground[k], ref, atol=1e-6)
    # the exercise points have round answers; both methods reach them to the data's precision
    assert np.abs(r.ground - np.round(r.ground)).max() < 2e-3


def test_erratum_x02_2033_shows_in_residuals(pair, lecture_xy):
    wrong = [pair[0], pair[1].replace(X0=2033)]
    good = collinearity_intersection(pair, lecture_xy[0])
    bad = collinearity_intersection(wrong, lecture_xy[0])
    assert np.abs(good.residuals).max() < 1e-5
    assert 0.1 < np.abs(bad.residuals[0, :, 1]).max() < 0.2


def test_batched_equals_point_by_point(pair, lecture_xy):
    r = collinearity_intersection(pair, lecture_xy)
    for k in range(8):
        one = collinearity_intersection(pair, lecture_xy[k])
        assert np.allclose(one.ground[0], r.ground[k], atol=1e-9)
        assert one.iterations[0] == r.iterations[k]
        assert np.allclose(one.sigma[0], r.sigma[k], rtol=1e-6, atol=1e-12)


def test_precision_quantities_are_consistent(pair, lecture_xy):
    r = collinearity_intersection(pair, lecture_xy)
    assert r.redundancy == 1
    assert np.allclose(r.redundancy_numbers.sum(axis=1), 1.0)
    # two photos: x-parallax blunders are invisible (x redundancy numbers ~ 0)
    assert np.all(r.redundancy_numbers[:, [0, 2]] < 0.01) and np.all(r.redundancy_numbers[:, [1, 3]] > 0.4)
    assert all(s is None for s in r.suspect)  # redundancy 1: no blunder test
    for k in range(8):
        v = r.residuals[k].ravel()
        assert np.isclose(r.sigma0[k], np.sqrt(v @ v / 1))
        assert np.allclose(r.covariance[k], r.covariance[k].T)
        assert np.all(np.linalg.eigvalsh(r.cofactor[k]) > 0)


# --------------------------------------------------------------------------- property tests


@st.composite
def blocks(draw, min_photos=2, max_photos=6):
    """A random ground point seen by n well-spread cameras."""
    n = draw(st.integers(min_photos, max_photos))
    f = draw(st.floats(50, 300))
    cam = (draw(st.floats(-0.05, 0.05)), draw(st.floats(-0.05, 0.05)), f)
    H = draw(st.floats(300, 3000))
    point = np.array([draw(st.floats(-200, 200)), draw(st.floats(-200, 200)), draw(st.floats(0, 200))])
    eos = []
    for k in range(n):
        az = 2 * np.pi * k / n + draw(st.floats(-0.3, 0.3))
        rad = H * draw(st.floats(0.25, 0.6))
        ang = [draw(st.floats(-0.15, 0.15)), draw(st.floats(-0.15, 0.15)), draw(st.floats(-np.pi, np.pi))]
        eos.append(
            (*ang, point[0] + rad * np.cos(az), point[1] + rad * np.sin(az), point[2] + H * draw(st.floats(0.9, 1.1)))
        )
    return cam, eos, point


def _photos(cam, eos):
    c = Camera(*cam)
    return [Photo(c, *eo, unit="rad", name=str(k + 1)) for k, eo in enumerate(eos)]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(blocks())
def test_project_then_intersect_recovers_the_point(block):
    cam, eos, point = block
    photos = _photos(cam, eos)
    xy = np.array([project(cam, eo, point) for eo in eos])
    r = collinearity_intersection(photos, xy)
    assert np.allclose(r.ground[0], point, atol=1e-6)
    d = __import__("photolib.dlt", fromlist=["dlt_intersection"]).dlt_intersection(photos, xy)
    assert np.allclose(d.ground[0], point, atol=1e-6)
    dn = __import__("photolib.dlt", fromlist=["dlt_intersection"]).dlt_intersection(photos, xy, normalize=True)
    assert np.allclose(dn.ground[0], point, atol=1e-6)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(blocks(min_photos=4, max_photos=4), st.integers(0, 7), st.sampled_from([-1, 1]), st.floats(0.05, 0.5))
def test_data_snooping_names_the_corrupted_observation(block, which, sign, size):
    cam, eos, point = block
    photos = _photos(cam, eos)
    xy = np.array([project(cam, eo, point) for eo in eos])
    xy = xy + np.random.default_rng(which).normal(0, 0.001, xy.shape)  # 1 micrometre measuring noise
    xy.reshape(-1)[which] += sign * size
    r = collinearity_intersection(photos, xy)
    assert r.redundancy == 5
    assert r.suspect[0] == (str(which // 2 + 1), "xy"[which % 2])


def test_many_points_vectorised():
    cam = (0.0, 0.0, 150.0)
    eos = [(0.01, -0.02, 0.1, 0, 0, 1500), (-0.02, 0.01, 0.05, 900, 30, 1480), (0.0, 0.0, 1.6, 450, 800, 1520)]
    rng = np.random.default_rng(5)
    pts = np.column_stack([rng.uniform(0, 900, 3000), rng.uniform(0, 800, 3000), rng.uniform(0, 200, 3000)])
    xy = np.stack([project(cam, eo, pts) for eo in eos], axis=1)
    r = collinearity_intersection(_photos(cam, eos), xy)
    assert r.history == []  # not kept for large batches by default
    assert np.abs(r.ground - pts).max() < 1e-6
    assert r.initial_method == "linear"


# --------------------------------------------------------------------------- initial values and geometry


@pytest.mark.parametrize("kappa, base", [(90, (700, 0)), (180, (700, 0)), (0, (0, 700)), (-45, (500, 500))])
def test_rotated_photos_use_linear_initial_values_and_converge(kappa, base):
    """kappa = 90 or 180 deg, or a strip along Y: the image x axis does not run along the base."""
    cam = Camera(0, 0, 152)
    p1 = Photo(cam, 1, 1, kappa, 0, 0, 1500, unit="deg", name="a")
    p2 = Photo(cam, -1, 2, kappa + 1, base[0], base[1], 1505, unit="deg", name="b")
    assert not parallax_applicable(p1, p2)
    pt = np.array([base[0] / 2 + 40, base[1] / 2 - 30, 120.0])
    xy = np.stack([collinearity(p, pt) for p in (p1, p2)])
    r = collinearity_intersection([p1, p2], xy)
    assert r.initial_method == "linear"
    assert np.allclose(r.ground[0], pt, atol=1e-6)
    assert np.allclose(ray_intersection([p1, p2], xy)[0], pt, atol=1e-6)


def test_kappa_90_with_strip_along_y_is_a_normal_pair():
    cam = Camera(0, 0, 152)
    p1 = Photo(cam, 1, 1, 90, 0, 0, 1500, unit="deg", name="a")
    p2 = Photo(cam, -1, 2, 91, 0, 700, 1505, unit="deg", name="b")
    assert parallax_applicable(p1, p2)


def test_lecture_pair_uses_parallax(pair):
    assert parallax_applicable(pair[0], pair[1])
    assert not parallax_applicable(pair[1], pair[0])  # photos in the wrong order


def test_parallel_rays():
    cam = Camera(0, 0, 150)
    photos = [Photo(cam, 0, 0, 0, 0, 0, 1000, unit="deg"), Photo(cam, 0, 0, 0, 0.5, 0, 1000, unit="deg")]
    with pytest.raises(ParallelRaysError, match="parallel"):
        collinearity_intersection(photos, [[1.0, 2.0], [1.0, 2.0]])


@pytest.mark.parametrize("line_deg, refused", [(0.02, True), (0.09, True), (0.11, False), (1.0, False)])
def test_nearly_opposite_rays_are_refused_by_both_methods_alike(line_deg, refused):
    """Cameras 1e7 m apart looking at each other: rays meeting at 179.98 deg are as parallel as at 0.02 deg."""
    from photolib.dlt import dlt_intersection

    cam = Camera(0, 0, 152.0)
    a = Photo(cam, 0, -90, 0, 1000.0, 2000.0, 300.0, unit="deg", name="a")  # looking along +X
    b = Photo(cam, 0, 90, 0, 1000.0 + 1e7, 2000.0, 300.0, unit="deg", name="b")  # along -X
    h = 5e6 * np.tan(np.radians(line_deg / 2))
    point = np.array([1000 + 5e6, 2000.0, 300.0 + h])
    xy = np.stack([collinearity(p, point) for p in (a, b)])
    flagged = collinearity_intersection([a, b], xy, errors="flag")
    assert np.isclose(flagged.intersection_angle[0], 180 - line_deg, atol=0.01)  # the angle between the rays
    outcomes = []
    for method in (collinearity_intersection, dlt_intersection):
        try:
            method([a, b], xy)
            outcomes.append(False)
        except ParallelRaysError as e:
            assert "parallel" in str(e)
            outcomes.append(True)
    assert outcomes == [refused, refused]
    assert (flagged.status[0] == "ParallelRaysError") == refused


def test_coinciding_photos():
    cam = Camera(0, 0, 150)
    photos = [
        Photo(cam, 0, 0, 0, 5, 5, 1000, unit="deg", name="a"),
        Photo(cam, 1, 0, 0, 5, 5, 1000, unit="deg", name="b"),
    ]
    with pytest.raises(ParallelRaysError, match="same perspective centre"):
        collinearity_intersection(photos, [[1.0, 2.0], [1.0, 2.0]])


def test_zero_parallax(pair):
    with pytest.raises(ZeroParallaxError, match="parallax"):
        parallax_initial_values(pair[0], pair[1], [10.0, 5.0], [10.0, 5.0])
    r = collinearity_intersection(pair, [[10.0, 5.0], [10.0, 5.0]], initial="parallax", errors="flag", min_angle_deg=0)
    assert r.status[0] in ("ZeroParallaxError", "ParallelRaysError")


def test_point_behind_cameras():
    cam = Camera(0, 0, 150)
    p1 = Photo(cam, 0, 0, 0, 0, 0, 1000, unit="deg", name="a")
    p2 = Photo(cam, 0, 0, 0, 600, 0, 1000, unit="deg", name="b")
    # rays that diverge downwards: they "meet" above the cameras
    xy = [[-20.0, 0.0], [20.0, 0.0]]
    with pytest.raises(BehindCameraError):
        collinearity_intersection([p1, p2], xy)


def test_no_convergence_is_reported(pair, lecture_xy):
    with pytest.raises(ConvergenceError, match="within 1 iterations"):
        collinearity_intersection(pair, lecture_xy[0], max_iter=1)


def test_flag_mode_keeps_the_good_points(pair, lecture_xy):
    from photolib.collinearity import image_ray

    xy = lecture_xy.copy()
    d = image_ray(pair[0], xy[3, 0])  # make photo 2's ray of point 4 parallel to photo 1's
    xy[3, 1] = collinearity(pair[1], pair[1].centre + 1000 * d)
    r = collinearity_intersection(pair, xy, errors="flag")
    assert list(r.status).count("ok") == 7 and r.status[3] == "ParallelRaysError"
    assert np.isnan(r.ground[3]).all() and np.isfinite(np.delete(r.ground, 3, 0)).all()
    assert "point index 3" in str(r.errors[3])


def test_weights(pair, lecture_xy):
    base = collinearity_intersection(pair, lecture_xy)
    scaled = collinearity_intersection(pair, lecture_xy, weights=[10.0, 10.0])
    assert np.allclose(base.ground, scaled.ground, atol=1e-9)
    assert np.allclose(base.cofactor / 10, scaled.cofactor)
    with pytest.raises(InputError, match="weights"):
        collinearity_intersection(pair, lecture_xy, weights=[1.0, -1.0])
    with pytest.raises(InputError, match="weights"):
        collinearity_intersection(pair, lecture_xy, weights=[1.0, 1.0, 1.0])


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros((2, 3)), "shape"),
        ([[np.nan, 1.0], [1.0, 1.0]], "NaN"),
    ],
)
def test_bad_observations(pair, bad, message):
    with pytest.raises(InputError, match=message):
        collinearity_intersection(pair, bad)


def test_one_photo_is_not_enough(pair):
    with pytest.raises(InputError, match="at least two photos"):
        collinearity_intersection(pair[:1], [[1.0, 2.0]])


def test_block_processing_equals_one_batch(pair, lecture_xy, monkeypatch):
    import photolib.intersection as inter
    from photolib.collinearity import image_ray

    xy = np.concatenate([lecture_xy, lecture_xy, lecture_xy])  # 24 points
    d = image_ray(pair[0], xy[13, 0])
    xy[13, 1] = collinearity(pair[1], pair[1].centre + 1000 * d)  # parallel rays at index 13
    whole = collinearity_intersection(pair, xy, errors="flag", history=False)
    monkeypatch.setattr(inter, "BLOCK", 5)
    blocks = collinearity_intersection(pair, xy, errors="flag", history=False)
    for name in ("ground", "sigma", "residuals", "w", "redundancy_numbers", "iterations", "status"):
        a, b = getattr(whole, name), getattr(blocks, name)
        assert np.array_equal(a, b, equal_nan=True) if a.dtype.kind in "fc" else np.array_equal(a, b), name
    assert list(blocks.errors) == [13] and "point index 13" in str(blocks.errors[13])
    assert blocks.parallax.Px.shape == (24,)
    with pytest.raises(ParallelRaysError, match="point index 13"):
        collinearity_intersection(pair, xy, history=False)
