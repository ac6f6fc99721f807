import csv
import io
import json
import subprocess
import sys

import numpy as np
import pytest
from cli_run import run
from reference import intersect_lsq

from photolib.cli import main
from photolib.workbook.datasets import data_path

LECTURE = json.loads(data_path("lecture5.json").read_text())


def write(tmp_path, doc, name="p.json"):
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return str(p)


def rows(text):
    return list(csv.DictReader(io.StringIO(text)))


def _independent(point):
    doc = LECTURE
    cam = doc["cameras"]["cam"]
    c = (cam["x0"], cam["y0"], cam["f"])
    eos = []
    for pid in ("1", "2"):
        p = doc["photos"][pid]
        eos.append((*np.radians([p["omega"], p["phi"], p["kappa"]]), p["X0"], p["Y0"], p["Z0"]))
    xy = [doc["points"][point]["1"], doc["points"][point]["2"]]
    return intersect_lsq([c, c], eos, xy, [1300, 1200, 150])


@pytest.mark.parametrize(
    "method", [["--method", "collinearity"], [], ["--method", "dlt"], ["--method", "dlt", "--normalize"]]
)
def test_intersect_lecture_file(method):
    code, out, err = run(["intersect", str(data_path("lecture5.json")), *method])
    assert code == 0 and err == ""
    table = rows(out)
    assert list(table[0])[:4] == ["point", "X", "Y", "Z"]
    assert [r["point"] for r in table] == [str(i) for i in range(1, 9)]
    for r in table:
        ref = _independent(r["point"])
        tol = 5e-3 if "dlt" in method else 1.5e-4  # 4 decimals printed; DLT is algebraic least squares
        assert np.allclose([float(r[k]) for k in "XYZ"], ref, atol=tol)
    if "dlt" not in method:
        assert list(table[0])[4:8] == ["sigma_X", "sigma_Y", "sigma_Z", "sigma0"]
        assert table[0]["initial"] == "parallax"
    first = table[0]
    assert [round(float(first[k])) for k in "XYZ"] == [1260, 1410, 210]


def test_help_explains_columns_and_exit_codes(capsys):
    code = main(["intersect", "--help"])
    text = capsys.readouterr().out
    assert code == 0
    for word in ("sigma0", "suspect", "Exit status", "--normalize", "--method"):
        assert word in text


def _doc(**changes):
    doc = json.loads(json.dumps(LECTURE))
    for path, value in changes.items():
        *keys, last = path.split("/")
        d = doc
        for k in keys:
            d = d[k]
        if value is KeyError:
            del d[last]
        else:
            d[last] = value
    return doc


@pytest.mark.parametrize(
    "doc, message",
    [
        ("{not json", "not valid JSON"),
        (_doc(**{"photos/1/omega": "two"}), 'photos["1"].omega: expected a number'),
        (_doc(**{"photos/1/Z0": KeyError}), "missing required key 'Z0'"),
        (_doc(**{"cameras": KeyError}), "missing required key 'cameras'"),
        (_doc(**{"cameras/cam/f": 0}), "focal length must be positive"),
        (_doc(**{"photos/2/camera": "other"}), "unknown camera id"),
        (_doc(**{"points/1/3": [1.0, 2.0]}), "unknown photo id"),
        (_doc(**{"units/angles": "grad"}), "units.angles"),
        (_doc(**{"points/2/1": [1.0]}), "expected image coordinates [x, y]"),
        ('{"units": {"angles": "deg"}, "cameras": {"c": {"x0": 0, "y0": 0, "f": NaN}}, "photos": {}}', "finite"),
    ],
)
def test_unusable_files_exit_2_with_a_plain_message(tmp_path, doc, message):
    code, out, err = run(["intersect", write(tmp_path, doc)])
    assert code == 2
    assert out == ""
    assert message in err
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 2


def test_missing_file(tmp_path):
    code, _, err = run(["intersect", str(tmp_path / "nope.json")])
    assert code == 2 and "no such file" in err


def test_some_points_fail_exit_1_others_printed(tmp_path):
    doc = _doc(**{"points/3": {"1": [39.23207, 15.0054]}})  # point 3 seen in one photo only
    code, out, err = run(["intersect", write(tmp_path, doc)])
    assert code == 1
    assert [r["point"] for r in rows(out)] == ["1", "2", "4", "5", "6", "7", "8"]
    assert err.strip() == "point 3: seen in 1 oriented photo(s); intersection needs at least two"


def test_coinciding_photos_and_parallel_rays(tmp_path):
    doc = _doc(**{"photos/2/X0": 1114.0, "photos/2/Y0": 862.0, "photos/2/Z0": 1600.0})
    code, out, err = run(["intersect", write(tmp_path, doc)])
    assert code == 1 and rows(out) == []
    assert "same perspective centre" in err and err.count("\n") == 8
    code, out, err = run(["intersect", write(tmp_path, doc), "--method", "dlt"])
    assert code == 1 and "same perspective centre" in err


def test_radians_file_gives_the_same_answer(tmp_path):
    doc = _doc(**{"units/angles": "rad"})
    for p in doc["photos"].values():
        for k in ("omega", "phi", "kappa"):
            p[k] = float(np.radians(p[k]))
    a = rows(run(["intersect", write(tmp_path, doc)])[1])
    b = rows(run(["intersect", str(data_path("lecture5.json"))])[1])
    assert a == b


def test_unknown_keys_are_ignored(tmp_path):
    doc = _doc(**{"extra": {"anything": 1}, "cameras/cam/sensor": {"width_px": 100}})
    assert run(["intersect", write(tmp_path, doc)])[0] == 0


