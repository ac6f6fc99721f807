"""Benchmark: monoplotting 1e6 image points of the lecture's photo 1 on the real terrain.

    python benchmarks/bench_monoplot.py [--points N] [--repeat R] [--ws-points M] [--grid G]

Prints Markdown tables:

1. points per second (median of R runs) for the lecture loop (with and without the
   hidden-surface check) and the robust ray march, and their agreement;
2. the same camera, photo and DEM in weitsicht (``ImagePerspective.map_points`` with a
   ``MappingRaster`` read from a GeoTIFF written by ``photolib.demfile.write_geotiff_dem``):
   the mapping check (rotation, projection, rays), points per second on the same M rays
   (weitsicht is a Python loop per ray, so M is much smaller than N) and the agreement;
3. the steep-slope case where the plain lecture loop fails: the oblique photo of notebook 05
   (phi = 50 deg from (3300, 600, 550) m over the real DEM) on a G x G image grid, and what
   each method returns there.

Targets (issue 4): lecture loop >= 1 M points/s, robust within 3x of it.
"""

import argparse
import collections
import os
import statistics
import tempfile
import time

import numpy as np

from photolib import read_dem
from photolib.collinearity import collinearity, image_ray
from photolib.demfile import write_geotiff_dem
from photolib.monoplot import lecture_convergence_factor, monoplot_lecture, monoplot_robust
from photolib.orientation import Photo
from photolib.workbook.datasets import data_path, load_lecture5

#: Sizes of ``benchmarks/run_all.py --quick`` (a smoke run, not a measurement).
QUICK = dict(points=20_000, repeat=1, ws_points=100, grid=11)

#: weitsicht's pixel grid for the lecture's film camera: 10 um pixels, 240 mm x 240 mm.
PIXEL_MM = 0.01
WIDTH_PX = HEIGHT_PX = 24_000

#: The oblique photo of notebook 05, section 6, and its two example rays (mm).
OBLIQUE = dict(omega=0.0, phi=50.0, kappa=0.0, X0=3300.0, Y0=600.0, Z0=550.0)
XY_OSC = (-60.0, -20.0)
XY_HID = (-95.0, 55.0)


def run(points=1_000_000, repeat=3, seed=0, ws_points=2000, grid=93):
    photo = load_lecture5().photos["1"]
    dem = read_dem(data_path("terrain_dem.asc"))
    xy = np.random.default_rng(seed).uniform(-110, 110, (points, 2))
    cases = {
        "lecture loop": lambda: monoplot_lecture(photo, dem, xy, errors="flag", check_visibility=False),
        "lecture loop + hidden-surface check": lambda: monoplot_lecture(photo, dem, xy, errors="flag"),
        "robust ray march": lambda: monoplot_robust(photo, dem, xy, errors="flag"),
    }
    rows, results = [], {}
    for name, f in cases.items():
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            results[name] = f()
            times.append(time.perf_counter() - t)
        rows.append((name, statistics.median(times)))
    base = rows[0][1]
    lec, rob = results["lecture loop"], results["robust ray march"]
    both = lec.converged & rob.converged
    diff = np.abs(lec.ground[both] - rob.ground[both]).max()
    lines = ["| method | points/s (median) | time / lecture loop | converged |", "|---|---|---|---|"]
    for name, t in rows:
        r = results[name]
        lines.append(f"| {name} | {points / t / 1e6:.2f} M | {t / base:.2f} | {r.converged.mean() * 100:.2f} % |")
    lines.append("")
    lines.append(f"{points} points; lecture vs robust, largest difference where both converged: {diff * 1000:.2f} mm")
    rates = {name: points / t for name, t in rows}
    try:
        import weitsicht  # noqa: F401
    except ImportError as err:
        lines += ["", f"weitsicht comparison skipped: {err} (pip install -r benchmarks/requirements.txt)"]
        return "\n".join(lines)
    with tempfile.TemporaryDirectory() as tmp:
        tif = os.path.join(tmp, "terrain_dem.tif")
        write_geotiff_dem(dem, tif)  # no EPSG: local ground system (see _weitsicht_image)
        lines += ["", *_versus_weitsicht(photo, dem, tif, xy[:ws_points], repeat, rates, points)]
        lines += ["", *_steep_slope(dem, tif, grid)]
    return "\n".join(lines)


