"""Base-to-height ratio against the precision of an intersected point (notebook 04), static and interactive.

A vertical pair (the normal case) at height H above a point in the middle of the base B: the
textbook's sigma_XY = (H/f) sigma and sigma_Z = (H/B)(H/f) sqrt(2) sigma
(:func:`photolib.normal_case_precision`) beside the error ellipsoid that the least-squares
intersection gives (:func:`photolib.collinearity_intersection`, :func:`photolib.prior_covariance`,
:func:`photolib.error_ellipsoid`).

- :func:`normal_case_pair`: the pair and its intersected mid-base point for one B/H;
- :func:`base_height_figure`: the static figure (what the book and nbval see) for one B/H;
- :func:`base_height_explorer`: the same figure under a B/H slider (ipywidgets), for a student to play;
- :func:`precision_against_base`: the adjustment's sigma against B/H and the intersection angle.
"""

from __future__ import annotations

from dataclasses import dataclass

import ipywidgets as widgets
import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter, ScalarFormatter

from photolib import (
    Camera,
    Photo,
    collinearity,
    collinearity_intersection,
    error_ellipsoid,
    normal_case_precision,
    prior_covariance,
)
from photolib.precision import ErrorEllipsoid
from photolib.report import fmt

__all__ = ["NormalCasePair", "normal_case_pair", "base_height_figure", "base_height_explorer", "precision_against_base"]


@dataclass
class NormalCasePair:
    """A vertical pair and its intersected mid-base point (see :func:`normal_case_pair`).

    Attributes
    ----------
    photos : tuple of Photo
        Left and right photo, both vertical at the same height.
    point : ndarray, shape (3,)
        The ground point in the middle of the base, m.
    ellipsoid : ErrorEllipsoid
        Its a-priori error ellipsoid (scale ``probability``), m.
    intersection_angle : float
        Angle between the two rays at the point, degrees.
    """

    photos: tuple[Photo, Photo]
    point: np.ndarray
    ellipsoid: ErrorEllipsoid
    intersection_angle: float


def normal_case_pair(
    b_over_h: float,
    camera: Camera,
    *,
    H: float = 1390.0,
    z: float = 210.0,
    sigma_image: float = 0.005,
    probability: float | None = None,
) -> NormalCasePair:
    """Intersect the mid-base point of a vertical pair with base ``b_over_h * H``.

    Parameters
    ----------
    b_over_h : float
        Base-to-height ratio B/H.
    camera : Camera
    H : float
        Flying height above the point, m.
    z : float
        Height of the point, m.
    sigma_image : float
        Precision of one image coordinate, mm (the a-priori sigma0 of the adjustment).
    probability : float, optional
        Confidence level of the ellipsoid (default: the standard ellipsoid).

    Examples
    --------
    >>> from photolib import Camera
    >>> pair = normal_case_pair(0.614, Camera(x0=0.008, y0=-0.012, f=152.14), sigma_image=0.005)
    >>> print(fmt(pair.ellipsoid.sigma[2], 4), fmt(pair.intersection_angle, 1))
    0.1052 34.1
    """
    left = Photo(camera, 0.0, 0.0, 0.0, 1000.0, 1000.0, z + H, unit="deg", name="L")
    right = left.replace(X0=1000.0 + b_over_h * H, name="R")
    point = np.array([1000.0 + b_over_h * H / 2, 1000.0, z])
    xy = np.stack([collinearity(left, point), collinearity(right, point)])
    res = collinearity_intersection([left, right], xy, sigma0_prior=sigma_image)
    ellipsoid = error_ellipsoid(prior_covariance(res)[0], probability)
    return NormalCasePair((left, right), point, ellipsoid, float(res.intersection_angle[0]))


