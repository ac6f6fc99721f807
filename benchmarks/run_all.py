"""Run every benchmark and write one Markdown report.

    python benchmarks/run_all.py [--quick] [--out benchmarks/results.md] [--only NAME ...] [--in-process]

Discovers ``benchmarks/bench_*.py``, imports each and calls its ``run()``, which returns a
Markdown table (or several). Each benchmark runs in a fresh interpreter (this one,
``sys.executable``), one after the other, so that one's memory high-water mark, threads and
caches do not leak into the next (the orthophoto benchmark measures peak memory);
``--in-process`` imports and runs them all in this process instead.

A module that cannot be imported (a missing package, a peer's photolib module not written
yet) or has no ``run()`` is recorded as "skipped: reason"; one whose ``run()`` raises, as
"failed" with the end of the traceback. The report starts with the date and the machine
(cores, CPU, Python, NumPy and the compared packages' versions, OPENBLAS_CORETYPE if set, the load average); the end, the load average again.

``--quick`` is a smoke run with small sizes: ``run(**QUICK)`` if the module defines a
``QUICK`` dict, else ``run(quick=True)`` if run() takes ``quick``, else small ``points`` and
``repeat=1`` if run() takes those, else plain ``run()``. Its numbers are not measurements.
"""

import argparse
import datetime
import importlib
import inspect
import json
import os
import platform
import subprocess
import sys
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
QUICK_POINTS = 20_000


def discover():
    return sorted(p.stem for p in HERE.glob("bench_*.py"))


def quick_kwargs(module):
    """Keyword arguments of ``module.run`` for a smoke run, and how they were chosen."""
    if isinstance(getattr(module, "QUICK", None), dict):
        return dict(module.QUICK), "QUICK"
    params = inspect.signature(module.run).parameters
    if "quick" in params:
        return {"quick": True}, "quick=True"
    kw = {}
    if "points" in params:
        kw["points"] = QUICK_POINTS
    if "repeat" in params:
        kw["repeat"] = 1
    return kw, ("points/repeat" if kw else "defaults (no quick settings)")


def run_one(name, quick):
    """Import ``name`` and run it: a dict with status ("ok", "skipped", "failed"), text and timing."""
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))
    try:
        module = importlib.import_module(name)
    except Exception as err:  # ImportError, or a peer's module failing at import time
        return {"status": "skipped", "text": f"skipped: cannot import: {type(err).__name__}: {err}"}
    if not callable(getattr(module, "run", None)):
        return {"status": "skipped", "text": "skipped: no run() function (yet)"}
    kwargs, how = quick_kwargs(module) if quick else ({}, "full size")
    t = time.perf_counter()
    try:
        text = module.run(**kwargs)
    except Exception as err:
        tb = traceback.format_exc().strip().splitlines()[-12:]
        return {
            "status": "failed",
            "seconds": time.perf_counter() - t,
            "how": how,
            "kwargs": repr(kwargs),
            "text": "failed: " + f"{type(err).__name__}: {err}\n\n```\n" + "\n".join(tb) + "\n```",
        }
    return {
        "status": "ok",
        "seconds": time.perf_counter() - t,
        "how": how,
        "kwargs": repr(kwargs),
        "text": str(text).rstrip(),
    }


def run_child(name, quick):
    """``run_one`` in a fresh interpreter; its result comes back as JSON on the last stdout line."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", name] + (["--quick"] if quick else [])
    proc = subprocess.run(cmd, cwd=HERE.parent, capture_output=True, text=True)
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith("{"):
            try:
                return json.loads(line)
            except json.JSONDecodeError:
                break
    tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-12:])
    return {
        "status": "failed",
        "text": f"failed: the benchmark process ended with status {proc.returncode}\n\n```\n{tail}\n```",
    }


def _version(dist):
    try:
        from importlib.metadata import version

        return version(dist)
    except Exception:
        return None


def _cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _first_doc_line(path):
    """First line of a module's docstring, read without importing it."""
    try:
        text = path.read_text()
    except OSError:
        return ""
    parts = text.split('"""')
    return parts[1].strip().splitlines()[0] if len(parts) > 2 and parts[1].strip() else ""


def header(quick):
    import numpy as np

    cores = os.cpu_count()
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = cores
    packages = ", ".join(
        f"{d} {v}"
        for d in ("photolib", "numpy", "scipy", "opencv-python", "orthority", "weitsicht", "rasterio")
        if (v := _version(d))
    )
    lines = [
        "# photolib benchmarks" + (" (--quick smoke run: small sizes, not measurements)" if quick else ""),
        "",
        f"- date: {datetime.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}",
        f"- machine: {cores} cores ({usable} usable by this process), {_cpu_model()}, "
        f"{platform.system()} {platform.release()}",
        f"- Python {platform.python_version()}; NumPy {np.__version__}",
        f"- packages: {packages}",
    ]
    blas = os.environ.get("OPENBLAS_CORETYPE")
    if blas:
        lines.append(
            f"- note: OPENBLAS_CORETYPE={blas} is set, so OpenBLAS uses its {blas} kernels instead of "
            "detecting the CPU; NumPy/SciPy linear-algebra timings depend on it"
        )
    threads = {
        k: os.environ[k] for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS") if k in os.environ
    }
    if threads:
        lines.append("- thread limits: " + ", ".join(f"{k}={v}" for k, v in threads.items()))
    lines.append(
        "- shared machine: absolute times drift between runs; compare the ratios measured in the same "
        "run, and see each table for the number of repeats behind its medians"
    )
    lines.append(f"- load average at the start (1, 5, 15 min): {_load_text()}")
    return lines


def _load_text():
    try:
        return ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="small sizes: a smoke run")
    p.add_argument("--out", default=str(HERE / "results.md"), help="report file (default benchmarks/results.md)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="run only these (bench_monoplot or monoplot)")
    p.add_argument("--in-process", action="store_true", help="run every benchmark in this process")
    p.add_argument("--child", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        print(json.dumps(run_one(a.child, a.quick)))
        return 0
    names = discover()
    if a.only:
        wanted = {n if n.startswith("bench_") else f"bench_{n}" for n in a.only}
        unknown = wanted - set(names)
        if unknown:
            p.error(f"no such benchmark: {', '.join(sorted(unknown))} (have: {', '.join(names)})")
        names = [n for n in names if n in wanted]
    out = header(a.quick)
    out += ["", "| benchmark | status | wall time (s) | sizes |", "|---|---|---|---|"]
    sections, statuses, t_all = [], [], time.perf_counter()
    for name in names:
        print(f"running {name} ...", file=sys.stderr, flush=True)
        r = run_one(name, a.quick) if a.in_process else run_child(name, a.quick)
        secs = f"{r['seconds']:.1f}" if "seconds" in r else ""
        sizes = r.get("kwargs", "") if a.quick else ("defaults" if r["status"] != "skipped" else "")
        out.append(f"| {name} | {r['status']} | {secs} | {sizes} |")
        print(f"  {name}: {r['status']} {secs}", file=sys.stderr, flush=True)
        statuses.append(r["status"])
        doc = _first_doc_line(HERE / f"{name}.py")
        sections += ["", f"## {name}", ""] + ([f"*{doc}*", ""] if doc else []) + [r["text"]]
    out += sections
    out += ["", f"Total: {time.perf_counter() - t_all:.0f} s; load average at the end: {_load_text()}.", ""]
    Path(a.out).write_text("\n".join(out))
    print(f"wrote {a.out}", file=sys.stderr)
    return 1 if "failed" in statuses else 0


if __name__ == "__main__":
    sys.exit(main())
