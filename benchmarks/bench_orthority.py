"""Benchmark: orthophoto of the same photo, camera, DEM and grid in photolib and in orthority 0.7.0.

    python benchmarks/bench_orthority.py [--sizes 5 20 50 100] [--photo 1-4k] [--repeat 5] [--ridge-px 1000]
                                         [--terrain ngi steep5 steep] [--quick]

The photo is the synthetic scene's 23 cm frame (``data/scene.json``, photo "1-4k": 4000 x 4000
pixels of 57.5 um, rendered over the course terrain by ``photolib.workbook.scene.load_scene``; the first
run renders it into ``$PHOTOLIB_CACHE``, about a minute).  The DEM is ``data/terrain_dem.tif``,
written again with an EPSG code (orthority needs a CRS; the local ground system is labelled
EPSG:32639, which only names it -- both tools work in its metres, nothing is transformed).

How the comparison is set up (camera, rotation, grid, same work; all checked in the output before
anything is timed): benchmarks/README.md, "orthority: how the comparison is set up".

Each timed run is a fresh interpreter that imports only its own tool, reads the photo and the
DEM from the files and writes the orthophoto (end to end); it reports its time and its whole
process's peak memory (VmHWM).  photolib and orthority alternate, so drift on the shared
machine affects both; the ratio is the median of the per-pair ratios.  The agreement is measured
on the outputs where both are valid.  Finally the occlusion behaviour: photolib masks ground
the camera cannot see, orthority (0.7.0 has no occlusion option) fills it with whatever is in
front of it -- shown on a rendered photo of ``photolib.workbook.scene.ridge_dem``, a 150 m wall,
and on real and steep terrain (``--terrain``: the NGI photo at 1.5 m cells, the steep relief of
``bench_ortho.py`` at 5 and 20 MP), with photolib's masking on and off.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()

#: The EPSG code written into the DEMs: a projected CRS that both tools accept (only a label here).
EPSG = 32639

#: Smoke-run settings for run_all.py --quick (the 400 x 400 px test photo, tiny outputs).
QUICK = {"sizes": (0.1, 0.2), "photo": "1", "repeat": 1, "ridge_px": 200, "terrain": ()}

#: The ridge photo (as benchmarks/bench_ortho.py): vertical, 400 m west of a 150 m wall's crest.
RIDGE = dict(omega=0.0, phi=0.0, kappa=0.0, X0=700.0, Y0=750.0, Z0=1100.0)
RIDGE_FRAME_MM = 200.0


# --------------------------------------------------------------------------- #
# Memory
# --------------------------------------------------------------------------- #


def _status(key):
    from bench_ortho import proc_status

    return proc_status(key)


def _rss_now():
    return _status("VmRSS")


def _peak():
    """The process's peak resident memory, bytes: VmHWM of its own address space.

    Not ``getrusage(RUSAGE_SELF).ru_maxrss``: Linux keeps that across execve, so a fresh
    interpreter started from a big parent reports at least the parent's RSS at the fork.
    """
    return _status("VmHWM")


# --------------------------------------------------------------------------- #
# The two cases (each run in a fresh interpreter, see _child)
# --------------------------------------------------------------------------- #


def photolib_case(spec):
    """One photolib orthophoto, end to end: read the photo and the DEM, write the GeoTIFF."""
    from bench_ortho import dem_from_file

    from photolib import Georeference, orthophoto, read_image
    from photolib.io import load_project
    from photolib.workbook.datasets import data_path

    project = load_project(data_path(spec.get("project", "scene.json")))
    photo, sensor = project.photos[spec["photo"]], project.sensor(spec["photo"])
    photo = photo.replace(**spec.get("replace", {}))
    grid = Georeference(*spec["grid"], epsg=spec.get("epsg", EPSG))
    base = _rss_now()
    t0 = time.perf_counter()
    image = read_image(spec["image"])
    dem = dem_from_file(spec["dem"])
    t1 = time.perf_counter()
    o = orthophoto(
        photo, sensor, image, dem, grid=grid, resampling="bilinear", occlusion=spec["occlusion"], out=spec["out"]
    )
    t2 = time.perf_counter()
    return {
        "seconds": t2 - t0,
        "read": t1 - t0,
        "rss_base": base,
        "rss_peak": _peak(),
        "counts": o.counts,
        "exact": o.exact_tests,
        "cells": o.georef.size,
    }


def orthority_camera(cam):
    """orthority's FrameCamera from the numbers of :func:`camera_spec`."""
    from orthority.camera import FrameCamera

    return FrameCamera(
        tuple(cam["im_size"]),
        cam["focal_len"],
        sensor_size=tuple(cam["sensor_size"]),
        cx=cam["cx"],
        cy=cam["cy"],
        xyz=tuple(cam["xyz"]),
        opk=tuple(cam["opk"]),
    )


