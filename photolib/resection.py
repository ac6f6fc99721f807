"""Space resection by the collinearity equations: the exterior orientation from ground control points.

Exercise 5, part 3 of the lecture: when the exterior orientation of a photo is unknown but its camera
is calibrated, >= 3 ground control points (GCPs, >= 4 for a check) fix the six parameters
omega, phi, kappa, X0, Y0, Z0. :func:`space_resection` iterates the linearised collinearity equations
(Gauss-Newton, with step halving) from initial values given by a 2D similarity transformation
(vertical-photo assumption, :func:`similarity_initial_values`) or by the DLT
(:func:`dlt_initial_values`), and reports the adjustment's precision: residuals, sigma0, the 6 x 6
covariance, redundancy numbers and Baarda's w-test. The iteration itself, free of gimbal lock at
phi = +-90 deg, is in :mod:`photolib.resection_lsq`. With the orientation known, the lecture's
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
from .adjustment import DEFAULT_SIGMA0_MM, AdjustmentStatistics, observation_weights
from .dlt_resection import DLT_PLANARITY_TOL, MIRRORED_AXES, DltResection, dlt_resection
from .errors import (
    BehindCameraError,
    ConvergenceError,
    CriticalConfigurationError,
    GeometryError,
    InputError,
    PhotolibError,
    SingularSystemError,
)
from .gcp import MIN_POINTS, estimate_transform, gcp_arrays, require_not_collinear
from .orientation import Camera, Photo
from .resection_lsq import (
    ResectionStep,
    gauss_newton,
    photo_from_parameters,
    resection_cost,
    resection_statistics,
    wrap_angles,
)

__all__ = [
    "PARAMETER_NAMES",
    "ResectionInitialValues",
    "similarity_initial_values",
    "dlt_initial_values",
    "SpaceResection",
    "MIRRORED_HINT",
    "space_resection",
]

#: The six exterior-orientation parameters, in the order of every vector and matrix here.
PARAMETER_NAMES = ("omega", "phi", "kappa", "X0", "Y0", "Z0")

#: The initial-value methods :func:`space_resection` accepts by name.
INITIAL_METHODS = ("auto", "similarity", "dlt")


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
        (A^T P A)^-1 (rad and m per mm) of omega, phi, kappa, X0, Y0, Z0, propagated from the small
        rotation's (:func:`~photolib.resection_lsq.resection_statistics`). At phi = +-90 deg (to
        rounding; omega is 0 there by convention) the rows and columns of omega and kappa are NaN:
        only their sum or difference is defined; near the pole they grow like 1 / cos phi.
    covariance : ndarray, shape (6, 6)
        sigma0^2 (A^T P A)^-1 (rad^2, rad m, m^2); with r = 0 the a-priori sigma0 is used. NaN at the
        pole as ``cofactor``.
    sigma : ndarray, shape (6,)
        Standard deviations: omega, phi, kappa in rad, X0, Y0, Z0 in m (omega, kappa NaN at the pole).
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
    rotation_covariance : ndarray, shape (6, 6)
        Covariance of the small rotation theta (rad, about the ground axes: M_true = M R(theta)) and
        X0, Y0, Z0: the attitude's precision at every attitude, the poles included.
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
    rotation_covariance: np.ndarray | None = None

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


#: What auto mode says when the DLT start finds the image axes mirrored against the ground axes.
MIRRORED_HINT = (
    "the image axes look mirrored against the ground axes: the DLT of the GCPs decomposes into a camera "
    "that sees them from behind. Typical causes: image coordinates in pixels (rows and columns, y pointing "
    "down) or with x and y swapped, X and Y swapped in the ground coordinates; photolib wants image x to "
    "the right and y up (mm) and a right-handed ground system (X east, Y north, Z up)"
)


def _dlt_hint(camera: Camera, result: ResectionInitialValues | PhotolibError) -> str | None:
    """What the DLT start says about the input's axes or units, if anything (auto mode)."""
    if isinstance(result, PhotolibError):
        return MIRRORED_HINT if str(result).startswith(MIRRORED_AXES) else None
    f = result.dlt.decompose().f
    if 0.1 < f / camera.f < 10:
        return None
    return (
        f"the DLT of the GCPs implies a principal distance of {f:.4g} mm but the camera's f is {camera.f:.4g} mm: "
        "is f given in metres, or are the image coordinates not in mm?"
    )


