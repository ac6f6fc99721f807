"""Benchmark: wall time of the project's whole test suite (README: ``python -m pytest``).

    python benchmarks/bench_suite.py [--python PATH] [--collect-only] [--timeout S]

Runs ``PYTHON -m pytest -q --durations=5`` in the project directory in a subprocess (unit
tests, doctests, the generated-code check and the notebooks under nbval, on the two xdist
workers that pyproject.toml's addopts ask for) and prints a Markdown table with the wall time
and pytest's summary line, plus the five slowest tests. PYTHON is the interpreter this script
runs with, or ``--python`` (e.g. the project's ``.venv/bin/python``); it needs the project's
requirements.txt installed. Target: under three minutes on two cores.
"""

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 180.0

#: ``benchmarks/run_all.py --quick``: collect the tests only (checks the command, times nothing useful).
QUICK = dict(collect_only=True)

_SUMMARY = re.compile(r"\b\d+ (passed|failed|errors?|skipped|xfailed|xpassed|deselected|warnings?|tests? collected)\b")


def _summary_line(output):
    """pytest's final summary ('12 passed, 1 skipped in 3.4s'), without the ===== decoration."""
    for line in reversed(output.splitlines()):
        text = line.strip().strip("=").strip()
        if _SUMMARY.search(text) or text.startswith("no tests ran"):
            return text
    return "(no pytest summary line found)"


def _slowest(output, n=5):
    rows, on = [], False
    for line in output.splitlines():
        if "slowest" in line and "durations" in line:
            on = True
            continue
        if on:
            m = re.match(r"\s*([\d.]+)s\s+(\w+)\s+(\S.*)$", line)
            if m:
                rows.append((float(m.group(1)), m.group(2), m.group(3)))
            elif (rows or not line.strip()) and rows:
                break
    return rows[:n]


def run(python=None, collect_only=False, timeout=1200, extra_args=()):
    python = python or sys.executable
    cmd = [python, "-m", "pytest", "-q"]
    cmd += ["--collect-only"] if collect_only else ["--durations=5"]
    cmd += list(extra_args)
    env = dict(os.environ)
    env.setdefault("PYTHONHASHSEED", "0")
    t = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)
        wall = time.perf_counter() - t
        out = proc.stdout + proc.stderr
        code = proc.returncode
    except subprocess.TimeoutExpired as err:
        wall = time.perf_counter() - t
        out = (err.stdout or b"").decode() if isinstance(err.stdout, bytes) else (err.stdout or "")
        code = None
    shown = " ".join(Path(c).name if i == 0 else c for i, c in enumerate(cmd))
    if code is None:
        verdict = f"timed out after {timeout} s"
    elif collect_only:
        verdict = "collection only (--quick): not a timing of the suite"
    else:
        verdict = (
            f"{'under' if wall < TARGET_S else 'OVER'} {TARGET_S:.0f} s; "
            f"{'all passing' if code == 0 else 'NOT all passing'}"
        )
    lines = [
        f"`{shown}` at the repository root with the benchmark environment's Python; {os.cpu_count()} cores",
        "",
        "| run | wall time (s) | exit status | pytest summary | target |",
        "|---|---|---|---|---|",
        f"| {'collect only' if collect_only else 'whole suite'} | {wall:.1f} | {code} | {_summary_line(out)} | "
        f"{verdict} |",
    ]
    slow = _slowest(out)
    if slow:
        lines += [
            "",
            "Slowest tests (pytest --durations=5; per-test time on one xdist worker):",
            "",
            "| time (s) | phase | test |",
            "|---|---|---|",
        ]
        lines += [f"| {s:.1f} | {phase} | `{name}` |" for s, phase, name in slow]
    if code != 0:
        tail = [ln for ln in out.splitlines() if ln.strip()][-15:]
        lines += ["", "Last lines of pytest's output:", "", "```", *tail, "```"]
    return "\n".join(lines)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--python", help="interpreter with the project's requirements (default: this one)")
    p.add_argument("--collect-only", action="store_true", help="only collect the tests (smoke run)")
    p.add_argument("--timeout", type=float, default=1200, help="give up after this many seconds")
    a = p.parse_args()
    print(run(a.python, a.collect_only, a.timeout))
