"""Benchmark: photolib's lens-distortion models against OpenCV and orthority: agreement, the inverse, speed.

    python benchmarks/bench_distortion.py [--points N] [--repeat R]

The cameras: the ODM drone camera (DJI FC6310R, OpenSfM "brown", k1 = -0.264; ``data/odm``) and,
on the same 1368 x 912 px frame, an OpenCV rational camera (k1..k6, p1, p2) and a fisheye camera
(k1..k4) with random coefficients (fixed seed).  The exterior orientation of the comparisons with
orthority is that of the ODM shots (``reconstruction.json`` read by orthority's ``FrameCameras``;
its ``get()`` returns one shared camera object per camera id, updated for each shot, so every
shot's camera is copied before the next ``get()``).

(a) Forward model: ideal rays covering the whole frame (corners included) to pixels, photolib against
    ``cv2.projectPoints`` / ``cv2.fisheye.projectPoints`` (points (x, y, 1), no rotation), and
    ground points to pixels against orthority's ``world_to_pixel`` (``BrownCamera``,
    ``OpenCVCamera``, ``FisheyeCamera``), ground points from orthority's own ``pixel_to_world_z``.
(b) Inverse: distorted pixels over the whole frame to ideal rays, photolib's Newton iteration
    against ``cv2.undistortPointsIter`` / ``cv2.fisheye.undistortPoints`` with explicit criteria
    (count and epsilon; OpenCV's plain ``undistortPoints`` stops after 5 iterations); the
    difference and each tool's own round-trip residual (forward of the result minus the input).
(c) Speed, 1e6 points, the tools timed in turn, medians of ``repeat`` warm runs: ground points to
    pixels (``cv2.projectPoints`` with the shot's rvec, tvec vs photolib's collinearity equations
    + ``photo_to_pixel`` vs orthority's ``world_to_pixel``); camera-frame rays to pixels; the forward
    model on a 1000 x 1000 grid (``cv2.initUndistortRectifyMap``, float32 maps); the inverse.  The
    Python binding of ``cv2.projectPoints`` always computes its 2N x 15 Jacobian (there is no way
    to ask for none); ``initUndistortRectifyMap`` evaluates the forward model alone (on a grid,
    single precision, SIMD), the fastest forward evaluation OpenCV offers from Python.
    Target: photolib's projection at most 1.5 x OpenCV's time.
"""

import argparse
import copy
import os
import warnings
from pathlib import Path

import numpy as np
from bench_intersection import alternating_medians, machine

from photolib.brown import from_opensfm
from photolib.collinearity import collinearity
from photolib.fisheye import FisheyeModel
from photolib.orientation import Photo
from photolib.rational import RationalModel
from photolib.rotation import angles_from_matrix

ROOT = Path(__file__).resolve().parents[1]
RECONSTRUCTION = ROOT / "data" / "odm" / "opensfm" / "reconstruction.json"
W, H = 1368, 912
#: The FC6310R's pixel in these 4 x downsampled frames, mm (13.2 mm sensor width / 1368 px).
PIXEL_MM = 13.2 / W
#: Smallest number of timed runs per method.
MIN_REPEAT = 5
#: Half-widths of the random coefficients, in OpenCV's order: rational (k1, k2, p1, p2, k3, k4, k5, k6), fisheye (k1..k4).
SPREAD = {
    "rational": np.array([0.3, 0.1, 1e-3, 1e-3, 0.02, 0.2, 0.05, 0.01]),
    "fisheye": np.array([0.05, 0.01, 0.005, 1e-3]),
}
#: Smoke-run settings for run_all.py --quick.
QUICK = {"points": 20_000, "repeat": 1}


# --------------------------------------------------------------------------- the cameras


def odm_cameras():
    """photolib's lens and photos of the ODM block, and orthority's camera per shot (copies)."""
    import json

    from orthority.factory import FrameCameras

    entry = next(iter(json.loads(RECONSTRUCTION.read_text())[0]["cameras"].values()))
    lens = from_opensfm(entry, W, H, pixel_size=PIXEL_MM, name="fc6310r")
    cams = FrameCameras(str(RECONSTRUCTION), str(RECONSTRUCTION))
    out = {}
    for shot in sorted(cams.filenames):
        ocam = copy.copy(cams.get(shot))  # get() updates and returns one shared object
        out[shot] = (photo_of(lens, ocam, shot), ocam)
    return lens, out


