"""Memory that grows with the input as it should: O(N) for N ground control points, never N x N."""

import tracemalloc

import numpy as np

from photolib import Camera, Photo, collinearity, dlt_resection, space_resection


def _gcps(n, seed=1):
    photo = Photo(Camera(0.0, 0.0, 152.0), 2, 3, 6.1, 1114, 862, 1600, unit="deg")
    rng = np.random.default_rng(seed)
    ground = np.column_stack([rng.uniform(500, 1700, n), rng.uniform(300, 1400, n), rng.uniform(0, 200, n)])
    return photo, collinearity(photo, ground) + rng.normal(0, 0.003, (n, 2)), ground


def _peak_mb(call):
    tracemalloc.start()
    try:
        call()
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def test_resection_memory_is_linear_in_the_gcps():
    # 5000 GCPs: a 2N x 2N matrix alone would be 800 MB; the design matrices and residuals are ~ 2 MB
    photo, xy, ground = _gcps(5000)
    dlt_resection(xy[:50], ground[:50])  # warm-up: imports and caches
    assert _peak_mb(lambda: dlt_resection(xy, ground)) < 40
    result = space_resection(photo.camera, xy, ground)
    assert np.allclose([result.photo.X0, result.photo.Y0, result.photo.Z0], [photo.X0, photo.Y0, photo.Z0], atol=0.05)
    assert _peak_mb(lambda: space_resection(photo.camera, xy, ground)) < 60
