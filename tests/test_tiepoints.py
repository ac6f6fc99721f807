"""Tie points on the real NGI photos (data/ngi, data/ngi.json): the files, the orientation convention,
SIFT matching between 0182 and 0184, the tracks' intersection against the DEM, the tie-point file.

The matching runs once (module fixture, SIFT with upsampling 1 for speed: about 3 s of CPU for the
two photos). Measured with these settings (0182-0184, reference height 400 m): 2040 and 1748
keypoints, 907 and 833 of them in the predicted overlap, 310 matches, 274 RANSAC inliers = 274
two-photo tracks; largest residual 0.78 px, sigma0 median 0.14 px; Z - DEM median -0.2 m, MAD 4.6 m.
"""

import csv
import hashlib
import io
import json

import numpy as np
import pytest

from photolib import (
    ImageFileError,
    ImageSizeError,
    InputError,
    ProjectFileError,
    collinearity,
    load_project,
    read_dem,
    read_image,
)
from photolib.cli import main
from photolib.io import parse_project
from photolib.matching import (
    detect_keypoints,
    footprint_overlap,
    grey_image,
    match_pair,
    overlap_mask,
    overlapping_pairs,
)
from photolib.tiepoints import find_tie_points, intersect_tracks, tie_point_project, write_tie_points
from photolib.workbook.datasets import data_path

PHOTOS = {
    "0182": "3324c_2015_1004_05_0182_RGB.tif",
    "0184": "3324c_2015_1004_05_0184_RGB.tif",
    "0251": "3324c_2015_1004_06_0251_RGB.tif",
    "0253": "3324c_2015_1004_06_0253_RGB.tif",
}

#: SHA-256 of the files as copied from orthority's test data (see data/ngi/PROVENANCE.md): unchanged.
SHA256 = {
    "3324c_2015_1004_05_0182_RGB.tif": "45dc58757e897c325ef0224265e8cc510fd930603e0b8b0b0fb6efb241c20bb5",
    "3324c_2015_1004_05_0184_RGB.tif": "b1026533cb20c7c449253db23ed47ff7154a6c393bc49e70299d144182f26889",
    "3324c_2015_1004_06_0251_RGB.tif": "8331892e95e42b9d5ec9565b74d8b037fb4af58bad6fcbdee4d98200f89030a0",
    "3324c_2015_1004_06_0253_RGB.tif": "4b3484532e67c9197cacd395692c2e6b2b2314883046a166a4c1eed653a7d10d",
    "PROVENANCE.md": "9feef3222ec066afab783e3ee457060ea469d9a6e0942ab6df852b6b1ba3eeba",
    "camera_pos_ori.txt": "ebd6651f79b34504c84c77b5cb72a90f331f79f782847beeefd29cb4c00eb758",
    "dem.tif": "f6adc27ab3a02c8f5dd967bcd6d3bba16520c6253af6fa620821d5b307d8ce10",
    "ngi_int_param.yaml": "4a795e0b77d1ad16c4b9801cf37e82219c4e53db3a55264f2748133d549d64a0",
    "ngi_xyz_opk.prj": "e6dde0a9e826f9855ccba22ea9b9d76d3b5a9fcc23d3ea3fdc3067018d4d7b03",
}

#: Reference height for the pairs and candidate keypoints, m (the DEM's mean is 411 m).
HEIGHT = 400.0


@pytest.fixture(scope="module")
def project():
    return load_project(data_path("ngi.json"))


@pytest.fixture(scope="module")
def dem():
    return read_dem(data_path("ngi/dem.tif"))


@pytest.fixture(scope="module")
def ties(project):
    images = {pid: data_path(f"ngi/{PHOTOS[pid]}") for pid in ("0182", "0184")}
    return find_tie_points(project, images, height=HEIGHT, upsampling=1)


@pytest.fixture(scope="module")
def result(project, ties):
    return intersect_tracks(project, ties)


def dem_heights(dem, ground):
    return np.ma.filled(np.ma.asarray(dem.height(ground[:, 0], ground[:, 1], outside="mask"), dtype=float), np.nan)


# ----------------------------------------------------------------------------- the files


def test_the_files_are_the_copied_ones():
    folder = data_path("ngi/PROVENANCE.md").parent
    assert sorted(p.name for p in folder.iterdir()) == sorted(SHA256)
    for name, digest in SHA256.items():
        assert hashlib.sha256((folder / name).read_bytes()).hexdigest() == digest, name
    text = (folder / "PROVENANCE.md").read_text()
    assert "National Geo-spatial Information" in text and "Centre for Geographical Analysis" in text


@pytest.mark.parametrize("pid", sorted(PHOTOS))
def test_every_photo_reads_as_rgb_uint8(pid):
    image = read_image(data_path(f"ngi/{PHOTOS[pid]}"))
    assert image.shape == (1152, 640, 3) and image.dtype == np.uint8
    assert 100 < np.median(image) < 160 and image.std() > 20  # a photo, not a blank decode