def test_real_process_no_traceback(tmp_path):
    bad = write(tmp_path, "[1, 2")
    p = subprocess.run([sys.executable, "-m", "photolib", "intersect", bad], capture_output=True, text=True)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.startswith("error: ") and "Traceback" not in p.stderr
    p = subprocess.run(
        [sys.executable, "-m", "photolib", "intersect", str(data_path("lecture5.json"))], capture_output=True, text=True
    )
    assert p.returncode == 0 and p.stdout.startswith("point,X,Y,Z,")


def test_blunder_named_in_csv(tmp_path):
    """A 4-photo point with one corrupted coordinate: the suspect column names it."""
    from photolib.collinearity import collinearity
    from photolib.io import parse_project

    doc = _doc()
    doc["photos"]["3"] = {"camera": "cam", "omega": -1, "phi": 1, "kappa": 3, "X0": 1100, "Y0": 1700, "Z0": 1610}
    doc["photos"]["4"] = {"camera": "cam", "omega": 1, "phi": -2, "kappa": 2, "X0": 1950, "Y0": 1720, "Z0": 1595}
    proj = parse_project(doc)
    truth = np.array([1400.0, 1300.0, 150.0])
    doc["points"] = {"9": {pid: collinearity(proj.photos[pid], truth).tolist() for pid in "1234"}}
    doc["points"]["9"]["3"][1] += 0.08
    code, out, _ = run(["intersect", write(tmp_path, doc)])
    r = rows(out)[0]
    assert code == 0 and r["suspect"] == "3:y" and r["redundancy"] == "5"


# --------------------------------------------------------------------------- monoplot

DEM_ASC = str(data_path("terrain_dem.asc"))
MONOPLOT = ["monoplot", str(data_path("lecture5.json"))]


def test_monoplot_project_observations_both_methods():
    from photolib.collinearity import collinearity
    from photolib.demfile import read_dem
    from photolib.workbook.datasets import load_lecture5

    photo = load_lecture5().photos["1"]
    dem = read_dem(DEM_ASC)
    results = {}
    for method in ("lecture", "robust"):
        code, out, err = run([*MONOPLOT, "--photo", "1", "--dem", DEM_ASC, "--method", method, "--tol", "1e-5"])
        assert code == 0 and err == ""
        table = rows(out)
        assert list(table[0]) == ["point", "X", "Y", "Z", "iterations", "converged", "method"]
        assert [r["point"] for r in table] == [str(i) for i in range(1, 9)]
        g = np.array([[float(r[k]) for k in "XYZ"] for r in table])
        # each point is on its ray and on the DEM (independent checks of the printed numbers)
        obs = np.array([LECTURE["points"][r["point"]]["1"] for r in table])
        assert np.allclose(collinearity(photo, g), obs, atol=2e-4)
        assert np.allclose(dem.height(g[:, 0], g[:, 1]), g[:, 2], atol=2e-3)
        results[method] = g
    assert np.allclose(results["lecture"], results["robust"], atol=2e-3)


def test_monoplot_points_csv_and_failures(tmp_path):
    csv_path = tmp_path / "pts.csv"
    csv_path.write_text("point,x,y\na,10.0,20.0\nfar,2000.0,0.0\n")  # 'far': a ray near the horizon
    for method in ("lecture", "robust"):
        code, out, err = run(
            [*MONOPLOT, "--photo", "2", "--dem", DEM_ASC, "--points", str(csv_path), "--method", method]
        )
        assert [r["point"] for r in rows(out)] == ["a"]
        assert code == 1 and err.startswith("point far: ") and "DEM" in err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--photo", "9", "--dem", DEM_ASC], "no photo '9'"),
        (["--photo", "1", "--dem", "missing.asc"], "not found"),
        (["--photo", "1"], "required"),
    ],
)
def test_monoplot_unusable_input(argv, message, capsys):
    code, out, err = run(["monoplot", str(data_path("lecture5.json")), *argv])
    err += capsys.readouterr().err  # argparse's own messages go to the process's stderr
    assert code == 2 and out == ""
    assert message in err and "Traceback" not in err


def test_monoplot_bad_points_csv(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("id,x,y\n1,2,3\n")
    code, _, err = run(
        ["monoplot", str(data_path("lecture5.json")), "--photo", "1", "--dem", DEM_ASC, "--points", str(bad)]
    )
    assert code == 2 and "point,x,y" in err
    bad.write_text("point,x,y\n1,abc,3\n")
    code, _, err = run(
        ["monoplot", str(data_path("lecture5.json")), "--photo", "1", "--dem", DEM_ASC, "--points", str(bad)]
    )
    assert code == 2 and "line 2" in err


def test_photos_without_orientation(tmp_path):
    """A photo given with only its camera (to be resected) is ignored by intersection, refused by monoplot."""
    doc = _doc(**{"photos/3": {"camera": "cam"}, "points/1/3": [1.0, 2.0]})
    code, out, err = run(["intersect", write(tmp_path, doc)])
    assert code == 0 and len(rows(out)) == 8
    doc = _doc(**{"photos/3": {"camera": "cam", "omega": 1.0}})
    code, _, err = run(["intersect", write(tmp_path, doc)])
    assert code == 2 and "missing required key 'phi'" in err
    doc = _doc(**{"photos/3": {"camera": "cam"}})
    code, _, err = run(["monoplot", write(tmp_path, doc), "--photo", "3", "--dem", DEM_ASC])
    assert code == 2 and "no exterior orientation" in err and "resect" in err
