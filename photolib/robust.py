"""Wrong ground control points: Baarda's data snooping and RANSAC on the space resection.

A GCP list often holds a mistake: a typing error in a coordinate, a point measured on the wrong
feature. :func:`data_snooping` runs the resection, rejects the GCP whose image coordinate has the
largest significant w-test and repeats; :func:`ransac_resection` fits every minimal set (3 GCPs for
the collinearity resection, 6 for the DLT), keeps the largest consensus and re-fits with it -- robust
even when a blunder is so large that it distorts every residual of the full adjustment.

Conventions as in :mod:`photolib.resection`: image coordinates in mm, ground coordinates in m,
a-priori sigma of an image coordinate 0.005 mm, w-test at alpha = 0.001.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ._checks import choice, instance_of, positive_int, positive_number
from .adjustment import DEFAULT_SIGMA0_MM
from .collinearity import collinearity, depth
from .dlt import DltParameters, dlt_projection
from .dlt_resection import DLT_PLANARITY_TOL, DltResection, dlt_resection
from .errors import GeometryError, InsufficientControlError, PhotolibError
from .gcp import MIN_POINTS, gcp_arrays
from .orientation import Camera, Photo
from .resection import SpaceResection, similarity_initial_values, space_resection
from .resection_lsq import gauss_newton, photo_from_parameters

__all__ = [
    "Rejection",
    "DataSnooping",
    "data_snooping",
    "RansacResection",
    "ransac_resection",
]


# ----------------------------------------------------------------------------- data snooping


@dataclass
class Rejection:
    """A GCP rejected by data snooping: its id, the coordinate with the largest |w| and that w."""

    point: str
    axis: str
    w: float


@dataclass
class DataSnooping:
    """Result of :func:`data_snooping`.

    Attributes
    ----------
    resection : SpaceResection
        The final fit, without the rejected GCPs.
    rounds : list of SpaceResection
        Every fit, the first with all GCPs.
    rejected : list of Rejection
        In the order of rejection.
    kept : ndarray of bool, shape (N,)
        GCPs used in the final fit.
    point_ids : list of str
        All GCP ids.
    """

    resection: SpaceResection
    rounds: list[SpaceResection]
    rejected: list[Rejection]
    kept: np.ndarray
    point_ids: list[str]

    @property
    def clean(self) -> bool:
        """True when the final fit passes every w-test."""
        return self.resection.suspect is None


def data_snooping(
    camera: Camera,
    xy: npt.ArrayLike,
    ground: npt.ArrayLike,
    *,
    ids: Sequence[object] | None = None,
    min_points: int = 4,
    max_rejections: int | None = None,
    **kwargs: Any,
) -> DataSnooping:
    """Baarda's data snooping on the space resection: reject the worst GCP while its w-test fails.

    Each round runs :func:`~photolib.resection.space_resection`; if the largest |w| of an image coordinate exceeds the
    critical value (3.29 at alpha = 0.001), its GCP is taken out and the resection repeated. The
    w-test assumes one blunder at a time and the a-priori sigma0 (``sigma0_prior``) to be right.

    Parameters
    ----------
    camera : Camera
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.
    ids : sequence of str, optional
    min_points : int
        Never go below this many GCPs (default 4: redundancy 2, the least that localises a blunder).
    max_rejections : int, optional
        Stop after this many rejections (default: no limit).
    **kwargs
        Passed to :func:`~photolib.resection.space_resection` (``sigma0_prior``, ``alpha``, ``initial``, ...).

    Returns
    -------
    DataSnooping

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0, 0, 152.0)
    >>> truth = Photo(cam, 1, -2, 45, 1000, 1000, 1500, unit="deg")
    >>> ground = np.array([[x, y, 100 + (x * y) % 97] for x in (400, 1000, 1600) for y in (400, 1000, 1600)])
    >>> xy = collinearity(truth, ground)
    >>> xy[4, 0] += 0.08                 # a blunder of 80 micrometres in x of point "5"
    >>> r = data_snooping(cam, xy, ground)
    >>> [(j.point, j.axis) for j in r.rejected], r.clean
    ([('5', 'x')], True)
    """
    instance_of(camera, Camera, "camera")
    xy, g, ids = gcp_arrays(xy, ground, ids, "collinearity")
    kept = np.ones(len(xy), dtype=bool)
    rounds, rejected = [], []
    while True:
        idx = np.flatnonzero(kept)
        sub_kwargs = dict(kwargs)
        if sub_kwargs.get("weights") is not None:
            sub_kwargs["weights"] = np.asarray(sub_kwargs["weights"], dtype=float)[idx]
        r = space_resection(camera, xy[idx], g[idx], ids=[ids[i] for i in idx], **sub_kwargs)
        rounds.append(r)
        if r.suspect is None or len(idx) - 1 < min_points:
            break
        if max_rejections is not None and len(rejected) >= max_rejections:
            break
        pid, axis, w = r.suspect
        rejected.append(Rejection(point=pid, axis=axis, w=w))
        kept[ids.index(pid)] = False
    return DataSnooping(resection=rounds[-1], rounds=rounds, rejected=rejected, kept=kept, point_ids=ids)


# ----------------------------------------------------------------------------- RANSAC


@dataclass
class RansacResection:
    """Result of :func:`ransac_resection`.

    Attributes
    ----------
    resection : SpaceResection or DltResection
        The fit with all inliers.
    method : str
        "collinearity" or "dlt".
    inliers : ndarray of bool, shape (N,)
    outliers : list of str
        Ids of the GCPs outside the consensus set.
    best_sample : tuple of str
        The minimal set whose model had the largest consensus.
    residual_norms : ndarray, shape (N,)
        |image residual| of every GCP (outliers included) under the final fit, mm.
    threshold : float
        Inlier threshold on the image residual length, mm.
    trials : int
        Minimal sets fitted.
    exhaustive : bool
        Whether every minimal set was tried (else a seeded random sample of them).
    seed : int
    point_ids : list of str
    """

    resection: SpaceResection | DltResection
    method: str
    inliers: np.ndarray
    outliers: list[str]
    best_sample: tuple[str, ...]
    residual_norms: np.ndarray
    threshold: float
    trials: int
    exhaustive: bool
    seed: int
    point_ids: list[str]


def _residual_norms(model: DltParameters | Photo, xy: np.ndarray, g: np.ndarray) -> np.ndarray:
    """|image residual| of every GCP under a DLT or a photo, mm (inf behind the photo's camera)."""
    if isinstance(model, DltParameters):
        return np.linalg.norm(dlt_projection(model, g) - xy, axis=1)
    res = np.linalg.norm(collinearity(model, g, check=False) - xy, axis=1)
    res[depth(model, g) >= 0] = np.inf
    return res


def _minimal_model(
    method: str, camera: Camera, xy: np.ndarray, g: np.ndarray, ids: list[str], planarity_tol: float
) -> DltParameters | Photo:
    """The model of a minimal set: its DLT, or the photo resected from the similarity start."""
    if method == "dlt":
        return dlt_resection(xy, g, ids=ids, planarity_tol=planarity_tol).params
    p0 = similarity_initial_values(camera, xy, g).parameters
    p, _, _ = gauss_newton(
        camera,
        xy,
        g,
        p0,
        np.ones(2 * len(xy)),
        tol=1e-4,
        tol_angle=1e-7,
        max_iter=15,
        max_halvings=4,
        ids=ids,
        keep=False,
    )
    return photo_from_parameters(camera, p)


def _minimal_sets(n: int, k: int, max_trials: int, seed: int) -> tuple[list[tuple[int, ...]], bool]:
    """All k-subsets of n GCPs if there are at most ``max_trials``, else that many seeded random ones."""
    if math.comb(n, k) <= max_trials:
        return list(itertools.combinations(range(n), k)), True
    rng = np.random.default_rng(seed)
    return [tuple(sorted(rng.choice(n, size=k, replace=False).tolist())) for _ in range(max_trials)], False


def _consensus(
    samples: list[tuple[int, ...]],
    fit: Callable[[list[int]], DltParameters | Photo],
    xy: np.ndarray,
    g: np.ndarray,
    thr: float,
) -> tuple[tuple[int, ...], np.ndarray, int] | None:
    """The minimal set with the largest consensus (ties: smaller truncated cost), its inliers, the trials."""
    best, trials = None, 0
    for s in samples:
        try:
            model = fit(list(s))
        except PhotolibError:
            continue
        trials += 1
        res = _residual_norms(model, xy, g)
        inl = res <= thr
        score = (int(inl.sum()), -float(np.sum(np.minimum(res, thr) ** 2)))
        if best is None or score > best[0]:
            best = (score, s, inl)
    if best is None:
        return None
    return best[1], best[2], trials


def ransac_resection(
    camera: Camera | None,
    xy: npt.ArrayLike,
    ground: npt.ArrayLike,
    *,
    ids: Sequence[object] | None = None,
    method: str = "collinearity",
    threshold: float | None = None,
    max_trials: int = 500,
    seed: int = 0,
    sigma0_prior: float = DEFAULT_SIGMA0_MM,
    planarity_tol: float = DLT_PLANARITY_TOL,
    **kwargs: Any,
) -> RansacResection:
    """RANSAC over minimal sets of GCPs: find the GCPs that disagree with the consensus, re-fit without them.

    Every minimal set (3 GCPs for the collinearity resection from the similarity start, 6 for the DLT)
    gives a model; the GCPs whose image residual under that model is at most ``threshold`` are its
    consensus set. The largest consensus set wins (ties: the smaller sum of squared inlier residuals);
    the final fit uses all its GCPs. When there are at most ``max_trials`` minimal sets they are all
    tried (deterministic); otherwise ``max_trials`` sets are drawn with ``numpy.random.default_rng(seed)``
    (deterministic for a given seed). Minimal sets that are degenerate or whose fit fails are skipped.

    Assumptions: most GCPs are right; the outliers are larger than ``threshold``; for "collinearity",
    a near-vertical photo (minimal sets start from the similarity); the threshold exceeds the
    noise propagated through a minimal set (default 20 sigma0_prior = 0.1 mm).

    Parameters
    ----------
    camera : Camera or None
        Calibrated camera (not used by the DLT).
    xy : array_like, shape (N, 2)
        Image coordinates, mm.
    ground : array_like, shape (N, 3)
        Ground coordinates, m.
    ids : sequence of str, optional
    method : {"collinearity", "dlt"}
    threshold : float, optional
        Inlier threshold on |v| of a GCP, mm (default 20 * sigma0_prior).
    max_trials : int
        Largest number of minimal sets fitted.
    seed : int
        Seed of the random sampling (used only when not exhaustive).
    sigma0_prior : float
        A-priori sigma of an image coordinate, mm.
    planarity_tol : float
        DLT only, see :func:`~photolib.dlt_resection.dlt_resection`.
    **kwargs
        Passed to the final :func:`~photolib.resection.space_resection`.

    Returns
    -------
    RansacResection

    Raises
    ------
    InsufficientControlError
        Fewer GCPs than a minimal set plus one.
    GeometryError
        No minimal set found a consensus of more than its own points.

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib.collinearity import collinearity
    >>> cam = Camera(0, 0, 152.0)
    >>> truth = Photo(cam, 1, -2, 180, 1000, 1000, 1500, unit="deg")
    >>> ground = np.array([[x, y, 100 + (x * y) % 97] for x in (400, 1000, 1600) for y in (400, 1000, 1600)])
    >>> xy = collinearity(truth, ground)
    >>> xy[2] += [0.3, -0.2]             # point "3" is wrong
    >>> r = ransac_resection(cam, xy, ground)
    >>> r.outliers, r.exhaustive
    (['3'], True)
    """
    choice(method, "method", ("collinearity", "dlt"))
    if method == "collinearity":
        instance_of(camera, Camera, "camera")
    xy, g, ids = gcp_arrays(xy, ground, ids, method)
    k, n = MIN_POINTS[method], len(xy)
    if n < k + 1:
        raise InsufficientControlError(
            f"RANSAC with the {method} model needs at least {k + 1} GCPs (a minimal "
            f"set of {k} and one to check it), got {n}"
        )
    thr = positive_number(20 * sigma0_prior if threshold is None else threshold, "threshold", unit="mm")
    samples, exhaustive = _minimal_sets(n, k, positive_int(max_trials, "max_trials"), seed)

    def fit(idx: list[int]) -> DltParameters | Photo:
        return _minimal_model(method, camera, xy[idx], g[idx], [ids[i] for i in idx], planarity_tol)

    found = _consensus(samples, fit, xy, g, thr)
    if found is None or found[1].sum() <= k:
        raise GeometryError(
            f"RANSAC found no consensus: no minimal set of {k} GCPs agrees with any other GCP "
            f"within {thr:g} mm; check the GCPs, the camera, or raise the threshold"
        )
    s, inl, trials = found
    idx = np.flatnonzero(inl)
    sub_ids = [ids[i] for i in idx]
    if method == "dlt":
        final = dlt_resection(xy[idx], g[idx], ids=sub_ids, planarity_tol=planarity_tol)
        norms_all = np.linalg.norm(dlt_projection(final.params, g) - xy, axis=1)
    else:
        final = space_resection(camera, xy[idx], g[idx], ids=sub_ids, sigma0_prior=sigma0_prior, **kwargs)
        norms_all = np.linalg.norm(collinearity(final.photo, g, check=False) - xy, axis=1)
    return RansacResection(
        resection=final,
        method=method,
        inliers=inl,
        outliers=[ids[i] for i in np.flatnonzero(~inl)],
        best_sample=tuple(ids[i] for i in s),
        residual_norms=norms_all,
        threshold=thr,
        trials=trials,
        exhaustive=exhaustive,
        seed=int(seed),
        point_ids=ids,
    )
