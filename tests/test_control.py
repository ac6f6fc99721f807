"""Ground control points: 2D projective rectification, DLT from GCPs, space resection, blunders.

Every check is built from first principles: photos with a known orientation, GCPs projected with
photolib.collinearity.collinearity (or the independent closed form in tests/reference.py) and seeded
noise, and the estimate compared with the truth, with its own sigma, or with scipy's least squares.
"""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from printed import mismatches
from reference import project
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from photolib.collinearity import collinearity, eop_jacobian, inverse_collinearity
from photolib.comparison import compare_orientation
from photolib.dlt import DltParameters, dlt_from_orientation, dlt_projection
from photolib.dlt_resection import decompose_dlt, dlt_resection
from photolib.errors import (
    BehindCameraError,
    ConvergenceError,
    CriticalConfigurationError,
    GeometryError,
    InputError,
    InsufficientControlError,
)
from photolib.homography import projective_transformation, relief_displacement_error
from photolib.io import load_project
from photolib.orientation import Camera, Photo
from photolib.resection import dlt_initial_values, similarity_initial_values, space_resection
from photolib.resection_lsq import angle_rates, angle_rates_inverse, rotation_design_matrix
from photolib.robust import data_snooping, ransac_resection
from photolib.rotation import angles_from_matrix, rotation_matrix
from photolib.workbook.datasets import data_path

CAM = Camera(0.008, -0.012, 152.14, name="cam")
SIGMA = 0.005  # mm, as the library's a-priori sigma0

# (omega, phi, kappa) in degrees: near-vertical, kappa ~ 100 and ~ 180 deg, kappa -90, an oblique photo
ATTITUDES = {
    "vertical": (2.0, -3.0, 30.0),
    "kappa100": (1.5, -2.0, 100.0),
    "kappa180": (-1.0, 2.0, 179.5),
    "kappa-90": (0.5, 1.0, -90.0),
    "oblique": (12.0, 25.0, 40.0),
}


def synthetic(angles, *, centre=(1000.0, 2000.0, 1600.0), n=(4, 3), relief=150.0, sigma=SIGMA, seed=0):
    """A photo with known orientation, GCPs seen in its 18 x 18 cm centre, image coordinates with noise."""
    rng = np.random.default_rng(seed)
    truth = Photo(CAM, *angles, *centre, unit="deg", name="truth")
    img = np.array([[x, y] for x in np.linspace(-90, 90, n[0]) for y in np.linspace(-90, 90, n[1])])
    ground = inverse_collinearity(truth, img, 100.0 + relief * rng.random(len(img)))
    xy = collinearity(truth, ground) + rng.normal(0.0, sigma, img.shape)
    return truth, xy, ground


def truth_vector(photo):
    return np.array([photo.omega, photo.phi, photo.kappa, *photo.centre])


def errors(r, truth):
    e = r.parameters - truth_vector(truth)
    e[:3] = (e[:3] + np.pi) % (2 * np.pi) - np.pi
    return e


def within_3_sigma(r, truth):
    """|estimate - truth| < 3 sigma for all six parameters, sigma from the known noise (the a-priori sigma0;
    the a-posteriori sigma0 of ~16 degrees of freedom scatters by some 20 %, tested separately)."""
    z = errors(r, truth) / (SIGMA * np.sqrt(np.diag(r.cofactor)))
    assert np.all(np.abs(z) < 3), z
    return True


# --------------------------------------------------------------------------- space resection


@pytest.mark.parametrize(
    "case, initial",
    [
        ("vertical", "similarity"),
        ("vertical", "auto"),
        ("kappa100", "similarity"),
        ("kappa180", "similarity"),
        ("kappa-90", "similarity"),
        ("oblique", "auto"),
        ("oblique", "dlt"),
    ],
)
def test_resection_recovers_the_truth_within_3_sigma(case, initial):
    truth, xy, ground = synthetic(ATTITUDES[case], seed=11)
    r = space_resection(CAM, xy, ground, initial=initial)
    assert r.redundancy == 2 * len(xy) - 6
    assert within_3_sigma(r, truth)
    assert np.all(np.abs(errors(r, truth)) < 4 * r.sigma)  # also against the estimated sigma
    assert 0.5 < r.sigma0 / SIGMA < 1.6  # chi-square with 18 degrees of freedom, far inside
    assert r.suspect is None
    if initial != "auto":
        assert r.initial_method == initial
    # degrees and radians agree, the photo carries the estimate
    assert np.allclose(np.radians(r.angles_deg), r.angles_rad) and np.allclose(
        np.radians(r.sigma_angles_deg), r.sigma_angles_rad
    )
    assert np.allclose(collinearity(r.photo, ground) - xy, r.residuals)


