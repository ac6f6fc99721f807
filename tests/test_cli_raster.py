import json
import subprocess
import sys

import numpy as np
import pytest
import tifffile
from cli_run import run

from photolib.cli import main
from photolib.dem import DEM
from photolib.demfile import read_dem, write_esri_ascii
from photolib.io import load_project
from photolib.ortho import orthophoto
from photolib.rasterfile import read_geotiff, read_world_file, write_image
from photolib.rectify import rectify_object_space
from photolib.workbook.datasets import data_path
from photolib.workbook.scene import load_scene

SCENE_FILE = data_path("scene.json")
DEM_ASC = str(data_path("terrain_dem.asc"))


@pytest.fixture(scope="module")
def shot(tmp_path_factory):
    """Photo 1 of data/scene.json written to a PNG, and the scene."""
    scene = load_scene("1", cache=False)
    path = tmp_path_factory.mktemp("img") / "photo1.png"
    write_image(path, scene.image)
    return path, scene


def _project(tmp_path, change, name="p"):
    doc = json.loads(SCENE_FILE.read_text())
    change(doc)
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(doc))
    return path


def _photo_1(command, project, image, *rest):
    """The arguments of ``command`` for photo 1 of ``project`` with ``image``, then ``rest``."""
    return [command, project, "--photo", "1", "--image", image, *rest]


def test_ortho_writes_the_library_result(shot, tmp_path):
    image, scene = shot
    out = tmp_path / "ortho.tif"
    code, text, err = run(
        _photo_1("ortho", SCENE_FILE, image, "--dem", DEM_ASC, "--out", out, "--mask", tmp_path / "mask.tif")
    )
    assert code == 0 and err == ""
    assert text.startswith(f"wrote {out} and ortho.tfw: ") and "valid" in text
    ref = orthophoto(scene.photo, scene.sensor, scene.image, scene.dem)
    back = read_geotiff(out)
    assert np.array_equal(back.data, ref.image) and back.nodata == 0
    assert back.georef.bounds == pytest.approx(ref.georef.bounds)
    A, _, _, E, C, F = read_world_file(tmp_path / "ortho.tfw")
    assert pytest.approx((ref.gsd, ref.gsd, *ref.georef.xy_of(0, 0))) == (A, -E, C, F)
    assert np.array_equal(read_geotiff(tmp_path / "mask.tif").data, ref.codes)


def test_rectify_at_a_height_or_the_dem_mean(shot, tmp_path):
    image, scene = shot
    nearest = ("--resampling", "nearest", "--out", tmp_path / "r.tif")
    code, _, err = run(_photo_1("rectify", SCENE_FILE, image, "--height", 150, "--gsd", 6, *nearest))
    assert code == 0 and err == ""
    ref = rectify_object_space(scene.photo, scene.sensor, scene.image, height=150.0, gsd=6.0, resampling="nearest")
    assert np.array_equal(read_geotiff(tmp_path / "r.tif").data, ref.image)
    bounds = ("--bounds", 900, 700, 1300, 1100)
    code, text, _ = run(_photo_1("rectify", SCENE_FILE, image, "--dem", DEM_ASC, "--out", tmp_path / "m.tif", *bounds))
    assert code == 0 and "cells of 4.731 m" in text  # nominal GSD at the DEM's mean height
    assert read_geotiff(tmp_path / "m.tif").georef.bounds == pytest.approx((900, 700, 1300, 1100), abs=4.8)


def test_crs_becomes_the_epsg_key(shot, tmp_path):
    image, _ = shot
    project = _project(tmp_path, lambda d: d.update(crs="EPSG:32639"))
    code, _, _ = run(_photo_1("rectify", project, image, "--height", 160, "--gsd", 20, "--out", tmp_path / "r.tif"))
    assert code == 0
    with tifffile.TiffFile(tmp_path / "r.tif") as tif:
        keys = tif.pages[0].tags[34735].value
    assert 3072 in keys[4::4] and keys[4 + 4 * list(keys[4::4]).index(3072) + 3] == 32639


