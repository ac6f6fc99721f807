"""Benchmark: orthophotos with occlusion masking, 5 to 100 MP, and masking on against off on real and steep terrain.

    python benchmarks/bench_ortho.py [--sizes 5 20 50 100] [--repeat 5] [--cases scene ngi steep5 steep20 ridge] [--quick]

Three tables, every case in a fresh interpreter (so that peak memory is its own):

1. **Sizes.** Photo "1-4k" of ``data/scene.json`` (the lecture's photo 1 as a 23 cm frame of
   4000 x 4000 pixels of 57.5 um, rendered over the course terrain by
   ``photolib.workbook.scene.load_scene``; the first run renders it into the cache, about a
   minute) on ``data/terrain_dem.asc``, occlusion masking on, streamed into a tiled,
   deflate-compressed GeoTIFF; the cell size is the nominal GSD (0.544 m, ~20 MP) scaled by
   sqrt(20 / MP).  Time: the median of ``repeat`` warm runs (after one more); MP/s; the
   process's peak memory (VmHWM) and what the orthophoto added to what it held before.
2. **Masking on and off**, alternately in one process, ``repeat`` pairs after a warm-up
   pair; the ratio is the median of the pairs' ratios (range in brackets).  Cases:
   ``scene`` (as above, 20 MP: gentle terrain, nothing hidden); ``ngi`` (a real aerial
   photo: NGI frame 0182 of ``data/ngi.json``, a DMC frame 640 x 1152 px from 4.6 km over the
   SUDEM 24 m DEM of ``data/ngi/dem.tif``, 149..781 m, at 1.5 m cells, 12 MP); ``steep5``,
   ``steep20`` (steep relief: the course terrain with its relief stretched x4 to
   100..703 m, median slope 39 deg, steepest 74 deg, seen by photo 1-4k tilted by phi = 8 deg
   from 2400 m, at 5 and 20 MP); ``ridge`` (the worst case, a 150 m wall seen from beside it,
   ``photolib.workbook.scene.ridge_dem``, 4000 x 4000 px of 50 um).
3. **Masking quality** of each case on a grid of about 0.3 MP, against an exact per-cell
   ray march as truth (``photolib.visibility.hidden_from_camera`` with a step of 1/100 of a
   cell): "ghost" = hidden cells left unmasked / hidden cells, "wrongly masked" = visible
   cells masked / visible cells.

The machine's load (1-minute load average) is recorded before and after each case.
Targets (issue 13): masking on <= 1.3 x masking off on the NGI photo and on a steep-relief
case; ghost <= 1 % of the hidden ground; visible cells wrongly masked <= 0.01 %; memory flat
from 5 to 100 MP.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()

#: Smoke-run settings for run_all.py --quick (the 400 x 400 px test photo, tiny outputs).
QUICK = {"sizes": (0.1, 0.4), "photo": "1", "repeat": 1, "cases": ("ngi", "ridge"), "quality_mp": 0.02, "quick": True}

#: The masking on/off cases: output size in MP (None: the case's own cell size).
CASES = {"scene": 20.0, "ngi": None, "steep5": 5.0, "steep20": 20.0, "ridge": 20.0}


def proc_status(key):
    """A memory figure of this process from /proc/self/status ("VmRSS", "VmHWM"), bytes."""
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    return 0


def _load():
    return os.getloadavg()[0]


# --------------------------------------------------------------------------- #
# The inputs of the cases
# --------------------------------------------------------------------------- #


def scene_inputs(photo_id="1-4k"):
    """Photo, sensor, image, DEM of the synthetic scene; and the footprint's mean height, m."""
    from photolib import read_dem, read_image
    from photolib.io import load_project
    from photolib.workbook.datasets import data_path
    from photolib.workbook.scene import load_scene

    project = load_project(data_path("scene.json"))
    scene = load_scene(photo_id, project=project)  # renders into the cache on the first run
    image_path = scene.paths["image"]
    del scene
    dem = read_dem(data_path("terrain_dem.asc"))
    return project.photos[photo_id], project.sensor(photo_id), read_image(image_path), dem, 160.3


def dem_from_file(path):
    """A GeoTIFF DEM: photolib's reader, or tifffile and the file's georeference tags (north-up, square cells)."""
    from photolib import DEM, read_dem

    try:
        return read_dem(path)
    except Exception:  # a reader that refuses the NGI DEM's "user-defined" vertical units key (32767)
        import tifffile

        with tifffile.TiffFile(path) as tif:
            page = tif.pages[0]
            sx, sy, _ = page.tags["ModelPixelScaleTag"].value
            tie = page.tags["ModelTiepointTag"].value
            return DEM(page.asarray().astype(float), x_origin=tie[3] + sx / 2, y_origin=tie[4] - sy / 2, cell_size=sx)


