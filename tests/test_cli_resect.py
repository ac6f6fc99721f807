"""``python -m photolib resect``: tables on stdout, blunders on stderr, exit codes 0 / 1 / 2."""

import csv
import io
import json
import subprocess
import sys

import numpy as np
import pytest
from cli_run import run
from printed import mismatches

from photolib.cli import main
from photolib.collinearity import collinearity, inverse_collinearity
from photolib.orientation import Camera, Photo
from photolib.resection import space_resection
from photolib.workbook.datasets import data_path

CAM = {"x0": 0.008, "y0": -0.012, "f": 152.14}
TRUTH = Photo(Camera(**CAM), 1.5, -2.0, 100.0, 1000.0, 2000.0, 1600.0, unit="deg")


def tables(text):
    """The three CSV tables of the output, as lists of dicts (the format --help documents)."""
    blocks = text.strip().split("\n\n")
    assert len(blocks) == 3
    return [list(csv.DictReader(io.StringIO(b))) for b in blocks]


def gcp_data(relief=150.0, n=(4, 3), seed=0, blunder=None):
    rng = np.random.default_rng(seed)
    img = np.array([[x, y] for x in np.linspace(-90, 90, n[0]) for y in np.linspace(-90, 90, n[1])])
    ground = inverse_collinearity(TRUTH, img, 100.0 + relief * rng.random(len(img)))
    xy = collinearity(TRUTH, ground) + rng.normal(0, 0.005, img.shape)
    if blunder:
        k, delta = blunder
        xy[k] += delta
    ids = [f"g{i + 1}" for i in range(len(img))]
    return ids, xy, ground


def project_doc(ids, xy, ground, unit="deg"):
    doc = {
        "title": "resect test",
        "units": {"image": "mm", "ground": "m", "angles": unit},
        "cameras": {"cam": dict(CAM)},
        "photos": {
            "P1": {"camera": "cam"},  # exterior orientation unknown: that is what resect computes
            "P2": {"camera": "cam", "omega": 0, "phi": 0, "kappa": 0, "X0": 0, "Y0": 0, "Z0": 1000},
        },
        "points": {i: {"P1": list(map(float, p))} for i, p in zip(ids, xy)},
        "control": {i: list(map(float, g)) for i, g in zip(ids, ground)},
    }
    doc["points"]["tie"] = {"P2": [1.0, 2.0]}  # another photo's point, not a GCP of P1
    return doc


def write(tmp_path, doc, name="p.json"):
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return str(p)


def write_csv(tmp_path, ids, xy, ground, name="gcp.csv"):
    p = tmp_path / name
    lines = ["point,x,y,X,Y,Z"] + [
        ",".join([i, *(repr(float(v)) for v in (*a, *g))]) for i, a, g in zip(ids, xy, ground)
    ]
    p.write_text("\n".join(lines) + "\n")
    return str(p)


def test_resect_project_file(tmp_path):
    ids, xy, ground = gcp_data()
    code, out, err = run(["resect", write(tmp_path, project_doc(ids, xy, ground)), "--photo", "P1"])
    assert code == 0 and err == ""
    params, keys, rows = tables(out)
    assert [p["parameter"] for p in params] == ["omega", "phi", "kappa", "X0", "Y0", "Z0"]
    assert list(params[0]) == ["parameter", "value", "sigma", "unit"]
    assert [p["unit"] for p in params] == ["deg"] * 3 + ["m"] * 3
    keys = {k["key"]: k["value"] for k in keys}
    assert keys["method"] == "collinearity" and keys["n_gcps"] == keys["n_used"] == "12"
    assert keys["redundancy"] == "18" and keys["suspect"] == "" and keys["rejected"] == ""
    assert list(rows[0]) == ["point", "vx", "vy", "w_x", "w_y", "r_x", "r_y", "status"]
    assert [r["point"] for r in rows] == ids and {r["status"] for r in rows} == {"used"}
    # the printed numbers are the library's, to the printed digits (mismatches rounds to them)
    r = space_resection(Camera(**CAM), xy, ground, ids=ids)
    value = np.array([float(p["value"]) for p in params])
    assert mismatches(np.concatenate([r.angles_deg, r.centre]), [p["value"] for p in params]) == []
    assert mismatches(np.concatenate([r.sigma_angles_deg, r.sigma_centre]), [p["sigma"] for p in params]) == []
    assert abs(float(keys["sigma0"]) - r.sigma0) < 1e-6
    assert np.allclose([[float(x["vx"]), float(x["vy"])] for x in rows], r.residuals, atol=1e-6)
    # and close to the truth
    assert np.allclose(value[:3], [1.5, -2.0, 100.0], atol=0.01) and np.allclose(value[3:], TRUTH.centre, atol=0.3)


