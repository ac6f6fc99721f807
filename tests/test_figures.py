"""The workbook's figure functions on small inputs (Agg): each draws, and the fixes of issue 15 hold."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.container import BarContainer  # noqa: E402
from matplotlib.quiver import Quiver  # noqa: E402

from photolib import DEM, inverse_collinearity, monoplot_lecture  # noqa: E402
from photolib.workbook import figures, interactive  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def dem():
    """A smooth hill over the lecture's area, 40 m cells (80 x 100)."""
    return DEM.from_function(
        lambda X, Y: 160.0 + 50.0 * np.sin(X / 700.0) * np.cos(Y / 900.0),
        x_origin=-600.0,
        y_origin=2500.0,
        cell_size=40.0,
        shape=(80, 100),
    )


def overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_label_points_readable():
    fig, ax = plt.subplots()
    ax.imshow(np.full((4, 4), 200.0), cmap="gray")
    texts = figures.label_points(ax, ["G01", "G02"], [[1, 1], [2, 2]])
    assert [t.get_text() for t in texts] == ["G01", "G02"]
    for t in texts:
        assert t.get_fontsize() >= 9 and t.get_color() == "black"
        assert t.get_path_effects()  # the white halo


def test_image_planes_legend_covers_no_frame_corner(pair):
    corners = np.array([[-115.0, -115.0], [115.0, -115.0], [115.0, 115.0], [-115.0, 115.0]])
    fig, axes = figures.image_planes(pair[0].camera, [[29.5, 51.4], [-65.8, 50.3]], corners, ["C0", "C1"])
    fig.canvas.draw()
    assert all(ax.get_legend() is None for ax in axes)
    (legend,) = fig.legends
    box = legend.get_window_extent()
    for ax in axes:
        for corner in ax.transData.transform(corners):
            assert not (box.x0 <= corner[0] <= box.x1 and box.y0 <= corner[1] <= box.y1)
        assert not overlaps(box, ax.get_window_extent())
    assert len(legend.get_texts()) == 4


def test_photo_pair_3d(pair):
    corners = np.array([[-115.0, -115.0], [115.0, -115.0], [115.0, 115.0], [-115.0, 115.0]])
    fps = [inverse_collinearity(p, corners, 210.0) for p in pair]
    ends = [inverse_collinearity(p, [0.0, 0.0], 210.0) for p in pair]
    fig, ax = figures.photo_pair_3d(pair, fps, ends, [1260.0, 1410.0, 210.0], ["C0", "C1"], 210.0)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "ray of point 1 in photo 1",
        "ray of point 1 in photo 2",
    ]


def test_residual_bars_zero_series_are_markers_not_empty_bars():
    cases = {"good": [0.0, 0.01, 0.0, -0.02], "blunder": [3.0, -1.0, -2.5, 1.0], "moved": [0.0, 0.0, 0.0, 0.0]}
    fig, ax = figures.residual_bars(cases, ["a", "b", "c", "d"], "t")
    bars = [c for c in ax.containers if isinstance(c, BarContainer)]
    assert len(bars) == 1 and bars[0].get_label() == "blunder"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["good (v = 0)", "blunder", "moved (v = 0)"]
    markers = [line for line in ax.get_lines() if line.get_label().endswith("(v = 0)")]
    assert len(markers) == 2 and all(line.get_marker() not in ("", "None") for line in markers)


def test_snooping_success_curves_stay_distinguishable():
    sizes = np.linspace(0.01, 0.1, 5)
    same = np.array([0.0, 50.0, 100.0, 100.0, 100.0])
    curves = {"a": (same, 0.03), "b": (same * 0.9, 0.05), "c": (same, 0.03)}
    fig, ax = figures.snooping_success(sizes, curves)
    lines = [line for line in ax.get_lines() if line.get_label() in curves]
    assert len(lines) == 3
    assert len({line.get_marker() for line in lines}) == 3
    assert len({line.get_linestyle() for line in lines}) == 3
    assert len({line.get_markersize() for line in lines}) == 3  # a smaller marker inside a larger one
    assert all(line.get_markerfacecolor() == "none" for line in lines)
    assert ax.get_legend()._loc == 4  # lower right


def test_dem_maps(dem, pair):
    relief = figures.ShadedRelief.of(dem)
    assert relief.rgb.shape == (*dem.shape, 3)
    corners = np.array([[-115.0, -115.0], [115.0, -115.0], [115.0, 115.0], [-115.0, 115.0]])
    fp = {p.name: (inverse_collinearity(p, corners, 160.0), inverse_collinearity(p, corners, 160.0)) for p in pair}
    fig, ax = figures.footprints_on_dem(relief, fp, pair, [1260.0, 1410.0, 210.0])
    assert len(ax.get_legend().get_texts()) == 5 and len(fig.axes) == 2  # map and colour bar

    xy = np.column_stack([np.linspace(-50, 50, 7), np.full(7, 20.0)])
    on_dem = monoplot_lecture(pair[0], dem, xy, history=False).ground
    fig, axes = figures.line_on_ground_figure(relief, pair[0], xy, on_dem, inverse_collinearity(pair[0], xy, 160.0))
    assert len(axes) == 2 and axes[0].get_legend() is not None


