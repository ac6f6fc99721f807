"""Symbolic derivation of the collinearity model and code generation (build time only).

SymPy writes down the collinearity equations of lecture 5,

    F = x0 - f * (m11 dX + m12 dY + m13 dZ) / q
    G = y0 - f * (m21 dX + m22 dY + m23 dZ) / q,   q = m31 dX + m32 dY + m33 dZ,

with dX = X - X0 etc., differentiates them with respect to the ground point
(X, Y, Z) -- the Taylor linearisation used by space intersection -- and with respect
to the exterior orientation (omega, phi, kappa, X0, Y0, Z0), needed by space
resection.  After common-subexpression elimination the expressions are printed as
plain, vectorised NumPy code into ``photolib/_generated/collinearity.py``.

Usage::

    python -m photolib.derive --write   # regenerate the module
    python -m photolib.derive --check   # exit 1 if the committed module is out of date

The runtime package never imports this module (nor SymPy).
"""

from __future__ import annotations

import argparse
import sys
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
]

GENERATED_PATH = Path(__file__).resolve().parent / "_generated" / "collinearity.py"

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


def main(argv: list[str] | None = None) -> int:
    """Command line: ``--write`` regenerates, ``--check`` verifies the committed file."""
    parser = argparse.ArgumentParser(prog="python -m photolib.derive", description=__doc__.split("\n")[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", action="store_true", help="regenerate photolib/_generated/collinearity.py")
    group.add_argument(
        "--check", action="store_true", help="exit with status 1 if the committed file differs from a fresh generation"
    )
    group.add_argument("--print", action="store_true", help="print the generated source to stdout")
    args = parser.parse_args(argv)
    source = generate_source()
    if args.print:
        sys.stdout.write(source)
        return 0
    if args.write:
        GENERATED_PATH.parent.mkdir(parents=True, exist_ok=True)
        GENERATED_PATH.write_text(source, encoding="utf-8")
        print(f"wrote {GENERATED_PATH.name} ({len(source.splitlines())} lines)")
        return 0
    current = GENERATED_PATH.read_text(encoding="utf-8") if GENERATED_PATH.exists() else ""
    if current != source:
        print(
            "photolib/_generated/collinearity.py is out of date: run  python -m photolib.derive --write",
            file=sys.stderr,
        )
        return 1
    print("photolib/_generated/collinearity.py is up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
