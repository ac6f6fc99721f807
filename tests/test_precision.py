import numpy as np
import pytest
from scipy.stats import chi2

from photolib.collinearity import collinearity
from photolib.errors import InputError
from photolib.intersection import collinearity_intersection
from photolib.orientation import Camera, Photo
from photolib.precision import (
    ErrorEllipsoid,
    error_ellipsoid,
    minimal_detectable_blunder,
    normal_case_precision,
    prior_covariance,
)
from photolib.rotation import rotation_matrix

CAM = Camera(0.0, 0.0, 152.0)


def _rotated(sig, angles_deg):
    """Covariance with standard deviations ``sig`` along the columns of a known rotation."""
    R = rotation_matrix(*angles_deg, unit="deg")
    return R @ np.diag(np.asarray(sig, float) ** 2) @ R.T, R


def _vertical_pair(B, H=1400.0, Z=100.0):
    left = Photo(CAM, 0, 0, 0, 0.0, 0.0, Z + H, name="L")
    right = Photo(CAM, 0, 0, 0, B, 0.0, Z + H, name="R")
    return [left, right]


# ----------------------------------------------------------------------------- error ellipsoid


def test_diagonal_covariance_axes_and_directions():
    e = error_ellipsoid(np.diag([0.02, 0.05, 0.01]) ** 2)
    assert isinstance(e, ErrorEllipsoid) and e.shape == ()
    assert np.allclose(e.axes, [0.05, 0.02, 0.01])
    assert np.allclose(e.directions, [[0, 1, 0], [1, 0, 0], [0, 0, 1]])
    assert np.allclose(e.sigma, [0.02, 0.05, 0.01])
    assert e.scale == 1.0 and e.probability is None
    assert e.major_inclination == pytest.approx(0.0)


def test_rotated_covariance_recovers_known_axes():
    C, R = _rotated([0.03, 0.10, 0.05], (20.0, -35.0, 70.0))
    e = error_ellipsoid(C)
    assert np.allclose(e.axes, [0.10, 0.05, 0.03], rtol=1e-12)
    # columns: the rotation's columns 1, 2, 0, up to sign
    for col, k in zip(range(3), (1, 2, 0)):
        assert abs(e.directions[:, col] @ R[:, k]) == pytest.approx(1.0, abs=1e-12)
    D = e.directions
    assert np.allclose(D.T @ D, np.eye(3), atol=1e-12)
    assert np.allclose(D @ np.diag(e.axes**2) @ D.T, C, atol=1e-15)
    # sign convention: the largest component of each direction is positive
    assert np.all(D[np.argmax(np.abs(D), axis=0), range(3)] > 0)
    assert e.major_inclination == pytest.approx(np.degrees(np.arcsin(abs(R[2, 1]))))


def test_vectorised_over_batch():
    covs = np.empty((2, 3, 3, 3))
    for idx in np.ndindex(2, 3):
        covs[idx] = _rotated([0.01 * (1 + idx[0]), 0.02 + 0.01 * idx[1], 0.005], (10.0 * idx[1], 5.0, -30.0))[0]
    e = error_ellipsoid(covs, probability=0.9)
    assert e.axes.shape == (2, 3, 3) and e.directions.shape == (2, 3, 3, 3) and e.shape == (2, 3)
    for idx in np.ndindex(2, 3):
        single = error_ellipsoid(covs[idx], probability=0.9)
        assert np.allclose(e.axes[idx], single.axes)
        assert np.allclose(e.directions[idx], single.directions)
    assert e.surface(6).shape == (2, 3, 6, 6, 3)
    assert e.outline("YZ", 9).shape == (2, 3, 9, 2)


def test_probability_scaling_and_coverage():
    C, _ = _rotated([0.03, 0.10, 0.05], (5.0, 40.0, -10.0))
    std = error_ellipsoid(C)
    e95 = error_ellipsoid(C, probability=0.95)
    assert e95.scale == pytest.approx(2.795483, rel=1e-6)
    assert np.allclose(e95.axes / std.axes, np.sqrt(chi2.ppf(0.95, 3)))
    # coverage of normally distributed errors (independent of the eigen-decomposition)
    rng = np.random.default_rng(1)
    x = rng.multivariate_normal(np.zeros(3), C, size=20000)
    assert e95.contains(x).mean() == pytest.approx(0.95, abs=0.006)
    assert std.contains(x).mean() == pytest.approx(chi2.cdf(1.0, 3), abs=0.01)  # 0.199
    # with a centre
    c = np.array([100.0, 200.0, 50.0])
    assert np.array_equal(e95.contains(x + c, centre=c), e95.contains(x))


