"""``python -m photolib import``: the command as the README writes it, its summary and help, and its contract
(inputs never overwritten, atomic output, one plain line and exit 2 for whatever is wrong)."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from cli_run import run

from photolib.outputs import leftover_temporaries
from photolib.workbook.datasets import data_path

ROOT = Path(__file__).resolve().parents[1]
ODM = data_path("odm/PROVENANCE.md").parent


@pytest.fixture(scope="module")
def odm_copy(tmp_path_factory):
    folder = tmp_path_factory.mktemp("data") / "odm"
    shutil.copytree(ODM, folder)
    return folder


def test_the_readme_command_as_written(tmp_path):
    out = tmp_path / "odm.json"
    done = subprocess.run(
        [sys.executable, "-m", "photolib", "import", "data/odm", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0 and done.stderr == "", done.stderr
    doc = json.loads(out.read_text())
    assert doc["crs"] == "EPSG:32651" and len(doc["photos"]) == 4 and doc["source"]["kind"] == "odm"
    lines = done.stdout.splitlines()
    assert lines[0].startswith("source: data/odm (odm: an OpenDroneMap dataset folder")
    assert lines[1] == "4 photos, 1 camera(s), crs EPSG:32651"
    assert lines[-1] == f"wrote {out}: 4 photos, 0 tie points"


def test_a_relative_out_and_relative_images(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(["import", ODM, "--out", "odm.json"])
    assert code == 0 and err == ""
    image = json.loads((tmp_path / "odm.json").read_text())["photos"]["100_0005_0142"]["image"]
    assert (tmp_path / image).resolve() == (ODM / "images" / "100_0005_0142.tif").resolve()


def test_exif_says_rough_on_stdout_and_in_the_file(tmp_path):
    code, out, err = run(["import", ODM / "images", "--out", tmp_path / "rough.json"])
    assert code == 0 and err == ""
    assert "ROUGH orientation" in out and out.splitlines()[-1].endswith("(ROUGH orientation)")
    doc = json.loads((tmp_path / "rough.json").read_text())
    assert doc["source"] == {"kind": "exif", "path": str(ODM / "images"), "rough": True}


def test_the_reconstruction_file_of_an_odm_dataset_is_the_odm_import(tmp_path):
    code, out, err = run(["import", ODM / "opensfm" / "reconstruction.json", "--out", tmp_path / "o.json"])
    assert code == 0 and "(odm: " in out.splitlines()[0]


def test_orthority_files(tmp_path):
    ngi = data_path("ngi/dem.tif").parent
    code, out, err = run(
        ["import", ngi / "ngi_int_param.yaml", ngi / "camera_pos_ori.txt", "--out", tmp_path / "n.json"]
    )
    assert code == 0 and err == "" and "4 photos" in out


def test_help_explains_every_source_kind_and_the_conventions():
    code, out, err = run(["import", "--help"])
    assert code == 0
    for text in (
        "opensfm/reconstruction.json",
        "UTM-aligned",
        "topocentric",
        "cameras.txt, images.txt",
        "(0.5, 0.5)",
        "orthority",
        "ROUGH",
        "M = R3(kappa) R2(phi) R1(omega)",
        "diag(1, -1, -1)",
        '"units": {"image": "px"}',
        "--pixel-size",
        "13.2 mm / 5472 px",
    ):
        assert text in out, text
    code, out, _ = run(["--help"])
    assert "import" in out


def unusable(argv):
    code, out, err = run(argv)
    assert code == 2, (code, out, err)
    assert err.startswith("error: ") and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    return err


def test_bad_sources_are_one_line_naming_the_file(tmp_path):
    out = tmp_path / "o.json"
    assert "nope: no such file or folder" in unusable(["import", tmp_path / "nope", "--out", out])
    (tmp_path / "empty").mkdir()
    err = unusable(["import", tmp_path / "empty", "--out", out])
    assert f"{tmp_path / 'empty'}: none of the formats photolib imports" in err
    bad = tmp_path / "bad" / "reconstruction.json"
    bad.parent.mkdir()
    bad.write_text('[{"cameras": {}, "shots": ')
    assert f"{bad}: the OpenSfM reconstruction is not valid JSON" in unusable(["import", bad, "--out", out])
    bad.write_text('{"cameras": {}}')
    assert f"{bad}: an OpenSfM reconstruction.json is a list" in unusable(["import", bad, "--out", out])
    colmap = tmp_path / "colmap"
    colmap.mkdir()
    (colmap / "cameras.txt").write_text("1 THIN_PRISM_FISHEYE 800 600 1 2 3 4 5 6 7 8 9 10 11 12\n")
    (colmap / "images.txt").write_text("1 1 0 0 0 0 0 10 1 a.jpg\n\n")
    err = unusable(["import", colmap, "--out", out])
    assert f"{colmap / 'cameras.txt'}, line 1: unknown camera model 'THIN_PRISM_FISHEYE'" in err
    assert not out.exists()


def test_a_broken_shot_is_named(odm_copy, tmp_path):
    folder = tmp_path / "odm"
    shutil.copytree(odm_copy, folder)
    path = folder / "opensfm" / "reconstruction.json"
    doc = json.loads(path.read_text())
    doc[0]["shots"]["100_0005_0018"]["rotation"] = [1, 2]
    path.write_text(json.dumps(doc))
    err = unusable(["import", folder, "--out", tmp_path / "o.json"])
    assert f"{path}: shots['100_0005_0018'].rotation: expected 3 finite numbers, got [1, 2]" in err


def test_bad_options(tmp_path):
    out = tmp_path / "o.json"
    assert "is not a CRS pyproj can read" in unusable(["import", ODM, "--out", out, "--crs", "EPSG:99999"])
    assert "not a projected CRS" in unusable(["import", ODM, "--out", out, "--crs", "EPSG:4326"])
    code, _, err = run(["import", ODM, "--out", out, "--pixel-size", "-1"])
    assert code == 2 and "positive" in err
    assert "--images: no such folder" in unusable(["import", ODM, "--out", out, "--images", tmp_path / "none"])


def test_an_input_is_never_overwritten(odm_copy):
    target = odm_copy / "opensfm" / "reconstruction.json"
    before = target.read_bytes()
    err = unusable(["import", odm_copy, "--out", target])
    assert "refusing to overwrite an input" in err and target.read_bytes() == before
    photo = odm_copy / "images" / "100_0005_0018.tif"
    err = unusable(["import", odm_copy / "images", "--out", photo])
    assert "refusing to overwrite an input" in err


def test_out_that_cannot_be_written(tmp_path):
    readonly = tmp_path / "ro.json"
    readonly.write_text("{}")
    os.chmod(readonly, 0o444)
    assert "it is read-only" in unusable(["import", ODM, "--out", readonly])
    assert readonly.read_text() == "{}"
    assert "not a file" in unusable(["import", ODM, "--out", tmp_path])
    assert "does not exist" in unusable(["import", ODM, "--out", tmp_path / "no" / "o.json"])


def test_a_failed_run_leaves_the_old_output_and_no_temporary(tmp_path):
    out = tmp_path / "o.json"
    out.write_text("old")
    unusable(["import", ODM, "--out", out, "--crs", "EPSG:4326"])
    assert out.read_text() == "old" and not list(leftover_temporaries(tmp_path))
    code, _, _ = run(["import", ODM, "--out", out])
    assert code == 0 and json.loads(out.read_text())["crs"] == "EPSG:32651"
    assert not list(leftover_temporaries(tmp_path))
