"""``python -m photolib rectify --model homography|dlt``: rectification from ground control points.

The GCPs are made from the truth of the synthetic scene (photo 1 of data/scene.json over the course
terrain): image points spread over the frame, their ground points on the DEM (monoplotting with the
true orientation) and their exact image coordinates. The command's GeoTIFF must hold exactly what
photolib.rectify_with_homography / rectify_with_dlt return for the same GCPs. The last test uses the
real NGI photo 0182 with tie points (data/ngi_ties.json, intersected with NGI's orientation) as GCPs.
"""

import json
import subprocess
import sys

import numpy as np
import pytest
import tifffile
from cli_run import run

from photolib import (
    collinearity,
    dlt_resection,
    load_project,
    monoplot_robust,
    projective_transformation,
    read_dem,
    read_geotiff,
    read_image,
    rectify_object_space,
    rectify_with_dlt,
    rectify_with_homography,
)
from photolib.cli.gcps import read_gcp_csv
from photolib.rasterfile import read_world_file, write_image
from photolib.workbook.datasets import data_path
from photolib.workbook.ngi import GCPS_FILE, gcp_csv, stand_in_gcps
from photolib.workbook.scene import load_scene

SCENE_FILE = data_path("scene.json")
DEM_ASC = str(data_path("terrain_dem.asc"))
#: Image positions of the nine GCPs, mm (a 3 x 3 grid over the 200 mm frame).
GRID = np.array([[x, y] for y in (-70.0, 0.0, 70.0) for x in (-70.0, 0.0, 70.0)])


def _write_gcps(path, xy, ground, ids=None):
    ids = ids or [f"G{k + 1}" for k in range(len(xy))]
    lines = ["point,x,y,X,Y,Z"] + [f"{p},{a:.10f},{b:.10f},{X:.6f},{Y:.6f},{Z:.6f}" for p, (a, b), (X, Y, Z) in
                                   zip(ids, xy, ground)]  # fmt: skip
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """Photo 1 of the scene, its image as PNG, and a CSV of nine GCPs on the terrain."""
    s = load_scene("1", cache=False)
    folder = tmp_path_factory.mktemp("gcps")
    image = folder / "photo1.png"
    write_image(image, s.image)
    ground = monoplot_robust(s.photo, s.dem, GRID).ground
    gcps = _write_gcps(folder / "gcps.csv", collinearity(s.photo, ground), ground)
    return s, image, gcps


def _rectify(image, gcps, *rest, project=SCENE_FILE):
    return ["rectify", project, "--photo", "1", "--image", image, "--gcps", gcps, *rest]


def _project(tmp_path, change, name="p"):
    """data/scene.json as ``change(doc)`` leaves it, in ``tmp_path``."""
    doc = json.loads(SCENE_FILE.read_text())
    change(doc)
    (tmp_path / f"{name}.json").write_text(json.dumps(doc))
    return tmp_path / f"{name}.json"


def test_homography_writes_the_library_result(scene, tmp_path):
    s, image, gcps = scene
    out, mask = tmp_path / "h.tif", tmp_path / "h_mask.tif"
    code, text, err = run(_rectify(image, gcps, "--model", "homography", "--out", out, "--mask", mask))
    assert code == 0 and err == ""
    ids, xy, ground = read_gcp_csv(gcps)
    t = projective_transformation(xy, ground, ids=ids)
    ref = rectify_with_homography(s.image, t, s.sensor)
    back = read_geotiff(out)
    assert np.array_equal(back.data, ref.image) and back.nodata == 0
    assert back.georef.bounds == ref.georef.bounds and back.georef.cell_size == ref.gsd
    assert np.array_equal(read_geotiff(mask).data, ref.codes)
    A, _, _, E, C, F = read_world_file(tmp_path / "h.tfw")
    assert pytest.approx((ref.gsd, ref.gsd, *ref.georef.xy_of(0, 0))) == (A, -E, C, F)
    v = np.hypot(*t.residuals.T)
    report, wrote = text.strip().split("\n")
    assert report == (
        f"homography fitted to 9 GCPs of photo 1 (redundancy 10): RMS residual {t.rms:.4g} m, largest "
        f"{v.max():.4g} m at GCP {ids[int(np.argmax(v))]}; the GCPs' heights scatter {t.plane_rms:.3g} m RMS "
        "about their plane"
    )
    assert wrote == f"wrote {out} and h.tfw: {ref.summary()}"


