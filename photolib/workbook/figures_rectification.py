"""The figures of the rectification lessons (notebooks 06-08), one documented function each.

As in :mod:`photolib.workbook.figures`, each function only draws what the notebook computed and
returns the figure and its axes; the cell ends with ``plt.show()``.

- 06: :func:`grid_on_relief`, :func:`resampling_stencils`, :func:`resampling_crops`,
  :func:`relief_displacement_arrows`;
- 07: :func:`difference_maps`, :func:`ridge_section`, :func:`occlusion_panels`;
- 08: :func:`gcp_count_figure`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.colors import LightSource, ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Polygon, Rectangle

from photolib import DEM, Georeference, Photo
from photolib.report import fmt

__all__ = [
    "LIGHT",
    "grid_on_relief",
    "resampling_stencils",
    "resampling_crops",
    "relief_displacement_arrows",
    "difference_maps",
    "ridge_section",
    "occlusion_panels",
    "gcp_count_figure",
]

LIGHT = LightSource(azdeg=315, altdeg=45)
"""The light of the shaded-relief backgrounds: from the north-west, 45 degrees high."""

GREY = dict(cmap="gray", vmin=0, vmax=255, interpolation="nearest")


def _dem_extent(dem: DEM) -> tuple[float, float, float, float]:
    xmin, ymin, xmax, ymax = dem.bounds
    return xmin, xmax, ymin, ymax


def _map_axes(ax: Axes, title: str, legend_loc: str) -> None:
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    ax.legend(loc=legend_loc, fontsize=7 if legend_loc == "lower right" else 8, framealpha=0.9)
    ax.set_title(title, fontsize=10)


# ----------------------------------------------------------------------------------------- 06


def grid_on_relief(dem: DEM, photo: Photo, corners: np.ndarray, grid: Georeference) -> tuple[Figure, Axes]:
    """Notebook 06, steps 1-3: the photo's corners on the mean-height plane (UL, UR, LR, LL) and the
    output grid's extent, on the shaded relief. ``corners`` (4, >= 2), m."""
    relief = LIGHT.shade(
        dem.heights,
        cmap=plt.cm.gist_earth,
        vert_exag=2,
        blend_mode="soft",
        dx=dem.cell_size,
        dy=dem.cell_size,
        vmin=60,
        vmax=300,
    )[..., :3]
    extent = _dem_extent(dem)
    fig, ax = plt.subplots(figsize=(6.4, 5.4))
    ax.imshow(relief[::2, ::2], extent=extent, interpolation="nearest")
    xmin, ymin, xmax, ymax = grid.bounds
    label = f"grid extent ({grid.shape[1]} x {grid.shape[0]} cells)"
    ax.add_patch(Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, fill=False, ec="k", lw=1.4, ls="--", label=label))
    label = "image corners on the plane Z = mean"
    ax.add_patch(Polygon(corners[:, :2], closed=True, fill=False, ec="tab:red", lw=1.8, label=label))
    for name, (X, Y) in zip(("UL", "UR", "LR", "LL"), corners[:, :2]):
        ax.annotate(
            name, (X, Y), textcoords="offset points", xytext=(4, 4), color="tab:red", fontsize=9, fontweight="bold"
        )
    ax.plot(photo.X0, photo.Y0, "+", color="k", ms=12, mew=2, label="nadir (X0, Y0)")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    _map_axes(ax, "steps 1-3: photo 1's corners on the mean-height plane, and the grid", "lower right")
    fig.tight_layout()
    return fig, ax


