"""Rotation matrices of the exterior orientation (lecture 5, conventions slide).

The lecture uses the sequential omega-phi-kappa rotation

    M = R3(kappa) @ R2(phi) @ R1(omega)

with

    R1(w) = [[1, 0, 0], [0, cos w, sin w], [0, -sin w, cos w]]
    R2(p) = [[cos p, 0, -sin p], [0, 1, 0], [sin p, 0, cos p]]
    R3(k) = [[cos k, sin k, 0], [-sin k, cos k, 0], [0, 0, 1]]

``M`` turns a ground vector (X - X0, Y - Y0, Z - Z0) into the image frame; its
inverse ``R = M.T`` turns an image vector (x - x0, y - y0, -f) into the ground
frame (used by inverse collinearity).  The lecture's printed M1 for
omega = 2 deg, phi = 3 deg, kappa = 6.1 deg pins this convention.

Angles are never guessed: every function takes ``unit="deg"`` or ``unit="rad"``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .errors import InputError

__all__ = [
    "ANGLE_UNITS",
    "angle_unit",
    "to_radians",
    "R1",
    "R2",
    "R3",
    "rotation_matrix",
    "angles_from_matrix",
    "POLE_COS",
    "ORTHONORMAL_TOL",
    "check_rotation_matrix",
]

#: The angle units every function here takes explicitly.
ANGLE_UNITS = ("deg", "rad")

#: :func:`angles_from_matrix` takes a rotation as gimbal-locked (phi = +-90 deg, omega = 0) when
#: cos phi is below this (phi within about 6e-13 deg of the pole; floating-point level).
POLE_COS = 1e-14

#: :func:`angles_from_matrix` refuses a matrix M with max |M M^T - I| above this: not a rotation.
#: A rotation matrix printed with 4 decimals (as the lecture's slides do) stays below it.
ORTHONORMAL_TOL = 1e-3


def angle_unit(unit: object, *, what: str | None = None) -> str:
    """Return ``unit`` if it is ``"deg"`` or ``"rad"``, else raise :class:`~photolib.errors.InputError`.

    Parameters
    ----------
    unit : object
        The unit as given.
    what : str, optional
        Where it came from (e.g. ``"photo '1'"``), put before the message.

    Examples
    --------
    >>> angle_unit("grad", what="photo '1'")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: photo '1': angle unit must be 'deg' or 'rad', got 'grad'
    """
    if not isinstance(unit, str) or unit not in ANGLE_UNITS:
        raise InputError(f"{what + ': ' if what else ''}angle unit must be 'deg' or 'rad', got {unit!r}")
    return unit


def to_radians(angle: npt.ArrayLike, unit: str) -> np.ndarray:
    """Convert an angle (scalar or array) given in ``unit`` to radians.

    Parameters
    ----------
    angle : float or array_like
        Angle(s) in ``unit``.
    unit : {"deg", "rad"}
        Unit of ``angle``.

    Returns
    -------
    ndarray
        The angle(s) in radians, float64.

    Examples
    --------
    >>> float(to_radians(180, "deg"))
    3.141592653589793
    """
    angle_unit(unit)
    a = np.asarray(angle, dtype=float)
    if not np.all(np.isfinite(a)):
        raise InputError("rotation angles must be finite numbers (got NaN or infinity)")
    return np.deg2rad(a) if unit == "deg" else a


def _stack(rows: list) -> np.ndarray:
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def _trig(angle: npt.ArrayLike, unit: str) -> tuple[np.ndarray, ...]:
    """cos, sin, one and zero of the angle(s), the entries of an elementary rotation."""
    a = to_radians(angle, unit)
    return np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)


def R1(omega: npt.ArrayLike, unit: str) -> np.ndarray:
    """Primary rotation R1(omega) about the x axis, shape ``(..., 3, 3)``.

    Parameters
    ----------
    omega : float or array_like
        Rotation angle in ``unit``.
    unit : {"deg", "rad"}
        Unit of ``omega``.
    """
    c, s, o, z = _trig(omega, unit)
    return _stack([[o, z, z], [z, c, s], [z, -s, c]])


def R2(phi: npt.ArrayLike, unit: str) -> np.ndarray:
    """Secondary rotation R2(phi) about the once-rotated y axis, shape ``(..., 3, 3)``.

    Parameters
    ----------
    phi : float or array_like
        Rotation angle in ``unit``.
    unit : {"deg", "rad"}
        Unit of ``phi``.
    """
    c, s, o, z = _trig(phi, unit)
    return _stack([[c, z, -s], [z, o, z], [s, z, c]])


def R3(kappa: npt.ArrayLike, unit: str) -> np.ndarray:
    """Tertiary rotation R3(kappa) about the twice-rotated z axis, shape ``(..., 3, 3)``.

    Parameters
    ----------
    kappa : float or array_like
        Rotation angle in ``unit``.
    unit : {"deg", "rad"}
        Unit of ``kappa``.
    """
    c, s, o, z = _trig(kappa, unit)
    return _stack([[c, s, z], [-s, c, z], [z, z, o]])


def rotation_matrix(omega: npt.ArrayLike, phi: npt.ArrayLike, kappa: npt.ArrayLike, unit: str) -> np.ndarray:
    """Rotation matrix M = R3(kappa) R2(phi) R1(omega) of the lecture.

    Parameters
    ----------
    omega, phi, kappa : float or array_like
        Sequential rotation angles in ``unit`` (arrays broadcast together).
    unit : {"deg", "rad"}
        Unit of the angles; required, so that degrees are never taken for radians.

    Returns
    -------
    M : ndarray, shape ``(..., 3, 3)``
        Object-to-image rotation. Its transpose ``R = M.T`` maps image vectors to
        the ground frame.

    Examples
    --------
    >>> M1 = rotation_matrix(2, 3, 6.1, unit="deg")
    >>> print(np.array2string(M1, precision=4, suppress_small=True))
    [[ 0.993   0.108  -0.0483]
     [-0.1061  0.9935  0.0403]
     [ 0.0523 -0.0349  0.998 ]]
    """
    w, p, k = np.broadcast_arrays(*(to_radians(a, unit) for a in (omega, phi, kappa)))
    return R3(k, "rad") @ R2(p, "rad") @ R1(w, "rad")


def _half_open(angle: np.ndarray, half_turn: float) -> np.ndarray:
    """``angle`` in [-half_turn, half_turn] moved into [-half_turn, half_turn) (+half_turn becomes -half_turn)."""
    return np.where(angle >= half_turn, angle - 2 * half_turn, angle) + 0.0  # + 0.0: no -0.0


def check_rotation_matrix(M: npt.ArrayLike) -> np.ndarray:
    """``M`` as a float array of rotation matrices, shape ``(..., 3, 3)``, or raise :class:`~photolib.errors.InputError`.

    A rotation matrix is finite, orthonormal (max |M M^T - I| <= :data:`ORTHONORMAL_TOL`) and has
    det M = +1 (not a reflection). The message gives the orthogonality error and the determinant
    of the first matrix that is none.

    Examples
    --------
    >>> check_rotation_matrix(np.diag([1.0, 1.0, -1.0]))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: not a rotation matrix: det M = -1 (a reflection; a rotation has det +1), max |M M^T - I| = 0 (at most 0.001 for a rotation); ...
    """
    try:
        M = np.asarray(M, dtype=float)
    except (TypeError, ValueError):
        raise InputError("a rotation matrix must be an array of numbers, shape (..., 3, 3)") from None
    if M.ndim < 2 or M.shape[-2:] != (3, 3):
        raise InputError(f"a rotation matrix must have shape (..., 3, 3), got {M.shape}")
    finite = np.isfinite(M).all(axis=(-2, -1))
    if not finite.all():
        at = _which(~finite)
        raise InputError(f"not a rotation matrix{at}: it holds NaN or infinite entries")
    with np.errstate(all="ignore"):
        error = np.abs(M @ np.swapaxes(M, -1, -2) - np.eye(3)).max(axis=(-2, -1))
        det = np.linalg.det(M)
    bad = ~(error <= ORTHONORMAL_TOL) | ~(det > 0)
    if bad.any():
        i = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
        e, d = float(error[i]), float(det[i])
        kind = f"det M = {d:.6g} (a reflection; a rotation has det +1)" if d < 0 else f"det M = {d:.6g}"
        raise InputError(
            f"not a rotation matrix{_which(bad)}: {kind}, max |M M^T - I| = {e:.3g} "
            f"(at most {ORTHONORMAL_TOL:g} for a rotation); give an orthonormal matrix with det +1, e.g. "
            "rotation_matrix(omega, phi, kappa, unit=...)"
        )
    return M


def _which(bad: np.ndarray) -> str:
    """`` (matrix [i, j])`` for the first True of ``bad`` in a stack of matrices; nothing for one matrix."""
    if bad.ndim == 0:
        return ""
    index = tuple(int(k) for k in np.unravel_index(int(np.argmax(bad)), bad.shape))
    return f" (matrix {list(index)} of the stack)"


def angles_from_matrix(M: npt.ArrayLike, unit: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Recover (omega, phi, kappa) from M = R3(kappa) R2(phi) R1(omega).

    The third row of M is (sin phi, -sin omega cos phi, cos omega cos phi), so

    - phi = atan2(m31, hypot(m32, m33)), accurate at every attitude (unlike asin near +-90 deg);
    - omega = atan2(-m32, m33);
    - kappa is read off the rest, N = M (R2(phi) R1(omega))^T = R3(kappa), which holds for the
      omega just found even where that omega is poorly determined, so the angles always rebuild M.

    Gimbal lock: at phi = +-90 deg (a camera looking along +-X) only kappa + omega (phi = +90 deg)
    or kappa - omega (phi = -90 deg) is defined. The convention there: when cos phi < :data:`POLE_COS`
    (phi within about 6e-13 deg of +-90 deg, which includes phi = 90 deg given in degrees or
    ``np.pi / 2`` in radians), omega = 0 and the whole rotation about the remaining axis is in kappa.

    Parameters
    ----------
    M : array_like, shape ``(..., 3, 3)``
        Rotation matrix in the lecture's convention (orthonormal, det +1).
    unit : {"deg", "rad"}
        Unit of the returned angles.

    Returns
    -------
    omega, phi, kappa : ndarray
        Angles with omega and kappa in the half-open range [-180 deg, 180 deg) (never +180) and
        -90 deg <= phi <= 90 deg. ``rotation_matrix(omega, phi, kappa, unit)`` gives M back to
        about 1e-15 for any rotation matrix, at the poles too.

    Raises
    ------
    InputError
        ``M`` is not a stack of rotation matrices (:func:`check_rotation_matrix`): another shape,
        NaN or infinite entries, not orthonormal, or a reflection (det M = -1).

    Examples
    --------
    >>> w, p, k = angles_from_matrix(rotation_matrix(2, 3, 6.1, unit="deg"), "deg")
    >>> print(f"{float(w):.6f} {float(p):.6f} {float(k):.6f}")
    2.000000 3.000000 6.100000

    At the pole omega is 0 and kappa takes kappa + omega (phi = +90 deg):

    >>> w, p, k = angles_from_matrix(rotation_matrix(20, 90, 10, unit="deg"), "deg")
    >>> print(f"{float(w):.6f} {float(p):.6f} {float(k):.6f}")
    0.000000 90.000000 30.000000
    >>> float(angles_from_matrix(rotation_matrix(0, 0, 180, unit="deg"), "deg")[2])
    -180.0
    """
    angle_unit(unit)
    M = check_rotation_matrix(M)
    cos_phi = np.hypot(M[..., 2, 1], M[..., 2, 2])
    phi = np.arctan2(M[..., 2, 0], cos_phi)
    omega = np.where(cos_phi < POLE_COS, 0.0, np.arctan2(-M[..., 2, 1], M[..., 2, 2]))
    # kappa from the first row of N = M A^T, A = R2(phi) R1(omega): N[0] = (cos kappa, sin kappa, 0).
    cw, sw, cp, sp = np.cos(omega), np.sin(omega), np.cos(phi), np.sin(phi)
    m0, m1, m2 = M[..., 0, 0], M[..., 0, 1], M[..., 0, 2]
    kappa = np.arctan2(m1 * cw + m2 * sw, m0 * cp + (m1 * sw - m2 * cw) * sp)
    if unit == "deg":
        omega, phi, kappa = np.rad2deg(omega), np.rad2deg(phi), np.rad2deg(kappa)
    half = 180.0 if unit == "deg" else np.pi
    return _half_open(omega, half)[()], phi[()], _half_open(kappa, half)[()]  # [()]: scalars for one matrix
