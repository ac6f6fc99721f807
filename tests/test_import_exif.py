"""EXIF/XMP: the DJI tags of the OpenDroneMap photos, the gimbal convention, the rough orientation against
ODM's adjusted one, JPEG files (written with Pillow) and photos without the tags."""

import numpy as np
import pytest
from PIL import Image

import photolib
from photolib.exif import gimbal_matrix, import_exif, pix4d_matrix, pixel_size_for, read_photo_tags
from photolib.opensfm import import_odm
from photolib.workbook.datasets import data_path

ODM = data_path("odm/PROVENANCE.md").parent
PHOTOS = sorted((ODM / "images").glob("*.tif"))


def lla_rpy():
    rows = [line.split() for line in (ODM / "io" / "odm_lla_rpy.csv").read_text().splitlines()[1:]]
    return {r[0][:-4]: [float(v) for v in r[1:7]] for r in rows}


@pytest.fixture(scope="module")
def rough():
    return import_exif(PHOTOS)


def test_the_tags_are_those_orthority_read_into_its_csv():
    for path in PHOTOS:
        tags = read_photo_tags(path)
        lat, lon, alt, roll, pitch, yaw = lla_rpy()[path.stem]
        assert tags.gps == pytest.approx((lat, lon, alt), abs=1e-9)
        assert tags.gimbal == pytest.approx((roll, pitch - 90, yaw), abs=1e-9)  # orthority: Pix4D pitch = DJI + 90
        assert (tags.make, tags.model, tags.full_size, tags.focal_mm) == ("DJI", "FC6310R", (5472, 3648), 8.8)
        assert tags.dewarp[:2] == (3657.02, 3650.62) and not tags.dewarped
        assert (tags.width_px, tags.height_px) == (1368, 912)


