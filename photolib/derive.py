"""Symbolic derivation of the collinearity and lens-distortion models and code generation (build time only).

SymPy writes down the collinearity equations of lecture 5,

    F = x0 - f * (m11 dX + m12 dY + m13 dZ) / q
    G = y0 - f * (m21 dX + m22 dY + m23 dZ) / q,   q = m31 dX + m32 dY + m33 dZ,

with dX = X - X0 etc., differentiates them with respect to the ground point
(X, Y, Z) -- the Taylor linearisation used by space intersection -- and with respect
to the exterior orientation (omega, phi, kappa, X0, Y0, Z0), needed by space
resection.  After common-subexpression elimination the expressions are printed as
plain, vectorised NumPy code into ``photolib/_generated/collinearity.py``.

The lens-distortion models of :mod:`photolib.distortion` (OpenCV's normalised-image form:
x right, y down, x = X/Z, y = Y/Z in the camera frame) are written down the same way,

    Brown-Conrady  x_d = x R + 2 p1 x y + p2 (r^2 + 2 x^2),   y_d = y R + p1 (r^2 + 2 y^2) + 2 p2 x y,
                   R = 1 + k1 r^2 + k2 r^4 + k3 r^6   (rational: R = that / (1 + k4 r^2 + k5 r^4 + k6 r^6))
    fisheye        (x_d, y_d) = (theta_d / r) (x, y),  theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8),
                   theta = atan r
    radial scale   (x_d, y_d) = s(r) (x, y) for a tabulated s (the calibration report's distortion curve),

and differentiated with respect to the normalised coordinates (x, y) -- the 2 x 2 Jacobian of
the Newton inverse (undistortion) and of the precision propagation -- and along a ray
(dr_d / dr, where the model folds back).  They go into ``photolib/_generated/distortion.py``.

Usage::

    python -m photolib.derive --write   # regenerate both modules
    python -m photolib.derive --check   # exit 1 if either committed module is out of date

The runtime package never imports this module (nor SymPy).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

__all__ = [
    "symbols",
    "rotation_matrix_symbolic",
    "collinearity_expressions",
    "ground_partials",
    "eop_partials",
    "textbook_ground_partials",
    "textbook_form_difference",
    "generate_source",
    "GENERATED_PATH",
    "distortion_expressions",
    "distortion_partials",
    "radial_profile",
    "radial_scale_partials",
    "generate_distortion_source",
    "DISTORTION_PATH",
    "generated_files",
]

GENERATED_PATH = Path(__file__).resolve().parent / "_generated" / "collinearity.py"
DISTORTION_PATH = Path(__file__).resolve().parent / "_generated" / "distortion.py"

# Ground point, perspective centre, angles, interior orientation, rotation elements.
X, Y, Z = sp.symbols("X Y Z", real=True)
X0, Y0, Z0 = sp.symbols("X0 Y0 Z0", real=True)
omega, phi, kappa = sp.symbols("omega phi kappa", real=True)
x0, y0, f = sp.symbols("x0 y0 f", real=True)
m = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"m{i + 1}{j + 1}", real=True))


def symbols() -> dict[str, sp.Symbol]:
    """All symbols of the model, as a dict name -> SymPy symbol."""
    out = {s.name: s for s in (X, Y, Z, X0, Y0, Z0, omega, phi, kappa, x0, y0, f)}
    out.update({s.name: s for s in m})
    return out


def rotation_matrix_symbolic(w: sp.Expr = omega, p: sp.Expr = phi, k: sp.Expr = kappa) -> sp.Matrix:
    """M = R3(kappa) R2(phi) R1(omega) as a SymPy matrix (angles in radians)."""
    R1 = sp.Matrix([[1, 0, 0], [0, sp.cos(w), sp.sin(w)], [0, -sp.sin(w), sp.cos(w)]])
    R2 = sp.Matrix([[sp.cos(p), 0, -sp.sin(p)], [0, 1, 0], [sp.sin(p), 0, sp.cos(p)]])
    R3 = sp.Matrix([[sp.cos(k), sp.sin(k), 0], [-sp.sin(k), sp.cos(k), 0], [0, 0, 1]])
    return R3 * R2 * R1


def collinearity_expressions(M: sp.Matrix = m) -> tuple[sp.Expr, sp.Expr]:
    """The collinearity functions (F, G) for a rotation matrix ``M`` (symbols by default)."""
    d = sp.Matrix([X - X0, Y - Y0, Z - Z0])
    u, v, q = (M * d)[0], (M * d)[1], (M * d)[2]
    return x0 - f * u / q, y0 - f * v / q


def ground_partials() -> tuple[sp.Expr, sp.Expr, sp.Matrix]:
    """Jacobian of (F, G) with respect to (X, Y, Z), general rotation elements m_ij.

    Returns
    -------
    F, G : sympy.Expr
    J : sympy.Matrix, shape (2, 3)
    """
    F, G = collinearity_expressions(m)
    J = sp.Matrix([F, G]).jacobian([X, Y, Z])
    return F, G, J


def eop_partials() -> tuple[sp.Expr, sp.Expr, sp.Matrix]:
    """Jacobian of (F, G) with respect to (omega, phi, kappa, X0, Y0, Z0).

    Returns
    -------
    F, G : sympy.Expr
    J : sympy.Matrix, shape (2, 6)
    """
    F, G = collinearity_expressions(rotation_matrix_symbolic())
    J = sp.Matrix([F, G]).jacobian([omega, phi, kappa, X0, Y0, Z0])
    return F, G, J


def textbook_ground_partials() -> sp.Matrix:
    """The lecture's simplified partials, e.g. dF/dX = (-m31 (x - x0) - f m11) / q.

    Here (x, y) are the collinearity values F, G at the current estimate.
    """
    F, G = collinearity_expressions(m)
    q = (m * sp.Matrix([X - X0, Y - Y0, Z - Z0]))[2]
    rows = []
    for value, centre, i in ((F, x0, 0), (G, y0, 1)):
        rows.append([(-m[2, j] * (value - centre) - f * m[i, j]) / q for j in range(3)])
    return sp.Matrix(rows)


def textbook_form_difference() -> sp.Matrix:
    """Symbolic difference between the derived and the textbook ground partials.

    Returns
    -------
    sympy.Matrix, shape (2, 3)
        Simplifies to zeros when the textbook form is right.
    """
    _, _, J = ground_partials()
    return (J - textbook_ground_partials()).applyfunc(sp.simplify)


class _FastNumPyPrinter(NumPyPrinter):
    """NumPy printer that writes integer powers as products/quotients.

    SymPy's printer renders ``q**-2`` as ``q**(-2.0)``, a float power several times
    slower in NumPy than ``1/q**2``.
    """

    def _print_Pow(self, expr: sp.Expr, rational: bool = False) -> str:
        base, exp = expr.as_base_exp()
        if exp.is_Integer and exp.is_negative:
            pos = -int(exp)
            b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Pow"])
            return f"1/{b}" if pos == 1 else f"1/{b}**{pos}"
        if exp.is_Integer and exp.is_positive:
            b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Pow"])
            return f"{b}**{int(exp)}"
        if exp == sp.Rational(1, 2):
            return f"numpy.sqrt({self._print(base)})"
        return super()._print_Pow(expr, rational=rational)


_HEADER = '''\
# This file is GENERATED by photolib/derive.py from the symbolic collinearity model.
# Do not edit it by hand: change photolib/derive.py and regenerate with
#
#     python -m photolib.derive --write
#
# (a test runs `python -m photolib.derive --check` and fails when this file is out of date).
# Generated with SymPy {sympy_version}.
"""Collinearity equations and their Jacobians, generated by SymPy (see photolib/derive.py).

