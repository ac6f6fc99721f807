"""Space intersection with the collinearity equations (lecture 5, section 3).

The collinearity equations are non-linear in the ground point, so the lecture
linearises them by a Taylor series around an approximate point X_0 and iterates

    A X = L,   A = d(F, G)/d(X, Y, Z) at X_0,   L = obs - F(X_0) + A X_0,
    X = (A^T A)^-1 A^T L,

until the largest coordinate change is below a threshold (0.00001 in the lecture).
Initial values come from the parallax equation (two near-vertical photos of a strip
along the image x axis) and inverse collinearity; for any other geometry a linear
solution -- the point closest to all image rays -- is used, and the result says
which.  After convergence the result carries the adjustment's precision: residuals,
the a-posteriori sigma0, the covariance of the point, redundancy numbers and Baarda's
data snooping (w-test) that names a suspected blunder.
"""

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from .adjustment import (
    DEFAULT_SIGMA0_MM,
    baarda_w_test,
    data_snooping_suspect,
    image_observations,
    invert_symmetric_3x3,
    largest_ray_angle,
    observation_weights,
    solve_symmetric_3x3,
    w_critical,
)
from .collinearity import depth, ground_jacobian_elements, image_ray, inverse_collinearity
from .dlt import MIN_INTERSECTION_ANGLE_DEG
from .errors import (
    BehindCameraError,
    ConvergenceError,
    InputError,
    ParallelRaysError,
    SingularSystemError,
    ZeroParallaxError,
)
from .orientation import Photo

__all__ = [
    "ParallaxInitialValues",
    "parallax_initial_values",
    "parallax_applicable",
    "ray_intersection",
    "intersection_angle",
    "IterationStep",
    "CollinearityIntersection",
    "collinearity_intersection",
]


#: Points processed together in large batches (bounded memory, cache-friendly temporaries).
BLOCK = 32768

#: Threads for independent blocks of points (NumPy releases the GIL in its loops).
THREADS = min(4, os.cpu_count() or 1)


# ----------------------------------------------------------------------------- helpers


def _check_photos(photos):
    photos = list(photos)
    if len(photos) < 2:
        raise InputError(f"space intersection needs at least two photos, got {len(photos)}")
    for p in photos:
        if not isinstance(p, Photo):
            raise InputError(f"expected photolib Photo objects, got {type(p).__name__}")
    C = np.stack([p.centre for p in photos])
    for i in range(len(photos)):
        for j in range(i + 1, len(photos)):
            if np.linalg.norm(C[i] - C[j]) < 1e-6:
                raise ParallelRaysError(
                    f"photos {photos[i].name!r} and {photos[j].name!r} have the same perspective centre: "
                    "their rays meet only there; check X0, Y0, Z0"
                )
    return photos


def intersection_angle(photos, xy):
    """Largest angle between two image rays of each point.

    Parameters
    ----------
    photos : sequence of Photo, length n
    xy : array_like, shape (N, n, 2)
        Image coordinates, mm.

    Returns
    -------
    angle : ndarray, shape (N,)
        Degrees, in [0, 180].
    """
    photos = list(photos)
    xy = image_observations(xy, len(photos))
    dirs = []
    for k, p in enumerate(photos):
        c, R = p.camera, p.R
        u, v = xy[:, k, 0] - c.x0, xy[:, k, 1] - c.y0
        d = [R[i, 0] * u + R[i, 1] * v - R[i, 2] * c.f for i in range(3)]
        norm = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        dirs.append([di / norm for di in d])
    return largest_ray_angle(dirs)


# ----------------------------------------------------------------------------- initial values


