"""A Hypothesis campaign over corrupted inputs of the command line (issue 11): project files, points
CSVs, DEMs and images, truncated, bit-flipped, spliced with odd values; and (release 19) the images
of ``mosaic`` and ``match``, mosaic's numeric options, and the GCP CSVs of ``rectify --model
dlt|homography``. Every run must end with exit 2 and a short message, or a correct result (exit 0
or 1), never a traceback; and a refused run writes nothing.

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

from photolib import collinearity, load_project, monoplot_robust, read_geotiff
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
        usage = text.startswith("python -m photolib ") and ": error: argument " in lines[0]  # argparse's
        assert (text.startswith("error: ") or usage) and len(lines) <= 2, text
        assert all(len(line) <= 500 for line in lines), text
        kind = "unexpected error" if text.startswith("error: unexpected") else "clear error"
        kind = "usage error" if usage else kind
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


# --------------------------------------------------------------------------- mosaic, match, rectify --model (release 19)


@pytest.fixture(scope="module")
def block(tmp_path_factory):
    """Photos 1 and 2 of the scene as TIFFs (bytes, and odd variants of photo 2 that decode), and a GCP CSV
    of photo 1 (9 points on the terrain)."""
    folder = tmp_path_factory.mktemp("block")
    tiffs = {}
    for pid in ("1", "2"):
        write_image(folder / f"p{pid}.tif", load_scene(pid, cache=False).image)
        tiffs[pid] = (folder / f"p{pid}.tif").read_bytes()
    image = load_scene("2", cache=False).image
    rng = np.random.default_rng(3)
    variants = {  # photo 2 as images that decode, but are odd
        "flat": np.zeros_like(image),
        "noise": rng.integers(0, 256, image.shape, dtype=np.uint8),
        "uint16": image.astype(np.uint16) * 257,
        "rgb": np.repeat(image[..., None], 3, axis=2),
        "cropped": image[:, :300],
        "mirrored": image[:, ::-1].copy(),
    }
    for name, a in variants.items():
        write_image(folder / f"{name}.tif", a)
        tiffs[name] = (folder / f"{name}.tif").read_bytes()
    s = load_scene("1", cache=False)
    grid = np.array([[x, y] for y in (-70.0, 0.0, 70.0) for x in (-70.0, 0.0, 70.0)])
    ground = monoplot_robust(s.photo, s.dem, grid).ground
    xy = collinearity(s.photo, ground)
    rows = [f"G{k},{a:.6f},{b:.6f},{X:.3f},{Y:.3f},{Z:.3f}" for k, ((a, b), (X, Y, Z)) in enumerate(zip(xy, ground))]
    return Block(tiffs, ("point,x,y,X,Y,Z\n" + "\n".join(rows) + "\n").encode())


class Block(tuple):
    """(the TIFFs of photos 1 and 2, the GCP CSV of photo 1), shown short in Hypothesis's reports."""

    def __new__(cls, tiffs, gcps):
        return super().__new__(cls, (tiffs, gcps))

    def __repr__(self):
        return "Block(photos 1 and 2, GCPs of photo 1)"


def photo_2(tiffs):
    """Photo 2 corrupted, or one of its odd variants."""
    odd = st.sampled_from(["flat", "noise", "uint16", "rgb", "cropped", "mirrored"]).map(lambda k: tiffs[k])
    return st.one_of(corrupted(tiffs["2"], head=1024), odd)


def _images(folder, tiffs, corrupt):
    """The two photos in ``folder`` (photo_1.tif, photo_2.tif), photo 2 replaced by ``corrupt`` bytes."""
    (folder / "photo_1.tif").write_bytes(tiffs["1"])
    (folder / "photo_2.tif").write_bytes(corrupt)


def _written_only(folder, names):
    """After a refused run: no file but the inputs (no temporaries, no half outputs)."""
    assert sorted(p.name for p in folder.iterdir()) == sorted(names), sorted(p.name for p in folder.iterdir())


def _raster_check(path):
    def check(text):
        assert text.startswith(f"wrote {path}")
        r = read_geotiff(path)
        assert r.data.ndim in (2, 3) and np.isfinite(r.georef.cell_size)

    return check


@campaign(10)
@given(st.data())
def test_corrupted_mosaic_images(tmp_path, block, data):
    tiffs, _ = block
    _images(tmp_path, tiffs, data.draw(photo_2(tiffs)))
    out = tmp_path / "m.tif"
    argv = ["mosaic", SCENE, "--images", tmp_path, "--photos", "1", "2", "--dem", DEM_TIF, "--gsd", 25, "--out", out]
    outcome("mosaic image", argv, _raster_check(out))
    if not out.exists():
        _written_only(tmp_path, ["photo_1.tif", "photo_2.tif"])