def test_dlt_writes_the_library_result_on_a_plane(scene, tmp_path):
    s, image, gcps = scene
    ids, xy, ground = read_gcp_csv(gcps)
    dlt = dlt_resection(xy, ground, ids=ids, name="1")
    nearest = ("--resampling", "nearest")
    code, text, err = run(
        _rectify(image, gcps, "--model", "dlt", "--height", 150, *nearest, "--out", tmp_path / "d.tif")
    )
    assert code == 0 and err == ""
    ref = rectify_with_dlt(s.image, dlt, s.sensor, 150.0, resampling="nearest")
    assert np.array_equal(read_geotiff(tmp_path / "d.tif").data, ref.image)
    assert text.startswith("dlt fitted to 9 GCPs of photo 1 (redundancy 7): RMS residual ")
    assert " mm, largest " in text and "; plane Z = 150 m\n" in text
    code, text, _ = run(_rectify(image, gcps, "--model", "dlt", "--dem", DEM_ASC, "--out", tmp_path / "m.tif"))
    mean = read_dem(DEM_ASC).mean_height
    assert code == 0 and f"plane Z = {mean:g} m" in text
    assert np.array_equal(read_geotiff(tmp_path / "m.tif").data, rectify_with_dlt(s.image, dlt, s.sensor, mean).image)


def test_gcps_from_the_project_file_of_an_unoriented_photo(scene, tmp_path):
    s, image, gcps = scene
    ids, xy, ground = read_gcp_csv(gcps)

    def change(doc):
        doc["photos"]["1"] = {"camera": "small"}  # no orientation: the GCPs replace it
        doc["control"] = {p: list(g) for p, g in zip(ids, ground.tolist())} | {"Q": [1000.0, 900.0, 200.0]}
        doc["points"] = {p: {"1": list(c)} for p, c in zip(ids, xy.tolist())} | {"Q": {"2": [1.0, 2.0]}}

    project = _project(tmp_path, change)
    code, text, err = run(
        [
            "rectify",
            project,
            "--photo",
            "1",
            "--image",
            image,
            "--model",
            "dlt",
            "--height",
            150,
            "--out",
            tmp_path / "p.tif",
        ]
    )
    assert code == 0 and err == "" and "fitted to 9 GCPs" in text  # Q is not measured on photo 1: left out
    ref = rectify_with_dlt(s.image, dlt_resection(xy, ground, ids=ids), s.sensor, 150.0)
    assert np.array_equal(read_geotiff(tmp_path / "p.tif").data, ref.image)


def test_default_model_is_unchanged(scene, tmp_path):
    s, image, _ = scene
    args = ["rectify", SCENE_FILE, "--photo", "1", "--image", image, "--height", 150, "--gsd", 6]
    assert run([*args, "--out", tmp_path / "a.tif"])[0] == 0
    code, text, _ = run([*args, "--model", "collinearity", "--out", tmp_path / "b.tif"])
    assert code == 0 and text.startswith("wrote ") and "fitted" not in text
    assert (tmp_path / "a.tif").read_bytes() == (tmp_path / "b.tif").read_bytes()
    ref = rectify_object_space(s.photo, s.sensor, s.image, height=150.0, gsd=6.0)
    assert np.array_equal(read_geotiff(tmp_path / "a.tif").data, ref.image)


def test_the_project_crs_goes_into_the_geotiff(scene, tmp_path):
    _, image, gcps = scene
    project = _project(tmp_path, lambda d: d.update(crs="EPSG:32639"))
    code, _, _ = run(
        _rectify(image, gcps, "--model", "homography", "--gsd", 20, "--out", tmp_path / "r.tif", project=project)
    )
    assert code == 0
    with tifffile.TiffFile(tmp_path / "r.tif") as tif:
        keys = tif.pages[0].tags[34735].value
    assert 3072 in keys[4::4] and keys[4 + 4 * list(keys[4::4]).index(3072) + 3] == 32639


