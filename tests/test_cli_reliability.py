"""The command line's reliability (issue 11): outputs that never destroy inputs, atomic outputs,
interrupts, size guards, inputs that must be regular files, options checked once, plain messages."""

import csv
import io
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from cli_run import run

import photolib.cli.raster as cli_raster
from photolib.outputs import AtomicOutputs, leftover_temporaries
from photolib.rasterfile import read_geotiff, write_image
from photolib.workbook.datasets import data_path
from photolib.workbook.scene import load_scene

SCENE = str(data_path("scene.json"))
LECTURE = str(data_path("lecture5.json"))
DEM_TIF = data_path("terrain_dem.tif")
DEM_ASC = str(data_path("terrain_dem.asc"))


def plain_error(code, err, message=""):
    """Exit 2 with one or two plain lines that say ``message``."""
    assert code == 2, err
    assert err.startswith("error: ") and "Traceback" not in err, err
    assert len(err.strip().splitlines()) <= 2 and message in err, err


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Photo 1 of the scene as a TIFF and a PNG, and a copy of the DEM, in a folder of their own."""
    d = tmp_path_factory.mktemp("inputs")
    image = load_scene("1", cache=False).image
    write_image(d / "photo.tif", image)
    write_image(d / "photo.png", image)
    (d / "dem.tif").write_bytes(DEM_TIF.read_bytes())
    return d


def ortho(files, *rest, image="photo.tif", dem="dem.tif"):
    return ["ortho", SCENE, "--photo", "1", "--image", files / image, "--dem", files / dem, *rest]


def snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


# --------------------------------------------------------------------------- outputs never destroy inputs


@pytest.mark.parametrize(
    "rest, message",
    [
        (["--out", "{d}/photo.tif"], "--out is the same file as --image"),
        (["--out", "{d}/dem.tif"], "--out is the same file as --dem"),
        (["--out", "{d}/o.tif", "--mask", "{d}/photo.tif"], "--mask is the same file as --image"),
        (["--out", "{d}/o.tif", "--mask", "{d}/o.tif"], "--mask and --out are the same file"),
        (["--out", "{d}/o.tif", "--mask", "{d}/o.tiff"], "the world file of --mask and the world file of --out"),
        (["--out", "{d}/link.tif"], "--out is the same file as --image"),
        (["--out", "{d}/hard.tif"], "--out is the same file as --image"),
    ],
)
def test_an_output_that_is_an_input_or_another_output_is_refused(files, tmp_path, rest, message):
    d = tmp_path
    for name in ("photo.tif", "dem.tif"):
        (d / name).write_bytes((files / name).read_bytes())
    (d / "link.tif").symlink_to(d / "photo.tif")
    os.link(d / "photo.tif", d / "hard.tif")
    before = snapshot(d)
    code, out, err = run(ortho(d, *[a.format(d=d) for a in rest]))
    plain_error(code, err, message)
    assert out == "" and snapshot(d) == before


def test_rectify_refuses_its_project_file_as_output(files, tmp_path):
    project = tmp_path / "scene.tif"
    project.write_text(data_path("scene.json").read_text())
    argv = ["rectify", project, "--photo", "1", "--image", files / "photo.png", "--height", 150, "--out", project]
    code, _, err = run(argv)
    plain_error(code, err, "--out is the same file as the project file")
    assert json.loads(project.read_text())["photos"]


# --------------------------------------------------------------------------- atomic outputs


def _earlier(folder):
    """Earlier results at the output paths: they must survive a failing run byte for byte."""
    for name in ("o.tif", "o.tfw", "m.tif", "m.tfw"):
        (folder / name).write_bytes(f"earlier {name}".encode())
    return snapshot(folder)


def test_a_failing_run_leaves_earlier_outputs_and_no_temporaries(files, tmp_path, monkeypatch):
    before = _earlier(tmp_path)

    real = cli_raster.orthophoto

    def disk_full(*args, **kwargs):  # the library writes the temporaries, then the disk is full
        real(*args, **kwargs)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(cli_raster, "orthophoto", disk_full)
    code, out, err = run(ortho(files, "--gsd", 20, "--out", tmp_path / "o.tif", "--mask", tmp_path / "m.tif"))
    plain_error(code, err, "cannot write")
    assert "No space left on device" in err and snapshot(tmp_path) == before
    assert not list(leftover_temporaries(tmp_path))


def test_a_run_refused_by_the_library_leaves_earlier_outputs(files, tmp_path):
    high = tmp_path / "high.asc"
    high.write_text("ncols 3\nnrows 3\nxllcorner 800\nyllcorner 800\ncellsize 100\n" + "1700 1700 1700\n" * 3)
    before = _earlier(tmp_path)
    code, _, err = run(ortho(files, "--gsd", 20, "--out", tmp_path / "o.tif", "--mask", tmp_path / "m.tif", dem=high))
    plain_error(code, err, "above the camera")
    assert snapshot(tmp_path) == before


def test_a_good_run_replaces_every_output_together(files, tmp_path):
    _earlier(tmp_path)
    code, out, err = run(ortho(files, "--gsd", 20, "--out", tmp_path / "o.tif", "--mask", tmp_path / "m.tif"))
    assert code == 0 and err == ""
    assert read_geotiff(tmp_path / "o.tif").data.shape == read_geotiff(tmp_path / "m.tif").data.shape
    assert (tmp_path / "o.tfw").read_text().count("\n") == 6 and (tmp_path / "m.tfw").read_text() != "earlier m.tfw"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.tfw", "m.tif", "o.tfw", "o.tif"]
    assert oct((tmp_path / "o.tif").stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def test_atomic_outputs_remove_their_temporaries_on_any_exception(tmp_path):
    (tmp_path / "a.tif").write_text("old")
    with pytest.raises(KeyboardInterrupt), AtomicOutputs() as outputs:
        tmp = outputs.temporary(tmp_path / "a.tif")
        tmp.write_text("half")
        raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.tif"] and (tmp_path / "a.tif").read_text() == "old"


# --------------------------------------------------------------------------- Ctrl-C and SIGTERM


def _interrupt(files, folder, sig):
    """Send ``sig`` to ``python -m photolib ortho ... --mask`` while it writes; (exit status, stderr, seconds)."""
    argv = ortho(files, "--gsd", 0.5, "--out", folder / "o.tif", "--mask", folder / "m.tif")
    p = subprocess.Popen(
        [sys.executable, "-m", "photolib", *map(str, argv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    start = time.monotonic()
    while not list(leftover_temporaries(folder)) and p.poll() is None and time.monotonic() - start < 120:
        time.sleep(0.02)
    assert p.poll() is None, p.communicate()
    time.sleep(0.3)
    t = time.monotonic()
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    return p.returncode, err, time.monotonic() - t


@pytest.mark.parametrize("sig, status, name", [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")])
def test_an_interrupted_ortho_exits_promptly_and_removes_its_temporaries(files, tmp_path, sig, status, name):
    before = _earlier(tmp_path)
    code, err, seconds = _interrupt(files, tmp_path, sig)
    assert (code, err) == (status, f"interrupted ({name})\n"), seconds
    assert seconds < 10
    assert snapshot(tmp_path) == before


WATCHDOG = """
import threading, time, pathlib, sys
from photolib.interrupts import handling_interrupts
from photolib.outputs import AtomicOutputs
with handling_interrupts(), AtomicOutputs() as outputs:
    outputs.temporary(pathlib.Path(sys.argv[1]) / "o.tif")
    try:
        print("ready", flush=True)
        time.sleep(60)
    finally:
        threading.Event().wait()  # an unwind that never ends (a thread waiting for a block)
