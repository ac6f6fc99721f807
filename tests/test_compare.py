"""The workbook's comparison helpers of notebooks 06 and 07: ground truth on a grid, tile shifts."""

import numpy as np
from scipy import ndimage

from photolib import Georeference
from photolib.workbook.compare import tile_centre, tile_shifts
from photolib.workbook.scene import ground_texture, truth_on


def test_tile_centre_is_the_middle_of_the_tile_in_grid_coordinates():
    """The centre that tile_shifts reports is where Georeference.xy_of puts the middle of the tile.

    A tile of n cells from row r0 covers the cell centres r0 .. r0 + n - 1, i.e. the grid area
    r0 - 1/2 .. r0 + n - 1/2: its middle is r0 + (n - 1)/2 (not r0 + n/2, which is the middle in
    edge coordinates, half a cell further south-east).
    """
    grid = Georeference(100.0, 500.0, 2.0, (90, 120))
    image = np.random.default_rng(5).random(grid.shape)
    s = tile_shifts(image, image, np.ones(grid.shape, bool), size=30, n=4)
    assert len(s) == 16 and np.abs(s[:, 2:]).max() < 1e-9
    Xc, Yc = grid.cell_centres()
    starts = [(r0, c0) for r0 in (0, 20, 40, 60) for c0 in (0, 30, 60, 90)]  # (H - size) i // (n - 1)
    for (r, c, _, _), (r0, c0) in zip(s, starts):
        X, Y = grid.xy_of(r, c)
        # the middle of the tile's outer edges on the ground, and the mean of its cell centres
        west, east = Xc[c0] - grid.cell_size / 2, Xc[c0 + 29] + grid.cell_size / 2
        north, south = Yc[r0] + grid.cell_size / 2, Yc[r0 + 29] - grid.cell_size / 2
        assert np.isclose(X, (west + east) / 2) and np.isclose(Y, (north + south) / 2)
        assert np.isclose(X, Xc[c0 : c0 + 30].mean()) and np.isclose(Y, Yc[r0 : r0 + 30].mean())
    assert tile_centre(0, 30) == 14.5


def test_tile_shifts_measures_a_known_shift():
    ref = ground_texture(Georeference(0.5, 199.5, 1.0, (200, 200)), detail=2.0).astype(float)
    moved = ndimage.shift(ref, (2, -3), order=0, mode="nearest")  # content 2 rows down, 3 columns left
    valid = np.zeros(ref.shape, bool)
    valid[10:190, 10:190] = True
    s = tile_shifts(ref, moved, valid, size=48, n=6)
    assert len(s) == 16  # only the tiles inside the valid area
    assert np.allclose(s[:, 2:], [-2.0, 3.0], atol=0.2)  # the shift that moves it back (tiles are not periodic)


def test_truth_on_is_the_bilinear_texture_at_the_cell_centres():
    tex_ref = Georeference(0.5, 99.5, 1.0, (100, 100))
    tex = ground_texture(tex_ref, detail=2.0)
    grid = Georeference(20.25, 80.75, 0.5, (40, 60))
    values, ok = truth_on(grid, tex, tex_ref)
    assert values.shape == ok.shape == grid.shape and ok.all()
    X, Y = grid.cell_centres()
    rows, cols = np.meshgrid(99.5 - Y, X - 0.5, indexing="ij")  # the texture's pixel positions, written out
    expected = ndimage.map_coordinates(tex.astype(float), [rows, cols], order=1)
    assert np.abs(values.astype(float) - expected).max() <= 0.5 + 1e-9  # rounded to the texture's uint8
    _, ok = truth_on(Georeference(99.75, 50.0, 1.0, (1, 2)), tex, tex_ref)
    assert ok.tolist() == [[True, False]]