def test_surface_and_outline_lie_on_the_ellipsoid():
    C, _ = _rotated([0.03, 0.10, 0.05], (30.0, 10.0, 50.0))
    e = error_ellipsoid(C, probability=0.99)
    k2 = chi2.ppf(0.99, 3)
    pts = e.surface(15, centre=[1.0, 2.0, 3.0]).reshape(-1, 3) - [1.0, 2.0, 3.0]
    m2 = np.einsum("ij,jk,ik->i", pts, np.linalg.inv(C), pts)
    assert np.allclose(m2, k2)
    # the outline is the silhouette: its extent along X and Z is k sigma_X, k sigma_Z
    ring = e.outline("XZ", 721)
    assert np.allclose(ring[0], ring[-1])
    assert ring[:, 0].max() == pytest.approx(e.sigma[0], rel=1e-4)
    assert ring[:, 1].max() == pytest.approx(e.sigma[2], rel=1e-4)
    dense = e.surface(201).reshape(-1, 3)
    assert dense[:, 0].max() == pytest.approx(e.sigma[0], rel=1e-3)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.eye(2), "shape"),
        (np.ones(3), "shape"),
        (np.ones((3, 4)), "shape"),
        ("abc", "numeric"),
        (np.diag([1.0, np.nan, 1.0]), "NaN"),
        (np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), "not symmetric"),
        (np.diag([1.0, -1e-4, 1.0]), "not positive definite"),
        (np.diag([1.0, 0.0, 1.0]), "not positive definite"),
        (np.zeros((3, 3)), "not positive definite"),
        (np.ones((3, 3)), "not positive definite"),
    ],
)
def test_bad_covariances_raise(bad, match):
    with pytest.raises(InputError, match=match):
        error_ellipsoid(bad)


def test_bad_covariance_in_a_batch_is_located():
    covs = np.stack([np.eye(3), np.eye(3), np.diag([1.0, 1.0, -1.0])])
    with pytest.raises(InputError, match=r"index \[2\]"):
        error_ellipsoid(covs)
    covs[1, 0, 1] = 0.5
    with pytest.raises(InputError, match=r"not symmetric .* index \[1\]"):
        error_ellipsoid(covs)
    covs[0, 2, 2] = np.nan
    with pytest.raises(InputError, match=r"NaN .* index \[0\]"):
        error_ellipsoid(covs)


@pytest.mark.parametrize("p", [0, 1, 1.5, -0.1, "high"])
def test_bad_probability_raises(p):
    with pytest.raises(InputError, match="probability"):
        error_ellipsoid(np.eye(3), probability=p)


def test_bad_plot_arguments_raise():
    e = error_ellipsoid(np.eye(3))
    with pytest.raises(InputError, match="plane"):
        e.outline("XX")
    with pytest.raises(InputError, match="n must"):
        e.surface(2)
    with pytest.raises(InputError, match="centre"):
        e.surface(5, centre=[1.0, 2.0])
    with pytest.raises(InputError, match="points"):
        e.contains([1.0, 2.0, 3.0])


# ----------------------------------------------------------------------------- normal case


@pytest.mark.parametrize("ratio", [0.2, 0.6, 1.1])
def test_normal_case_equals_collinearity_intersection(ratio):
    H, sigma = 1400.0, 0.005
    pair = _vertical_pair(ratio * H, H=H)
    pts = np.array([[ratio * H / 2, 0.0, 100.0], [ratio * H / 3, 350.0, 100.0], [0.0, -200.0, 100.0]])
    xy = np.stack([collinearity(p, pts) for p in pair], axis=1)
    res = collinearity_intersection(pair, xy, sigma0_prior=sigma)
    s = np.sqrt(np.einsum("mii->mi", prior_covariance(res)))
    nc = normal_case_precision(H, ratio * H, CAM.f, sigma)
    assert np.allclose(s[:, 2], nc.sigma_Z, rtol=0.02)
    # planimetry: sigma_XY / sqrt(2) in the middle of the base, sigma_XY (for X) below a perspective centre
    assert s[0, 0] == pytest.approx(nc.sigma_XY / np.sqrt(2), rel=0.02)
    assert s[2, 0] == pytest.approx(nc.sigma_XY, rel=0.02)
    assert nc.base_height_ratio == pytest.approx(ratio)


