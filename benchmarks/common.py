"""Shared helpers of the benchmark scripts: timing medians and the lecture's test geometry."""

import statistics
import time

import numpy as np

from photolib.collinearity import collinearity
from photolib.workbook.datasets import load_lecture5


def median_time(func, repeat=5):
    """Median wall time (s) of ``func()`` over ``repeat`` runs, and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def lecture_points(n, seed=0, noise_mm=0.0):
    """``n`` ground points in the lecture pair's overlap and their image coordinates (N, 2, 2)."""
    photos = [load_lecture5().photos["1"], load_lecture5().photos["2"]]
    rng = np.random.default_rng(seed)
    truth = np.column_stack([rng.uniform(1200, 1800, n), rng.uniform(700, 1500, n), rng.uniform(100, 250, n)])
    xy = np.stack([collinearity(p, truth) for p in photos], axis=1)
    if noise_mm:
        xy = xy + rng.normal(0.0, noise_mm, xy.shape)
    return photos, truth, xy
