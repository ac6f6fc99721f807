"""The OpenDroneMap import (data/odm) against orthority's conversion of the same reconstruction.

orthority's ``io/odm_xyz_opk.csv`` holds the exterior orientation it derived from the same
``reconstruction.json``, printed to 3 decimals (mm, 1e-3 degrees); the import agrees with it to
half a unit of that last digit.  Beyond the print, the import is compared with orthority's formulas
(``_cv_ext_to_oty_ext``: R = Rodrigues(r)^T, centre = -R t + offset, R' = R diag(1, -1, -1), omega =
atan2(-R'23, R'33), phi = asin(R'13), kappa = atan2(-R'12, R'11)) written here independently with SciPy.
"""

import json
import math

import numpy as np
import pytest
from pyproj import Transformer
from scipy.spatial.transform import Rotation

import photolib
from photolib.brown import to_opensfm
from photolib.imported import table_pixel_size
from photolib.lenses import lens_model_from_dict
from photolib.opensfm import import_odm, read_reconstruction
from photolib.sensor import sensor_from_dict
from photolib.workbook.datasets import data_path

ODM = data_path("odm/PROVENANCE.md").parent
RECONSTRUCTION = json.loads((ODM / "opensfm" / "reconstruction.json").read_text())[0]


def orthority_csv(name):
    rows = [line.split() for line in (ODM / "io" / name).read_text().splitlines()]
    header = [h.strip("'") for h in rows[0]]
    return {r[0].strip("'").removesuffix(".tif"): dict(zip(header[1:], r[1:])) for r in rows[1:]}


@pytest.fixture(scope="module")
def odm():
    return import_odm(ODM)


def orthority_formulas(shot, offset):
    """orthority's OsfmReader conversion, independently (SciPy's rotation vector)."""
    R = Rotation.from_rotvec(shot["rotation"]).as_matrix().T
    xyz = -R @ np.array(shot["translation"]) + offset
    Rp = R @ np.diag([1.0, -1.0, -1.0])
    opk = np.degrees([math.atan2(-Rp[1, 2], Rp[2, 2]), math.asin(Rp[0, 2]), math.atan2(-Rp[0, 1], Rp[0, 0])])
    return xyz, opk


def test_the_reference_point_lands_on_whole_metres_of_utm():
    ref = RECONSTRUCTION["reference_lla"]
    E, N = Transformer.from_crs("EPSG:4326", "EPSG:32651", always_xy=True).transform(ref["longitude"], ref["latitude"])
    assert abs(E - 292632) < 1e-6 and abs(N - 2731169) < 1e-6  # PROVENANCE.md: exactly (292632, 2731169)


def test_centres_and_angles_agree_with_orthoritys_csv_to_its_printed_digits(odm):
    csv = orthority_csv("odm_xyz_opk.csv")
    assert set(csv) == set(odm.photos)
    worst = [0.0, 0.0]
    for pid, row in csv.items():
        photo = odm.photos[pid]
        dxyz = photo.centre - [float(row[k]) for k in ("x", "y", "z")]
        dopk = np.subtract(photo.angles_deg, [float(row[k]) for k in ("omega", "phi", "kappa")])
        worst = [max(worst[0], np.abs(dxyz).max()), max(worst[1], np.abs(dopk).max())]
    # 3 decimals printed: the rounding is the whole difference (measured: 0.50 mm, 0.00050 deg)
    assert worst[0] <= 0.0005 + 1e-9 and worst[1] <= 0.0005 + 1e-9, worst


def test_centres_and_angles_agree_with_orthoritys_formulas_to_1e9(odm):
    offset = np.array([292632.0, 2731169.0, 0.0])
    for pid, shot in RECONSTRUCTION["shots"].items():
        xyz, opk = orthority_formulas(shot, offset)
        np.testing.assert_allclose(odm.photos[pid].centre, xyz, rtol=0, atol=1e-9)
        np.testing.assert_allclose(odm.photos[pid].angles_deg, opk, rtol=0, atol=1e-9)


def test_the_rotation_is_diag_1_m1_m1_times_opensfms(odm):
    for pid, shot in RECONSTRUCTION["shots"].items():
        R = Rotation.from_rotvec(shot["rotation"]).as_matrix()
        M = photolib.rotation_matrix(*odm.photos[pid].angles_deg, unit="deg")
        np.testing.assert_allclose(M, np.diag([1.0, -1.0, -1.0]) @ R, atol=1e-14)
        c = -R.T @ np.array(shot["translation"])
        np.testing.assert_allclose(odm.photos[pid].centre, c + [292632.0, 2731169.0, 0.0], atol=1e-9)


def test_the_camera_is_exact_and_reversible(odm):
    (cam,) = odm.cameras.values()
    entry = RECONSTRUCTION["cameras"]["v2 dji fc6310r 5472 3648 brown 0.6666"]
    assert cam.id == "dji fc6310r 5472 3648 brown 0.6666"
    assert cam.sensor.pixel_size == 13.2 / 1368  # FC6310R: 13.2 mm / 5472 px, x 4 for the 1368 px frames
    assert cam.pixel_size_from.startswith("camera table: DJI Phantom 4 RTK camera FC6310R")
    back = to_opensfm(cam.lens)
    for key in ("focal_x", "focal_y", "c_x", "c_y", "k1", "k2", "k3", "p1", "p2"):
        assert back[key] == pytest.approx(entry[key], rel=1e-15, abs=1e-18), key
    assert (back["width"], back["height"]) == (1368, 912)


