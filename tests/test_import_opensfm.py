"""Plain OpenSfM reconstructions (topocentric at reference_lla): the round trip through a topocentric
copy of the OpenDroneMap block, the grid convergence against pyproj's, cameras, tracks, odd files.

The topocentric copy is built here independently of photolib's geodesy: UTM -> geocentric by pyproj,
the east-north-up axes at reference_lla written out, and each rotation carried by the *inverse* map
(grid axes at the camera pushed into the topocentric frame by pyproj, orthonormalised by SciPy's polar
decomposition).  Importing it must give back the UTM orientation of the ODM import.
"""

import json
import math

import numpy as np
import pytest
from pyproj import CRS, Proj, Transformer
from scipy.linalg import polar
from scipy.spatial.transform import Rotation

import photolib
from photolib.opensfm import import_odm, import_opensfm, opensfm_lens
from photolib.workbook.datasets import data_path

ODM = data_path("odm/PROVENANCE.md").parent
RECONSTRUCTION = json.loads((ODM / "opensfm" / "reconstruction.json").read_text())[0]
REF = RECONSTRUCTION["reference_lla"]
FLIP = np.diag([1.0, -1.0, -1.0])


def enu_axes(lat, lon):
    p, q = math.radians(lat), math.radians(lon)
    return np.array(
        [
            [-math.sin(q), -math.sin(p) * math.cos(q), math.cos(p) * math.cos(q)],
            [math.cos(q), -math.sin(p) * math.sin(q), math.cos(p) * math.sin(q)],
            [0.0, math.cos(p), math.sin(p)],
        ]
    )


class Topocentric:
    """UTM 51N (E, N, ellipsoidal h) -> OpenSfM's topocentric frame at REF, by pyproj and the ENU axes."""

    def __init__(self):
        self.to_ecef = Transformer.from_crs(CRS("EPSG:32651").to_3d(), CRS("EPSG:4978"), always_xy=True)
        origin = Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
        self.origin = np.array(origin.transform(REF["longitude"], REF["latitude"], REF["altitude"]))
        self.axes = enu_axes(REF["latitude"], REF["longitude"])

    def __call__(self, P):
        P = np.atleast_2d(P)
        X = np.column_stack(self.to_ecef.transform(P[:, 0], P[:, 1], P[:, 2]))
        return (X - self.origin) @ self.axes

    def rotation(self, C, step=10.0):
        """enu0_from_grid at C: central differences of the inverse map, polar factor."""
        probes = np.array([C + step * e for e in np.eye(3)] + [C - step * e for e in np.eye(3)])
        out = self(probes)
        J = (out[:3] - out[3:]).T / (2 * step)
        return polar(J)[0]


def topocentric_reconstruction(odm):
    """The ODM block as OpenSfM would write it: topocentric at REF, shots rebuilt from the UTM orientation."""
    topo = Topocentric()
    shots = {}
    for pid, photo in odm.photos.items():
        M_grid = photolib.rotation_matrix(*photo.angles_deg, unit="deg")
        V = topo.rotation(photo.centre)  # enu0 <- grid
        R = FLIP @ M_grid @ V.T  # camera <- enu0 (OpenCV axes)
        c = topo(photo.centre)[0]
        shots[pid] = {
            "rotation": Rotation.from_matrix(R).as_rotvec().tolist(),
            "translation": (-R @ c).tolist(),
            "camera": "v2 dji fc6310r 5472 3648 brown 0.6666",
        }
    return [{"cameras": RECONSTRUCTION["cameras"], "shots": shots, "reference_lla": REF}]


@pytest.fixture(scope="module")
def odm():
    return import_odm(ODM)


@pytest.fixture(scope="module")
def topocentric_file(odm, tmp_path_factory):
    path = tmp_path_factory.mktemp("topo") / "reconstruction.json"
    path.write_text(json.dumps(topocentric_reconstruction(odm)))
    return path