def test_predicted_sigma_matches_the_scatter_of_repeated_resections():
    truth, xy0, ground = synthetic(ATTITUDES["kappa100"], sigma=0.0)
    rng = np.random.default_rng(5)
    est, s0, sig = [], [], []
    for _ in range(150):
        r = space_resection(CAM, xy0 + rng.normal(0, SIGMA, xy0.shape), ground, initial="similarity", history=False)
        est.append(errors(r, truth))
        s0.append(r.sigma0)
        sig.append(r.sigma)
        assert np.allclose(r.covariance, r.sigma0**2 * r.cofactor) and np.allclose(r.sigma**2, np.diag(r.covariance))
    predicted = SIGMA * np.sqrt(np.diag(r.cofactor))
    ratio = np.std(est, axis=0) / predicted
    assert np.all((ratio > 0.8) & (ratio < 1.2)), ratio
    ratio = np.std(est, axis=0) / np.mean(sig, axis=0)  # the sigma the resection reports
    assert np.all((ratio > 0.8) & (ratio < 1.25)), ratio
    assert abs(np.mean(np.square(s0)) / SIGMA**2 - 1) < 0.1
    assert np.all(np.abs(np.mean(est, axis=0)) < 4 * predicted / np.sqrt(150))  # unbiased


def test_resection_equals_scipy_least_squares_on_the_closed_form_model():
    truth, xy, ground = synthetic(ATTITUDES["oblique"], seed=3)
    r = space_resection(CAM, xy, ground)
    cam = (CAM.x0, CAM.y0, CAM.f)
    sol = least_squares(
        lambda p: (project(cam, p, ground) - xy).ravel(),
        truth_vector(truth),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        x_scale=[1e-5] * 3 + [0.1] * 3,
    )
    assert np.allclose(r.parameters[:3], sol.x[:3], atol=1e-10)
    assert np.allclose(r.parameters[3:], sol.x[3:], atol=1e-6)
    J = sol.jac
    assert np.allclose(r.cofactor, np.linalg.inv(J.T @ J), rtol=1e-5)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kappa=st.floats(-180, 180), omega=st.floats(-4, 4), phi=st.floats(-4, 4), relief=st.floats(0, 300))
def test_any_kappa_converges_from_the_similarity_start(kappa, omega, phi, relief):
    truth, xy, ground = synthetic((omega, phi, kappa), relief=relief, sigma=0.0, n=(3, 3))
    r = space_resection(CAM, xy, ground, initial="similarity")
    assert np.all(np.abs(errors(r, truth)[:3]) < 1e-9) and np.all(np.abs(errors(r, truth)[3:]) < 1e-6)


def test_the_lectures_photo_1_from_control_points(lecture):
    photo = lecture.photos["1"]
    ground = np.array(
        [[1260, 1410, 210], [700, 600, 150], [1500, 500, 180], [1550, 1300, 120], [800, 1350, 250], [1100, 900, 300]],
        float,
    )
    r = space_resection(photo.camera, collinearity(photo, ground), ground)
    assert np.allclose(r.angles_deg, [2, 3, 6.1], atol=1e-8) and np.allclose(r.centre, [1114, 862, 1600], atol=1e-6)
    assert r.max_residual < 1e-9


def test_similarity_initial_values_follow_the_vertical_photo_geometry():
    truth, xy, ground = synthetic((0.0, 0.0, -135.0), relief=0.0, sigma=0.0)
    iv = similarity_initial_values(CAM, xy, ground)
    assert iv.method == "similarity"
    assert np.allclose(iv.parameters, truth_vector(truth), atol=1e-8)  # exact for a vertical photo, flat ground
    assert np.isclose(iv.scale, (1600.0 - 100.0) / CAM.f)
    # relief and tilt: only approximate, but on the right side
    truth, xy, ground = synthetic(ATTITUDES["kappa100"], sigma=0.0)
    iv = similarity_initial_values(CAM, xy, ground)
    assert abs(np.degrees(iv.parameters[2]) - 100) < 3 and np.all(np.abs(iv.parameters[3:5] - [1000, 2000]) < 120)


def test_iteration_history_shows_every_step():
    truth, xy, ground = synthetic(ATTITUDES["kappa180"], seed=2)
    r = space_resection(CAM, xy, ground, initial="similarity")
    assert len(r.history) == r.iterations and r.iterations >= 3
    assert np.allclose(r.history[0].previous, r.initial)
    for a, b in zip(r.history, r.history[1:]):
        assert np.allclose(b.previous, a.estimate)
    for s in r.history:
        assert s.A.shape == (2 * len(xy), 6) and s.l.shape == (2 * len(xy),)
        photo = Photo(CAM, *s.previous, unit="rad")
        assert np.allclose(s.l, (xy - collinearity(photo, ground)).ravel())
        assert np.allclose(s.correction, np.linalg.lstsq(s.A, s.l, rcond=None)[0])
        assert np.allclose(s.estimate, s.previous + s.step_scale * s.correction)
    assert [s.cost for s in r.history] == sorted((s.cost for s in r.history), reverse=True)
    assert np.abs(r.history[-1].correction[3:]).max() < 1e-5


