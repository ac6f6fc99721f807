"""The orthophoto mosaic (photolib.mosaic): the seam rule, no gaps, streaming, and the NGI block.

Synthetic: photos 1 and 2 of data/scene.json (400 x 400 px, rendered over the course terrain) at a
4 m cell. Real: the four NGI photos at a 24 m cell (the DEM's), so that the tests stay fast.
"""

import numpy as np
import pytest

from photolib import (
    Georeference,
    InputError,
    ProjectFileError,
    load_project,
    orthophoto,
    read_dem,
    read_geotiff,
    read_image,
)
from photolib.gridmap import VALID
from photolib.mosaic import (
    NO_PHOTO,
    mosaic,
    mosaic_grid,
    off_nadir_tangent,
    ortho_difference,
    seam_choice,
    tile_rows,
)
from photolib.rasterfile import write_geotiff
from photolib.workbook.compare import tile_shifts
from photolib.workbook.datasets import data_path
from photolib.workbook.scene import load_scene

NGI_GSD = 24.0


@pytest.fixture(scope="module")
def scene():
    project = load_project(data_path("scene.json"))
    shots = {pid: load_scene(pid) for pid in ("1", "2")}
    images = {pid: s.image for pid, s in shots.items()}
    dem = shots["1"].dem
    grid = mosaic_grid(project, ["1", "2"], dem, gsd=4.0)
    orthos = {pid: orthophoto(project.photo(pid), project.sensor(pid), images[pid], dem, grid=grid) for pid in images}
    return project, images, dem, grid, orthos


@pytest.fixture(scope="module")
def scene_mosaic(scene):
    project, images, dem, grid, _ = scene
    return mosaic(project, images, dem, grid=grid)


@pytest.fixture(scope="module")
def ngi():
    project = load_project(data_path("ngi.json"))
    images = {pid: data_path(project.raw["photos"][pid]["image"]) for pid in project.photos}
    dem = read_dem(data_path("ngi/dem.tif"))
    grid = mosaic_grid(project, list(images), dem, gsd=NGI_GSD)
    return project, images, dem, grid


@pytest.fixture(scope="module")
def ngi_mosaic(ngi):
    project, images, dem, grid = ngi
    return mosaic(project, images, dem, grid=grid)


def tangents(project, ids, grid, dem):
    X, Y = grid.cell_centres()
    Z = np.ma.filled(dem.height(X[None, :] + 0 * Y[:, None], Y[:, None] + 0 * X[None, :], outside="mask"), np.nan)
    return np.array([off_nadir_tangent(project.photo(p), X[None, :], Y[:, None], Z) for p in ids])


# ----------------------------------------------------------------------------- the rule


def test_off_nadir_tangent_is_horizontal_over_vertical_distance(scene):
    project, *_ = scene
    ph = project.photo("1")
    t = off_nadir_tangent(ph, ph.X0 + np.array([0.0, 300.0, 600.0]), ph.Y0 + np.array([0.0, 400.0, 800.0]), 100.0)
    H = ph.Z0 - 100.0
    assert np.allclose(t, [0.0, 500.0 / H, 1000.0 / H])


def test_seam_choice_takes_the_visible_photo_closest_to_nadir():
    t = np.array([[0.1, 0.5, 0.2, 0.3], [0.3, 0.2, 0.2, 0.1]])
    v = np.array([[True, True, False, True], [True, True, False, False]])
    assert seam_choice(t, v).tolist() == [0, 1, NO_PHOTO, 0]  # the nearer photo 1 does not see cell 3
    assert seam_choice([[0.2], [0.2]], [[True], [True]]).tolist() == [0]  # a tie: the first photo
    with pytest.raises(InputError):
        seam_choice(t, v[:, :2])


def test_the_mosaic_follows_the_seam_rule(scene, scene_mosaic):
    project, _, dem, grid, orthos = scene
    m = scene_mosaic
    visible = np.array([orthos[p].codes == VALID for p in m.photo_ids])
    t = np.where(visible, tangents(project, m.photo_ids, grid, dem), np.inf)
    chosen = m.source != NO_PHOTO
    rows, cols = np.nonzero(chosen)
    best = t[m.source[chosen], rows, cols]
    assert np.all(best <= t.min(axis=0)[chosen])  # no visible photo is closer to nadir
    assert m.counts["1"] > 1000 and m.counts["2"] > 1000  # both photos contribute