All functions are plain NumPy and broadcast over their arguments: pass arrays of
ground points and scalars (or broadcastable arrays) for the orientation.  Units:
ground and perspective centre in m, principal point and focal length in mm, angles
in radians; the outputs x, y are image coordinates in mm and the partials are in
mm/m (ground, perspective centre) or mm/rad (angles).
"""

import numpy

__all__ = {names!r}
'''


def _function_source(
    name: str, args: list[sp.Symbol], outputs: dict[str, sp.Expr], doc: str, printer: NumPyPrinter
) -> str:
    replacements, reduced = sp.cse(list(outputs.values()), symbols=sp.numbered_symbols("_t"), optimizations="basic")
    lines = [f"def {name}({', '.join(a.name for a in args)}):", f'    """{doc}"""']
    for sym, expr in replacements:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    out_names = list(outputs)
    for key, expr in zip(out_names, reduced):
        lines.append(f"    {key} = {printer.doprint(expr)}")
    lines.append(f"    return {', '.join(out_names)}")
    return "\n".join(lines) + "\n"


def generate_source() -> str:
    """The full text of ``photolib/_generated/collinearity.py``.

    Deterministic for a given SymPy version: no timestamps, fixed symbol names.
    """
    printer = _FastNumPyPrinter({"fully_qualified_modules": True, "inline": True, "allow_unknown_functions": False})
    mvals = list(m)
    ground_args = [X, Y, Z, X0, Y0, Z0, *mvals, x0, y0, f]
    eop_args = [X, Y, Z, X0, Y0, Z0, omega, phi, kappa, x0, y0, f]

    F, G, Jg = ground_partials()
    Fe, Ge, Je = eop_partials()
    functions = []
    functions.append(
        (
            "collinearity_xy",
            _function_source(
                "collinearity_xy",
                ground_args,
                {"x": F, "y": G},
                "Collinearity equations F, G: image coordinates (mm) of ground points (m).",
                printer,
            ),
        )
    )
    gout = {"x": F, "y": G}
    for i, fn in enumerate(("x", "y")):
        for j, var in enumerate(("X", "Y", "Z")):
            gout[f"d{fn}_d{var}"] = Jg[i, j]
    functions.append(
        (
            "collinearity_ground_jacobian",
            _function_source(
                "collinearity_ground_jacobian",
                ground_args,
                gout,
                "F, G and their partials with respect to the ground point (X, Y, Z), mm/m.",
                printer,
            ),
        )
    )
    eout = {"x": Fe, "y": Ge}
    for i, fn in enumerate(("x", "y")):
        for j, var in enumerate(("omega", "phi", "kappa", "X0", "Y0", "Z0")):
            eout[f"d{fn}_d{var}"] = Je[i, j]
    functions.append(
        (
            "collinearity_eop_jacobian",
            _function_source(
                "collinearity_eop_jacobian",
                eop_args,
                eout,
                "F, G and their partials with respect to (omega, phi, kappa) in mm/rad and (X0, Y0, Z0) in mm/m.",
                printer,
            ),
        )
    )

    names = [n for n, _ in functions]
    text = _HEADER.format(sympy_version=sp.__version__, names=names)
    for _, src in functions:
        text += "\n\n" + src
    return text


# --------------------------------------------------------------------------- lens distortion

# Normalised image coordinates (OpenCV's form: x right, y down, divided by the depth), their radius,
# the distortion coefficients, and the radial scale s(r) of a tabulated model with q = s'(r) / r.
xn, yn = sp.symbols("x y", real=True)
rn = sp.Symbol("r", positive=True)
k1, k2, k3, k4, k5, k6 = sp.symbols("k1:7", real=True)
p1, p2 = sp.symbols("p1 p2", real=True)
s_scale, q_scale = sp.symbols("s q", real=True)

#: The generated models: their coefficients, in the order of the generated functions' arguments.
DISTORTION_COEFFICIENTS = {
    "brown": (k1, k2, k3, p1, p2),
    "rational": (k1, k2, k3, k4, k5, k6, p1, p2),
    "fisheye": (k1, k2, k3, k4),
}


def _radial_factor(model: str, r2: sp.Expr) -> sp.Expr:
    """The radial factor R(r^2) of the Brown-Conrady and rational models (Horner form)."""
    num = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
    if model == "brown":
        return num
    return num / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)))


def _fisheye_scale(r: sp.Expr) -> sp.Expr:
    """theta_d / r of OpenCV's fisheye (equidistant) model, theta = atan(r)."""
    t = sp.atan(r)
    t2 = t**2
    return t * (1 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4)))) / r


