"""Notebook 09's data: the cached NGI tie points (data/ngi_ties.json, scripts/make_ngi_ties.py) and its exercise."""

import importlib.util
import json

import numpy as np
import pytest
from test_exercise_real_photos_steps import real_photos_reference

from photolib import InputError, collinearity_intersection, read_dem
from photolib.tiepoints import intersect_tracks
from photolib.workbook.datasets import DATA_DIR, data_path
from photolib.workbook.exercises import REAL_PHOTOS_EXERCISE, check_exercise_real_photos
from photolib.workbook.ngi import TIES_FILE, load_ties, ngi_project

SCRIPT = DATA_DIR.parent / "scripts" / "make_ngi_ties.py"


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("make_ngi_ties", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cached():
    return load_ties()


def test_the_cache_holds_the_four_photos_at_upsampling_2(cached):
    assert cached.settings == {"upsampling": 2, "height": 400.0, "photos": ["0182", "0184", "0251", "0253"]}
    assert len(cached.pairs) == 6 and len(cached.ties.tracks) > 1000
    for (a, b), p in cached.pairs.items():
        assert p["inliers"] + len(cached.rejected[(a, b)]) == p["matches"]
    assert cached.pairs[("0182", "0184")]["inliers"] > 500


def test_the_cached_tracks_land_on_the_dem(cached):
    project = ngi_project()
    t = cached.ties.tracks[0]
    assert t.mm["0182"] == project.sensor("0182").pixel_to_photo(*t.pixel["0182"])
    r = intersect_tracks(project, cached.ties)
    g = r.ground[r.ok]
    dz = g[:, 2] - read_dem(data_path("ngi/dem.tif")).height(g[:, 0], g[:, 1])
    assert np.median(np.abs(dz)) < 5 and abs(np.median(dz)) < 2
    assert np.median(r.sigma0_px[r.ok]) < 0.2


def test_the_script_checks_its_file(script, tmp_path, capsys):
    out = tmp_path / "ties.json"
    quick = ["--photos", "0182", "0184", "--upsampling", "1", "--out", str(out)]
    assert script.main(quick) == 0
    doc = json.loads(out.read_text())
    assert list(doc["pairs"]) == ["0182-0184"] and len(doc["tracks"]) > 200
    assert script.main([*quick, "--check"]) == 0  # deterministic: the same bytes again
    out.write_text(out.read_text().replace('"inliers": ', '"inliers": 1'))
    assert script.main([*quick, "--check"]) == 1
    assert "differs from a fresh run" in capsys.readouterr().out


def test_the_data_file_is_the_scripts_default_output(script):
    assert data_path(TIES_FILE) == script.REPO / "data" / TIES_FILE  # `--check` without --out checks it


def test_load_ties_refuses_a_broken_file(tmp_path):
    bad = tmp_path / "t.json"
    bad.write_text("{}")
    with pytest.raises(InputError, match="cannot read the tie points"):
        load_ties(bad)


def test_the_exercise_accepts_the_answer_and_names_mistakes():
    ref = real_photos_reference()
    assert check_exercise_real_photos(ref).all_correct
    assert 150 < ref["Z"] < 170 and abs(ref["dZ"]) < 5  # the valley floor, on the DEM
    project = ngi_project()
    wrong = {}
    for pid, (row, col) in REAL_PHOTOS_EXERCISE["pixel"].items():
        s = project.sensor(pid)
        wrong[pid] = ((col - s.width_px / 2) * s.pixel_size, (s.height_px / 2 - row) * s.pixel_size)  # no half pixel
    g = collinearity_intersection([project.photo(p) for p in wrong], np.array([list(wrong.values())])).ground[0]
    report = check_exercise_real_photos({"X": g[0], "Y": g[1], "Z": g[2], "dZ": -ref["dZ"]})
    assert not report.all_correct
    assert "half pixel" in str(report) and "sign is reversed" in str(report["dZ"].message)
    assert check_exercise_real_photos([1, 2]).points[0].status == "invalid"