def test_ray_section_figure(dem, pair):
    result = monoplot_lecture(pair[0], dem, [[29.5181, 51.43756]])
    fig, axes = figures.ray_section_figure(dem, pair[0], [29.5181, 51.43756], result)
    assert len(axes) == 2
    assert any(isinstance(c, PolyCollection) for c in axes[0].collections)  # the terrain
    assert "ground point" in [t.get_text() for t in axes[0].get_legend().get_texts()]


def test_k_maps_and_status():
    rng = np.random.default_rng(0)
    shape = (9, 9)
    k = rng.uniform(0.0, 2.0, 81)
    fig, axes = figures.k_maps_figure({"photo 1": k, "photo 2": k / 4}, shape)
    assert len(axes) == 2 and len(fig.axes) == 3
    status = rng.choice(figures.STATUSES, 81)
    fig, axes = figures.oblique_status_figure(k, status, shape, [([-60.0, -20.0], "o", "6.1: oscillating")])
    assert [t.get_text() for t in axes[1].get_legend().get_texts()] == figures.STATUSES


def test_tile_shift_arrows_stand_out():
    texture = np.random.default_rng(1).uniform(0, 255, (40, 40))
    s = np.array([[10.0, 10.0, 0.5, -0.3], [30.0, 20.0, -0.2, 0.4]])
    fig, axes = figures.tile_shift_arrows(texture, np.ones_like(texture, bool), {"plane": s, "DEM": s / 10}, s[:, 2:])
    quivers = [[c for c in ax.collections if isinstance(c, Quiver)] for ax in axes]
    assert [len(q) for q in quivers] == [2, 1]
    for q in quivers[0] + quivers[1]:
        assert q.width >= 0.007 and q.scale == pytest.approx(0.2)
        assert np.allclose(q.get_edgecolor()[0], [1, 1, 1, 1]) and q.get_linewidth()[0] > 0
    assert quivers[0][0].width >= 0.012
    assert axes[0].images[0].get_alpha() <= 0.5


def test_gcp_overview_labels_readable(dem, pair):
    image = np.random.default_rng(2).uniform(0, 255, (20, 20))
    xy = np.array([[-50.0, 50.0], [40.0, -30.0]])
    ground = np.array([[300.0, 1500.0, 150.0], [1500.0, 600.0, 200.0]])
    fp = np.array([[0.0, 0.0], [2000.0, 0.0], [2000.0, 2000.0], [0.0, 2000.0]])
    points = {"check": (xy, ground), "patch": (xy, ground), "gcp": (xy, ground)}
    fig, (ax, _bx) = figures.gcp_overview(image, 100.0, dem, fp, pair[0].centre, points, ["G01", "G02"])
    labels = [t for t in ax.texts if t.get_text().startswith("G")]
    assert len(labels) == 2
    assert all(t.get_fontsize() >= 9 and t.get_color() != "yellow" and t.get_path_effects() for t in labels)
    assert "GCPs G01-G02" in [t.get_text() for t in fig.legends[0].get_texts()]


def test_base_height_static_and_interactive(pair):
    camera = pair[0].camera
    small = interactive.normal_case_pair(0.2, camera)
    large = interactive.normal_case_pair(1.0, camera)
    assert small.ellipsoid.sigma[2] > large.ellipsoid.sigma[2] and small.intersection_angle < large.intersection_angle
    fig, (ax, bx) = interactive.base_height_figure(0.6, camera)
    assert ax.get_xlabel() == "base-to-height ratio B/H" and bx.get_aspect() == 1.0
    assert bx.get_xlim() == interactive.base_height_figure(1.2, camera)[1][1].get_xlim()  # same limits for every B/H
    widget = interactive.base_height_explorer(camera)
    slider = widget.children[0]
    assert (slider.description, slider.min, slider.max, slider.value) == ("B/H", 0.1, 1.3, 0.6)


def test_precision_against_base(pair):
    ratios = np.array([0.1, 0.5, 1.0])
    sigma = np.array([[0.03, 0.03, 0.6], [0.03, 0.03, 0.13], [0.03, 0.03, 0.07]])
    fig, axes = interactive.precision_against_base(
        ratios, [5.0, 28.0, 53.0], sigma, pair[0].camera, 1390.0, 0.005, (0.6, 0.1)
    )
    assert [ax.get_yscale() for ax in axes] == ["log", "log"]
    assert len(axes[0].get_legend().get_texts()) == 4


