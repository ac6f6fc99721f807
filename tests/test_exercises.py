import json

import numpy as np
import pytest
from reference import intersect_lsq

from photolib.workbook import exercises
from photolib.workbook.datasets import load_lecture5
from photolib.workbook.exercises import EXERCISE_POINTS, check_exercise_5_1, check_exercise_5_2, student_copy

CHECKS = [check_exercise_5_1, check_exercise_5_2]


def assert_not_attempted(check, *empties):
    """Each of the empty answers gives a report that is not attempted and says so."""
    for empty in empties:
        report = check(empty)
        assert not report.attempted
        assert "not attempted" in repr(report)


def _solve_independently(mistake=None):
    """Answers for points 2-8 by an independent least squares, optionally with a typical mistake."""
    p = load_lecture5()
    cams, eos = [], []
    for pid in ("1", "2"):
        ph = p.photos[pid]
        c = (ph.camera.x0, ph.camera.y0, ph.camera.f)
        ang = np.radians(ph.angles_deg)
        if mistake == "radians":
            ang = np.array(ph.angles_deg)
        cams.append(c)
        eos.append((*ang, ph.X0, ph.Y0, ph.Z0))
    out = {}
    for pt in EXERCISE_POINTS:
        xy = np.array([p.points[pt]["1"], p.points[pt]["2"]])
        if mistake == "swapped":
            xy = xy[::-1]
        start = [1300, 1200, 150] if mistake != "swapped" else [1300, 800, 3000]
        out[pt] = intersect_lsq(cams, eos, xy, start)
        if mistake == "mm":  # ground coordinates reported in millimetres
            out[pt] = out[pt] * 1000
    return out


@pytest.mark.parametrize("check", CHECKS)
def test_right_answers(check):
    report = check(_solve_independently())
    assert report.all_correct, report
    assert "correct" in repr(report)


@pytest.mark.parametrize("check", CHECKS)
def test_not_attempted(check):
    assert_not_attempted(check, {}, None)


@pytest.mark.parametrize("check", CHECKS)
@pytest.mark.parametrize(
    "mistake, words", [("radians", "degrees"), ("mm", "millimetres and metres"), ("swapped", "swapped")]
)
def test_hints_for_typical_mistakes(check, mistake, words):
    report = check(_solve_independently(mistake))
    for p in report.points:
        assert p.status == "wrong"
        assert words in p.message, p.message


@pytest.mark.parametrize("check", CHECKS)
def test_hint_for_M_instead_of_MT(check):
    """Inverse collinearity with M instead of R = M^T: the student's initial point and rays are wrong."""
    from photolib.intersection import collinearity_intersection
    from photolib.workbook.exercises.mistakes import transposed_mistake as _transposed_mistake

    p = load_lecture5()
    photos = [_transposed_mistake(p.photos["1"]), _transposed_mistake(p.photos["2"])]
    # the transposed matrix equals the rotation with negated angles applied in reverse order:
    assert np.allclose(photos[0].M, np.linalg.inv(p.photos["1"].M))
    answers = {}
    for pt in EXERCISE_POINTS:
        xy = np.array([p.points[pt]["1"], p.points[pt]["2"]])
        answers[pt] = collinearity_intersection(photos, xy).ground[0]
    report = check(answers)
    assert all("M^T" in q.message for q in report.points), report


def test_answer_is_never_printed():
    truth = _solve_independently()
    wrong = {k: v + 3.0 for k, v in truth.items()}
    text = repr(check_exercise_5_2(wrong))
    for v in truth.values():
        for c in v:
            assert f"{c:.1f}" not in text and f"{c:.0f}" not in text


def test_invalid_and_partial_answers():
    truth = _solve_independently()
    report = check_exercise_5_1({"2": truth["2"], 3: (1.0, 2.0), "4": "abc"})
    assert report["2"].status == "correct"
    assert report["3"].status == "invalid" and report["4"].status == "invalid"
    assert report["5"].status == "missing"
    assert check_exercise_5_1([1, 2, 3]).points[0].status == "invalid"