def orthority_case(spec):
    """One orthority orthophoto, end to end (Ortho reads the DEM, process() the photo and writes)."""
    import rasterio
    from orthority.ortho import Ortho

    camera = orthority_camera(spec["camera"])
    base = _rss_now()
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ortho = Ortho(spec["image"], spec["dem"], camera, crs=spec.get("crs", f"EPSG:{EPSG}"))
        ortho.process(
            spec["out"],
            resolution=(spec["res"], spec["res"]),
            interp="bilinear",
            dem_interp="bilinear",
            compress="deflate",
            write_mask=False,
            build_ovw=False,
            overwrite=True,
        )
    t1 = time.perf_counter()
    with rasterio.open(spec["out"]) as r:
        tr, shape = r.transform, r.shape
    notes = sorted({str(w.message) for w in caught if type(w.message).__name__ == "OrthorityWarning"})
    return {
        "seconds": t1 - t0,
        "rss_base": base,
        "rss_peak": _peak(),
        "transform": list(tr)[:6],
        "shape": list(shape),
        "cells": shape[0] * shape[1],
        "warnings": notes,
    }


def _child(kind, spec):
    cmd = [sys.executable, str(HERE), "--case", kind, json.dumps(spec)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if out.returncode:
        raise RuntimeError(f"{kind} case failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- #
# Set-up and the mapping check
# --------------------------------------------------------------------------- #


def camera_spec(photo, sensor):
    """photolib's Photo and Sensor as orthority FrameCamera arguments (see the module notes)."""
    c = photo.camera
    W, H, p = sensor.width_px, sensor.height_px, sensor.pixel_size
    side = p * max(W, H)
    return {
        "im_size": [W, H],
        "focal_len": c.f,
        "sensor_size": [W * p, H * p],
        "cx": c.x0 / side,
        "cy": -c.y0 / side,
        "xyz": [photo.X0, photo.Y0, photo.Z0],
        "opk": [photo.omega, photo.phi, photo.kappa],
    }


def mapping_check(photo, sensor, dem, camera, lecture_point=True):
    """Project ground points on the terrain with both models; lines of Markdown and the worst difference, px."""
    from orthority.param_io import _opk_to_rotation

    from photolib.collinearity import collinearity
    from photolib.monoplot import monoplot_robust

    dR = np.abs(_opk_to_rotation((photo.omega, photo.phi, photo.kappa)) - photo.R).max()
    # known ground points: a 7 x 7 grid of image points (to 1 % of the frame's edge) on the terrain,
    # found by photolib's first-surface monoplotting, and the lecture's point 1 (on this DEM by construction)
    H, W = sensor.shape
    rr, cc = np.meshgrid(np.linspace(0.01 * H, 0.99 * H, 7) - 0.5, np.linspace(0.01 * W, 0.99 * W, 7) - 0.5)
    xy = np.column_stack(sensor.pixel_to_photo(rr.ravel(), cc.ravel()))
    hit = monoplot_robust(photo, dem, xy, errors="flag")
    ground = hit.ground[hit.status == "ok"]
    if lecture_point:  # on the course DEM by construction
        ground = np.vstack([ground, [1260.0, 1410.0, 210.0]])
    pxy = collinearity(photo, ground)
    prow, pcol = sensor.photo_to_pixel(pxy[:, 0], pxy[:, 1])
    ji = camera.world_to_pixel(np.ascontiguousarray(ground.T, dtype=np.float64))
    d_px = float(np.hypot(ji[0] - pcol, ji[1] - prow).max())
    back = camera.pixel_to_world_z(np.vstack([pcol, prow]), ground[:, 2])
    d_m = float(np.abs(back.T - ground).max())
    K = camera._K
    lines = [
        f"Mapping check ({len(ground)} ground points on the DEM across the frame, incl. the lecture's point 1):",
        "",
        f"- rotation: orthority `_opk_to_rotation(omega, phi, kappa)` - photolib R = M^T: max |difference| {dR:.1e}",
        f"- interior: f = {photo.camera.f} mm, p = {sensor.pixel_size} mm -> fx = fy = {K[0, 0]:.3f} px; "
        f"(x0, y0) = ({photo.camera.x0}, {photo.camera.y0}) mm -> cx = {camera_spec(photo, sensor)['cx']:.4e}, "
        f"cy = {camera_spec(photo, sensor)['cy']:.4e} (normalised by max(W, H)) -> principal point "
        f"({K[0, 2]:.4f}, {K[1, 2]:.4f}) px from the upper-left pixel's centre",
        f"- photolib `collinearity` + `Sensor.photo_to_pixel` (col, row) vs orthority `world_to_pixel` (j, i): "
        f"max {d_px:.1e} px (required < 0.01 px)",
        f"- back again, orthority `pixel_to_world_z` of photolib's pixels at the points' Z: max {d_m:.1e} m",
    ]
    return lines, d_px


def dem_check(image, dem_tif, camera, res, grid, dem):
    """orthority's DEM on the ortho grid (its bilinear warp) vs photolib's DEM at the same cell centres.

    Returns the largest |dZ| (m) over all cells and over the cells more than one DEM cell from the
    grid's edge, whether orthority's DEM grid is its output's grid, and the number of cells compared.
    """
    from orthority.enums import Interp
    from orthority.ortho import Ortho

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        o = Ortho(image, dem_tif, camera, crs=f"EPSG:{EPSG}")
        z, tr = o._reproject_dem(Interp.bilinear, (res, res))
        z, tr = o._mask_dem(z, tr, Interp.bilinear)
    same = (
        z.shape == tuple(grid.shape)
        and abs(tr.c + res / 2 - grid.x_origin) < 1e-6
        and abs(tr.f - res / 2 - grid.y_origin) < 1e-6
    )
    k = max(1, int(np.sqrt(z.size / 2e6)))
    r, c = np.mgrid[0 : z.shape[0] : k, 0 : z.shape[1] : k]
    zs = z[r, c]
    ok = np.isfinite(zs)
    X, Y = grid.xy_of(r[ok], c[ok])
    dz = np.abs(zs[ok] - dem.height(X, Y))
    rows, cols = z.shape
    edge = np.minimum.reduce([r[ok], rows - 1 - r[ok], c[ok], cols - 1 - c[ok]]) * res
    inner = edge > dem.cell_size
    return float(dz.max()), float(dz[inner].max()) if inner.any() else float("nan"), same, int(ok.sum())


# --------------------------------------------------------------------------- #
# Agreement of the two outputs
# --------------------------------------------------------------------------- #


def _read(path):
    import rasterio

    with rasterio.open(path) as r:
        return r.read(1)


def agreement(pl_path, ort_path, grid, photo, sensor, dem):
    """Grey differences where both are valid (value != 0 in both), and where the valid areas differ."""
    from photolib.collinearity import collinearity

    a, b = _read(pl_path), _read(ort_path)
    va, vb = a != 0, b != 0
    both = va & vb
    sq, mx, n = 0.0, 0, int(both.sum())
    for s in range(0, a.shape[0], 1024):
        blk = both[s : s + 1024]
        d = a[s : s + 1024][blk].astype(np.int16) - b[s : s + 1024][blk]
        sq += float(np.square(d, dtype=np.float64).sum())
        mx = max(mx, int(np.abs(d).max()) if d.size else 0)
    out = {
        "cells": a.size,
        "both": n,
        "only_pl": int((va & ~vb).sum()),
        "only_ort": int((~va & vb).sum()),
        "rms": (sq / n) ** 0.5 if n else float("nan"),
        "max": mx,
    }
    # where are the cells valid in one output only?  distance of their photo position inside the image edge, px
    H, W = sensor.shape
    for key, sel in (("only_pl", va & ~vb), ("only_ort", ~va & vb)):
        r, c = np.nonzero(sel)
        if r.size == 0:
            out[key + "_edge"] = (float("nan"), float("nan"))
            continue
        X, Y = grid.xy_of(r, c)
        Z = dem.height(X, Y, outside="mask")
        g = np.column_stack([X, Y, np.ma.filled(Z, np.nan)])
        xy = collinearity(photo, g, check=False)
        pr, pc = sensor.photo_to_pixel(xy[:, 0], xy[:, 1])
        dist = np.minimum.reduce([pr + 0.5, H - 0.5 - pr, pc + 0.5, W - 0.5 - pc])
        out[key + "_edge"] = (float(np.nanmin(dist)), float(np.nanmax(dist)))
    return out, va, vb


# --------------------------------------------------------------------------- #
# Occlusion: the ridge
# --------------------------------------------------------------------------- #


def ridge_case(n_px, folder):
    """A rendered photo of the 150 m wall; photolib (masking on/off) and orthority on the same grid."""
    from scipy import ndimage

    from photolib import Georeference, nominal_gsd, orthophoto, write_image
    from photolib.demfile import write_geotiff_dem
    from photolib.orientation import Camera, Photo
    from photolib.sensor import Sensor
    from photolib.workbook.scene import ridge_dem, synthetic_photo, texture_for_photo

    photo = Photo(
        Camera(0.008, -0.012, 152.14),
        RIDGE["omega"],
        RIDGE["phi"],
        RIDGE["kappa"],
        RIDGE["X0"],
        RIDGE["Y0"],
        RIDGE["Z0"],
        unit="deg",
        name="ridge",
    )
    sensor = Sensor(n_px, n_px, RIDGE_FRAME_MM / n_px, name="ridge")
    dem = ridge_dem()
    texture, tex_ref = texture_for_photo(photo, sensor, dem)
    shot = synthetic_photo(photo, sensor, dem, texture, tex_ref)
    img_path, dem_path, ort_path = folder / "ridge.tif", folder / "ridge_dem.tif", folder / "ridge_orthority.tif"
    write_image(img_path, shot.image)
    write_geotiff_dem(dem, dem_path, EPSG)
    res = nominal_gsd(photo, sensor, dem.min_height)
    r = orthority_case(
        {
            "image": str(img_path),
            "dem": str(dem_path),
            "camera": camera_spec(photo, sensor),
            "res": res,
            "out": str(ort_path),
        }
    )
    tr = r["transform"]
    grid = Georeference(tr[2] + res / 2, tr[5] - res / 2, res, tuple(r["shape"]), epsg=EPSG)
    on = orthophoto(photo, sensor, shot.image, dem, grid=grid, resampling="bilinear", occlusion=True)
    off = orthophoto(photo, sensor, shot.image, dem, grid=grid, resampling="bilinear", occlusion=False)
    ort = _read(ort_path)
    X, Y = grid.cell_centres()
    tr_, tc_ = tex_ref.rowcol_of(*np.meshgrid(X, Y))
    truth = ndimage.map_coordinates(texture.astype(np.float32), [tr_, tc_], order=1, mode="nearest")
    hidden = on.codes == 2
    visible = (on.codes == 0) & (ort != 0)
    filled = hidden & (ort != 0)

    def rms(a, b, m):
        return float(np.sqrt(np.mean((a[m].astype(float) - b[m]) ** 2))) if m.any() else float("nan")

    hX = X[np.nonzero(hidden.any(axis=0))[0]]
    # the hidden cells orthority leaves empty: how far inside the photo's edge do they project?
    from photolib.collinearity import collinearity

    r_, c_ = np.nonzero(hidden & (ort == 0))
    edge = float("nan")
    if r_.size:
        gX, gY = grid.xy_of(r_, c_)
        xy = collinearity(photo, np.column_stack([gX, gY, dem.height(gX, gY)]), check=False)
        pr, pc = sensor.photo_to_pixel(xy[:, 0], xy[:, 1])
        edge = float(np.minimum.reduce([pr + 0.5, n_px - 0.5 - pr, pc + 0.5, n_px - 0.5 - pc]).max())
    return {
        "px": n_px,
        "grid": grid.shape,
        "res": res,
        "hidden": int(hidden.sum()),
        "cells": grid.size,
        "filled": int(filled.sum()),
        "hidden_x": (float(hX.min()), float(hX.max())) if hX.size else None,
        "ort_truth_hidden": rms(ort, truth, filled),
        "ort_truth_visible": rms(ort, truth, visible),
        "pl_truth_visible": rms(on.image, truth, visible),
        "ort_off_hidden": rms(ort, off.image, filled),
        "ort_off_max": int(np.abs(ort[filled].astype(int) - off.image[filled]).max()) if filled.any() else 0,
        "exact": on.exact_tests,
        "warnings": r["warnings"],
        "empty_edge": edge,
    }


# --------------------------------------------------------------------------- #
# Real and steep terrain: the NGI photo, the steep relief
# --------------------------------------------------------------------------- #


def terrain_specs(name, folder):
    """The files and cameras of the NGI photo (1.5 m cells) or the steep case (20 MP, ``steep5``: 5 MP)."""
    from bench_ortho import inputs

    from photolib.demfile import write_geotiff_dem
    from photolib.io import load_project
    from photolib.rasterfile import write_image
    from photolib.workbook.datasets import data_path

    photo, sensor, image, dem, res = inputs(name)
    if name == "ngi":
        with open(data_path("ngi.json"), encoding="utf-8") as fh:
            image_path = str(data_path(json.load(fh)["photos"]["0182"]["image"]))
        pl = {"project": "ngi.json", "photo": "0182", "dem": str(data_path("ngi/dem.tif")), "epsg": None}
        crs, dem_path = load_project(data_path("ngi.json")).crs, pl["dem"]
    else:
        image_path, dem_path = str(folder / f"{name}.tif"), str(folder / f"{name}_dem.tif")
        write_image(image_path, image)
        write_geotiff_dem(dem, dem_path, EPSG)
        pl = {"photo": "1-4k", "replace": {"Z0": photo.Z0, "phi": photo.phi}, "dem": dem_path}
        crs, res = f"EPSG:{EPSG}", res * (2.0 if name == "steep5" else 1.0)
    cam = camera_spec(photo, sensor)
    ort = {
        "image": image_path,
        "dem": dem_path,
        "camera": cam,
        "res": res,
        "crs": crs,
        "out": str(folder / "t_ort.tif"),
    }
    return photo, sensor, dem, dict(pl, image=image_path), ort


def terrain_case(name, repeat, folder):
    """orthority, photolib with and without occlusion masking, alternating in fresh interpreters: one table row."""
    photo, sensor, dem, pl, ort = terrain_specs(name, folder)
    _, d_px = mapping_check(photo, sensor, dem, orthority_camera(ort["camera"]), lecture_point=False)
    runs, grid = {"ort": [], "on": [], "off": []}, None
    for k in range(repeat):
        kinds = ["ort", "on", "off"][k % 3 :] + ["ort", "on", "off"][: k % 3]
        for kind in kinds if grid is not None else ["ort"] + [x for x in kinds if x != "ort"]:
            if kind == "ort":
                r = _child("orthority", ort)
                tr = r["transform"]
                grid = [tr[2] + ort["res"] / 2, tr[5] - ort["res"] / 2, ort["res"], r["shape"]]
            else:
                r = _child("photolib", dict(pl, grid=grid, occlusion=kind == "on", out=str(folder / f"t_{kind}.tif")))
            runs[kind].append(r)
    on, off, filled = (_read(folder / f"t_{k}.tif") != 0 for k in ("on", "off", "ort"))
    hidden = off & ~on
    med = {k: statistics.median(x["seconds"] for x in v) for k, v in runs.items()}
    pairs = {k: [a["seconds"] / b["seconds"] for a, b in zip(runs["on"], runs[k])] for k in ("ort", "off")}
    return {
        "name": name,
        "cells": runs["on"][-1]["cells"],
        "res": ort["res"],
        "med": med,
        "ratio": {k: (statistics.median(v), min(v), max(v)) for k, v in pairs.items()},
        "peak": {k: max(x["rss_peak"] for x in v) for k, v in runs.items()},
        "hidden": int(hidden.sum()),
        "filled": int((hidden & filled).sum()),
        "exact": runs["on"][-1]["exact"],
        "d_px": d_px,
    }


def terrain_table(rows, repeat):
    """Markdown lines of :func:`terrain_case` rows."""
    out = [
        "",
        f"Real and steep terrain, end to end as above (median of {repeat} runs per tool, the tools alternating in "
        "fresh interpreters; ratios: medians of the back-to-back pairs, range in brackets). ngi: NGI frame 0182 "
        "(data/ngi.json, 640 x 1152 px DMC frame from 4.6 km) on the SUDEM 24 m DEM (data/ngi/dem.tif, 149..781 m); "
        "steep: photo 1-4k tilted by phi = 8 deg from 2400 m over the course terrain with its relief x4 "
        "(100..703 m, median slope 39 deg, steepest 74 deg).",
        "",
        "| case | output | cell size | orthority | photolib masking on | photolib masking off | on / orthority "
        "| on / off | peak RSS on / orthority | hidden (masked by photolib) | of them filled by orthority "
        "| tested exactly |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    mb = 1e6
    for r in rows:
        m, cells = r["med"], r["cells"]
        out.append(
            f"| {r['name']} | {cells / 1e6:.1f} MP | {r['res']:.2f} m | {m['ort']:.2f} s | {m['on']:.2f} s | "
            f"{m['off']:.2f} s | {_ratio(r['ratio']['ort'])} | {_ratio(r['ratio']['off'])} | "
            f"{r['peak']['on'] / mb:.0f} / {r['peak']['ort'] / mb:.0f} MB | {r['hidden']} "
            f"({100 * r['hidden'] / cells:.2f} %) | {r['filled']} | {r['exact']} ({100 * r['exact'] / cells:.2f} %) |"
        )
    worst = max(r["d_px"] for r in rows)
    out += ["", f"Mapping check of these cameras (as above): max {worst:.1e} px between the two tools."]
    return out


# --------------------------------------------------------------------------- #
# The benchmark
# --------------------------------------------------------------------------- #


def run(sizes=(5, 20, 50, 100), photo="1-4k", repeat=5, ridge_px=1000, terrain=("ngi", "steep5", "steep")):
    """Verify the mapping, then time both tools per output size (fresh interpreters); return Markdown."""
    import cv2

    from photolib import Georeference, read_dem
    from photolib.demfile import write_geotiff_dem

    setup = _scene_setup(photo)
    if not setup["d_px"] < 0.01:
        raise RuntimeError("\n".join(setup["lines"] + ["", "the camera mapping does not agree: nothing timed"]))
    ph, sensor, image = setup["photo"], setup["sensor"], setup["image"]
    rows, occ_rows, agree_rows, notes = [], [], [], set()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        dem_tif = folder / "terrain_dem_epsg.tif"
        write_geotiff_dem(setup["dem"], dem_tif, EPSG)
        dem_e = read_dem(dem_tif)
        for mp in sizes:
            res = setup["nominal"] * (setup["nominal_mp"] / mp) ** 0.5
            at_nominal = abs(mp - setup["nominal_mp"]) < 1e-9
            paths = {k: str(folder / f"{k}.tif") for k in ("pl", "pl_off", "ort")}
            runs, grid = _size_runs(setup, photo, dem_tif, res, paths, repeat, at_nominal, notes)
            georef = Georeference(*grid, epsg=EPSG)
            row = _size_row(runs, georef, res)
            rows.append(row)
            ag, va, vb = agreement(paths["pl"], paths["ort"], georef, ph, sensor, dem_e)
            agree_rows.append((georef.size, ag))
            if at_nominal:
                dz = dem_check(image, dem_tif, setup["camera"], res, georef, dem_e)
                hid = (_read(paths["pl_off"]) != 0) & ~va
                pairs = [p["seconds"] / o["seconds"] for p, o in zip(runs["pl_off"], runs["ort"])]
                ratio_off = (statistics.median(pairs), min(pairs), max(pairs))
                cells, _, _, med, ratio, peak, _, _ = row
                hidden, exact = runs["pl"][-1]["counts"]["occluded"], runs["pl"][-1]["exact"]
                occ_rows = [
                    (cells, med, ratio, ratio_off, peak, hidden, int(hid.sum()), int((hid & vb).sum()), exact, *dz)
                ]
            del va, vb
        ridge = ridge_case(ridge_px, folder) if ridge_px else None
        terrain_rows = [terrain_case(name, repeat, folder) for name in terrain]
    out = [
        f"Orthophoto of photo {photo!r} (data/scene.json, {sensor.width_px} x {sensor.height_px} px of "
        f"{sensor.pixel_size} mm) on data/terrain_dem.tif (labelled EPSG:{EPSG}), bilinear, to a tiled deflate "
        f"uint8 GeoTIFF: photolib {_version('photolib')} `orthophoto` vs orthority {_version('orthority')} "
        f"`Ortho.process` (OpenCV {cv2.__version__}, rasterio {_version('rasterio')}).",
        "",
        *setup["lines"],
    ]
    out += (
        _speed_lines(rows, repeat)
        + _agreement_lines(agree_rows, rows[0][7] if rows else 0.0)
        + _occlusion_lines(occ_rows)
    )
    if ridge:
        out += _ridge_lines(ridge)
        notes.update(ridge["warnings"])
    if terrain_rows:
        out += terrain_table(terrain_rows, repeat)
    return "\n".join(out + _notes_lines(cv2.__version__, notes))


def _scene_setup(photo):
    """The scene photo, its camera in orthority's terms and the mapping check (see the module notes)."""
    from photolib import nominal_gsd, read_dem
    from photolib.io import load_project
    from photolib.workbook.datasets import data_path
    from photolib.workbook.scene import load_scene

    project = load_project(data_path("scene.json"))
    ph, sensor = project.photos[photo], project.sensor(photo)
    scene = load_scene(photo, project=project)  # renders into the cache on the first run
    image = str(scene.paths["image"])
    del scene
    dem = read_dem(data_path("terrain_dem.tif"))
    cam = camera_spec(ph, sensor)
    camera = orthority_camera(cam)
    lines, d_px = mapping_check(ph, sensor, dem, camera)
    return {
        "photo": ph,
        "sensor": sensor,
        "image": image,
        "dem": dem,
        "cam": cam,
        "camera": camera,
        "lines": lines,
        "d_px": d_px,
        "nominal_mp": 20.0 * (sensor.width_px / 4000) ** 2,
        "nominal": nominal_gsd(ph, sensor, 160.3),  # the footprint's mean height, m
    }


def _size_runs(setup, photo, dem_tif, res, paths, repeat, at_nominal, notes):
    """``repeat`` rounds of orthority and photolib (masking on; off too at the nominal size), alternating."""
    ort_spec = {"image": setup["image"], "dem": str(dem_tif), "camera": setup["cam"], "res": res, "out": paths["ort"]}
    runs, grid = {"pl": [], "pl_off": [], "ort": []}, None
    for k in range(repeat):
        kinds = ["ort", "pl"] + (["pl_off"] if at_nominal else [])
        if k % 2:
            kinds = kinds[1:] + kinds[:1]
        for kind in kinds:
            if kind == "ort":
                r = _child("orthority", ort_spec)
                tr = r["transform"]
                g = (tr[2] + res / 2, tr[5] - res / 2, res, tuple(r["shape"]))
                if grid is not None and (g[3] != grid[3] or not np.allclose(g[:3], grid[:3], rtol=0, atol=1e-9)):
                    raise RuntimeError(f"orthority's grid changed between runs: {g} vs {grid}")
                grid = g
                notes.update(r["warnings"])
            else:
                spec = {"photo": photo, "image": setup["image"], "dem": str(dem_tif), "grid": list(grid)}
                r = _child("photolib", dict(spec, occlusion=kind == "pl", out=paths[kind]))
            runs[kind].append(r)
    return runs, grid


def _size_row(runs, georef, res):
    """(cells, shape, cell size, medians, time ratio photolib / orthority, peaks, bases, read time) of one size."""
    med = {k: statistics.median(x["seconds"] for x in v) for k, v in runs.items() if v}
    pairs = [p["seconds"] / o["seconds"] for p, o in zip(runs["pl"], runs["ort"])]
    ratio = (statistics.median(pairs), min(pairs), max(pairs))
    peak = {k: max(x["rss_peak"] for x in v) for k, v in runs.items() if v}
    base = {k: max(x["rss_base"] for x in v) for k, v in runs.items() if v}
    return (georef.size, georef.shape, res, med, ratio, peak, base, runs["pl"][-1]["read"])


def _speed_lines(rows, repeat):
    mb = 1e6
    out = []
    out += [
        "",
        f"Speed and peak memory, end to end (read the photo and the DEM, write the GeoTIFF); median of "
        f"{repeat} runs per tool, each in a fresh interpreter, the tools alternating; the ratio is the median of "
        f"the {repeat} back-to-back pairs (their range in brackets); peak RSS = the whole process's high-water mark (largest of the runs), "
        f'"after imports" = its RSS before reading the inputs. photolib with occlusion masking on.',
        "",
        "| output | cells | cell size | photolib MP/s | orthority MP/s | time photolib / orthority "
        "| photolib peak RSS | orthority peak RSS | after imports: photolib / orthority |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for cells, shape, res, med, ratio, peak, base, _ in rows:
        out.append(
            f"| {cells / 1e6:.1f} MP | {shape[1]} x {shape[0]} | {res:.3f} m | {cells / 1e6 / med['pl']:.1f} "
            f"| {cells / 1e6 / med['ort']:.1f} | {_ratio(ratio)} | {peak['pl'] / mb:.0f} MB | "
            f"{peak['ort'] / mb:.0f} MB | {base['pl'] / mb:.0f} / {base['ort'] / mb:.0f} MB |"
        )
    return out


def _agreement_lines(agree_rows, read_seconds):
    out = []
    out += [
        "",
        f"photolib's time includes reading the photo and the DEM ({read_seconds:.2f} s at the first size); "
        "orthority reads both inside `Ortho` / `process`.",
        "",
        'Agreement of the two orthophotos (grey levels, 0..255) where both are valid; "valid only in ...": '
        "the range of those cells' photo positions measured inside the photo's outer edge, px (negative: "
        "outside the photo).",
        "",
        "| output | valid in both | RMS diff | max diff | valid only in photolib (edge distance) "
        "| valid only in orthority (edge distance) |",
        "|---|---|---|---|---|---|",
    ]

    def fmt_e(e):
        return "" if not np.isfinite(e[0]) else f" ({e[0]:.2f} .. {e[1]:.2f} px)"

    for cells, ag in agree_rows:
        out.append(
            f"| {cells / 1e6:.1f} MP | {100 * ag['both'] / cells:.2f} % | {ag['rms']:.3f} | {ag['max']} | "
            f"{ag['only_pl']} cells{fmt_e(ag['only_pl_edge'])} | {ag['only_ort']} cells"
            f"{fmt_e(ag['only_ort_edge'])} |"
        )
    return out


def _occlusion_lines(occ_rows):
    mb = 1e6
    out = []
    if occ_rows:
        cells, med, ratio, ratio_off, peak, hidden, hid, filled, exact, dz, dz_in, same_grid, nz = occ_rows[0]
        out += [
            "",
            f"Occlusion masking at the nominal size ({cells / 1e6:.1f} MP): photolib on and off against "
            f"orthority (which has no occlusion option).",
            "",
            "| tool | MP/s | time / orthority | peak RSS | hidden cells masked | cells tested exactly |",
            "|---|---|---|---|---|---|",
            f"| photolib, occlusion masking on | {cells / 1e6 / med['pl']:.1f} | {_ratio(ratio)} | "
            f"{peak['pl'] / mb:.0f} MB | {hidden} ({100 * hidden / cells:.3f} %) | {exact} |",
            f"| photolib, occlusion masking off | {cells / 1e6 / med['pl_off']:.1f} | {_ratio(ratio_off)} | "
            f"{peak['pl_off'] / mb:.0f} MB | - | - |",
            f"| orthority | {cells / 1e6 / med['ort']:.1f} | 1 | {peak['ort'] / mb:.0f} MB | none | - |",
            "",
            f"Cells valid without masking but masked with it (hidden from the camera): {hid}; orthority fills "
            f"{filled} of them. DEM check: orthority's bilinear DEM on the ortho grid ({'the same' if same_grid else 'NOT the same'} "
            f"grid as its output) vs photolib's DEM at the same cell centres, {nz} cells: max |dZ| = {dz * 1000:.3f} mm "
            f"({dz_in * 1000:.3f} mm more than one DEM cell from the grid's edge; orthority reads a DEM window without "
            f"a margin, so its bilinear warp can differ in the outermost cells).",
        ]
    return out


def _ridge_lines(rg):
    out = []
    hx = f"X {rg['hidden_x'][0]:.0f} .. {rg['hidden_x'][1]:.0f} m" if rg["hidden_x"] else "none"
    out += [
        "",
        f"Occlusion, worst case: a photo rendered by photolib.workbook.scene.synthetic_photo of "
        f"photolib.workbook.scene.ridge_dem (crest X = 1000 m, 250 m high, dropping to 100 m within 10 m to the east) "
        f"from ({RIDGE['X0']:g}, {RIDGE['Y0']:g}, {RIDGE['Z0']:g}) m, vertical, {rg['px']} x {rg['px']} px of "
        f"{RIDGE_FRAME_MM / rg['px']:.3g} mm, cell {rg['res']:.2f} m ({rg['grid'][1]} x {rg['grid'][0]}); "
        f'"truth" = the ground texture the photo was rendered from.',
        "",
        "| | cells | RMS vs truth (grey) |",
        "|---|---|---|",
        f"| hidden from the camera (photolib: code 2, {hx}) | {rg['hidden']} "
        f"({100 * rg['hidden'] / rg['cells']:.2f} %) | photolib: masked |",
        f"| ... of them filled by orthority | {rg['filled']} | orthority: {rg['ort_truth_hidden']:.1f} (a ghost "
        f"of the wall; equals photolib without masking: RMS {rg['ort_off_hidden']:.2f}, max {rg['ort_off_max']}) |",
        f"| ... left empty by orthority | {rg['hidden'] - rg['filled']} | all within {rg['empty_edge']:.0f} px "
        f"of the photo's edge: outside orthority's footprint polygon |",
        f"| visible, valid in both | | photolib {rg['pl_truth_visible']:.2f}, orthority "
        f"{rg['ort_truth_visible']:.2f} |",
    ]
    return out


def _notes_lines(cv2_version, notes):
    out = []
    out += [
        "",
        "Notes:",
        "",
        "- The valid areas differ only along the photo's edge.  photolib resamples the whole photo area "
        "(pixel centres at whole numbers, edges at -0.5 and W - 0.5, the edge pixels replicated); orthority's "
        f"`cv2.remap` (OpenCV {cv2_version}, INTER_LINEAR, BORDER_TRANSPARENT) leaves a position alone "
        "when its (1/32 px rounded) floor is outside 0..W-1 and replicates the last row/column beyond the last "
        "pixel centre, so its valid area is the photo area shifted by half a pixel to the right and down: "
        '"valid only in photolib" is the outer half pixel along the top and left edges (plus cells up to '
        "about 1 px inside the edge that orthority's footprint polygon -- 400 edge points rounded to cells -- "
        'cuts off), "valid only in orthority" lies up to half a pixel beyond the right and bottom edges.',
        "- Grey differences where both are valid come from the bilinear kernels: OpenCV quantises the "
        "position to 1/32 px and the weights to fixed point; photolib interpolates in float32 "
        "(scipy.ndimage.map_coordinates) and rounds.  The positions themselves agree (mapping check), and "
        "so do the DEM heights (DEM check).",
        "- Peak memory: orthority holds the whole DEM warped onto the ortho grid (float32, 4 bytes per cell) "
        "and the whole photo, so its peak grows with the output; photolib works in blocks of rows streamed "
        "into the file.",
        f"- {os.cpu_count()} cores; photolib: 2 threads (orthophoto's default); orthority: a pool of "
        "os.cpu_count() threads over 512 x 512 tiles, GDAL_NUM_THREADS=ALL_CPUS.",
    ]
    if notes:
        out += ["", "orthority warnings: " + "; ".join(sorted(notes))]
    return out


def _ratio(r):
    med, lo, hi = r
    return f"{med:.2f}" if lo == hi else f"{med:.2f} ({lo:.2f}..{hi:.2f})"


def _version(dist):
    try:
        from importlib.metadata import version

        return version(dist)
    except Exception:
        return "?"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[5, 20, 50, 100], help="output sizes, MP")
    p.add_argument("--photo", default="1-4k", help="photo of data/scene.json (default 1-4k)")
    p.add_argument("--repeat", type=int, default=5, help="runs per tool and size (medians)")
    p.add_argument("--ridge-px", type=int, default=1000, help="side of the ridge photo, px (0: skip)")
    p.add_argument(
        "--terrain", nargs="*", default=["ngi", "steep5", "steep"], help="real/steep terrain cases (ngi, steep5, steep)"
    )
    p.add_argument("--quick", action="store_true", help="smoke run: the 400 x 400 px photo, tiny outputs")
    p.add_argument("--case", nargs=2, metavar=("KIND", "SPEC"), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.case:
        kind, spec = a.case[0], json.loads(a.case[1])
        print(json.dumps(photolib_case(spec) if kind == "photolib" else orthority_case(spec)))
        return 0
    print(run(**QUICK) if a.quick else run(tuple(a.sizes), a.photo, a.repeat, a.ridge_px, tuple(a.terrain)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
