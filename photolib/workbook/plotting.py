"""Plot helpers of notebook 09 (the NGI photos): hillshade, footprints, matches, maps on the DEM.

Each helper draws into a given matplotlib axes and returns what it drew (so that a notebook cell can
add a colour bar or a legend); none calls ``plt.show()``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes

from photolib import DEM, Georeference, Project, image_footprint

__all__ = [
    "extent",
    "ground_axes",
    "hillshade",
    "plot_hillshade",
    "plot_footprints",
    "plot_matches",
    "plot_on_dem",
    "where_in_photos",
]


def extent(georef: Georeference) -> tuple[float, float, float, float]:
    """The grid's cell edges as matplotlib's ``imshow`` extent (left, right, bottom, top), m."""
    xmin, ymin, xmax, ymax = georef.bounds
    return xmin, xmax, ymin, ymax


def ground_axes(ax: Axes) -> None:
    """Axes in ground coordinates: X, Y labels in m, plain tick labels (no offset), small fonts."""
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.set_xlabel("X (m)", fontsize=8)
    ax.set_ylabel("Y (m)", fontsize=8)
    ax.tick_params(labelsize=6)


def hillshade(dem: DEM, *, azimuth: float = 315.0, altitude: float = 45.0) -> np.ndarray:
    """Lambertian hillshade of the DEM in [0, 1], shape dem.shape (sun from ``azimuth``, ``altitude`` deg)."""
    gy, gx = np.gradient(np.nan_to_num(dem.heights, nan=np.nanmean(dem.heights)), dem.cell_size)
    az, alt = np.radians(azimuth), np.radians(altitude)
    normal = np.stack([-gx, gy, np.ones_like(gx)]) / np.sqrt(gx**2 + gy**2 + 1.0)  # rows run south: +Y is -row
    sun = np.array([np.sin(az) * np.cos(alt), np.cos(az) * np.cos(alt), np.sin(alt)])
    return np.clip(np.tensordot(sun, normal, axes=1), 0.0, 1.0)


def plot_hillshade(ax: Axes, dem: DEM) -> None:
    """The DEM's hillshade in grey under its heights in a light terrain colour map, in ground coordinates."""
    ax.imshow(hillshade(dem), cmap="gray", extent=extent(dem.georef), interpolation="bilinear")
    ax.imshow(dem.heights, cmap="terrain", alpha=0.35, extent=extent(dem.georef), interpolation="bilinear")
    ground_axes(ax)


def plot_footprints(ax: Axes, project: Project, photo_ids: Sequence[str], height: float) -> None:
    """Each photo's footprint on the plane Z = ``height`` (m), its nadir point and its first image row."""
    for k, pid in enumerate(photo_ids):
        photo, sensor = project.photo(pid), project.sensor(pid)
        corners = image_footprint(photo, sensor, height)[:, :2]
        ring = np.vstack([corners, corners[:1]])
        color = f"C{k}"
        ax.plot(ring[:, 0], ring[:, 1], color=color, lw=1.5, label=f"{pid}")
        ax.plot(corners[:2, 0], corners[:2, 1], color=color, lw=4, alpha=0.6)  # image row 0
        ax.plot(photo.X0, photo.Y0, "+", color=color, ms=10, mew=2)
    ax.legend(fontsize=7, loc="upper right", title="photo (thick: image row 0)", title_fontsize=7)


def plot_matches(
    axes: Sequence[Axes],
    images: Sequence[np.ndarray],
    inliers: Sequence[np.ndarray],
    rejected: Sequence[np.ndarray],
    names: Sequence[str],
) -> None:
    """Two photos side by side with the RANSAC inliers (dots) and the rejected matches (red crosses).

    ``inliers`` and ``rejected`` hold (row, col) pixels per photo, shape (k, 2) each.
    """
    for ax, image, good, bad, name in zip(axes, images, inliers, rejected, names, strict=True):
        ax.imshow(image, interpolation="bilinear")
        ax.plot(good[:, 1], good[:, 0], ".", color="yellow", ms=2, label=f"{len(good)} inliers")
        ax.plot(bad[:, 1], bad[:, 0], "x", color="red", ms=5, mew=1.2, label=f"{len(bad)} rejected by RANSAC")
        ax.set_title(f"photo {name}", fontsize=9)
        ax.set_axis_off()
    axes[0].legend(fontsize=7, loc="lower left", framealpha=0.9)


def where_in_photos(names: Sequence[str], pixels: Sequence[np.ndarray], shape: tuple[int, int]) -> str:
    """Where points lie in each photo, said from their pixels: the columns and rows they span.

    ``pixels`` holds (row, col) per photo, shape (k, 2) each; ``shape`` is the photos' (rows, cols).
    A span of more than 90 % of the rows or columns is called "all rows" or "all columns".

    Examples
    --------
    >>> where_in_photos(["a"], [np.array([[5.0, 420.0], [1100.0, 630.0]])], (1152, 640))
    'columns 420-630 of a (the right side), all rows'
    """
    parts, all_rows, all_cols = [], True, True
    for name, px in zip(names, pixels, strict=True):
        (r0, c0), (r1, c1) = np.min(px, axis=0), np.max(px, axis=0)
        all_rows &= bool(r1 - r0 > 0.9 * shape[0])
        all_cols &= bool(c1 - c0 > 0.9 * shape[1])
        side = "left" if c1 < shape[1] / 2 else "right" if c0 > shape[1] / 2 else "middle"
        if c1 - c0 > 0.9 * shape[1]:
            parts.append(f"rows {r0:.0f}-{r1:.0f} of {name}")
        else:
            parts.append(f"columns {c0:.0f}-{c1:.0f} of {name} (the {side} side)")
    return ", ".join(parts) + (", all rows" if all_rows else ", all columns" if all_cols else "")


def plot_on_dem(
    ax: Axes,
    dem: DEM,
    xy: npt.ArrayLike,
    values: npt.ArrayLike,
    *,
    limit: float,
    label: str,
    marks: Mapping[str, npt.ArrayLike] | None = None,
):
    """Points coloured by ``values`` (clipped to +-``limit``) on the DEM's hillshade; ``marks``: named points circled.

    Returns the scatter (for a colour bar).
    """
    xy = np.asarray(xy, dtype=float)
    ax.imshow(hillshade(dem), cmap="gray", extent=extent(dem.georef), interpolation="bilinear")
    sc = ax.scatter(xy[:, 0], xy[:, 1], c=values, s=6, cmap="RdBu_r", vmin=-limit, vmax=limit, label=label)
    for name, p in (marks or {}).items():
        p = np.asarray(p, dtype=float)
        ax.plot(p[0], p[1], "o", mfc="none", mec="k", ms=12, mew=1.5)
        ax.annotate(name, p[:2], xytext=(6, 6), textcoords="offset points", fontsize=7)
    ground_axes(ax)
    return sc
