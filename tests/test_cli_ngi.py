"""``python -m photolib match`` and ``mosaic`` on the NGI photos (data/ngi.json), and their contract.

The real runs use two photos (0182, 0184) with SIFT upsampling 1 and a 48 m mosaic cell, to stay fast.
"""

import io
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from photolib import InputError, load_project, read_dem, read_geotiff
from photolib.cli import main
from photolib.cli.match import photo_images
from photolib.mosaic import NO_PHOTO
from photolib.workbook.datasets import data_path

NGI = data_path("ngi.json")
IMAGES = data_path("ngi/dem.tif").parent
DEM = data_path("ngi/dem.tif")


def run(argv):
    out, err = io.StringIO(), io.StringIO()
    code = main([str(a) for a in argv], stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def ties(tmp_path_factory):
    path = tmp_path_factory.mktemp("match") / "ties.json"
    args = ["match", NGI, "--images", IMAGES, "--photos", "0182", "0184", "--height", "400", "--upsampling", "1"]
    return path, run([*args, "--out", path])


def test_match_writes_a_project_file_that_intersect_takes(ties):
    path, (code, out, err) = ties
    assert code == 0 and err == ""
    assert out.startswith("pair 0182-0184: ") and f"wrote {path}: " in out
    doc = json.loads(path.read_text())
    assert set(doc["photos"]) == {"0182", "0184"} and doc["crs"] == load_project(NGI).crs
    assert len(doc["points"]) > 200
    code, csv, err = run(["intersect", path])
    assert code == 0, err
    rows = csv.strip().split("\n")
    assert rows[0].startswith("point,X,Y,Z,") and len(rows) == len(doc["points"]) + 1
    XYZ = np.array([[float(v) for v in r.split(",")[1:4]] for r in rows[1:]])
    dz = XYZ[:, 2] - read_dem(DEM).height(XYZ[:, 0], XYZ[:, 1])
    assert abs(np.median(dz)) < 3 and np.median(np.abs(dz)) < 10  # on the independent DEM (24 m cells)


def test_match_finds_the_images_by_their_image_key(tmp_path):
    project = load_project(NGI)
    by_key = photo_images(project, str(NGI), ["0182", "0253"], None)
    by_folder = photo_images(project, str(NGI), ["0182", "0253"], str(IMAGES))
    assert by_key == by_folder
    assert by_key["0253"].name == "3324c_2015_1004_06_0253_RGB.tif"


def test_the_frame_number_must_name_exactly_one_file(tmp_path):
    project = load_project(NGI)
    shutil.copy(IMAGES / "3324c_2015_1004_05_0182_RGB.tif", tmp_path / "x_10182.tif")  # not 0182
    with pytest.raises(InputError, match="no image file"):
        photo_images(project, str(NGI), ["0182"], str(tmp_path))
    shutil.copy(tmp_path / "x_10182.tif", tmp_path / "a_0182.tif")
    assert photo_images(project, str(NGI), ["0182"], str(tmp_path))["0182"].name == "a_0182.tif"
    shutil.copy(tmp_path / "x_10182.tif", tmp_path / "b_0182.png")
    with pytest.raises(InputError, match="2 image files"):
        photo_images(project, str(NGI), ["0182"], str(tmp_path))


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--images", "/nonexistent"], "no such folder"),
        (["--photos", "0182", "9999"], "9999"),
        (["--out", "/nonexistent/t.json"], "does not exist"),
    ],
)
def test_match_refuses_unusable_input_with_exit_2(extra, message, tmp_path):
    argv = ["match", NGI, "--out", tmp_path / "t.json", *extra]
    code, out, err = run(argv)
    assert code == 2 and out == ""
    assert err.startswith("error: ") and message in err and "Traceback" not in err


def test_match_needs_an_image_key_or_images(tmp_path):
    doc = json.loads(NGI.read_text())
    del doc["photos"]["0184"]["image"]
    project = tmp_path / "p.json"
    project.write_text(json.dumps(doc))
    code, _, err = run(["match", project, "--photos", "0184", "0182", "--out", tmp_path / "t.json"])
    assert code == 2 and 'no key "image"' in err and "--images" in err


def test_help_explains_how_images_are_found():
    for command in ("match", "mosaic"):
        r = subprocess.run([sys.executable, "-m", "photolib", command, "--help"], capture_output=True, text=True)
        assert r.returncode == 0 and "--images DIR" in r.stdout and "frame" not in r.stderr
        assert '"image"' in r.stdout and "whole number" in r.stdout


def test_mosaic_writes_the_block(tmp_path):
    out, src = tmp_path / "mosaic.tif", tmp_path / "source.tif"
    code, text, err = run(
        ["mosaic", NGI, "--images", IMAGES, "--photos", "0182", "0184", "--dem", DEM, "--gsd", "48"]
        + ["--out", out, "--source", src]
    )
    assert code == 0 and err == ""
    assert text.startswith(f"wrote {out} and mosaic.tfw: ") and "0182 " in text and "none " in text
    m, s = read_geotiff(out), read_geotiff(src)
    assert m.data.shape[2] == 3 and m.georef == s.georef and m.georef.cell_size == 48.0
    assert "+proj=tmerc" in str(m.georef.crs) and "+lon_0=25" in str(m.georef.crs)  # the project's crs
    assert set(np.unique(s.data)) == {0, 1, NO_PHOTO}
    assert np.all(m.data[s.data == NO_PHOTO] == 0) and (tmp_path / "mosaic.tfw").is_file()


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--dem", "/nonexistent.tif", "--out", "{tmp}/m.tif"], "nonexistent"),
        (["--dem", DEM, "--out", "{tmp}/m.png"], "ending in .tif"),
        (["--dem", DEM, "--out", "{tmp}/m.tif", "--gsd", "-3"], "positive"),
        (["--dem", DEM, "--out", "{tmp}/m.tif", "--workdir", "/nonexistent"], "no such folder"),
    ],
)
def test_mosaic_refuses_unusable_input_with_exit_2(extra, message, tmp_path):
    argv = ["mosaic", NGI, *(str(a).replace("{tmp}", str(tmp_path)) for a in extra)]
    code, out, err = run(argv)
    assert code == 2 and out == "" and message in err and "Traceback" not in err


def test_ortho_of_a_real_photo_carries_the_project_crs(tmp_path):
    """The README's command: an NGI photo on the GDAL-written DEM, with the PROJ crs of ngi.json."""
    out = tmp_path / "o.tif"
    code, text, errors = run(
        [
            "ortho",
            str(data_path("ngi.json")),
            "--photo",
            "0182",
            "--image",
            str(data_path("ngi/3324c_2015_1004_05_0182_RGB.tif")),
            "--dem",
            str(data_path("ngi/dem.tif")),
            "--out",
            str(out),
            "--gsd",
            "24",
        ]
    )
    assert code == 0, errors
    raster = read_geotiff(out)
    assert raster.georef.crs is not None and raster.georef.crs == read_dem(data_path("ngi/dem.tif")).crs
    assert raster.georef.crs.to_proj().startswith("+proj=tmerc")
    assert 0.5 < raster.valid.mean() < 1.0
