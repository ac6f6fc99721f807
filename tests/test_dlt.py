import numpy as np
import pytest
from printed import mismatches
from reference import intersect_lsq, project

from photolib.dlt import (
    DltParameters,
    dlt_design_matrix,
    dlt_from_orientation,
    dlt_intersection,
    dlt_projection,
    normalization_2d,
    normalization_3d,
)
from photolib.errors import InputError, ParallelRaysError
from photolib.orientation import Camera, Photo

# Lecture 5, Example 1: the printed solution.
DLT1 = [
    ["0.0930", "0.0101", "-0.0045", "-105.0332"],
    ["-0.00999", "0.0930", "0.0038", "-75.1536"],
    ["-0.000032205", "0.000021446", "-0.00061413", "1"],
]
DLT2 = [
    ["0.0947", "0.0080", "-0.0028", "-188.9681"],
    ["-0.0078", "0.0946", "0.0061", "-79.8529"],
    ["-0.000021819", "0.000038143", "-0.00062364", "1"],
]
A_SLIDE = [
    ["0.0939", "0.0095", "0.0136"],
    ["-0.0083", "0.0919", "0.0354"],
    ["0.0933", "0.0105", "-0.0439"],
    ["-0.0067", "0.0927", "0.0374"],
]
L_SLIDE = ["134.5513", "126.5911", "123.1383", "130.1096"]


def test_example1_dlt_matrices_to_printed_digits(pair):
    P1 = dlt_from_orientation(pair[0]).matrix
    # One slide value is off: L5 of photo 1 is printed -0.00999; the parameters reproduce the
    # collinearity projection exactly (test below) and give -0.009934, i.e. -0.0099 at the
    # 4 decimals of the rest of the row. Every other printed digit is reproduced.
    assert [m[0] for m in mismatches(P1, DLT1)] == [(1, 0)]
    assert round(P1[1, 0], 4) == -0.0099 and round(P1[1, 0], 5) == -0.00993
    assert mismatches(dlt_from_orientation(pair[1]).matrix, DLT2) == []


def test_example1_system_and_solution(pair, lecture_xy):
    params = [dlt_from_orientation(p) for p in pair]
    A, L = dlt_design_matrix(params, lecture_xy[:1])
    assert mismatches(A[0], A_SLIDE) == []
    # L4 = y'' - L8'' = 130.10955 rounds to 130.1095; the slide prints 130.1096, one unit in the
    # last place (a rounded intermediate). The other three entries match to the digit.
    assert [m[0] for m in mismatches(L[0], L_SLIDE)] == [(3,)]
    assert mismatches(L[0], L_SLIDE, slack=1) == []
    r = dlt_intersection(params, lecture_xy[0])
    assert np.array_equal(np.round(r.ground[0]), [1260, 1410, 210])


def test_dlt_projection_equals_collinearity(pair):
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(900, 1700, 200), rng.uniform(900, 1700, 200), rng.uniform(0, 400, 200)])
    for p in pair:
        c = (p.camera.x0, p.camera.y0, p.camera.f)
        eo = (p.omega, p.phi, p.kappa, p.X0, p.Y0, p.Z0)
        assert np.allclose(dlt_projection(dlt_from_orientation(p), pts), project(c, eo, pts), atol=1e-9)
        assert np.allclose(dlt_from_orientation(p).centre, p.centre, atol=1e-6)


def test_points_2_to_8_against_independent_least_squares(pair, lecture_xy):
    r = dlt_intersection(pair, lecture_xy)
    cams = [(p.camera.x0, p.camera.y0, p.camera.f) for p in pair]
    eos = [(p.omega, p.phi, p.kappa, p.X0, p.Y0, p.Z0) for p in pair]
    for k in range(8):
        ref = intersect_lsq(cams, eos, lecture_xy[k], [1300, 1200, 150])
        # The DLT minimises algebraic, not image, residuals: agreement to a few mm here.
        assert np.allclose(r.ground[k], ref, atol=5e-3)


def test_normalised_equals_plain_on_exact_data_and_batches(pair):
    rng = np.random.default_rng(2)
    truth = np.column_stack([rng.uniform(1100, 1600, 50), rng.uniform(900, 1500, 50), rng.uniform(50, 300, 50)])
    xy = np.stack([dlt_projection(dlt_from_orientation(p), truth) for p in pair], axis=1)
    a = dlt_intersection(pair, xy)
    b = dlt_intersection(pair, xy, normalize=True)
    assert np.allclose(a.ground, truth, atol=1e-6) and np.allclose(b.ground, truth, atol=1e-6)
    one = np.array([dlt_intersection(pair, xy[i]).ground[0] for i in range(5)])
    assert np.allclose(one, a.ground[:5], atol=1e-9)


