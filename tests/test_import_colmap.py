"""COLMAP text models: a synthetic model of the OpenDroneMap block (round trip, the half-pixel shift,
tie observations), every camera model, and bad files.

The model is written here from the ODM import with OpenCV's formulas in COLMAP's pixel convention
(the top-left pixel's centre at (0.5, 0.5)): cx = W/2 + c_x s from OpenSfM's normalised offset, the
points projected with numpy (no photolib).  Importing it must give back the ODM cameras and
orientation, and photolib's own projection (collinearity + the lens model) must land on the imported
observations, which are COLMAP's minus half a pixel.
"""

import json
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import photolib
from photolib.colmap import COLMAP_MODELS, import_colmap, parse_camera_line, read_cameras_txt
from photolib.imported import write_project_document
from photolib.opensfm import import_odm
from photolib.workbook.datasets import data_path

ODM = data_path("odm/PROVENANCE.md").parent
CAMERA = json.loads((ODM / "opensfm" / "reconstruction.json").read_text())[0]["cameras"][
    "v2 dji fc6310r 5472 3648 brown 0.6666"
]
W, H, S = 1368, 912, 1368
FLIP = np.diag([1.0, -1.0, -1.0])
PIXEL = 13.2 / 1368


def colmap_params():
    c = CAMERA
    f = c["focal_x"] * S
    cx, cy = W / 2 + c["c_x"] * S, H / 2 + c["c_y"] * S  # COLMAP: OpenSfM's array position + 0.5
    return f, cx, cy


def project(R, centre, X):
    """OpenCV's Brown-Conrady projection in COLMAP's pixel coordinates (numpy only)."""
    f, cx, cy = colmap_params()
    c = CAMERA
    p = (np.asarray(X) - centre) @ R.T
    x, y = p[:, 0] / p[:, 2], p[:, 1] / p[:, 2]
    r2 = x * x + y * y
    radial = 1 + c["k1"] * r2 + c["k2"] * r2**2 + c["k3"] * r2**3
    xd = x * radial + 2 * c["p1"] * x * y + c["p2"] * (r2 + 2 * x * x)
    yd = y * radial + c["p1"] * (r2 + 2 * y * y) + 2 * c["p2"] * x * y
    return np.column_stack([f * xd + cx, f * yd + cy]), p[:, 2]


@pytest.fixture(scope="module")
def odm():
    return import_odm(ODM)


@pytest.fixture(scope="module")
def ground():
    rng = np.random.default_rng(5)
    return np.column_stack(
        [rng.uniform(292690, 292770, 60), rng.uniform(2731020, 2731110, 60), rng.uniform(80, 100, 60)]
    )


@pytest.fixture(scope="module")
def model(odm, ground, tmp_path_factory):
    folder = tmp_path_factory.mktemp("colmap") / "sparse"
    folder.mkdir()
    return write_model(folder, odm, ground)


def write_model(folder, odm, ground):
    """cameras.txt and images.txt of the ODM block (one FULL_OPENCV camera), the ground points projected."""
    f, cx, cy = colmap_params()
    c = CAMERA
    cams = [
        "# Camera list with one line of data per camera:",
        "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]",
        f"1 FULL_OPENCV {W} {H} {f!r} {f!r} {cx!r} {cy!r} {c['k1']!r} {c['k2']!r} {c['p1']!r} {c['p2']!r} {c['k3']!r} 0 0 0",
    ]
    (folder / "cameras.txt").write_text("\n".join(cams) + "\n")
    lines = [
        "# Image list with two lines of data per image:",
        "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME",
    ]
    for k, (pid, photo) in enumerate(odm.photos.items(), 1):
        R = FLIP @ photolib.rotation_matrix(*photo.angles_deg, unit="deg")
        qx, qy, qz, qw = Rotation.from_matrix(R).as_quat().tolist()
        t = (-R @ photo.centre).tolist()
        lines.append(f"{k} {qw!r} {qx!r} {qy!r} {qz!r} {t[0]!r} {t[1]!r} {t[2]!r} 1 {pid}.tif")
        uv, depth = project(R, photo.centre, ground)
        seen = (depth > 0) & (uv[:, 0] > 0) & (uv[:, 0] < W) & (uv[:, 1] > 0) & (uv[:, 1] < H)
        triples = [f"{u!r} {v!r} {i}" for i, (u, v) in enumerate(uv.tolist()) if seen[i]] + ["10.5 20.5 -1"]
        lines.append(" ".join(triples))
    (folder / "images.txt").write_text("\n".join(lines) + "\n")
    return folder