@dataclass
class ParallaxInitialValues:
    """Initial values from the parallax equation and inverse collinearity.

    Attributes
    ----------
    Px : ndarray, shape (N,)
        x-parallax x' - x'', mm.
    B : float
        Air base sqrt((X01 - X02)^2 + (Y01 - Y02)^2), m.
    Z : ndarray, shape (N,)
        Z_A0 = (Z01 + Z02)/2 - B f / Px, m.
    ground : ndarray, shape (N, 3)
        (X_A0, Y_A0, Z_A0) with X, Y from inverse collinearity on the first photo, m.
    """

    Px: np.ndarray
    B: float
    Z: np.ndarray
    ground: np.ndarray


def parallax_applicable(photo1, photo2, *, max_tilt_deg=10.0, max_base_angle_deg=15.0):
    """Whether the parallax equation gives sensible initial values for this pair.

    The equation assumes near-vertical photos whose image x axes run along the air base,
    with the second photo in the +x direction of the first.

    Parameters
    ----------
    photo1, photo2 : Photo
    max_tilt_deg : float
        Largest tilt (angle of the optical axis from the vertical) accepted.
    max_base_angle_deg : float
        Largest angle between the base (seen in either image) and that image's +x axis.

    Returns
    -------
    bool
    """
    base = photo2.centre - photo1.centre
    for p, b in ((photo1, base), (photo2, base)):
        tilt = np.degrees(np.arccos(np.clip(abs(p.M[2, 2]), 0, 1)))
        bi = p.M @ b
        if tilt > max_tilt_deg or np.hypot(bi[0], bi[1]) == 0:
            return False
        if abs(np.degrees(np.arctan2(bi[1], bi[0]))) > max_base_angle_deg:
            return False
    return True


def parallax_initial_values(photo1, photo2, xy1, xy2, *, min_parallax_mm=1e-3):
    """The lecture's initial values: Z from the parallax equation, X and Y by inverse collinearity.

    Z_A0 = (Z01 + Z02)/2 - B f / Px,  B = sqrt((X01 - X02)^2 + (Y01 - Y02)^2),  Px = x' - x''.

    Parameters
    ----------
    photo1, photo2 : Photo
        Left and right photo of the pair (photo 2 in the +x direction of photo 1).
    xy1, xy2 : array_like, shape (N, 2) or (2,)
        Image coordinates in photo 1 and photo 2, mm.
    min_parallax_mm : float
        Parallaxes smaller in magnitude than this raise :class:`ZeroParallaxError`.

    Returns
    -------
    ParallaxInitialValues

    Raises
    ------
    ZeroParallaxError
        If |Px| < ``min_parallax_mm`` for some point.
    BehindCameraError
        If the parallax gives a height above the camera (photos in the wrong order).

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> p1 = Photo(cam, 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> p2 = Photo(cam, 3.5, 2, 4.7, 1966, 904, 1590, unit="deg")
    >>> iv = parallax_initial_values(p1, p2, [29.5181, 51.43756], [-65.8298, 50.25667])
    >>> print(f"Px = {iv.Px[0]:.4f} mm, B = {iv.B:.4f} m, Z = {iv.Z[0]:.3f} m")
    Px = 95.3479 mm, B = 853.0346 m, Z = 233.872 m
    """
    xy1 = np.atleast_2d(np.asarray(xy1, dtype=float))
    xy2 = np.atleast_2d(np.asarray(xy2, dtype=float))
    if xy1.shape != xy2.shape or xy1.shape[-1] != 2:
        raise InputError(f"xy1 and xy2 must both have shape (N, 2), got {xy1.shape} and {xy2.shape}")
    Px = xy1[:, 0] - xy2[:, 0]
    small = np.abs(Px) < min_parallax_mm
    if np.any(small):
        i = int(np.flatnonzero(small)[0])
        raise ZeroParallaxError(
            f"{int(small.sum())} point(s) have (nearly) zero x-parallax (Px = {Px[i]:.3g} mm at index {i}); "
            "the parallax equation needs |Px| > 0 -- use a linear initial value instead (initial='linear')"
        )
    B = float(np.hypot(photo1.X0 - photo2.X0, photo1.Y0 - photo2.Y0))
    Z = (photo1.Z0 + photo2.Z0) / 2 - B * photo1.camera.f / Px
    ground = inverse_collinearity(photo1, xy1, Z)
    return ParallaxInitialValues(Px=Px, B=B, Z=Z, ground=ground)