def test_the_gimbal_convention():
    # nadir, yaw 0: the image's top (y) to the north, its right (x) to the east
    np.testing.assert_allclose(gimbal_matrix(0, -90, 0), np.eye(3), atol=1e-15)
    # nadir, yaw 90 (heading east): image top to the east, image right to the south
    M = gimbal_matrix(0, -90, 90)
    np.testing.assert_allclose(M[1], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(M[0], [0, -1, 0], atol=1e-15)
    # pitch -60, yaw 0: looking north, 30 degrees off nadir; the optical axis is -M[2]
    np.testing.assert_allclose(-gimbal_matrix(0, -60, 0)[2], [0, 0.5, -np.sqrt(3) / 2], atol=1e-15)
    # roll 10 about the optical axis, looking north at the horizon: the image's right side goes down
    M = gimbal_matrix(10, 0, 0)
    np.testing.assert_allclose(-M[2], [0, 1, 0], atol=1e-15)
    assert M[0][2] < 0 and M[0][0] == pytest.approx(np.cos(np.radians(10)))
    # photolib's angles: a nadir photo heading east has kappa = -90 (M = R3(kappa))
    assert photolib.angles_from_matrix(gimbal_matrix(0, -90, 90), "deg")[2] == pytest.approx(-90)


def test_pix4d_is_dji_with_pitch_plus_90_when_the_roll_is_0():
    for pitch, yaw in ((-60, 92.9), (-90, -175.8), (-30, 12.0)):
        np.testing.assert_allclose(pix4d_matrix(0, pitch + 90, yaw), gimbal_matrix(0, pitch, yaw), atol=1e-14)


def test_the_rough_orientation_is_within_5_cm_and_1_2_degrees_of_odms(rough):
    odm = import_odm(ODM)
    d_xyz = np.array([np.abs(rough.photos[p].centre - odm.photos[p].centre).max() for p in odm.photos])
    d_opk = np.array(
        [np.abs(np.subtract(rough.photos[p].angles_deg, odm.photos[p].angles_deg)).max() for p in odm.photos]
    )
    # measured: 0.047 m and 1.16 deg at worst (RTK GPS; the gimbal's angles, not the camera's adjusted ones)
    assert d_xyz.max() < 0.06 and d_opk.max() < 1.25, (d_xyz, d_opk)
    assert d_opk.max() > 0.3  # rough indeed: not the adjusted angles


def test_the_rough_project_says_so(rough, tmp_path):
    doc = rough.document(tmp_path)
    assert rough.rough and doc["source"]["rough"] is True and doc["title"].startswith("ROUGH")
    assert "ROUGH orientation" in doc["note"] and doc["crs"] == "EPSG:32651"
    assert any(line.startswith("ROUGH orientation") for line in rough.summary())
    (camera,) = doc["cameras"].values()
    assert camera["lens"]["model"] == "brown" and camera["lens"]["k1"] == -0.267098  # DJI's DewarpData
    assert camera["sensor"]["pixel_size"] == 13.2 / 1368
    assert (tmp_path / doc["photos"]["100_0005_0018"]["image"]).resolve() == PHOTOS[0].resolve()


def test_the_dewarp_camera_is_djis_calibration_scaled_to_the_image(rough):
    (camera,) = rough.cameras.values()
    fx, fy, cx, cy = 3657.02, 3650.62, -4.03, 23.1  # px of the 5472 x 3648 frame
    p = 13.2 / 1368
    assert camera.camera.f == pytest.approx((fx + fy) / 2 / 5472 * 1368 * p, rel=1e-12)
    assert (camera.camera.x0, camera.camera.y0) == pytest.approx((cx / 4 * p, -cy / 4 * p), rel=1e-12)


def jpeg(path, *, gimbal=True, gps_in_xmp=False):
    im = Image.new("RGB", (64, 48))
    exif = Image.Exif()
    exif[0x010F], exif[0x0110] = "Acme", "Cam 1"
    ifd = exif.get_ifd(0x8769)
    ifd[0x920A], ifd[0xA002], ifd[0xA003] = 4.0, 640, 480  # focal length 4 mm, full frame 640 x 480
    ifd[0xA20E], ifd[0xA210] = 2000.0, 3  # focal-plane resolution: 2000 px/cm = 5 um pixels at 640 px
    gps = exif.get_ifd(0x8825)
    gps[1], gps[2], gps[3], gps[4], gps[5], gps[6] = "S", (33.0, 40.0, 18.5), "E", (24.0, 24.0, 21.0), b"\x00", 1234.5
    attrs = 'drone-dji:GimbalRollDegree="+0.00" drone-dji:GimbalPitchDegree="-90.0" drone-dji:GimbalYawDegree="45"'
    attrs = (attrs if gimbal else "") + (
        ' drone-dji:GpsLatitude="-33.5" drone-dji:GpsLongtitude="24.5" drone-dji:AbsoluteAltitude="+100"'
        if gps_in_xmp
        else ""
    )
    xmp = (
        '<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
        f'<rdf:Description xmlns:drone-dji="http://www.dji.com/drone-dji/1.0/" {attrs}/></rdf:RDF></x:xmpmeta>'
    )
    im.save(path, exif=exif, xmp=xmp.encode())
    return path


def test_a_jpeg_with_exif_gps_and_a_gimbal(tmp_path):
    tags = read_photo_tags(jpeg(tmp_path / "a.jpg"))
    assert tags.gps == pytest.approx((-(33 + 40 / 60 + 18.5 / 3600), 24 + 24 / 60 + 21 / 3600, 1234.5))
    assert tags.focal_plane_px_per_mm == 200.0 and tags.gimbal == (0.0, -90.0, 45.0)
    project = import_exif([tmp_path / "a.jpg"])
    assert project.crs == "EPSG:32735"  # UTM 35S
    (camera,) = project.cameras.values()
    assert camera.sensor.pixel_size == pytest.approx(640 / 200 / 64)  # 5 um at 640 px, the image is 64 px wide
    assert camera.camera.f == pytest.approx(4.0) and camera.lens is None
    assert camera.pixel_size_from.startswith("EXIF FocalPlaneXResolution of a.jpg")
    kappa = project.photos["a"].angles_deg[2]
    assert kappa == pytest.approx(-45, abs=1.5)  # heading 45: kappa -45 plus the grid convergence


def test_xmp_gps_wins_over_exif(tmp_path):
    assert read_photo_tags(jpeg(tmp_path / "b.jpg", gps_in_xmp=True)).gps == (-33.5, 24.5, 100.0)


def test_a_photo_without_gimbal_angles_is_named(tmp_path):
    path = jpeg(tmp_path / "c.jpg", gimbal=False)
    with pytest.raises(photolib.InputError, match=f"{path}: no gimbal angles"):
        import_exif([path])


def test_not_a_photo(tmp_path):
    (tmp_path / "d.jpg").write_bytes(b"not a jpeg")
    with pytest.raises(photolib.InputError, match="not a JPEG file"):
        read_photo_tags(tmp_path / "d.jpg")
    (tmp_path / "e.tif").write_bytes(b"II*\x00garbage")
    with pytest.raises(photolib.InputError, match="cannot read the photo's tags"):
        read_photo_tags(tmp_path / "e.tif")


def test_the_pixel_size_order():
    assert pixel_size_for(0.004, "FC6310R", 1368, 912) == (0.004, "--pixel-size")
    assert pixel_size_for(None, "FC6310R", 1368, 912)[0] == 13.2 / 1368
    assert pixel_size_for(None, None, 1368, 912, PHOTOS[0])[0] == 13.2 / 1368  # the model from the photo's EXIF
    assert pixel_size_for(None, None, 100, 100)[1].startswith("default 0.005 mm")