"""


def test_a_stuck_unwind_is_ended_by_the_watchdog(tmp_path):
    p = subprocess.Popen(
        [sys.executable, "-c", WATCHDOG, str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert p.stdout.readline() == "ready\n"
    assert list(leftover_temporaries(tmp_path))
    t = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 130 and err == "interrupted (SIGINT)\n" and time.monotonic() - t < 10
    assert not list(tmp_path.iterdir())


# --------------------------------------------------------------------------- size guards


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--gsd", 0.01], "cells of 0.01 m"),
        (["--bounds", 0, 0, 2e7, 2e7], "more than --max-cells"),
        (["--gsd", 20, "--max-cells", 100], "more than --max-cells 100"),
    ],
)
def test_a_huge_output_grid_is_refused_before_it_is_allocated(files, tmp_path, argv, message):
    t = time.monotonic()
    code, out, err = run(ortho(files, *argv, "--out", tmp_path / "o.tif"))
    plain_error(code, err, message)
    assert "--gsd" in err and time.monotonic() - t < 20 and not list(tmp_path.iterdir())


def test_rectify_with_a_tiny_gsd_is_refused(files, tmp_path):
    argv = ["rectify", SCENE, "--photo", "1", "--image", files / "photo.png", "--height", 150, "--gsd", 1e-4]
    code, _, err = run([*argv, "--out", tmp_path / "r.tif"])
    plain_error(code, err, "more than --max-cells")


def test_negative_bounds_are_numbers(files, tmp_path):
    code, out, err = run(ortho(files, "--gsd", 20, "--bounds", "-1e2", 0, 1000, 1000, "--out", tmp_path / "o.tif"))
    assert code == 0, err
    assert read_geotiff(tmp_path / "o.tif").georef.bounds[0] == pytest.approx(-100.0)


def test_an_output_with_no_data_exits_1(files, tmp_path):
    code, out, err = run(ortho(files, "--gsd", 20, "--bounds", 5000, 5000, 6000, 6000, "--out", tmp_path / "o.tif"))
    assert code == 1 and out.startswith("wrote ")
    assert err.strip() == f"{tmp_path / 'o.tif'}: every cell is nodata (no DEM height 100.0 %): the area misses " + (
        "the photo or the DEM; check --bounds"
    )


# --------------------------------------------------------------------------- inputs must be regular files


def test_special_files_as_inputs_are_refused(tmp_path):
    """In a process of its own (a FIFO must not hang it), which also shows that no log line of
    tifffile reaches the process's stderr for a DEM with flipped header bits."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    lecture = ["--photo", "1", "--dem", DEM_ASC]
    data = bytearray(DEM_TIF.read_bytes())
    for k in range(8, 400, 7):  # the header and the first tags
        data[k] ^= 0x5A
    (tmp_path / "bad.tif").write_bytes(bytes(data))
    cases = [
        (["monoplot", LECTURE, "--photo", "1", "--dem", tmp_path / "bad.tif"], "bad.tif"),
        (["intersect", tmp_path], "directory"),
        (["intersect", fifo], "FIFO"),
        (["intersect", "/dev/zero"], "must be a regular file, not a character device"),
        (["monoplot", LECTURE, *lecture, "--points", tmp_path], "directory"),
        (["monoplot", LECTURE, *lecture, "--points", fifo], "FIFO"),
        (["resect", LECTURE, "--photo", "1", "--gcps", "/dev/zero"], "character device"),
    ]
    code = (
        "import sys, io, json\nfrom photolib.cli import main\nresults = []\n"
        "for argv in json.loads(sys.argv[1]):\n"
        "    err = io.StringIO()\n"
        "    results.append([main(argv, stdout=io.StringIO(), stderr=err), err.getvalue()])\n"
        "print(json.dumps(results))"
    )
    argvs = json.dumps([[str(a) for a in argv] for argv, _ in cases])
    p = subprocess.run([sys.executable, "-c", code, argvs], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stderr == "", p.stderr
    for (_, message), (status, err) in zip(cases, json.loads(p.stdout)):
        plain_error(status, err, message)


# --------------------------------------------------------------------------- options checked once


def _many_points(tmp_path, n=50):
    doc = json.loads(data_path("lecture5.json").read_text())
    doc["points"] = {f"p{k}": doc["points"]["1"] for k in range(n)}
    path = tmp_path / "many.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--tol", "-1"], "--tol must be positive and finite (m), got -1.0"),
        (["--tol", "nan"], "--tol must be positive and finite (m), got nan"),
        (["--tol", "0"], "--tol must be positive and finite (m), got 0.0"),
        (["--tol", "inf"], "--tol must be positive and finite (m), got inf"),
        (["--max-iter", "0"], "--max-iter must be at least 1, got 0"),
        (["--sigma0", "0"], "--sigma0 must be positive and finite (mm), got 0.0"),
        (["--sigma0", "-1"], "--sigma0 must be positive and finite (mm), got -1.0"),
        (["--sigma0", "nan"], "--sigma0 must be positive and finite (mm), got nan"),
    ],
)
def test_bad_options_exit_2_once(tmp_path, argv, message):
    code, out, err = run(["intersect", _many_points(tmp_path), *argv])
    assert (code, out, err) == (2, "", f"error: {message}\n")