def ray_intersection(photos, xy):
    """Linear intersection: the point closest (least squares) to all image rays.

    Minimises the sum of squared perpendicular distances to the rays
    C_k + t d_k, i.e. solves  sum_k (I - d_k d_k^T) X = sum_k (I - d_k d_k^T) C_k.
    For two rays this is the midpoint of their common perpendicular.  Valid for any
    number of photos and any orientation, so it is the initial value wherever the
    parallax equation does not apply.

    Parameters
    ----------
    photos : sequence of Photo, length n >= 2
    xy : array_like, shape (N, n, 2) or (n, 2)
        Image coordinates, mm.

    Returns
    -------
    ground : ndarray, shape (N, 3)
        m.

    Raises
    ------
    ParallelRaysError
        If the rays of a point are parallel (the system is singular).
    """
    photos = _check_photos(photos)
    xy = image_observations(xy, len(photos))
    zero = np.zeros(xy.shape[0])
    s00, s01, s02, s11, s12, s22, b0, b1, b2 = (zero.copy() for _ in range(9))
    for k, p in enumerate(photos):
        d = image_ray(p, xy[:, k])
        dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
        cx, cy, cz = p.centre
        # (I - d d^T) and its product with the centre
        p00, p01, p02 = 1 - dx * dx, -dx * dy, -dx * dz
        p11, p12, p22 = 1 - dy * dy, -dy * dz, 1 - dz * dz
        s00 += p00
        s01 += p01
        s02 += p02
        s11 += p11
        s12 += p12
        s22 += p22
        b0 += p00 * cx + p01 * cy + p02 * cz
        b1 += p01 * cx + p11 * cy + p12 * cz
        b2 += p02 * cx + p12 * cy + p22 * cz
    X, bad = solve_symmetric_3x3(s00, s01, s02, s11, s12, s22, b0, b1, b2)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ParallelRaysError(f"{int(bad.sum())} point(s) have parallel rays (index {i}); they do not intersect")
    return X


# ----------------------------------------------------------------------------- the adjustment


@dataclass
class IterationStep:
    """One iteration of the linearised collinearity intersection (the lecture's table row).

    Attributes
    ----------
    A : ndarray, shape (N, 2n, 3)
        Partials dF/dX ... at the previous estimate, rows x', y', x'', y'', ...; mm/m.
    F : ndarray, shape (N, 2n)
        F, G at the previous estimate, mm.
    L : ndarray, shape (N, 2n)
        The lecture's right-hand side obs - F(X_0) + A X_0, mm.
    misclosure : ndarray, shape (N, 2n)
        obs - F(X_0), mm.
    previous : ndarray, shape (N, 3)
        The estimate the system was linearised at, m.
    estimate : ndarray, shape (N, 3)
        The new estimate (A^T P A)^-1 A^T P L, m.
    change : ndarray, shape (N, 3)
        estimate - previous, m.
    """

    A: np.ndarray
    F: np.ndarray
    L: np.ndarray
    misclosure: np.ndarray
    previous: np.ndarray
    estimate: np.ndarray
    change: np.ndarray