def test_redundancy_numbers_and_w_test_bookkeeping():
    truth, xy, ground = synthetic(ATTITUDES["vertical"], seed=4)
    r = space_resection(CAM, xy, ground)
    assert np.isclose(r.redundancy_numbers.sum(), r.redundancy)
    assert np.all((r.redundancy_numbers > 0) & (r.redundancy_numbers < 1))
    assert np.isclose(r.w_critical, 3.2905, atol=1e-4)
    assert np.allclose(r.w, r.residuals / (SIGMA * np.sqrt(r.redundancy_numbers)))  # unit weights: q_vv = r_i
    assert np.allclose(np.diag(r.correlation), 1)
    table = r.parameter_table("deg")
    assert [t[0] for t in table] == ["omega", "phi", "kappa", "X0", "Y0", "Z0"]
    assert np.isclose(table[2][1], r.angles_deg[2]) and table[2][3] == "deg" and table[5][3] == "m"


def test_three_gcps_exact_but_without_a_check():
    truth, xy, ground = synthetic(ATTITUDES["kappa100"], n=(3, 1), seed=1)
    ground[1, 1] += 300  # not collinear
    xy = collinearity(truth, ground)
    r = space_resection(CAM, xy, ground, initial="similarity")
    assert r.redundancy == 0 and np.isnan(r.sigma0) and r.suspect is None
    assert np.allclose(errors(r, truth), 0, atol=1e-6)
    assert np.all(np.isfinite(r.sigma)) and np.all(np.isnan(r.w))  # a-priori covariance, no test possible


def test_divergence_guards():
    truth, xy, ground = synthetic(ATTITUDES["vertical"], seed=6)
    with pytest.raises(ConvergenceError, match="did not converge within 1 iterations"):
        space_resection(CAM, xy, ground, max_iter=1)
    with pytest.raises(BehindCameraError, match="behind the camera"):
        space_resection(CAM, xy, ground, initial=[0, 0, 0.5, 1000, 2000, 50])  # Z0 below the ground
    bad_start = [0, 0, np.radians(30 + 120), 1000, 2000, 1600]  # kappa 120 deg off
    with pytest.raises(ConvergenceError, match="increases the sum of squared residuals"):
        space_resection(CAM, xy, ground, initial=bad_start, max_halvings=0)
    r = space_resection(CAM, xy, ground, initial=bad_start)  # step halving rescues it
    assert min(s.step_scale for s in r.history) < 1 and within_3_sigma(r, truth)
    assert r.initial_method == "given"


@pytest.mark.parametrize(
    "change, error, message",
    [
        (lambda xy, g: (xy[:2], g[:2]), InsufficientControlError, "at least 3"),
        (
            lambda xy, g: (xy[:3], np.array([[0, 0, 100], [100, 100, 100], [200, 200, 100.0]])),
            CriticalConfigurationError,
            "collinear",
        ),
        (lambda xy, g: (np.where(np.arange(len(xy))[:, None] == 2, np.nan, xy), g), InputError, "NaN"),
        (lambda xy, g: (xy, g[:-1]), InputError, "same order"),
        (lambda xy, g: (xy[:, :1], g), InputError, "shape"),
    ],
)
def test_resection_input_errors(change, error, message):
    truth, xy, ground = synthetic(ATTITUDES["vertical"])
    with pytest.raises(error, match=message):
        space_resection(CAM, *change(xy, ground))


def test_resection_argument_errors():
    truth, xy, ground = synthetic(ATTITUDES["vertical"])
    with pytest.raises(InputError, match="Camera"):
        space_resection((0, 0, 152), xy, ground)
    with pytest.raises(InputError, match="initial must be"):
        space_resection(CAM, xy, ground, initial="guess")
    with pytest.raises(InputError, match="twice"):
        space_resection(CAM, xy, ground, ids=["a"] * len(xy))
    with pytest.raises(InsufficientControlError, match="DLT needs at least 6"):
        space_resection(CAM, xy[:5], ground[:5], initial="dlt")


# --------------------------------------------------------------------------- any attitude: phi = +-90 deg (gimbal lock)


