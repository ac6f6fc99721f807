"""The least-squares iteration of the space resection, free of gimbal lock, and its statistics.

The six parameters are omega, phi, kappa (rad) of M = R3(kappa) R2(phi) R1(omega) and the perspective
centre X0, Y0, Z0 (m). The partial derivatives of the omega-phi-kappa angles degenerate at
phi = +-90 deg (a camera looking along +-X): there d(omega) and d(kappa) turn the camera about the
same axis, the normal matrix in the angles is singular, and near it the iteration fails. So
:func:`gauss_newton` linearises with respect to a *small rotation* instead,

    M(theta) = M R(theta),   R(theta) = exp([theta]x) ~ I + [theta]x   (theta in rad, ground axes),

whose partials exist at every attitude. With u = M (X - C) and the ground partials g = d(x, y)/dX
of a GCP (the generated code of :mod:`photolib.collinearity`), du/dtheta = -M [X - C]x, so

    d(x, y)/dtheta = -g [X - C]x   (row by row: (X - C) x g),    d(x, y)/dC = -g.

The corrections are solved for (theta, dC). Where the angles are a good chart of the rotations
(cos phi >= :data:`ANGLE_CHART_COS`), they are applied as the lecture's angle increments
d(omega, phi, kappa) = T^-1 theta (:func:`angle_rates`: M(a + da) ~ M R(T da)), so the iteration is the
textbook Gauss-Newton in the angles (the same steps and numbers); nearer the poles the rotation
itself is applied, M <- M R(theta), and the angles are read off with
:func:`~photolib.rotation.angles_from_matrix`. The covariance of the angles is propagated from
that of theta with T^-1 (:func:`resection_statistics`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .adjustment import SINGULAR_RATIO, adjustment_statistics, hadamard_ratio
from .collinearity import collinearity, depth, ground_jacobian
from .errors import BehindCameraError, ConvergenceError, SingularSystemError
from .orientation import Camera, Photo
from .rotation import POLE_COS, angles_from_matrix, rotation_matrix

__all__ = [
    "ANGLE_CHART_COS",
    "wrap_angles",
    "photo_from_parameters",
    "angle_rates",
    "angle_rates_inverse",
    "small_rotation",
    "rotation_design_matrix",
    "ResectionStep",
    "resection_cost",
    "gauss_newton",
    "resection_statistics",
]

#: The iteration adds angle increments while cos phi >= this (|phi| <= 60 deg) and turns M by the
#: small rotation nearer the poles phi = +-90 deg, where the angles are a poor chart.
ANGLE_CHART_COS = 0.5


# ----------------------------------------------------------------------------- the six parameters


def wrap_angles(a: npt.ArrayLike) -> np.ndarray:
    """Angle(s) in [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def photo_from_parameters(camera: Camera, p: Sequence[float], name: str = "photo") -> Photo:
    """A :class:`Photo` from the six parameters omega, phi, kappa (rad), X0, Y0, Z0 (m)."""
    return Photo(camera, p[0], p[1], p[2], p[3], p[4], p[5], unit="rad", name=name)


def angle_rates(omega: float, phi: float) -> np.ndarray:
    """T with M(omega + d omega, phi + d phi, kappa + d kappa) ~ M R(T (d omega, d phi, d kappa)).

    The columns are the axes the three angles turn about, in the frame of ``R(theta)``:
    T = -[e1, R1(omega)^T e2, (R2(phi) R1(omega))^T e3]; det T = -cos phi (singular at the poles).
    kappa does not enter.

    Examples
    --------
    >>> print(angle_rates(0.0, 0.0) + 0.0)
    [[-1.  0.  0.]
     [ 0. -1.  0.]
     [ 0.  0. -1.]]
    """
    cw, sw, cp, sp = np.cos(omega), np.sin(omega), np.cos(phi), np.sin(phi)
    return -np.array([[1.0, 0.0, sp], [0.0, cw, -cp * sw], [0.0, sw, cp * cw]])


def angle_rates_inverse(omega: float, phi: float) -> np.ndarray:
    """T^-1 of :func:`angle_rates`: the angle increments of a small rotation, d(omega, phi, kappa) = T^-1 theta.

    The omega and kappa rows grow like 1 / cos phi; at the pole (cos phi below
    :data:`~photolib.rotation.POLE_COS`, where :func:`~photolib.rotation.angles_from_matrix` puts
    omega = 0) they are NaN: there a small rotation changes omega and kappa by undefined amounts.
    The phi row, (0, -cos omega, -sin omega), exists everywhere.
    """
    cw, sw, cp, sp = np.cos(omega), np.sin(omega), np.cos(phi), np.sin(phi)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_cp = np.nan if abs(cp) < POLE_COS else 1.0 / cp
    return -np.array([[1.0, sp * sw * inv_cp, -sp * cw * inv_cp], [0.0, cw, sw], [0.0, -sw * inv_cp, cw * inv_cp]])


def small_rotation(theta: npt.ArrayLike) -> np.ndarray:
    """R(theta) = exp([theta]x), the rotation by |theta| rad about theta (Rodrigues' formula), shape (3, 3).

    Examples
    --------
    >>> print(np.round(small_rotation([0.0, 0.0, np.pi / 2]), 12) + 0.0)
    [[ 0. -1.  0.]
     [ 1.  0.  0.]
     [ 0.  0.  1.]]
    """
    t = np.asarray(theta, dtype=float)
    angle = float(np.linalg.norm(t))
    K = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])
    if angle < 1e-8:  # series: exact to rounding for such angles
        return np.eye(3) + K + K @ K / 2
    return np.eye(3) + np.sin(angle) / angle * K + (1 - np.cos(angle)) / angle**2 * (K @ K)


