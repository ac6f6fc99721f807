"""Precision of intersected points: error ellipsoids and the normal-case formulas.

A space intersection gives, besides the point, its 3 x 3 covariance matrix
C = sigma0^2 (A^T P A)^-1 (:class:`~photolib.intersection.CollinearityIntersection`).
Its eigen-decomposition C = D diag(lambda) D^T describes the *error ellipsoid*

    (X - X_hat)^T C^-1 (X - X_hat) = k^2,

whose semi-axes are k sqrt(lambda_i) along the eigenvectors (the columns of D).  With
k = 1 it is the *standard* error ellipsoid; a normally distributed point error lies inside
it with probability chi2_3(1) = 0.199 only.  The p-confidence ellipsoid uses
k = sqrt(chi2.ppf(p, 3)), e.g. k = 2.796 for p = 0.95.

:func:`normal_case_precision` gives the textbook a-priori precision of a vertical stereo
pair (the *normal case*), the reference against which a real adjustment is judged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy.stats import chi2, norm

from ._checks import choice, coordinates, positive_int, positive_numbers
from ._checks import probability as check_probability
from .errors import InputError

if TYPE_CHECKING:
    from .intersection import CollinearityIntersection

__all__ = [
    "ErrorEllipsoid",
    "error_ellipsoid",
    "prior_covariance",
    "minimal_detectable_blunder",
    "NormalCasePrecision",
    "normal_case_precision",
]

#: Relative asymmetry |C - C^T| / max|C| accepted (and removed) in a covariance matrix.
SYMMETRY_TOLERANCE = 1e-8

_PLANES = {"XY": (0, 1), "XZ": (0, 2), "YZ": (1, 2)}


# ----------------------------------------------------------------------------- error ellipsoid


@dataclass(frozen=True)
class ErrorEllipsoid:
    """Error ellipsoid(s) of 3 x 3 covariance matrices (see :func:`error_ellipsoid`).

    ``...`` below is the batch shape of the covariance that was given (empty for one matrix).

    Attributes
    ----------
    axes : ndarray, shape (..., 3)
        Semi-axes k sqrt(lambda_i), m, sorted in descending order.
    directions : ndarray, shape (..., 3, 3)
        Unit axis directions in the ground frame (X, Y, Z) as *columns*:
        ``directions[..., :, i]`` belongs to ``axes[..., i]``.  The sign of each column is
        chosen so that its largest-magnitude component is positive.  Where two axes are
        equal the directions within their plane are arbitrary.
    covariance : ndarray, shape (..., 3, 3)
        The (symmetrised) covariance matrix, m^2.
    probability : float or None
        The confidence level p, or None for the standard ellipsoid.
    scale : float
        k: 1 for the standard ellipsoid, sqrt(chi2.ppf(p, 3)) for the p-confidence one.
    """

    axes: np.ndarray
    directions: np.ndarray
    covariance: np.ndarray
    probability: float | None
    scale: float

    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape ``...`` (``()`` for a single ellipsoid)."""
        return self.axes.shape[:-1]

    @property
    def sigma(self) -> np.ndarray:
        """k (sigma_X, sigma_Y, sigma_Z), m, shape (..., 3): the half-extent of the ellipsoid along X, Y, Z."""
        return self.scale * np.sqrt(np.einsum("...ii->...i", self.covariance))

    @property
    def major_inclination(self) -> np.ndarray:
        """Angle of the largest axis above the horizontal XY plane, degrees in [0, 90], shape (...)."""
        dz = np.abs(self.directions[..., 2, 0])
        return np.degrees(np.arcsin(np.clip(dz, 0.0, 1.0)))

    def contains(self, points: npt.ArrayLike, centre: npt.ArrayLike | None = None) -> np.ndarray:
        """Whether points lie inside (or on) the ellipsoid.

        Parameters
        ----------
        points : array_like, shape (M, 3) or (..., M, 3)
            Ground points, m.
        centre : array_like, shape (..., 3) or (3,), optional
            Centre of the ellipsoid, m (default: the origin, i.e. ``points`` are errors).

        Returns
        -------
        inside : ndarray of bool, shape (..., M)
            (P - centre)^T C^-1 (P - centre) <= k^2.
        """
        try:
            P = np.asarray(points, dtype=float)
        except (TypeError, ValueError):
            raise InputError("points must be numeric, shape (M, 3)") from None
        if P.ndim < 2 or P.shape[-1] != 3:
            raise InputError(f"points must have shape (M, 3) or (..., M, 3), got {P.shape}")
        d = P - _centre(centre, self.shape)[..., None, :]
        y = np.einsum("...ji,...mj->...mi", self.directions, d) / self.axes[..., None, :]
        return np.einsum("...i,...i->...", y, y) <= 1.0

    def surface(self, n: int = 24, centre: npt.ArrayLike | None = None) -> np.ndarray:
        """Points on the ellipsoid's surface, for plotting (e.g. ``Axes3D.plot_surface``).

        Parameters
        ----------
        n : int, default 24
            Number of points along each of the two surface parameters (polar angle from 0 to pi,
            azimuth from 0 to 2 pi, both end points included, so the mesh is closed).
        centre : array_like, shape (..., 3) or (3,), optional
            Centre of the ellipsoid, m (default: the origin, i.e. the error itself).

        Returns
        -------
        points : ndarray, shape (..., n, n, 3)
            Ground coordinates (X, Y, Z) of the mesh, m; ``points[..., 0]`` etc. are the
            X, Y, Z grids of a surface plot.
        """
        n = _check_n(n, 4)
        t = np.linspace(0.0, np.pi, n)
        u = np.linspace(0.0, 2.0 * np.pi, n)
        sphere = np.stack(
            [np.outer(np.sin(t), np.cos(u)), np.outer(np.sin(t), np.sin(u)), np.outer(np.cos(t), np.ones(n))], axis=-1
        )  # (n, n, 3)
        scaled = self.directions * self.axes[..., None, :]  # (..., 3, 3) = D diag(a)
        pts = np.einsum("...ij,abj->...abi", scaled, sphere)
        return pts + _centre(centre, self.shape)[..., None, None, :]

    def outline(self, plane: str = "XY", n: int = 181, centre: npt.ArrayLike | None = None) -> np.ndarray:
        """Outline of the ellipsoid seen along a coordinate axis (its orthogonal projection).

        The projection of the ellipsoid onto a coordinate plane is the ellipse of the 2 x 2
        sub-matrix of the covariance (the marginal covariance) with the same scale k.  Note
        that for a p-confidence ellipsoid this is the shadow of the 3-D ellipsoid, not the
        2-D p-confidence ellipse (which uses sqrt(chi2.ppf(p, 2))).

        Parameters
        ----------
        plane : {"XY", "XZ", "YZ"}
            The plane projected onto; the returned columns follow its letters.
        n : int, default 181
            Number of points; the first and last coincide (closed curve).
        centre : array_like, shape (..., 3) or (3,), optional
            Centre of the ellipsoid, m (default: the origin).

        Returns
        -------
        points : ndarray, shape (..., n, 2)
            Coordinates in the plane, m.
        """
        i, j = _PLANES[choice(plane, "plane", tuple(_PLANES))]
        n = _check_n(n, 3)
        sub = self.covariance[..., [i, j], :][..., :, [i, j]]
        lam, vec = np.linalg.eigh(sub)
        lam = np.clip(lam, 0.0, None)
        t = np.linspace(0.0, 2.0 * np.pi, n)
        circle = np.stack([np.cos(t), np.sin(t)], axis=-1)  # (n, 2)
        scaled = vec * (self.scale * np.sqrt(lam))[..., None, :]
        pts = np.einsum("...ij,aj->...ai", scaled, circle)
        c = _centre(centre, self.shape)[..., [i, j]]
        return pts + c[..., None, :]