def _initial_candidates(
    camera: Camera,
    xy: np.ndarray,
    g: np.ndarray,
    ids: list[str],
    initial: str | Photo | npt.ArrayLike,
    planarity_tol: float,
) -> tuple[list[tuple[str, np.ndarray]], dict[str, str], str | None]:
    """The starts (method, p0) to iterate from, what happened to the methods skipped, and the DLT's hint."""
    if not isinstance(initial, str):
        return [("given", _given_initial(initial))], {}, None
    if initial not in INITIAL_METHODS:
        raise InputError(f"initial must be 'auto', 'similarity', 'dlt', a Photo or 6 numbers, got {initial!r}")
    starts, tried, hint = [], {}, None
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
            hint = hint or (_dlt_hint(camera, e) if m == "dlt" else None)
            continue
        if m == "dlt" and initial == "auto":
            hint = _dlt_hint(camera, iv)
        starts.append((m, iv.parameters))
    if not starts:
        raise CriticalConfigurationError(
            "no initial values could be computed: " + "; ".join(f"{k}: {v}" for k, v in tried.items())
        )
    return starts, tried, hint


def _best_solution(
    starts: list[tuple[str, np.ndarray]],
    tried: dict[str, str],
    iterate: Callable[[np.ndarray], tuple[np.ndarray, list[ResectionStep], int]],
    cost: Callable[[np.ndarray], float],
    hint: str | None,
) -> tuple[str, np.ndarray, np.ndarray, list[ResectionStep], int]:
    """Iterate from every start; the converged solution with the smallest v^T P v (else the first error).

    When every start fails and the DLT start gave a ``hint`` (mirrored axes, a focal length in other
    units), the error says that instead of asking for better initial values.
    """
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
    if best is None and hint:
        names = " and ".join(m for m, _ in starts) + (" starts" if len(starts) > 1 else " start")
        raise type(first_error)(f"{hint} (the resection from the {names} failed too)") from first_error
    if best is None:
        raise first_error
    return best[1:]


def _refuse_poor_fit(hint: str | None, method: str, cost: float, redundancy: int, sigma0_prior: float) -> None:
    """With a DLT ``hint``, a solution that fits the GCPs more than 10 times worse than a priori is refused."""
    s0 = math.sqrt(cost / redundancy) if redundancy > 0 else 0.0
    if hint and s0 > 10 * sigma0_prior:
        raise GeometryError(
            f"{hint} (the resection from the {method} start fits the GCPs only to sigma0 = {s0:.3g} mm, "
            f"{s0 / sigma0_prior:.0f} times the a-priori {sigma0_prior:g} mm)"
        )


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
    linearised at the current estimate and the corrections solved by least squares,

        A dp = l,   l = observed - computed,   dp = (A^T P A)^-1 A^T P l,

    repeated until every correction is below ``tol`` (m) and ``tol_angle`` (rad). The partials are
    taken with respect to a small rotation of M (from the SymPy-generated ground partials), which
    exist at every attitude, so the resection converges at phi = +-90 deg too (gimbal lock); the
    corrections are the lecture's angle increments where |phi| <= 60 deg, a rotation of M nearer the
    poles (:mod:`photolib.resection_lsq`). Guards: an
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
        the converged solution with the smaller v^T P v; when the DLT start finds the image axes mirrored
        against the ground axes (:data:`MIRRORED_HINT`) or a principal distance 10 times off the camera's,
        a failure, or a fit more than 10 times worse than ``sigma0_prior``, is reported as that. An array
        is omega, phi, kappa (rad), X0, Y0, Z0 (m).
    weights : array_like, shape (N,) or (N, 2), optional
        Relative weights of the image coordinates (default 1).
    sigma0_prior : float
        A-priori sigma of an image coordinate of unit weight, mm (default 0.005).
    tol, tol_angle : float
        Convergence thresholds for the corrections of X0, Y0, Z0 (m) and of the angles (rad; of the
        small rotation near phi = +-90 deg).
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
    GeometryError
        ``initial="auto"``: the DLT start says the axes are mirrored (pixel rows and columns, y down,
        X and Y swapped) and the other start's solution fits more than 10 times worse than a priori.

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
    starts, tried, hint = _initial_candidates(camera, xy, g, ids, initial, planarity_tol)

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
        return resection_cost(photo_from_parameters(camera, p), g, xy.ravel(), pw)

    method, p0, p, steps, its = _best_solution(starts, tried, iterate, cost, hint)
    _refuse_poor_fit(hint, method, cost(p), 2 * len(xy) - 6, sigma0_prior)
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