NUMBERS = ["25", "0.001", "1e-300", "1e308", "-1", "0", "nan", "inf", "1e4", "1e5", "3"]


@campaign(20)
@given(
    st.sampled_from(NUMBERS),
    st.one_of(
        st.none(),
        st.lists(st.sampled_from(["0", "-1e9", "1e9", "1000", "1e308", "-1e308", "nan"]), min_size=4, max_size=4),
    ),
    st.sampled_from(["1", "0.5", "1e308", "-3", "1e3"]),
)
def test_mosaic_options(tmp_path, block, gsd, bounds, tolerance):
    tiffs, _ = block
    _images(tmp_path, tiffs, tiffs["2"])
    out = tmp_path / "m.tif"
    argv = ["mosaic", SCENE, "--images", tmp_path, "--photos", "1", "2", "--dem", DEM_TIF, "--gsd", gsd]
    argv += ["--tolerance", tolerance, "--max-cells", "2e5", "--out", out] + (["--bounds", *bounds] if bounds else [])
    outcome("mosaic options", argv, _raster_check(out))
    if not out.exists():
        _written_only(tmp_path, ["photo_1.tif", "photo_2.tif"])


@campaign(8)
@given(st.data())
def test_corrupted_match_images(tmp_path, block, data):
    tiffs, _ = block
    _images(tmp_path, tiffs, data.draw(photo_2(tiffs)))
    out = tmp_path / "t.json"

    def check(text):
        assert f"wrote {out}: " in text
        assert set(load_project(out).points)

    argv = ["match", SCENE, "--images", tmp_path, "--photos", "1", "2", "--upsampling", "1", "--out", out]
    outcome("match image", argv, check)
    if not out.exists():
        _written_only(tmp_path, ["photo_1.tif", "photo_2.tif"])


MISTAKES = {
    "none": lambda r: r,
    "X and Y swapped": lambda r: [r[0], r[1], r[2], r[4], r[3], r[5]],
    "x negated": lambda r: [r[0], -r[1], *r[2:]],
    "pixels": lambda r: [r[0], r[1] / 0.5 + 199.5, 199.5 - r[2] / 0.5, *r[3:]],
    "x, y swapped": lambda r: [r[0], r[2], r[1], *r[3:]],
    "flat": lambda r: [*r[:5], 100.0],
    "km": lambda r: [*r[:3], r[3] / 1000, r[4] / 1000, r[5] / 1000],
}


@st.composite
def mistaken(draw, gcps):
    """The GCP CSV with a user's mistake (columns swapped, pixels, ...), a few GCPs dropped, one value off."""
    lines = gcps.decode().split()
    rows = [[r[0], *map(float, r[1:])] for r in (line.split(",") for line in lines[1:])]
    mistake = MISTAKES[draw(st.sampled_from(sorted(MISTAKES)))]
    rows = [mistake(r) for r in rows][: draw(st.integers(3, len(rows)))]
    if draw(st.integers(0, 3)) == 0:
        k, c = draw(st.integers(0, len(rows) - 1)), draw(st.integers(1, 5))
        rows[k][c] = draw(st.sampled_from([0.0, -1e6, 1e6, 1e-300, 5e3]))
    return (lines[0] + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n").encode()


@campaign(20)
@given(st.data(), st.sampled_from(["dlt", "homography"]))
def test_corrupted_gcps_of_rectify_models(tmp_path, block, data, model):
    tiffs, gcps = block
    path, image, out = tmp_path / "g.csv", tmp_path / "photo.tif", tmp_path / "r.tif"
    path.write_bytes(data.draw(st.one_of(corrupted(gcps, head=128), st.sampled_from(ODD), mistaken(gcps))))
    image.write_bytes(tiffs["1"])
    plane = ["--height", "150"] if model == "dlt" else []
    argv = ["rectify", SCENE, "--photo", "1", "--image", image, "--model", model, "--gcps", path, *plane]
    argv += ["--gsd", "25", "--max-cells", "1e6", "--out", out]

    def check(text):
        assert text.startswith(f"{model} fitted to ") and f"wrote {out}" in text
        assert np.isfinite(read_geotiff(out).georef.cell_size)

    outcome(f"GCPs --model {model}", argv, check)
    if not out.exists():
        _written_only(tmp_path, ["g.csv", "photo.tif"])