@pytest.fixture(scope="module")
def imported(model):
    return import_colmap(model, pixel_size=PIXEL)


def test_the_round_trip_gives_back_the_odm_orientation(odm, imported):
    assert imported.crs is None and "own world frame" in imported.notes[0]
    assert set(imported.photos) == set(odm.photos)
    for pid, photo in odm.photos.items():
        back = imported.photos[pid]
        np.testing.assert_allclose(back.centre, photo.centre, rtol=0, atol=1e-6)
        np.testing.assert_allclose(back.angles_deg, photo.angles_deg, rtol=0, atol=1e-9)


def test_the_camera_comes_back_with_the_half_pixel_shift(odm, imported):
    (mine,) = odm.cameras.values()
    back = imported.cameras["1"]
    assert back.lens.kind.value == "rational"
    for key in ("x0", "y0", "f"):
        assert getattr(back.camera, key) == pytest.approx(getattr(mine.camera, key), abs=1e-12), key
    assert {k: back.lens.coefficients[k] for k in mine.lens.coefficients} == pytest.approx(mine.lens.coefficients)
    # without the shift the principal point would be half a pixel (0.0048 mm) off
    K = back.lens.camera_matrix
    f, cx, cy = colmap_params()
    assert (K[0, 2], K[1, 2]) == pytest.approx((cx - 0.5, cy - 0.5), abs=1e-9)


def test_observations_are_colmaps_minus_half_a_pixel_and_photolib_reprojects_them(imported, ground, model):
    assert len(imported.points) >= 20
    rows = (model / "images.txt").read_text().splitlines()
    first = [r for r in rows if not r.startswith("#")][1].split()
    u, v, pid3 = float(first[0]), float(first[1]), first[2]
    assert imported.points[pid3]["100_0005_0142"] == (u - 0.5, v - 0.5)
    lens = imported.cameras["1"].lens
    worst = 0.0
    for q, obs in imported.points.items():
        for pid, (col, row) in obs.items():
            p = imported.photos[pid]
            photo = photolib.Photo(lens.camera, *p.angles_deg, *p.centre, unit="deg")
            x, y = photolib.collinearity(photo, ground[int(q)])
            r, c = lens.photo_to_pixel(x, y)
            worst = max(worst, abs(c - col), abs(r - row))
    assert worst < 1e-6, worst


def test_untriangulated_observations_are_left_out(imported):
    assert all(q != "-1" for q in imported.points)
    assert all(len(obs) >= 2 for obs in imported.points.values())


def test_the_written_project_loads(imported, tmp_path):
    path = tmp_path / "colmap.json"
    write_project_document(imported.document(tmp_path), path)
    project = photolib.load_project(path)
    assert len(project.points) == len(imported.points)


def test_the_document_has_px_points(imported, tmp_path):
    doc = imported.document(tmp_path)
    assert doc["units"] == {"image": "px", "ground": "m", "angles": "deg"} and "crs" not in doc
    q, obs = next(iter(doc["points"].items()))
    assert all(isinstance(v, list) and len(v) == 2 for v in obs.values())
    path = tmp_path / "p.json"
    write_project_document(doc, path)
    assert json.loads(path.read_text()) == doc


def test_a_georegistered_model_takes_crs(model):
    assert import_colmap(model, crs="EPSG:32651", pixel_size=PIXEL).crs == "EPSG:32651"