def _check_n(n: object, minimum: int) -> int:
    """A number of mesh points: a whole number >= ``minimum``."""
    n = positive_int(n, "n")
    if n < minimum:
        raise InputError(f"n must be an integer >= {minimum}, got {n!r}")
    return n


def _centre(centre: npt.ArrayLike | None, shape: tuple[int, ...]) -> np.ndarray:
    if centre is None:
        return np.zeros(shape + (3,))
    c = coordinates(centre, 3, "centre")
    try:
        return np.broadcast_to(c, shape + (3,))
    except ValueError:
        raise InputError(f"centre of shape {c.shape} does not fit ellipsoids of batch shape {shape}") from None


def _first(mask: np.ndarray) -> tuple[int, ...]:
    """Index of the first True in a batch mask (``()`` for a single matrix)."""
    return tuple(int(i) for i in np.argwhere(mask)[0]) if mask.ndim else ()


def _check_covariance(covariance: npt.ArrayLike) -> np.ndarray:
    try:
        C = np.array(covariance, dtype=float)
    except (TypeError, ValueError):
        raise InputError("covariance must be a numeric array of shape (..., 3, 3)") from None
    if C.ndim < 2 or C.shape[-2:] != (3, 3):
        raise InputError(f"covariance must have shape (3, 3) or (..., 3, 3), got {C.shape}")
    bad = ~np.isfinite(C).all(axis=(-2, -1))
    if np.any(bad):
        where = np.argwhere(bad)[0].tolist() if bad.ndim else []
        raise InputError(
            f"covariance contains NaN or infinite values ({int(bad.sum())} matrix(es), "
            f"first at index {where}); a point whose intersection failed has a NaN covariance "
            "-- select the points with result.ok first"
        )
    Ct = np.swapaxes(C, -1, -2)
    size = np.abs(C).max(axis=(-2, -1))
    asym = np.abs(C - Ct).max(axis=(-2, -1))
    bad = asym > SYMMETRY_TOLERANCE * size
    if np.any(bad):
        k = _first(bad)
        raise InputError(
            f"covariance is not symmetric (largest |C - C^T| = {float(asym[k]):.3g} against "
            f"max |C| = {float(size[k]):.3g}, at index {list(k)}); a covariance matrix must equal "
            "its transpose"
        )
    return 0.5 * (C + Ct)


