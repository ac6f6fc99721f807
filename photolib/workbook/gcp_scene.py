"""Ground control for notebook 08: visible terrain points, GCP layouts, simulated measurements,
and the experiment "check-point error against the number and spread of the GCPs".

The notebook's random numbers are drawn here in the order the notebook drew them, so its printed
numbers do not change by moving the code.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from photolib import (
    DEM,
    Camera,
    Photo,
    PhotolibError,
    Sensor,
    collinearity,
    dlt_projection,
    dlt_resection,
    hidden_from_camera,
    image_footprint,
    monoplot_robust,
    projective_transformation,
    space_resection,
)
from photolib.report import fmt

__all__ = [
    "visible_ground_points",
    "spread_gcps",
    "measure",
    "gcp_ids",
    "grid_pattern",
    "square_outline",
    "check_point_rmse",
    "fit_and_check",
    "METHODS",
    "gcp_count_experiment",
    "experiment_table",
]


def visible_ground_points(photo: Photo, sensor: Sensor, dem: DEM, n: int, seed: int, margin: float = 5.0) -> np.ndarray:
    """``n`` random terrain points that ``photo`` sees, shape (n, 3), m.

    X, Y uniform around the photo's footprint (200 m beyond it), Z from the DEM; a point is kept
    when it falls inside the frame (``margin`` mm from its edge) and no terrain hides it from the camera.
    """
    half = sensor.frame_mm[0] / 2
    rng = np.random.default_rng(seed)
    corners = image_footprint(photo, sensor, dem.mean_height)[:, :2]
    XY = rng.uniform(corners.min(axis=0) - 200, corners.max(axis=0) + 200, (6 * n, 2))
    ground = np.column_stack([XY, dem.height(XY[:, 0], XY[:, 1])])
    ground = ground[np.all(np.abs(collinearity(photo, ground)) < half - margin, axis=1)]
    hidden, _ = hidden_from_camera(photo, dem, ground)
    ground = ground[~hidden]
    if len(ground) < n:
        raise ValueError(f"only {len(ground)} of the {6 * n} candidates are visible; draw more")
    return ground[:n]


def spread_gcps(photo: Photo, candidates: np.ndarray, pattern: npt.ArrayLike) -> np.ndarray:
    """For each image position of ``pattern`` (mm), the candidate ground point the photo sees nearest to it."""
    xy = collinearity(photo, candidates)
    return np.array([candidates[np.argmin(np.hypot(*(xy - p).T))] for p in np.asarray(pattern, dtype=float)])


def measure(photo: Photo, ground: np.ndarray, rng: np.random.Generator, sigma: float) -> np.ndarray:
    """Measured image coordinates (n, 2), mm: collinearity with ``photo`` plus N(0, ``sigma``) per coordinate."""
    return collinearity(photo, ground) + rng.normal(0.0, sigma, (len(ground), 2))


def gcp_ids(n: int) -> list[str]:
    """``["G01", "G02", ...]``, n of them."""
    return [f"G{i:02d}" for i in range(1, n + 1)]


def grid_pattern(nx: int, ny: int, half: float = 75.0) -> np.ndarray:
    """An nx x ny grid of image positions (mm) within +-``half``, row by row from the top left."""
    return np.array([[x, y] for y in np.linspace(half, -half, ny) for x in np.linspace(-half, half, nx)])


def square_outline(centre: npt.ArrayLike, half: float = 300.0, n: int = 61) -> np.ndarray:
    """Points along the border of a square of side 2 ``half`` around ``centre`` (X, Y), shape (4 n, 2), m."""
    t = np.linspace(-half, half, n)
    sides = [
        np.column_stack([t, -half + 0 * t]),
        np.column_stack([half + 0 * t, t]),
        np.column_stack([-t, half + 0 * t]),
        np.column_stack([-half + 0 * t, -t]),
    ]
    return np.asarray(centre, dtype=float)[:2] + np.vstack(sides)


def check_point_rmse(truth: Photo, dem: DEM, check: np.ndarray, model_xy: np.ndarray) -> float:
    """RMS planimetric error (m) of a product that samples the photo at ``model_xy`` for the check
    points ``check`` (NaN when a check point falls off the terrain)."""
    seen = monoplot_robust(truth, dem, model_xy, errors="flag").ground
    d = np.hypot(*(seen[:, :2] - check[:, :2]).T)
    return float(np.sqrt(np.mean(d**2))) if np.all(np.isfinite(d)) else np.nan


METHODS = {"homography": 4, "DLT": 6, "resection": 3}
"""The orientation methods of the experiment and the least number of GCPs each needs."""


def fit_and_check(
    method: str,
    xy: np.ndarray,
    ground: np.ndarray,
    camera: Camera,
    truth: Photo,
    dem: DEM,
    check: np.ndarray,
    sigma: float,
) -> float:
    """Fit ``method`` (a key of :data:`METHODS`) to the GCPs and return its check-point RMSE, m
    (NaN for a failed fit: degenerate GCPs, no convergence)."""
    try:
        if method == "homography":
            model_xy = projective_transformation(xy, ground).inverse(check[:, :2])
        elif method == "DLT":
            model_xy = dlt_projection(dlt_resection(xy, ground).params, check)
        else:
            r = space_resection(camera, xy, ground, initial="similarity", history=False, sigma0_prior=sigma)
            model_xy = collinearity(r.photo, check, check=False)
        return check_point_rmse(truth, dem, check, model_xy)
    except PhotolibError:
        return np.nan


def gcp_count_experiment(
    camera: Camera,
    truth: Photo,
    dem: DEM,
    check: np.ndarray,
    layouts: Mapping[str, np.ndarray],
    counts: Sequence[int],
    draws: int,
    rng: np.random.Generator,
    sigma: float,
) -> dict[tuple[str, str, int], list[float]]:
    """For each layout (name -> candidate GCPs), number of GCPs and draw: pick the GCPs at random,
    measure them, fit every method that has enough GCPs and record its check-point RMSE.

    Returns ``{(layout, method, n): [RMSE per draw, m]}``.
    """
    experiment: dict[tuple[str, str, int], list[float]] = {}
    for layout, candidates in layouts.items():
        for n in counts:
            for _ in range(draws):
                ground = candidates[rng.choice(len(candidates), n, replace=False)]
                xy = measure(truth, ground, rng, sigma)
                for method, least in METHODS.items():
                    if n >= least:
                        rmse = fit_and_check(method, xy, ground, camera, truth, dem, check, sigma)
                        experiment.setdefault((layout, method, n), []).append(rmse)
    return experiment


def experiment_table(experiment: Mapping[tuple[str, str, int], list[float]], counts: Sequence[int]) -> str:
    """The experiment as text: median RMSE per number of GCPs, layout and method, with the number
    of failed draws in brackets."""
    layouts = list(dict.fromkeys(key[0] for key in experiment))
    head = " ".join(f"{layout + ', ' + m:>24}" for layout in layouts for m in METHODS)
    lines = [f"{'GCPs':>4} " + head]
    for n in counts:
        cells = []
        for layout in layouts:
            for method in METHODS:
                v = np.array(experiment.get((layout, method, n), []))
                if v.size == 0:
                    cells.append("-")
                    continue
                ok = v[np.isfinite(v)]
                failed = v.size - ok.size
                cells.append(f"{fmt(np.median(ok), 2) if ok.size else 'n/a'}" + (f" [{failed}]" if failed else ""))
        lines.append(f"{n:>4} " + " ".join(f"{c:>24}" for c in cells))
    return "\n".join(lines)