def test_normal_case_against_monte_carlo():
    H, B, sigma = 1400.0, 840.0, 0.005
    pair = _vertical_pair(B, H=H)
    point = np.array([300.0, 150.0, 100.0])
    xy = np.stack([collinearity(p, point) for p in pair])
    rng = np.random.default_rng(7)
    noisy = xy + rng.normal(0.0, sigma, (4000, 2, 2))
    res = collinearity_intersection(pair, noisy, history=False)
    rms_z = np.sqrt(np.mean((res.ground[:, 2] - point[2]) ** 2))
    assert rms_z == pytest.approx(normal_case_precision(H, B, CAM.f, sigma).sigma_Z, rel=0.05)


def test_normal_case_values_and_options():
    nc = normal_case_precision(1520.0, 912.0, 152.0, 0.006)
    assert nc.sigma_XY == pytest.approx(10.0 * 0.006)
    assert nc.sigma_Z == pytest.approx(1520.0 / 912.0 * 10.0 * np.sqrt(2) * 0.006)
    assert nc.image_scale == pytest.approx(10000.0)
    direct = normal_case_precision(1520.0, 912.0, 152.0, 0.006, sigma_parallax=0.006)
    assert direct.sigma_Z == pytest.approx(nc.sigma_Z / np.sqrt(2))
    arr = normal_case_precision(1500.0, np.array([300.0, 600.0]), 150.0, 0.005)
    assert arr.sigma_Z.shape == (2,) and arr.sigma_Z[0] == pytest.approx(2 * arr.sigma_Z[1])
    assert isinstance(nc.sigma_Z, float)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(H=0.0), "flying height"),
        (dict(H=-100.0), "flying height"),
        (dict(B=0.0), "air base"),
        (dict(B=-5.0), "air base"),
        (dict(f=0.0), "focal length"),
        (dict(f=-152.0), "focal length"),
        (dict(sigma_image=-0.001), "sigma_image"),
        (dict(H=np.nan), "flying height"),
        (dict(B="far"), "air base"),
        (dict(B=[500.0, -1.0]), "air base"),
    ],
)
def test_normal_case_bad_input_raises(kwargs, match):
    args = dict(H=1500.0, B=900.0, f=152.0, sigma_image=0.005)
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        normal_case_precision(**args)


# ----------------------------------------------------------------------------- reliability


def test_prior_covariance_and_bad_result():
    pair = _vertical_pair(800.0)
    xy = np.stack([collinearity(p, [400.0, 100.0, 100.0]) for p in pair])
    res = collinearity_intersection(pair, xy, sigma0_prior=0.004)
    assert np.allclose(prior_covariance(res), 0.004**2 * res.cofactor)
    with pytest.raises(InputError):
        prior_covariance(np.eye(3))
    with pytest.raises(InputError):
        minimal_detectable_blunder(np.eye(3))
    # two vertical photos: the x-coordinates are not controlled at all
    mdb = minimal_detectable_blunder(res)
    assert np.all(np.isinf(mdb[0, [0, 2]])) and np.all(np.isfinite(mdb[0, [1, 3]]))
    with pytest.raises(InputError, match="power"):
        minimal_detectable_blunder(res, power=1.0)


def test_minimal_detectable_blunder_is_detected_with_the_stated_power():
    photos = [
        Photo(CAM, 0, 0, 0, x0, y0, 1500.0, name=n)
        for n, (x0, y0) in zip("abc", [(0.0, 0.0), (800.0, 0.0), (400.0, 900.0)])
    ]
    point = np.array([420.0, 480.0, 80.0])
    xy = np.stack([collinearity(p, point) for p in photos])
    exact = collinearity_intersection(photos, xy, sigma0_prior=0.005)
    mdb = minimal_detectable_blunder(exact, power=0.8)[0]
    rn = exact.redundancy_numbers[0]
    assert np.allclose(mdb, (3.2905 + 0.8416) * 0.005 / np.sqrt(rn), rtol=1e-4)
    rng = np.random.default_rng(3)
    k = 5  # y of photo c
    noisy = xy + rng.normal(0.0, 0.005, (3000, 3, 2))
    noisy[:, 2, 1] += mdb[k]
    res = collinearity_intersection(photos, noisy, sigma0_prior=0.005, history=False)
    assert np.mean(np.abs(res.w[:, k]) > res.w_critical) == pytest.approx(0.8, abs=0.04)
    # weights: a coordinate with weight 4 has half the standard deviation and half the MDB per sqrt(r)
    wres = collinearity_intersection(photos, xy, sigma0_prior=0.005, weights=[4.0, 1.0, 1.0])
    wm = minimal_detectable_blunder(wres, weights=[4.0, 1.0, 1.0])[0]
    assert wm[0] == pytest.approx((3.2905 + 0.8416) * 0.0025 / np.sqrt(wres.redundancy_numbers[0, 0]), rel=1e-4)