def _unusable(scene, tmp_path):
    s, image, gcps = scene
    ids, xy, ground = read_gcp_csv(gcps)
    three, five = (_write_gcps(tmp_path / f"n{n}.csv", xy[:n], ground[:n]) for n in (3, 5))
    line = np.array([[X, 0.5 * X + 400.0, 0.1 * X + 100.0] for X in (600.0, 800.0, 1000.0, 1200.0, 1400.0, 1500.0)])
    on_a_line = _write_gcps(tmp_path / "line.csv", collinearity(s.photo, line), line)
    bent = monoplot_robust(s.photo, s.dem, [[x, 0.5 * x] for x in (-80.0, -40.0, 0.0, 40.0, 80.0, 60.0)]).ground
    weak = _write_gcps(tmp_path / "weak.csv", collinearity(s.photo, bent), bent)  # on a line in the image only
    flat = np.column_stack([ground[:, :2], np.full(9, 150.0)])
    coplanar = _write_gcps(tmp_path / "flat.csv", collinearity(s.photo, flat), flat)
    unmeasured = _project(
        tmp_path, lambda d: d.update(control={"A": [1000.0, 900.0, 200.0]}, points={"A": {"2": [1, 2]}})
    )

    def measured(doc):  # 5 of 9 control points measured on photo 1, the others only on photo 2
        doc["control"] = {p: list(g) for p, g in zip(ids, ground.tolist())}
        doc["points"] = {p: {"1" if k < 5 else "2": list(c)} for k, (p, c) in enumerate(zip(ids, xy.tolist()))}

    partly = _project(tmp_path, measured, "partly")
    csv_as_tif = tmp_path / "g.tif"
    csv_as_tif.write_text(gcps.read_text())
    out = ("--out", tmp_path / "r.tif")
    return [
        (
            _rectify(image, three, "--model", "homography", *out),
            "--model homography needs at least 4 GCPs, got 3 on photo '1'",
        ),
        (_rectify(image, five, "--model", "dlt", "--height", 150, *out), "--model dlt needs at least 6 GCPs, got 5"),
        (
            _rectify(image, on_a_line, "--model", "homography", *out),
            "--model homography, 6 GCPs of photo '1': the GCPs do",
        ),
        (_rectify(image, on_a_line, "--model", "dlt", "--height", 150, *out), "the GCPs are collinear"),
        (_rectify(image, weak, "--model", "homography", *out), "maps part of the photo beyond the horizon"),
        (_rectify(image, coplanar, "--model", "dlt", "--height", 150, *out), "the GCPs are coplanar"),
        (
            ["rectify", unmeasured, "--photo", "1", "--image", image, "--model", "homography", *out],
            "no control points observed on photo '1' (1 'control' entries)",
        ),
        (
            ["rectify", partly, "--photo", "1", "--image", image, "--model", "dlt", "--height", 150, *out],
            "needs at least 6 GCPs, got 5 on photo '1' (the other 4 'control' points of",
        ),
        (_rectify(image, gcps, "--height", 150, *out), "--gcps applies to --model homography and dlt only"),
        (_rectify(image, gcps, "--model", "homography", "--height", 150, *out), "--height and --dem do not apply"),
        (_rectify(image, gcps, "--model", "dlt", *out), "give --height Z (m) or --dem DEM"),
        (_rectify(image, csv_as_tif, "--model", "homography", "--out", csv_as_tif), "--out is the same file as --gcps"),
        (_rectify(image, gcps, "--model", "homography", "--max-cells", 1000, *out), "more than --max-cells 1e+03"),
    ]


def test_unusable_input_exits_2_with_its_message(scene, tmp_path):
    for argv, message in _unusable(scene, tmp_path):
        code, out, err = run(argv)
        assert code == 2, (argv, err)
        assert out == "" and message in err, (message, err)
        assert err.startswith("error: ") and "Traceback" not in err and len(err.strip().splitlines()) <= 2
        assert not (tmp_path / "r.tif").exists()


def test_help_mentions_the_models():
    code, text, _ = run(["rectify", "--help"])
    assert code == 0
    for words in ("--model {collinearity,homography,dlt}", "exercise 5.3", ">= 4 GCPs", ">= 6 GCPs", "--gcps CSV"):
        assert words in text, words


def test_real_process(scene, tmp_path):
    _, image, gcps = scene
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "photolib",
            *map(str, _rectify(image, gcps, "--model", "homography", "--out", tmp_path / "r.tif")),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0 and p.stderr == "" and p.stdout.startswith("homography fitted to 9 GCPs of photo 1")


def test_ngi_photo_with_tie_points_as_gcps(tmp_path):
    """Real photo 0182: twelve tie points spread over it (ground from NGI's orientation) fix the DLT to 0.1 px."""
    gcps = data_path(GCPS_FILE)
    assert gcps.read_text(encoding="utf-8") == gcp_csv(*stand_in_gcps("0182")), "run scripts/make_ngi_gcps.py"
    project = load_project(data_path("ngi.json"))
    image = data_path("ngi/3324c_2015_1004_05_0182_RGB.tif")
    argv = ["rectify", data_path("ngi.json"), "--photo", "0182", "--image", image, "--gcps", gcps, "--model", "dlt"]
    code, text, err = run([*argv, "--height", 411, "--gsd", 24, "--out", tmp_path / "d.tif"])
    assert code == 0 and err == "" and text.startswith("dlt fitted to 12 GCPs of photo 0182 (redundancy 13)")
    rms = float(text.split("RMS residual ")[1].split(" mm")[0])
    assert rms < 0.144 / 5  # a fifth of a pixel
    back = read_geotiff(tmp_path / "d.tif")
    assert back.georef.crs is not None and "+proj=tmerc" in back.georef.crs.name
    ids, xy, g = read_gcp_csv(gcps)
    ref = rectify_with_dlt(read_image(image), dlt_resection(xy, g, ids=ids), project.sensor("0182"), 411.0, gsd=24.0)
    assert np.array_equal(back.data, ref.image)


def test_the_readme_rectify_example_runs(tmp_path):
    readme = (data_path("ngi.json").parent.parent / "README.md").read_text(encoding="utf-8")
    lines = [s.strip() for s in readme.splitlines() if s.strip().startswith("python -m photolib rectify data/")]
    assert len(lines) == 3, lines  # the orientation, and the DLT and the homography fitted to the GCPs
    for line in lines:
        argv = line.split()[3:]
        argv[argv.index("--out") + 1] = str(tmp_path / "r.tif")
        code, text, err = run([a if not a.startswith("data/") else data_path(a[5:]) for a in argv])
        assert code == 0 and err == "", (line, err)
        assert text.splitlines()[-1].startswith(f"wrote {tmp_path / 'r.tif'} and r.tfw: "), (line, text)