def photo_of(lens, ocam, name):
    """photolib's Photo with the exterior orientation of an orthority camera.

    orthority's R turns OpenCV camera axes (x right, y down, z forward) to world axes: R = R_opk diag(1, -1, -1),
    with R_opk = M^T for photolib's M (same omega-phi-kappa convention, data/README.md).
    """
    M = (ocam._R @ np.diag([1.0, -1.0, -1.0])).T
    omega, phi, kappa = (float(a) for a in angles_from_matrix(M, "rad"))
    X0, Y0, Z0 = ocam._T.ravel()
    return Photo(lens.camera, omega, phi, kappa, X0, Y0, Z0, unit="rad", name=name)


def random_models(lens, seed=2):
    """A rational and a fisheye camera on the ODM frame with random coefficients, photolib and OpenCV form.

    Drawn again (same generator) until the model does not fold within 10 % beyond the frame's corners.
    """
    rng = np.random.default_rng(seed)
    K = lens.camera_matrix
    Kf = K * [[0.7], [0.7], [1.0]] + [[0, 0, 0.3 * K[0, 2]], [0, 0, 0.3 * K[1, 2]], [0, 0, 0]]  # f 638 px, same centre
    corner = np.hypot(W / 2 + 10, H / 2 + 10)
    out = {}
    for kind, cls, KK in (("rational", RationalModel, K), ("fisheye", FisheyeModel, Kf)):
        while True:
            d = rng.uniform(-1, 1, len(SPREAD[kind])) * SPREAD[kind]
            m = cls.from_opencv(KK, d, W, H, pixel_size=PIXEL_MM)
            if m.max_distorted_radius * m.focal_px > 1.1 * corner:
                out[kind] = (m, d)
                break
    return out


def orthority_camera(kind, lens, dist, ocam_odm):
    """orthority's OpenCVCamera / FisheyeCamera with photolib's intrinsics and an ODM shot's exterior."""
    from orthority.camera import FisheyeCamera, OpenCVCamera

    K = lens.camera_matrix
    common = dict(
        im_size=(W, H),
        focal_len=K[0, 0] / W,  # orthority without sensor_size: focal normalised by the width
        cx=(K[0, 2] - (W - 1) / 2) / max(W, H),
        cy=(K[1, 2] - (H - 1) / 2) / max(W, H),
    )
    photo = photo_of(lens, ocam_odm, "shot")
    ext = dict(xyz=tuple(photo.centre), opk=(photo.omega, photo.phi, photo.kappa))
    if kind == "rational":
        k1, k2, p1, p2, k3, k4, k5, k6 = dist
        cam = OpenCVCamera(**common, k1=k1, k2=k2, k3=k3, p1=p1, p2=p2, k4=k4, k5=k5, k6=k6, **ext)
    else:
        cam = FisheyeCamera(**common, k1=dist[0], k2=dist[1], k3=dist[2], k4=dist[3], **ext)
    return cam, photo


def frame_pixels(n_side=201):
    """A grid of distorted pixel positions over the whole frame, outer edges and corners included, (N,)."""
    r, c = np.meshgrid(np.linspace(-0.5, H - 0.5, n_side), np.linspace(-0.5, W - 0.5, int(n_side * 1.5)), indexing="ij")
    return r.ravel(), c.ravel()


# --------------------------------------------------------------------------- (a) forward, (b) inverse


def opencv_project(kind, lens, dist, x, y):
    import cv2

    K = lens.camera_matrix
    P = np.column_stack([x, y, np.ones_like(x)])
    z = np.zeros(3)
    if kind == "fisheye":
        uv, _ = cv2.fisheye.projectPoints(P.reshape(1, -1, 3), z, z, K, dist)
    else:
        uv, _ = cv2.projectPoints(P, z, z, K, dist)
    uv = uv.reshape(-1, 2)
    return uv[:, 1], uv[:, 0]  # row, col


def opencv_undistort(kind, lens, dist, row, col, iterations=100):
    import cv2

    K = lens.camera_matrix
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, iterations, 1e-14)
    src = np.column_stack([col, row]).reshape(-1, 1, 2)
    if kind == "fisheye":
        out = cv2.fisheye.undistortPoints(src, K, dist, criteria=criteria)
    else:
        out = cv2.undistortPointsIter(src, K, dist, None, None, criteria)
    out = out.reshape(-1, 2)
    return out[:, 0], out[:, 1]