def distortion_expressions(model: str) -> tuple[sp.Expr, sp.Expr]:
    """The distorted normalised coordinates (x_d, y_d) of a model as SymPy expressions in x, y.

    Parameters
    ----------
    model : {"brown", "rational", "fisheye"}
        Brown-Conrady (k1, k2, k3, p1, p2), OpenCV's rational model (k1..k6, p1, p2) or OpenCV's
        fisheye model (k1..k4); the formulas of the OpenCV documentation (calib3d, fisheye).

    Returns
    -------
    x_d, y_d : sympy.Expr
        For the fisheye model in terms of x, y and the radius symbol r = sqrt(x^2 + y^2).
    """
    if model == "fisheye":
        scale = _fisheye_scale(rn)
        return xn * scale, yn * scale
    r2 = xn**2 + yn**2
    R = _radial_factor(model, r2)
    return (
        xn * R + 2 * p1 * xn * yn + p2 * (r2 + 2 * xn**2),
        yn * R + p1 * (r2 + 2 * yn**2) + 2 * p2 * xn * yn,
    )


def radial_scale_partials() -> sp.Matrix:
    """Jacobian of (x_d, y_d) = s(r) (x, y), r = sqrt(x^2 + y^2), for any radial scale function s.

    Returns
    -------
    sympy.Matrix, shape (2, 2)
        In terms of s = s(r) and q = s'(r) / r: ``[[s + q x^2, q x y], [q x y, s + q y^2]]``.
    """
    S = sp.Function("S")
    rho = sp.sqrt(xn**2 + yn**2)
    J = sp.Matrix([xn * S(rho), yn * S(rho)]).jacobian([xn, yn])
    J = J.subs(rho, rn).doit()
    return J.subs(sp.Derivative(S(rn), rn), q_scale * rn).subs(S(rn), s_scale).applyfunc(sp.expand)


