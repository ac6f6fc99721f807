import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import rotation_closed_form

from photolib.errors import InputError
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