def agreement(lens, shots, models):
    """Tables (a) and (b): max pixel differences, photolib against OpenCV and orthority."""
    row, col = frame_pixels()
    rows_a, rows_b = [], []
    cases = {"brown (ODM)": ("brown", lens, lens.to_opencv()[1])}
    cases.update({k: (k, m, d) for k, (m, d) in models.items()})
    for label, (kind, m, dist) in cases.items():
        res = m.undistort_points(*m.pixel_to_normalised(row, col))
        x, y = res.x, res.y  # the ideal rays of the whole frame
        r_pl, c_pl = m.photo_to_pixel(*m.normalised_to_photo(x, y))
        r_cv, c_cv = opencv_project(kind, m, dist, x, y)
        fn = "cv2.fisheye.projectPoints" if kind == "fisheye" else "cv2.projectPoints"
        rows_a.append((label, fn, x.size, max(np.abs(r_pl - r_cv).max(), np.abs(c_pl - c_cv).max())))
        xo, yo = opencv_undistort(kind, m, dist, row, col)
        r_o, c_o = m.normalised_to_pixel(*m.distort(xo, yo))
        d_inv = max(np.abs(xo - x).max(), np.abs(yo - y).max()) * m.focal_px
        own_pl = max(np.abs(r_pl - row).max(), np.abs(c_pl - col).max())
        own_cv = max(np.abs(r_o - row).max(), np.abs(c_o - col).max())
        rows_b.append((label, x.size, d_inv, own_pl, own_cv, res.max_iterations))
    rows_a += orthority_agreement(lens, shots, models, row, col)
    return rows_a, rows_b


def orthority_agreement(lens, shots, models, row, col):
    """Ground points (orthority's pixel_to_world_z at 80 m) to pixels by orthority and by photolib."""
    out = []
    worst = 0.0
    for photo, ocam in shots.values():
        worst = max(worst, _world_diff(lens, photo, ocam, row, col))
    out.append(("brown (ODM), 4 shots", "orthority BrownCamera.world_to_pixel", 4 * row.size, worst))
    ocam0 = shots[sorted(shots)[0]][1]
    for kind, (m, dist) in models.items():
        ocam, photo = orthority_camera(kind, m, dist, ocam0)
        name = "OpenCVCamera" if kind == "rational" else "FisheyeCamera"
        out.append((kind, f"orthority {name}.world_to_pixel", row.size, _world_diff(m, photo, ocam, row, col)))
    return out


def _world_diff(lens, photo, ocam, row, col):
    ground = ocam.pixel_to_world_z(np.vstack([col, row]), 80.0)
    ji = ocam.world_to_pixel(ground)
    r_pl, c_pl = lens.photo_to_pixel(*collinearity(photo, ground.T).T)
    return max(np.abs(r_pl - ji[1]).max(), np.abs(c_pl - ji[0]).max())


# --------------------------------------------------------------------------- (c) speed


def speed(lens, shots, models, points, repeat):
    """Medians of the tools timed in turn: {case: [(name, wall, cpu)]}, and notes."""
    import cv2

    photo, ocam = shots[sorted(shots)[0]]
    rng = np.random.default_rng(0)
    row, col = rng.uniform(-0.5, H - 0.5, points), rng.uniform(-0.5, W - 0.5, points)
    ground = ocam.pixel_to_world_z(np.vstack([col, row]), 80.0)  # (3, N)
    g_rows = np.ascontiguousarray(ground.T)
    K, dist = lens.to_opencv()
    rvec, _ = cv2.Rodrigues(ocam._R.T)  # world -> OpenCV camera
    tvec = -ocam._R.T @ ocam._T.ravel()
    z = np.zeros(3)
    x, y = lens.undistort(*lens.pixel_to_normalised(row, col))
    rays = np.column_stack([x, y, np.ones_like(x)])
    x_mm, y_mm = lens.normalised_to_photo(x, y)
    side = int(round(np.sqrt(points)))
    gr, gc = (a.ravel() for a in np.mgrid[0:side, 0:side].astype(float))
    gx_mm, gy_mm = lens.normalised_to_photo(*lens.pixel_to_normalised(gr, gc))
    src = np.column_stack([col, row]).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)
    xd, yd = lens.pixel_to_normalised(row, col)
    cases = {
        "ground points -> pixels (photo 0018, Brown)": {
            "OpenCV projectPoints (+ its 2N x 15 Jacobian)": lambda: cv2.projectPoints(g_rows, rvec, tvec, K, dist),
            "photolib collinearity + photo_to_pixel": lambda: lens.photo_to_pixel(*collinearity(photo, g_rows).T),
            "orthority world_to_pixel": lambda: ocam.world_to_pixel(ground),
        },
        "camera-frame rays -> pixels (Brown)": {
            "OpenCV projectPoints (+ its 2N x 15 Jacobian)": lambda: cv2.projectPoints(rays, z, z, K, dist),
            "photolib photo_to_pixel (ideal mm)": lambda: lens.photo_to_pixel(x_mm, y_mm),
        },
        f"forward model on a {side} x {side} grid (Brown)": {
            "OpenCV initUndistortRectifyMap (float32)": lambda: cv2.initUndistortRectifyMap(
                K, dist, None, K, (side, side), cv2.CV_32FC1
            ),
            "photolib photo_to_pixel": lambda: lens.photo_to_pixel(gx_mm, gy_mm),
        },
        "inverse: distorted pixels -> ideal rays (Brown)": {
            "OpenCV undistortPointsIter (count 100, eps 1e-14)": lambda: cv2.undistortPointsIter(
                src, K, dist, None, None, crit
            ),
            "photolib undistort (Newton, 1e-9 px)": lambda: lens.undistort(xd, yd),
        },
    }
    out = {}
    for case, methods in cases.items():
        med, _ = alternating_medians(methods, repeat)
        out[case] = med
    return out


