"""The holes a hostile-user campaign found in the command line (release 19), one regression test each:
match and mosaic overwriting their inputs, a non-atomic match, read-only targets replaced, mosaic
without a grid-size refusal, world files half committed, rectify --model writing nonsense with
confidence, geographic CRSs written as projected ones, and unclear messages.

Small data: photos 1 and 2 of the synthetic scene (400 x 400 px); the NGI photo 0182 only where the
real photo is the point (rectify --model on it refuses before the rectification is computed).
"""

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from cli_run import run

import photolib.cli.match as cli_match
import photolib.cli.mosaic as cli_mosaic
import photolib.cli.raster as cli_raster
from photolib import collinearity, load_project
from photolib.rasterfile import write_image
from photolib.workbook.datasets import data_path
from photolib.workbook.scene import load_scene

NGI = data_path("ngi.json")
NGI_DEM = data_path("ngi/dem.tif")
NGI_IMAGE = data_path("ngi/3324c_2015_1004_05_0182_RGB.tif")
NGI_GCPS = data_path("ngi_gcps_0182.csv")


def plain_error(code, err, message=""):
    assert code == 2, err
    assert err.startswith("error: ") and "Traceback" not in err, err
    assert len(err.strip().splitlines()) <= 2 and message in err, err


def snapshot(d):
    return {p.name: (None if p.is_dir() else p.read_bytes()) for p in sorted(d.iterdir())}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("scene")
    for pid in ("1", "2"):
        write_image(d / f"photo_{pid}.tif", load_scene(pid, cache=False).image)
    (d / "scene.json").write_text(data_path("scene.json").read_text())
    (d / "dem.tif").write_bytes(data_path("terrain_dem.tif").read_bytes())
    return d


@pytest.fixture
def d(inputs, tmp_path):
    for p in inputs.iterdir():
        (tmp_path / p.name).write_bytes(p.read_bytes())
    return tmp_path


def mosaic(d, *rest):
    return ["mosaic", d / "scene.json", "--images", d, "--photos", "1", "2", "--dem", d / "dem.tif", *rest]


def match(d, *rest):
    return ["match", d / "scene.json", "--images", d, "--photos", "1", "2", "--upsampling", "1", *rest]


def ortho(d, *rest):
    return ["ortho", d / "scene.json", "--photo", "1", "--image", d / "photo_1.tif", "--dem", d / "dem.tif", *rest]


def rectify(d, *rest):
    return ["rectify", d / "scene.json", "--photo", "1", "--image", d / "photo_1.tif", "--height", "150", *rest]


# --------------------------------------------------------------------------- inputs never overwritten


@pytest.mark.parametrize(
    "command, out, message",
    [
        (mosaic, "dem.tif", "--out is the same file as --dem"),
        (mosaic, "photo_2.tif", "--out is the same file as the image of photo '2'"),
        (mosaic, "link.tif", "--out is the same file as --dem"),
        (match, "scene.json", "--out is the same file as the project file"),
        (match, "photo_1.tif", "--out is the same file as the image of photo '1'"),
        (match, "link.json", "--out is the same file as the project file"),
    ],
)
def test_match_and_mosaic_refuse_to_overwrite_an_input(d, command, out, message):
    os.symlink(d / "dem.tif", d / "link.tif")
    os.symlink(d / "scene.json", d / "link.json")
    before = snapshot(d)
    code, text, err = run(command(d, "--out", d / out))
    plain_error(code, err, message)
    assert text == "" and snapshot(d) == before


def test_mosaic_refuses_one_file_for_its_mosaic_and_its_source_map(d):
    code, _, err = run(mosaic(d, "--gsd", 25, "--out", d / "m.tif", "--source", d / "m.tif"))
    plain_error(code, err, "--source and --out are the same file")
    assert not (d / "m.tif").exists()


# --------------------------------------------------------------------------- atomic outputs


LIMITED = """
import resource, sys
from photolib.cli import main
resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
sys.exit(main(sys.argv[1:]))
"""


