import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from reference import project, rotation_closed_form

from photolib import derive
from photolib._generated import collinearity as gen
from photolib._generated import distortion as gen_distortion
from photolib.collinearity import eop_jacobian, ground_jacobian
from photolib.orientation import Camera, Photo


def test_generated_file_is_up_to_date():
    assert derive.main(["--check"]) == 0


def test_check_detects_a_hand_edit(tmp_path, monkeypatch):
    edited = tmp_path / "collinearity.py"
    edited.write_text(derive.GENERATED_PATH.read_text().replace("return x, y", "return y, x", 1))
    monkeypatch.setattr(derive, "GENERATED_PATH", edited)
    assert derive.main(["--check"]) == 1


def test_check_detects_a_stale_distortion_file(tmp_path, monkeypatch, capsys):
    edited = tmp_path / "distortion.py"
    edited.write_text(derive.DISTORTION_PATH.read_text().replace("return xd, yd", "return yd, xd", 1))
    monkeypatch.setattr(derive, "DISTORTION_PATH", edited)
    assert derive.main(["--check"]) == 1
    assert "photolib/_generated/distortion.py is out of date" in capsys.readouterr().err
    edited.unlink()  # a missing file is stale too
    assert derive.main(["--check"]) == 1


def test_write_regenerates_both_files(tmp_path, monkeypatch):
    monkeypatch.setattr(derive, "GENERATED_PATH", tmp_path / "collinearity.py")
    monkeypatch.setattr(derive, "DISTORTION_PATH", tmp_path / "distortion.py")
    assert derive.main(["--write"]) == 0
    assert (tmp_path / "distortion.py").read_text() == derive.DISTORTION_PATH.read_text()
    assert derive.main(["--check"]) == 0


def test_distortion_generation_is_deterministic_and_marked():
    a, b = derive.generate_distortion_source(), derive.generate_distortion_source()
    assert a == b
    header = derive.GENERATED_PATH.read_text().splitlines()[1:7]
    assert a.splitlines()[1:7] == header  # the same header as the collinearity file
    assert "GENERATED" in a.splitlines()[0] and "**(-" not in a


def test_radial_scale_partials_are_the_textbook_form():
    x, y, s, q = derive.xn, derive.yn, derive.s_scale, derive.q_scale
    expected = sp.Matrix([[s + q * x**2, q * x * y], [q * x * y, s + q * y**2]])
    assert (derive.radial_scale_partials() - expected).applyfunc(sp.simplify) == sp.zeros(2, 2)


@pytest.mark.parametrize("model", ["brown", "rational", "fisheye"])
def test_generated_distortion_equals_the_symbolic_model(model):
    rng = np.random.default_rng(3)
    coefs = derive.DISTORTION_COEFFICIENTS[model]
    values = rng.uniform(-0.1, 0.1, len(coefs))
    x, y = rng.uniform(-1, 1, 200), rng.uniform(-1, 1, 200)
    r = np.hypot(x, y)
    args = [derive.xn, derive.yn, *([derive.rn] if model == "fisheye" else []), *coefs]
    inputs = [x, y, *([r] if model == "fisheye" else []), *values]
    J = derive.distortion_partials(model)
    if model == "fisheye":  # J as SymPy derives it from x_d(x, y) directly, r = sqrt(x^2 + y^2)
        direct = sp.Matrix(derive.distortion_expressions(model)).subs(derive.rn, sp.sqrt(derive.xn**2 + derive.yn**2))
        diff = direct.jacobian([derive.xn, derive.yn]).subs(sp.sqrt(derive.xn**2 + derive.yn**2), derive.rn) - J
        assert np.abs(np.array(sp.lambdify(args, diff)(*inputs), dtype=float)).max() < 1e-13
    ref = sp.lambdify(args, [*derive.distortion_expressions(model), *J])(*inputs)
    got = getattr(gen_distortion, f"{model}_jacobian")(*inputs)
    for a, b in zip(got, ref):
        assert np.allclose(a, b, rtol=1e-13, atol=1e-14)


def test_lens_modules_do_not_import_sympy():
    code = "import sys, photolib.lenses; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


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