# --------------------------------------------------------------------------- report


def run(points=1_000_000, repeat=MIN_REPEAT):
    warnings.simplefilter("ignore")  # orthority warns that no sensor size is given (focal normalised: intended)
    lens, shots = odm_cameras()
    models = random_models(lens)
    load_before = os.getloadavg()
    rows_a, rows_b = agreement(lens, shots, models)
    timings = speed(lens, shots, models, points, max(int(repeat), 1))
    load_after = os.getloadavg()
    fpx = lens.focal_px
    lines = [
        f"machine: {machine()}; load average before " + ", ".join(f"{v:.2f}" for v in load_before),
        "",
        f"ODM camera: f = {fpx:.2f} px, k1 = {lens.k1:.4f}; fold at the ideal radius {lens.fold_radius * fpx:.1f} px "
        f"(normalised {lens.fold_radius:.5f}), largest distorted radius {lens.max_distorted_radius * fpx:.1f} px; "
        "the frame's corners are at most "
        + f"{np.hypot(*lens.pixel_to_normalised(*frame_pixels(3))).max() * fpx:.1f} px from the principal point",
        "",
        "random cameras (f in px; coefficients in OpenCV's order): "
        + "; ".join(f"{k} f = {m.focal_px:.1f}, ({', '.join(f'{v:.4g}' for v in d)})" for k, (m, d) in models.items()),
        "",
        "(a) forward model, max |difference| over the whole frame",
        "",
        "| model | compared with | points | max diff (px) |",
        "|---|---|---|---|",
    ]
    lines += [f"| {a} | {b} | {n} | {d:.2e} |" for a, b, n, d in rows_a]
    lines += [
        "",
        "(b) inverse over the whole frame: photolib Newton (tol 1e-9 px) vs OpenCV (count 100, eps 1e-14)",
        "",
        "| model | points | max diff photolib - OpenCV (px) | photolib round trip (px) | OpenCV round trip (px) "
        "| photolib max Newton steps |",
        "|---|---|---|---|---|---|",
    ]
    lines += [f"| {a} | {n} | {d:.2e} | {p:.2e} | {c:.2e} | {it} |" for a, n, d, p, c, it in rows_b]
    lines += ["", f"(c) speed, {points} points, medians of {max(int(repeat), 1)} warm runs, tools timed in turn", ""]
    lines += ["| case | method | time (s) | CPU time (s) | time / OpenCV |", "|---|---|---|---|---|"]
    for case, med in timings.items():
        t_cv = next(iter(med.values()))[0]
        for name, (t, cpu) in med.items():
            lines.append(f"| {case} | {name} | {t:.4f} | {cpu:.4f} | {t / t_cv:.2f} |")
    lines += ["", "load average after " + ", ".join(f"{v:.2f}" for v in load_after)]
    return "\n".join(lines)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--points", type=int, default=1_000_000)
    p.add_argument("--repeat", type=int, default=MIN_REPEAT, help=f"timed runs per method (default {MIN_REPEAT})")
    args = p.parse_args()
    print(run(args.points, args.repeat))