@pytest.mark.parametrize(
    "argv",
    [
        ["monoplot", LECTURE, "--photo", "1", "--dem", DEM_ASC, "--method", "robust", "--tol", "0"],
        ["monoplot", LECTURE, "--photo", "1", "--dem", DEM_ASC, "--max-iter", "0"],
        ["resect", str(data_path("resection_example.json")), "--photo", "x", "--threshold", "0"],
    ],
)
def test_bad_options_of_monoplot_and_resect(argv):
    code, out, err = run(argv)
    plain_error(code, err, "must be")
    assert out == ""


@pytest.mark.parametrize(
    "text, message",
    [
        ("point,x,y\na,1,2\na,3,4\n", "line 3: point 'a' occurs twice"),
        ("point,x,y\na,1,2\n ,3,4\n", "line 3: empty point id"),
        ("point,x,y\na,1,2\n\nb,1,x\n", "line 4: x, y must be numbers"),
        ("point,x,y\na,1\n", "line 2: x, y must be numbers"),
        (b"point,x,y\n\xe9,1,2\n", "not a text (UTF-8) CSV file"),
    ],
)
def test_points_csv_as_strict_as_the_gcp_csv(tmp_path, text, message):
    path = tmp_path / "p.csv"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    code, out, err = run(["monoplot", LECTURE, "--photo", "1", "--dem", DEM_ASC, "--points", path])
    plain_error(code, err, message)