def ngi_dem():
    """The NGI DEM, ``data/ngi/dem.tif``."""
    from photolib.workbook.datasets import data_path

    return dem_from_file(data_path("ngi/dem.tif"))


def ngi_inputs(photo_id="0182"):
    """The real NGI photo, its camera and exterior orientation (``data/ngi.json``) and the SUDEM DEM."""
    from photolib import read_image
    from photolib.io import load_project
    from photolib.workbook.datasets import data_path

    project = load_project(data_path("ngi.json"))
    with open(data_path("ngi.json"), encoding="utf-8") as fh:
        image = data_path(json.load(fh)["photos"][photo_id]["image"])
    dem = ngi_dem()
    return project.photos[photo_id], project.sensor(photo_id), read_image(image), dem, dem.mean_height


def steep_dem():
    """The course terrain with its relief stretched x4 (100..703 m): slopes up to 74 degrees, 10 m cells."""
    from photolib import DEM, read_dem
    from photolib.workbook.datasets import data_path

    d = read_dem(data_path("terrain_dem.asc"))
    return DEM(100.0 + 4.0 * (d.heights - 100.0), x_origin=d.x_origin, y_origin=d.y_origin, cell_size=d.cell_size)


def _texture_image(sensor):
    """Pixels for a photo whose content does not matter for the timing: the scene texture on the image grid."""
    from photolib import Georeference
    from photolib.workbook.scene import ground_texture

    return ground_texture(Georeference(0.5, sensor.height_px - 0.5, 1.0, sensor.shape), detail=2.0)


def steep_inputs():
    """Photo 1-4k tilted by phi = 8 degrees from 2400 m over :func:`steep_dem`."""
    from photolib.io import load_project
    from photolib.workbook.datasets import data_path

    project = load_project(data_path("scene.json"))
    photo = project.photos["1-4k"].replace(Z0=2400.0, phi=np.radians(8.0), name="steep")
    sensor = project.sensor("1-4k")
    return photo, sensor, _texture_image(sensor), steep_dem(), 400.0


def ridge_inputs():
    """The worst case: a 150 m wall on flat ground seen from beside it (photolib.workbook.scene.ridge_dem)."""
    from photolib.orientation import Camera, Photo
    from photolib.sensor import Sensor
    from photolib.workbook.scene import ridge_dem

    photo = Photo(Camera(0.008, -0.012, 152.14), 0.0, 0.0, 0.0, 700.0, 750.0, 1100.0, name="ridge")
    sensor = Sensor(4000, 4000, 0.05, name="frame")
    return photo, sensor, _texture_image(sensor), ridge_dem(), 175.0


def inputs(case, photo_id="1-4k", quick=False):
    """(photo, sensor, image, dem, cell size): the cell size of 20 MP over the footprint (NGI: 1.5 m), m."""
    from photolib import nominal_gsd

    kind = "steep" if case.startswith("steep") else case
    if kind == "ngi":
        photo, sensor, image, dem, _ = ngi_inputs()
        return photo, sensor, image, dem, 6.0 if quick else 1.5
    photo, sensor, image, dem, z_mean = {"scene": lambda: scene_inputs(photo_id), "steep": steep_inputs}.get(
        kind, ridge_inputs
    )()
    return photo, sensor, image, dem, nominal_gsd(photo, sensor, z_mean) * (sensor.width_px / 4000)


def area(case, photo, sensor, dem):
    """The ground area of a case: None (the photo's footprint) but for the steep case, whose footprint
    reaches beyond its DEM on one side: the footprint's part on the DEM (as orthority cuts it)."""
    if not case.startswith("steep"):
        return None
    from photolib.visibility import footprint_on_dem

    ground, status = footprint_on_dem(photo, sensor, dem)
    ok = ground[status == "ok"]
    x0, y0, x1, y1 = dem.valid_bounds
    return (max(ok[:, 0].min(), x0), max(ok[:, 1].min(), y0), min(ok[:, 0].max(), x1), min(ok[:, 1].max(), y1))


# --------------------------------------------------------------------------- #
# The measurements (each in a child process)
# --------------------------------------------------------------------------- #