# --------------------------------------------------------------------------- #
# weitsicht set-up
# --------------------------------------------------------------------------- #


def mm_to_px(xy):
    """photolib image coordinates (mm, x right, y up, origin at the image centre) -> weitsicht pixels.

    weitsicht's pixel frame: (u, v), u right, v down, (0, 0) at the upper-left *edge* of the
    image (the centre of pixel (row r, col c) is (c + 0.5, r + 0.5)), as photolib.sensor.
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.column_stack([WIDTH_PX / 2 + xy[:, 0] / PIXEL_MM, HEIGHT_PX / 2 - xy[:, 1] / PIXEL_MM])


def px_to_mm(uv):
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    return np.column_stack([(uv[:, 0] - WIDTH_PX / 2) * PIXEL_MM, (HEIGHT_PX / 2 - uv[:, 1]) * PIXEL_MM])


def _weitsicht_camera(camera):
    """photolib Camera (mm) as a weitsicht OpenCV pinhole camera (pixels, no distortion).

    weitsicht (camera/opencv_perspective.py) turns a pixel (u, v) into the camera-frame
    vector ((u' - cx) / fx, -(v' - cy) / fy, -1) with u' = u - 0.5, v' = v - 0.5 (OpenCV's
    origin is the centre of the first pixel): x right, y up, z backwards -- photolib's
    image frame, with the vector (x - x0, y - y0, -f) / f. So fx = fy = f / pixel and the
    principal point (x0, y0) mm goes to cx = W/2 - 0.5 + x0 / pixel, cy = H/2 - 0.5 - y0 / pixel.
    """
    from weitsicht.camera.opencv_perspective import CameraOpenCVPerspective

    f_px = camera.f / PIXEL_MM
    cx = WIDTH_PX / 2 - 0.5 + camera.x0 / PIXEL_MM
    cy = HEIGHT_PX / 2 - 0.5 - camera.y0 / PIXEL_MM
    return CameraOpenCVPerspective(WIDTH_PX, HEIGHT_PX, f_px, f_px, cx=cx, cy=cy)


def _weitsicht_image(photo, tif, preload):
    """The photo in weitsicht, with a MappingRaster on the DEM file.

    weitsicht's Rotation matrix R maps camera vectors to the world (V_world = R V_cam),
    built from omega-phi-kappa exactly as photolib's R = M^T with M = R3(kappa) R2(phi) R1(omega)
    (checked in the output). MappingRaster refuses a CRS without a Z axis (a plain projected
    EPSG such as 32616 raises CRSnoZaxisError); ``force_no_crs=True`` with an image CRS of None
    keeps both in the local ground system and skips every coordinate transformation.
    ``preload=False`` intersects from the file (MappingRaster.intersection_ray: iterated
    horizontal planes, nearest-cell heights); ``preload=True`` loads the raster into a
    MappingGeorefArray (a 50 m ray march with exact ray / bilinear-patch intersections).
    """
    from weitsicht.image.perspective import ImagePerspective
    from weitsicht.mapping.raster import MappingRaster
    from weitsicht.transform.rotation import Rotation

    mapper = MappingRaster(tif, force_no_crs=True, preload_full_raster=preload)
    rotation = Rotation.from_opk_degree(*photo.angles_deg)
    return ImagePerspective(
        WIDTH_PX,
        HEIGHT_PX,
        _weitsicht_camera(photo.camera),
        crs=None,
        position=photo.centre.copy(),
        orientation=rotation,
        mapper=mapper,
    )


def _ws_map(image, xy):
    """weitsicht's ground points (NaN where it failed) and its validity mask."""
    res = image.map_points(mm_to_px(xy))
    if not res.ok:
        return np.full((len(xy), 3), np.nan), np.zeros(len(xy), dtype=bool)
    g = np.array(res.coordinates, dtype=float)
    g[~res.mask] = np.nan
    return g, np.asarray(res.mask, dtype=bool)