def base_height_figure(
    b_over_h: float,
    camera: Camera,
    H: float = 1390.0,
    sigma_image: float = 0.005,
    ratios: npt.ArrayLike = (0.1, 1.3),
) -> tuple[Figure, np.ndarray]:
    """The precision of the normal case at one B/H: the textbook curves with B/H marked (left), the
    95 % error ellipsoid of the mid-base point seen along Y, with the two rays' directions (right).

    The right panel keeps the same limits for every B/H in ``ratios`` (those of the smallest), so
    the ellipse visibly shrinks as the base grows. Units: cm.
    """
    lo, hi = float(np.min(ratios)), float(np.max(ratios))
    pair = normal_case_pair(b_over_h, camera, H=H, sigma_image=sigma_image, probability=0.95)
    widest = normal_case_pair(lo, camera, H=H, sigma_image=sigma_image, probability=0.95)
    fine = np.linspace(lo, hi, 200)
    nc = normal_case_precision(H, fine * H, camera.f, sigma_image)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.5, 3.8), gridspec_kw={"width_ratios": [1.3, 1]})
    ax.plot(fine, nc.sigma_Z * 100, "k-", lw=1.2, label="$\\sigma_Z$ normal case")
    ax.axhline(
        float(np.ravel(nc.sigma_XY)[0]) * 100 / np.sqrt(2), color="tab:blue", lw=1.2, label="$\\sigma_X$ mid-base point"
    )
    ax.axvline(b_over_h, color="tab:red", lw=1, ls="--")
    ax.plot(b_over_h, pair.ellipsoid.sigma[2] / pair.ellipsoid.scale * 100, "o", color="tab:red", label="adjustment")
    _log_cm_axis(ax, "base-to-height ratio B/H", "")
    ax.set_title(f"B/H = {fmt(b_over_h, 2)}, rays meet at {fmt(pair.intersection_angle, 1)} deg", fontsize=10)
    outline = pair.ellipsoid.outline("XZ") * 100
    bx.fill(outline[:, 0], outline[:, 1], color="tab:red", alpha=0.25, label="95 % ellipsoid (along Y)")
    reach = np.abs(widest.ellipsoid.outline("XZ") * 100).max() * 1.1
    for photo in pair.photos:
        d = photo.centre - pair.point
        d = d / np.hypot(d[0], d[2]) * reach
        bx.plot([-d[0], d[0]], [-d[2], d[2]], color="0.4", lw=0.8)
    bx.plot([], [], color="0.4", lw=0.8, label="ray directions")
    bx.set_xlim(-reach, reach)
    bx.set_ylim(-reach, reach)
    bx.set_aspect("equal")
    bx.set_xlabel("X error (cm)")
    bx.set_ylabel("Z error (cm)")
    sz = fmt(pair.ellipsoid.sigma[2] / pair.ellipsoid.scale * 100, 1)
    bx.set_title(f"95 % error ellipsoid of the point ($\\sigma_Z$ = {sz} cm)", fontsize=10)
    bx.legend(fontsize=7, loc="lower right", framealpha=0.9)
    fig.tight_layout()
    return fig, np.array([ax, bx])


def base_height_explorer(
    camera: Camera, H: float = 1390.0, sigma_image: float = 0.005, value: float = 0.6
) -> widgets.interactive:
    """:func:`base_height_figure` under a B/H slider from 0.1 to 1.3 (ipywidgets).

    Display the returned widget as a cell's last expression. Its output depends on the slider, so
    the cell starts with ``# NBVAL_IGNORE_OUTPUT``; the static figure beside it is the one checked.
    """

    def draw(b_over_h: float) -> None:
        base_height_figure(b_over_h, camera, H, sigma_image)
        plt.show()

    slider = widgets.FloatSlider(value=value, min=0.1, max=1.3, step=0.05, description="B/H", continuous_update=False)
    return widgets.interactive(draw, b_over_h=slider)


def _log_cm_axis(ax: Axes, xlabel: str, title: str) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel("standard deviation (cm)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title(title)
    ax.set_yticks([3, 5, 10, 20, 50])
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())


def precision_against_base(
    ratios: npt.ArrayLike,
    angle: npt.ArrayLike,
    sigma_adj: np.ndarray,
    camera: Camera,
    H: float,
    sigma_image: float,
    lecture: tuple[float, float],
) -> tuple[Figure, np.ndarray]:
    """Notebook 04: the adjustment's sigma_X, sigma_Z (``sigma_adj`` (n, 3), m) against B/H with the
    textbook curve, and against the intersection angle (``angle`` (n,), deg); ``lecture`` is the
    lecture's pair as (B/H, sigma_Z in m)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.5, 3.8))
    fine = np.linspace(0.08, 1.35, 200)
    curve = normal_case_precision(H, fine * H, camera.f, sigma_image).sigma_Z * 100
    ax1.plot(fine, curve, "k-", lw=1, label="normal case (H/B)(H/f)$\\sqrt{2}\\sigma$")
    ax1.plot(ratios, sigma_adj[:, 2] * 100, "o", color="tab:red", ms=4, label="$\\sigma_Z$ adjustment")
    ax1.plot(ratios, sigma_adj[:, 0] * 100, "s", color="tab:blue", ms=3, label="$\\sigma_X$ adjustment")
    ax1.plot(lecture[0], lecture[1] * 100, "*", color="k", ms=11, label="lecture's pair, point 1")
    _log_cm_axis(ax1, "base-to-height ratio B/H", f"precision against B/H (H = {fmt(H, 0)} m)")
    ax2.plot(angle, sigma_adj[:, 2] * 100, "o-", color="tab:red", ms=4, label="$\\sigma_Z$")
    ax2.plot(angle, sigma_adj[:, 0] * 100, "s-", color="tab:blue", ms=3, label="$\\sigma_X$")
    _log_cm_axis(ax2, "intersection angle (deg)", "precision against the intersection angle")
    fig.tight_layout()
    return fig, np.array([ax1, ax2])