@dataclass
class CollinearityIntersection:
    """Result of :func:`collinearity_intersection` for N points seen in n photos.

    Coordinates are NaN only for points whose ``status`` is not ``"ok"`` (possible with
    ``errors="flag"``); ``errors[i]`` then holds the exception that explains why.

    Attributes
    ----------
    ground : ndarray, shape (N, 3)
        Adjusted ground points, m.
    initial : ndarray, shape (N, 3)
        Initial values, m.
    initial_method : str
        ``"parallax"`` (parallax equation + inverse collinearity) or ``"linear"`` (closest point
        to the rays).
    parallax : ParallaxInitialValues or None
        The parallax-equation values when they were used.
    iterations : ndarray of int, shape (N,)
        Iterations until the largest change fell below ``tol``.
    history : list of IterationStep
        Per iteration, for all points (empty when history was not kept).
    residuals : ndarray, shape (N, n, 2)
        v = F(X) - observed at the solution, mm.
    redundancy : int
        2n - 3.
    sigma0 : ndarray, shape (N,)
        A-posteriori standard deviation of unit weight, mm.
    sigma0_prior : float
        A-priori standard deviation of unit weight, mm (used by the w-test).
    cofactor : ndarray, shape (N, 3, 3)
        (A^T P A)^-1, m^2/mm^2.
    covariance : ndarray, shape (N, 3, 3)
        sigma0^2 (A^T P A)^-1, m^2.
    sigma : ndarray, shape (N, 3)
        sigma_X, sigma_Y, sigma_Z from ``covariance``, m.
    redundancy_numbers : ndarray, shape (N, 2n)
        r_i = (Q_vv P)_ii, summing to the redundancy; near 0 means an uncontrolled observation.
    w : ndarray, shape (N, 2n)
        Baarda's w-test statistic v_i / (sigma0_prior sqrt(q_vv,ii)); NaN where r_i ~ 0.
    w_critical : float
        Critical value of |w| (two-sided normal quantile at ``alpha``).
    suspect : list of (str, str) or None, length N
        (photo id, "x" or "y") of the observation with the largest |w| above the critical value,
        for points with redundancy >= 2; else None.
    intersection_angle : ndarray, shape (N,)
        Largest angle between two rays, degrees.
    photo_names : list of str
    observation_labels : list of (str, str)
        (photo id, "x"/"y") of the rows of A.
    status : ndarray of str, shape (N,)
        "ok" or the name of the error class.
    errors : dict of int -> PhotolibError
    """

    ground: np.ndarray
    initial: np.ndarray
    initial_method: str
    parallax: ParallaxInitialValues
    iterations: np.ndarray
    history: list
    residuals: np.ndarray
    redundancy: int
    sigma0: np.ndarray
    sigma0_prior: float
    cofactor: np.ndarray
    covariance: np.ndarray
    sigma: np.ndarray
    redundancy_numbers: np.ndarray
    w: np.ndarray
    w_critical: float
    suspect: list
    intersection_angle: np.ndarray
    photo_names: list
    observation_labels: list
    status: np.ndarray
    errors: dict = field(default_factory=dict)

    @property
    def ok(self):
        """Boolean mask of the points that were intersected, shape (N,)."""
        return self.status == "ok"


def _linearise(photos, X):
    """Per photo: F, G and the six ground partials at the estimates X (M, 3), as 8 arrays each."""
    Xc, Yc, Zc = (np.ascontiguousarray(X[:, i]) for i in range(3))
    return [ground_jacobian_elements(p, Xc, Yc, Zc) for p in photos]


def _normal_elements(parts, l, pw):
    """Upper triangle of A^T P A and A^T P l, accumulated element by element.

    ``l`` is a list of 2n contiguous misclosure arrays (x, y per photo), or None when only
    the normal matrix is needed.
    """
    n6 = [0.0] * 6
    b3 = [0.0] * 3
    for k, p in enumerate(parts):
        for j, (a0, a1, a2) in enumerate((p[2:5], p[5:8])):
            w = pw[2 * k + j]
            wa0, wa1, wa2 = (a0, a1, a2) if w == 1.0 else (w * a0, w * a1, w * a2)
            n6[0] = n6[0] + wa0 * a0
            n6[1] = n6[1] + wa0 * a1
            n6[2] = n6[2] + wa0 * a2
            n6[3] = n6[3] + wa1 * a1
            n6[4] = n6[4] + wa1 * a2
            n6[5] = n6[5] + wa2 * a2
            if l is not None:
                li = l[2 * k + j]
                b3[0] = b3[0] + wa0 * li
                b3[1] = b3[1] + wa1 * li
                b3[2] = b3[2] + wa2 * li
    return n6, b3