def distortion_partials(model: str) -> sp.Matrix:
    """The 2 x 2 Jacobian d(x_d, y_d) / d(x, y) of a model (see :func:`distortion_expressions`).

    The fisheye model's is written with its radial scale S = theta_d / r and Q = S'(r) / r
    (from :func:`radial_scale_partials`), in terms of x, y and r.
    """
    if model == "fisheye":
        S = _fisheye_scale(rn)
        Q = sp.diff(S, rn) / rn
        return radial_scale_partials().subs({s_scale: S, q_scale: Q})
    return sp.Matrix(distortion_expressions(model)).jacobian([xn, yn])


def radial_profile(model: str) -> tuple[sp.Expr, sp.Expr]:
    """The distorted radius r_d(r) along a ray (tangential terms left out) and dr_d / dr.

    The model folds back where dr_d / dr first reaches 0: beyond that radius two ideal points
    share one distorted position, and the inverse is not unique.
    """
    rd = rn * (_fisheye_scale(rn) if model == "fisheye" else _radial_factor(model, rn**2))
    return rd, sp.diff(rd, rn)


_DISTORTION_HEADER = '''\
# This file is GENERATED by photolib/derive.py from the symbolic lens-distortion models.
# Do not edit it by hand: change photolib/derive.py and regenerate with
#
#     python -m photolib.derive --write
#
# (a test runs `python -m photolib.derive --check` and fails when this file is out of date).
# Generated with SymPy {sympy_version}.
"""Lens-distortion models and their Jacobians, generated by SymPy (see photolib/derive.py).

All functions are plain NumPy and broadcast over their arguments: pass arrays of normalised
image coordinates (OpenCV's form: x right, y down, x = X/Z, y = Y/Z in the camera frame,
unitless) and scalars for the coefficients.  ``*_distort`` gives the distorted normalised
coordinates (x_d, y_d), ``*_jacobian`` them and the partials d(x_d, y_d)/d(x, y), ``*_radial``
the distorted radius along a ray and its derivative (tangential terms left out).  The fisheye
functions take the radius r = sqrt(x^2 + y^2) too, which the caller keeps away from 0;
``radial_scale_*`` take the value s of a tabulated radial scale and q = s'(r) / r.
"""

import numpy

__all__ = {names!r}
'''