LINES = {
    "SIMPLE_PINHOLE": ("1 SIMPLE_PINHOLE 800 600 700 400 300", None, {}),
    "PINHOLE": ("2 PINHOLE 800 600 700 700 400 300", None, {}),
    "SIMPLE_RADIAL": ("3 SIMPLE_RADIAL 800 600 700 400 300 -0.1", "brown", {"k1": -0.1}),
    "RADIAL": ("4 RADIAL 800 600 700 400 300 -0.1 0.02", "brown", {"k1": -0.1, "k2": 0.02}),
    "OPENCV": ("5 OPENCV 800 600 700 700 400 300 -0.1 0.02 0.001 -0.002", "brown", {"p1": 0.001, "p2": -0.002}),
    "FULL_OPENCV": (
        "6 FULL_OPENCV 800 600 700 700 400 300 -0.1 0.02 0.001 -0.002 0.003 0.1 0.01 0.001",
        "rational",
        {"k4": 0.1, "k6": 0.001},
    ),
    "OPENCV_FISHEYE": (
        "7 OPENCV_FISHEYE 800 600 700 700 400 300 0.01 -0.002 0.0003 -0.00004",
        "fisheye",
        {"k4": -0.00004},
    ),
}


@pytest.mark.parametrize("model_name", sorted(COLMAP_MODELS))
def test_every_camera_model(model_name):
    line, kind, coefficients = LINES[model_name]
    camera = parse_camera_line(line, pixel_size=0.005)
    assert (camera.lens.kind.value if camera.lens else None) == kind
    assert camera.lens is None or camera.lens.coefficients.items() >= coefficients.items()
    # (400, 300) in COLMAP's coordinates is the centre of an 800 x 600 image: x0 = y0 = 0
    assert (camera.camera.x0, camera.camera.y0, camera.camera.f) == pytest.approx((0.0, 0.0, 3.5), abs=1e-12)
    assert (camera.sensor.width_px, camera.sensor.height_px) == (800, 600)


def test_fx_fy_differ_takes_the_mean_and_says_so():
    camera = parse_camera_line("1 PINHOLE 800 600 700 702 400 300", pixel_size=0.005)
    assert camera.camera.f == pytest.approx(3.505) and "their mean taken" in camera.pixel_size_from


@pytest.mark.parametrize(
    "line, message",
    [
        ("1 FOV 800 600 700 400 300 0.9", "unknown camera model 'FOV' (not a model photolib has)"),
        ("1 WEIRD 800 600 700 400 300", "unknown camera model 'WEIRD'"),
        ("1 PINHOLE 800 600 700 400 300", "a PINHOLE camera has 4 parameters"),
        ("1 PINHOLE 800 600 700 700 400 x", "expected numbers"),
        ("1 PINHOLE 800.5 600 700 700 400 300", "WIDTH and HEIGHT must be positive whole numbers"),
    ],
)
def test_bad_camera_lines(tmp_path, line, message):
    path = tmp_path / "cameras.txt"
    path.write_text(line + "\n")
    with pytest.raises(photolib.InputError, match=re.escape(message)) as e:
        read_cameras_txt(path, pixel_size=0.005)
    assert str(e.value).startswith(f"{path}, line 1: ")


def test_a_binary_model_is_refused_with_the_command_that_converts_it(tmp_path):
    (tmp_path / "cameras.bin").write_bytes(b"\x00\x01")
    with pytest.raises(photolib.InputError, match="colmap model_converter"):
        import_colmap(tmp_path)


def test_an_image_of_an_unknown_camera(tmp_path):
    (tmp_path / "cameras.txt").write_text("1 PINHOLE 800 600 700 700 400 300\n")
    (tmp_path / "images.txt").write_text("1 1 0 0 0 0 0 10 2 a.jpg\n\n")
    with pytest.raises(photolib.InputError, match="camera id 2, not in cameras.txt"):
        import_colmap(tmp_path)