def rotation_design_matrix(photo: Photo, ground: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F, G of the GCPs and their partials with respect to a small rotation theta and the centre.

    Parameters
    ----------
    photo : Photo
    ground : ndarray, shape (N, 3)
        Checked ground coordinates, m.

    Returns
    -------
    F : ndarray, shape (2N,)
        x1, y1, x2, ... (mm).
    A : ndarray, shape (2N, 6)
        d(x, y)/d(theta_X, theta_Y, theta_Z) = (X - C) x g (mm/rad) and d(x, y)/d(X0, Y0, Z0) = -g (mm/m),
        with g the ground partials; theta as in M(theta) = M R(theta) (module docstring).
    """
    F, g = ground_jacobian(photo, ground, check=False)
    d = (ground - photo.centre)[:, None, :]
    A = np.concatenate([np.cross(d, g), -g], axis=-1)
    return F.ravel(), A.reshape(-1, 6)


# ----------------------------------------------------------------------------- the iteration


@dataclass
class ResectionStep:
    """One Gauss-Newton iteration of :func:`~photolib.resection.space_resection`.

    Attributes
    ----------
    iteration : int
    previous : ndarray, shape (6,)
        Estimate the equations were linearised at (omega, phi, kappa rad; X0, Y0, Z0 m).
    A : ndarray, shape (2N, 6)
        d(x, y)/d(omega, phi, kappa, X0, Y0, Z0) there (mm/rad, mm/m), rows x1, y1, x2, ...;
        with ``increment == "rotation"`` the first three columns are d(x, y)/d(theta).
    l : ndarray, shape (2N,)
        Misclosures observed - computed there, mm.
    correction : ndarray, shape (6,)
        (A^T P A)^-1 A^T P l: d(omega, phi, kappa) or theta (rad), then d(X0, Y0, Z0) (m).
    step_scale : float
        1, or the fraction of the correction applied after step halving (a full step increased
        the sum of squared residuals or put GCPs behind the camera).
    estimate : ndarray, shape (6,)
        The new parameters: previous + step_scale * correction ("angles"), or the angles of
        M R(step_scale * theta) with the centre moved by step_scale * d(X0, Y0, Z0) ("rotation").
    cost : float
        v^T P v at ``estimate``, mm^2.
    increment : str
        "angles" (the lecture's angle increments) or "rotation" (a small rotation of M, used near
        phi = +-90 deg; see :mod:`photolib.resection_lsq`).
    """

    iteration: int
    previous: np.ndarray
    A: np.ndarray
    l: np.ndarray
    correction: np.ndarray
    step_scale: float
    estimate: np.ndarray
    cost: float
    increment: str = "angles"


def resection_cost(photo: Photo, ground: np.ndarray, obs: np.ndarray, pw: np.ndarray) -> float:
    """v^T P v of the flattened image coordinates ``obs`` under ``photo``, mm^2."""
    v = collinearity(photo, ground, check=False).ravel() - obs
    return float(v @ (pw * v))


def _require_in_front(photo: Photo, ground: np.ndarray, ids: Sequence[str]) -> None:
    behind = depth(photo, ground) >= 0
    if np.any(behind):
        bad = [ids[i] for i in np.flatnonzero(behind)]
        raise BehindCameraError(
            f"the initial values put GCP(s) {', '.join(bad)} behind the camera; "
            "give better initial values (e.g. Z0 above the ground, the right kappa)"
        )


def _correction(
    photo: Photo, ground: np.ndarray, obs: np.ndarray, pw: np.ndarray, it: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """Design matrix A, misclosures l, the correction (A^T P A)^-1 A^T P l at ``photo``, and how to apply it.

    Solved for the small rotation (regular at every attitude); where the angles are a good chart the
    correction and A are expressed in the angles (:func:`angle_rates`).
    """
    F, A = rotation_design_matrix(photo, ground)
    l = obs - F
    N = A.T @ (A * pw[:, None])
    if hadamard_ratio(N) < SINGULAR_RATIO:
        raise SingularSystemError(
            f"in iteration {it} the normal matrix of the resection is singular: the GCPs do not fix the "
            "orientation (collinear points, points on the 'danger cylinder', or an iteration that wandered "
            "off from poor initial values); add GCPs elsewhere in the photo or give better initial values"
        )
    d = np.linalg.solve(N, A.T @ (pw * l))
    if abs(np.cos(photo.phi)) < ANGLE_CHART_COS:
        return A, l, d, "rotation"
    A[:, :3] = A[:, :3] @ angle_rates(photo.omega, photo.phi)
    d[:3] = angle_rates_inverse(photo.omega, photo.phi) @ d[:3]
    return A, l, d, "angles"


def _applied(p: np.ndarray, dp: np.ndarray, scale: float, increment: str) -> np.ndarray:
    """The parameters after ``scale`` times the correction ``dp``, applied as ``increment`` says."""
    if increment == "angles":
        return p + scale * dp
    M = rotation_matrix(p[0], p[1], p[2], unit="rad") @ small_rotation(scale * dp[:3])
    return np.concatenate([np.array(angles_from_matrix(M, "rad"), dtype=float), p[3:] + scale * dp[3:]])


def _damped_step(
    camera: Camera,
    ground: np.ndarray,
    obs: np.ndarray,
    pw: np.ndarray,
    p: np.ndarray,
    dp: np.ndarray,
    increment: str,
    cost: float,
    *,
    small: bool,
    max_halvings: int,
    it: int,
) -> tuple[float, np.ndarray, Photo, float]:
    """The largest fraction 1, 1/2, 1/4, ... of ``dp`` that keeps the GCPs in front and does not raise v^T P v.

    A correction below the thresholds (``small``) needs only to keep the GCPs in front. Returns
    (fraction, new parameters, new photo, new cost); raises when no fraction helps.
    """
    scale, reason = 1.0, ""
    for _ in range(int(max_halvings) + 1):
        cand = _applied(p, dp, scale, increment)
        cphoto = photo_from_parameters(camera, cand)
        if np.any(depth(cphoto, ground) >= 0):
            reason = "puts GCPs behind the camera"
        else:
            cost_c = resection_cost(cphoto, ground, obs, pw)
            if small or cost_c <= cost * (1 + 1e-8) + 1e-16:
                return scale, cand, cphoto, cost_c
            reason = f"increases the sum of squared residuals ({cost:.3g} -> {cost_c:.3g} mm^2)"
        scale /= 2
    exc = BehindCameraError if "behind" in reason else ConvergenceError
    part = f"even 1/{2 ** int(max_halvings)} of the correction" if max_halvings else "the correction"
    raise exc(
        f"the resection diverges: in iteration {it} {part} {reason}; "
        "check the GCPs for blunders or give better initial values"
    )


def gauss_newton(
    camera: Camera,
    xy: np.ndarray,
    ground: np.ndarray,
    p0: npt.ArrayLike,
    pw: np.ndarray,
    *,
    tol: float,
    tol_angle: float,
    max_iter: int,
    max_halvings: int,
    ids: Sequence[str],
    keep: bool = True,
) -> tuple[np.ndarray, list[ResectionStep], int]:
    """Iterate the linearised collinearity equations of the GCPs from ``p0`` (free of gimbal lock).

    Parameters
    ----------
    camera : Camera
    xy : ndarray, shape (N, 2)
        Checked image coordinates, mm.
    ground : ndarray, shape (N, 3)
        Checked ground coordinates, m.
    p0 : array_like, shape (6,)
        Initial omega, phi, kappa (rad), X0, Y0, Z0 (m).
    pw : ndarray, shape (2N,)
        Weights of x1, y1, x2, ...
    tol, tol_angle, max_iter, max_halvings
        As in :func:`~photolib.resection.space_resection` (``tol_angle`` bounds the angle increments,
        or |theta| where the small rotation is applied).
    ids : sequence of str
        GCP ids (for the messages).
    keep : bool
        Keep every :class:`ResectionStep`.

    Returns
    -------
    p : ndarray, shape (6,)
    steps : list of ResectionStep
    iterations : int

    Raises
    ------
    BehindCameraError, SingularSystemError, ConvergenceError
    """
    obs = xy.ravel()
    p = np.array(p0, dtype=float)
    photo = photo_from_parameters(camera, p)
    _require_in_front(photo, ground, ids)
    cost = resection_cost(photo, ground, obs, pw)
    steps = []
    for it in range(1, int(max_iter) + 1):
        A, l, dp, increment = _correction(photo, ground, obs, pw, it)
        small = bool(np.all(np.abs(dp[:3]) < tol_angle) and np.all(np.abs(dp[3:]) < tol))
        scale, cand, cphoto, cost_c = _damped_step(
            camera, ground, obs, pw, p, dp, increment, cost, small=small, max_halvings=max_halvings, it=it
        )
        if keep:
            steps.append(ResectionStep(it, p.copy(), A, l, dp, scale, cand.copy(), cost_c, increment))
        p, photo, cost = cand, cphoto, cost_c
        if small:  # a full correction below the thresholds (a halved one does not count)
            return p, steps, it
    raise ConvergenceError(
        f"the resection did not converge within {max_iter} iterations (last correction "
        f"{np.abs(dp[:3]).max():.2g} rad, {np.abs(dp[3:]).max():.2g} m); "
        "check the GCPs or raise max_iter"
    )


# ----------------------------------------------------------------------------- statistics


def resection_statistics(
    camera: Camera,
    xy: np.ndarray,
    ground: np.ndarray,
    p: np.ndarray,
    pw: np.ndarray,
    sigma0_prior: float,
    alpha: float,
    ids: Sequence[str],
) -> dict:
    """The :class:`~photolib.adjustment.AdjustmentStatistics` fields of the resection at its solution ``p``.

    Residuals, sigma0, redundancy numbers and w-tests, shaped (N, 2) per GCP where
    :class:`~photolib.resection.SpaceResection` says so; ``suspect`` is (GCP id, "x" or "y", w) or None.
    The adjustment is evaluated in the small rotation theta (regular at every attitude:
    ``rotation_covariance``, the 6 x 6 covariance of theta and the centre); the cofactor and covariance
    of omega, phi, kappa are propagated from it with T^-1 (:func:`angle_rates_inverse`). At the pole
    (phi = +-90 deg to rounding, where omega is 0 by convention) the omega and kappa rows and columns
    are NaN; near it they grow like 1 / cos phi (omega and kappa are then nearly inseparable).
    """
    n = len(xy)
    F, A = rotation_design_matrix(photo_from_parameters(camera, p), ground)
    v = F - xy.ravel()
    Qr = np.linalg.inv(A.T @ (A * pw[:, None]))
    r = 2 * n - 6
    qvv = 1.0 / pw - np.einsum("ki,ij,kj->k", A, Qr, A)
    st = adjustment_statistics(v[None], pw, Qr[None], qvv[None], r, sigma0_prior, alpha)
    J = np.eye(6)
    J[:3, :3] = angle_rates_inverse(p[0], p[1])
    cov = J @ st.covariance[0] @ J.T
    k, w = int(st.suspect[0]), st.w[0]
    return dict(
        residuals=v.reshape(n, 2),
        redundancy=r,
        sigma0=float(st.sigma0[0]),
        sigma0_prior=float(sigma0_prior),
        cofactor=J @ Qr @ J.T,
        covariance=cov,
        sigma=np.sqrt(np.diag(cov)),
        redundancy_numbers=st.redundancy_numbers[0].reshape(n, 2),
        w=w.reshape(n, 2),
        w_critical=st.w_critical,
        suspect=None if k < 0 else (ids[k // 2], "xy"[k % 2], float(w[k])),
        rotation_covariance=st.covariance[0],
    )