def test_match_under_a_file_size_limit_leaves_the_earlier_ties_file(d):
    """``ulimit -f``: the new file cannot be written whole; the earlier one stays valid JSON, byte for byte."""
    earlier = d / "t.json"
    earlier.write_text(json.dumps({"earlier": list(range(2000))}))
    before = earlier.read_bytes()
    argv = [str(a) for a in match(d, "--out", earlier)]
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    p = subprocess.run([sys.executable, "-c", LIMITED, *argv], capture_output=True, text=True, timeout=300, env=env)
    plain_error(p.returncode, p.stderr, "cannot write the tie points")
    assert earlier.read_bytes() == before and "File too large" in p.stderr
    assert sorted(x.name for x in d.iterdir() if x.name.startswith(".")) == []


#: The library call that does each command's work.
WORK = {"mosaic": (cli_mosaic, "mosaic"), "match": (cli_match, "find_tie_points")}
WORK |= {"ortho": (cli_raster, "orthophoto"), "rectify": (cli_raster, "rectify_object_space")}


def no_work(monkeypatch, command):
    """Make the command's work fail loudly: a refusal must come before it."""

    def work(*args, **kwargs):
        raise AssertionError("the work started")

    monkeypatch.setattr(*WORK[command.__name__], work)


@pytest.mark.parametrize("command", [mosaic, match, ortho, rectify])
def test_a_read_only_output_is_refused_before_any_work(d, command, monkeypatch):
    no_work(monkeypatch, command)
    target = d / ("t.json" if command is match else "o.tif")
    target.write_text("earlier")
    os.chmod(target, 0o444)
    before = snapshot(d)
    code, _, err = run(
        command(d, "--gsd", 25, "--out", target) if command is not match else command(d, "--out", target)
    )
    plain_error(code, err, "it is read-only")
    assert snapshot(d) == before


def _directory_at_the_world_file_meanwhile(monkeypatch, module, name, world):
    """The library call ``module.name`` computes and writes its temporaries, then a directory appears at ``world``."""
    real = getattr(module, name)

    def meanwhile(*args, **kwargs):
        result = real(*args, **kwargs)
        os.mkdir(world)
        return result

    monkeypatch.setattr(module, name, meanwhile)


@pytest.mark.parametrize(
    "command, module, name",
    [
        (ortho, cli_raster, "orthophoto"),
        (rectify, cli_raster, "rectify_object_space"),
        (mosaic, cli_mosaic, "mosaic"),
    ],
)
def test_a_world_file_that_cannot_be_replaced_keeps_every_output(d, monkeypatch, command, module, name):
    """All outputs of a run are checked before any is moved: o.tif (and the mask or source map) stays as it was."""
    second = "--source" if command is mosaic else "--mask"
    for f in ("o.tif", "o.tfw", "s.tif", "s.tfw"):
        (d / f).write_text(f"earlier {f}")
    (d / "o.tfw").unlink()
    os.mkdir(d / "o.tfw")  # there before the run: refused before any work
    before = snapshot(d)
    argv = command(d, "--gsd", 25, "--out", d / "o.tif", second, d / "s.tif")
    with monkeypatch.context() as m:
        no_work(m, command)
        code, _, err = run(argv)
    plain_error(code, err, "cannot write the world file of --out")
    assert snapshot(d) == before
    os.rmdir(d / "o.tfw")
    _directory_at_the_world_file_meanwhile(monkeypatch, module, name, d / "s.tfw")
    os.remove(d / "s.tfw")
    before = snapshot(d)
    code, _, err = run(argv)
    plain_error(code, err, "it exists and is a directory")
    after = snapshot(d)
    assert after.pop("s.tfw") is None and "s.tfw" not in before
    assert after == before  # o.tif, o.tfw, s.tif: not replaced, and no temporaries left


# --------------------------------------------------------------------------- mosaic: the grid's size, an empty area