def _unusable(tmp_path, shot):
    image, scene = shot
    wrong = tmp_path / "wrong.png"
    write_image(wrong, scene.image[:, :300])
    corrupt = tmp_path / "corrupt.tif"
    corrupt.write_bytes(b"II*\x00 not really a tiff")
    small = tmp_path / "small.asc"
    write_esri_ascii(
        DEM(read_dem(DEM_ASC).heights[100:150, 100:150], x_origin=400.0, y_origin=1500.0, cell_size=10.0), small
    )
    high = tmp_path / "high.asc"
    write_esri_ascii(DEM(np.full((50, 50), 1700.0), x_origin=800.0, y_origin=1200.0, cell_size=10.0), high)
    no_sensor = _project(tmp_path, lambda d: d["cameras"]["small"].pop("sensor"), "no_sensor")
    bad_sensor = _project(tmp_path, lambda d: d["cameras"]["small"]["sensor"].update(pixel_size=-0.5), "bad")
    horizon = _project(tmp_path, lambda d: d["photos"]["1"].update(phi=80.0), "horizon")
    ortho = ["ortho", SCENE_FILE, "--photo", "1", "--image", image, "--dem", DEM_ASC, "--out", tmp_path / "o.tif"]

    def with_(args, **kw):
        a = list(args)
        for k, v in kw.items():
            a[a.index(f"--{k}") + 1] = v
        return a

    return [
        (with_(ortho, image=wrong), "is 300 x 400 px (width x height) but camera 'small' has a 400 x 400 px sensor"),
        (with_(ortho, dem=small), "the DEM does not cover the photo's footprint"),
        (with_(ortho, dem=high), "at or above the camera"),
        (["ortho", horizon, *ortho[2:]], "sees the horizon"),
        (
            ["rectify", horizon, "--photo", "1", "--image", image, "--height", 160, "--out", tmp_path / "r.tif"],
            "horizon",
        ),
        (["ortho", no_sensor, *ortho[2:]], "camera 'small' of photo '1' has no \"sensor\" entry"),
        (["ortho", bad_sensor, *ortho[2:]], "sensor: pixel_size must be a positive number"),
        (with_(ortho, image=corrupt), "is not a readable TIFF file"),
        (with_(ortho, image=tmp_path / "missing.png"), "image file not found"),
        (with_(ortho, photo="9"), "no photo '9'"),
        (with_(ortho, out=tmp_path / "nowhere" / "o.tif"), "the folder"),
        (with_(ortho, out=tmp_path / "o.png"), "ending in .tif"),
        (
            ["rectify", SCENE_FILE, "--photo", "1", "--image", image, "--out", tmp_path / "r.tif"],
            "give --height Z (m) or --dem DEM",
        ),
        (
            ["rectify", SCENE_FILE, "--photo", "1", "--image", image, "--height", 2000, "--out", tmp_path / "r.tif"],
            "not below the camera",
        ),
    ]


def test_unusable_input_exits_2_with_a_plain_message(shot, tmp_path):
    for argv, message in _unusable(tmp_path, shot):
        code, out, err = run(argv)
        assert code == 2, (argv, err)
        assert out == "" and message in err, (message, err)
        assert err.startswith("error: ") and "Traceback" not in err and len(err.strip().splitlines()) <= 2


def test_argparse_checks(shot, capsys):
    image, _ = shot
    code = main(["ortho", str(SCENE_FILE), "--photo", "1", "--image", str(image), "--out", "o.tif"])
    assert code == 2 and "--dem" in capsys.readouterr().err
    code = main(
        [
            "ortho",
            str(SCENE_FILE),
            "--photo",
            "1",
            "--image",
            str(image),
            "--dem",
            DEM_ASC,
            "--gsd",
            "-1",
            "--out",
            "o.tif",
        ]
    )
    assert code == 2 and "positive" in capsys.readouterr().err
    assert main(["ortho", "--help"]) == 0
    text = capsys.readouterr().out
    for word in ("sensor", "pixel_size", "Keys", "world file", "hidden", "Exit status"):
        assert word in text


def test_real_process(shot, tmp_path):
    image, _ = shot
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "photolib",
            "ortho",
            str(SCENE_FILE),
            "--photo",
            "1-4k",
            "--image",
            str(image),
            "--dem",
            DEM_ASC,
            "--out",
            str(tmp_path / "o.tif"),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2 and p.stdout == "" and "Traceback" not in p.stderr
    assert "camera 'frame' has a 4000 x 4000 px sensor" in p.stderr
    assert load_project(SCENE_FILE).sensor("1-4k").shape == (4000, 4000)