def error_ellipsoid(covariance: npt.ArrayLike, probability: float | None = None) -> ErrorEllipsoid:
    """Semi-axes and axis directions of the error ellipsoid of a 3 x 3 covariance matrix.

    The semi-axes are k sqrt(lambda_i), lambda_i the eigenvalues of the covariance, along its
    eigenvectors; k = 1 (standard ellipsoid, containing a normal point error with probability
    0.199) or, with ``probability`` p, k = sqrt(chi2.ppf(p, 3)) (the p-confidence ellipsoid).

    Parameters
    ----------
    covariance : array_like, shape (3, 3) or (..., 3, 3)
        Symmetric positive-definite covariance of (X, Y, Z), m^2 -- e.g.
        ``result.covariance`` of :func:`~photolib.intersection.collinearity_intersection`.
    probability : float, optional
        Confidence level p, 0 < p < 1 (e.g. 0.95). Default: the standard ellipsoid.

    Returns
    -------
    ErrorEllipsoid
        ``axes`` (..., 3) in m, sorted descending; ``directions`` (..., 3, 3) with the axis
        directions as columns; ``surface(n)`` and ``outline(plane)`` give points for plots.

    Raises
    ------
    InputError
        If the shape is not (..., 3, 3), a value is not finite, a matrix is not symmetric
        (relative tolerance :data:`SYMMETRY_TOLERANCE`) or not positive definite, or the
        probability is not in (0, 1).

    Examples
    --------
    A covariance with sigma = 2 cm in X, 1 cm in Y and 3 cm in Z, uncorrelated:

    >>> e = error_ellipsoid(np.diag([0.02, 0.01, 0.03]) ** 2)
    >>> print(np.round(e.axes, 4))
    [0.03 0.02 0.01]
    >>> print(np.round(e.directions, 4))
    [[0. 1. 0.]
     [0. 0. 1.]
     [1. 0. 0.]]
    >>> e95 = error_ellipsoid(np.diag([0.02, 0.01, 0.03]) ** 2, probability=0.95)
    >>> print(round(e95.scale, 4), np.round(e95.axes, 4))
    2.7955 [0.0839 0.0559 0.028 ]
    >>> print(e.surface(10).shape, e.outline("XZ", 50).shape)
    (10, 10, 3) (50, 2)
    """
    C = _check_covariance(covariance)
    if probability is None:
        scale = 1.0
    else:
        probability = check_probability(probability)
        scale = float(np.sqrt(chi2.ppf(probability, 3)))
    lam, vec = np.linalg.eigh(C)  # ascending
    lam, vec = lam[..., ::-1], vec[..., :, ::-1]  # descending
    small = lam[..., -1] <= 3 * np.finfo(float).eps * lam[..., 0]
    if np.any(small):
        k = _first(small)
        raise InputError(
            f"covariance is not positive definite (eigenvalues {np.round(lam[k], 12).tolist()} m^2, "
            f"at index {list(k)}); every direction must have a positive variance -- a singular "
            "covariance means the point is not determined in some direction"
        )
    # sign convention: the largest-magnitude component of each axis direction is positive
    big = np.take_along_axis(vec, np.argmax(np.abs(vec), axis=-2)[..., None, :], axis=-2)
    vec = vec * np.where(big < 0, -1.0, 1.0)
    return ErrorEllipsoid(axes=scale * np.sqrt(lam), directions=vec, covariance=C, probability=probability, scale=scale)


