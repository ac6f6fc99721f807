import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from photolib.collinearity import collinearity
from photolib.errors import ImageSizeError, InputError, ProjectFileError, SingularSystemError
from photolib.io import load_project, parse_project
from photolib.orientation import Camera, Photo
from photolib.sensor import Sensor, fiducial_transformation, sensor_from_dict
from photolib.workbook.datasets import data_path


def test_pixel_centres_by_the_formula():
    s = Sensor(width_px=6, height_px=4, pixel_size=0.02)
    rows, cols = np.meshgrid(np.arange(4), np.arange(6), indexing="ij")
    x, y = s.pixel_to_photo(rows, cols)
    # x = (c + 0.5 - W/2) p, y = (H/2 - (r + 0.5)) p, written out independently
    assert np.allclose(x, (cols + 0.5 - 3) * 0.02, atol=1e-15)
    assert np.allclose(y, (2 - (rows + 0.5)) * 0.02, atol=1e-15)
    # x grows to the right, y upwards (row 0 is the top), neighbours one pixel apart
    assert np.all(np.diff(x, axis=1) > 0) and np.all(np.diff(y, axis=0) < 0)
    assert x[0, 0] == pytest.approx(-0.05) and y[0, 0] == pytest.approx(0.03)


def test_image_centre_is_the_fiducial_centre():
    s = Sensor(400, 300, 0.5)
    assert s.photo_to_pixel(0.0, 0.0) == (149.5, 199.5)
    assert np.allclose(s.corners, [[-100, 75], [100, 75], [100, -75], [-100, -75]])
    assert s.frame_mm == (200.0, 150.0)
    # the corners are the outer edges of the corner pixels, half a pixel beyond their centres
    assert np.allclose(s.photo_to_pixel(*s.corners.T), [[-0.5, -0.5, 299.5, 299.5], [-0.5, 399.5, 399.5, -0.5]])


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 5000), st.integers(1, 5000), st.floats(0.001, 0.9), st.floats(0, 1), st.floats(0, 1))
def test_both_ways(W, H, p, fr, fc):
    s = Sensor(W, H, p)
    row, col = fr * H - 0.5, fc * W - 0.5  # anywhere in the image area
    x, y = s.pixel_to_photo(row, col)
    assert abs(x) <= W * p / 2 + 1e-9 and abs(y) <= H * p / 2 + 1e-9
    back = s.photo_to_pixel(x, y)
    assert back == pytest.approx((row, col), abs=1e-9 * max(W, H))


def test_float32_stays_float32():
    s = Sensor(4000, 4000, 0.0575)
    r, c = s.photo_to_pixel(np.float32([10.0]), np.float32([-20.0]))
    assert r.dtype == np.float32 and c.dtype == np.float32
    assert np.allclose([r[0], c[0]], s.photo_to_pixel(10.0, -20.0)[::1], atol=1e-3)


def test_principal_point_is_not_the_image_centre():
    cam = Camera(x0=0.5, y0=-0.25, f=100.0)
    ph = Photo(cam, 0, 0, 0, 0, 0, 1000)
    s = Sensor(200, 200, 0.5)
    # the ground point straight below a vertical camera is imaged at the principal point ...
    xy = collinearity(ph, [0.0, 0.0, 0.0])
    assert np.allclose(xy, [0.5, -0.25])
    # ... one pixel right of and half a pixel below the image centre
    assert s.photo_to_pixel(*xy) == pytest.approx((99.5 + 0.5, 99.5 + 1.0))


def test_fiducial_transformation_recovers_a_scan():
    rng = np.random.default_rng(3)
    # a scan at 21 um with a small rotation and affinity, fiducial centre at pixel (5020, 4980)
    a = np.array([[0.021, 0.0003], [0.0002, -0.0209]])
    calibrated = np.array(
        [[-106, 106], [106, 106], [106, -106], [-106, -106], [0, 112], [112, 0], [0, -112], [-112, 0]], dtype=float
    )
    centre = np.array([4980.0, 5020.0])  # (col, row)
    colrow = np.linalg.solve(a, calibrated.T).T + centre
    pixel = colrow[:, ::-1] + rng.normal(0, 0.3, colrow.shape)  # measured (row, col), 0.3 px noise
    ft = fiducial_transformation(pixel, calibrated)
    assert ft.sigma0 == pytest.approx(0.3 * 0.021, rel=0.6)
    assert np.abs(ft.residuals).max() < 4 * 0.3 * 0.021
    assert ft.scale == pytest.approx((np.hypot(0.021, 0.0002), np.hypot(0.0003, 0.0209)), rel=1e-3)
    s = Sensor(9960, 10040, 0.021, fiducials=ft)
    # the centre pixel maps to the fiducial centre, and the conversion inverts
    assert np.allclose(s.pixel_to_photo(5020.0, 4980.0), [0, 0], atol=0.01)
    back = s.photo_to_pixel(*s.pixel_to_photo(123.0, 4567.0))
    assert back == pytest.approx((123.0, 4567.0), abs=1e-6)