def test_no_gaps_where_some_photo_sees_the_ground(scene, scene_mosaic):
    _, _, _, grid, orthos = scene
    m = scene_mosaic
    seen = np.any([o.codes == VALID for o in orthos.values()], axis=0)
    assert np.array_equal(m.source != NO_PHOTO, seen)
    assert m.counts["none"] == int((~seen).sum()) and sum(m.counts.values()) == grid.size
    for k, pid in enumerate(m.photo_ids):  # every cell is its photo's orthophoto value
        assert np.array_equal(m.image[m.source == k], orthos[pid].image[m.source == k])
    assert np.all(m.image[~seen] == m.nodata)


def test_the_streamed_file_equals_the_in_memory_mosaic(scene, scene_mosaic, tmp_path):
    project, images, dem, grid, _ = scene
    m = mosaic(project, images, dem, grid=grid, out=tmp_path / "m.tif", source_out=tmp_path / "s.tif")
    assert m.image is None and m.source is None and m.counts == scene_mosaic.counts
    back, source = read_geotiff(m.path), read_geotiff(m.source_path)
    assert back.georef == grid and np.array_equal(back.data, scene_mosaic.image)
    assert np.array_equal(source.data, scene_mosaic.source) and source.nodata == NO_PHOTO
    assert (tmp_path / "m.tfw").is_file()


def test_tile_rows_hold_one_row_of_tiles(tmp_path):
    data = np.arange(300 * 520, dtype=np.uint16).reshape(300, 520)
    path = write_geotiff(tmp_path / "a.tif", data, Georeference(0.5, 299.5, 1.0, data.shape), tile=128)
    blocks = list(tile_rows(path, data.shape))
    assert [b.shape for b in blocks] == [(128, 520), (128, 520), (44, 520)]
    assert np.array_equal(np.concatenate(blocks), data)


def test_bad_input_raises_photolib_errors(scene):
    project, images, dem, grid, orthos = scene
    with pytest.raises(InputError, match="map photo ids"):
        mosaic(project, [images["1"]], dem, grid=grid)
    with pytest.raises(InputError, match="1 to 254 photos"):
        mosaic(project, {}, dem, grid=grid)
    with pytest.raises(InputError, match="no image given"):
        mosaic(project, images, dem, grid=grid, photo_ids=["1", "3"])
    with pytest.raises(ProjectFileError):
        mosaic(project, {"nope": images["1"]}, dem, grid=grid)
    with pytest.raises(InputError, match="is grey, float32, that of photo .1. grey, uint8"):
        mosaic(project, {"1": images["1"], "2": images["2"].astype(np.float32)}, dem, grid=grid)
    with pytest.raises(InputError, match="gsd"):
        mosaic_grid(project, ["1"], dem, gsd=-1.0)
    with pytest.raises(InputError, match="different grids"):
        other = orthophoto(project.photo("2"), project.sensor("2"), images["2"], dem, gsd=8.0)
        ortho_difference(orthos["1"], other)
    with pytest.raises(InputError, match="in memory"):
        ortho_difference(orthos["1"], None)


# ----------------------------------------------------------------------------- the NGI block


def test_the_ngi_mosaic_covers_the_block(ngi, ngi_mosaic):
    project, images, dem, grid = ngi
    m = ngi_mosaic
    assert m.image.shape == (*grid.shape, 3) and m.image.dtype == np.uint8
    assert all(0.2 < m.counts[p] / grid.size < 0.27 for p in project.photos)  # four nearly equal parts
    assert all(m.ortho_counts[p]["valid"] > m.counts[p] for p in project.photos)
    assert m.counts["none"] == grid.size - sum(m.counts[p] for p in project.photos)
    assert 0.05 < m.counts["none"] / grid.size < 0.1  # the corners of the bounding box outside every photo
    rows, cols = grid.shape
    middle = m.source[rows // 4 : 3 * rows // 4, cols // 4 : 3 * cols // 4]
    assert np.all(middle != NO_PHOTO)  # no gap inside the block


@pytest.fixture(scope="module")
def ngi_orthos(ngi):
    project, images, dem, grid = ngi
    ids = ("0182", "0184", "0253")
    return {p: orthophoto(project.photo(p), project.sensor(p), read_image(images[p]), dem, grid=grid) for p in ids}


@pytest.mark.parametrize("pair", [("0182", "0184"), ("0182", "0253")])
def test_orthos_of_two_real_photos_register_in_their_overlap(ngi_orthos, pair):
    d = ortho_difference(*(ngi_orthos[p] for p in pair))
    assert d.overlap.sum() > 10_000
    w = d.window
    shifts = tile_shifts(d.a[w], d.b[w], d.overlap[w], size=24, n=6)
    assert len(shifts) >= 10
    assert np.abs(shifts[:, 2:]).max() < 0.5  # px of 24 m
    assert abs(d.median) < 40 and d.mad < 20  # grey values: exposure differs, the ground agrees
