"""The workbook's figures: the plotting code of the lessons' long cells, one documented function each.

A lesson calls one function and ends the cell with ``plt.show()``; the function draws the figure
and returns it (and its axes), so that a test can look at the artists. Everything here is drawing
only: the numbers a figure shows are computed in the notebook (or in
:mod:`photolib.workbook.gcp_scene`) and passed in, so moving a figure here changes no number.

- 01: :func:`image_planes` (the two image planes), :func:`photo_pair_3d` (the pair in space);
- 03: :func:`residual_bars` (a blunder's residuals, series of zero height drawn as markers);
- 04: :func:`snooping_success` (data-snooping success rates, curves that coincide stay visible);
- 05: :class:`ShadedRelief`, :func:`footprints_on_dem`, :func:`ray_section_figure`,
  :func:`k_maps_figure`, :func:`oblique_status_figure`, :func:`line_on_ground_figure`;
- 07: :func:`tile_shift_arrows` (tile shifts as arrows that stand out on the texture);
- 08: :func:`label_points` (readable labels with an outline), :func:`gcp_overview`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import matplotlib.patheffects as patheffects
import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.colors import BoundaryNorm, LightSource, ListedColormap, Normalize, TwoSlopeNorm
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from photolib import DEM, Camera, Photo, inverse_collinearity
from photolib.report import fmt

__all__ = [
    "LABEL_SIZE",
    "label_points",
    "image_planes",
    "photo_pair_3d",
    "residual_bars",
    "snooping_success",
    "observation_name",
    "w_bars",
    "ShadedRelief",
    "footprints_on_dem",
    "ray_section",
    "loop_points",
    "draw_section",
    "ray_section_figure",
    "K_NORM",
    "draw_k",
    "k_maps_figure",
    "STATUSES",
    "oblique_status_figure",
    "line_on_ground_figure",
    "tile_shift_arrows",
    "gcp_overview",
]

LABEL_SIZE = 9
"""Font size (points) of point labels drawn on images and maps."""


def label_points(
    ax: Axes, labels: Sequence[str], xy: npt.ArrayLike, colour: str = "black", outline: str = "white"
) -> list:
    """Label points on a busy background: ``LABEL_SIZE`` text in ``colour`` with an ``outline`` halo.

    Parameters
    ----------
    ax : Axes
    labels : list of str
    xy : array_like, shape (n, 2)
        The points, in the axes' data coordinates.

    Returns
    -------
    list of matplotlib.text.Annotation
    """
    halo = [patheffects.withStroke(linewidth=2.5, foreground=outline)]
    return [
        ax.annotate(
            text, p, xytext=(4, 4), textcoords="offset points", color=colour, fontsize=LABEL_SIZE, path_effects=halo
        )
        for text, p in zip(labels, np.asarray(xy, dtype=float))
    ]


# ----------------------------------------------------------------------------------------- 01


def image_planes(
    camera: Camera, observed: Sequence[npt.ArrayLike], corners: npt.ArrayLike, colours: Sequence[str]
) -> tuple[Figure, np.ndarray]:
    """Notebook 01: the image planes of the two photos with point 1 and the principal point.

    The legend is one for both panels, below them, so that it covers no corner of a frame.

    Parameters
    ----------
    camera : Camera
        Gives the principal point (x0, y0), mm.
    observed : sequence of array_like, shape (2,)
        Point 1's image coordinates in each photo, mm.
    corners : array_like, shape (4, 2)
        The frame corners, mm.
    colours : sequence of str
        One colour per photo.
    """
    corners = np.asarray(corners, dtype=float)
    fig, axes = plt.subplots(1, len(observed), figsize=(9, 4.8))
    frame = np.vstack([corners, corners[:1]])
    for k, (ax, xy) in enumerate(zip(axes, observed)):
        x, y = xy
        ax.plot(frame[:, 0], frame[:, 1], color="0.3", lw=1)
        ax.axhline(0, color="0.7", lw=0.6, label="axes through the fiducial centre")
        ax.axvline(0, color="0.7", lw=0.6)
        ax.plot(camera.x0, camera.y0, "+", color="tab:red", ms=12, mew=1.5, label="principal point (x0, y0)")
        ax.plot(x, y, "o", color=colours[k], label="point 1")
        ax.annotate(f"({fmt(x, 3)}, {fmt(y, 3)})", (x, y), textcoords="offset points", xytext=(6, 6), fontsize=8)
        ax.set_xlim(-125, 125)
        ax.set_ylim(-125, 125)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_title(f"image plane of photo {k + 1}")
    handles, labels = axes[0].get_legend_handles_labels()
    handles.append(axes[1].get_lines()[-1])
    labels = labels[:2] + ["point 1 in photo 1", "point 1 in photo 2"]
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig, axes


def photo_pair_3d(
    photos: Sequence[Photo],
    footprints: Sequence[np.ndarray],
    ray_ends: Sequence[np.ndarray],
    point: npt.ArrayLike,
    colours: Sequence[str],
    z_plane: float,
) -> tuple[Figure, Axes]:
    """Notebook 01: the two photos in space, their footprints on ``z_plane`` and the rays of point 1.

    ``footprints[k]`` (4, 3) and ``ray_ends[k]`` (3,) are in m; the axes are drawn at true scale.
    """
    point = np.asarray(point, dtype=float)
    fig = plt.figure(figsize=(8, 5.6))
    ax = fig.add_subplot(projection="3d")
    for photo, fp, end, colour in zip(photos, footprints, ray_ends, colours):
        c = photo.centre
        ax.add_collection3d(Poly3DCollection([fp], facecolor=colour, alpha=0.15, edgecolor=colour))
        for corner in fp:
            ax.plot(*np.c_[c, corner], color=colour, lw=0.6, ls=":")
        ax.scatter(*c, color=colour, s=30)
        ax.text(c[0], c[1], c[2] + 80, f"O{photo.name}", color=colour)
        ax.plot(*np.c_[c, end], color=colour, lw=1.8, label=f"ray of point 1 in photo {photo.name}")
    ax.scatter(*point, color="k", s=25, depthshade=False)
    ax.text(point[0] + 60, point[1], point[2] - 150, f"A ({fmt(point[0], 0)}, {fmt(point[1], 0)}, {fmt(point[2], 0)})")
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    ax.set_zlabel("Z (m)")
    ax.set_zlim(z_plane, 1700)
    ax.set_box_aspect((np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())), zoom=1.25)
    ax.view_init(elev=22, azim=-62)
    ax.set_title(f"Examples 1 and 2: footprints on Z = {fmt(z_plane, 0)} m and the rays of point 1", fontsize=10)
    ax.legend(loc="upper right", fontsize=8, bbox_to_anchor=(1.0, 0.92))
    fig.subplots_adjust(left=0, right=0.97, bottom=0.02, top=0.95)
    return fig, ax


# ----------------------------------------------------------------------------------------- 03

ZERO_RESIDUAL_UM = 0.05
"""Residuals below this (micrometres) would be bars of no visible height: drawn as markers instead."""


def residual_bars(residuals_um: Mapping[str, npt.ArrayLike], labels: Sequence[str], title: str) -> tuple[Figure, Axes]:
    """Notebook 03: residuals of one point per case as grouped bars (micrometres).

    A case whose residuals are all below :data:`ZERO_RESIDUAL_UM` has no visible bar; it is drawn
    as hollow markers on the zero line and its legend entry says so, so that every legend entry
    points at something on the plot.

    Parameters
    ----------
    residuals_um : mapping of str to array_like, shape (m,)
        Legend label of each case -> its residuals, micrometres.
    labels : sequence of str, length m
        The tick label of each residual (e.g. "photo 1 x").
    """
    x = np.arange(len(labels))
    n = len(residuals_um)
    width = 0.8 / n
    fig, ax = plt.subplots(figsize=(7, 4))
    markers = ["o", "s", "D", "^"]
    handles = []  # in the order of the cases
    for k, (name, v) in enumerate(residuals_um.items()):
        v = np.asarray(v, dtype=float).ravel()
        at = x + (k - (n - 1) / 2) * width
        if np.all(np.abs(v) < ZERO_RESIDUAL_UM):
            style = dict(mfc="white", mec=f"C{k}", mew=1.5, ms=6, ls="none", zorder=3)
            handles += ax.plot(at, v, markers[k % 4], label=f"{name} (v = 0)", **style)
        else:
            handles.append(ax.bar(at, v, width=width, color=f"C{k}", label=name))
    ax.axhline(0, color="k", lw=0.8, zorder=0)
    ax.set_xticks(x)
    ax.set_xticklabels(labels)
    ax.set_ylabel("residual v (micrometres)")
    ax.set_title(title)
    ax.legend(handles=handles, fontsize=8)
    return fig, ax


# ----------------------------------------------------------------------------------------- 04


def snooping_success(
    sizes: npt.ArrayLike,
    curves: Mapping[str, tuple[npt.ArrayLike, float]],
    colours: Sequence[str] = ("tab:blue", "tab:red", "tab:green"),
    level: float = 80.0,
) -> tuple[Figure, Axes]:
    """Notebook 04: how often data snooping locates a blunder, against the blunder's size.

    Each curve has its own marker and line style, drawn hollow and in decreasing size, so that
    curves that coincide (e.g. two studies that both reach 100 %) stay visible one over the other.

    Parameters
    ----------
    sizes : array_like, shape (n,)
        Blunder sizes, mm.
    curves : mapping of str to (array_like (n,), float)
        Study title -> (success rate, %, and its minimal detectable blunder, mm, drawn dotted).
    level : float
        The power (%) of the minimal detectable blunder, drawn dashed.
    """
    styles = [("o", "-", 8), ("s", "--", 6), ("^", ":", 4.5)]
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for k, ((title, (rate, mdb)), colour) in enumerate(zip(curves.items(), colours)):
        marker, ls, ms = styles[k % 3]
        ax.plot(sizes, rate, marker=marker, ls=ls, color=colour, ms=ms, mfc="none", mew=1.3, lw=1.4, label=title)
        ax.axvline(mdb, color=colour, ls=":", lw=1)
    ax.axhline(level, color="k", lw=0.8, ls="--")
    ax.set_xlabel("blunder (mm)")
    ax.set_ylabel("blunder located correctly (%)")
    ax.set_title("Data snooping success rate; dotted: minimal detectable blunder")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return fig, ax


def observation_name(label: tuple[str, str]) -> str:
    """An observation label (photo, axis) as the notebooks write it, e.g. ``("3", "y")`` -> ``"y3"``."""
    return f"{label[1]}{label[0]}"


def w_bars(ax: Axes, result: object, bad: tuple[str, str] | None, title: str) -> None:
    """Notebook 04: the w-statistics of point 0 of an intersection ``result`` as bars (the blundered
    observation ``bad`` in red), with the critical values dashed."""
    labels = [observation_name(lab) for lab in result.observation_labels]
    colour = ["tab:red" if lab == bad else "tab:gray" for lab in result.observation_labels]
    ax.bar(labels, result.w[0], color=colour)
    for s in (-1, 1):
        ax.axhline(s * result.w_critical, color="k", ls="--", lw=1)
    ax.set_ylabel("w")
    ax.set_title(title, fontsize=10)


# ----------------------------------------------------------------------------------------- 05


@dataclass
class ShadedRelief:
    """A DEM as a shaded-relief map background (notebook 05), heights coloured 100..255 m.

    Attributes
    ----------
    dem : DEM
    rgb : ndarray, shape (rows, cols, 3)
        The shaded colours.
    cmap, norm
        The height colour map and its normalisation, for a colour bar.
    """

    dem: DEM
    rgb: np.ndarray
    cmap: ListedColormap
    norm: Normalize

    @classmethod
    def of(cls, dem: DEM, vmin: float = 100.0, vmax: float = 255.0) -> ShadedRelief:
        """Shade ``dem`` with light from the north-west (azimuth 315 deg, 45 deg high), vertical exaggeration 2."""
        cmap = ListedColormap(plt.cm.gist_earth(np.linspace(0.35, 0.9, 256)))
        norm = plt.Normalize(vmin, vmax)
        light = LightSource(azdeg=315, altdeg=45)
        rgb = light.shade(
            dem.heights, cmap=cmap, norm=norm, vert_exag=2, blend_mode="soft", dx=dem.cell_size, dy=dem.cell_size
        )[..., :3]
        return cls(dem, rgb, cmap, norm)

    def draw(self, ax: Axes, step: int = 2) -> None:
        """The relief as a map background (X east, Y north, m); every ``step``-th cell (2: 20 m)."""
        xmin, ymin, xmax, ymax = self.dem.bounds
        ax.imshow(self.rgb[::step, ::step], extent=(xmin, xmax, ymin, ymax), origin="upper", interpolation="nearest")
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.set_xlabel("X (m)")
        ax.set_ylabel("Y (m)")

    def colorbar(self, fig: Figure, ax: Axes, **kwargs) -> None:
        """A colour bar of the terrain height beside ``ax``."""
        mappable = plt.cm.ScalarMappable(cmap=self.cmap, norm=self.norm)
        fig.colorbar(mappable, ax=ax, label="terrain height Z (m)", **kwargs)


def footprints_on_dem(
    relief: ShadedRelief,
    footprints: Mapping[str, tuple[np.ndarray, np.ndarray]],
    photos: Sequence[Photo],
    point: npt.ArrayLike,
    colours: Sequence[str] = ("tab:red", "tab:blue"),
) -> tuple[Figure, Axes]:
    """Notebook 05: the hillshade, each photo's frame monoplotted on the DEM, the nadirs and point 1.

    ``footprints[name]`` is (corners (4, 3), border (n, 3)) on the ground, m.
    """
    fig, ax = plt.subplots(figsize=(7.2, 6.2))
    relief.draw(ax)
    for p, colour in zip(photos, colours):
        c, b = footprints[p.name]
        ax.plot(b[:, 0], b[:, 1], color=colour, lw=1.6, label=f"photo {p.name}: frame on the DEM")
        ax.plot(c[:, 0], c[:, 1], "s", color=colour, ms=5)
        ax.plot(p.X0, p.Y0, "+", color=colour, ms=12, mew=2, label=f"photo {p.name}: nadir (X0, Y0)")
    ax.plot(*np.asarray(point)[:2], "o", mfc="yellow", mec="k", ms=8, label="point 1 (monoplotted)")
    relief.colorbar(fig, ax, shrink=0.8)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=3, fontsize=7)
    ax.set_title("The DEM (hillshade) and the footprints of the lecture's photos")
    fig.tight_layout()
    return fig, ax


def ray_section(
    dem: DEM, photo: Photo, xy: npt.ArrayLike, z_top: float, z_bottom: float, n: int = 600
) -> tuple[np.ndarray, np.ndarray, np.ma.MaskedArray]:
    """The vertical section through the ray of image point ``xy`` (mm).

    Returns the ray's distance from the nadir s (m) at heights Z from ``z_top`` to ``z_bottom``
    (inverse collinearity), Z, and the terrain height there (masked outside the DEM), each (n,).
    """
    Z = np.linspace(z_top, z_bottom, n)
    P = inverse_collinearity(photo, np.tile(np.asarray(xy, float), (n, 1)), Z)
    s = np.hypot(P[:, 0] - photo.X0, P[:, 1] - photo.Y0)
    return s, Z, dem.height(P[:, 0], P[:, 1], outside="mask")


def loop_points(photo: Photo, result: object, i: int = 0) -> np.ndarray:
    """The lecture's points 1, 2, 3, ... of point ``i`` of a ``monoplot_lecture`` result with history,
    as (distance from the nadir, Z), m, shape (n, 2)."""
    pts = []
    for step in result.history:
        if not np.isfinite(step.on_ray[i, 0]):
            break
        pts += [step.on_ray[i], step.on_dem[i]]
    pts = np.array(pts)
    return np.column_stack([np.hypot(pts[:, 0] - photo.X0, pts[:, 1] - photo.Y0), pts[:, 2]])


def draw_section(
    ax: Axes,
    dem: DEM,
    photo: Photo,
    xy: npt.ArrayLike,
    result: object,
    z_top: float,
    z_bottom: float,
    labels: int | None = None,
    solution: tuple[float, float] | None = None,
) -> None:
    """Notebook 05: the vertical section through the ray of image point ``xy`` (mm) from ``z_top`` to
    ``z_bottom`` (m): terrain, ray, mean-height plane and the lecture's points 1, 2, 3, ... of the
    one-point ``monoplot_lecture`` ``result`` (the first ``labels`` of them numbered; default all),
    and the ground point ``solution`` (distance from the nadir, Z) as a star."""
    s, Z, h = ray_section(dem, photo, xy, z_top, z_bottom)
    ax.fill_between(s, np.ma.filled(h, np.nan), z_bottom - 50, color="tan", alpha=0.6, label="terrain (DEM)")
    ax.plot(s, np.ma.filled(h, np.nan), color="saddlebrown", lw=1)
    ax.plot(s, Z, color="k", lw=1.2, label="image ray")
    ax.axhline(dem.mean_height, color="0.4", ls=":", lw=1, label="mean-height plane")
    pts = loop_points(photo, result)
    ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:red", lw=1, alpha=0.8)
    ax.plot(pts[0::2, 0], pts[0::2, 1], "o", color="tab:red", ms=5, label="points 1, 3, 5, ... (on the ray)")
    ax.plot(pts[1::2, 0], pts[1::2, 1], "s", mfc="white", mec="tab:red", ms=5, label="points 2, 4, 6, ... (DEM height)")
    for k in range(min(len(pts), labels or len(pts))):
        ax.annotate(
            str(k + 1), pts[k], textcoords="offset points", xytext=(5, -10 if k % 2 else 4), fontsize=8, color="tab:red"
        )
    if solution is not None:
        ax.plot(*solution, "*", color="gold", mec="k", ms=13, label="ground point", zorder=5)
    ax.set_xlabel("distance from the nadir, along the ray (m)")
    ax.set_ylabel("Z (m)")


def ray_section_figure(dem: DEM, photo: Photo, xy: npt.ArrayLike, result: object) -> tuple[Figure, np.ndarray]:
    """Notebook 05: the lecture's monoplotting loop for one point in the vertical section of its ray,
    whole (points 1-4) and zoomed around the ground point (points 3-6).

    ``result`` is a one-point ``monoplot_lecture`` result with history.
    """
    ground = result.ground[0]
    sol = (np.hypot(*(ground[:2] - [photo.X0, photo.Y0])), ground[2])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.3), gridspec_kw={"width_ratios": [1.4, 1]})
    ax, az = axes
    draw_section(ax, dem, photo, xy, result, 330, 120, labels=4, solution=sol)
    ax.set_xlim(sol[0] - 45, sol[0] + 25)
    ax.set_ylim(140, 240)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"photo {photo.name}, point 1: the lecture's loop")
    draw_section(az, dem, photo, xy, result, 213, 207, labels=6, solution=sol)
    az.set_xlim(sol[0] - 1.0, sol[0] + 0.6)
    az.set_ylim(209.2, 211.2)
    az.set_title("zoom around the ground point: points 3-6")
    fig.tight_layout()
    return fig, axes


K_NORM = TwoSlopeNorm(vmin=0, vcenter=1, vmax=3)
"""Colours of the contraction factor k: white at 1, blue below (converges), red above."""


def draw_k(ax: Axes, k: np.ndarray, grid_shape: tuple[int, int], title: str, half: float = 115.0):
    """The contraction factor ``k`` (flat, on a square image grid of ``grid_shape``, rows = image y
    upwards) as a map over the image, mm, with the contour k = 1 where k exceeds 1. Returns the image."""
    kk = np.asarray(k, dtype=float).reshape(grid_shape)
    im = ax.imshow(kk, origin="lower", extent=(-half, half, -half, half), cmap="RdBu_r", norm=K_NORM)
    im.set_interpolation("nearest")
    if np.nanmax(kk) > 1:
        u = np.linspace(-half, half, grid_shape[1])
        v = np.linspace(-half, half, grid_shape[0])
        ax.contour(u, v, np.nan_to_num(kk), levels=[1], colors="k", linewidths=0.6)
    ax.set_xlabel("image x (mm)")
    ax.set_ylabel("image y (mm)")
    ax.set_title(title, fontsize=10)
    return im


def k_maps_figure(maps: Mapping[str, np.ndarray], grid_shape: tuple[int, int]) -> tuple[Figure, np.ndarray]:
    """Notebook 05: the contraction factor k over the image of each photo (name -> flat k), one colour bar."""
    fig, axes = plt.subplots(1, len(maps), figsize=(9, 3.8), layout="constrained")
    for ax, (name, k) in zip(axes, maps.items()):
        im = draw_k(ax, k, grid_shape, f"{name}: contraction factor k")
    fig.colorbar(im, ax=axes, shrink=0.85, label="k")
    return fig, axes


STATUSES = ["ok", "oscillating", "no convergence", "hidden surface", "outside DEM"]
STATUS_COLOURS = ["#d9d9d9", "tab:red", "tab:orange", "tab:purple", "white"]


def oblique_status_figure(
    k: np.ndarray, status: np.ndarray, grid_shape: tuple[int, int], marks: Sequence[tuple[npt.ArrayLike, str, str]]
) -> tuple[Figure, np.ndarray]:
    """Notebook 05: for an oblique photo, k over the image and the status of the lecture's loop.

    ``status`` (flat, strings of :data:`STATUSES`); ``marks``: (image xy mm, marker, label) of rays to point at.
    """
    code_of = {s: i for i, s in enumerate(STATUSES)}
    grid = np.array([code_of[s] for s in status]).reshape(grid_shape)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4.2))
    im = draw_k(ax, k, grid_shape, "oblique photo: contraction factor k")
    fig.colorbar(im, ax=ax, shrink=0.85, label="k")
    norm = BoundaryNorm(np.arange(len(STATUSES) + 1) - 0.5, len(STATUSES))
    bx.imshow(grid, origin="lower", extent=(-115, 115, -115, 115), cmap=ListedColormap(STATUS_COLOURS), norm=norm)
    bx.images[0].set_interpolation("nearest")
    u = np.linspace(-115, 115, grid_shape[1])
    bx.contour(u, u, np.nan_to_num(np.asarray(k).reshape(grid_shape)), levels=[1], colors="k", linewidths=0.6)
    for xy, mark, label in marks:
        bx.plot(*xy, mark, mfc="none", mec="k", ms=9, mew=1.5)
        bx.annotate(label, xy, textcoords="offset points", xytext=(8, 4), fontsize=7)
    handles = [plt.Rectangle((0, 0), 1, 1, fc=c, ec="0.5") for c in STATUS_COLOURS]
    bx.legend(handles=handles, labels=STATUSES, fontsize=7, loc="lower right", framealpha=0.9)
    bx.set_xlabel("image x (mm)")
    bx.set_title("oblique photo: monoplot_lecture status (black: k = 1)", fontsize=10)
    fig.tight_layout()
    return fig, np.array([ax, bx])


def line_on_ground_figure(
    relief: ShadedRelief, photo: Photo, line_xy: np.ndarray, on_dem: np.ndarray, on_plane: np.ndarray
) -> tuple[Figure, np.ndarray]:
    """Notebook 05: a straight image line monoplotted with the DEM and on the mean-height plane (map),
    and their planimetric difference with the terrain height along the line (profile).

    ``line_xy`` (n, 2) mm; ``on_dem``, ``on_plane`` (n, 3) m.
    """
    shift = np.hypot(*(on_dem[:, :2] - on_plane[:, :2]).T)
    i = int(np.argmax(shift))
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(9, 7.4), gridspec_kw={"height_ratios": [1.5, 1]})
    relief.draw(ax, step=1)
    ax.plot(on_plane[:, 0], on_plane[:, 1], "--", color="k", lw=1.4, label="on the mean-height plane")
    ax.plot(on_dem[:, 0], on_dem[:, 1], color="tab:red", lw=1.6, label="with the DEM")
    ax.plot(*on_dem[i, :2], "o", color="tab:red", ms=5)
    ax.plot(photo.X0, photo.Y0, "+", color="k", ms=10, mew=2, label=f"nadir of photo {photo.name}")
    ax.set_xlim(on_plane[:, 0].min() - 100, on_plane[:, 0].max() + 100)
    ax.set_ylim(photo.Y0 - 100, on_plane[:, 1].max() + 200)
    ax.legend(fontsize=7, loc="lower right", framealpha=0.9)
    ax.set_title(f"photo {photo.name}: a straight image line on the ground", fontsize=10)
    bx.plot(line_xy[:, 0], shift, color="tab:red", label="relief displacement (left axis)")
    bx.plot(line_xy[i, 0], shift[i], "o", color="tab:red")
    bx.set_xlabel("image x along the line (mm)")
    bx.set_ylabel("planimetric difference (m)")
    cx = bx.twinx()
    cx.plot(line_xy[:, 0], on_dem[:, 2], color="saddlebrown", lw=1, label="terrain height (right axis)")
    cx.axhline(relief.dem.mean_height, color="0.4", ls=":", lw=1, label="mean height")
    cx.set_ylabel("Z (m)", color="saddlebrown")
    bx.legend(loc="upper left", fontsize=7)
    cx.legend(loc="upper right", fontsize=7)
    bx.set_title("DEM result minus mean-plane result, along the line", fontsize=10)
    fig.tight_layout()
    return fig, np.array([ax, bx])


# ----------------------------------------------------------------------------------------- 07

ARROW_WIDTH = 0.012
"""Shaft width of the measured-shift arrows, as a fraction of the axes width (predicted: 0.6 of it)."""


def tile_shift_arrows(
    texture: np.ndarray,
    valid: np.ndarray,
    shifts: Mapping[str, np.ndarray],
    predicted: np.ndarray | None = None,
    exaggeration: float | Mapping[str, float] = 5.0,
) -> tuple[Figure, np.ndarray]:
    """Notebook 07: the shift of each tile onto the truth, as arrows ``exaggeration`` times longer.

    The texture is drawn faint, the tile centres are marked, and the arrows are thick with a white
    edge, so that they stand out on it. ``shifts[name]`` has rows (tile row, tile column, row shift,
    column shift), cells; the ``predicted`` shifts (rows, cols) are drawn on the panel named "plane".
    ``exaggeration`` may differ per panel (a mapping name -> factor), so that sub-cell shifts show too.
    """
    fig, axes = plt.subplots(1, len(shifts), figsize=(9, 4.3))
    arrow = dict(angles="xy", scale_units="xy", edgecolor="white", linewidth=0.6)
    for ax, (name, s) in zip(axes, shifts.items()):
        factor = exaggeration[name] if isinstance(exaggeration, Mapping) else exaggeration
        arrow["scale"] = 1.0 / factor
        ax.imshow(
            np.ma.masked_array(texture, ~valid), cmap="gray", vmin=0, vmax=255, interpolation="nearest", alpha=0.4
        )
        ax.plot(s[:, 1], s[:, 0], "o", mfc="white", mec="k", ms=3, mew=0.6, ls="none")
        label = "measured (phase correlation)"
        ax.quiver(s[:, 1], s[:, 0], s[:, 3], s[:, 2], color="red", width=ARROW_WIDTH, label=label, **arrow)
        if name == "plane" and predicted is not None:
            label = "predicted (relief displacement)"
            p = predicted
            ax.quiver(s[:, 1], s[:, 0], p[:, 1], p[:, 0], color="blue", width=0.6 * ARROW_WIDTH, label=label, **arrow)
            ax.legend(fontsize=7, loc="lower left", framealpha=0.9)
        size = np.hypot(s[:, 2], s[:, 3])
        title = f"{name}: shift of each tile onto the truth (x {fmt(factor, 0)})\nlargest {fmt(size.max(), 2)} cells"
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("grid col")
    axes[0].set_ylabel("grid row")
    fig.tight_layout()
    return fig, axes


# ----------------------------------------------------------------------------------------- 08


def gcp_overview(
    image: np.ndarray,
    half: float,
    dem: DEM,
    footprint: np.ndarray,
    nadir: npt.ArrayLike,
    points: Mapping[str, tuple[np.ndarray, np.ndarray]],
    gcp_ids: Sequence[str],
) -> tuple[Figure, np.ndarray]:
    """Notebook 08: the photo with the check points, the clustered-GCP patch and the GCPs, and the
    same on the terrain.

    ``points`` has the entries "check", "patch" and "gcp", each (image xy (n, 2) mm, ground (n, >= 2) m).
    The GCP labels are :func:`label_points` (black on a white halo, readable on any grey).
    """
    heights = ListedColormap(plt.cm.gist_earth(np.linspace(0.35, 0.9, 256)))
    (xy_check, check), (xy_patch, patch), (xy_gcp, gcp) = points["check"], points["patch"], points["gcp"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.5, 4.2))
    ax.imshow(image, cmap="gray", extent=(-half, half, -half, half), origin="upper", interpolation="nearest")
    ax.plot(*xy_check.T, ".", color="tab:cyan", ms=3)
    ax.plot(*xy_patch.T, color="tab:orange", lw=1.5)
    ax.plot(*xy_gcp.T, "^", color="yellow", mec="k", ms=8)
    label_points(ax, gcp_ids, xy_gcp)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"photo 1 ({image.shape[1]} x {image.shape[0]} px)", fontsize=10)
    xmin, ymin, xmax, ymax = dem.bounds
    im = bx.imshow(
        dem.heights[::2, ::2], extent=(xmin, xmax, ymin, ymax), origin="upper", cmap=heights, vmin=100, vmax=255
    )
    im.set_interpolation("nearest")
    bx.fill(footprint[:, 0], footprint[:, 1], fill=False, ec="k", lw=1.2, label="footprint at mean height")
    bx.plot(*check[:, :2].T, ".", color="tab:cyan", ms=3, label="check points")
    bx.plot(*patch[:, :2].T, color="tab:orange", lw=1.5, label="patch of the clustered GCPs")
    bx.plot(*gcp[:, :2].T, "^", color="yellow", mec="k", ms=8, label=f"GCPs {gcp_ids[0]}-{gcp_ids[-1]}")
    bx.plot(*np.asarray(nadir)[:2], "k+", ms=10, mew=2, label="nadir (true X0, Y0)")
    bx.set_xlim(footprint[:, 0].min() - 300, footprint[:, 0].max() + 300)
    bx.set_ylim(footprint[:, 1].min() - 300, footprint[:, 1].max() + 300)
    bx.set_xlabel("X (m)")
    bx.set_ylabel("Y (m)")
    bx.set_title("the same points on the terrain", fontsize=10)
    fig.colorbar(im, ax=bx, shrink=0.8, label="Z (m)")
    fig.legend(loc="lower center", ncol=5, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig, np.array([ax, bx])