def test_the_topocentric_round_trip_gives_back_the_utm_orientation(odm, topocentric_file):
    back = import_opensfm(topocentric_file)
    assert back.crs == "EPSG:32651"  # the default: the UTM zone of reference_lla
    worst = [0.0, 0.0]
    for pid, photo in odm.photos.items():
        d_centre = np.abs(back.photos[pid].centre - photo.centre).max()
        d_angles = np.abs(np.subtract(back.photos[pid].angles_deg, photo.angles_deg)).max()
        worst = [max(worst[0], d_centre), max(worst[1], d_angles)]
    assert worst[0] < 1e-6 and worst[1] < 1e-7, worst  # measured: 2e-9 m, 2e-9 deg


def test_ignoring_the_convergence_would_turn_every_photo_by_it(odm, topocentric_file):
    """What a shift-only conversion (orthority's OsfmReader) gives for a topocentric file: every photo turned
    by the convergence (0.856 deg about the vertical), kappa of this oblique photo off by 0.99 deg."""
    shot = json.loads(topocentric_file.read_text())[0]["shots"]["100_0005_0018"]
    naive = FLIP @ Rotation.from_rotvec(shot["rotation"]).as_matrix()
    right = photolib.rotation_matrix(*odm.photos["100_0005_0018"].angles_deg, unit="deg")
    turn = Rotation.from_matrix(naive.T @ right)
    assert math.degrees(turn.magnitude()) == pytest.approx(0.856, abs=0.002)
    assert abs(turn.as_rotvec()[2]) / turn.magnitude() > 0.9999  # about the vertical
    dk = float(photolib.angles_from_matrix(naive, "deg")[2]) - odm.photos["100_0005_0018"].angles_deg[2]
    assert 0.95 < abs(dk) < 1.05


def test_the_rotation_at_the_origin_is_pyprojs_meridian_convergence(tmp_path):
    shot = {"rotation": [0.0, 0.0, 0.0], "translation": [0.0, 0.0, 0.0], "camera": "c"}
    camera = {"projection_type": "perspective", "width": 1000, "height": 1000, "focal": 1.0}
    path = tmp_path / "reconstruction.json"
    path.write_text(json.dumps([{"cameras": {"c": camera}, "shots": {"s": shot}, "reference_lla": REF}]))
    photo = import_opensfm(path).photos["s"]
    gamma = Proj("EPSG:32651").get_factors(REF["longitude"], REF["latitude"]).meridian_convergence
    M = photolib.rotation_matrix(*photo.angles_deg, unit="deg")
    # U (east-north-up -> grid) turns true north east of grid north here (west of the central meridian):
    # M = M_enu U^T with M_enu = FLIP (OpenCV's identity pose) and U^T = R3(gamma), gamma < 0 in pyproj's sign
    assert gamma == pytest.approx(-0.856, abs=1e-3)
    np.testing.assert_allclose(M, FLIP @ photolib.rotation_matrix(0, 0, gamma, unit="deg"), atol=1e-10)
    assert photo.centre[:2] == pytest.approx([292632.0, 2731169.0], abs=1e-6)


def test_a_file_with_odms_reference_says_to_import_the_dataset(topocentric_file):
    notes = " ".join(import_opensfm(topocentric_file).notes)
    assert "whole metres" in notes and "import its dataset folder instead" in notes


def test_another_output_crs(topocentric_file, odm):
    back = import_opensfm(topocentric_file, crs="EPSG:3826")  # TWD97 / TM2 zone 121: Taiwan's grid
    assert back.crs == "EPSG:3826"
    t = Transformer.from_crs("EPSG:32651", "EPSG:3826", always_xy=True)
    p = odm.photos["100_0005_0142"]
    assert back.photos["100_0005_0142"].centre[:2] == pytest.approx(t.transform(*p.centre[:2]), abs=1e-3)