def prior_covariance(result: CollinearityIntersection) -> np.ndarray:
    """A-priori covariance sigma0_prior^2 (A^T P A)^-1 of intersected points.

    The a-posteriori ``result.covariance`` scales the cofactor matrix with the estimated
    sigma0, which rests on only 2n - 3 degrees of freedom (one for a pair) and therefore
    scatters strongly from point to point.  For planning and for comparing geometries the
    a-priori value -- the assumed image precision -- is the stable choice.

    Parameters
    ----------
    result : CollinearityIntersection
        Result of :func:`~photolib.intersection.collinearity_intersection`.

    Returns
    -------
    covariance : ndarray, shape (N, 3, 3)
        m^2 (NaN for points that failed).
    """
    try:
        Q, s = np.asarray(result.cofactor, dtype=float), float(result.sigma0_prior)
    except AttributeError:
        raise InputError(f"expected a CollinearityIntersection result, got {type(result).__name__}") from None
    return s**2 * Q


def minimal_detectable_blunder(
    result: CollinearityIntersection, *, power: float = 0.8, weights: npt.ArrayLike | None = None
) -> np.ndarray:
    """Baarda's minimal detectable blunder of every image coordinate (internal reliability).

    A blunder nabla in observation i changes its residual by r_i nabla only (r_i its redundancy
    number); the rest is absorbed by the point.  The w-test (level ``alpha`` of the
    intersection, critical value ``result.w_critical``) finds it with probability ``power``
    when it is at least

        nabla_0,i = delta_0 sigma_i / sqrt(r_i),   delta_0 = w_critical + z_power,

    with sigma_i = sigma0_prior / sqrt(p_i) the observation's standard deviation
    (delta_0 = 4.13 for alpha = 0.001 and power 0.8).  Observations with r_i ~ 0 are not
    controlled at all: nabla_0 is infinite.

    Parameters
    ----------
    result : CollinearityIntersection
        Result of :func:`~photolib.intersection.collinearity_intersection` (n photos, N points).
    power : float, default 0.8
        Probability of detection, 0 < power < 1.
    weights : array_like, shape (n,) or (n, 2), optional
        The weights given to the intersection (default 1).

    Returns
    -------
    nabla0 : ndarray, shape (N, 2n)
        mm, in the order of ``result.observation_labels`` (inf where r_i ~ 0).

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.intersection import collinearity_intersection
    >>> cam = Camera(0.0, 0.0, 152.0)
    >>> ph = [Photo(cam, 0, 0, 0, x0, y0, 1500, name=nm)
    ...       for nm, (x0, y0) in zip("abc", [(0, 0), (800, 0), (400, 900)])]
    >>> r = collinearity_intersection(ph, [[20.0, 30.0], [-61.0, 30.0], [-20.0, -61.0]])
    >>> print(np.round(minimal_detectable_blunder(r), 3))
    [[0.03  0.028 0.03  0.028 0.025 0.041]]
    """
    try:
        rn = np.asarray(result.redundancy_numbers, dtype=float)
        s0, crit = float(result.sigma0_prior), float(result.w_critical)
    except AttributeError:
        raise InputError(f"expected a CollinearityIntersection result, got {type(result).__name__}") from None
    pw = check_probability(power, "power")
    m = rn.shape[-1]
    if weights is None:
        p = np.ones(m)
    else:
        p = np.asarray(weights, dtype=float)
        p = np.repeat(p, 2) if p.shape == (m // 2,) else p.reshape(-1)
        if p.shape != (m,) or not np.all(np.isfinite(p) & (p > 0)):
            raise InputError(f"weights must be positive with shape ({m // 2},) or ({m // 2}, 2)")
    delta0 = crit + float(norm.ppf(pw))
    out = np.full(rn.shape, np.inf)
    ok = rn > 1e-6
    out[ok] = (delta0 * s0 / np.sqrt(p * np.ones_like(rn)))[ok] / np.sqrt(rn[ok])
    out[np.isnan(rn)] = np.nan
    return out


# ----------------------------------------------------------------------------- normal case


@dataclass(frozen=True)
class NormalCasePrecision:
    """A-priori precision of the normal case (see :func:`normal_case_precision`).

    Attributes
    ----------
    sigma_XY : float or ndarray
        Planimetric standard deviation (H/f) sigma_image, m.
    sigma_Z : float or ndarray
        Height standard deviation (H/B)(H/f) sigma_px, m.
    sigma_parallax : float or ndarray
        The x-parallax standard deviation sigma_px used, mm.
    image_scale : float or ndarray
        Photo scale number m_b = H/f (H in m, f in mm, so m_b = 1000 H/f as a pure number).
    base_height_ratio : float or ndarray
        B/H.
    """

    sigma_XY: float | np.ndarray
    sigma_Z: float | np.ndarray
    sigma_parallax: float | np.ndarray
    image_scale: float | np.ndarray
    base_height_ratio: float | np.ndarray


def _out(a: np.ndarray) -> float | np.ndarray:
    return float(a) if np.ndim(a) == 0 else a


def normal_case_precision(
    H: npt.ArrayLike,
    B: npt.ArrayLike,
    f: npt.ArrayLike,
    sigma_image: npt.ArrayLike,
    *,
    sigma_parallax: npt.ArrayLike | None = None,
) -> NormalCasePrecision:
    """Textbook precision of a point intersected from a vertical stereo pair (normal case).

    In the normal case both photos are vertical, taken from the same height H above the
    point, with the air base B along the image x axes.  Then X = x' H / f and the height
    follows from the x-parallax p = x' - x'' as H = B f / p, and error propagation gives

        sigma_XY = (H / f) sigma_image,
        sigma_Z  = (H / B) (H / f) sigma_px.

    sigma_px is the precision of the x-parallax.  When x' and x'' are measured separately,
    each with ``sigma_image``, sigma_px = sqrt(2) sigma_image (the default); pass
    ``sigma_parallax`` when the parallax is measured directly (stereo measurement with a
    floating mark, where sigma_px ~ sigma_image).  With the default, sigma_Z equals the height
    precision that the least-squares collinearity intersection of the pair gives
    (``sigma0_prior = sigma_image``) for any point of the normal case; its sigma_X, sigma_Y
    lie between (H/f) sigma_image (point below a perspective centre) and
    (H/f) sigma_image / sqrt(2) (point in the middle of the base, seen equally in both photos).

    References: K. Kraus, *Photogrammetry: Geometry from Images and Laser Scans*, vol. 1,
    2nd ed., de Gruyter, 2007, the accuracy of the normal case of stereophotogrammetry;
    P. R. Wolf, B. A. Dewitt, B. E. Wilkinson, *Elements of Photogrammetry with Applications
    in GIS*, 4th ed., McGraw-Hill, 2014, chapter "Stereoscopic parallax" (error evaluation).

    Parameters
    ----------
    H : float or array_like
        Flying height above the point, m (> 0).
    B : float or array_like
        Air base, m (> 0).
    f : float or array_like
        Focal length, mm (> 0).
    sigma_image : float or array_like
        Standard deviation of one image coordinate, mm (>= 0).
    sigma_parallax : float or array_like, optional
        Standard deviation of the x-parallax, mm; default sqrt(2) ``sigma_image``.

    All inputs broadcast against each other.

    Returns
    -------
    NormalCasePrecision
        ``sigma_XY`` and ``sigma_Z`` in m (floats for scalar input, else arrays), plus
        ``sigma_parallax`` (mm), ``image_scale`` (H/f as a scale number) and ``base_height_ratio``.

    Raises
    ------
    InputError
        If H, B or f is not positive or a sigma is negative (or any value is not finite).

    Examples
    --------
    The lecture's pair: H = 1390 m above the point, B = 853 m, f = 152.14 mm, 5 micrometres:

    >>> nc = normal_case_precision(1390.0, 853.0, 152.14, 0.005)
    >>> print(f"1:{nc.image_scale:.0f}  B/H = {nc.base_height_ratio:.3f}  "
    ...       f"sigma_XY = {nc.sigma_XY:.4f} m  sigma_Z = {nc.sigma_Z:.4f} m")
    1:9136  B/H = 0.614  sigma_XY = 0.0457 m  sigma_Z = 0.1053 m
    >>> print(np.round(normal_case_precision(1390.0, [417.0, 834.0, 1390.0], 152.14, 0.005).sigma_Z, 4))
    [0.2153 0.1077 0.0646]
    """
    H = positive_numbers(H, "flying height H", unit="m")
    B = positive_numbers(B, "air base B", unit="m")
    f = positive_numbers(f, "focal length f", unit="mm")
    s = positive_numbers(sigma_image, "sigma_image", unit="mm", allow_zero=True)
    spx = (
        np.sqrt(2.0) * s
        if sigma_parallax is None
        else positive_numbers(sigma_parallax, "sigma_parallax", unit="mm", allow_zero=True)
    )
    try:
        H, B, f, s, spx = np.broadcast_arrays(H, B, f, s, spx)
    except ValueError:
        raise InputError("H, B, f, sigma_image and sigma_parallax must broadcast against each other") from None
    mb = H / f  # m per mm
    return NormalCasePrecision(
        sigma_XY=_out(mb * s),
        sigma_Z=_out(H / B * mb * spx),
        sigma_parallax=_out(spx * 1.0),
        image_scale=_out(1000.0 * mb),
        base_height_ratio=_out(B / H),
    )