def test_mosaic_refuses_a_huge_grid_with_the_message_of_ortho(d):
    t = time.monotonic()
    code, _, err = run(mosaic(d, "--gsd", 0.01, "--out", d / "m.tif"))
    plain_error(code, err, "cells of 0.01 m")
    code2, _, err2 = run(ortho(d, "--gsd", 0.01, "--out", d / "o.tif"))
    plain_error(code2, err2, "cells of 0.01 m")
    shape = re.compile(
        r"error: the output grid would have \d+ x \d+ cells of 0\.01 m \(\S+ cells, about \S+ GB of pixels\), "
        r"more than --max-cells 1e\+09: give a larger --gsd or smaller --bounds \(or raise --max-cells\)\n"
    )
    assert shape.fullmatch(err) and shape.fullmatch(err2)
    code, _, err = run(mosaic(d, "--bounds", -1e9, -1e9, 1e9, 1e9, "--out", d / "m.tif"))
    plain_error(code, err, "more than --max-cells")
    code, _, err = run(mosaic(d, "--gsd", 25, "--max-cells", 100, "--out", d / "m.tif"))
    plain_error(code, err, "more than --max-cells 100")
    assert time.monotonic() - t < 30 and sorted(snapshot(d)) == ["dem.tif", "photo_1.tif", "photo_2.tif", "scene.json"]


def test_mosaic_of_an_area_no_photo_sees_exits_1(d):
    code, out, err = run(mosaic(d, "--gsd", 25, "--bounds", 50000, 50000, 51000, 51000, "--out", d / "m.tif"))
    assert code == 1 and out.startswith(f"wrote {d / 'm.tif'}")
    assert (
        err
        == f"{d / 'm.tif'}: every cell is nodata (no photo sees any cell): the area misses the photos or the DEM; check --bounds\n"
    )


@pytest.mark.parametrize(
    "command, option",
    [(mosaic, "--gsd"), (ortho, "--gsd"), (rectify, "--gsd"), (mosaic, "--tolerance"), (ortho, "--tolerance")],
)
def test_an_enormous_cell_size_or_tolerance_is_a_plain_usage_error(d, command, option):
    argv = command(d, "--out", d / "o.tif", *(["--gsd", 25] if option != "--gsd" else []), option, "1e308")
    code, out, err = run(argv)
    assert code == 2 and out == "" and "OverflowError" not in err, err
    assert f"argument {option}: value must be at most" in err and len(err.splitlines()) == 2


# --------------------------------------------------------------------------- rectify --model plausibility


def _gcp_rows(path=NGI_GCPS):
    lines = path.read_text().splitlines()
    return [line.split(",") for line in lines[1:]]