def _partials_outputs(x_d: sp.Expr, y_d: sp.Expr, J: sp.Matrix) -> dict[str, sp.Expr]:
    out = {"xd": x_d, "yd": y_d}
    for i, fn in enumerate(("xd", "yd")):
        for j, var in enumerate(("x", "y")):
            out[f"d{fn}_d{var}"] = J[i, j]
    return out


def _distortion_functions(printer: NumPyPrinter) -> list[tuple[str, str]]:
    """(name, source) of every generated distortion function."""
    functions = []
    for model, coefs in DISTORTION_COEFFICIENTS.items():
        args = [xn, yn, *([rn] if model == "fisheye" else []), *coefs]
        x_d, y_d = distortion_expressions(model)
        rd, drd = radial_profile(model)
        radial_coefs = [c for c in coefs if c not in (p1, p2)]
        specs = (
            (f"{model}_distort", args, {"xd": x_d, "yd": y_d}, "distorted normalised coordinates (x_d, y_d)"),
            (
                f"{model}_jacobian",
                args,
                _partials_outputs(x_d, y_d, distortion_partials(model)),
                "(x_d, y_d) and the partials d(x_d, y_d)/d(x, y)",
            ),
            (f"{model}_radial", [rn, *radial_coefs], {"rd": rd, "drd_dr": drd}, "r_d(r) along a ray and dr_d/dr"),
        )
        for name, a, outputs, what in specs:
            doc = f"{model.capitalize()} model: {what}."
            functions.append((name, _function_source(name, a, outputs, doc, printer)))
    J = radial_scale_partials()
    outputs = _partials_outputs(s_scale * xn, s_scale * yn, J)
    doc = "Radial scale (x_d, y_d) = s (x, y) and its partials, given s(r) and q = s'(r)/r."
    functions.append(
        (
            "radial_scale_jacobian",
            _function_source("radial_scale_jacobian", [xn, yn, s_scale, q_scale], outputs, doc, printer),
        )
    )
    return functions


def generate_distortion_source() -> str:
    """The full text of ``photolib/_generated/distortion.py``; deterministic for a given SymPy version."""
    printer = _FastNumPyPrinter({"fully_qualified_modules": True, "inline": True, "allow_unknown_functions": False})
    functions = _distortion_functions(printer)
    text = _DISTORTION_HEADER.format(sympy_version=sp.__version__, names=[n for n, _ in functions])
    for _, src in functions:
        text += "\n\n" + src
    return text


def generated_files() -> list[tuple[Path, Callable[[], str]]]:
    """The generated modules and the functions that write their text (read at call time, so a test can swap a path)."""
    return [(GENERATED_PATH, generate_source), (DISTORTION_PATH, generate_distortion_source)]


def _rel(path: Path) -> str:
    """``photolib/_generated/NAME.py`` (the path as the messages give it)."""
    return f"photolib/_generated/{path.name}"


def main(argv: list[str] | None = None) -> int:
    """Command line: ``--write`` regenerates, ``--check`` verifies the committed files."""
    parser = argparse.ArgumentParser(prog="python -m photolib.derive", description=__doc__.split("\n")[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument(
        "--write",
        action="store_true",
        help="regenerate photolib/_generated/collinearity.py and photolib/_generated/distortion.py",
    )
    group.add_argument(
        "--check", action="store_true", help="exit with status 1 if a committed file differs from a fresh generation"
    )
    group.add_argument("--print", action="store_true", help="print the generated sources to stdout")
    args = parser.parse_args(argv)
    sources = [(path, make()) for path, make in generated_files()]
    if args.print:
        sys.stdout.write("\n".join(source for _, source in sources))
        return 0
    if args.write:
        for path, source in sources:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(source, encoding="utf-8")
            print(f"wrote {path.name} ({len(source.splitlines())} lines)")
        return 0
    stale = [path for path, source in sources if (path.read_text(encoding="utf-8") if path.exists() else "") != source]
    for path in stale:
        print(f"{_rel(path)} is out of date: run  python -m photolib.derive --write", file=sys.stderr)
    if stale:
        return 1
    print(", ".join(_rel(path) for path, _ in sources) + " are up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