def test_the_dem_reads(dem):
    assert dem.shape == (508, 327) and dem.cell_size == 24.0
    assert dem.bounds == (-60454.0, -3735692.0, -52606.0, -3723500.0)  # ModelTiepoint, PixelIsArea
    assert dem.nodata_count == 0
    assert round(dem.min_height, 1) == 148.6 and round(dem.max_height, 1) == 781.3


def test_the_project_file_holds_the_ngi_orientation_digit_for_digit(project):
    raw = json.loads(data_path("ngi.json").read_text())
    for line in data_path("ngi/camera_pos_ori.txt").read_text().split("\n"):
        if not line.strip():
            continue
        name, *values = line.split()
        entry = raw["photos"][name.split("_")[-2]]
        assert entry["image"] == f"ngi/{name}.tif"
        assert [entry[k] for k in ("X0", "Y0", "Z0", "omega", "phi", "kappa")] == [float(v) for v in values]
    assert project.crs == data_path("ngi/ngi_xyz_opk.prj").read_text().strip()
    cam, sensor = project.cameras["dmc"], project.sensor("0182")
    assert (cam.x0, cam.y0, cam.f) == (0.0, 0.0, 120.0)  # ngi_int_param.yaml: cx = cy = 0, focal_len 120
    assert (sensor.width_px, sensor.height_px) == (640, 1152)
    assert sensor.frame_mm == pytest.approx((92.16, 165.888))  # sensor_size in ngi_int_param.yaml


# ----------------------------------------------------------------------------- geometry and convention


def test_footprints_overlap_as_the_block_was_flown(project):
    overlap = {
        (a, b): footprint_overlap(project, a, b, HEIGHT) for a, b in overlapping_pairs(project, list(PHOTOS), HEIGHT)
    }
    assert len(overlap) == 6  # every pair overlaps
    assert 0.25 < overlap[("0182", "0184")] < 0.4 and 0.2 < overlap[("0251", "0253")] < 0.35  # along the strips
    assert 0.3 < overlap[("0182", "0253")] < 0.5 and 0.3 < overlap[("0184", "0251")] < 0.5  # strip 05 over 06
    assert 0.05 < overlap[("0182", "0251")] < 0.2 and 0.05 < overlap[("0184", "0253")] < 0.2  # diagonal


def test_the_dem_centre_is_in_every_photo(project, dem):
    xmin, ymin, xmax, ymax = dem.bounds
    X, Y = (xmin + xmax) / 2, (ymin + ymax) / 2
    centre = [X, Y, float(dem.height(X, Y))]
    for pid in PHOTOS:
        sensor = project.sensor(pid)
        row, col = sensor.photo_to_pixel(*collinearity(project.photo(pid), centre))
        assert sensor.inside(row, col), pid


def test_orthoritys_angles_are_photolibs(project, ties, result):
    """The tie points meet with NGI's angles as they are, not with the signs turned (nor kappa + 180)."""
    assert np.median(result.sigma0_px[result.ok]) < 0.3
    for change in ({"omega": -1, "phi": -1, "kappa": -1}, {"omega": -1, "phi": -1}, {"kappa": "+180"}):
        doc = json.loads(data_path("ngi.json").read_text())
        for entry in doc["photos"].values():
            for key, how in change.items():
                entry[key] = entry[key] + 180 if how == "+180" else -entry[key]
        other = intersect_tracks(parse_project(doc), ties)
        assert not other.ok.any() or np.nanmedian(other.sigma0_px[other.ok]) > 5, change


# ----------------------------------------------------------------------------- tie points 0182-0184


def test_hundreds_of_tie_points_between_0182_and_0184(ties):
    (pair,) = ties.pairs.values()
    assert pair.photos == ("0182", "0184")
    assert min(pair.n_keypoints) > 1500 and min(pair.n_candidates) > 700
    assert pair.n_matches > 250 and pair.n_inliers >= 220 and pair.n_inliers > 0.8 * pair.n_matches
    assert len(ties.tracks) == pair.n_inliers and ties.track_lengths() == {2: pair.n_inliers}
    assert ties.conflicts == []
    rejected_a, rejected_b = ties.rejected("0182", "0184")
    assert rejected_a.shape == rejected_b.shape == (pair.n_matches - pair.n_inliers, 2)