def size_case(mp, photo_id, repeat):
    """Table 1: masking on, the median of ``repeat`` warm runs of one output size."""
    from photolib import orthophoto

    photo, sensor, image, dem, gsd20 = inputs("scene", photo_id)
    gsd = gsd20 * (20.0 / mp) ** 0.5
    base, times, load = proc_status("VmRSS"), [], [_load()]
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(repeat + 1):
            t = time.perf_counter()
            o = orthophoto(photo, sensor, image, dem, gsd=gsd, out=Path(folder) / "o.tif")
            times.append(time.perf_counter() - t)
        size = (Path(folder) / "o.tif").stat().st_size
    load.append(_load())
    return {
        "mp": o.georef.size / 1e6,
        "shape": o.georef.shape,
        "gsd": gsd,
        "seconds": statistics.median(times[1:] if repeat else times),
        "rss_base": base,
        "rss_peak": proc_status("VmHWM"),
        "file_mb": size / 1e6,
        "load": load,
    }


def onoff_case(case, repeat, quick=False):
    """Table 2: masking on and off alternately in this process; medians and the pairs' ratios."""
    from photolib import orthophoto

    photo, sensor, image, dem, gsd = inputs(case, "1" if quick else "1-4k", quick)
    if CASES[case] is not None:
        gsd *= (20.0 / (0.05 if quick else CASES[case])) ** 0.5
    bounds = area(case, photo, sensor, dem)
    times, load, out = {True: [], False: []}, [_load()], {}
    with tempfile.TemporaryDirectory() as folder:
        for k in range(repeat + 1):  # pair 0 warms up
            for occlusion in (True, False) if k % 2 else (False, True):
                t = time.perf_counter()
                path = Path(folder) / "o.tif"
                o = orthophoto(photo, sensor, image, dem, gsd=gsd, bounds=bounds, occlusion=occlusion, out=path)
                if k or not repeat:
                    times[occlusion].append(time.perf_counter() - t)
                if occlusion:
                    out = {"occluded": o.counts["occluded"], "exact": o.exact_tests, "cells": o.georef.size}
    load.append(_load())
    ratios = [a / b for a, b in zip(times[True], times[False])]
    return {
        "case": case,
        "mp": out["cells"] / 1e6,
        "gsd": gsd,
        "on": statistics.median(times[True]),
        "off": statistics.median(times[False]),
        "ratio": (statistics.median(ratios), min(ratios), max(ratios)),
        "pairs": len(ratios),
        "load": load,
        **out,
    }


def quality_case(case, mp, quick=False):
    """Table 3: the mask against the ray march, on a grid of about ``mp`` megapixels."""
    from photolib import orthophoto
    from photolib.gridmap import DemHeights
    from photolib.visibility import hidden_from_camera

    photo, sensor, image, dem, gsd = inputs(case, "1" if quick else "1-4k", quick)
    bounds = area(case, photo, sensor, dem)
    probe = orthophoto(photo, sensor, image, dem, gsd=gsd * 8, bounds=bounds, occlusion=False)
    gsd = (probe.georef.size * (gsd * 8) ** 2 / (mp * 1e6)) ** 0.5
    o = orthophoto(photo, sensor, image, dem, gsd=gsd, bounds=bounds)
    seen = (o.codes == 0) | (o.codes == 2)
    r, c = np.nonzero(seen)
    X, Y = o.georef.cell_centres()
    Z = DemHeights(dem, o.georef)(X, Y, None, None)[r, c].astype(float)  # the orthophoto's own (float32) heights
    ground = np.column_stack([X[c], Y[r], Z])
    truth, _ = hidden_from_camera(photo, dem, ground, step=min(gsd, dem.cell_size) / 100)
    masked = o.codes[seen] == 2
    return {
        "case": case,
        "cells": int(seen.sum()),
        "gsd": gsd,
        "hidden": int(truth.sum()),
        "ghost": int((truth & ~masked).sum()),
        "wrong": int((~truth & masked).sum()),
        "exact": o.exact_tests,
    }


