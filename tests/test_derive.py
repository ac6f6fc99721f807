import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from reference import project, rotation_closed_form

from photolib import derive
from photolib._generated import collinearity as gen
from photolib.collinearity import eop_jacobian, ground_jacobian
from photolib.orientation import Camera, Photo


def test_generated_file_is_up_to_date():
    assert derive.main(["--check"]) == 0


def test_check_detects_a_hand_edit(tmp_path, monkeypatch):
    edited = tmp_path / "collinearity.py"
    edited.write_text(derive.GENERATED_PATH.read_text().replace("return x, y", "return y, x", 1))
    monkeypatch.setattr(derive, "GENERATED_PATH", edited)
    assert derive.main(["--check"]) == 1


def test_generation_is_deterministic_and_marked():
    a, b = derive.generate_source(), derive.generate_source()
    assert a == b
    assert "GENERATED" in a.splitlines()[0]
    assert "python -m photolib.derive --write" in a
    assert "**(-" not in a and "**(-1.0)" not in a  # SymPy's slow float powers were rewritten


def test_symbolic_partials_equal_textbook_form():
    diff = derive.textbook_form_difference()
    assert diff == sp.zeros(2, 3)


def test_symbolic_rotation_matches_slides():
    M = derive.rotation_matrix_symbolic()
    vals = {derive.omega: sp.rad(2), derive.phi: sp.rad(3), derive.kappa: sp.rad(sp.Rational(61, 10))}
    M1 = np.array(M.subs(vals).evalf(), dtype=float)
    assert np.allclose(M1, rotation_closed_form(*np.radians([2, 3, 6.1])), atol=1e-15)


def test_runtime_does_not_import_sympy():
    code = (
        "import sys, photolib, photolib.cli, photolib.collinearity, photolib.intersection, photolib.dlt;"
        "print('sympy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def _random_case(rng):
    cam = Camera(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(80, 310))
    ang = rng.uniform(-0.3, 0.3, 3)
    C = np.array([rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(800, 3000)])
    photo = Photo(cam, *ang, *C, unit="rad")
    pts = np.column_stack(
        [rng.uniform(-600, 600, 50) + C[0], rng.uniform(-600, 600, 50) + C[1], rng.uniform(0, 300, 50)]
    )
    return cam, ang, C, photo, pts


@pytest.mark.parametrize("seed", range(5))
def test_generated_ground_partials_match_textbook_numerically(seed):
    cam, ang, C, photo, pts = _random_case(np.random.default_rng(seed))
    xy, J = ground_jacobian(photo, pts)
    M = rotation_closed_form(*ang)
    q = (pts - C) @ M[2]
    for i, (val, centre) in enumerate(((xy[:, 0], cam.x0), (xy[:, 1], cam.y0))):
        for j in range(3):
            textbook = (-M[2, j] * (val - centre) - cam.f * M[i, j]) / q
            assert np.allclose(J[:, i, j], textbook, rtol=1e-12, atol=1e-15)
    assert np.allclose(xy, project((cam.x0, cam.y0, cam.f), (*ang, *C), pts), atol=1e-10)


@pytest.mark.parametrize("seed", range(5))
def test_partials_agree_with_central_differences(seed):
    cam, ang, C, photo, pts = _random_case(np.random.default_rng(100 + seed))
    c = (cam.x0, cam.y0, cam.f)
    eo = np.concatenate([ang, C])
    _, Jg = ground_jacobian(photo, pts)
    _, Je = eop_jacobian(photo, pts)
    for j in range(3):
        h = np.zeros(3)
        h[j] = 1e-3
        fd = (project(c, eo, pts + h) - project(c, eo, pts - h)) / 2e-3
        assert np.allclose(Jg[:, :, j], fd, rtol=1e-6, atol=1e-9)
    for j in range(6):
        h = np.zeros(6)
        h[j] = 1e-6 if j < 3 else 1e-3
        fd = (project(c, eo + h, pts) - project(c, eo - h, pts)) / (2 * h[j])
        assert np.allclose(Je[:, :, j], fd, rtol=1e-6, atol=1e-8)


def test_chunked_evaluation_equals_direct():
    cam, ang, C, photo, _ = _random_case(np.random.default_rng(7))
    rng = np.random.default_rng(8)
    pts = np.column_stack(
        [rng.uniform(-500, 500, 10000) + C[0], rng.uniform(-500, 500, 10000) + C[1], rng.uniform(0, 200, 10000)]
    )
    xy, J = ground_jacobian(photo, pts)
    args = (photo.X0, photo.Y0, photo.Z0, *photo.M.ravel(), cam.x0, cam.y0, cam.f)
    direct = gen.collinearity_ground_jacobian(pts[:, 0], pts[:, 1], pts[:, 2], *args)
    assert np.array_equal(xy[:, 0], direct[0]) and np.array_equal(J[:, 1, 2], direct[7])