def test_csv_gcps_give_the_same_answer(tmp_path):
    ids, xy, ground = gcp_data(seed=1)
    a = run(["resect", write(tmp_path, project_doc(ids, xy, ground)), "--photo", "P1"])
    doc = project_doc(ids, xy, ground)
    doc["control"], doc["points"] = {}, {}
    b = run(
        ["resect", write(tmp_path, doc, "bare.json"), "--photo", "P1", "--gcps", write_csv(tmp_path, ids, xy, ground)]
    )
    assert a == b and a[0] == 0


def test_angles_in_the_files_unit(tmp_path):
    ids, xy, ground = gcp_data(seed=2)
    deg = tables(run(["resect", write(tmp_path, project_doc(ids, xy, ground)), "--photo", "P1"])[1])[0]
    code, out, _ = run(["resect", write(tmp_path, project_doc(ids, xy, ground, unit="rad"), "r.json"), "--photo", "P1"])
    rad = tables(out)[0]
    assert code == 0 and [p["unit"] for p in rad[:3]] == ["rad"] * 3
    assert np.allclose(
        [float(p["value"]) for p in rad[:3]], np.radians([float(p["value"]) for p in deg[:3]]), atol=1e-8
    )
    assert [p["value"] for p in rad[3:]] == [p["value"] for p in deg[3:]]


def test_dlt_method_prints_interior_orientation_too(tmp_path):
    ids, xy, ground = gcp_data(relief=500.0, n=(4, 4), seed=3)
    code, out, err = run(["resect", write(tmp_path, project_doc(ids, xy, ground)), "--photo", "P1", "--method", "dlt"])
    assert code == 0 and err == ""
    params, keys, rows = tables(out)
    p = {x["parameter"]: x for x in params}
    assert list(p) == [
        "omega",
        "phi",
        "kappa",
        "X0",
        "Y0",
        "Z0",
        "x0",
        "y0",
        "f",
        "affinity",
        "skew",
        "non_orthogonality",
    ]
    assert all(x["sigma"] == "" for x in params)
    assert abs(float(p["f"]["value"]) - CAM["f"]) < 1.0 and abs(float(p["kappa"]["value"]) - 100) < 0.1
    keys = {k["key"]: k["value"] for k in keys}
    assert keys["method"] == "dlt" and keys["redundancy"] == str(2 * 16 - 11)
    assert all(r["w_x"] == "" and r["status"] == "used" for r in rows)


def test_suspected_blunder_exit_1_and_robust_rejection(tmp_path):
    ids, xy, ground = gcp_data(seed=12, blunder=(5, [0.0, 0.06]))
    f = write(tmp_path, project_doc(ids, xy, ground))
    code, out, err = run(["resect", f, "--photo", "P1"])
    keys = {k["key"]: k["value"] for k in tables(out)[1]}
    assert code == 1 and keys["suspect"] == "g6:y"
    assert err.startswith("point g6: suspected blunder in y (w = ") and len(err.strip().splitlines()) == 1
    code, out, err = run(["resect", f, "--photo", "P1", "--robust"])
    params, keys, rows = tables(out)
    keys = {k["key"]: k["value"] for k in keys}
    assert code == 1 and keys["rejected"] == "g6" and keys["suspect"] == "" and keys["n_used"] == "11"
    assert err.strip() == err.strip().splitlines()[0] and "point g6: rejected by data snooping (w_y = " in err
    row = {r["point"]: r for r in rows}["g6"]
    assert row["status"] == "rejected" and row["w_y"] == "" and abs(float(row["vy"]) + 0.06) < 0.02


def test_gross_error_rejected_by_ransac(tmp_path):
    ids, xy, ground = gcp_data(seed=4, blunder=(2, [0.5, -0.4]))
    code, out, err = run(["resect", write(tmp_path, project_doc(ids, xy, ground)), "--photo", "P1", "--robust"])
    keys = {k["key"]: k["value"] for k in tables(out)[1]}
    assert code == 1 and keys["rejected"] == "g3"
    assert err.startswith("point g3: rejected by RANSAC (image residual 0.6")
    code, out, err = run(
        ["resect", write(tmp_path, project_doc(*gcp_data(seed=4)), "c.json"), "--photo", "P1", "--robust"]
    )
    assert code == 0 and err == "" and {k["key"]: k["value"] for k in tables(out)[1]}["rejected"] == ""


# Mikhail, Bethel & McGlone (2001) sample data; solution stated by github.com/jeffwalton/photogrammetry-resection
# (see data/README.md, section resection_example), at the digits the output prints.
EXAMPLE = {
    "omega": "-0.00650748",
    "phi": "-0.00852180",
    "kappa": "-1.57532212",
    "X0": "914260.4219",
    "Y0": "575441.8356",
    "Z0": "839.1304",
}


