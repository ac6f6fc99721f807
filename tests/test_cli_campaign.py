"""A Hypothesis campaign over corrupted inputs of the command line (issue 11): project files, points
CSVs, DEMs and images, truncated, bit-flipped, spliced with odd values. Every run must end with exit 2
and a short message, or a correct result (exit 0 or 1), never a traceback.

The number of examples per input is ``PHOTOLIB_CAMPAIGN_EXAMPLES`` (default: a quick run); with
``-s`` the counts of the outcomes (clear errors, results, unexpected errors, tracebacks) are printed.
"""

import collections
import csv
import io
import math
import os
import traceback

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from photolib import load_project, read_geotiff
from photolib.cli import main
from photolib.rasterfile import write_image
from photolib.workbook.datasets import data_path
from photolib.workbook.scene import load_scene

LECTURE = data_path("lecture5.json")
SCENE = data_path("scene.json")
DEM_TIF = data_path("terrain_dem.tif")
CSV_TEXT = b"point,x,y\n1,29.5181,51.43756\n2,38.0049,4.7325\nfar,2000.0,0.0\n"

#: Examples per kind of input (a quick run by default).
SCALE = int(os.environ.get("PHOTOLIB_CAMPAIGN_EXAMPLES", "0") or 0)
COUNTS: collections.Counter = collections.Counter()
SEEN: dict[str, list[str]] = collections.defaultdict(list)


def campaign(examples):
    return settings(
        max_examples=SCALE or examples,
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )


@pytest.fixture(scope="module", autouse=True)
def report():
    yield
    if COUNTS:
        print("\ncampaign outcomes (input, outcome): count")
        for key, n in sorted(COUNTS.items()):
            print(f"  {key}: {n}")
        for kind, messages in sorted(SEEN.items()):
            print(f"  {kind}: {len(messages)} distinct, e.g. {messages[:3]}")


@pytest.fixture(scope="module")
def small_tiff(tmp_path_factory):
    path = tmp_path_factory.mktemp("img") / "photo.tif"
    write_image(path, load_scene("1", cache=False).image)
    return path.read_bytes()


# --------------------------------------------------------------------------- corruptions


ODD = [
    b"1e999",
    b"-1e999",
    b"9" * 5000,
    b"NaN",
    b"true",
    b"null",
    b'"x"',
    b"[" * 100_000 + b"]" * 100_000,
    b"{}",
    b"[1, 2, 3]",
    b'{"a": 1, "a": 2}',
    b'"' + b"z" * 200_000 + b'"',
    b"\xe9\xff",
    b"\x00",
]


@st.composite
def corrupted(draw, data: bytes, head: int = 4096):
    """``data`` truncated, bit-flipped (mostly in the first ``head`` bytes), spliced with odd values."""
    data = bytearray(data)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["truncate", "flip", "splice", "random", "repeat"]))
        n = len(data)
        if not n:
            break
        at = draw(st.one_of(st.integers(0, min(head, n) - 1), st.integers(0, n - 1)))
        if kind == "truncate":
            del data[at:]
        elif kind == "flip":
            for _ in range(draw(st.integers(1, 16))):
                k = draw(st.integers(0, min(head, n) - 1))
                data[k] ^= 1 << draw(st.integers(0, 7))
        elif kind == "splice":
            data[at : at + draw(st.integers(0, 12))] = draw(st.sampled_from(ODD))
        elif kind == "random":
            data[at : at + draw(st.integers(0, 64))] = draw(st.binary(min_size=1, max_size=64))
        else:
            size = draw(st.integers(1, 200))
            data[at:at] = data[at : at + size]
    return bytes(data)


# --------------------------------------------------------------------------- one run, classified


def outcome(label, argv, check_result):
    """Run ``main(argv)`` in this process and classify it; asserts the promise of the command line."""
    out, err = io.StringIO(), io.StringIO()
    try:
        code = main([str(a) for a in argv], stdout=out, stderr=err)
    except BaseException as e:  # a traceback a user would see
        COUNTS[label, "traceback"] += 1
        raise AssertionError("".join(traceback.format_exception(e))) from None
    text = err.getvalue()
    assert "Traceback" not in text, text
    lines = text.strip().splitlines()
    if code == 2:
        assert text.startswith("error: ") and len(lines) <= 2, text
        assert all(len(line) <= 500 for line in lines), text
        kind = "unexpected error" if text.startswith("error: unexpected") else "clear error"
        COUNTS[label, kind] += 1
        message = " ".join(w if "/" not in w else os.path.basename(w) for w in lines[0].split())[:120]
        if message not in SEEN[kind]:
            SEEN[kind].append(message)
        return
    assert code in (0, 1), (code, text)
    assert all(line.startswith(("point ", "warning: ", "/")) for line in lines), text
    check_result(out.getvalue())
    COUNTS[label, "result"] += 1


def csv_rows(text, columns):
    rows = list(csv.DictReader(io.StringIO(text)))
    assert text.startswith(",".join(columns)), text[:200]
    for r in rows:
        assert all(math.isfinite(float(r[k])) for k in "XYZ"), r
    return rows


# --------------------------------------------------------------------------- the campaigns


@campaign(40)
@given(st.one_of(corrupted(LECTURE.read_bytes()), st.sampled_from(ODD)), st.sampled_from(["collinearity", "dlt"]))
def test_corrupted_project_files(tmp_path, data, method):
    path = tmp_path / "p.json"
    path.write_bytes(data)

    def check(text):  # the file is a project the library reads, and the rows are its points
        ids = set(load_project(path).points)
        assert {r["point"] for r in csv_rows(text, ("point", "X", "Y", "Z"))} <= ids

    outcome("project file", ["intersect", path, "--method", method], check)


@campaign(20)
@given(corrupted(CSV_TEXT, head=64))
def test_corrupted_points_csv(tmp_path, data):
    path = tmp_path / "p.csv"
    path.write_bytes(data)
    outcome(
        "points CSV",
        ["monoplot", LECTURE, "--photo", "1", "--dem", DEM_TIF, "--points", path],
        lambda text: csv_rows(text, ("point", "X", "Y", "Z", "iterations", "converged", "method")),
    )


DEMS = {".tif": DEM_TIF.read_bytes(), ".asc": data_path("terrain_dem.asc").read_bytes()}


@campaign(20)
@given(st.sampled_from(sorted(DEMS)).flatmap(lambda s: st.tuples(st.just(s), corrupted(DEMS[s], head=2048))))
def test_corrupted_dems(tmp_path, dem):
    suffix, data = dem
    path = tmp_path / f"dem{suffix}"
    path.write_bytes(data)
    outcome(
        f"DEM {suffix}",
        ["monoplot", LECTURE, "--photo", "1", "--dem", path],
        lambda text: csv_rows(text, ("point", "X", "Y", "Z", "iterations", "converged", "method")),
    )


@campaign(10)
@given(st.data())
def test_corrupted_images(tmp_path, small_tiff, data):
    path = tmp_path / "photo.tif"
    path.write_bytes(data.draw(corrupted(small_tiff, head=1024)))
    out = tmp_path / "o.tif"

    def check(text):
        assert text.startswith(f"wrote {out}")
        r = read_geotiff(out)
        assert r.data.ndim in (2, 3) and np.isfinite(r.georef.cell_size)

    outcome(
        "image", ["ortho", SCENE, "--photo", "1", "--image", path, "--dem", DEM_TIF, "--gsd", 25, "--out", out], check
    )
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