def test_gcp_scene_helpers(dem, pair):
    from photolib import Sensor
    from photolib.workbook import gcp_scene

    assert gcp_scene.gcp_ids(3) == ["G01", "G02", "G03"]
    pattern = gcp_scene.grid_pattern(3, 2, half=50.0)
    assert pattern.tolist() == [[-50, 50], [0, 50], [50, 50], [-50, -50], [0, -50], [50, -50]]
    square = gcp_scene.square_outline([100.0, 200.0], half=10.0, n=3)
    assert square.shape == (12, 2) and square.min(axis=0).tolist() == [90.0, 190.0]
    sensor = Sensor(460, 460, 0.5)
    pool = gcp_scene.visible_ground_points(pair[0], sensor, dem, 30, seed=1)
    assert pool.shape == (30, 3)
    gcps = gcp_scene.spread_gcps(pair[0], pool, pattern)
    assert gcps.shape == (6, 3)
    xy = gcp_scene.measure(pair[0], gcps, np.random.default_rng(0), 0.0)
    assert np.allclose(xy, gcp_scene.collinearity(pair[0], gcps))
    experiment = gcp_scene.gcp_count_experiment(
        pair[0].camera, pair[0], dem, pool[:5], {"all": pool[5:]}, [3, 4], 2, np.random.default_rng(3), 0.005
    )
    assert sorted(experiment) == [("all", "homography", 4), ("all", "resection", 3), ("all", "resection", 4)]
    assert all(len(v) == 2 for v in experiment.values())
    table = gcp_scene.experiment_table(experiment, [3, 4]).splitlines()
    assert table[0].split() == ["GCPs", "all,", "homography", "all,", "DLT", "all,", "resection"]
    assert table[1].split()[:3] == ["3", "-", "-"]


def test_rectification_figures(dem, pair):
    from photolib import Georeference
    from photolib.workbook import figures_rectification as fr

    rng = np.random.default_rng(4)
    img = rng.integers(0, 256, (60, 60)).astype(np.uint8)
    corners = np.array([[0.0, 2000.0], [2000.0, 2000.0], [2000.0, 0.0], [0.0, 0.0]])
    grid = Georeference(0.0, 2000.0, 20.0, (100, 100))
    fig, ax = fr.grid_on_relief(dem, pair[0], corners, grid)
    assert [t.get_text() for t in ax.texts] == ["UL", "UR", "LR", "LL"]
    fig, axes = fr.resampling_stencils(img, img, (30, 30), (100.0, 200.0), (20.4, 25.7))
    assert len(axes[1].patches) == 2
    images = {m: img for m in ("nearest", "bilinear", "bicubic")}
    fig, axes = fr.resampling_crops(images, img.astype(float), dict.fromkeys(images, 1.0), (5, 5), n=20)
    assert axes.shape == (2, 4) and axes[0, 3].get_title() == "ground truth"
    ground = np.array([[500.0, 500.0, 200.0], [1500.0, 900.0, 120.0]])
    fig, ax = fr.relief_displacement_arrows(
        dem, pair[0], ground, np.array([[5.0, 2.0], [-3.0, 1.0]]), [40, -40], corners
    )
    assert ax.get_legend() is not None
    valid = np.ones(img.shape, bool)
    fig, axes = fr.difference_maps({"a": img, "b": img}, img.astype(float), valid, img / 3.0, (0, 60, 0, 60))
    assert len(axes) == 3
    fig, ax = fr.ridge_section(dem, [700.0, 750.0, 1100.0], np.array([1010.0, 1020.0]), 10.0)
    assert "occluded cells (2 x 10 m)" in [t.get_text() for t in ax.get_legend().get_texts()]
    fig, axes = fr.occlusion_panels(img, img, img, (img > 200) * 2, (0, 60, 0, 60), (30.0, 60.0))
    assert [ax.get_title() for ax in axes][2] == "with the occlusion mask"
    experiment = {
        ("spread", "DLT", 6): [1.0, 2.0, np.nan],
        ("spread", "DLT", 8): [0.5, 0.7],
        ("tight", "DLT", 8): [3.0],
    }
    fig, axes = fr.gcp_count_figure(experiment, [6, 8], 4.7)
    assert [ax.get_title() for ax in axes] == ["GCPs spread", "GCPs tight"]
    assert axes[0].get_xscale() == "log"


def test_w_bars(pair):
    class Result:
        observation_labels = [("1", "x"), ("1", "y"), ("2", "x")]
        w = np.array([[1.0, -4.0, 0.5]])
        w_critical = 3.29

    fig, ax = plt.subplots()
    figures.w_bars(ax, Result(), ("1", "y"), "t")
    assert [t.get_text() for t in ax.get_xticklabels()] == ["x1", "y1", "x2"]
    assert figures.observation_name(("3", "y")) == "y3"


def test_tile_shift_arrows_per_panel_exaggeration():
    texture = np.zeros((40, 40))
    s = np.array([[10.0, 10.0, 0.05, -0.03]])
    fig, axes = figures.tile_shift_arrows(
        texture, texture == 0, {"orthophoto": s, "plane": s}, None, {"orthophoto": 100, "plane": 5}
    )
    scales = [next(c for c in ax.collections if isinstance(c, Quiver)).scale for ax in axes]
    assert scales == [pytest.approx(0.01), pytest.approx(0.2)]
    assert "(x 100)" in axes[0].get_title() and "(x 5)" in axes[1].get_title()