def test_the_lens_entry_reads_back_with_lens_model_from_dict(odm):
    doc = odm.document(ODM)
    (entry,) = doc["cameras"].values()
    assert entry["lens"]["model"] == "brown" and set(entry["lens"]) == {"model", "k1", "k2", "k3", "p1", "p2"}
    camera = photolib.Camera(entry["x0"], entry["y0"], entry["f"])
    lens = lens_model_from_dict(entry["lens"], camera, sensor_from_dict(entry["sensor"]))
    assert lens.coefficients == {
        k: RECONSTRUCTION["cameras"]["v2 dji fc6310r 5472 3648 brown 0.6666"][k] for k in lens.coefficients
    }


def test_the_document_has_the_projects_conventions(odm, tmp_path):
    doc = odm.document(tmp_path)
    assert doc["crs"] == "EPSG:32651" and doc["units"] == {"image": "mm", "ground": "m", "angles": "deg"}
    assert doc["source"] == {"kind": "odm", "path": str(ODM), "rough": False}
    photo = doc["photos"]["100_0005_0018"]
    assert set(photo) == {"camera", "omega", "phi", "kappa", "X0", "Y0", "Z0", "image"}
    assert (tmp_path / photo["image"]).resolve() == (ODM / "images" / "100_0005_0018.tif").resolve()
    assert "(292632.000, 2731169.000, 0)" in doc["note"] and "Warning" not in doc["note"]
    assert "projects to (292632.0000, 2731169.0000), whole metres as ODM writes it (checked to 1 mm)" in doc["note"]


def test_the_written_project_loads_and_intersects(odm, tmp_path):
    from photolib.imported import write_project_document

    path = tmp_path / "odm.json"
    write_project_document(odm.document(tmp_path), path)
    project = photolib.load_project(path)
    assert project.crs == "EPSG:32651" and set(project.photos) == set(odm.photos)
    p = project.photos["100_0005_0140"]
    assert p.centre == pytest.approx(odm.photos["100_0005_0140"].centre, abs=1e-9)
    assert project.sensor("100_0005_0140").pixel_size == 13.2 / 1368


def test_another_crs_is_reached_exactly(odm):
    # UTM 50N: the same photos, moved with the grid convergence of zone 50 (about 0.86 + 2.5 deg away)
    other = import_odm(ODM, crs="EPSG:32650")
    assert other.crs == "EPSG:32650"
    t = Transformer.from_crs("EPSG:32651", "EPSG:32650", always_xy=True)
    for pid, photo in odm.photos.items():
        x, y = t.transform(*photo.centre[:2])
        assert other.photos[pid].centre[:2] == pytest.approx([x, y], abs=1e-6)
        dk = other.photos[pid].angles_deg[2] - photo.angles_deg[2]
        assert 2.0 < abs(dk) < 3.5  # the difference of the two zones' convergences


def test_the_camera_table():
    assert table_pixel_size("FC6310R", 5472, 3648)[0] == pytest.approx(0.0024123, abs=1e-7)
    assert table_pixel_size("FC6310R", 1368, 800) is None  # a crop: another aspect
    assert table_pixel_size("Canon EOS 5D", 5472, 3648) is None


def test_read_reconstruction_gives_photolibs_rotation():
    rec = read_reconstruction(ODM / "opensfm" / "reconstruction.json")
    assert rec.reference == (24.680944366323203, 120.9505624780138, 0.0) and rec.others == 0
    M, centre, camera = rec.shots["100_0005_0142"]
    assert camera == "v2 dji fc6310r 5472 3648 brown 0.6666" and M.shape == (3, 3)
    assert abs(np.linalg.det(M) - 1) < 1e-12


@pytest.fixture
def odm_copy(tmp_path):
    import shutil

    folder = tmp_path / "odm"
    shutil.copytree(ODM, folder, ignore=shutil.ignore_patterns("images"))
    return folder


def test_the_crs_from_coords_txt_or_the_utm_zone(odm_copy):
    (odm_copy / "odm_dem" / "dsm.tif").unlink()
    (odm_copy / "odm_georeferencing").mkdir()
    (odm_copy / "odm_georeferencing" / "coords.txt").write_text("WGS84 UTM 51N\n292632 2731169\n")
    project = import_odm(odm_copy)
    assert project.crs == "EPSG:32651" and "odm_georeferencing/coords.txt" in project.notes[0]
    (odm_copy / "odm_georeferencing" / "coords.txt").unlink()
    project = import_odm(odm_copy)
    assert project.crs == "EPSG:32651" and "the UTM zone of reference_lla (no DSM found)" in project.notes[0]
    assert project.photos["100_0005_0018"].image is None


def test_a_reference_off_whole_metres_is_said(odm_copy):
    path = odm_copy / "opensfm" / "reconstruction.json"
    doc = json.loads(path.read_text())
    doc[0]["reference_lla"]["latitude"] += 1e-6  # 0.11 m north
    path.write_text(json.dumps(doc))
    notes = " ".join(import_odm(odm_copy).notes)
    assert "Warning: reference_lla projects to" in notes and "not to whole metres" in notes
