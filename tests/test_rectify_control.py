"""Rectification with a homography / a DLT fitted to GCPs (exercise 5.3 methods 1, 2) against the true orientation."""

import numpy as np
import pytest

from photolib import (
    BehindCameraError,
    Georeference,
    InputError,
    collinearity,
    dlt_resection,
    orthophoto,
    projective_transformation,
    rectify_object_space,
    rectify_with_dlt,
    rectify_with_homography,
)
from photolib.workbook.scene import ridge_dem, scene_photo

PHOTO, SENSOR, _ = scene_photo("2")
Z = 160.0
# a "coordinate image": band 0 holds each pixel's row, band 1 its column (bilinear reproduces them exactly),
# so a rectified cell holds the fractional pixel position it was resampled at
ROWS, COLS = np.meshgrid(np.arange(400.0), np.arange(400.0), indexing="ij")
COORDS = np.dstack([ROWS, COLS]).astype(np.float32)
GRID = Georeference.from_bounds(1300.0, 300.0, 2600.0, 1500.0, 10.0)


def _gcps(heights, xs=(1400.0, 1950.0, 2500.0)):
    """Nine GCPs spread over the photo's footprint (X, Y), with Z from ``heights(X, Y)``, and their image points."""
    X, Y = np.meshgrid(xs, [400.0, 900.0, 1400.0])
    g = np.column_stack([X.ravel(), Y.ravel(), heights(X.ravel(), Y.ravel())])
    return collinearity(PHOTO, g), g


def _compare(a, b):
    """Largest pixel-position difference over the cells valid in both, px; and the share of such cells."""
    both = a.valid & b.valid
    return float(np.abs(a.image[both] - b.image[both]).max()), float(both.mean())


def test_homography_on_flat_ground_is_the_true_rectification():
    xy, g = _gcps(lambda X, Y: 0 * X + Z)
    t = projective_transformation(xy, g)
    r = rectify_with_homography(COORDS, t, SENSOR, grid=GRID)
    ref = rectify_object_space(PHOTO, SENSOR, COORDS, height=Z, grid=GRID)
    d, share = _compare(r, ref)
    assert d < 0.02 and share > 0.9  # px
    assert (r.codes != ref.codes).mean() < 0.002  # only cells on the photo's edge may differ
    assert r.photo is None and r.height == pytest.approx(Z)
    cell = r.trace(60, 70)
    assert np.allclose(cell.pixel, r.image[60, 70], atol=1e-3)


def test_dlt_on_flat_ground_is_the_true_rectification():
    xy, g = _gcps(lambda X, Y: 100.0 + 0.05 * (X - 1400) + 40 * np.sin(Y / 300))  # GCPs not coplanar
    dlt = dlt_resection(xy, g)
    r = rectify_with_dlt(COORDS, dlt, SENSOR, Z, grid=GRID)
    ref = rectify_object_space(PHOTO, SENSOR, COORDS, height=Z, grid=GRID)
    d, share = _compare(r, ref)
    assert d < 0.02 and share > 0.9
    assert np.allclose(r.trace(50, 50).pixel, ref.trace(50, 50).pixel, atol=1e-3)
    default = rectify_with_dlt(COORDS[..., 0], dlt.params, SENSOR, Z)  # the footprint's grid, about the GSD
    assert default.gsd == pytest.approx(4.7, abs=0.1) and default.counts["valid"] > 0.9 * 400 * 400


def test_homography_keeps_the_relief_error_on_the_ridge_and_the_dlt_does_not():
    dem = ridge_dem(crest_x=2000.0, front=300.0, back=300.0, extent=(1000.0, 0.0, 3000.0, 2000.0))
    xy, g = _gcps(lambda X, Y: dem.height(X, Y))
    truth = orthophoto(PHOTO, SENSOR, COORDS, dem, grid=GRID, occlusion=False)
    by_dlt = rectify_with_dlt(COORDS, dlt_resection(xy, g), SENSOR, dem, grid=GRID)
    assert _compare(by_dlt, truth)[0] < 0.02
    assert by_dlt.height is None and by_dlt.height_at(2000.0, 900.0) == pytest.approx(250.0)
    # the homography from GCPs on the flat ground beside the ridge: right there, displaced on the ridge
    xy, g = _gcps(lambda X, Y: dem.height(X, Y), xs=(1400.0, 1600.0, 2450.0))
    assert np.allclose(g[:, 2], 100.0)
    by_h = rectify_with_homography(COORDS, projective_transformation(xy, g), SENSOR, grid=GRID)
    both = by_h.valid & truth.valid
    shift = np.linalg.norm(by_h.image - truth.image, axis=-1)
    X = GRID.cell_centres()[0]
    crest, flat = both & (np.abs(X - 2000.0) < 10)[None, :], both & (np.abs(X - 1450.0) < 50)[None, :]
    assert np.median(shift[flat]) < 0.02  # px
    assert np.median(shift[crest]) > 5.0  # px: the crest, 150 m above the GCPs' plane, keeps its relief displacement


def test_bad_inputs():
    xy, g = _gcps(lambda X, Y: 0 * X + Z)
    with pytest.raises(InputError, match="transform"):
        rectify_with_homography(COORDS, "H", SENSOR)
    with pytest.raises(InputError, match="dlt"):
        rectify_with_dlt(COORDS, PHOTO, SENSOR, Z)
    with pytest.raises(InputError, match="terrain"):
        rectify_with_dlt(COORDS, dlt_resection(*_gcps(lambda X, Y: 100 + 40 * np.sin(Y / 300))), SENSOR, "flat")
    with pytest.raises(BehindCameraError):
        tilted = projective_transformation(xy, g)
        tilted.matrix = tilted.matrix @ np.diag([1.0, 1.0, 1.0]) + np.array([[0, 0, 0], [0, 0, 0], [0.05, 0, 0]])
        rectify_with_homography(COORDS, tilted, SENSOR)