def _write(path, rows):
    path.write_text("point,x,y,X,Y,Z\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    return path


def _rectify_ngi(tmp_path, model, gcps, *rest):
    plane = ["--dem", NGI_DEM] if model == "dlt" and "--height" not in rest else []
    argv = ["rectify", NGI, "--photo", "0182", "--image", NGI_IMAGE, "--model", model, "--gcps", gcps, *plane, *rest]
    return run([*argv, "--out", tmp_path / "r.tif"])


@pytest.mark.parametrize("model", ["dlt", "homography"])
def test_gcps_in_pixels_instead_of_mm_are_refused(tmp_path, model):
    rows = [[p, float(x) / 0.144 + 319.5, 575.5 - float(y) / 0.144, X, Y, Z] for p, x, y, X, Y, Z in _gcp_rows()]
    code, out, err = _rectify_ngi(tmp_path, model, _write(tmp_path / "px.csv", rows))
    plain_error(code, err, "12 of 12 GCPs lie outside photo '0182'")
    assert "format is +-46.08 x +-82.94 mm" in err and "pixel column c, row r is x = (c + 0.5 - 320) 0.144" in err
    assert out == "" and not (tmp_path / "r.tif").exists()


@pytest.mark.parametrize("model", ["dlt", "homography"])
@pytest.mark.parametrize("mistake", ["X and Y swapped", "x flipped"])
def test_a_mirrored_fit_is_refused(tmp_path, model, mistake):
    if mistake == "X and Y swapped":
        rows = [[p, x, y, Y, X, Z] for p, x, y, X, Y, Z in _gcp_rows()]
    else:
        rows = [[p, -float(x), y, X, Y, Z] for p, x, y, X, Y, Z in _gcp_rows()]
    code, out, err = _rectify_ngi(tmp_path, model, _write(tmp_path / "m.csv", rows))
    plain_error(code, err, f"--model {model} fitted to the GCPs of {tmp_path / 'm.csv'} mirrors the photo")
    assert "X and Y are swapped" in err and out == "" and not (tmp_path / "r.tif").exists()


@pytest.mark.parametrize("height", ["9000", "5262.2"])
def test_a_dlt_plane_at_or_above_the_projection_centre_is_refused(tmp_path, height):
    code, out, err = _rectify_ngi(tmp_path, "dlt", NGI_GCPS, "--height", height)
    plain_error(code, err, f"--height {height} m is at or above the camera")
    assert "projection centre at Z = 5262.1" in err and out == "" and not (tmp_path / "r.tif").exists()


def test_the_real_gcps_still_rectify(tmp_path):
    code, out, err = _rectify_ngi(tmp_path, "homography", NGI_GCPS, "--gsd", "48")
    assert code == 0 and err == "" and "homography fitted to 12 GCPs" in out


# --------------------------------------------------------------------------- the ground CRS


@pytest.mark.parametrize("command", [ortho, rectify, mosaic])
def test_a_geographic_crs_is_refused(d, command):
    doc = json.loads((d / "scene.json").read_text())
    doc["crs"] = "EPSG:4326"
    (d / "scene.json").write_text(json.dumps(doc))
    code, _, err = run(command(d, "--gsd", 25, "--out", d / "o.tif"))
    plain_error(code, err, "crs EPSG:4326 (WGS 84) is a geographic CRS, latitude and longitude in degrees")
    assert not (d / "o.tif").exists()


def test_mosaic_and_monoplot_refuse_a_dem_in_another_crs_as_ortho_does(tmp_path):
    doc = json.loads(NGI.read_text())
    doc["crs"] = "EPSG:32735"
    for p in doc["photos"].values():
        p["image"] = str(data_path("ngi.json").parent / p["image"])
    project = tmp_path / "p.json"
    project.write_text(json.dumps(doc))
    code, _, err = run(["mosaic", project, "--dem", NGI_DEM, "--out", tmp_path / "m.tif", "--gsd", 48])
    code2, _, err2 = run(["ortho", project, "--photo", "0182", "--image", NGI_IMAGE, "--dem", NGI_DEM]
                         + ["--out", tmp_path / "o.tif", "--gsd", 48])  # fmt: skip
    points = tmp_path / "p.csv"
    points.write_text("point,x,y\na,0.0,0.0\n")
    code3, _, err3 = run(["monoplot", project, "--photo", "0182", "--dem", NGI_DEM, "--points", points])
    plain_error(code, err, "the DEM is in Lo25 WGS84 + EGM2008 height but")
    assert err == err2 == err3 and "says \"crs\": 'EPSG:32735'" in err and not list(tmp_path.glob("*.tif"))


# --------------------------------------------------------------------------- messages


@pytest.mark.parametrize("command", [match, mosaic])
def test_a_photo_named_twice_is_refused(d, command):
    argv = [str(a) for a in command(d, "--out", d / "o.tif")]
    k = argv.index("--photos")
    argv[k + 1 : k + 3] = ["1", "1"]
    code, _, err = run(argv)
    plain_error(code, err, "--photos names photo '1' 2 times: give each photo once")


def test_match_needs_two_photos(d):
    argv = [str(a) for a in match(d, "--out", d / "t.json")]
    argv.remove("2")
    code, _, err = run(argv)
    plain_error(code, err, "match needs at least 2 photos, got 1 (--photos 1)")


def test_mosaic_of_grey_and_rgb_images_says_which_is_which(d):
    grey = load_scene("2", cache=False).image
    write_image(d / "photo_2.tif", np.repeat(grey[..., None], 3, axis=2))
    code, _, err = run(mosaic(d, "--gsd", 25, "--out", d / "m.tif"))
    plain_error(code, err, "the image of photo '2' is RGB (3 bands), uint8, that of photo '1' grey, uint8")


# --------------------------------------------------------------------------- the ground CRS in the library


@pytest.mark.parametrize(
    "code, message",
    [
        (4326, "(WGS 84) is a geographic CRS, latitude and longitude in degrees"),
        (4258, "(ETRS89) is a geographic CRS"),
        (4978, "is a geocentric CRS, not a projected CRS in metres"),
        (7415, 'is a compound CRS, not a projected CRS in metres: give its horizontal part, "EPSG:28992"'),
        (2229, "measures in US survey foot, but photolib's ground coordinates are metres"),
        (1, "is not a CRS that PROJ knows"),
    ],
)
def test_an_epsg_code_that_is_not_a_projected_crs_in_metres_is_refused(code, message):
    from photolib import Georeference, InputError
    from photolib.crs import parse_crs
    from photolib.grid import epsg_from_crs

    for make in (
        lambda: parse_crs(f"EPSG:{code}"),
        lambda: Georeference(0.5, 0.5, 1.0, (1, 1), epsg=code),
        lambda: epsg_from_crs(f"EPSG:{code}"),
    ):
        with pytest.raises(InputError, match=re.escape(f"crs EPSG:{code} ")) as e:
            make()
        assert message in str(e.value)
    assert parse_crs("EPSG:2056").epsg == 2056 and Georeference(0.5, 0.5, 1.0, (1, 1), epsg=3857).epsg == 3857


def test_pyproj_is_imported_only_to_check_a_code():
    code = (
        "import sys, photolib, photolib.cli\n"
        "from photolib.crs import parse_crs\n"
        "parse_crs('EPSG:32735'); parse_crs('EPSG:4326') if False else None\n"
        "assert 'pyproj' not in sys.modules, 'imported early'\n"
        "parse_crs('EPSG:2056')\n"
        "assert 'pyproj' in sys.modules\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr


def test_without_pyproj_a_code_other_than_a_utm_zone_is_refused_with_a_clear_message(monkeypatch):
    from photolib import InputError, crs

    monkeypatch.setitem(sys.modules, "pyproj", None)  # import pyproj raises ImportError
    crs._epsg_problem.cache_clear()
    try:
        assert crs.parse_crs("EPSG:32735").epsg == 32735
        with pytest.raises(InputError, match="geographic CRS"):
            crs.parse_crs("EPSG:4326")
        with pytest.raises(InputError, match=r"crs EPSG:2056 cannot be checked: the package pyproj.* is not installed"):
            crs.parse_crs("EPSG:2056")
    finally:
        crs._epsg_problem.cache_clear()


def test_a_geotiff_that_says_its_degrees_are_a_projected_crs_is_refused(tmp_path):
    """What the earlier ortho wrote for "crs": "EPSG:4326": ProjectedCSTypeGeoKey 4326."""
    import tifffile

    from photolib import Georeference, read_geotiff
    from photolib.errors import PhotolibError
    from photolib.geotiff import geotiff_tags

    tags = geotiff_tags(Georeference(100.5, 299.5, 1.0, (4, 4), epsg=32639))
    tags = [t if t[0] != 34735 else (*t[:3], tuple(4326 if v == 32639 else v for v in t[3]), *t[4:]) for t in tags]
    path = tmp_path / "old.tif"
    tifffile.imwrite(path, np.zeros((4, 4), np.uint8), extratags=tags)
    with pytest.raises(PhotolibError, match=r"old\.tif.*crs EPSG:4326 \(WGS 84\) is a geographic CRS"):
        read_geotiff(path)


@pytest.mark.parametrize("command", ["match", "mosaic", "ortho", "rectify"])
def test_help_says_what_is_refused_and_the_exit_statuses(command):
    r = subprocess.run([sys.executable, "-m", "photolib", command, "--help"], capture_output=True, text=True)
    text = " ".join(r.stdout.split())
    assert r.returncode == 0 and "Exit status: 0 written; 1 written, but" in text
    assert "Refused (exit 2) before anything is computed or written" in text and "read-only file" in text
    assert "130/143 interrupted (nothing replaced)" in text
    if command != "match":
        assert "--max-cells" in text and "EPSG:4326 is degrees" in text


# --------------------------------------------------------------------------- interrupts


def _interrupt(argv, folder):
    """SIGINT to ``python -m photolib ARGV`` once its temporaries are in ``folder``: (exit status, stderr)."""
    p = subprocess.Popen([sys.executable, "-m", "photolib", *map(str, argv)], stderr=subprocess.PIPE, text=True)
    start = time.monotonic()
    while not any(x.name.startswith(".") for x in folder.iterdir()) and p.poll() is None:
        assert time.monotonic() - start < 120
        time.sleep(0.02)
    time.sleep(0.5)
    assert p.poll() is None, p.communicate()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    return p.returncode, err


def test_an_interrupted_mosaic_removes_its_temporaries_and_keeps_the_earlier_outputs(d):
    (d / "work").mkdir()
    for f in ("m.tif", "m.tfw", "s.tif", "s.tfw"):
        (d / f).write_text(f"earlier {f}")
    before = snapshot(d)
    argv = mosaic(d, "--gsd", 1, "--workdir", d / "work", "--out", d / "m.tif", "--source", d / "s.tif")
    code, err = _interrupt(argv, d)
    assert (code, err) == (130, "interrupted (SIGINT)\n")
    assert snapshot(d) == before and not list((d / "work").iterdir())


MATCHING = """
import sys
import photolib.cli.match as m
from photolib.cli import main
real = m.find_tie_points
def announced(*args, **kwargs):
    print("matching", flush=True)
    return real(*args, **kwargs)
m.find_tie_points = announced
sys.exit(main(sys.argv[1:]))
"""


def test_an_interrupted_match_keeps_the_earlier_ties_file(tmp_path):
    earlier = tmp_path / "t.json"
    earlier.write_text('{"earlier": true}')
    argv = ["match", NGI, "--photos", "0182", "0184", "--upsampling", "2", "--out", earlier]
    p = subprocess.Popen(
        [sys.executable, "-c", MATCHING, *map(str, argv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert p.stdout.readline() == "matching\n"
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert (p.returncode, err) == (130, "interrupted (SIGINT)\n")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["t.json"] and earlier.read_text() == '{"earlier": true}'


@pytest.mark.parametrize(
    "model, height, message",
    [
        # the plausibility layer refuses such a plane height first (|Z| <= 1e6 m), for every --model
        ("collinearity", "-1e7", "--height: -1e+07 m is not a terrain height (|Z| <= 1e+06 m expected)"),
        ("collinearity", "-1e308", "--height: -1e+308 m is not a terrain height"),
        ("dlt", "-1e12", "--height: -1e+12 m is not a terrain height"),
    ],
)
def test_a_plane_so_far_below_the_camera_that_the_default_cell_is_huge_is_refused(d, tmp_path, model, height, message):
    """The nominal GSD of a plane 1e308 m below the camera was written as 3.3e305 m cells, exit 1."""
    gcps = []
    if model == "dlt":
        ground = np.array([[700, 500, 100], [1500, 520, 250], [1480, 1200, 130], [720, 1180, 300], [1100, 850, 200]])
        ground = np.vstack([ground, [[900, 700, 160], [1300, 1000, 280]]])
        xy = collinearity(load_project(d / "scene.json").photo("1"), ground)
        lines = [f"g{k},{a},{b},{X},{Y},{Z}" for k, ((a, b), (X, Y, Z)) in enumerate(zip(xy, ground))]
        (tmp_path / "g.csv").write_text("point,x,y,X,Y,Z\n" + "\n".join(lines) + "\n")
        gcps = ["--model", "dlt", "--gcps", tmp_path / "g.csv"]
    argv = ["rectify", d / "scene.json", "--photo", "1", "--image", d / "photo_1.tif", *gcps, "--height", height]
    code, _, err = run([*argv, "--out", d / "r.tif"])
    plain_error(code, err, message)
    assert not (d / "r.tif").exists()