def _ws_iterative_reasons(image, centre, xy, failed, limit=3000):
    """Why MappingRaster.intersection_ray failed, per ray (weitsicht reports only a set of issues)."""
    d = image.pixel_to_ray_vector(mm_to_px(xy[failed][:limit]))
    C = np.asarray(centre, dtype=float)
    why = collections.Counter()
    for v in d:
        _, invalid, outside, nodata, _ = image.mapper.intersection_ray(v, C)
        if invalid and outside and nodata:
            why["max iterations"] += 1
        elif outside:
            why["left the raster"] += 1
        elif invalid:
            why["wrong direction"] += 1
        elif nodata:
            why["no data"] += 1
    return why


LABELS = {
    False: "weitsicht MappingRaster from file (iterated planes, nearest-cell heights)",
    True: "weitsicht MappingRaster preloaded (50 m ray march, ray / bilinear-patch intersection)",
}


def _diff(a, b):
    d = np.linalg.norm(a - b, axis=1)
    return (float(d.max()), float(np.median(d))) if d.size else (np.nan, np.nan)


def _versus_weitsicht(photo, dem, tif, xy, repeat, rates, n_full):
    import weitsicht
    from weitsicht.transform.rotation import Rotation

    n = len(xy)
    images = {pre: _weitsicht_image(photo, tif, pre) for pre in (False, True)}
    # --- mapping check: rotation, projection of known ground points, ray directions
    R_ws = Rotation.from_opk_degree(*photo.angles_deg).matrix
    known = np.array([[1260.0, 1410.0, 210.0], [1500.0, 1000.0, 150.0], [1700.0, 1300.0, 120.0], [900.0, 600.0, 200.0]])
    proj = images[True].project(known, to_distorted=False)
    xy_ws = px_to_mm(proj.pixels)
    xy_pl = collinearity(photo, known)
    ray_diff = np.abs(images[True].pixel_to_ray_vector(mm_to_px(xy)) - image_ray(photo, xy)).max()
    p1 = np.array([[29.5181, 51.43756]])  # lecture point 1 on photo 1; its ground point (1260, 1410, 210) is on the DEM
    g1 = {pre: _ws_map(images[pre], p1)[0][0] for pre in (False, True)}
    r1 = monoplot_robust(photo, dem, p1).ground[0]

    def fmt3(v):
        return "(" + ", ".join(f"{c:.3f}" for c in v) + ")"

    lines = [
        f"### photolib vs weitsicht {weitsicht.__version__}: photo 1, real DEM",
        "",
        "Mapping check (weitsicht set up from photolib's camera and photo):",
        "",
        f"- rotation: weitsicht `Rotation.from_opk_degree(omega, phi, kappa).matrix` (camera -> world) "
        f"vs photolib `photo.R` = M^T: largest difference {np.abs(R_ws - photo.R).max():.1e}",
        f"- camera: `CameraOpenCVPerspective` {WIDTH_PX} x {HEIGHT_PX} px of {PIXEL_MM * 1000:.0f} um, "
        f"fx = fy = f / pixel = {photo.camera.f / PIXEL_MM:.1f} px, principal point (x0, y0) = "
        f"({photo.camera.x0}, {photo.camera.y0}) mm -> cx, cy = W/2 - 0.5 + x0/p, H/2 - 0.5 - y0/p; "
        "pixel (u, v) = (W/2 + x/p, H/2 - y/p)",
        f"- projection of {len(known)} ground points (lecture point 1 and three others): weitsicht `project` "
        f"vs photolib `collinearity`, largest difference {np.abs(xy_ws - xy_pl).max() * 1000:.1e} um",
        f"- ray directions of the {n} rays: largest difference {ray_diff:.1e}",
        f"- monoplotting lecture point 1 (29.5181, 51.43756) mm: photolib robust {fmt3(r1)}, "
        f"weitsicht preloaded {fmt3(g1[True])}, weitsicht from file {fmt3(g1[False])} m "
        "(the terrain was made to pass through (1260, 1410, 210))",
        "",
    ]
    # --- speed on the same rays
    cases = [
        ("photolib lecture loop", lambda: monoplot_lecture(photo, dem, xy, errors="flag", check_visibility=False)),
        ("photolib lecture loop + hidden-surface check", lambda: monoplot_lecture(photo, dem, xy, errors="flag")),
        ("photolib robust ray march", lambda: monoplot_robust(photo, dem, xy, errors="flag")),
        (LABELS[False], lambda: _ws_map(images[False], xy)),
        (LABELS[True], lambda: _ws_map(images[True], xy)),
    ]
    timed = []
    for name, f in cases:
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            out = f()
            times.append(time.perf_counter() - t)
        if isinstance(out, tuple):
            ground, ok = out
        else:
            ground, ok = out.ground, out.converged
        timed.append((name, statistics.median(times), ground, ok))
    ref_ground, ref_ok = timed[2][2], timed[2][3]
    t_ws = {False: timed[3][1], True: timed[4][1]}
    lines += [
        f"{n} rays of the {n_full} above (the same image points); medians of {repeat} runs; "
        "differences to photolib's robust method (the first visible crossing) where both succeed",
        "",
        "| method | points/s | time / weitsicht preloaded | valid | max diff (m) | median diff (m) |",
        "|---|---|---|---|---|---|",
    ]
    for name, t, ground, ok in timed:
        both = ok & ref_ok
        dmax, dmed = _diff(ground[both], ref_ground[both])
        ref = name == "photolib robust ray march"
        lines.append(
            f"| {name} | {n / t:,.0f} | {t / t_ws[True]:.4f} | {ok.mean() * 100:.1f} % | "
            f"{'(reference)' if ref else f'{dmax:.4f}'} | {'' if ref else f'{dmed:.5f}'} |"
        )
    fails = timed[3][3]
    why = _ws_iterative_reasons(images[False], photo.centre, xy, ~fails) if (~fails).any() else {}
    lec_rate = rates["lecture loop"]
    rob_rate = rates["robust ray march"]
    lines += [
        "",
        f"At {n_full} rays (first table) photolib's lecture loop runs {lec_rate / 1e6:.2f} M points/s = "
        f"{lec_rate * t_ws[True] / n:,.0f}x weitsicht preloaded and {lec_rate * t_ws[False] / n:,.0f}x weitsicht "
        f"from file; the robust ray march {rob_rate / 1e6:.2f} M points/s = {rob_rate * t_ws[True] / n:,.0f}x and "
        f"{rob_rate * t_ws[False] / n:,.0f}x. weitsicht's times include `ImagePerspective.map_points`' ray "
        "set-up and GSD estimate (vectorised, a small share); both weitsicht mappers loop over the rays in Python.",
        "",
        "Notes: weitsicht from file starts at half the camera height over the terrain under the camera, "
        "relaxes the height 2 % / 98 % per pass, stops when the point moves < 0.02 m, runs at most 40 passes "
        "and rejects every ray that needed 20 or more; its heights are the nearest cell's (rasterio `sample`), "
        "hence the metre-level differences. Its failures here: "
        + (", ".join(f"{k}: {v}" for k, v in why.items()) if why else "none")
        + " (the rays we traced "
        "alternate between the heights of two neighbouring cells until the pass limit). "
        "The preloaded mapper intersects the bilinear surface exactly (as photolib's bilinear interpolation), "
        "so it agrees with photolib's robust method to the latter's 1 mm height tolerance.",
    ]
    return lines