def any_attitude(angles, *, n=12, sigma=SIGMA, seed=0):
    """A camera of any attitude (at phi = +-90 deg it looks along -+X) and n GCPs 400-1500 m in front of it."""
    rng = np.random.default_rng(seed)
    truth = Photo(CAM, *angles, 1000.0, 2000.0, 300.0, unit="deg", name="truth")
    img = rng.uniform(-90, 90, (n, 2))
    rays = np.column_stack([img - [CAM.x0, CAM.y0], np.full(n, -CAM.f)]) @ truth.M  # R (x - x0, y - y0, -f)
    ground = truth.centre + rays / np.linalg.norm(rays, axis=1, keepdims=True) * rng.uniform(400, 1500, (n, 1))
    return truth, collinearity(truth, ground) + rng.normal(0.0, sigma, img.shape), ground


def scipy_resection(xy, ground, start):
    """Independent least squares (no photolib): scipy's rotation vector about the start's M, and the centre."""

    def residuals(x):
        u = (ground - x[3:]) @ (start.M @ Rotation.from_rotvec(x[:3]).as_matrix()).T
        return (np.array([CAM.x0, CAM.y0]) - CAM.f * u[:, :2] / u[:, 2:] - xy).ravel()

    x0 = np.concatenate([np.zeros(3), start.centre])
    sol = least_squares(residuals, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15, x_scale=[1e-5] * 3 + [0.1] * 3)
    return start.M @ Rotation.from_rotvec(sol.x[:3]).as_matrix(), sol.x[3:], sol.jac


POLES = [(20.0, 90.0, 10.0), (0.0, -90.0, 0.0), (20.0, 89.9999, 10.0), (-30.0, -89.9999, 50.0), (5, 89.99999999, -170)]


@pytest.mark.parametrize("angles", POLES)
def test_resection_converges_at_and_near_phi_90(angles):
    """Within 1e-4 deg of the pole the angle increments are singular; the small rotation is not."""
    truth, xy, ground = any_attitude(angles, sigma=0.0)
    for initial in ("auto", truth.replace(omega=angles[0] + 0.5, phi=angles[1] - 0.3, X0=truth.X0 + 5)):
        r = space_resection(CAM, xy, ground, initial=initial)
        assert np.allclose(r.photo.M, truth.M, atol=1e-10) and np.allclose(r.centre, truth.centre, atol=1e-6)
        assert r.max_residual < 1e-9
        assert np.allclose(rotation_matrix(*r.angles_deg, unit="deg"), truth.M, atol=1e-10)  # the angles rebuild M
    # with noise: the same solution as an independent least squares in a rotation vector
    truth, xy, ground = any_attitude(angles, seed=1)
    r = space_resection(CAM, xy, ground)
    M, C, J = scipy_resection(xy, ground, truth)
    assert np.allclose(r.photo.M, M, atol=1e-11) and np.allclose(r.centre, C, atol=1e-7)
    C_ref = r.sigma0**2 * np.linalg.inv(J.T @ J)
    s, s_ref = np.sqrt(np.diag(r.rotation_covariance)), np.sqrt(np.diag(C_ref))
    assert np.allclose(s, s_ref, rtol=1e-4) and np.allclose(
        r.rotation_covariance / np.outer(s, s), C_ref / np.outer(s_ref, s_ref), atol=1e-4
    )
    assert within_3_sigma_rotation(r, truth)


def within_3_sigma_rotation(r, truth):
    """The attitude error as a rotation vector, and the centre error, within 3 sigma of rotation_covariance."""
    err = np.concatenate([Rotation.from_matrix(r.photo.M.T @ truth.M).as_rotvec(), truth.centre - r.centre])
    z = err / (SIGMA * np.sqrt(np.diag(r.rotation_covariance)) / r.sigma0)
    assert np.all(np.abs(z) < 3), z
    return True


def test_random_attitudes_converge_to_the_truth():
    for seed in range(60):
        angles = np.degrees(angles_from_matrix(Rotation.random(random_state=seed).as_matrix(), "rad"))
        truth, xy, ground = any_attitude(angles, sigma=0.0, seed=seed)
        r = space_resection(CAM, xy, ground, history=False)
        assert np.allclose(r.photo.M, truth.M, atol=1e-10) and np.allclose(r.centre, truth.centre, atol=1e-6), seed
        if seed < 10:  # with noise, against the independent solution
            truth, xy, ground = any_attitude(angles, seed=seed)
            r = space_resection(CAM, xy, ground, history=False)
            M, C, _ = scipy_resection(xy, ground, truth)
            assert np.allclose(r.photo.M, M, atol=1e-11) and np.allclose(r.centre, C, atol=1e-7), seed


