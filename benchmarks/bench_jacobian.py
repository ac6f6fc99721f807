"""Benchmark: the SymPy-generated collinearity Jacobian against a hand-written textbook formula.

    python benchmarks/bench_jacobian.py [--points N] [--repeat R]

Both compute x, y and the six partials d(x, y)/d(X, Y, Z) for 1e6 ground points, element by
element in the same chunks; the hand-written one uses the lecture's simplified form
dF/dX = (-m31 (x - x0) - f m11) / q. Targets (issue 7): generated at most 1.25x the
hand-written time, at least 5 M points/s.
"""

import argparse

import numpy as np
from common import lecture_points, median_time

from photolib._generated.collinearity import collinearity_ground_jacobian
from photolib.collinearity import CHUNK, ground_jacobian

try:
    from photolib.collinearity import _ground_args
except ImportError:  # pragma: no cover
    _ground_args = None


def textbook(X, Y, Z, X0, Y0, Z0, m11, m12, m13, m21, m22, m23, m31, m32, m33, x0, y0, f):
    """The lecture's formulas, written by hand."""
    dX, dY, dZ = X - X0, Y - Y0, Z - Z0
    q = m31 * dX + m32 * dY + m33 * dZ
    iq = 1.0 / q
    x = x0 - f * (m11 * dX + m12 * dY + m13 * dZ) * iq
    y = y0 - f * (m21 * dX + m22 * dY + m23 * dZ) * iq
    ex, ey = x - x0, y - y0
    return (
        x,
        y,
        (-m31 * ex - f * m11) * iq,
        (-m32 * ex - f * m12) * iq,
        (-m33 * ex - f * m13) * iq,
        (-m31 * ey - f * m21) * iq,
        (-m32 * ey - f * m22) * iq,
        (-m33 * ey - f * m23) * iq,
    )


def chunked(func, pts, args):
    out = [np.empty(pts.shape[0]) for _ in range(8)]
    for s in range(0, pts.shape[0], CHUNK):
        p = pts[s : s + CHUNK]
        for o, r in zip(out, func(p[:, 0], p[:, 1], p[:, 2], *args)):
            o[s : s + CHUNK] = r
    return out


def run(points=1_000_000, repeat=7):
    photos, truth, _ = lecture_points(points)
    photo = photos[0]
    args = _ground_args(photo)
    pts = np.ascontiguousarray(truth)
    t_hand, hand = median_time(lambda: chunked(textbook, pts, args), repeat)
    t_gen, gen = median_time(lambda: chunked(collinearity_ground_jacobian, pts, args), repeat)
    t_api, _ = median_time(lambda: ground_jacobian(photo, pts), repeat)
    agree = max(float(np.abs(a - b).max()) for a, b in zip(hand, gen))
    lines = [
        f"{points} points, chunks of {CHUNK}; medians of {repeat} runs",
        "",
        "| evaluation | time (s) | points/s | time / hand-written |",
        "|---|---|---|---|",
        f"| hand-written textbook formula | {t_hand:.3f} | {points / t_hand / 1e6:.2f} M | 1.00 |",
        f"| SymPy-generated (cse) | {t_gen:.3f} | {points / t_gen / 1e6:.2f} M | {t_gen / t_hand:.2f} |",
        f"| photolib.collinearity.ground_jacobian (checks + (N,2,3) output) | {t_api:.3f} | "
        f"{points / t_api / 1e6:.2f} M | {t_api / t_hand:.2f} |",
        "",
        f"largest difference generated vs hand-written: {agree:.1e} (mm, mm/m)",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--points", type=int, default=1_000_000)
    p.add_argument("--repeat", type=int, default=7)
    args = p.parse_args()
    print(run(args.points, args.repeat))