# --------------------------------------------------------------------------- #
# steep slope: the oblique photo of notebook 05
# --------------------------------------------------------------------------- #


def _classify(photo, ground, ok, ref_ground, ref_ok):
    """Compare a method's points with the first visible crossing (photolib robust), along the ray.

    "same crossing": valid and within 20 m (two DEM cells) along the ray of the first crossing;
    "farther (hidden)": a point farther along the ray, i.e. on a surface the camera cannot see;
    "nearer": a point before the first crossing (not on the terrain: the ray is still in the air).
    """
    C = photo.centre
    t = np.linalg.norm(ground - C, axis=1)
    t_ref = np.linalg.norm(ref_ground - C, axis=1)
    both = ok & ref_ok
    dt = np.where(both, t - t_ref, np.nan)
    same = both & (np.abs(dt) <= 20.0)
    return {
        "same": same,
        "farther": both & (dt > 20.0),
        "nearer": both & (dt < -20.0),
        "valid, robust failed": ok & ~ref_ok,
        "diff": np.linalg.norm(ground - ref_ground, axis=1),
    }


def _steep_slope(dem, tif, grid):
    cam = load_lecture5().cameras["cam"]
    photo = Photo(cam, **OBLIQUE, unit="deg", name="oblique")
    u = np.linspace(-115, 115, grid)
    GX, GY = np.meshgrid(u, u)
    xy = np.vstack([np.column_stack([GX.ravel(), GY.ravel()]), [XY_OSC, XY_HID]])
    n = len(xy)
    runs = {}

    def timed(name, f):
        t = time.perf_counter()
        out = f()
        runs[name] = (time.perf_counter() - t, out)

    timed("photolib lecture loop + hidden-surface check", lambda: monoplot_lecture(photo, dem, xy, errors="flag"))
    timed(
        "photolib lecture loop (no hidden-surface check)",
        lambda: monoplot_lecture(photo, dem, xy, errors="flag", check_visibility=False),
    )
    timed("photolib robust ray march", lambda: monoplot_robust(photo, dem, xy, errors="flag"))
    images = {pre: _weitsicht_image(photo, tif, pre) for pre in (False, True)}
    for pre in (False, True):
        timed(LABELS[pre], lambda pre=pre: _ws_map(images[pre], xy))
    rob = runs["photolib robust ray march"][1]
    lec = runs["photolib lecture loop + hidden-surface check"][1]
    lines = [
        f"### Steep slope: oblique photo (omega 0, phi 50, kappa 0 deg from (3300, 600, 550) m), "
        f"{grid} x {grid} image grid from -115 to 115 mm + the two rays of notebook 05 ({n} rays, one run each)",
        "",
        "Reference: photolib's robust method (first crossing of the ray with the bilinear DEM surface). "
        '"same crossing": within 20 m along the ray; "hidden": a crossing farther along the ray, '
        "behind terrain the ray meets first, returned as valid.",
        "",
        "| method | rays/s | valid | failed | same crossing: max / median diff (m) | hidden surface returned "
        "| point before the first crossing |",
        "|---|---|---|---|---|---|---|",
    ]
    summary = {}
    for name, (t, out) in runs.items():
        if isinstance(out, tuple):
            ground, ok = out
            status = None
        else:
            ground, ok, status = out.ground, out.converged, out.status
        c = _classify(photo, ground, ok, rob.ground, rob.converged)
        summary[name] = (ground, ok, c)
        same = c["same"]
        dmax = float(c["diff"][same].max()) if same.any() else np.nan
        dmed = float(np.median(c["diff"][same])) if same.any() else np.nan
        failed = (
            ", ".join(f"{k} {v}" for k, v in sorted(collections.Counter(status[~ok]).items()))
            if status is not None
            else f"{int((~ok).sum())}"
        )
        ref = name == "photolib robust ray march"
        lines.append(
            f"| {name} | {n / t:,.0f} | {int(ok.sum())} | {failed} | "
            f"{'(reference)' if ref else f'{dmax:.3f} / {dmed:.4f}'} | "
            f"{'' if ref else int(c['farther'].sum())} | {'' if ref else int(c['nearer'].sum())} |"
        )
    # where the lecture loop fails, what does weitsicht return?
    lines += [
        "",
        "What the other methods return on the rays by photolib lecture-loop status "
        "(valid = same crossing + hidden + before; NaN = reported failure):",
        "",
        "| lecture loop status | rays | robust valid | weitsicht from file: same / hidden / before / NaN "
        "| weitsicht preloaded: same / hidden / before / NaN |",
        "|---|---|---|---|---|",
    ]
    for s in ("ok", "oscillating", "no convergence", "hidden surface", "outside DEM"):
        sel = lec.status == s
        if not sel.any():
            continue
        cells = []
        for pre in (False, True):
            _, ok, c = summary[LABELS[pre]]
            cells.append(
                " / ".join(str(int((c[k] & sel).sum())) for k in ("same", "farther", "nearer"))
                + f" / {int((~ok & sel).sum())}"
            )
        lines.append(f"| {s} | {int(sel.sum())} | {int((rob.converged & sel).sum())} | {cells[0]} | {cells[1]} |")
    # why weitsicht failed, and how steep the terrain is where it did
    ws_file_ok = summary[LABELS[False]][1]
    why = _ws_iterative_reasons(images[False], photo.centre, xy, ~ws_file_ok)
    k = np.full(n, np.nan)
    k[rob.converged] = np.ma.filled(lecture_convergence_factor(photo, dem, rob.ground[rob.converged]), np.nan)
    ws_pre_ok = summary[LABELS[True]][1]
    miss = rob.converged & ~ws_pre_ok
    hid_pre = summary[LABELS[True]][2]["farther"]

    def med(a):
        return f"{np.nanmedian(a):.2f}" if np.isfinite(a).any() else "-"

    lines += [
        "",
        "Failures of weitsicht from file, per ray (MappingRaster.intersection_ray): "
        + ", ".join(f"{key} {v}" for key, v in sorted(why.items()))
        + ".",
        f"Lecture-loop contraction factor k = tan(off-nadir) x tan(slope along the ray) at the first crossing "
        f"(k >= 1: the plain loop cannot converge): median {med(k)} over the rays robust finds; "
        f"median {med(k[miss])} (k >= 1 on {int(np.sum(k[miss] >= 1))} of {int(miss.sum())}) over the rays "
        f"weitsicht preloaded misses; {med(k[hid_pre])} over those where it returns a hidden surface.",
    ]
    lines += [""]

    def fmt3(v):
        return "NaN" if not np.all(np.isfinite(v)) else "(" + ", ".join(f"{c:.2f}" for c in v) + ")"

    plain = runs["photolib lecture loop (no hidden-surface check)"][1]
    for label, i in (("6.1, oscillating", n - 2), ("6.2, hidden floor", n - 1)):
        lines.append(
            f"- ray ({xy[i, 0]:g}, {xy[i, 1]:g}) mm (notebook 05, {label}), k = {k[i]:.2f}: lecture loop "
            f"'{lec.status[i]}', plain loop {fmt3(plain.ground[i])}, robust {fmt3(rob.ground[i])}, "
            f"weitsicht from file {fmt3(summary[LABELS[False]][0][i])}, weitsicht preloaded "
            f"{fmt3(summary[LABELS[True]][0][i])} m"
        )
    lines += [
        "",
        'Notes: "same crossing" allows 20 m along the ray because weitsicht from file uses nearest-cell '
        "heights (a stepped surface; at 80 deg off nadir 1 m of height is almost 6 m along the ray); for "
        'the same reason its "before the first crossing" points may lie on its own stepped surface. '
        "weitsicht preloaded pre-selects the DEM cells of each 50 m piece of the ray by projecting their "
        "corners onto the ray in a space of pixel rows/columns and metres of height and keeps cells "
        "within 2 px: on a steep slope facing the camera the cell that holds the crossing can fail "
        "that test (ray 6.1: the cell whose bilinear patch the ray meets at photolib's point is 2.2 px "
        "off and skipped), and the ray is then reported as not intersecting or goes on to a crossing "
        "behind the first. weitsicht from file is a plane iteration like the lecture's loop, without an "
        "oscillation or hidden-surface test: where the loop oscillates it mostly ends at its pass limit "
        "(NaN), and it can settle on any crossing of the ray, including one behind the first.",
    ]
    return lines


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--points", type=int, default=1_000_000)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--ws-points", type=int, default=2000, help="rays for the weitsicht comparison")
    p.add_argument("--grid", type=int, default=93, help="image grid size of the oblique photo (G x G rays)")
    a = p.parse_args()
    print(run(a.points, a.repeat, ws_points=a.ws_points, grid=a.grid))
