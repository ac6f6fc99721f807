"""orthority's parameter files: the NGI block (its real YAML and the legacy space-separated exterior file),
orthority's CSV and GeoJSON forms written from data/ngi.json, its real CSV of the OpenDroneMap block
(quoted, space-separated) and its roll/pitch/yaw CSV (rough), and bad files."""

import json
import math
import re

import numpy as np
import pytest

import photolib
from photolib.exif import import_exif
from photolib.opensfm import import_odm
from photolib.orthority_files import import_orthority, read_exterior_csv, read_interior_yaml
from photolib.workbook.datasets import data_path

NGI = json.loads(data_path("ngi.json").read_text())
NGI_DIR = data_path("ngi/dem.tif").parent
YAML = NGI_DIR / "ngi_int_param.yaml"
ODM = data_path("odm/PROVENANCE.md").parent
ODM_YAML = """\
dji fc6310r 5472 3648 brown 0.6666:
    type: brown
    im_size: [1368, 912]
    focal_len: 0.6664614123723713
    cx: -0.0015460447606643697
    cy: 0.004751874732641298
    k1: -0.2640629100413887
    k2: 0.10188934223670705
    p1: 0.0007345906274317972
    p2: 0.0002595206713083041
    k3: -0.02581956399353581
"""


def ngi_photo(pid):
    return NGI["photos"][pid.split("_")[4]]


def assert_ngi(project, atol_m=1e-9, atol_deg=1e-9):
    assert len(project.photos) == 4
    for pid, photo in project.photos.items():
        ref = ngi_photo(pid)
        assert photo.centre == pytest.approx([ref[k] for k in ("X0", "Y0", "Z0")], abs=atol_m)
        assert photo.angles_deg == pytest.approx([ref[k] for k in ("omega", "phi", "kappa")], abs=atol_deg)
        assert photo.image == NGI_DIR / file_name(ref["image"])


def file_name(image):
    """The file name of a project file's "image" (a path with / separators)."""
    return image.split("/")[-1]


def test_the_ngi_yaml_and_the_legacy_exterior_file_give_data_ngi_json():
    project = import_orthority(YAML, NGI_DIR / "camera_pos_ori.txt")
    assert_ngi(project)
    (camera,) = project.cameras.values()
    assert (camera.camera.f, camera.sensor.pixel_size, camera.lens) == (120.0, 0.144, None)
    assert project.crs is None and "No CRS" in " ".join(project.notes)


def test_crs_from_the_prj_text():
    crs = (NGI_DIR / "ngi_xyz_opk.prj").read_text().strip()
    project = import_orthority(YAML, NGI_DIR / "camera_pos_ori.txt", crs=crs)
    assert project.crs == " ".join(crs.split())  # Lo25 on WGS 84 has no EPSG code: kept as written
    assert_ngi(project)