def _child(*args):
    cmd = [sys.executable, str(HERE), "--case", json.dumps(args)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if out.returncode:
        raise RuntimeError(f"benchmark case {args} failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def _run_case(kind, *args):
    return {"size": size_case, "onoff": onoff_case, "quality": quality_case}[kind](*args)


# --------------------------------------------------------------------------- #
# The report
# --------------------------------------------------------------------------- #


def run(sizes=(5, 20, 50, 100), photo="1-4k", repeat=5, cases=tuple(CASES), quality_mp=0.3, quick=False, onoff=True):
    """Run every case in a fresh interpreter; return Markdown tables."""
    mb = 1e6
    rows = [_child("size", mp, photo, repeat) for mp in sizes]
    lines = [
        f"Orthophoto of photo {photo!r} (data/scene.json) on data/terrain_dem.asc, bilinear, occlusion masking on, "
        f"to a tiled deflate GeoTIFF; median of {repeat} warm runs per size, each size in a fresh interpreter.",
        "",
        "| output | cells | cell size | time | MP/s | peak RSS | added by the orthophoto | file | load |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['mp']:.1f} MP | {r['shape'][1]} x {r['shape'][0]} | {r['gsd']:.3f} m | {r['seconds']:.2f} s | "
            f"{r['mp'] / r['seconds']:.1f} | {r['rss_peak'] / mb:.0f} MB | {(r['rss_peak'] - r['rss_base']) / mb:.0f} MB | "
            f"{r['file_mb']:.0f} MB | {r['load'][0]:.1f} / {r['load'][1]:.1f} |"
        )
    if onoff:
        lines += _onoff_table([_child("onoff", case, repeat, quick) for case in cases], repeat)
    if quality_mp:
        lines += _quality_table([_child("quality", case, quality_mp, quick) for case in cases if case != "steep20"])
    lines += [
        "",
        f"{os.cpu_count()} cores; load = 1-minute load average before / after the case (the machine is shared). "
        "Targets: masking on <= 1.3 x off on the NGI photo and a steep case; ghost <= 1 %; wrongly masked <= 0.01 %; "
        "flat memory.",
    ]
    return "\n".join(lines)


def _onoff_table(rows, repeat):
    lines = [
        "",
        f"Occlusion masking on and off, alternately in one process: median of {repeat} pairs after a warm-up pair, "
        "the ratio = median of the pairs' ratios (range); to a tiled deflate GeoTIFF, 2 threads.",
        "",
        "| case | output | cell size | masking on | masking off | on / off | MP/s on | hidden | cells tested exactly | load |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        med, lo, hi = r["ratio"]
        lines.append(
            f"| {r['case']} | {r['mp']:.1f} MP | {r['gsd']:.2f} m | {r['on']:.2f} s | {r['off']:.2f} s | "
            f"{med:.2f} ({lo:.2f}..{hi:.2f}) | {r['mp'] / r['on']:.1f} | {100 * r['occluded'] / r['cells']:.2f} % | "
            f"{r['exact']} ({100 * r['exact'] / r['cells']:.2f} %) | {r['load'][0]:.1f} / {r['load'][1]:.1f} |"
        )
    return lines


def _quality_table(rows):
    lines = [
        "",
        "Masking quality against an exact per-cell ray march (photolib.visibility.hidden_from_camera, step 1/100 "
        "cell) on every cell the photo sees (codes 0 and 2), a grid of a few 100 000 cells per case:",
        "",
        "| case | cells | cell size | hidden | ghost (hidden, not masked) | wrongly masked (visible, masked) "
        "| tested exactly |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        visible = r["cells"] - r["hidden"]
        lines.append(
            f"| {r['case']} | {r['cells']} | {r['gsd']:.2f} m | {r['hidden']} ({100 * r['hidden'] / r['cells']:.2f} %) | "
            f"{r['ghost']} ({100 * r['ghost'] / max(r['hidden'], 1):.2f} % of hidden) | "
            f"{r['wrong']} ({100 * r['wrong'] / max(visible, 1):.4f} % of visible) | {r['exact']} |"
        )
    return lines


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", type=float, nargs="*", default=[5, 20, 50, 100], help="output sizes, MP (table 1)")
    p.add_argument("--photo", default="1-4k", help="photo of data/scene.json (default 1-4k)")
    p.add_argument("--repeat", type=int, default=5, help="warm runs per case (medians)")
    p.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES), help="masking on/off cases")
    p.add_argument("--quality-mp", type=float, default=0.3, help="grid of the quality table, MP (0: skip)")
    p.add_argument("--quick", action="store_true", help="smoke run: the 400 x 400 px photo, tiny outputs")
    p.add_argument("--case", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.case:
        print(json.dumps(_run_case(*json.loads(a.case))))
        return 0
    print(run(**QUICK) if a.quick else run(tuple(a.sizes), a.photo, a.repeat, tuple(a.cases), a.quality_mp))
    return 0


if __name__ == "__main__":
    sys.exit(main())