def test_three_fiducials_are_exact_and_bad_sets_fail():
    ft = fiducial_transformation([[0, 0], [0, 100], [100, 0]], [[-1, 1], [1, 1], [-1, -1]])
    assert np.isnan(ft.sigma0) and np.allclose(ft.residuals, 0, atol=1e-12)
    with pytest.raises(InputError, match="at least 3 marks"):
        fiducial_transformation([[0, 0], [0, 1]], [[0, 0], [1, 1]])
    with pytest.raises(SingularSystemError, match="collinear"):
        fiducial_transformation([[0, 0], [1, 1], [2, 2]], [[0, 0], [1, 1], [2, 2]])


@pytest.mark.parametrize(
    "args, message",
    [
        ((0, 10, 0.01), "width_px must be a positive whole number"),
        ((10.5, 10, 0.01), "width_px must be a positive whole number"),
        ((10, True, 0.01), "height_px must be a positive whole number"),
        ((10, 10, -0.01), "pixel_size must be a positive number of millimetres"),
        ((10, 10, 12.0), "implausibly large: give it in mm"),
        ((10, 10, "a"), "pixel_size must be a number"),
    ],
)
def test_bad_sensor_values(args, message):
    with pytest.raises(InputError, match=message):
        Sensor(*args)


def test_image_size_check():
    s = Sensor(400, 300, 0.5, name="cam")
    s.check_image(np.zeros((300, 400, 3)))
    with pytest.raises(ImageSizeError, match=r"is 300 x 400 px \(width x height\) but camera 'cam' has a 400 x 300"):
        s.check_image(np.zeros((400, 300)))
    with pytest.raises(ImageSizeError, match="2-D"):
        s.check_image(np.zeros(5))


def test_project_file_sensors():
    project = load_project(data_path("scene.json"))
    s = project.sensor("1-4k")
    assert isinstance(s, Sensor) and (s.width_px, s.height_px, s.pixel_size) == (4000, 4000, 0.0575)
    assert s.name == "frame" and project.sensors["small"].frame_mm == (200.0, 200.0)


def _lecture(**sensor):
    doc = json.loads(data_path("lecture5.json").read_text())
    if sensor:
        doc["cameras"]["cam"]["sensor"] = sensor
    return doc


def test_project_sensor_errors_name_the_key():
    p = parse_project(_lecture())
    with pytest.raises(ProjectFileError, match="camera 'cam' of photo '1' has no \"sensor\" entry"):
        p.sensor("1")
    p = parse_project(_lecture(width_px=100, height_px=100))
    assert p.sensors == {}  # the intersection tools still work with a broken sensor entry
    with pytest.raises(ProjectFileError, match=r'cameras\["cam"\].sensor: missing required key \'pixel_size\''):
        p.sensor("1")
    p = parse_project(_lecture(width_px=100, height_px=100, pixel_size=-1))
    with pytest.raises(ProjectFileError, match="pixel_size must be a positive number"):
        p.sensor("2")


def test_project_fiducials():
    marks = [
        {"row": 0, "col": 0, "x": -110, "y": 110},
        {"row": 0, "col": 1000, "x": 110, "y": 110},
        {"row": 1000, "col": 1000, "x": 110, "y": -110},
        {"row": 1000, "col": 0, "x": -110, "y": -110},
    ]
    p = parse_project(_lecture(width_px=1001, height_px=1001, pixel_size=0.22, fiducials=marks))
    s = p.sensor("1")
    assert s.fiducials is not None and s.pixel_to_photo(500.0, 500.0) == pytest.approx((0.0, 0.0))
    with pytest.raises(ProjectFileError, match="fiducials: the affine fiducial transformation has 6 parameters"):
        sensor_from_dict({"width_px": 5, "height_px": 5, "pixel_size": 0.1, "fiducials": marks[:2]}, name="c")
    with pytest.raises(ProjectFileError, match=r"fiducials\[1\]: missing key 'y'"):
        sensor_from_dict(
            {"width_px": 5, "height_px": 5, "pixel_size": 0.1, "fiducials": [marks[0], {"row": 1, "col": 2, "x": 3}]},
            name="c",
        )