def test_orthoritys_csv_with_a_header_and_a_prj_file(tmp_path):
    lines = ["filename,x,y,z,omega,phi,kappa"]
    for p in NGI["photos"].values():
        name = file_name(p["image"])[:-4]
        lines.append(",".join([name] + [f"{p[k]:.6f}" for k in ("X0", "Y0", "Z0", "omega", "phi", "kappa")]))
    (tmp_path / "ngi_xyz_opk.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "ngi_xyz_opk.prj").write_text((NGI_DIR / "ngi_xyz_opk.prj").read_text())
    project = import_orthority(YAML, tmp_path / "ngi_xyz_opk.csv", images=NGI_DIR)
    assert project.crs.startswith("+proj=tmerc +lat_0=0 +lon_0=25")
    assert_ngi(project, atol_m=1e-6, atol_deg=1e-6)


def test_orthoritys_geojson_with_radians(tmp_path):
    features = []
    for p in NGI["photos"].values():
        props = {
            "filename": file_name(p["image"])[:-4],
            "camera": "Integraph DMC",
            "xyz": [p["X0"], p["Y0"], p["Z0"]],
            "opk": [math.radians(p[k]) for k in ("omega", "phi", "kappa")],
        }
        features.append(
            {"type": "Feature", "properties": props, "geometry": {"type": "Point", "coordinates": [0, 0, 0]}}
        )
    world = "+proj=tmerc +lat_0=0 +lon_0=25 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs"
    path = tmp_path / "ngi_ext_param.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "world_crs": world, "features": features}))
    project = import_orthority(YAML, path, images=NGI_DIR)
    assert project.crs == world
    assert_ngi(project, atol_deg=1e-12)


def test_orthoritys_odm_csv_gives_the_odm_import_to_its_printed_digits(tmp_path):
    (tmp_path / "odm.yaml").write_text(ODM_YAML)
    project = import_orthority(
        tmp_path / "odm.yaml", ODM / "io" / "odm_xyz_opk.csv", crs="EPSG:32651", pixel_size=13.2 / 1368
    )
    odm = import_odm(ODM)
    assert project.crs == "EPSG:32651"
    for pid, photo in odm.photos.items():
        assert project.photos[pid].centre == pytest.approx(photo.centre, abs=0.0005 + 1e-9)
        assert project.photos[pid].angles_deg == pytest.approx(photo.angles_deg, abs=0.0005 + 1e-9)
    mine, theirs = next(iter(odm.cameras.values())), project.cameras["dji fc6310r 5472 3648 brown 0.6666"]
    for key in ("x0", "y0", "f"):
        assert getattr(theirs.camera, key) == pytest.approx(getattr(mine.camera, key), rel=1e-15)
    assert theirs.lens.coefficients == mine.lens.coefficients


def test_orthoritys_roll_pitch_yaw_csv_is_rough_and_is_the_exif_orientation(tmp_path):
    (tmp_path / "odm.yaml").write_text(ODM_YAML)
    rough = import_orthority(tmp_path / "odm.yaml", ODM / "io" / "odm_lla_rpy.csv")
    assert rough.rough and rough.crs == "EPSG:32651" and "ROUGH" in " ".join(rough.notes)
    exif = import_exif(sorted((ODM / "images").glob("*.tif")))
    odm = import_odm(ODM)
    for pid, photo in exif.photos.items():  # the CSV's numbers are the tags' (pitch + 90, Pix4D's convention)
        assert rough.photos[pid].centre == pytest.approx(photo.centre, abs=1e-6)
        assert rough.photos[pid].angles_deg == pytest.approx(photo.angles_deg, abs=1e-6)
        assert np.abs(rough.photos[pid].centre - odm.photos[pid].centre).max() < 0.06
        assert np.abs(np.subtract(rough.photos[pid].angles_deg, odm.photos[pid].angles_deg)).max() < 1.25


def test_the_csv_dialects(tmp_path):
    text = "'filename' 'x' 'y' 'z' 'omega' 'phi' 'kappa' 'camera'\n'a' 1 2 3 0.1 0.2 0.3 'cam one'\n"
    (tmp_path / "e.csv").write_text(text)
    (row,) = read_exterior_csv(tmp_path / "e.csv")
    assert (row.name, row.camera, row.position, row.angles) == ("a", "cam one", (1.0, 2.0, 3.0), (0.1, 0.2, 0.3))
    (tmp_path / "t.csv").write_text("filename\tx\ty\tz\tomega\tphi\tkappa\nb.tif\t1\t2\t3\t0.1\t0.2\t0.3\n")
    assert read_exterior_csv(tmp_path / "t.csv")[0].name == "b.tif"
    (tmp_path / "r.csv").write_text("c;1;2;3;0.1;0.2;3.0\n")
    assert read_exterior_csv(tmp_path / "r.csv", radians=True)[0].angles[2] == pytest.approx(math.degrees(3.0))


def write_yaml(tmp_path, text):
    path = tmp_path / "cams.yaml"
    path.write_text(text)
    return path


def test_opencv_cameras(tmp_path):
    text = "c:\n  type: opencv\n  im_size: [400, 300]\n  focal_len: 0.8\n  k1: -0.1\n  k4: 0.05\n"
    (cam,) = read_interior_yaml(write_yaml(tmp_path, text), pixel_size=0.01).values()
    assert cam.lens.kind.value == "rational" and cam.lens.k4 == 0.05 and cam.camera.f == pytest.approx(3.2)
    text = "c:\n  type: opencv\n  im_size: [400, 300]\n  focal_len: 0.8\n  k1: -0.1\n"
    assert next(iter(read_interior_yaml(write_yaml(tmp_path, text)).values())).lens.kind.value == "brown"
    text = "type: fisheye\nim_size: [400, 300]\nfocal_len: 0.5\nk1: 0.01\nname: fish\n"  # the flat form
    cams = read_interior_yaml(write_yaml(tmp_path, text))
    assert list(cams) == ["fish"] and cams["fish"].lens.kind.value == "fisheye"


@pytest.mark.parametrize(
    "text, message",
    [
        ("c:\n  type: opencv\n  im_size: [400, 300]\n  focal_len: 0.8\n  s1: 0.01\n", "no thin-prism or tilt terms"),
        ("c:\n  type: rpc\n  im_size: [400, 300]\n  focal_len: 0.8\n", 'type "rpc" is not one photolib reads'),
        ("c:\n  type: brown\n  im_size: [400, 300]\n", "missing key 'focal_len'"),
        ("c:\n  type: brown\n  im_size: [400, 300]\n  focal_len: 0.8\n  k9: 1\n", "unknown parameter(s) k9"),
        ("c:\n  type: pinhole\n  im_size: [400, 300]\n  focal_len: 8\n  sensor_size: [4, 4]\n", "non-square pixels"),
        ("c: [1, 2\n", "not a YAML file"),
    ],
)
def test_bad_interior_files(tmp_path, text, message):
    path = write_yaml(tmp_path, text)
    with pytest.raises(photolib.InputError, match=re.escape(message)) as e:
        read_interior_yaml(path)
    assert str(e.value).startswith(str(path))


def test_a_photo_of_an_unknown_camera(tmp_path):
    (tmp_path / "e.csv").write_text("filename,x,y,z,omega,phi,kappa,camera\na,1,2,3,0,0,0,other\n")
    with pytest.raises(photolib.InputError, match="has the camera 'other'"):
        import_orthority(YAML, tmp_path / "e.csv")


def test_latitude_longitude_with_omega_phi_kappa_needs_the_crs(tmp_path):
    (tmp_path / "e.csv").write_text("filename,latitude,longitude,altitude,omega,phi,kappa\na,24.68,120.95,100,0,0,0\n")
    with pytest.raises(photolib.InputError, match="give --crs"):
        import_orthority(YAML, tmp_path / "e.csv")
    project = import_orthority(YAML, tmp_path / "e.csv", crs="EPSG:32651")
    assert project.photos["a"].angles_deg == (0.0, 0.0, 0.0)