def test_small_rotation_partials_chain_to_the_generated_angle_partials():
    truth, xy, ground = synthetic(ATTITUDES["oblique"], sigma=0.0)
    F, A = rotation_design_matrix(truth, ground)
    F2, J = eop_jacobian(truth, ground)
    T = angle_rates(truth.omega, truth.phi)
    assert np.allclose(F, F2.ravel()) and np.allclose(A[:, :3] @ T, J.reshape(-1, 6)[:, :3], rtol=1e-12, atol=1e-9)
    assert np.allclose(A[:, 3:], J.reshape(-1, 6)[:, 3:], atol=1e-12)
    assert np.allclose(angle_rates_inverse(truth.omega, truth.phi) @ T, np.eye(3), atol=1e-14)
    pole = angle_rates_inverse(0.3, np.pi / 2)
    assert np.all(np.isnan(pole[[0, 2], 1:])) and np.allclose(pole[1] @ angle_rates(0.3, np.pi / 2), [0, 1, 0])


def test_precision_of_the_angles_at_and_near_the_pole():
    truth, xy, ground = any_attitude((20.0, 90.0, 10.0), sigma=0.0)
    r = space_resection(CAM, xy, ground)
    assert r.parameters[1] == np.pi / 2 and r.parameters[0] == 0  # the pole's convention: omega = 0
    assert np.isnan(r.sigma[[0, 2]]).all() and np.isfinite(r.sigma[[1, 3, 4, 5]]).all()
    assert np.isnan(r.cofactor[0]).all() and np.isnan(r.cofactor[:, 2]).all() and np.isfinite(r.cofactor[1, 1])
    assert np.all(np.linalg.eigvalsh(r.rotation_covariance) > 0)
    truth, xy, ground = any_attitude((20.0, 89.9999, 10.0), seed=2)
    r = space_resection(CAM, xy, ground)
    theta = np.sqrt(np.diag(r.rotation_covariance))[:3].max()
    assert np.all(r.sigma[[0, 2]] > 100 * theta) and abs(r.correlation[0, 2]) > 0.999  # omega, kappa inseparable
    assert r.sigma[1] < 2 * theta


@pytest.mark.parametrize(
    "change, error, message",
    [
        (lambda cam, xy, g: (cam, xy * [1, -1], g), GeometryError, "mirrored"),  # y pointing down
        (lambda cam, xy, g: (cam, xy[:, ::-1], g), GeometryError, "mirrored"),  # x and y swapped
        (lambda cam, xy, g: (cam, xy, g[:, [1, 0, 2]]), GeometryError, "mirrored"),  # X and Y swapped
        (lambda cam, xy, g: (Camera(cam.x0, cam.y0, cam.f / 1000), xy, g), BehindCameraError, "f given in metres"),
    ],
)
@pytest.mark.filterwarnings("ignore:.*focal length f = .* is below 1 mm:photolib.errors.PlausibilityWarning")
def test_auto_mode_says_what_the_dlt_start_sees(change, error, message):
    # the f-in-metres case: the camera itself warns (f < 1 mm); this test is about the resection's own diagnosis
    truth, xy, ground = synthetic(ATTITUDES["vertical"], seed=11)
    with pytest.raises(error, match=message) as e:
        space_resection(*change(CAM, xy, ground))
    assert "better initial values" not in str(e.value)


# --------------------------------------------------------------------------- 2D projective transformation


def test_projective_transformation_is_exact_on_a_plane_even_a_tilted_one():
    truth, _, _ = synthetic(ATTITUDES["oblique"])
    img = np.array([[x, y] for x in np.linspace(-100, 100, 5) for y in np.linspace(-100, 100, 5)])
    flat = inverse_collinearity(truth, img, 120.0)
    for plane in (lambda X, Y: 120.0 + 0 * X, lambda X, Y: 50 + 0.05 * X - 0.03 * Y):
        ground = flat.copy()
        for _ in range(30):  # points of the ray on the tilted plane (fixed point iteration)
            ground = inverse_collinearity(truth, img, plane(ground[:, 0], ground[:, 1]))
        xy = collinearity(truth, ground)
        gcp = [0, 4, 20, 24, 12, 7]
        t = projective_transformation(xy[gcp], ground[gcp])
        assert t.rms < 1e-6 and t.redundancy == 4 and t.plane_rms < 1e-6
        check = relief_displacement_error(t, xy, ground)
        assert check.max < 1e-5 and np.all(np.abs(check.height_above_plane) < 1e-6)
        assert np.allclose(t.inverse(t.apply(xy)), xy, atol=1e-9)