@pytest.mark.parametrize("extra", [[], ["--initial", "file"], ["--initial", "similarity"]])
def test_published_example(extra):
    code, out, err = run(
        ["resect", str(data_path("resection_example.json")), "--photo", "1", "--sigma0", "0.015", *extra]
    )
    assert code == 0 and err == ""
    params, keys, rows = tables(out)
    assert {p["parameter"]: p["value"] for p in params} == EXAMPLE
    keys = {k["key"]: k["value"] for k in keys}
    assert keys["sigma0"] == "0.013703" and keys["redundancy"] == "4"
    assert keys["initial"] == ("file" if extra[1:] == ["file"] else "similarity")
    # with the default 5 micrometre a-priori sigma, the example's 14 micrometre residuals fail the w-test
    code, out, err = run(["resect", str(data_path("resection_example.json")), "--photo", "1"])
    assert code == 1 and err.startswith("point s311: suspected blunder in y")


def test_help_documents_the_tables_and_exit_codes(capsys):
    assert main(["resect", "--help"]) == 0
    text = capsys.readouterr().out
    for word in (
        "parameter,value,sigma,unit",
        "key,value",
        "point,vx,vy,w_x,w_y,r_x,r_y,status",
        "point,x,y,X,Y,Z",
        "Exit status",
        "--robust",
        "--method",
        "blunder",
    ):
        assert word in text


def _flat(tmp_path):
    ids, xy, ground = gcp_data(relief=0.0)
    return write(tmp_path, project_doc(ids, xy, ground), "flat.json")


def _few(tmp_path, n):
    ids, xy, ground = gcp_data()
    return write(tmp_path, project_doc(ids[:n], xy[:n], ground[:n]), f"few{n}.json")


def _csv(tmp_path, text):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    return ["--gcps", str(p)]


@pytest.mark.parametrize(
    "make, extra, message",
    [
        (lambda t: _few(t, 12), ["--photo", "P9"], "no photo 'P9'"),
        (lambda t: _few(t, 2), ["--photo", "P1"], "needs at least 3 GCPs, got 2"),
        (lambda t: _few(t, 3), ["--photo", "P1", "--robust"], "needs at least 4 GCPs, got 3"),
        (lambda t: _few(t, 5), ["--photo", "P1", "--method", "dlt"], "needs at least 6 GCPs, got 5"),
        (_flat, ["--photo", "P1", "--method", "dlt"], "coplanar"),
        (lambda t: _few(t, 12), ["--photo", "P1", "--max-iter", "1"], "did not converge within 1 iterations"),
        (lambda t: _few(t, 12), ["--photo", "P2"], "no control points observed on photo 'P2'"),
        (lambda t: _few(t, 12), ["--photo", "P1", "--initial", "file"], "has no exterior orientation"),
        (lambda t: _few(t, 12), ["--photo", "P1", "--sigma0", "0"], "--sigma0 must be positive"),
        (lambda t: write(t, "{not json"), ["--photo", "P1"], "not valid JSON"),
        (lambda t: str(t / "missing.json"), ["--photo", "P1"], "no such file"),
    ],
)
def test_unusable_input_exit_2(tmp_path, make, extra, message):
    code, out, err = run(["resect", make(tmp_path), *extra])
    assert code == 2 and out == ""
    assert message in err, err
    assert "Traceback" not in err and err.startswith("error: ") and len(err.strip().splitlines()) <= 2


@pytest.mark.parametrize(
    "text, message",
    [
        ("id,x,y,X,Y,Z\n1,0,0,0,0,0\n", "header with the columns point,x,y,X,Y,Z"),
        ("point,x,y,X,Y,Z\na,1,2,3,4,5\nb,1,two,3,4,5\n", "line 3: x, y, X, Y, Z must be numbers"),
        ("point,x,y,X,Y,Z\na,1,2,3,4,5\na,1,2,3,4,6\n", "line 3: point 'a' occurs twice"),
        ("point,x,y,X,Y,Z\na,1,2,3,4,nan\n", "finite"),
        ("point,x,y,X,Y,Z\n", "no GCPs"),
    ],
)
def test_malformed_csv_exit_2(tmp_path, text, message):
    code, out, err = run(["resect", _few(tmp_path, 12), "--photo", "P1", *_csv(tmp_path, text)])
    assert code == 2 and out == "" and message in err and "Traceback" not in err


def test_real_process(tmp_path):
    f = _few(tmp_path, 12)
    p = subprocess.run(
        [sys.executable, "-m", "photolib", "resect", f, "--photo", "P1", "--gcps", str(tmp_path / "nope.csv")],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2 and p.stdout == "" and p.stderr.startswith("error: ") and "Traceback" not in p.stderr
    p = subprocess.run([sys.executable, "-m", "photolib", "resect", f, "--photo", "P1"], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.startswith("parameter,value,sigma,unit\nomega,")
