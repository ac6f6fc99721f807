"""Benchmark: the command line end to end on a big project file (issue 13, item 2).

    python benchmarks/bench_cli.py [--points N ...] [--repeat R] [--methods collinearity dlt]

Writes a project file with N two-photo points in a temporary folder (the lecture's photos 1 and
2, points in their overlap, 2 um image noise), then runs ``python -m photolib intersect FILE``
(and ``--method dlt``) as a separate process, R times each, methods alternating, and reports
the median wall time (start-up and imports included: what a user waits for) and the peak
resident memory of the process (``os.wait4``). The machine and its load are printed with the
table. Targets: 2e5 points in a few seconds, 2e6 within a minute and 2 GB.
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from common import lecture_points

from photolib.workbook.datasets import data_path


def write_project(path: Path, n: int, seed: int = 0) -> None:
    """A project file with the lecture's cameras and photos and ``n`` points seen in photos 1 and 2."""
    _, _, xy = lecture_points(n, seed=seed, noise_mm=0.002)
    doc = json.loads(data_path("lecture5.json").read_text())
    doc.pop("points")
    head = json.dumps(doc)[:-1]
    a = np.round(xy, 6).tolist()
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(head + ', "points": {\n')
        step = 100_000
        for s in range(0, n, step):
            lines = (
                f'"{k + 1}": {{"1": [{p[0][0]!r}, {p[0][1]!r}], "2": [{p[1][0]!r}, {p[1][1]!r}]}}'
                for k, p in enumerate(a[s : s + step], start=s)
            )
            fh.write((",\n" if s else "") + ",\n".join(lines))
        fh.write("\n}}\n")


def run_once(argv: list[str]) -> tuple[float, float, int]:
    """Wall time (s), peak RSS (MB) and exit status of ``python -m photolib ARGV``, output discarded."""
    t = time.perf_counter()
    with open(os.devnull, "w") as sink:
        p = subprocess.Popen([sys.executable, "-m", "photolib", *argv], stdout=sink, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode:
        sys.stderr.write(p.stderr.read().decode(errors="replace")[-2000:])
    p.stderr.close()
    return wall, usage.ru_maxrss / 1024, p.returncode


def machine() -> str:
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; load average {load}"


def run(points=(200_000, 1_000_000), repeat=3, methods=("collinearity", "dlt")) -> str:
    lines = [
        f"`python -m photolib intersect` end to end, two-photo points; medians of {repeat} runs",
        f"machine: {machine()}",
        "",
        "| points | method | file (MB) | time (s) | min..max (s) | peak RSS (MB) | points/s |",
        "|---|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as d:
        for n in points:
            path = Path(d) / f"points_{n}.json"
            write_project(path, n)
            size = path.stat().st_size / 1e6
            runs = {m: [] for m in methods}
            for _ in range(repeat):
                for m in methods:  # alternating, so that the load of the machine hits both alike
                    runs[m].append(run_once(["intersect", str(path), "--method", m]))
            for m in methods:
                times = [t for t, _, _ in runs[m]]
                rss = max(r for _, r, _ in runs[m])
                codes = {c for _, _, c in runs[m]}
                t = statistics.median(times)
                lines.append(
                    f"| {n:.0e} | {m} | {size:.0f} | {t:.2f} | {min(times):.2f}..{max(times):.2f} | {rss:.0f} | "
                    f"{n / t / 1e3:.0f} k{'' if codes == {0} else f' (exit {sorted(codes)})'} |"
                )
            path.unlink()
    lines.append(f"\nafter the runs: load average {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return "\n".join(lines)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--points", type=float, nargs="+", default=[2e5, 1e6])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--methods", nargs="+", default=["collinearity", "dlt"], choices=("collinearity", "dlt"))
    args = p.parse_args()
    print(run([int(n) for n in args.points], args.repeat, args.methods))