def test_relief_displacement_left_by_the_homography_grows_with_relief():
    truth = Photo(CAM, 0, 0, 25, 1000, 2000, 1600, unit="deg")
    corners = np.array([[-100, -100], [100, -100], [100, 100], [-100, 100], [0, 0]], float)
    gcp = inverse_collinearity(truth, corners, 100.0)  # GCPs on flat ground at Z = 100
    t = projective_transformation(collinearity(truth, gcp), gcp)
    rng = np.random.default_rng(8)
    img = rng.uniform(-90, 90, (40, 2))
    bump = rng.uniform(0.2, 1.0, 40)
    rms = []
    for relief in (0.0, 25.0, 50.0, 100.0, 200.0):
        ground = inverse_collinearity(truth, img, 100.0 + relief * bump)
        c = relief_displacement_error(t, collinearity(truth, ground), ground)
        rms.append(c.rms)
        # the textbook relief displacement of a vertical photo, on the ground: R h / (H - h), radial from the nadir
        R = ground[:, :2] - truth.centre[:2]
        h = ground[:, 2] - 100.0
        assert np.allclose(c.error, R * (h / (1500.0 - h))[:, None], atol=1e-6)
    assert rms[0] < 1e-6 and all(b > a for a, b in zip(rms, rms[1:]))
    assert 1.9 < rms[3] / rms[2] < 2.2  # about proportional to the relief


def test_projective_transformation_degenerate_configurations():
    xy = np.array([[0, 0], [10, 0], [20, 0], [0, 10]], float)
    with pytest.raises(CriticalConfigurationError, match="three of four lie on a line"):
        projective_transformation(xy, xy * 10)
    with pytest.raises(InsufficientControlError, match="at least 4"):
        projective_transformation(xy[:3], xy[:3])
    t = projective_transformation(xy + [[0, 0], [0, 0], [0, 5], [0, 0]], xy * 10)  # fine once not collinear
    assert t.redundancy == 0 and np.isnan(t.plane_rms)  # no heights given: flatness not known


# --------------------------------------------------------------------------- DLT


@pytest.mark.parametrize("angles", list(ATTITUDES.values()) + [(90.0, 10.0, -20.0), (-3.0, 80.0, 150.0)])
def test_dlt_round_trip_orientation_to_parameters_and_back(angles):
    photo = Photo(CAM, *angles, 1000.0, 2000.0, 1600.0, unit="deg")
    d = decompose_dlt(dlt_from_orientation(photo))
    assert np.allclose([d.x0, d.y0, d.f], [CAM.x0, CAM.y0, CAM.f], atol=1e-8)
    assert abs(d.affinity - 1) < 1e-10 and abs(d.skew) < 1e-8 and abs(d.non_orthogonality_deg) < 1e-8
    assert np.allclose(d.angles_deg, angles, atol=1e-8) and np.allclose(d.centre, photo.centre, atol=1e-6)
    assert np.allclose(d.M, photo.M, atol=1e-12) and np.isclose(np.linalg.det(d.M), 1)
    assert compare_orientation(d, photo).rotation_angle_deg < 1e-7


def test_dlt_decomposition_recovers_affinity_and_shear():
    a, c = 1.003, 0.4  # y scale 0.3 % larger, 0.4 mm shear
    M = rotation_matrix(3, -4, 70, unit="deg")
    C = np.array([500.0, -300.0, 1200.0])
    K = np.array([[-CAM.f, c, CAM.x0], [0, -a * CAM.f, CAM.y0], [0, 0, 1]])
    P = -K @ M @ np.hstack([np.eye(3), -C[:, None]])  # any scale, here negative
    d = decompose_dlt(DltParameters.from_matrix(P))
    assert np.allclose([d.x0, d.y0, d.f, d.affinity, d.skew], [CAM.x0, CAM.y0, CAM.f, a, c], atol=1e-8)
    assert np.isclose(d.non_orthogonality_deg, np.degrees(np.arctan(c / (a * CAM.f))))
    assert np.allclose(d.angles_deg, [3, -4, 70]) and np.allclose(d.centre, C)
    with pytest.raises(GeometryError, match="singular"):
        decompose_dlt(np.hstack([np.ones((3, 3)), np.ones((3, 1))]))