def _design_matrix(parts):
    """The design matrix A (M, 2n, 3) from the partials (for the iteration history)."""
    rows = []
    for p in parts:
        rows.append(np.stack(p[2:5], axis=-1))
        rows.append(np.stack(p[5:8], axis=-1))
    return np.stack(rows, axis=1)


def collinearity_intersection(
    photos,
    xy,
    *,
    initial="auto",
    weights=None,
    sigma0_prior=DEFAULT_SIGMA0_MM,
    tol=1e-5,
    max_iter=20,
    alpha=0.001,
    history=None,
    errors="raise",
    min_angle_deg=MIN_INTERSECTION_ANGLE_DEG,
    check_behind=True,
):
    """Space intersection by the linearised collinearity equations, iterated to convergence.

    Parameters
    ----------
    photos : sequence of Photo, length n >= 2
        Oriented photos (interior orientation in mm, exterior in m and radians).
    xy : array_like, shape (N, n, 2) or (n, 2)
        Observed image coordinates of N points in the n photos, mm.
    initial : {"auto", "parallax", "linear"} or array_like (N, 3)
        Initial values. "auto" uses the lecture's parallax equation when
        :func:`parallax_applicable` says so for two photos, otherwise the linear
        :func:`ray_intersection`. An array gives them directly (m).
    weights : array_like, shape (n,) or (n, 2), optional
        Relative weights of the image coordinates per photo (and per axis), default 1.
    sigma0_prior : float
        A-priori standard deviation of an image coordinate of unit weight, mm; it scales
        Baarda's w-test (default 0.005 mm).
    tol : float
        Stop when the largest |change| of X, Y, Z is below ``tol`` m (lecture: 0.00001).
    max_iter : int
        Iteration limit; a point still changing then raises :class:`ConvergenceError`.
    alpha : float
        Significance level of each w-test (default 0.001, critical |w| = 3.29).
    history : bool, optional
        Keep A, L and the estimates of every iteration (default: only for N <= 1000).
    errors : {"raise", "flag"}
        "raise": the first failing point raises its error (the message gives its index).
        "flag": failing points get NaN coordinates, ``status`` and ``errors`` say why.
    min_angle_deg : float
        Points whose rays meet at a smaller angle raise :class:`ParallelRaysError`.
    check_behind : bool, default True
        Refuse points behind a camera. ``False`` lets the least squares run on the lines
        through the image rays, which meet behind the cameras when the data are wrong
        (used by the exercise checks to recognise what a wrong input produces).

    Returns
    -------
    CollinearityIntersection

    Raises
    ------
    ParallelRaysError, BehindCameraError, ZeroParallaxError, SingularSystemError, ConvergenceError
        With ``errors="raise"``, for the first point that fails.

    Examples
    --------
    >>> from photolib.orientation import Camera
    >>> cam = Camera(0.008, -0.012, 152.14)
    >>> p1 = Photo(cam, 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    >>> p2 = Photo(cam, 3.5, 2, 4.7, 1966, 904, 1590, unit="deg")
    >>> r = collinearity_intersection([p1, p2], [[29.5181, 51.43756], [-65.8298, 50.25667]])
    >>> print(np.round(r.ground[0], 3), r.initial_method, int(r.iterations[0]))
    [1260. 1410.  210.] parallax 4
    """
    photos = _check_photos(photos)
    n = len(photos)
    xy = image_observations(xy, n)
    N = xy.shape[0]
    keep = (N <= 1000) if history is None else bool(history)
    if N > BLOCK and not keep:
        # large batches: block by block, so that the temporaries stay small and in cache
        kwargs = dict(
            initial=initial,
            weights=weights,
            sigma0_prior=sigma0_prior,
            tol=tol,
            max_iter=max_iter,
            alpha=alpha,
            history=False,
            errors="flag",
            min_angle_deg=min_angle_deg,
            check_behind=check_behind,
        )
        init = None if isinstance(initial, str) else np.array(initial, dtype=float).reshape(-1, 3) * np.ones((N, 1))

        def block(start):
            kw = dict(kwargs)
            if init is not None:
                kw["initial"] = init[start : start + BLOCK]
            return collinearity_intersection(photos, xy[start : start + BLOCK], **kw)

        starts = range(0, N, BLOCK)
        if THREADS > 1:
            with ThreadPoolExecutor(max_workers=THREADS) as pool:
                parts = list(pool.map(block, starts))
        else:
            parts = [block(s) for s in starts]
        result = _concatenate(parts)
        if errors == "raise" and result.errors:
            raise result.errors[min(result.errors)]
        return result
    if errors not in ("raise", "flag"):
        raise InputError(f"errors must be 'raise' or 'flag', got {errors!r}")
    if not (tol > 0 and int(max_iter) >= 1):
        raise InputError("tol must be positive and max_iter at least 1")
    pw = observation_weights(weights, n, per="photo")
    obs = xy.reshape(N, 2 * n)
    names = [p.name for p in photos]
    labels = [(name, axis) for name in names for axis in ("x", "y")]

    status = np.full(N, "ok", dtype=object)
    errs = {}

    def fail(idx, exc_type, message):
        for i in np.atleast_1d(idx):
            i = int(i)
            if status[i] == "ok":
                status[i] = exc_type.__name__
                errs[i] = exc_type(f"point index {i}: {message}")

    # geometry: intersection angle
    angle = intersection_angle(photos, xy)
    small = angle < min_angle_deg
    if np.any(small):
        fail(
            np.flatnonzero(small),
            ParallelRaysError,
            f"the rays are (nearly) parallel (intersection angle below {min_angle_deg} deg); "
            "use photos with a longer base or check the image coordinates",
        )

    # initial values
    parallax = None
    X = np.full((N, 3), np.nan)
    if isinstance(initial, str):
        if initial not in ("auto", "parallax", "linear"):
            raise InputError(f"initial must be 'auto', 'parallax', 'linear' or an (N, 3) array, got {initial!r}")
        method = initial
        if initial == "auto":
            method = "parallax" if n == 2 and parallax_applicable(photos[0], photos[1]) else "linear"
        if method == "parallax" and n != 2:
            raise InputError(f"the parallax equation needs exactly two photos, got {n}")
    else:
        method = "given"
        X = np.array(initial, dtype=float).reshape(-1, 3) * np.ones((N, 1))
        if not np.all(np.isfinite(X)):
            raise InputError("initial values contain NaN or infinite values")
    act = np.flatnonzero(status == "ok")
    if method == "parallax" and act.size:
        Px = xy[:, 0, 0] - xy[:, 1, 0]
        zero = np.abs(Px) < 1e-3
        fail(
            np.flatnonzero(zero & (status == "ok")),
            ZeroParallaxError,
            "the x-parallax is (nearly) zero, so the parallax equation gives no height",
        )
        act = np.flatnonzero(status == "ok")
        B = float(np.hypot(photos[0].X0 - photos[1].X0, photos[0].Y0 - photos[1].Y0))
        Zp = np.full(N, np.nan)
        Zp[act] = (photos[0].Z0 + photos[1].Z0) / 2 - B * photos[0].camera.f / Px[act]
        above = act[Zp[act] >= photos[0].Z0] if check_behind else act[:0]
        fail(
            above,
            BehindCameraError,
            "the parallax equation puts the point above the camera (are the photos in left-right order?)",
        )
        act = np.flatnonzero(status == "ok")
        if act.size and check_behind:
            X[act] = inverse_collinearity(photos[0], xy[act, 0], Zp[act])
        elif act.size:
            d = image_ray(photos[0], xy[act, 0])
            X[act] = photos[0].centre + d * ((Zp[act] - photos[0].Z0) / d[:, 2])[:, None]
        parallax = ParallaxInitialValues(Px=Px, B=B, Z=Zp, ground=X.copy())
    elif method == "linear" and act.size:
        try:
            X[act] = ray_intersection(photos, xy[act])
        except ParallelRaysError:  # find which ones, point by point
            for i in act:
                try:
                    X[i] = ray_intersection(photos, xy[i : i + 1])[0]
                except ParallelRaysError as e:
                    fail(i, ParallelRaysError, str(e))
    act = np.flatnonzero(status == "ok")
    if act.size and check_behind:
        q = np.stack([depth(p, X[act]) for p in photos], axis=1)
        fail(
            act[np.any(q >= 0, axis=1)],
            BehindCameraError,
            "the initial point lies behind a camera: the rays do not meet in front of the photos",
        )
    X0 = X.copy()

    # Gauss-Newton iteration in the lecture's form, element by element over the points
    obs_cols = [np.ascontiguousarray(obs[:, i]) for i in range(2 * n)]
    iterations = np.zeros(N, dtype=int)
    steps = []
    active = status == "ok"
    for it in range(1, int(max_iter) + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        every = idx.size == N
        Xa = X if every else X[idx]
        parts = _linearise(photos, Xa)
        cols = obs_cols if idx.size == N else [c[idx] for c in obs_cols]
        misc_cols = [o - v for o, v in zip(cols, (v for p in parts for v in p[:2]))]
        N6, b3 = _normal_elements(parts, misc_cols, pw)
        dX, sing = solve_symmetric_3x3(*N6, *b3)
        if np.any(sing):
            fail(idx[sing], SingularSystemError, "the normal matrix A^T P A is singular; the rays do not fix the point")
            active[idx[sing]] = False
        Xn = Xa + dX
        if keep:
            misc = np.stack(misc_cols, axis=1)
            F = np.stack([v for p in parts for v in p[:2]], axis=1)
            A = _design_matrix(parts)

            def full(a, shape, idx=idx):
                return _scatter(N, idx, a, shape)

            Lfull = misc + np.einsum("mki,mi->mk", A, Xa)
            steps.append(
                IterationStep(
                    A=full(A, (2 * n, 3)),
                    F=full(F, (2 * n,)),
                    L=full(Lfull, (2 * n,)),
                    misclosure=full(misc, (2 * n,)),
                    previous=full(Xa, (3,)),
                    estimate=full(Xn, (3,)),
                    change=full(dX, (3,)),
                )
            )
        ok_step = ~sing
        if every and not sing.any():
            X = Xn
        else:
            X[idx[ok_step]] = Xn[ok_step]
        iterations[idx] = it
        done = (np.abs(dX[:, 0]) < tol) & (np.abs(dX[:, 1]) < tol) & (np.abs(dX[:, 2]) < tol)
        active[idx[done]] = False
        diverged = ok_step & ~np.isfinite(Xn[:, 0] + Xn[:, 1] + Xn[:, 2])
        fail(idx[diverged], ConvergenceError, "the iteration diverged")
        active[idx[diverged]] = False
    still = np.flatnonzero(active)
    fail(
        still,
        ConvergenceError,
        f"no convergence within {max_iter} iterations (last change "
        f"above tol = {tol} m); check the observations and the orientation",
    )

    okm = status == "ok"
    act = np.flatnonzero(okm)
    if act.size and check_behind:
        q = np.stack([depth(p, X[act]) for p in photos], axis=1)
        fail(act[np.any(q >= 0, axis=1)], BehindCameraError, "the intersected point lies behind a camera")
    okm = status == "ok"
    act = np.flatnonzero(okm)

    # precision and blunder detection at the solution
    r = 2 * n - 3
    res = np.full((N, 2 * n), np.nan)
    s0 = np.full(N, np.nan)
    Q = np.full((N, 3, 3), np.nan)
    rn = np.full((N, 2 * n), np.nan)
    wstat = np.full((N, 2 * n), np.nan)
    if act.size:
        parts = _linearise(photos, X[act])
        v = np.stack([c for p in parts for c in p[:2]], axis=1) - obs[act]
        N6, _ = _normal_elements(parts, None, pw)
        q00, q01, q02, q11, q12, q22 = invert_symmetric_3x3(*N6)
        # diag(A Q A^T), one value per observation
        aqa = np.empty_like(v)
        for k, p in enumerate(parts):
            for j, (a0, a1, a2) in enumerate((p[2:5], p[5:8])):
                aqa[:, 2 * k + j] = (
                    a0 * (q00 * a0 + 2 * (q01 * a1 + q02 * a2)) + a1 * (q11 * a1 + 2 * q12 * a2) + a2 * q22 * a2
                )
        wv, rnum = baarda_w_test(v, 1.0 / pw - aqa, pw, sigma0_prior)
        res[act] = v
        s0[act] = np.sqrt((v * v * pw).sum(axis=1) / r)
        Q[act] = np.stack(
            [np.stack([q00, q01, q02], -1), np.stack([q01, q11, q12], -1), np.stack([q02, q12, q22], -1)], axis=-2
        )
        rn[act] = rnum
        wstat[act] = wv
    crit = w_critical(alpha)
    suspect = [None] * N
    if r >= 2 and act.size:
        for i, k in zip(act, data_snooping_suspect(wstat[act], crit)):
            if k >= 0:
                suspect[i] = labels[k]
    cov = s0[:, None, None] ** 2 * Q
    sig = np.sqrt(np.einsum("mii->mi", cov))
    X[~okm] = np.nan
    result = CollinearityIntersection(
        ground=X,
        initial=X0,
        initial_method=method,
        parallax=parallax,
        iterations=iterations,
        history=steps,
        residuals=res.reshape(N, n, 2),
        redundancy=r,
        sigma0=s0,
        sigma0_prior=float(sigma0_prior),
        cofactor=Q,
        covariance=cov,
        sigma=sig,
        redundancy_numbers=rn,
        w=wstat,
        w_critical=crit,
        suspect=suspect,
        intersection_angle=angle,
        photo_names=names,
        observation_labels=labels,
        status=status.astype(str),
        errors=errs,
    )
    if errors == "raise" and errs:
        raise errs[min(errs)]
    return result


def _concatenate(parts):
    """Join the results of consecutive blocks of points into one."""
    first = parts[0]

    def cat(name):
        return np.concatenate([getattr(p, name) for p in parts], axis=0)

    errs, offset = {}, 0
    suspect = []
    for p in parts:
        for i, e in p.errors.items():
            errs[i + offset] = type(e)(str(e).replace(f"point index {i}:", f"point index {i + offset}:", 1))
        suspect += p.suspect
        offset += p.ground.shape[0]
    parallax = None
    if first.parallax is not None:
        parallax = ParallaxInitialValues(
            Px=np.concatenate([p.parallax.Px for p in parts]),
            B=first.parallax.B,
            Z=np.concatenate([p.parallax.Z for p in parts]),
            ground=np.concatenate([p.parallax.ground for p in parts]),
        )
    arrays = (
        "ground",
        "initial",
        "iterations",
        "residuals",
        "sigma0",
        "cofactor",
        "covariance",
        "sigma",
        "redundancy_numbers",
        "w",
        "intersection_angle",
        "status",
    )
    return CollinearityIntersection(
        **{a: cat(a) for a in arrays},
        initial_method=first.initial_method,
        parallax=parallax,
        history=[],
        redundancy=first.redundancy,
        sigma0_prior=first.sigma0_prior,
        w_critical=first.w_critical,
        suspect=suspect,
        photo_names=first.photo_names,
        observation_labels=first.observation_labels,
        errors=errs,
    )


def _scatter(N, idx, a, shape):
    out = np.full((N,) + shape, np.nan)
    out[idx] = a
    return out