def resampling_stencils(
    rectified: np.ndarray, photo_image: np.ndarray, cell: tuple[int, int], xy: tuple[float, float], pixel: npt.ArrayLike
) -> tuple[Figure, np.ndarray]:
    """Notebook 06, steps 4-5: one cell of the rectified grid and, in the photo, where collinearity
    puts it with the 2 x 2 bilinear and 4 x 4 bicubic stencils around it.

    ``cell`` (row, col) of the grid, ``xy`` its ground (X, Y) in m, ``pixel`` its (row, col) in the photo.
    """
    row, col = cell
    prow, pcol = (float(v) for v in pixel)
    r0, c0 = int(np.floor(prow)), int(np.floor(pcol))
    win = 6
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 4.2))
    extent = (col - win - 0.5, col + win + 0.5, row + win + 0.5, row - win - 0.5)
    ax.imshow(rectified[row - win : row + win + 1, col - win : col + win + 1], extent=extent, **GREY)
    ax.add_patch(Rectangle((col - 0.5, row - 0.5), 1, 1, fill=False, ec="tab:red", lw=2))
    ax.set_title(f"rectified grid: cell [{row}, {col}]\n(X, Y) = ({fmt(xy[0], 1)}, {fmt(xy[1], 1)}) m", fontsize=9)
    ax.set_xlabel("grid col")
    ax.set_ylabel("grid row")
    extent = (c0 - win - 0.5, c0 + win + 1.5, r0 + win + 1.5, r0 - win - 0.5)
    bx.imshow(photo_image[r0 - win : r0 + win + 2, c0 - win : c0 + win + 2], extent=extent, **GREY)
    label = "4 x 4 bicubic stencil (centres)"
    bx.add_patch(Rectangle((c0 - 1, r0 - 1), 3, 3, fill=False, ec="tab:orange", lw=1.5, ls="--", label=label))
    bx.add_patch(Rectangle((c0, r0), 1, 1, fill=False, ec="tab:cyan", lw=1.5, label="2 x 2 bilinear stencil (centres)"))
    bx.plot(pcol, prow, "x", color="tab:red", ms=10, mew=2, label="collinearity position")
    bx.set_title(f"photo 1: row {fmt(prow, 3)}, col {fmt(pcol, 3)}", fontsize=9)
    bx.set_xlabel("photo col (px)")
    bx.set_ylabel("photo row (px)")
    bx.legend(fontsize=7, loc="lower left", framealpha=0.9)
    fig.tight_layout()
    return fig, np.array([ax, bx])


def resampling_crops(
    images: Mapping[str, np.ndarray], truth: np.ndarray, rms: Mapping[str, float], corner: tuple[int, int], n: int = 40
) -> tuple[Figure, np.ndarray]:
    """Notebook 06: an n x n crop of the rectified flat scene per resampling method beside the truth
    (top row) and their differences from the truth, and bicubic minus bilinear (bottom row).

    ``images`` maps each method of ``photolib.RESAMPLING`` to its rectified image; ``rms`` to its RMS
    difference from the truth; ``corner`` (row, col) is the crop's upper-left cell.
    """
    r0, c0 = corner
    crop = (slice(r0, r0 + n), slice(c0, c0 + n))
    diff = dict(cmap="RdBu_r", vmin=-40, vmax=40, interpolation="nearest")
    fig, axes = plt.subplots(2, len(images) + 1, figsize=(9, 4.9))
    for ax, bx, (m, image) in zip(axes[0], axes[1], images.items()):
        ax.imshow(image[crop], **GREY)
        ax.set_title(f"{m}", fontsize=9)
        im = bx.imshow(image[crop].astype(float) - truth[crop], **diff)
        bx.set_title(f"{m} - truth\nRMS {fmt(rms[m], 1)}", fontsize=8)
    axes[0, -1].imshow(truth[crop], **GREY)
    axes[0, -1].set_title("ground truth", fontsize=9)
    axes[1, -1].imshow(images["bicubic"][crop].astype(float) - images["bilinear"][crop], **diff)
    axes[1, -1].set_title("bicubic - bilinear\n", fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.5, label="grey-value difference (row 2)")
    fig.suptitle(f"{n} x {n} cells of the rectified flat scene (cells [{r0}:{r0 + n}, {c0}:{c0 + n}])", fontsize=10)
    return fig, axes


