import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import rotation_closed_form

from photolib.dlt import dlt_from_orientation
from photolib.dlt_resection import decompose_dlt
from photolib.errors import InputError
from photolib.orientation import Camera, Photo
from photolib.rotation import R1, R2, R3, angles_from_matrix, rotation_matrix

# The slides' printed matrices (lecture 5, Examples 1 and 2), 4 decimals.
M1_SLIDE = [[0.9930, 0.1080, -0.0483], [-0.1061, 0.9935, 0.0403], [0.0523, -0.0349, 0.9980]]
M2_SLIDE = [[0.9960, 0.0839, -0.0297], [-0.0819, 0.9946, 0.0637], [0.0349, -0.0610, 0.9975]]


def test_slide_matrices_to_printed_digits():
    assert np.array_equal(np.round(rotation_matrix(2, 3, 6.1, unit="deg"), 4), M1_SLIDE)
    assert np.array_equal(np.round(rotation_matrix(3.5, 2, 4.7, unit="deg"), 4), M2_SLIDE)


angles = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(angles, st.floats(-1.5, 1.5), angles)
def test_against_closed_form_and_orthonormal(w, p, k):
    M = rotation_matrix(w, p, k, unit="rad")
    assert np.allclose(M, rotation_closed_form(w, p, k), atol=1e-14)
    assert np.allclose(M @ M.T, np.eye(3), atol=1e-14)
    assert np.isclose(np.linalg.det(M), 1.0)
    back = angles_from_matrix(M, "rad")
    assert np.allclose(rotation_matrix(*back, unit="rad"), M, atol=1e-12)


def test_degrees_and_radians_agree_and_broadcast():
    a = np.array([[1.0, 2.0], [3.0, 4.0]])
    Md = rotation_matrix(a, 2 * a, 3 * a, unit="deg")
    Mr = rotation_matrix(np.radians(a), np.radians(2 * a), np.radians(3 * a), unit="rad")
    assert Md.shape == (2, 2, 3, 3)
    assert np.allclose(Md, Mr)
    assert np.allclose(R3(30, "deg") @ R2(20, "deg") @ R1(10, "deg"), rotation_matrix(10, 20, 30, unit="deg"))


@pytest.mark.parametrize("unit", ["degrees", "", None, "grad"])
def test_unit_must_be_explicit(unit):
    with pytest.raises(InputError, match="'deg' or 'rad'"):
        rotation_matrix(1, 2, 3, unit=unit)


def test_nan_angle_rejected():
    with pytest.raises(InputError, match="finite"):
        rotation_matrix(np.nan, 0, 0, unit="rad")


# --------------------------------------------------------------------------- angles_from_matrix at every attitude (issue 11)