def test_tracks_become_px_tie_observations(tmp_path, odm):
    rec = topocentric_reconstruction(odm)
    rec[0]["points"] = {"7": {"coordinates": [0, 0, 0], "color": [1, 2, 3]}, "8": {"coordinates": [1, 1, 1]}}
    (tmp_path / "reconstruction.json").write_text(json.dumps(rec))
    s = 1368
    rows = [
        ("100_0005_0142", "7", 0.0, 0.0),  # the image centre: (683.5, 455.5)
        ("100_0005_0018", "7", -0.5, -1 / 3),  # the top-left corner of the frame: (-0.5, -0.5)
        ("100_0005_0018", "8", 0.1, 0.1),  # seen once only: left out
        ("100_0005_0140", "9", 0.1, 0.1),  # not triangulated: left out
    ]
    lines = ["OPENSFM_TRACKS_VERSION_v2"] + [
        f"{i}\t{t}\t1\t{x!r}\t{y!r}\t0.004\t1\t2\t3\t-1\t-1" for i, t, x, y in rows
    ]
    (tmp_path / "tracks.csv").write_text("\n".join(lines) + "\n")
    project = import_opensfm(tmp_path / "reconstruction.json")
    assert list(project.points) == ["7"]
    assert project.points["7"]["100_0005_0142"] == (683.5, 455.5)
    assert project.points["7"]["100_0005_0018"] == pytest.approx((-0.5, -0.5), abs=1e-12)
    doc = project.document(tmp_path)
    assert doc["units"]["image"] == "px" and doc["points"]["7"]["100_0005_0142"] == [683.5, 455.5]
    assert s == max(1368, 912)


@pytest.mark.parametrize(
    "entry, kind, coefficients",
    [
        ({"projection_type": "perspective", "focal": 0.8, "k1": -0.1}, "perspective", {"k1": -0.1, "k2": 0.0}),
        (
            {"projection_type": "simple_radial", "focal_x": 0.8, "focal_y": 0.8, "c_x": 0.01, "c_y": 0, "k1": -0.1},
            "brown",
            {"k1": -0.1},
        ),
        ({"projection_type": "radial", "focal_x": 0.8, "focal_y": 0.8, "k1": -0.1, "k2": 0.02}, "brown", {"k2": 0.02}),
        ({"projection_type": "fisheye", "focal": 0.5, "k1": -0.02, "k2": 0.001}, "fisheye", {"k2": 0.001, "k3": 0.0}),
        (
            {"projection_type": "fisheye_opencv", "focal_x": 0.5, "focal_y": 0.5, "c_x": 0, "c_y": 0.02, "k4": 1e-4},
            "fisheye",
            {"k4": 1e-4},
        ),
    ],
)
def test_opensfm_projections(entry, kind, coefficients):
    camera, sensor, lens = opensfm_lens({"width": 1000, "height": 750, **entry}, name="c", pixel_size=0.002)
    assert lens.kind.value == kind and lens.coefficients.items() >= coefficients.items()
    focal = entry.get("focal", entry.get("focal_x"))
    assert camera.f == pytest.approx(focal * 1000 * 0.002)
    assert camera.y0 == pytest.approx(-entry.get("c_y", 0.0) * 2.0)  # y up: c_y (down) changes sign


@pytest.mark.parametrize(
    "entry, message",
    [
        ({"projection_type": "spherical"}, "not one photolib reads"),
        ({"projection_type": "brown", "focal_y": 0.8}, "missing key 'focal_x'"),
        ({"projection_type": "brown", "focal_x": 0.8, "focal_y": 0.7}, "differ"),
        ({"projection_type": "perspective", "focal": "0.8"}, "expected a number"),
    ],
)
def test_bad_cameras(entry, message):
    with pytest.raises(photolib.InputError, match=message):
        opensfm_lens({"width": 1000, "height": 750, **entry}, name="c", pixel_size=0.002)


def test_no_reference_keeps_the_reconstructions_own_frame(tmp_path, odm):
    rec = topocentric_reconstruction(odm)
    del rec[0]["reference_lla"]
    rec.append({"cameras": {}, "shots": {}})
    (tmp_path / "reconstruction.json").write_text(json.dumps(rec))
    project = import_opensfm(tmp_path / "reconstruction.json", pixel_size=0.0024)
    assert project.crs is None and "own frame" in project.notes[0] and "1 further" in " ".join(project.notes)
    assert project.cameras["dji fc6310r 5472 3648 brown 0.6666"].pixel_size_from == "--pixel-size"
