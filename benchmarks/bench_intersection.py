"""Benchmark: two-view intersection of 1e6 points, photolib against OpenCV.

    python benchmarks/bench_intersection.py [--points N] [--repeat R]

Same inputs, same process: OpenCV's linear ``cv2.triangulatePoints`` (homogeneous DLT, an SVD
per point) with the photos' DLT matrices, photolib's DLT intersection (the lecture's system) and
photolib's collinearity least squares to convergence with sigma0 and the covariance. Every method
runs once untimed first (one-off imports such as scipy.stats inside ``w_critical``, first-touch
allocations), then the methods are timed in turn, round after round (OpenCV, DLT, collinearity,
OpenCV, ...), so that a change of the machine's load hits all of them alike; the tables give the
median of ``repeat`` (>= 5) warm runs and each method's ratio to OpenCV, with the load average
before and after. Targets (issue 13): DLT at most 1/3 of OpenCV's time; collinearity least
squares with precision at most 1/2 of OpenCV's time.
"""

import argparse
import os
import platform
import statistics
import time

import numpy as np
from common import lecture_points

from photolib import collinearity_intersection, dlt_from_orientation, dlt_intersection
from photolib.adjustment import w_critical

#: Smallest number of timed runs per method.
MIN_REPEAT = 5


def alternating_medians(methods, repeat):
    """Median wall and CPU time (s) of each ``methods[name]()`` over ``repeat`` rounds, timed in turn.

    Returns {name: (wall, cpu)} and {name: last result}. One untimed warm-up call each comes first.
    """
    out = {name: f() for name, f in methods.items()}  # warm-up: one-off imports, first-touch memory
    times = {name: [] for name in methods}
    for _ in range(repeat):
        for name, f in methods.items():
            t, c = time.perf_counter(), time.process_time()
            out[name] = f()
            times[name].append((time.perf_counter() - t, time.process_time() - c))
    med = {name: tuple(statistics.median(v[i] for v in ts) for i in (0, 1)) for name, ts in times.items()}
    return med, out


def machine():
    """One line about the machine: CPU count, Python, NumPy, OpenCV threads."""
    import cv2

    return (
        f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, NumPy {np.__version__}, "
        f"OpenCV {cv2.__version__} ({cv2.getNumThreads()} threads)"
    )


def run(points=1_000_000, repeat=MIN_REPEAT):
    import cv2

    repeat = max(int(repeat), 1)
    photos, truth, xy = lecture_points(points, noise_mm=0.002)
    P = [dlt_from_orientation(p).matrix for p in photos]
    a, b = np.ascontiguousarray(xy[:, 0].T), np.ascontiguousarray(xy[:, 1].T)
    w_critical(0.001)  # scipy.stats' one-off import, outside every timing

    def opencv():
        h = cv2.triangulatePoints(P[0], P[1], a, b)
        return (h[:3] / h[3]).T

    methods = {
        "OpenCV triangulatePoints (homogeneous DLT)": opencv,
        "photolib DLT intersection (lecture's system)": lambda: dlt_intersection(photos, xy).ground,
        "photolib collinearity LSQ (converged, sigma0, covariance)": lambda: collinearity_intersection(photos, xy),
    }
    load_before = os.getloadavg()
    med, out = alternating_medians(methods, repeat)
    load_after = os.getloadavg()
    t_cv = med["OpenCV triangulatePoints (homogeneous DLT)"][0]
    X_cv = out["OpenCV triangulatePoints (homogeneous DLT)"]
    lines = [
        f"{points} two-view points, 2 um image noise; medians of {repeat} warm runs, the methods timed in turn",
        f"machine: {machine()}; load average (1, 5, 15 min) before "
        + ", ".join(f"{v:.2f}" for v in load_before)
        + ", after "
        + ", ".join(f"{v:.2f}" for v in load_after),
        "",
        "| method | time (s) | CPU time (s) | points/s | time / OpenCV | RMS error vs truth (mm) | max diff vs OpenCV (mm) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, (t, cpu) in med.items():
        X = out[name] if isinstance(out[name], np.ndarray) else out[name].ground
        rms = np.sqrt(np.mean(np.sum((X - truth) ** 2, axis=1))) * 1000
        diff = np.abs(X - X_cv).max() * 1000
        lines.append(
            f"| {name} | {t:.3f} | {cpu:.3f} | {points / t / 1e6:.2f} M | {t / t_cv:.2f} | {rms:.1f} | {diff:.3f} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--points", type=int, default=1_000_000)
    p.add_argument("--repeat", type=int, default=MIN_REPEAT, help=f"timed runs per method (default {MIN_REPEAT})")
    args = p.parse_args()
    print(run(args.points, args.repeat))
