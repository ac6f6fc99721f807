"""Space resection by the collinearity equations: the exterior orientation from ground control points.

Exercise 5, part 3 of the lecture: when the exterior orientation of a photo is unknown but its camera
is calibrated, >= 3 ground control points (GCPs, >= 4 for a check) fix the six parameters
omega, phi, kappa, X0, Y0, Z0. :func:`space_resection` iterates the linearised collinearity equations
(Gauss-Newton, with step halving) from initial values given by a 2D similarity transformation
(vertical-photo assumption, :func:`similarity_initial_values`) or by the DLT
(:func:`dlt_initial_values`), and reports the adjustment's precision: residuals, sigma0, the 6 x 6
covariance, redundancy numbers and Baarda's w-test. With the orientation known, the lecture's
object-space rectification or an orthophoto follows. Wrong GCPs are dealt with in
:mod:`photolib.robust`.

Conventions as in :mod:`photolib.intersection`: residuals v = computed - observed, image coordinates
in mm, ground coordinates in m, angles of M = R3(kappa) R2(phi) R1(omega) in radians internally,
a-priori sigma of an image coordinate 0.005 mm, w-test at alpha = 0.001.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from skimage import transform as sktransform

from ._checks import choice, coordinates, instance_of, positive_int, positive_number, probability
from .adjustment import (
    DEFAULT_SIGMA0_MM,
    SINGULAR_RATIO,
    AdjustmentStatistics,
    adjustment_statistics,
    hadamard_ratio,
    observation_weights,
)
from .collinearity import collinearity, depth, eop_jacobian
from .dlt_resection import DLT_PLANARITY_TOL, DltResection, dlt_resection
from .errors import (
    BehindCameraError,
    ConvergenceError,
    CriticalConfigurationError,
    InputError,
    PhotolibError,
    SingularSystemError,
)
from .gcp import MIN_POINTS, estimate_transform, gcp_arrays, require_not_collinear
from .orientation import Camera, Photo

__all__ = [
    "PARAMETER_NAMES",
    "wrap_angles",
    "photo_from_parameters",
    "ResectionInitialValues",
    "similarity_initial_values",
    "dlt_initial_values",
    "ResectionStep",
    "SpaceResection",
    "gauss_newton",
    "resection_statistics",
    "space_resection",
]

#: The six exterior-orientation parameters, in the order of every vector and matrix here.
PARAMETER_NAMES = ("omega", "phi", "kappa", "X0", "Y0", "Z0")

#: The initial-value methods :func:`space_resection` accepts by name.
INITIAL_METHODS = ("auto", "similarity", "dlt")


# ----------------------------------------------------------------------------- the six parameters


def wrap_angles(a: npt.ArrayLike) -> np.ndarray:
    """Angle(s) in [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def photo_from_parameters(camera: Camera, p: Sequence[float], name: str = "photo") -> Photo:
    """A :class:`Photo` from the six parameters omega, phi, kappa (rad), X0, Y0, Z0 (m)."""
    return Photo(camera, p[0], p[1], p[2], p[3], p[4], p[5], unit="rad", name=name)


# ----------------------------------------------------------------------------- initial values


@dataclass
class ResectionInitialValues:
    """Initial values of the exterior orientation for :func:`space_resection`.

    Attributes
    ----------
    parameters : ndarray, shape (6,)
        omega, phi, kappa (rad), X0, Y0, Z0 (m).
    method : str
        "similarity" or "dlt".
    scale : float
        Similarity only: ground metres per image millimetre (NaN for the DLT).
    residuals : ndarray, shape (N, 2)
        Similarity: transformed - given ground X, Y, m; DLT: projected - observed image x, y, mm.
    dlt : DltResection or None
    """

    parameters: np.ndarray
    method: str
    scale: float
    residuals: np.ndarray
    dlt: DltResection | None = None

    @property
    def angles_deg(self) -> tuple[float, ...]:
        """(omega, phi, kappa) in degrees."""
        return tuple(np.degrees(self.parameters[:3]))

    def photo(self, camera: Camera, name: str = "photo") -> Photo:
        """These values as a :class:`Photo`."""
        return photo_from_parameters(camera, self.parameters, name)


def similarity_initial_values(camera: Camera, xy: npt.ArrayLike, ground: npt.ArrayLike) -> ResectionInitialValues:
    """Initial exterior orientation from a 2D similarity transformation (vertical-photo assumption).

    For a vertical photo (omega = phi = 0) the ground X, Y of a point are its image vector
    (x - x0, y - y0) rotated by kappa, scaled by s = (Z0 - Z)/f and shifted by (X0, Y0). So a 2D
    similarity (conformal) transformation from the image vectors to the GCPs' X, Y
    (:class:`skimage.transform.SimilarityTransform`, least squares) gives kappa (its rotation),
    X0, Y0 (its translation: the nadir point) and Z0 = s f + mean ground height. omega = phi = 0.

    Assumptions: a near-vertical photo (tilt up to some 10-20 deg still converges in practice) and
    moderate relief; at least 2 GCPs not coinciding. Any kappa is handled.

    Parameters
    ----------
    camera : Camera
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.

    Returns
    -------
    ResectionInitialValues

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0, 0, 152.0)
    >>> truth = Photo(cam, 0, 0, 100, 1000, 2000, 1600, unit="deg")
    >>> ground = [[500, 1500, 100], [1500, 1500, 100], [1500, 2500, 100], [500, 2500, 100]]
    >>> iv = similarity_initial_values(cam, collinearity(truth, ground), ground)
    >>> print(np.round(iv.angles_deg, 6), np.round(iv.parameters[3:], 3))
    [  0.   0. 100.] [1000. 2000. 1600.]
    """
    instance_of(camera, Camera, "camera")
    xy = coordinates(xy, 2, "image coordinates", rows=True)
    g = coordinates(ground, 3, "ground coordinates", rows=True)
    if xy.shape[0] != g.shape[0] or xy.shape[0] < 2:
        raise InputError("the similarity needs the same number (>= 2) of image and ground points")
    src = xy - [camera.x0, camera.y0]
    t = estimate_transform(sktransform.SimilarityTransform, src, g[:, :2])
    if t is None or not np.isfinite(t.scale) or t.scale <= 0:
        raise CriticalConfigurationError(
            "the GCPs coincide in the image or on the ground: no similarity "
            "transformation (and no resection) is possible"
        )
    s, kappa = float(t.scale), float(t.rotation)
    X0, Y0 = (float(v) for v in t.translation)
    p = np.array([0.0, 0.0, wrap_angles(kappa), X0, Y0, s * camera.f + float(g[:, 2].mean())])
    return ResectionInitialValues(parameters=p, method="similarity", scale=s, residuals=t(src) - g[:, :2])


def dlt_initial_values(
    xy: npt.ArrayLike,
    ground: npt.ArrayLike,
    *,
    ids: Sequence[object] | None = None,
    planarity_tol: float = DLT_PLANARITY_TOL,
) -> ResectionInitialValues:
    """Initial exterior orientation from the DLT (:func:`dlt_resection` + :func:`decompose_dlt`).

    Both are in :mod:`photolib.dlt_resection`. Needs >= 6 non-coplanar GCPs but no assumption about the attitude (oblique photos, any kappa).
    The interior orientation the DLT implies is not used here (the resection keeps the calibrated camera).

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.
    ids : sequence of str, optional
    planarity_tol : float
        See :func:`~photolib.dlt_resection.dlt_resection`.

    Returns
    -------
    ResectionInitialValues

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> truth = Photo(Camera(0, 0, 152.0), 10, 30, -45, 0, 0, 1500, unit="deg")
    >>> ground = [[-500, -400, 0], [600, -300, 80], [700, 500, 20], [-400, 600, 150],
    ...           [0, 0, 300], [300, 100, 60], [-200, 300, 10]]
    >>> iv = dlt_initial_values(collinearity(truth, ground), ground)
    >>> print(np.round(iv.angles_deg, 4) + 0.0, np.round(iv.parameters[3:], 2) + 0.0)
    [ 10.  30. -45.] [   0.    0. 1500.]
    """
    r = dlt_resection(xy, ground, ids=ids, planarity_tol=planarity_tol)
    d = r.decompose()
    return ResectionInitialValues(
        parameters=np.array([d.omega, d.phi, d.kappa, *d.centre]),
        method="dlt",
        scale=float("nan"),
        residuals=r.residuals,
        dlt=r,
    )


# ----------------------------------------------------------------------------- result


@dataclass
class ResectionStep:
    """One Gauss-Newton iteration of :func:`space_resection`.

    Attributes
    ----------
    iteration : int
    previous : ndarray, shape (6,)
        Estimate the equations were linearised at (omega, phi, kappa rad; X0, Y0, Z0 m).
    A : ndarray, shape (2N, 6)
        d(x, y)/d(omega, phi, kappa, X0, Y0, Z0) there (mm/rad, mm/m), rows x1, y1, x2, ...
    l : ndarray, shape (2N,)
        Misclosures observed - computed there, mm.
    correction : ndarray, shape (6,)
        (A^T P A)^-1 A^T P l.
    step_scale : float
        1, or the fraction of the correction applied after step halving (a full step increased
        the sum of squared residuals or put GCPs behind the camera).
    estimate : ndarray, shape (6,)
        previous + step_scale * correction.
    cost : float
        v^T P v at ``estimate``, mm^2.
    """

    iteration: int
    previous: np.ndarray
    A: np.ndarray
    l: np.ndarray
    correction: np.ndarray
    step_scale: float
    estimate: np.ndarray
    cost: float


def _part(vector: str, part: slice, doc: str, *, degrees: bool = False) -> property:
    """A read-only property: a copy of ``part`` of the attribute ``vector`` (converted to degrees)."""

    def get(self: object) -> np.ndarray:
        a = getattr(self, vector)[part]
        return np.degrees(a) if degrees else a.copy()

    return property(get, doc=doc)


@dataclass
class SpaceResection(AdjustmentStatistics):
    """Result of :func:`space_resection` (collinearity equations, Gauss-Newton).

    Attributes
    ----------
    photo : Photo
        The camera with the adjusted exterior orientation.
    parameters : ndarray, shape (6,)
        omega, phi, kappa (rad, each in [-180, 180) deg), X0, Y0, Z0 (m).
    initial : ndarray, shape (6,)
        Initial values used.
    initial_method : str
        "similarity", "dlt" or "given".
    tried : dict of str -> str
        Every initial-value method tried (``initial="auto"``) and its outcome ("ok" or the error).
    iterations : int
    history : list of ResectionStep
    residuals : ndarray, shape (N, 2)
        v = computed - observed image coordinates, mm.
    redundancy : int
        2N - 6.
    sigma0 : float
        A-posteriori sigma of unit weight sqrt(v^T P v / r), mm (NaN for r = 0).
    sigma0_prior : float
        A-priori sigma of unit weight, mm.
    cofactor : ndarray, shape (6, 6)
        (A^T P A)^-1 (rad and m per mm).
    covariance : ndarray, shape (6, 6)
        sigma0^2 (A^T P A)^-1 (rad^2, rad m, m^2); with r = 0 the a-priori sigma0 is used.
    sigma : ndarray, shape (6,)
        Standard deviations: omega, phi, kappa in rad, X0, Y0, Z0 in m.
    redundancy_numbers : ndarray, shape (N, 2)
        r_i = (Q_vv P)_ii; they sum to the redundancy.
    w : ndarray, shape (N, 2)
        Baarda's w = v_i / (sigma0_prior sqrt(q_vv,ii)); NaN where r_i ~ 0.
    w_critical : float
        Two-sided normal quantile at ``alpha`` (3.29 for 0.001).
    suspect : tuple (str, str, float) or None
        (GCP id, "x" or "y", w) of the largest |w| above the critical value, when r >= 2.
    point_ids : list of str
    weights : ndarray, shape (N, 2)
    """

    photo: Photo
    parameters: np.ndarray
    initial: np.ndarray
    initial_method: str
    tried: dict[str, str]
    iterations: int
    history: list[ResectionStep]
    # residuals ... suspect: from AdjustmentStatistics (documented above)
    point_ids: list[str]
    weights: np.ndarray

    angles_rad = _part("parameters", slice(0, 3), "(omega, phi, kappa), rad, shape (3,).")
    angles_deg = _part("parameters", slice(0, 3), "(omega, phi, kappa), degrees, shape (3,).", degrees=True)
    sigma_angles_rad = _part("sigma", slice(0, 3), "sigma of (omega, phi, kappa), rad, shape (3,).")
    sigma_angles_deg = _part("sigma", slice(0, 3), "sigma of (omega, phi, kappa), degrees, shape (3,).", degrees=True)
    centre = _part("parameters", slice(3, 6), "(X0, Y0, Z0), m, shape (3,).")
    sigma_centre = _part("sigma", slice(3, 6), "sigma of (X0, Y0, Z0), m, shape (3,).")

    @property
    def max_residual(self) -> float:
        """Largest |image residual|, mm."""
        return float(np.abs(self.residuals).max())

    def parameter_table(self, unit: str = "deg") -> list[tuple[str, float, float, str]]:
        """Rows (name, value, sigma, unit) of the six parameters, angles in ``unit`` ("deg" or "rad")."""
        choice(unit, "unit", ("deg", "rad"))
        conv = math.degrees if unit == "deg" else float
        rows = [
            (n, conv(v), conv(s), unit) for n, v, s in zip(PARAMETER_NAMES[:3], self.parameters[:3], self.sigma[:3])
        ]
        rows += [
            (n, float(v), float(s), "m") for n, v, s in zip(PARAMETER_NAMES[3:], self.parameters[3:], self.sigma[3:])
        ]
        return rows


# ----------------------------------------------------------------------------- the iteration


def _cost(photo: Photo, ground: np.ndarray, obs: np.ndarray, pw: np.ndarray) -> float:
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
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Design matrix A, misclosures l and the correction (A^T P A)^-1 A^T P l at ``photo``."""
    F, J = eop_jacobian(photo, ground, check=False)
    A = J.reshape(-1, 6)
    l = obs - F.ravel()
    N = A.T @ (A * pw[:, None])
    if hadamard_ratio(N) < SINGULAR_RATIO:
        raise SingularSystemError(
            f"in iteration {it} the normal matrix of the resection is singular: the GCPs do not fix the "
            "orientation (collinear points, points on the 'danger cylinder', or an iteration that wandered "
            "off from poor initial values); add GCPs elsewhere in the photo or give better initial values"
        )
    return A, l, np.linalg.solve(N, A.T @ (pw * l))


def _damped_step(
    camera: Camera,
    ground: np.ndarray,
    obs: np.ndarray,
    pw: np.ndarray,
    p: np.ndarray,
    dp: np.ndarray,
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
        cand = p + scale * dp
        cphoto = photo_from_parameters(camera, cand)
        if np.any(depth(cphoto, ground) >= 0):
            reason = "puts GCPs behind the camera"
        else:
            cost_c = _cost(cphoto, ground, obs, pw)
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
    """Iterate the linearised collinearity equations of the GCPs from ``p0``.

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
        As in :func:`space_resection`.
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
    cost = _cost(photo, ground, obs, pw)
    steps = []
    for it in range(1, int(max_iter) + 1):
        A, l, dp = _correction(photo, ground, obs, pw, it)
        small = bool(np.all(np.abs(dp[:3]) < tol_angle) and np.all(np.abs(dp[3:]) < tol))
        scale, cand, cphoto, cost_c = _damped_step(
            camera, ground, obs, pw, p, dp, cost, small=small, max_halvings=max_halvings, it=it
        )
        if keep:
            steps.append(
                ResectionStep(
                    iteration=it,
                    previous=p.copy(),
                    A=A,
                    l=l,
                    correction=dp,
                    step_scale=scale,
                    estimate=cand.copy(),
                    cost=cost_c,
                )
            )
        p, photo, cost = cand, cphoto, cost_c
        if small:  # a full correction below the thresholds (a halved one does not count)
            return p, steps, it
    raise ConvergenceError(
        f"the resection did not converge within {max_iter} iterations (last correction "
        f"{np.abs(dp[:3]).max():.2g} rad, {np.abs(dp[3:]).max():.2g} m); "
        "check the GCPs or raise max_iter"
    )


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

    Residuals, sigma0, covariance, redundancy numbers and w-tests, shaped (N, 2) per GCP where
    :class:`SpaceResection` says so; ``suspect`` is (GCP id, "x" or "y", w) or None.
    """
    n = len(xy)
    F, J = eop_jacobian(photo_from_parameters(camera, p), ground, check=False)
    A = J.reshape(-1, 6)
    v = F.ravel() - xy.ravel()
    Q = np.linalg.inv(A.T @ (A * pw[:, None]))
    r = 2 * n - 6
    qvv = 1.0 / pw - np.einsum("ki,ij,kj->k", A, Q, A)
    st = adjustment_statistics(v[None], pw, Q[None], qvv[None], r, sigma0_prior, alpha)
    k, w = int(st.suspect[0]), st.w[0]
    return dict(
        residuals=v.reshape(n, 2),
        redundancy=r,
        sigma0=float(st.sigma0[0]),
        sigma0_prior=float(sigma0_prior),
        cofactor=Q,
        covariance=st.covariance[0],
        sigma=st.sigma[0],
        redundancy_numbers=st.redundancy_numbers[0].reshape(n, 2),
        w=w.reshape(n, 2),
        w_critical=st.w_critical,
        suspect=None if k < 0 else (ids[k // 2], "xy"[k % 2], float(w[k])),
    )


# ----------------------------------------------------------------------------- the resection


def _check_options(tol: float, tol_angle: float, max_iter: int, sigma0_prior: float, alpha: float) -> None:
    positive_number(tol, "tol", unit="m")
    positive_number(tol_angle, "tol_angle", unit="rad")
    positive_int(max_iter, "max_iter")
    positive_number(sigma0_prior, "sigma0_prior", unit="mm")
    probability(alpha, "alpha")


def _given_initial(initial: Photo | npt.ArrayLike) -> np.ndarray:
    if isinstance(initial, Photo):
        return np.array([initial.omega, initial.phi, initial.kappa, *initial.centre])
    p0 = np.asarray(initial, dtype=float).ravel()
    if p0.shape != (6,) or not np.all(np.isfinite(p0)):
        raise InputError("initial values must be 6 finite numbers: omega, phi, kappa (rad), X0, Y0, Z0 (m)")
    return p0


def _initial_candidates(
    camera: Camera,
    xy: np.ndarray,
    g: np.ndarray,
    ids: list[str],
    initial: str | Photo | npt.ArrayLike,
    planarity_tol: float,
) -> tuple[list[tuple[str, np.ndarray]], dict[str, str]]:
    """The starts (method, p0) to iterate from, and what happened to the methods skipped."""
    if not isinstance(initial, str):
        return [("given", _given_initial(initial))], {}
    if initial not in INITIAL_METHODS:
        raise InputError(f"initial must be 'auto', 'similarity', 'dlt', a Photo or 6 numbers, got {initial!r}")
    starts, tried = [], {}
    for m in ["dlt", "similarity"] if initial == "auto" else [initial]:
        if m == "dlt" and initial == "auto" and len(xy) < MIN_POINTS["dlt"]:
            tried["dlt"] = f"skipped: needs {MIN_POINTS['dlt']} GCPs"
            continue
        try:
            iv = (
                dlt_initial_values(xy, g, ids=ids, planarity_tol=planarity_tol)
                if m == "dlt"
                else similarity_initial_values(camera, xy, g)
            )
        except PhotolibError as e:
            if initial != "auto":
                raise
            tried[m] = f"skipped: {e}"
            continue
        starts.append((m, iv.parameters))
    if not starts:
        raise CriticalConfigurationError(
            "no initial values could be computed: " + "; ".join(f"{k}: {v}" for k, v in tried.items())
        )
    return starts, tried


def _best_solution(
    starts: list[tuple[str, np.ndarray]],
    tried: dict[str, str],
    iterate: Callable[[np.ndarray], tuple[np.ndarray, list[ResectionStep], int]],
    cost: Callable[[np.ndarray], float],
) -> tuple[str, np.ndarray, np.ndarray, list[ResectionStep], int]:
    """Iterate from every start; the converged solution with the smallest v^T P v (else the first error)."""
    best, first_error = None, None
    for m, p0 in starts:
        try:
            p, steps, its = iterate(p0)
        except (ConvergenceError, BehindCameraError, SingularSystemError) as e:
            tried[m] = f"{type(e).__name__}: {e}"
            first_error = first_error or e
            continue
        c = cost(p)
        tried[m] = "ok"
        if best is None or c < best[0] * (1 - 1e-9):
            best = (c, m, p0, p, steps, its)
    if best is None:
        raise first_error
    return best[1:]


def space_resection(
    camera: Camera,
    xy: npt.ArrayLike,
    ground: npt.ArrayLike,
    *,
    ids: Sequence[object] | None = None,
    name: str = "photo",
    initial: str | Photo | npt.ArrayLike = "auto",
    weights: npt.ArrayLike | None = None,
    sigma0_prior: float = DEFAULT_SIGMA0_MM,
    tol: float = 1e-5,
    tol_angle: float = 1e-8,
    max_iter: int = 20,
    alpha: float = 0.001,
    max_halvings: int = 8,
    planarity_tol: float = DLT_PLANARITY_TOL,
    history: bool = True,
) -> SpaceResection:
    """Space resection by the collinearity equations: the exterior orientation from >= 3 GCPs.

    The collinearity equations x = F(omega, phi, kappa, X0, Y0, Z0), y = G(...) of every GCP are
    linearised at the current estimate with :func:`~photolib.collinearity.eop_jacobian` (the
    SymPy-generated partials) and the corrections solved by least squares,

        A dp = l,   l = observed - computed,   dp = (A^T P A)^-1 A^T P l,

    repeated until every correction is below ``tol`` (m) and ``tol_angle`` (rad). Guards: an
    iteration limit; a correction that increases v^T P v or puts a GCP behind the camera is halved
    (up to ``max_halvings`` times) and the resection stops with an error if that does not help.
    After convergence: residuals, sigma0, the 6 x 6 covariance, redundancy numbers and Baarda's w-test.

    Assumptions: a calibrated camera (interior orientation known, distortion-free image coordinates);
    GCP coordinates error-free (only image coordinates are adjusted); >= 3 GCPs, not collinear
    (3 give no redundancy and no check -- use >= 4); initial values in the basin of the solution:
    ``"similarity"`` assumes a near-vertical photo (any kappa), ``"dlt"`` needs >= 6 non-coplanar GCPs
    and works for oblique photos.

    Parameters
    ----------
    camera : Camera
        Calibrated interior orientation.
    xy : array_like, shape (N, 2)
        Observed image coordinates of the GCPs, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates of the GCPs, m.
    ids : sequence of str, optional
        GCP ids (default "1", "2", ...).
    name : str
        Photo id of the result.
    initial : {"auto", "similarity", "dlt"}, Photo or array_like (6,)
        Initial values. "auto" tries the DLT (if >= 6 non-coplanar GCPs) and the similarity and keeps
        the converged solution with the smaller v^T P v. An array is omega, phi, kappa (rad), X0, Y0, Z0 (m).
    weights : array_like, shape (N,) or (N, 2), optional
        Relative weights of the image coordinates (default 1).
    sigma0_prior : float
        A-priori sigma of an image coordinate of unit weight, mm (default 0.005).
    tol, tol_angle : float
        Convergence thresholds for the corrections of X0, Y0, Z0 (m) and of the angles (rad).
    max_iter : int
        Iteration limit.
    alpha : float
        Significance level of each w-test (default 0.001).
    max_halvings : int
        Step halvings tried before giving up on an iteration.
    planarity_tol : float
        Used by the DLT initial values (see :func:`~photolib.dlt_resection.dlt_resection`).
    history : bool
        Keep every iteration's A, l, correction and estimate.

    Returns
    -------
    SpaceResection

    Raises
    ------
    InsufficientControlError
        Fewer than 3 GCPs.
    CriticalConfigurationError
        Collinear GCPs.
    ConvergenceError, BehindCameraError, SingularSystemError
        The iteration fails (see the message).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> truth = Photo(cam, 2, 3, 106.1, 1114, 862, 1600, unit="deg")
    >>> ground = [[700, 500, 100], [1500, 450, 150], [1550, 1250, 120], [650, 1300, 220], [1100, 900, 300]]
    >>> r = space_resection(cam, collinearity(truth, ground), ground)
    >>> print(r.initial_method, r.iterations, np.round(r.angles_deg, 6), np.round(r.centre, 4))
    similarity 4 [  2.    3.  106.1] [1114.  862. 1600.]
    """
    instance_of(camera, Camera, "camera")
    xy, g, ids = gcp_arrays(xy, ground, ids, "collinearity")
    require_not_collinear(g, "GCPs")
    pw = observation_weights(weights, len(xy), per="GCP")
    _check_options(tol, tol_angle, max_iter, sigma0_prior, alpha)
    starts, tried = _initial_candidates(camera, xy, g, ids, initial, planarity_tol)

    def iterate(p0: np.ndarray) -> tuple[np.ndarray, list[ResectionStep], int]:
        return gauss_newton(
            camera,
            xy,
            g,
            p0,
            pw,
            tol=tol,
            tol_angle=tol_angle,
            max_iter=max_iter,
            max_halvings=max_halvings,
            ids=ids,
            keep=history,
        )

    def cost(p: np.ndarray) -> float:
        return _cost(photo_from_parameters(camera, p), g, xy.ravel(), pw)

    method, p0, p, steps, its = _best_solution(starts, tried, iterate, cost)
    p = np.concatenate([wrap_angles(p[:3]), p[3:]])
    return SpaceResection(
        photo=photo_from_parameters(camera, p, name),
        parameters=p,
        initial=np.asarray(p0, float),
        initial_method=method,
        tried=tried,
        iterations=its,
        history=steps,
        point_ids=ids,
        weights=pw.reshape(-1, 2),
        **resection_statistics(camera, xy, g, p, pw, sigma0_prior, alpha, ids),
    )