def relief_displacement_arrows(
    dem: DEM, photo: Photo, ground: np.ndarray, displacement: np.ndarray, h: np.ndarray, corners: np.ndarray
) -> tuple[Figure, Axes]:
    """Notebook 06: the relief displacement that plane rectification leaves, as arrows four times
    longer, coloured by the height h above the mean plane (m), on the hillshade."""
    shade = LIGHT.hillshade(dem.heights, vert_exag=2, dx=dem.cell_size, dy=dem.cell_size)
    fig, ax = plt.subplots(figsize=(7, 5.6))
    ax.imshow(shade[::2, ::2], cmap="gray", vmin=-0.3, vmax=1.3, extent=_dem_extent(dem), interpolation="nearest")
    q = ax.quiver(
        ground[:, 0],
        ground[:, 1],
        displacement[:, 0],
        displacement[:, 1],
        h,
        cmap="coolwarm",
        angles="xy",
        scale_units="xy",
        scale=0.25,
        width=0.004,
        clim=(-90, 90),
    )
    ax.add_patch(Polygon(corners[:, :2], closed=True, fill=False, ec="k", lw=1.2, ls="--"))
    ax.plot(photo.X0, photo.Y0, "+", color="k", ms=12, mew=2, label="nadir")
    ax.quiverkey(q, 0.72, 0.04, 20, "20 m (drawn x 4)", labelpos="E", fontproperties={"size": 8}, coordinates="axes")
    fig.colorbar(q, ax=ax, shrink=0.8, label="height above the mean plane h (m)")
    ax.set_xlim(-250, 2250)
    ax.set_ylim(-300, 2200)
    _map_axes(ax, "relief displacement left by plane rectification (arrows x 4)", "lower left")
    fig.tight_layout()
    return fig, ax


# ----------------------------------------------------------------------------------------- 07