def test_track_coordinates_are_the_keypoints_in_mm(project, ties):
    sensor = project.sensor("0182")
    for t in ties.tracks[:50]:
        for pid, k in t.keypoint.items():
            assert t.pixel[pid] == tuple(ties.keypoints[pid].pixel[k])
            assert t.mm[pid] == pytest.approx(sensor.pixel_to_photo(*t.pixel[pid]), abs=1e-12)
    x, y = np.array([t.mm["0182"] for t in ties.tracks]).T
    assert np.all(np.abs(x) < 46.08) and np.all(np.abs(y) < 82.944)  # inside the 92.16 x 165.888 mm frame


def test_matching_is_deterministic(project, ties):
    a, b = ties.keypoints["0182"], ties.keypoints["0184"]
    candidates = (overlap_mask(project, a, "0184", HEIGHT), overlap_mask(project, b, "0182", HEIGHT))
    first, again = ties.pairs[("0182", "0184")], match_pair(a, b, candidates=candidates)
    assert np.array_equal(first.index, again.index) and np.array_equal(first.inlier, again.inlier)
    assert np.array_equal(first.fundamental, again.fundamental)
    other_seed = match_pair(a, b, candidates=candidates, seed=1)  # RANSAC's draw differs, its verdict hardly
    assert abs(other_seed.n_inliers - first.n_inliers) <= 0.05 * first.n_inliers


def test_inlier_residuals_after_intersection_below_one_pixel(result):
    assert result.ok.all()
    assert np.nanmax(result.max_residual_px) < 1.0  # measured 0.78 px (RANSAC threshold 0.75 px)
    assert np.median(result.sigma0_px) < 0.3  # measured 0.14 px = 20 um
    assert result.sigma0_prior == pytest.approx(0.3 * 0.144)


def test_intersected_heights_against_the_dem(result, dem):
    """Median |Z - DEM| and the MAD of Z - DEM (measured 4.7 m and 4.6 m, median -0.2 m, 97.8 % within 30 m; 24 m cells)."""
    dz = result.ground[:, 2] - dem_heights(dem, result.ground)
    assert np.isfinite(dz).all()
    median = np.median(dz)
    assert abs(median) < 2.0
    assert np.median(np.abs(dz)) < 8.0
    assert np.median(np.abs(dz - median)) < 8.0
    assert np.mean(np.abs(dz) < 30) > 0.95


# ----------------------------------------------------------------------------- the tie-point project file


def test_the_tie_point_file_round_trips(project, ties, result, tmp_path):
    path = write_tie_points(tmp_path / "ties.json", project, ties)
    back = load_project(path)
    assert list(back.points) == [t.id for t in ties.tracks]
    assert all(back.points[t.id] == t.mm for t in ties.tracks)  # exact: JSON keeps every digit
    assert back.crs == project.crs and set(back.photos) == {"0182", "0184"}
    assert back.photo("0184").M.tolist() == project.photo("0184").M.tolist()
    assert back.sensor("0182") == project.sensor("0182")
    assert tie_point_project(project, ties)["points"] == json.loads(path.read_text())["points"]
    out, err = io.StringIO(), io.StringIO()  # python -m photolib intersect ties.json
    assert main(["intersect", str(path)], stdout=out, stderr=err) == 0, err.getvalue()
    rows = list(csv.DictReader(io.StringIO(out.getvalue())))
    assert [r["point"] for r in rows] == list(back.points)
    Z = np.array([float(r["Z"]) for r in rows])
    assert np.allclose(Z, result.ground[:, 2], atol=1e-3)


# ----------------------------------------------------------------------------- bad input


def test_bad_input_raises_photolib_errors(project, ties):
    image = data_path(f"ngi/{PHOTOS['0182']}")
    with pytest.raises(InputError, match="at least two photos"):
        find_tie_points(project, {"0182": image})
    with pytest.raises(ProjectFileError, match="no photo '9999'"):
        find_tie_points(project, {"0182": image, "9999": image})
    with pytest.raises(ImageSizeError, match="640 x 1152 px sensor"):
        find_tie_points(project, {"0182": image, "0184": np.zeros((100, 100), np.uint8)})
    with pytest.raises(ImageFileError):
        find_tie_points(project, {"0182": image, "0184": image.parent / "missing.tif"})
    with pytest.raises(ImageFileError, match="RGB"):
        grey_image(np.zeros((20, 20, 2)))
    with pytest.raises(InputError, match="max_ratio"):
        match_pair(ties.keypoints["0182"], ties.keypoints["0184"], max_ratio=1.5)
    with pytest.raises(InputError, match="upsampling"):
        detect_keypoints(np.zeros((20, 20)), upsampling=3)
    with pytest.raises(InputError, match="TiePoints"):
        intersect_tracks(project, "ties.json")


def test_a_featureless_photo_gives_no_matches(ties):
    blank = detect_keypoints(np.full((64, 64), 0.5), photo="blank")
    assert len(blank) == 0
    m = match_pair(ties.keypoints["0182"], blank)
    assert m.n_matches == m.n_inliers == 0 and m.fundamental is None