def _three_photo_block(E, N):
    cam = Camera(0.0, 0.0, 152.0)
    photos = [
        Photo(cam, 1, -2, 3, E + 0, N + 0, 1500, unit="deg", name="a"),
        Photo(cam, -1, 1, 2, E + 800, N + 20, 1510, unit="deg", name="b"),
        Photo(cam, 2, 0, -1, E + 400, N + 700, 1490, unit="deg", name="c"),
    ]
    rng = np.random.default_rng(3)
    local = np.column_stack([rng.uniform(100, 700, 40), rng.uniform(100, 600, 40), rng.uniform(0, 200, 40)])
    truth = local + [E, N, 0]
    xy = np.stack([project((0, 0, 152.0), (p.omega, p.phi, p.kappa, p.X0, p.Y0, p.Z0), truth) for p in photos], 1)
    noise = np.random.default_rng(4).normal(0, 0.005, xy.shape)
    return photos, xy, noise, local


def test_normalisation_makes_the_solution_independent_of_the_ground_origin():
    """The plain system weights the equations by the DLT denominators, which depend on where the
    ground origin is; with normalisation, shifting the datum shifts the solution and nothing else."""
    sols = {}
    for E, N in [(0.0, 0.0), (500000.0, 4000000.0)]:
        photos, xy, noise, local = _three_photo_block(E, N)
        exact_plain = dlt_intersection(photos, xy).ground - [E, N, 0]
        exact_norm = dlt_intersection(photos, xy, normalize=True).ground - [E, N, 0]
        assert np.abs(exact_norm - local).max() < 1e-8
        assert np.abs(exact_plain - local).max() < 1e-6
        sols[E] = (
            dlt_intersection(photos, xy + noise).ground - [E, N, 0],
            dlt_intersection(photos, xy + noise, normalize=True).ground - [E, N, 0],
        )
    plain_shift = np.abs(sols[0.0][0] - sols[500000.0][0]).max()
    norm_shift = np.abs(sols[0.0][1] - sols[500000.0][1]).max()
    assert norm_shift < 1e-6
    assert plain_shift > 1e-2


def test_parallel_rays_detected():
    cam = Camera(0, 0, 150)
    photos = [Photo(cam, 0, 0, 0, 0, 0, 1000, unit="deg"), Photo(cam, 0, 0, 0, 0.01, 0, 1000, unit="deg")]
    with pytest.raises(ParallelRaysError, match="parallel"):
        dlt_intersection(photos, [[1.0, 2.0], [1.0, 2.0]])


def test_bad_inputs():
    with pytest.raises(InputError, match="11 numbers"):
        DltParameters(np.ones(10))
    with pytest.raises(InputError, match="at least two"):
        dlt_intersection([DltParameters(np.arange(11.0))], [[1, 2]])
    with pytest.raises(InputError, match="shape"):
        normalization_2d(np.ones((3, 3)))
    with pytest.raises(InputError, match="coinciding"):
        normalization_3d(np.ones((4, 3)))


def test_symmetric_3x3_eigenvalues_match_lapack_also_for_repeated_ones():
    from photolib.adjustment import symmetric_3x3_eigenvalues

    rng = np.random.default_rng(3)
    m = 20000
    Q, _ = np.linalg.qr(rng.normal(size=(m, 3, 3)))
    lam = np.sort(10 ** rng.uniform(-12, 0, (m, 3)), axis=1) * 10 ** rng.uniform(-3, 6, (m, 1))
    lam[:500, 1] = lam[:500, 2]  # the two largest equal
    lam[500:1000, 0] = lam[500:1000, 1]  # the two smallest equal
    lam[1000:1500] = lam[1000:1500, :1]  # all three
    N = Q @ (lam[:, :, None] * np.swapaxes(Q, 1, 2))
    N = (N + np.swapaxes(N, 1, 2)) / 2
    expected = np.linalg.eigvalsh(N)
    got = np.stack(
        symmetric_3x3_eigenvalues(*(N[:, i, j] for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))), 1
    )
    assert np.max(np.abs(got - expected) / expected[:, 2:]) < 1e-12


def test_condition_is_that_of_the_normal_matrix_and_inf_when_singular():
    from photolib import collinearity

    rng = np.random.default_rng(5)
    p1 = Photo(Camera(0.008, -0.012, 152.14), 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    p2 = Photo(Camera(0.008, -0.012, 152.14), -1, 2, 4, 1990, 901, 1605, unit="deg")
    ground = np.column_stack([rng.uniform(1200, 1900, 3000), rng.uniform(600, 1200, 3000), rng.uniform(0, 300, 3000)])
    xy = np.stack([collinearity(p1, ground), collinearity(p2, ground)], axis=1)
    result = dlt_intersection([p1, p2], xy)
    ev = np.linalg.eigvalsh(result.normal_matrix)
    np.testing.assert_allclose(result.condition, ev[:, 2] / ev[:, 0], rtol=1e-10)
    result.matrices[1] = result.matrices[0]  # both photos the same camera and the same observations:
    result.observations[:, 1] = result.observations[:, 0]  # A has rank 2, the system is singular
    assert np.isinf(result.condition).all()