def test_student_copy_replaces_solutions_and_clears_outputs():
    nb = {
        "cells": [
            {"cell_type": "markdown", "metadata": {}, "source": "text"},
            {
                "cell_type": "code",
                "metadata": {"nbgrader": {"solution": True, "grade": False, "grade_id": "ex"}},
                "execution_count": 3,
                "outputs": [{"output_type": "stream"}],
                "source": "answers = {}\n### BEGIN SOLUTION\nanswers['2'] = (1, 2, 3)\n### END SOLUTION\nprint(1)",
            },
            {"cell_type": "code", "metadata": {}, "execution_count": 4, "outputs": [], "source": "x = 1"},
        ],
        "metadata": {},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    sc = student_copy(nb)
    src = sc["cells"][1]["source"]
    assert "answers['2']" not in src and "# YOUR CODE HERE\nraise NotImplementedError()" in src
    assert src.startswith("answers = {}") and src.endswith("print(1)")
    assert sc["cells"][1]["metadata"]["tags"] == ["raises-exception"]
    assert sc["cells"][1]["metadata"]["nbgrader"]["solution"]
    assert all(c.get("outputs", []) == [] for c in sc["cells"])
    assert sc["cells"][2]["execution_count"] is None
    assert student_copy({"cells": [nb["cells"][2]]}) is None
    with pytest.raises(ValueError):
        student_copy({"cells": [{"cell_type": "code", "source": "### BEGIN SOLUTION\n", "metadata": {}}]})


def test_student_copies_are_up_to_date():
    assert exercises.write_student_copies(check=True) == []


# --------------------------------------------------------------------------- monoplotting exercise
# Independent of photolib.monoplot: the rotation from tests/reference.py, bilinear and nearest DEM
# lookups and the lecture's loop written here, and the right answer by brute force -- a dense sampling
# of the ray from above the highest terrain down to the first sample below it, refined by bisection.

from reference import rotation_closed_form  # noqa: E402

from photolib.demfile import read_dem  # noqa: E402
from photolib.workbook.datasets import data_path  # noqa: E402
from photolib.workbook.exercises import MONOPLOT_DEM, check_exercise_monoplot  # noqa: E402


@pytest.fixture(scope="module")
def terrain():
    dem = read_dem(data_path(MONOPLOT_DEM))
    return dem.heights, dem.x_origin, dem.y_origin, dem.cell_size


def _lookup(terrain, X, Y, how="bilinear"):
    """Terrain height at (X, Y) (NaN outside the cell centres), written from the grid definition."""
    H, x0, y0, cell = terrain
    c = (np.asarray(X, float) - x0) / cell
    r = (y0 - np.asarray(Y, float)) / cell
    ny, nx = H.shape
    inside = (c >= 0) & (c <= nx - 1) & (r >= 0) & (r <= ny - 1)
    c, r = np.where(inside, c, 0.0), np.where(inside, r, 0.0)
    if how == "nearest":
        z = H[np.floor(r + 0.5).astype(int), np.floor(c + 0.5).astype(int)]
    else:
        c0 = np.minimum(np.floor(c).astype(int), nx - 2)
        r0 = np.minimum(np.floor(r).astype(int), ny - 2)
        u, v = c - c0, r - r0
        z = (
            H[r0, c0] * (1 - u) * (1 - v)
            + H[r0, c0 + 1] * u * (1 - v)
            + H[r0 + 1, c0] * (1 - u) * v
            + H[r0 + 1, c0 + 1] * u * v
        )
    return np.where(inside, z, np.nan)


def _ray(pid, xy, mistake=None):
    """Perspective centre and ray direction of image point xy on lecture photo pid, from the closed forms."""
    ph = load_lecture5().photos[pid]
    angles = np.radians(ph.angles_deg)
    if mistake == "radians":  # the degrees taken as radians
        angles = np.array(ph.angles_deg)
    elif mistake == "double conversion":  # radians converted once more
        angles = np.radians(angles)
    M = rotation_closed_form(*angles)
    x0, y0 = (0.0, 0.0) if mistake == "no principal point" else (ph.camera.x0, ph.camera.y0)
    v = np.array([xy[0] - x0, xy[1] - y0, -ph.camera.f])
    d = (M if mistake == "transpose" else M.T) @ v
    return np.array([ph.X0, ph.Y0, ph.Z0]), d


def _brute_force(terrain, C, d, dz=0.002):
    """First crossing of the ray C + t d with the bilinear terrain: dense samples, then bisection."""
    H = terrain[0]
    z = np.arange(np.nanmax(H) + 1.0, np.nanmin(H) - 1.0, -dz)
    P = C + ((z - C[2]) / d[2])[:, None] * d
    below = np.flatnonzero(P[:, 2] <= _lookup(terrain, P[:, 0], P[:, 1]))
    i = below[0]
    a, b = z[i - 1], z[i]
    for _ in range(60):
        m = 0.5 * (a + b)
        Q = C + (m - C[2]) / d[2] * d
        if Q[2] > _lookup(terrain, Q[0], Q[1]):
            a = m
        else:
            b = m
    Q = C + (b - C[2]) / d[2] * d
    return np.array([Q[0], Q[1], float(_lookup(terrain, Q[0], Q[1]))])


def _student_loop(terrain, C, d, passes=50, how="bilinear"):
    """The lecture's loop as a student writes it; returns the points 1, 2, 3, ... (NaN when it fails)."""
    Z = np.nanmean(terrain[0])
    pts, prev = [], None
    for _ in range(passes):
        X, Y = C[:2] + (Z - C[2]) / d[2] * d[:2]
        h = float(_lookup(terrain, X, Y, how))
        pts += [np.array([X, Y, Z]), np.array([X, Y, h])]
        if not np.isfinite(h):
            return pts, False
        if prev is not None and np.hypot(X - prev[0], Y - prev[1]) < 1e-3 and abs(h - Z) < 1e-3:
            return pts, True
        prev, Z = (X, Y), h
    return pts, passes < 50


def _monoplot_answers(terrain, pid="2", mistake=None, xy_from=None):
    """Answers for points 2-8 monoplotted on photo pid with the image coordinates of photo xy_from.

    mistake None: the right answer (brute force); "loop": a student's correct loop; "swapped": X and Y
    exchanged; "first pass", "dem height only", "stopped early": points 1, 2 and 3 of the loop; "nearest":
    the loop on nearest-cell heights; otherwise a wrong ray (see _ray).
    """
    out = {}
    for pt in EXERCISE_POINTS:
        C, d = _ray(pid, load_lecture5().points[pt][xy_from or pid], mistake)
        if mistake is None or mistake == "swapped":
            out[pt] = _brute_force(terrain, C, d)
            if mistake == "swapped":
                out[pt] = out[pt][[1, 0, 2]]
            continue
        how = "nearest" if mistake == "nearest" else "bilinear"
        passes = {"first pass": 1, "dem height only": 1, "stopped early": 2}.get(mistake, 50)
        pts, ok = _student_loop(terrain, C, d, passes, how)
        pick = {"first pass": 0, "dem height only": 1, "stopped early": 2}.get(mistake, -1)
        if ok or pick >= 0:
            out[pt] = pts[pick]
    return out


@pytest.mark.parametrize("pid", ["1", "2"])
def test_monoplot_right_answers(terrain, pid):
    answers = _monoplot_answers(terrain, pid)
    report = check_exercise_monoplot(answers, photo=pid)
    assert report.all_correct, report
    assert "correct" in repr(report)
    # the loop's fixed point is the first visible crossing for these points: to well below the tolerance
    assert max(p.distance for p in report.points) < 2e-3


def test_monoplot_not_attempted():
    assert_not_attempted(check_exercise_monoplot, {}, None, {"9": (1.0, 2.0, 3.0)})


@pytest.mark.parametrize(
    "mistake, words",
    [
        ("first pass", "point 1 of the lecture's loop"),
        ("dem height only", "only Z was read from the DEM"),
        ("stopped early", "stopped too early"),
        ("radians", "degrees"),
        ("double conversion", "radians twice"),
        ("transpose", "M^T"),
        ("swapped", "X and Y are swapped"),
        ("nearest", "bilinearly"),
        ("no principal point", "not on the ray"),
    ],
)
def test_monoplot_hints_for_typical_mistakes(terrain, mistake, words):
    right = _monoplot_answers(terrain)
    answers = _monoplot_answers(terrain, mistake=mistake)
    # only the points where the mistake makes a difference beyond the tolerance (and gives an answer)
    answers = {k: v for k, v in answers.items() if np.linalg.norm(v - right[k]) > 0.02}
    assert len(answers) >= (2 if mistake == "radians" else len(EXERCISE_POINTS)), answers
    report = check_exercise_monoplot(answers)
    for p in report.points:
        if p.point in answers:
            assert p.status == "wrong"
            assert words in p.message, (mistake, p.message)


def test_monoplot_hints_for_wrong_data(terrain):
    right = _monoplot_answers(terrain)
    cases = [
        (_monoplot_answers(terrain, "1", mistake="loop"), "photo 2 with its image coordinates x'', y''"),
        (_monoplot_answers(terrain, "2", mistake="loop", xy_from="1"), "do not belong to the photo"),
        ({k: v * 1000 for k, v in right.items()}, "millimetres and metres"),
    ]
    p = load_lecture5()
    pair_ = [p.photos["1"], p.photos["2"]]
    cams = [(ph.camera.x0, ph.camera.y0, ph.camera.f) for ph in pair_]
    eos = [(*np.radians(ph.angles_deg), ph.X0, ph.Y0, ph.Z0) for ph in pair_]
    stereo = {pt: intersect_lsq(cams, eos, [p.points[pt]["1"], p.points[pt]["2"]], right[pt]) for pt in right}
    cases.append((stereo, "two-photo intersection"))
    for answers, words in cases:
        assert len(answers) == len(EXERCISE_POINTS)
        report = check_exercise_monoplot(answers)
        for q in report.points:
            assert q.status == "wrong" and words in q.message, (words, q.message)
    # photo 1's exercise names its own coordinates
    report = check_exercise_monoplot(_monoplot_answers(terrain, "2", mistake="loop"), photo="1")
    assert all("photo 1 with its image coordinates x', y'" in q.message for q in report.points), report


def test_monoplot_answer_is_never_printed(terrain):
    truth = _monoplot_answers(terrain)
    for wrong in (
        {k: v + 3.0 for k, v in truth.items()},
        _monoplot_answers(terrain, mistake="first pass"),
        _monoplot_answers(terrain, mistake="stopped early"),
    ):
        text = repr(check_exercise_monoplot(wrong))
        for v in truth.values():
            for c in v:
                assert f"{c:.1f}" not in text and f"{c:.0f}" not in text


def test_monoplot_invalid_and_partial_answers(terrain):
    truth = _monoplot_answers(terrain)
    report = check_exercise_monoplot({"2": truth["2"], 3: (1.0, 2.0), "4": "abc", "5": (np.nan, 1.0, 2.0)})
    assert report["2"].status == "correct"
    assert report["3"].status == "invalid" and report["4"].status == "invalid" and report["5"].status == "invalid"
    assert report["6"].status == "missing"
    assert check_exercise_monoplot([1, 2, 3]).points[0].status == "invalid"
    with pytest.raises(ValueError, match="photo"):
        check_exercise_monoplot({}, photo="3")


# --------------------------------------------------------------------------- space resection exercise (notebook 08)
# The right answer by scipy's least squares on the closed-form collinearity equations of tests/reference.py,
# the pixel -> mm conversion written here from the sensor definition (data/README.md, section "scene");
# each typical mistake made in that independent solution, not by photolib.

from reference import project as _project  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

from photolib.workbook.exercises import check_exercise_resection, resection_exercise_data  # noqa: E402


def _px_to_mm(rc, W, H, p, half=0.5, y_up=True):
    """Image coordinates (mm) of (row, col) pixel positions: x = (c + 0.5 - W/2) p, y = (H/2 - (r + 0.5)) p."""
    r, c = rc[:, 0], rc[:, 1]
    y = (H / 2 - (r + half)) * p if y_up else (r + half - H / 2) * p
    return np.column_stack([(c + half - W / 2) * p, y])


def _resect_lsq(cam, xy, ground, start):
    """Exterior orientation (omega, phi, kappa rad, X0, Y0, Z0 m) by scipy's least squares, no photolib."""
    sol = least_squares(
        lambda q: (_project(cam, q, ground) - xy).ravel(),
        np.asarray(start, float),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        x_scale=[1e-3] * 3 + [1.0] * 3,
        max_nfev=2000,
    )
    return sol.x


def _resection_data():
    ex = resection_exercise_data()
    ids = list(ex.control)
    rc = np.array([ex.measurements[i] for i in ids])
    ground = np.array([ex.control[i] for i in ids])
    return ex, ids, rc, ground


def _resection_answer(mistake=None):
    """The student's answer {omega, phi, kappa (deg), X0, Y0, Z0 (m)}, optionally with a typical mistake."""
    ex, ids, rc, ground = _resection_data()
    W, H, p = ex.sensor.width_px, ex.sensor.height_px, ex.sensor.pixel_size
    cam = (ex.camera.x0, ex.camera.y0, ex.camera.f)
    xy = _px_to_mm(rc, W, H, p)
    if mistake == "pixels":  # offsets from the frame centre in pixels, not mm
        xy = _px_to_mm(rc, W, H, 1.0)
    elif mistake == "raw pixels":  # (col, row) as they come
        xy = rc[:, ::-1].copy()
    elif mistake == "row col swapped":
        xy = _px_to_mm(rc[:, ::-1], W, H, p)
    elif mistake == "y down":
        xy = _px_to_mm(rc, W, H, p, y_up=False)
    elif mistake == "half pixel":
        xy = _px_to_mm(rc, W, H, p, half=0.0)
    elif mistake == "no principal point":
        cam = (0.0, 0.0, ex.camera.f)
    elif mistake == "swapped XY":
        ground = ground[:, [1, 0, 2]]
    elif mistake == "paired by position":  # both lists in their given order
        xy = _px_to_mm(np.array(list(ex.measurements.values())), W, H, p)
        ground = np.array(list(ex.control.values()))
    elif mistake == "without G04":
        keep = [i != "G04" for i in ids]
        xy, ground = xy[keep], ground[keep]
    # a vertical photo about 1400 m above the GCPs as the start
    start = [0.0, 0.0, 0.0, ground[:, 0].mean(), ground[:, 1].mean(), ground[:, 2].mean() + 1400.0]
    q = _resect_lsq(cam, xy, ground, start)
    angles = np.degrees(q[:3]) if mistake != "radians" else q[:3]
    return dict(zip(("omega", "phi", "kappa", "X0", "Y0", "Z0"), [*angles, *q[3:]]))


def test_resection_right_answer():
    answer = _resection_answer()
    report = check_exercise_resection(answer)
    assert report.all_correct, report
    assert "correct" in repr(report) and "hint" not in repr(report)
    # kappa given as kappa + 360 deg, and photolib's own objects, are right too
    turned = dict(answer, kappa=answer["kappa"] + 360.0)
    assert check_exercise_resection(turned).all_correct
    from photolib.resection import space_resection

    ex, ids, rc, ground = _resection_data()
    xy = np.column_stack(ex.sensor.pixel_to_photo(rc[:, 0], rc[:, 1]))
    r = space_resection(ex.camera, xy, ground, ids=ids, sigma0_prior=ex.sigma_mm)
    assert check_exercise_resection(r).all_correct and check_exercise_resection(r.photo).all_correct


def test_resection_not_attempted():
    assert_not_attempted(check_exercise_resection, {}, None, {"omega": None})


@pytest.mark.parametrize(
    "mistake, words",
    [
        ("radians", "radians"),
        ("pixels", "must be in mm"),
        ("raw pixels", "rows going down"),
        ("row col swapped", "row and column are swapped"),
        ("y down", "y axis points up"),
        ("half pixel", "half a pixel"),
        ("no principal point", "principal point"),
        ("swapped XY", "X and Y of the GCPs are swapped"),
        ("paired by position", "not by GCP id"),
        ("without G04", "without G04"),
    ],
)
def test_resection_hints_for_typical_mistakes(mistake, words):
    report = check_exercise_resection(_resection_answer(mistake))
    assert not report.all_correct, report
    assert report.hint and words in report.hint, (mistake, repr(report))


def test_resection_hint_for_the_true_orientation():
    doc = json.loads(data_path("scene.json").read_text(encoding="utf-8"))["photos"]["2"]
    report = check_exercise_resection({k: doc[k] for k in ("omega", "phi", "kappa", "X0", "Y0", "Z0")})
    assert not report.all_correct and "true orientation" in report.hint


def test_resection_generic_hints():
    answer = _resection_answer()
    far = dict(answer, X0=answer["X0"] + 40.0)  # does not fit the GCPs
    assert "far more than the measuring accuracy" in check_exercise_resection(far).hint
    near = dict(answer, X0=answer["X0"] + 0.5, Y0=answer["Y0"] - 0.5)  # fits, but is not the optimum (0.1 m accepted)
    report = check_exercise_resection(near)
    assert report["angles"].status == "correct" and report["centre"].status == "wrong"
    assert "not their least-squares solution" in report.hint


def test_resection_answer_is_never_printed():
    answer = _resection_answer()
    for wrong in (
        dict(answer, X0=answer["X0"] + 3.0),
        _resection_answer("no principal point"),
        _resection_answer("radians"),
    ):
        text = repr(check_exercise_resection(wrong))
        for k, v in answer.items():
            assert f"{v:.3f}" not in text and f"{v:.1f}" not in text, (k, text)


def test_resection_invalid_answers():
    answer = _resection_answer()
    for bad in (
        [1, 2, 3],
        {"omega": 1.0, "phi": 2.0},
        {"omega": "a", "phi": 0, "kappa": 0},
        {"X0": np.nan, "Y0": 0.0, "Z0": 0.0},
        {"w": 1.0},
    ):
        report = check_exercise_resection(bad)
        assert all(p.status == "invalid" for p in report.points), (bad, report)
    partial = check_exercise_resection({k: answer[k] for k in ("omega", "phi", "kappa")})
    assert partial["angles"].status == "correct" and partial["centre"].status == "missing"


# --------------------------------------------------------------------------- rectification and orthophoto exercises
# (notebooks 06 and 07). Independent of photolib's rectify, ortho, collinearity and sensor modules: the
# scene's orientation read from data/scene.json as plain JSON, the rotation from tests/reference.py, inverse
# collinearity, the pixel convention and the DEM lookup (_lookup above) written here.

from reference import project as _reference_project  # noqa: E402

from photolib.workbook.exercises import (  # noqa: E402
    ORTHO_CELL_EXERCISE,
    RECTIFY_CORNERS_EXERCISE,
    check_exercise_ortho_cell,
    check_exercise_rectify_corners,
)


def _rect_scene(pid):
    """(x0, y0, f) mm, angles (deg), centre (m), (W, H) px, pixel size mm of a photo of data/scene.json."""
    doc = json.loads(data_path("scene.json").read_text(encoding="utf-8"))
    ph = doc["photos"][pid]
    cam = doc["cameras"][ph["camera"]]
    s = cam["sensor"]
    return (
        (cam["x0"], cam["y0"], cam["f"]),
        np.array([ph["omega"], ph["phi"], ph["kappa"]], float),
        np.array([ph["X0"], ph["Y0"], ph["Z0"]], float),
        (s["width_px"], s["height_px"]),
        s["pixel_size"],
    )


def _rect_corner_answers(terrain, mistake=None):
    """Corners (UL, UR, LR, LL) on the mean-height plane and the nominal GSD, optionally with a mistake."""
    (x0, y0, f), angles, C, (W, H), p = _rect_scene(RECTIFY_CORNERS_EXERCISE["photo"])
    Zm = float(np.nanmean(terrain[0]))
    half = (W / 2 - 0.5, H / 2 - 0.5) if mistake == "pixel centres" else (W / 2, H / 2)
    scale = 1.0 if mistake == "pixels" else p
    img = np.array([[-1, 1], [1, 1], [1, -1], [-1, -1]]) * np.array(half) * scale
    M = rotation_closed_form(*(angles if mistake == "radians" else np.radians(angles)))
    R = M if mistake == "transpose" else M.T
    if mistake == "principal point":
        x0 = y0 = 0.0
    fc = f / 1000 if mistake == "f in m" else f
    Z = 0.0 if mistake == "height zero" else Zm
    corners = []
    for x, y in img:
        v = R @ [x - x0, y - y0, -fc]
        corners.append([C[0] + (Z - C[2]) * v[0] / v[2], C[1] + (Z - C[2]) * v[1] / v[2], Z])
    corners = np.array(corners)
    if mistake == "order":
        corners = corners[[3, 0, 1, 2]]
    if mistake == "swapped":
        corners = corners[:, [1, 0, 2]]
    gsd = p * (C[2] - Zm) / f
    gsd = {"flying height": p * C[2] / f, "micrometres": 1000 * p * (C[2] - Zm) / f, "frame": W * gsd}.get(mistake, gsd)
    return {"corners": corners, "gsd": gsd}


def test_rectify_corners_right_answers(terrain):
    answers = _rect_corner_answers(terrain)
    report = check_exercise_rectify_corners(answers)
    assert report.all_correct, report
    assert max(q.distance for q in report.points) < 1e-6
    answers["corners"] = answers["corners"][:, :2]  # (X, Y) only is fine too
    assert check_exercise_rectify_corners(answers).all_correct


def test_rectify_corners_not_attempted():
    assert_not_attempted(check_exercise_rectify_corners, {}, None, {"corner": [1, 2]})


@pytest.mark.parametrize(
    "mistake, words",
    [
        ("radians", "degrees"),
        ("transpose", "M^T"),
        ("pixel centres", "outer corners of the pixel area"),
        ("pixels", "photo coordinates are in mm"),
        ("f in m", "f was taken in metres"),
        ("principal point", "principal point"),
        ("height zero", "mean terrain height"),
        ("order", "in the order upper left, upper right"),
        ("swapped", "X and Y are swapped"),
    ],
)
def test_rectify_corners_hints(terrain, mistake, words):
    right = _rect_corner_answers(terrain)["corners"]
    corners = _rect_corner_answers(terrain, mistake)["corners"]
    assert np.all(np.hypot(*(corners[:, :2] - right[:, :2]).T) > 0.02), corners
    report = check_exercise_rectify_corners({"corners": corners})
    for q in report.points[:4]:
        assert q.status == "wrong" and words in q.message, (mistake, q.message)
    assert report["gsd"].status == "missing"


@pytest.mark.parametrize(
    "mistake, words",
    [("flying height", "height above the plane"), ("micrometres", "factor of 1000"), ("frame", "whole footprint")],
)
def test_rectify_gsd_hints(terrain, mistake, words):
    report = check_exercise_rectify_corners({"gsd": _rect_corner_answers(terrain, mistake)["gsd"]})
    assert report["gsd"].status == "wrong" and words in report["gsd"].message, report
    assert [q.status for q in report.points[:4]] == ["missing"] * 4


def test_rectify_corners_wrong_height_and_invalid(terrain):
    answers = _rect_corner_answers(terrain)
    corners = answers["corners"].copy()
    corners[:, 2] = 0.0  # X, Y right, Z not the plane's
    report = check_exercise_rectify_corners({"corners": corners, "gsd": answers["gsd"]})
    assert all(q.status == "wrong" and "X and Y are right" in q.message for q in report.points[:4])
    assert report["gsd"].status == "correct"
    for bad in ([[1, 2], [3, 4]], "abc", np.full((4, 2), np.nan)):
        report = check_exercise_rectify_corners({"corners": bad, "gsd": "x"})
        assert all(q.status == "invalid" for q in report.points), report
    assert check_exercise_rectify_corners([1, 2]).points[0].status == "invalid"


def test_rectify_corners_answer_is_never_printed(terrain):
    right = _rect_corner_answers(terrain)
    for mistake in (None, "radians", "order", "pixel centres"):
        wrong = _rect_corner_answers(terrain, mistake)
        wrong = {"corners": wrong["corners"] + 3.0, "gsd": wrong["gsd"] + 0.3}
        text = repr(check_exercise_rectify_corners(wrong))
        for v in right["corners"][:, :2].ravel():
            assert f"{v:.1f}" not in text and f"{v:.0f}" not in text
        assert f"{right['gsd']:.3f}" not in text and f"{right['gsd']:.4f}" not in text


def _ortho_cell_answers(terrain, mistake=None):
    """The exercise's cell (ground, image, pixel) computed from the definitions, optionally with a mistake."""
    spec = ORTHO_CELL_EXERCISE
    (x0, y0, f), angles, C, (W, H), p = _rect_scene(spec["photo"])
    r, c = spec["cell"]
    cell = spec["cell_size"]
    X, Y = spec["x_origin"] + c * cell, spec["y_origin"] - r * cell
    if mistake == "corner":
        X, Y = X - cell / 2, Y + cell / 2
    elif mistake == "swapped cell":
        X, Y = spec["x_origin"] + r * cell, spec["y_origin"] - c * cell
    how = "nearest" if mistake == "nearest" else "bilinear"
    Z = float(np.nanmean(terrain[0])) if mistake in ("mean", "plane") else float(_lookup(terrain, X, Y, how))
    Zimg = Z
    if mistake == "wrong Z":
        Z = Zimg = Z + 7.0
    ang = angles if mistake == "radians" else np.radians(angles)
    if mistake == "transpose":
        M = rotation_closed_form(*ang).T
        d = np.array([X, Y, Zimg]) - C
        u = M @ d
        x, y = x0 - f * u[0] / u[2], y0 - f * u[1] / u[2]
    else:
        cam = (0.0, 0.0, f) if mistake == "principal point" else (x0, y0, f / 1000 if mistake == "f in m" else f)
        x, y = _reference_project(cam, (*ang, *C), [X, Y, Zimg])
    if mistake == "plane":
        Z = float(_lookup(terrain, X, Y))  # the right Z, but the plane's image point
    if mistake == "swapped xy":
        x, y = y, x
    col, row = x / p + W / 2 - 0.5, H / 2 - y / p - 0.5
    if mistake == "half pixel":
        col, row = col + 0.5, row + 0.5
    elif mistake == "y down":
        row = H / 2 + y / p - 0.5
    elif mistake == "mm":
        col, row = col * p, row * p
    elif mistake == "swapped rc":
        row, col = col, row
    if mistake == "north":  # (that Y is outside the DEM: only Y is answered wrongly)
        Y = spec["y_origin"] + r * cell
    return {"X": X, "Y": Y, "Z": Z, "x": x, "y": y, "row": row, "col": col}


def test_ortho_cell_right_answers(terrain):
    report = check_exercise_ortho_cell(_ortho_cell_answers(terrain))
    assert report.all_correct, report
    assert "correct" in repr(report)


def test_ortho_cell_not_attempted():
    assert_not_attempted(check_exercise_ortho_cell, {}, None, {"z": 1.0})


@pytest.mark.parametrize(
    "mistake, words",
    [
        # mistake -> {answer key: words in its message}; every other key is right or says it follows from the mistake
        (
            "corner",
            {
                "X": "upper-left corner",
                "Y": "upper-left corner",
                "Z": "follows from your X, Y",
                "x": "follows from your X, Y, Z",
                "y": "follows from your X, Y, Z",
                "row": "follows from your x, y",
                "col": "follows from your x, y",
            },
        ),
        ("swapped cell", {"X": "swapped", "Y": "swapped"}),
        ("north", {"Y": "rows count southwards"}),
        ("mean", {"Z": "mean terrain height", "x": "follows from your X, Y, Z", "y": "follows from your X, Y, Z"}),
        ("nearest", {"Z": "nearest DEM cell"}),
        ("wrong Z", {"Z": "Z = the DEM's bilinear height", "x": "follows from your X, Y, Z"}),
        ("plane", {"x": "mean-height plane", "y": "mean-height plane"}),
        ("radians", {"x": "degrees", "y": "degrees"}),
        ("transpose", {"x": "M^T", "y": "M^T"}),
        ("principal point", {"x": "principal point", "y": "principal point"}),
        ("f in m", {"x": "factor of 1000", "y": "factor of 1000"}),
        ("swapped xy", {"x": "x and y are swapped", "y": "x and y are swapped"}),
        ("half pixel", {"row": "half a pixel", "col": "half a pixel"}),
        ("y down", {"row": "rows run downwards"}),
        ("mm", {"row": "still in mm", "col": "still in mm"}),
        ("swapped rc", {"row": "row and column are swapped", "col": "row and column are swapped"}),
    ],
)
def test_ortho_cell_hints(terrain, mistake, words):
    right = _ortho_cell_answers(terrain)
    answers = _ortho_cell_answers(terrain, mistake)
    report = check_exercise_ortho_cell(answers)
    for q in report.points:
        if q.point in words:
            assert abs(answers[q.point] - right[q.point]) > 5 * {"row": 0.005, "col": 0.005}.get(q.point, 0.001)
            assert q.status == "wrong" and words[q.point] in q.message, (mistake, q.point, q.message)
        else:  # upstream answers are right; downstream ones follow from the mistake and say so
            assert q.status == "correct" or "follows from your" in q.message, (mistake, q.point, q.message)


def test_ortho_cell_invalid_and_partial(terrain):
    right = _ortho_cell_answers(terrain)
    report = check_exercise_ortho_cell({"X": right["X"], "Y": "abc", "Z": (1.0, 2.0), "row": np.nan})
    assert report["X"].status == "correct"
    assert report["Y"].status == "invalid" and report["Z"].status == "invalid" and report["row"].status == "invalid"
    assert report["x"].status == "missing" and report.attempted
    assert check_exercise_ortho_cell([1, 2]).points[0].status == "invalid"


def test_ortho_cell_answer_is_never_printed(terrain):
    right = _ortho_cell_answers(terrain)
    for mistake in (None, "corner", "mean", "half pixel"):
        wrong = {k: v + 0.37 for k, v in _ortho_cell_answers(terrain, mistake).items()}
        text = repr(check_exercise_ortho_cell(wrong))
        for v in right.values():
            assert f"{v:.2f}" not in text and f"{v:.3f}" not in text
