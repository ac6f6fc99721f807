"""Benchmark: two-view intersection of 1e6 points, photolib against OpenCV.

    python benchmarks/bench_intersection.py [--points N] [--repeat R]

Same inputs, same run: OpenCV's linear ``cv2.triangulatePoints`` (homogeneous DLT, an SVD
per point) with the photos' DLT matrices, photolib's DLT intersection (the lecture's
system) and photolib's collinearity least squares to convergence with sigma0 and the
covariance. Targets (issue 7): DLT at most 1/3 of OpenCV's time; collinearity at most
OpenCV's time.
"""

import argparse

import numpy as np
from common import lecture_points, median_time

from photolib.dlt import dlt_from_orientation, dlt_intersection
from photolib.intersection import collinearity_intersection


def run(points=1_000_000, repeat=5):
    import cv2

    photos, truth, xy = lecture_points(points, noise_mm=0.002)
    P = [dlt_from_orientation(p).matrix for p in photos]
    a, b = np.ascontiguousarray(xy[:, 0].T), np.ascontiguousarray(xy[:, 1].T)

    def opencv():
        h = cv2.triangulatePoints(P[0], P[1], a, b)
        return (h[:3] / h[3]).T

    t_cv, X_cv = median_time(opencv, repeat)
    t_dlt, r_dlt = median_time(lambda: dlt_intersection(photos, xy), repeat)
    t_col, r_col = median_time(lambda: collinearity_intersection(photos, xy), max(1, repeat // 2))
    rows = [
        ("OpenCV triangulatePoints (homogeneous DLT)", t_cv, X_cv),
        ("photolib DLT intersection (lecture's system)", t_dlt, r_dlt.ground),
        ("photolib collinearity LSQ (converged, sigma0, covariance)", t_col, r_col.ground),
    ]
    lines = [
        f"{points} two-view points, 2 um image noise; medians of {repeat} runs",
        "",
        "| method | time (s) | points/s | time / OpenCV | RMS error vs truth (mm) | max diff vs OpenCV (mm) |",
        "|---|---|---|---|---|---|",
    ]
    for name, t, X in rows:
        rms = np.sqrt(np.mean(np.sum((X - truth) ** 2, axis=1))) * 1000
        diff = np.abs(X - X_cv).max() * 1000
        lines.append(f"| {name} | {t:.3f} | {points / t / 1e6:.2f} M | {t / t_cv:.2f} | {rms:.1f} | {diff:.3f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--points", type=int, default=1_000_000)
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    print(run(args.points, args.repeat))