def test_dlt_resection_reproduces_the_parameters_and_the_orientation():
    truth, xy, ground = synthetic(ATTITUDES["kappa100"], sigma=0.0)
    r = dlt_resection(xy, ground, name="t")
    assert np.allclose(dlt_projection(r.params, ground), xy, atol=1e-9) and r.rms < 1e-9
    assert np.allclose(r.params.L, dlt_from_orientation(truth).L, rtol=1e-7, atol=1e-14)
    assert r.A.shape == (2 * len(xy), 12) and r.singular_values[-1] < 1e-9 * r.singular_values[0]
    d = r.decompose()
    assert np.allclose(d.angles_deg, ATTITUDES["kappa100"], atol=1e-7) and np.allclose(
        d.centre, truth.centre, atol=1e-5
    )
    # with noise: the 11 parameters fit to about sigma; the orientation is close to the truth
    truth, xy, ground = synthetic(ATTITUDES["oblique"], relief=400.0, n=(5, 4), seed=9)
    r = dlt_resection(xy, ground)
    assert r.redundancy == 29 and 0.5 < r.sigma0 / SIGMA < 1.5
    c = compare_orientation(r.decompose(), truth)
    assert c.rotation_angle_deg < 0.05 and c.centre_distance < 2.0
    assert abs(r.decompose().f - CAM.f) < 0.5


def test_dlt_initial_values_for_an_oblique_photo():
    truth, xy, ground = synthetic((20.0, -35.0, 160.0), relief=300.0, seed=10)
    iv = dlt_initial_values(xy, ground)
    assert iv.method == "dlt" and np.allclose(np.degrees(iv.parameters[:3]), [20, -35, 160], atol=0.1)
    r = space_resection(CAM, xy, ground)
    assert r.initial_method == "dlt" and r.tried["dlt"] == "ok"
    assert within_3_sigma(r, truth)


def test_dlt_rejects_coplanar_collinear_and_too_few_gcps():
    truth, xy, ground = synthetic(ATTITUDES["vertical"], relief=0.0, sigma=0.0)  # flat: coplanar
    with pytest.raises(CriticalConfigurationError, match="coplanar"):
        dlt_resection(xy, ground)
    tilted = ground.copy()
    tilted[:, 2] = 10 + 0.2 * tilted[:, 0] - 0.1 * tilted[:, 1]  # a sloping plane is just as critical
    with pytest.raises(CriticalConfigurationError, match="coplanar"):
        dlt_resection(collinearity(truth, tilted), tilted)
    line = np.column_stack([np.linspace(0, 1000, 8), np.linspace(0, 500, 8), np.linspace(100, 200, 8)])
    with pytest.raises(CriticalConfigurationError, match="collinear"):
        dlt_resection(collinearity(truth, line + [500, 1500, 0]), line + [500, 1500, 0])
    truth, xy, ground = synthetic(ATTITUDES["vertical"])
    with pytest.raises(InsufficientControlError, match="at least 6"):
        dlt_resection(xy[:5], ground[:5])
    # flat ground: space resection with the calibrated camera still works (auto skips the DLT)
    truth, xy, ground = synthetic(ATTITUDES["kappa100"], relief=0.0, seed=3)
    r = space_resection(CAM, xy, ground)
    assert r.initial_method == "similarity" and r.tried["dlt"].startswith("skipped: the GCPs are coplanar")


def test_dlt_of_a_mirrored_image_is_reported():
    truth, xy, ground = synthetic(ATTITUDES["vertical"], sigma=0.0)
    with pytest.raises(GeometryError, match="mirrored"):
        dlt_resection(xy * [-1, 1], ground).decompose()


# --------------------------------------------------------------------------- blunders


def _with_blunder(case="kappa100", point=5, delta=(0.0, 0.06), seed=12):
    truth, xy, ground = synthetic(ATTITUDES[case], seed=seed)
    xy[point] += delta
    return truth, xy, ground


def test_w_test_names_the_wrong_point_and_coordinate():
    truth, xy, ground = _with_blunder()
    r = space_resection(CAM, xy, ground)
    assert r.suspect[:2] == ("6", "y") and abs(r.suspect[2]) > r.w_critical


def test_data_snooping_rejects_the_blunder_and_refits():
    truth, xy, ground = _with_blunder()
    d = data_snooping(CAM, xy, ground)
    assert [(j.point, j.axis) for j in d.rejected] == [("6", "y")] and d.clean
    assert len(d.rounds) == 2 and d.kept.sum() == len(xy) - 1 and "6" not in d.resection.point_ids
    assert within_3_sigma(d.resection, truth)
    clean = data_snooping(CAM, *synthetic(ATTITUDES["kappa100"], seed=12)[1:])
    assert clean.rejected == [] and clean.clean


def test_ransac_names_the_wrong_point_deterministically():
    truth, xy, ground = _with_blunder(point=2, delta=(0.4, -0.3))
    r = ransac_resection(CAM, xy, ground)
    assert r.outliers == ["3"] and r.exhaustive and r.trials <= 220
    assert r.residual_norms[2] > 0.4 and np.all(np.delete(r.residual_norms, 2) < 0.05)
    assert within_3_sigma(r.resection, truth)
    # sampled (not exhaustive): the same seed gives the same answer
    a = ransac_resection(CAM, xy, ground, max_trials=40, seed=4)
    b = ransac_resection(CAM, xy, ground, max_trials=40, seed=4)
    assert not a.exhaustive and a.outliers == b.outliers == ["3"] and a.best_sample == b.best_sample


