"""Benchmark: orthophotos of a 4000 x 4000 px photo, 5 to 100 megapixels, with occlusion masking.

    python benchmarks/bench_ortho.py [--sizes 5 20 50 100] [--photo 1-4k] [--repeat 1] [--quick]

The photo is the synthetic scene's 23 cm frame (``data/scene.json``, photo "1-4k": the
lecture's photo 1 with 4000 x 4000 pixels of 57.5 um, rendered over the course terrain by
``photolib.workbook.scene.load_scene``; the first run renders it into the cache, about a minute).
Each case runs in a fresh interpreter: it reads the photo and the DEM, then times
``photolib.ortho.orthophoto`` (bilinear, occlusion masking on, streamed into a tiled,
deflate-compressed GeoTIFF + world file in a temporary folder) and reports

* MP/s: output cells per second, end to end (depth map, pre-pass, resampling, writing);
* peak memory: the process's high-water mark (VmHWM), and how much the orthophoto added to
  what the process held before it started (photo, DEM, libraries).

The output size is set with the cell size: the nominal GSD (0.544 m, ~20 MP for the photo's
footprint) scaled by sqrt(20 / MP).  A second table compares occlusion masking on and off
at the nominal GSD, for the scene (whose terrain hides almost nothing from a near-vertical
photo) and for a worst case, a 150 m wall seen from beside it, and says how much of the
area was hidden and how many cells needed the exact ray test.  Targets: >= 8 MP/s with
occlusion masking, <= 300 MB peak, memory flat from 5 to 100 MP.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve()

#: Smoke-run settings for run_all.py --quick (the 400 x 400 px test photo, tiny outputs).
QUICK = {"sizes": (0.1, 0.4), "photo": "1", "repeat": 1, "ridge": False}


def _rss_now():
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    return 0


def _ridge_inputs():
    """The worst case: a 150 m wall on flat ground seen from beside it (photolib.workbook.scene.ridge_dem).

    The photo's pixels are the scene texture laid on the image grid, not a rendering:
    the orthophoto's work does not depend on them (only the file size does a little).
    """
    from photolib import Georeference
    from photolib.orientation import Camera, Photo
    from photolib.sensor import Sensor
    from photolib.workbook.scene import ground_texture, ridge_dem

    photo = Photo(Camera(0.008, -0.012, 152.14), 0.0, 0.0, 0.0, 700.0, 750.0, 1100.0, name="ridge")
    sensor = Sensor(4000, 4000, 0.05, name="frame")
    image = ground_texture(Georeference(0.5, 3999.5, 1.0, (4000, 4000)), detail=2.0)
    return photo, sensor, image, ridge_dem(), 175.0


def _scene_inputs(photo_id):
    from photolib import read_dem, read_image
    from photolib.io import load_project
    from photolib.workbook.datasets import data_path
    from photolib.workbook.scene import load_scene

    project = load_project(data_path("scene.json"))
    scene = load_scene(photo_id, project=project)  # renders into the cache on the first run
    image_path = scene.paths["image"]
    del scene
    return (
        project.photos[photo_id],
        project.sensor(photo_id),
        read_image(image_path),
        read_dem(data_path("terrain_dem.asc")),
        160.3,
    )  # the footprint's mean height, m


def case(mp, photo_id, occlusion, repeat):
    """One measurement, in this process: returns a dict (seconds = best of ``repeat``)."""
    from photolib import nominal_gsd, orthophoto

    photo, sensor, image, dem, z_mean = _ridge_inputs() if photo_id == "ridge" else _scene_inputs(photo_id)
    nominal = nominal_gsd(photo, sensor, z_mean)
    nominal_mp = 20.0 * (sensor.width_px / 4000) ** 2
    gsd = nominal * (nominal_mp / mp) ** 0.5
    base = _rss_now()
    best = None
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(repeat):
            t = time.perf_counter()
            o = orthophoto(photo, sensor, image, dem, gsd=gsd, occlusion=occlusion, out=Path(folder) / "o.tif")
            dt = time.perf_counter() - t
            best = dt if best is None else min(best, dt)
        size = (Path(folder) / "o.tif").stat().st_size
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {
        "mp": o.georef.size / 1e6,
        "shape": o.georef.shape,
        "gsd": gsd,
        "seconds": best,
        "rss_base": base,
        "rss_peak": peak,
        "occluded": o.counts["occluded"] / o.georef.size,
        "valid": o.counts["valid"] / o.georef.size,
        "exact": o.exact_tests,
        "file_mb": size / 1e6,
        "occlusion": occlusion,
        "photo": photo_id,
    }


def _child(mp, photo_id, occlusion, repeat):
    cmd = [sys.executable, str(HERE), "--case", str(mp), "--photo", photo_id, "--repeat", str(repeat)]
    if not occlusion:
        cmd.append("--no-occlusion")
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if out.returncode:
        raise RuntimeError(f"benchmark case failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def run(sizes=(5, 20, 50, 100), photo="1-4k", repeat=1, ridge=True):
    """Run every case in a fresh interpreter; return Markdown tables."""
    rows = [_child(mp, photo, True, repeat if mp <= 50 else 1) for mp in sizes]
    nominal = 20.0 if photo.endswith("4k") else 0.2
    onoff = [_child(nominal, photo, occ, repeat) for occ in (True, False)]
    if ridge:
        onoff += [_child(nominal, "ridge", occ, repeat) for occ in (True, False)]
    mb = 1e6
    lines = [
        f"Orthophoto of photo {photo!r} (data/scene.json) on data/terrain_dem.asc, bilinear, occlusion "
        f"masking on, to a tiled deflate GeoTIFF; best of {repeat} (1 for > 50 MP); each case in a fresh "
        f"interpreter.",
        "",
        "| output | cells | cell size | time | MP/s | peak RSS | added by the orthophoto | file |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['mp']:.1f} MP | {r['shape'][1]} x {r['shape'][0]} | {r['gsd']:.3f} m | "
            f"{r['seconds']:.2f} s | {r['mp'] / r['seconds']:.1f} | {r['rss_peak'] / mb:.0f} MB | "
            f"{(r['rss_peak'] - r['rss_base']) / mb:.0f} MB | {r['file_mb']:.0f} MB |"
        )
    lines += [
        "",
        'Occlusion masking on and off at the nominal GSD; "ridge" is the worst case, a 150 m wall on '
        "flat ground seen from beside it (photolib.workbook.scene.ridge_dem, 4000 x 4000 px of 50 um).",
        "",
        "| photo | occlusion masking | output | time | MP/s | peak RSS | hidden | cells tested exactly |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in onoff:
        lines.append(
            f"| {r['photo']} | {'on' if r['occlusion'] else 'off'} | {r['mp']:.1f} MP | {r['seconds']:.2f} s | "
            f"{r['mp'] / r['seconds']:.1f} | {r['rss_peak'] / mb:.0f} MB | {100 * r['occluded']:.2f} % | "
            f"{r['exact']} |"
        )
    lines += ["", f"{os.cpu_count()} cores; targets: >= 8 MP/s with occlusion masking, <= 300 MB peak, flat memory."]
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[5, 20, 50, 100], help="output sizes, MP")
    p.add_argument("--photo", default="1-4k", help="photo of data/scene.json (default 1-4k)")
    p.add_argument("--repeat", type=int, default=1, help="runs per case (best is reported)")
    p.add_argument("--no-ridge", action="store_true", help="skip the ridge (worst case) rows")
    p.add_argument("--quick", action="store_true", help="smoke run: the 400 x 400 px photo, tiny outputs")
    p.add_argument("--case", type=float, help=argparse.SUPPRESS)
    p.add_argument("--no-occlusion", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.case is not None:
        print(json.dumps(case(a.case, a.photo, not a.no_occlusion, a.repeat)))
        return 0
    print(run(**QUICK) if a.quick else run(tuple(a.sizes), a.photo, a.repeat, ridge=not a.no_ridge))
    return 0


if __name__ == "__main__":
    sys.exit(main())
