"""The methods on distorted photos: a lens model wherever a sensor maps pixels (orthophoto, rectification)."""

import io
import json
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage
from skimage.registration import phase_cross_correlation

from photolib.brown import BrownConrady
from photolib.ortho import orthophoto
from photolib.rasterfile import read_geotiff
from photolib.rectify import rectify_image_space, rectify_object_space
from photolib.workbook.scene import load_scene

ODM = Path(__file__).resolve().parents[1] / "data" / "odm"


@pytest.fixture(scope="module")
def scene():
    return load_scene("1", cache=False)


@pytest.fixture(scope="module")
def distorted(scene):
    """The scene's photo as a lens with k1 = -0.05 (about 11 px at the corners) would have taken it:
    each distorted pixel takes the undistorted image at the sensor position of its ideal photo mm."""
    lens = BrownConrady(scene.photo.camera, scene.sensor, k1=-0.05, p1=0.001)
    rr, cc = np.mgrid[0 : scene.sensor.height_px, 0 : scene.sensor.width_px].astype(float)
    x, y = lens.pixel_to_photo(rr, cc)
    r, c = scene.sensor.photo_to_pixel(x, y)
    image = ndimage.map_coordinates(scene.image.astype(np.float64), [r, c], order=3, mode="nearest")
    image = np.clip(np.rint(image), 0, 255).astype(scene.image.dtype)
    return lens, image, np.hypot(r - rr, c - cc).max()


def _tile_shifts(a, b, valid, size=48, n=6):
    out = []
    H, W = a.shape
    for i in range(n):
        for j in range(n):
            r0, c0 = (H - size) * i // (n - 1), (W - size) * j // (n - 1)
            sl = (slice(r0, r0 + size), slice(c0, c0 + size))
            if valid[sl].all():
                shift, _, _ = phase_cross_correlation(a[sl].astype(float), b[sl].astype(float), upsample_factor=100)
                out.append(shift)
    return np.array(out)


def test_orthophoto_of_a_distorted_photo_through_its_lens_matches_the_undistorted_one(scene, distorted):
    lens, image, worst = distorted
    assert worst > 8  # px: the distortion is not small
    ref = orthophoto(scene.photo, scene.sensor, scene.image, scene.dem)
    o = orthophoto(scene.photo, lens, image, scene.dem, grid=ref.georef)
    both = ref.valid & o.valid
    assert both.sum() > 0.9 * ref.valid.sum()
    shifts = _tile_shifts(ref.image, o.image, both)
    assert len(shifts) >= 12 and np.abs(shifts).max() < 0.15, shifts
    assert np.corrcoef(ref.image[both], o.image[both])[0, 1] > 0.97
    # the negative control: the same distorted pixels through the sensor alone (a pinhole) are off by pixels
    pinhole = orthophoto(scene.photo, scene.sensor, image, scene.dem, grid=ref.georef)
    assert np.abs(_tile_shifts(ref.image, pinhole.image, ref.valid & pinhole.valid)).max() > 2.0


def test_object_space_rectification_through_the_lens(scene, distorted):
    lens, image, _ = distorted
    ref = rectify_object_space(scene.photo, scene.sensor, scene.image, dem=scene.dem)
    r = rectify_object_space(scene.photo, lens, image, dem=scene.dem, grid=ref.georef)
    both = ref.valid & r.valid
    shifts = _tile_shifts(ref.image, r.image, both)
    assert len(shifts) >= 12 and np.abs(shifts).max() < 0.15, shifts


def test_image_space_rectification_through_the_lens(scene, distorted):
    lens, image, _ = distorted
    ref = rectify_image_space(scene.photo, scene.sensor, scene.image)
    v = rectify_image_space(scene.photo, lens, image)
    # both grids sit on multiples of the pixel size in the vertical photo's plane: align them by whole pixels
    dc = round((ref.photo_from_pixel[0, 2] - v.photo_from_pixel[0, 2]) / ref.pixel_size)
    dr = round((v.photo_from_pixel[1, 2] - ref.photo_from_pixel[1, 2]) / ref.pixel_size)
    assert dc >= 0 and dr >= 0  # the lens's frame holds the sensor's
    a = v.image[dr : dr + ref.image.shape[0], dc : dc + ref.image.shape[1]]
    ok = v.valid[dr : dr + ref.image.shape[0], dc : dc + ref.image.shape[1]] & ref.valid
    shifts = _tile_shifts(ref.image, a, ok)
    assert len(shifts) >= 12 and np.abs(shifts).max() < 0.15, shifts
    plain = rectify_image_space(scene.photo, scene.sensor, image)
    assert np.abs(_tile_shifts(ref.image, plain.image, ref.valid & plain.valid)).max() > 2.0


def _odm_ortho(tmp_path, project, photo, name):
    from photolib.cli import main

    out = tmp_path / name
    argv = ["ortho", str(project), "--photo", photo, "--image", str(ODM / "images" / f"{photo}.tif")]
    argv += ["--dem", str(ODM / "odm_dem" / "dsm.tif"), "--out", str(out), "--gsd", "0.25"]
    argv += ["--bounds", "292780", "2730940", "292870", "2731040"]  # inside the DSM, seen by both
    assert main(argv, stdout=io.StringIO(), stderr=io.StringIO()) == 0
    return read_geotiff(out)


def _grey_shifts(a, b):
    va, vb = (a.data > 0).all(-1), (b.data > 0).all(-1)
    A, B = a.data.astype(float).mean(-1), b.data.astype(float).mean(-1)
    shifts, size = [], 40
    for r0 in range(0, A.shape[0] - size, size // 2):
        for c0 in range(0, A.shape[1] - size, size // 2):
            sl = (slice(r0, r0 + size), slice(c0, c0 + size))
            both = va[sl] & vb[sl]
            if both.mean() > 0.9 and A[sl][both].std() > 5:  # the few masked cells filled with the tile's mean
                ta, tb = (np.where(both, t[sl], t[sl][both].mean()) for t in (A, B))
                shifts.append(phase_cross_correlation(ta, tb, upsample_factor=20)[0])
    return np.array(shifts)


def test_odm_orthophotos_of_two_oblique_photos_register_through_the_lens(tmp_path):
    """data/odm through import: the orthophotos of two photos 90 degrees apart agree where both see the ground."""
    from photolib.cli import main

    project = tmp_path / "odm.json"
    assert main(["import", str(ODM), "--out", str(project)], stdout=io.StringIO(), stderr=io.StringIO()) == 0
    a = _odm_ortho(tmp_path, project, "100_0005_0018", "a.tif")
    b = _odm_ortho(tmp_path, project, "100_0005_0136", "b.tif")
    shifts = _grey_shifts(a, b)
    assert len(shifts) >= 4 and np.median(np.hypot(*shifts.T)) < 1.0, shifts  # cells of 0.25 m
    doc = json.loads(project.read_text())
    for c in doc["cameras"].values():
        del c["lens"]
    pinhole = tmp_path / "pinhole.json"
    pinhole.write_text(json.dumps(doc))
    pa = _odm_ortho(tmp_path, pinhole, "100_0005_0018", "pa.tif")
    pb = _odm_ortho(tmp_path, pinhole, "100_0005_0136", "pb.tif")
    off = _grey_shifts(pa, pb)
    assert len(off) == 0 or np.median(np.hypot(*off.T)) > 4.0, off