def test_ransac_with_two_blunders_and_with_the_dlt():
    truth, xy, ground = synthetic(ATTITUDES["oblique"], relief=300.0, seed=13)
    xy[1] += [0.0, 0.5]
    xy[7] += [-0.3, 0.0]
    r = ransac_resection(CAM, xy, ground)
    assert r.outliers == ["2", "8"]
    r = ransac_resection(None, xy, ground, method="dlt", threshold=0.05, max_trials=300, seed=1)
    assert r.outliers == ["2", "8"] and r.resection.redundancy == 2 * 10 - 11
    with pytest.raises(InsufficientControlError, match="at least 7"):
        ransac_resection(None, xy[:6], ground[:6], method="dlt")


def test_ransac_without_consensus():
    truth, xy, ground = synthetic(ATTITUDES["vertical"], n=(2, 2), seed=14)
    xy = xy + np.random.default_rng(0).normal(0, 2.0, xy.shape)  # nothing agrees
    with pytest.raises(GeometryError, match="no consensus"):
        ransac_resection(CAM, xy, ground, threshold=0.001)


# --------------------------------------------------------------------------- comparison


def test_compare_orientation():
    truth, xy, ground = synthetic(ATTITUDES["kappa180"], seed=15)
    other = Photo(CAM, -1.01, 2.0, -179.98, 1000.3, 2000.0, 1599.6, unit="deg")
    c = compare_orientation(other, truth, check_points=ground)
    assert np.allclose(c.angle_difference_deg, [-0.01, 0.0, 0.52], atol=1e-9)  # wrapped across +-180
    assert np.allclose(c.centre_difference, [0.3, 0, -0.4]) and np.isclose(c.centre_distance, 0.5)
    cam = (CAM.x0, CAM.y0, CAM.f)
    ref = project(cam, truth_vector(other), ground) - project(cam, truth_vector(truth), ground)
    assert np.allclose(c.image_difference, ref) and np.isclose(c.image_max, np.hypot(*ref.T).max())
    same = compare_orientation(truth, truth, check_points=ground)
    assert same.centre_distance == 0 and same.image_max == 0 and same.rotation_angle_deg < 1e-6
    r = space_resection(CAM, xy, ground)
    assert compare_orientation(r, truth).rotation_angle_deg < 0.01
    with pytest.raises(InputError, match="must be a Photo"):
        compare_orientation("photo", truth)


# --------------------------------------------------------------------------- a published example

# Mikhail, Bethel & McGlone, "Introduction to Modern Photogrammetry" (Wiley 2001): the sample data
# (f = 152.222 mm, 5 GCPs) and the least-squares solution printed by
# github.com/jeffwalton/photogrammetry-resection, single_photo_resection.ipynb (resection_leastsq_Dfun.py,
# scipy.optimize.leastsq with the analytical Jacobian): -0.006507481065393404, -0.008521803480548321,
# -1.5753221236972152, 914260.4218628866, 575441.8355519054, 839.1304372813759 and the sum of squared
# residuals 0.0007511048789732501 mm^2 -- here to 12 decimals in the angles and a micrometre in the centre.
MBM_EXPECTED = [
    "-0.006507481065",
    "-0.008521803481",
    "-1.575322123697",
    "914260.421863",
    "575441.835552",
    "839.130437281",
]
MBM_SSR = "0.00075110487897"


def test_published_resection_example_to_its_printed_digits():
    project_ = load_project(data_path("resection_example.json"))
    ids = list(project_.control)
    xy = np.array([project_.points[i]["1"] for i in ids])
    ground = np.array([project_.control[i] for i in ids])
    r = space_resection(project_.photos["1"].camera, xy, ground, ids=ids)
    assert mismatches(r.parameters, MBM_EXPECTED) == []
    assert mismatches([np.sum(r.residuals**2)], [MBM_SSR]) == []
    # the file states the same solution; the file's approximate orientation as a start gives it too
    expected = json.loads(data_path("resection_example.json").read_text())["expected"]
    assert np.allclose(
        r.parameters, [expected[k] for k in ("omega", "phi", "kappa", "X0", "Y0", "Z0")], rtol=0, atol=1e-7
    )
    g = space_resection(project_.photos["1"].camera, xy, ground, initial=project_.photos["1"])
    assert np.allclose(g.parameters, r.parameters, atol=1e-8)
    assert r.redundancy == 4 and np.isclose(r.sigma0, np.sqrt(float(MBM_SSR) / 4), rtol=1e-6)