def _from_quaternion(q):
    """The rotation matrix of a (not necessarily normalized) quaternion (w, x, y, z): any rotation at all."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _assert_rebuilds(M, unit):
    w, p, k = angles_from_matrix(M, unit)
    half, quarter = (180.0, 90.0) if unit == "deg" else (np.pi, np.pi / 2)
    assert -half <= w < half and -half <= k < half, (w, k)
    assert -quarter <= p <= quarter
    assert np.abs(rotation_matrix(w, p, k, unit=unit) - M).max() < 1e-12
    return w, p, k


quaternions = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 1e-3)
degrees = st.floats(-180, 180)


@settings(max_examples=200, deadline=None)
@given(quaternions, st.sampled_from(["deg", "rad"]))
def test_any_rotation_rebuilds_to_1e_12(q, unit):
    M = _from_quaternion(q)
    assert np.allclose(M @ M.T, np.eye(3), atol=1e-14) and np.isclose(np.linalg.det(M), 1.0)
    _assert_rebuilds(M, unit)


@settings(max_examples=200, deadline=None)
@given(degrees, st.sampled_from([90.0, -90.0]), st.floats(0, 1e-9), degrees, st.sampled_from(["deg", "rad"]))
def test_near_the_poles_rebuilds_to_1e_12(w, pole, off, k, unit):
    phi = pole - np.sign(pole) * off  # within 1e-9 deg of phi = +-90 deg, exactly at it included
    M = rotation_matrix(w, phi, k, unit="deg")
    _, p, _ = _assert_rebuilds(M, unit)
    assert abs(p - (phi if unit == "deg" else np.radians(phi))) < 1e-12


@settings(max_examples=100, deadline=None)
@given(degrees, st.sampled_from([90.0, -90.0]), degrees, quaternions, st.floats(0, 1e-10))
def test_perturbed_pole_matrices_rebuild(w, pole, k, axis, angle):
    """A pole attitude turned by a tiny rotation about any axis (not built from omega-phi-kappa)."""
    q = np.asarray(axis, float) / np.linalg.norm(axis)
    small = _from_quaternion([np.cos(np.radians(angle) / 2), *(np.sin(np.radians(angle) / 2) * q[1:])])
    _assert_rebuilds(small @ rotation_matrix(w, pole, k, unit="deg"), "deg")


@pytest.mark.parametrize("unit", ["deg", "rad"])
def test_gimbal_convention_omega_zero_at_the_pole(unit):
    # phi = +90 deg: only kappa + omega is defined; phi = -90 deg: only kappa - omega
    w, p, k = angles_from_matrix(rotation_matrix(20, 90, 10, unit="deg"), unit)
    assert (w, p) == (0.0, 90.0 if unit == "deg" else np.pi / 2)
    assert k == pytest.approx(30.0 if unit == "deg" else np.radians(30), abs=1e-12)
    w, p, k = angles_from_matrix(rotation_matrix(20, -90, 10, unit="deg"), unit)
    assert w == 0.0 and k == pytest.approx(-10.0 if unit == "deg" else np.radians(-10), abs=1e-12)
    # a horizontal camera looking along +X: omega = 0, phi = 90, kappa as given
    w, p, k = angles_from_matrix(rotation_matrix(0, np.pi / 2, -1.0, unit="rad"), "rad")
    assert (w, p) == (0.0, np.pi / 2) and k == pytest.approx(-1.0, abs=1e-15)


@pytest.mark.parametrize("unit, half", [("deg", 180.0), ("rad", np.pi)])
def test_kappa_and_omega_never_plus_180(unit, half):
    for angles in [(0, 0, 180), (180, 0, 0), (180, 0, 180), (-180, 0, -180), (180, 30, 180)]:
        w, p, k = angles_from_matrix(rotation_matrix(*angles, unit="deg"), unit)
        assert -half <= w < half and -half <= k < half, (angles, w, k)
    assert angles_from_matrix(rotation_matrix(0, 0, 180, unit="deg"), unit)[2] == -half
    # just below +180 stays there
    k = angles_from_matrix(rotation_matrix(0, 0, 179.999, unit="deg"), "deg")[2]
    assert k == pytest.approx(179.999, abs=1e-9)


def test_arrays_and_scalars():
    w, p, k = angles_from_matrix(rotation_matrix([10.0, 20.0, 0.0], [30.0, 90.0, -90.0], 180.0, unit="deg"), "deg")
    assert w.shape == p.shape == k.shape == (3,)
    assert np.allclose(w, [10, 0, 0]) and np.allclose(p, [30, 90, -90]) and np.allclose(k, [-180, -160, 180 - 360])
    one = angles_from_matrix(np.eye(3), "deg")
    assert all(np.ndim(a) == 0 for a in one) and [float(a) for a in one] == [0.0, 0.0, 0.0]
    with pytest.raises(InputError, match=r"shape \(\.\.\., 3, 3\)"):
        angles_from_matrix(np.eye(2), "deg")


@pytest.mark.parametrize("phi", [90.0, -90.0, 90 - 1e-9, -90 + 1e-7, 89.99999])
def test_dlt_decomposition_attitude_at_the_pole(phi):
    photo = Photo(Camera(0.008, -0.012, 152.14), 20, phi, 10, 1114, 862, 1600, unit="deg")
    d = decompose_dlt(dlt_from_orientation(photo))
    assert np.abs(d.M - photo.M).max() < 1e-12
    assert np.abs(d.photo().M - d.M).max() < 1e-12  # the angles rebuild the attitude