def difference_maps(
    products: Mapping[str, np.ndarray],
    truth: np.ndarray,
    valid: np.ndarray,
    relief: np.ndarray,
    extent: Sequence[float],
) -> tuple[Figure, np.ndarray]:
    """Notebook 07: each product (name -> grey values on the grid) minus the truth, and the DEM height
    minus the mean plane (``relief``, m), where ``valid``."""
    fig, axes = plt.subplots(1, len(products) + 1, figsize=(9.6, 3.6))
    for ax, (name, image) in zip(axes, products.items()):
        d = np.ma.masked_array(image.astype(float) - truth, ~valid)
        im = ax.imshow(d, cmap="RdBu_r", vmin=-80, vmax=80, extent=extent, interpolation="nearest")
        ax.set_title(f"{name} - truth", fontsize=9)
    fig.colorbar(im, ax=axes[:-1].tolist(), shrink=0.8, label="grey-value difference", location="bottom")
    rel = np.ma.masked_array(relief, ~valid)
    hm = axes[-1].imshow(rel, cmap="coolwarm", vmin=-90, vmax=90, extent=extent, interpolation="nearest")
    axes[-1].set_title("DEM height - mean plane", fontsize=9)
    fig.colorbar(hm, ax=axes[-1], shrink=0.8, label="m", location="bottom")
    for ax in axes:
        ax.set_xlabel("X (m)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("Y (m)", fontsize=8)
    return fig, axes


def ridge_section(
    ridge: DEM, camera_centre: npt.ArrayLike, hidden_x: np.ndarray, cell_size: float, y: float = 750.0
) -> tuple[Figure, Axes]:
    """Notebook 07: the ridge's cross-section at Y = ``y``, the camera, the ray grazing the crest and
    the occluded cells (their centres X, m)."""
    C = np.asarray(camera_centre, dtype=float)
    Xp = np.linspace(600.0, 1300.0, 701)
    fig, ax = plt.subplots(figsize=(8, 3.4))
    ax.fill_between(Xp, 0, ridge.height(Xp, np.full_like(Xp, y)), color="tan", label="terrain (ridge_dem)")
    ax.plot([C[0], hidden_x.max()], [C[2], 100.0], color="0.3", lw=1, ls="--", label="ray grazing the crest")
    label = f"camera ({fmt(C[0], 0)}, {fmt(C[1], 0)}, {fmt(C[2], 0)}) m"
    ax.plot(C[0], C[2], "v", color="k", ms=9, label=label)
    label = f"occluded cells ({len(hidden_x)} x {fmt(cell_size, 0)} m)"
    ax.plot(hidden_x, ridge.height(hidden_x, np.full(len(hidden_x), y)), "s", color="tab:red", ms=3, label=label)
    ax.set_xlim(600, 1300)
    ax.set_ylim(50, 1150)
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Z (m)")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(f"cross-section at Y = {fmt(y, 0)} m", fontsize=9)
    fig.tight_layout()
    return fig, ax


def occlusion_panels(
    truth: np.ndarray,
    ghost: np.ndarray,
    masked: np.ndarray,
    codes: np.ndarray,
    extent: Sequence[float],
    crest: tuple[float, float],
) -> tuple[Figure, np.ndarray]:
    """Notebook 07: a window of the truth, of the orthophoto without masking (ghost image) and with the
    occlusion mask (code 2 in red); a marker at ``crest`` (X, Y), m, where the crest line leaves the window."""
    codes_rgb = ListedColormap(["none", "0.6", "tab:red", "tab:purple", "tab:orange"])
    fig, axes = plt.subplots(1, 3, figsize=(9.6, 4.4))
    titles = ("ground truth", "orthophoto without masking (ghost)", "with the occlusion mask")
    for ax, image, title in zip(axes, (truth, ghost, masked), titles):
        ax.imshow(image, extent=extent, **GREY)
        ax.set_title(title, fontsize=9)
    cm = np.ma.masked_equal(codes, 0)
    axes[2].imshow(cm, cmap=codes_rgb, vmin=0, vmax=4, extent=extent, interpolation="nearest")
    axes[2].legend(handles=[Patch(color="tab:red", label="code 2: occluded")], fontsize=7, loc="lower right")
    for ax in axes:
        ax.plot([crest[0]], [crest[1]], "v", color="tab:cyan", ms=8, clip_on=False)
        ax.set_xlabel("X (m)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("Y (m)", fontsize=8)
    fig.tight_layout()
    return fig, axes


# ----------------------------------------------------------------------------------------- 08


def gcp_count_figure(
    experiment: Mapping[tuple[str, str, int], list[float]],
    counts: Sequence[int],
    gsd: float,
    colours: Mapping[str, str] | None = None,
) -> tuple[Figure, np.ndarray]:
    """Notebook 08: median check-point RMSE (m) against the number of GCPs per method, with the
    interquartile band, for well-spread and clustered GCPs; one ground pixel (``gsd``) dotted.

    ``experiment`` is :func:`photolib.workbook.gcp_scene.gcp_count_experiment`'s result.
    """
    colours = colours or {"homography": "tab:red", "DLT": "tab:blue", "resection": "tab:green"}
    layouts = list(dict.fromkeys(key[0] for key in experiment))
    fig, axes = plt.subplots(1, len(layouts), figsize=(10, 4), sharey=True)
    for ax, layout in zip(axes, layouts):
        for method, colour in colours.items():
            runs = [(n, np.array(experiment.get((layout, method, n), []))) for n in counts]
            runs = [(n, v[np.isfinite(v)]) for n, v in runs]
            runs = [(n, v) for n, v in runs if v.size]
            ns = [n for n, _ in runs]
            ax.plot(ns, [np.median(v) for _, v in runs], "o-", color=colour, label=method)
            lo, hi = [np.percentile(v, 25) for _, v in runs], [np.percentile(v, 75) for _, v in runs]
            ax.fill_between(ns, lo, hi, color=colour, alpha=0.15)
        ax.axhline(gsd, color="k", ls=":", lw=1, label="1 ground pixel (GSD)")
        ax.set_yscale("log")
        ax.set_xscale("log")
        ax.set_xticks(counts, [str(n) for n in counts])
        ax.set_xlabel("number of GCPs")
        ax.set_title(f"GCPs {layout}", fontsize=10)
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("check-point RMSE on the ground (m)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig, axes