def test_points_csv_blanks_are_stripped(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text(" point , x , y \n a ,29.5181, 51.43756\n")
    code, out, err = run(["monoplot", LECTURE, "--photo", "1", "--dem", DEM_ASC, "--points", path])
    assert code == 0 and list(csv.DictReader(io.StringIO(out)))[0]["point"] == "a"


def test_repeated_json_keys_are_refused(tmp_path):
    path = tmp_path / "p.json"
    text = data_path("lecture5.json").read_text().replace('"2": {"1": [38.0049', '"1": {"1": [38.0049')
    path.write_text(text)
    code, out, err = run(["intersect", path])
    plain_error(code, err, 'duplicate key "1"')


def test_messages_are_short_and_name_the_file(tmp_path):
    bad = tmp_path / "dem.tif"
    bad.write_bytes(DEM_TIF.read_bytes()[:5])
    code, _, err = run(["monoplot", LECTURE, "--photo", "1", "--dem", bad])
    plain_error(code, err, str(bad))
    path = tmp_path / "p.csv"
    path.write_text("point,x,y\n" + "a" * 200_000 + ",1,2\n")
    code, out, err = run(["monoplot", LECTURE, "--photo", "1", "--dem", DEM_ASC, "--points", path])
    assert len(err) < 500 and code in (0, 1, 2) and "Traceback" not in err


def test_argparse_errors_go_to_the_given_stream():
    code, out, err = run(["intersect"])
    assert (code, out) == (2, "") and err == (
        "python -m photolib intersect: error: the following arguments are required: FILE\n"
        "see: python -m photolib intersect --help\n"
    )


def test_library_warnings_are_plain_lines(tmp_path):
    doc = json.loads(data_path("lecture5.json").read_text())
    doc["units"]["angles"] = "rad"  # the lecture's angles 2, 3, 6.1 read as radians: plausible? no
    path = tmp_path / "rad.json"
    path.write_text(json.dumps(doc))
    code, out, err = run(["intersect", path])
    lines = err.splitlines()
    assert code == 0 and len(lines) == 2 and all(line.startswith(f"warning: {path}: photos[") for line in lines)


def test_an_id_that_cannot_be_written_is_refused(tmp_path):
    doc = json.loads(data_path("lecture5.json").read_text())
    doc["points"]["\ud800"] = doc["points"]["1"]
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    code, out, err = run(["intersect", path])
    plain_error(code, err, "is not valid Unicode text")
    assert out == ""
