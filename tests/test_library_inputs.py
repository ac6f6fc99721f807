"""Bad input to the library's public functions: a specific photolib error (or a PlausibilityWarning),
never a foreign exception, a silent NaN or a raw MemoryError.

One test per measured case (each failed on the code before), then the shared plausibility layer
(:mod:`photolib.plausibility`), then a bounded Hypothesis sweep with odd numbers.
"""

import json
import math
import warnings

import numpy as np
import pytest
import tifffile
from hypothesis import given, settings
from hypothesis import strategies as st

from photolib import plausibility
from photolib._checks import positive_number
from photolib.collinearity import collinearity
from photolib.dem import DEM
from photolib.dlt_resection import dlt_resection
from photolib.errors import (
    DemError,
    ImageSizeError,
    InputError,
    MemoryBudgetError,
    PhotolibError,
    PlausibilityWarning,
    ProjectFileError,
    RasterFormatError,
)
from photolib.grid import Georeference
from photolib.homography import projective_transformation
from photolib.io import RAD_ANGLE_LIMIT, RAD_TILT_LIMIT, load_project, parse_project
from photolib.kernels import resample
from photolib.orientation import Camera, Photo
from photolib.ortho import orthophoto
from photolib.rasterfile import image_header, read_geotiff, read_image, write_geotiff
from photolib.rectify import image_footprint, nominal_gsd, rectify_object_space
from photolib.resection import space_resection
from photolib.rotation import angles_from_matrix, rotation_matrix
from photolib.sensor import Sensor
from photolib.visibility import hidden_from_camera

CAMERA = Camera(0.008, -0.012, 152.14, name="cam")
LECTURE_PHOTO = Photo(CAMERA, 2, 3, 6.1, 1114, 862, 1600, name="1")
VERTICAL = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1100, name="v")
SMALL_SENSOR = Sensor(20, 10, 0.5, name="cam")
SMALL_IMAGE = np.arange(1, 201, dtype=np.uint8).reshape(10, 20)
FLAT_DEM = DEM.from_function(
    lambda X, Y: 0 * X + 100.0, x_origin=0.0, y_origin=1000.0, cell_size=10.0, shape=(101, 101)
)
GEOREF = Georeference(1000.25, 2000.75, 0.5, (3, 4))


# --------------------------------------------------------------------------- foreign exceptions


def test_write_geotiff_without_a_georeference(tmp_path):
    with pytest.raises(InputError, match="georef must be a photolib Georeference, got NoneType"):
        write_geotiff(tmp_path / "a.tif", np.zeros((3, 4), np.uint8), None)
    assert not list(tmp_path.iterdir())


def test_write_geotiff_into_a_missing_folder(tmp_path):
    target = tmp_path / "missing" / "a.tif"
    with pytest.raises(InputError, match=r"cannot write '.*missing/a\.tif': the folder '.*missing' does not exist"):
        write_geotiff(target, np.zeros((3, 4), np.uint8), GEOREF)
    with pytest.raises(InputError, match="is not a folder"):  # the "folder" is a file
        (tmp_path / "file").write_text("x")
        write_geotiff(tmp_path / "file" / "a.tif", np.zeros((3, 4), np.uint8), GEOREF)


@pytest.mark.parametrize(
    "options, message",
    [
        (dict(nodata=-1), r"nodata -1 is not a value of the sample type uint8 \(0\.\.255\)"),
        (dict(nodata="0"), "nodata must be a number, got the text '0'"),
        (dict(level=10), "level must be a zlib level 1"),
        (dict(threads=math.nan), "threads must be a positive whole number, got nan"),
        (dict(compression="lzw"), "compression must be one of 'zlib'"),
        (dict(tile=17), "tile size must be a multiple of 16 px"),
        (dict(data=[1, 2]), r"row block of shape \(\) does not match|give dtype and bands"),
    ],
)
def test_write_geotiff_options_are_checked(tmp_path, options, message):
    data = options.pop("data", np.zeros((3, 4), np.uint8))
    with pytest.raises(InputError, match=message):
        write_geotiff(tmp_path / "a.tif", data, GEOREF, **options)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("path", [None, 3.0, b"a.tif"])
def test_paths_must_be_paths(tmp_path, path):
    with pytest.raises(InputError, match="must be a file path"):
        write_geotiff(path, np.zeros((3, 4), np.uint8), GEOREF)
    with pytest.raises(InputError, match="must be a file path"):
        read_image(path)
    with pytest.raises(InputError, match=r"cannot write '.*': it is a folder"):
        write_geotiff(tmp_path, np.zeros((3, 4), np.uint8), GEOREF)


@pytest.mark.parametrize(
    "photo, sensor, message",
    [(LECTURE_PHOTO, None, "sensor must be a photolib Sensor"), (None, SMALL_SENSOR, "photo must be a photolib Photo")],
)
@pytest.mark.parametrize("function", [nominal_gsd, image_footprint])
def test_nominal_gsd_and_footprint_check_photo_and_sensor(function, photo, sensor, message):
    with pytest.raises(InputError, match=message):
        function(photo, sensor, 160.3)


def test_resample_rows_and_cols_of_different_lengths():
    with pytest.raises(InputError, match=r"rows and cols must have the same shape .* got \(2,\) and \(3,\)"):
        resample(SMALL_IMAGE, np.array([1.0, 2.0]), np.array([1.0, 2.0, 3.0]))


def test_hidden_from_camera_with_a_point_of_two_coordinates():
    with pytest.raises(InputError, match=r"ground points \(X, Y, Z\) must have shape \(N, 3\) or \(3,\).*got \(2,\)"):
        hidden_from_camera(VERTICAL, FLAT_DEM, np.array([500.0, 500.0]))
    hidden, _ = hidden_from_camera(VERTICAL, FLAT_DEM, [500.0, 500.0, 100.0])  # one point of shape (3,) is fine
    assert hidden.tolist() == [False]


@pytest.fixture
def no_cell_centres(monkeypatch):
    """The grid's cell centres may not be allocated: for gsd=1e-6 they alone would be 18 GiB."""

    def refuse(self):
        raise AssertionError(f"cell centres of a {self.shape} grid allocated before the memory budget was checked")

    monkeypatch.setattr(Georeference, "cell_centres", refuse)


@pytest.mark.parametrize("out", [None, "o.tif"])
def test_rectify_with_a_tiny_gsd_is_refused_before_allocating(tmp_path, no_cell_centres, out):
    sensor, image = Sensor(400, 400, 0.575), np.zeros((400, 400), np.uint8)
    with pytest.raises(MemoryBudgetError, match=r"the rectified image \(2417939299 x 2401761981 cells\) needs about"):
        rectify_object_space(LECTURE_PHOTO, sensor, image, height=160.3, gsd=1e-6, out=out and tmp_path / out)
    assert not list(tmp_path.iterdir())


def test_orthophoto_with_a_tiny_gsd_is_refused_before_allocating(no_cell_centres):
    with pytest.raises(MemoryBudgetError, match=r"the orthophoto \(\d+ x \d+ cells\) needs about .* GB"):
        orthophoto(VERTICAL, SMALL_SENSOR, SMALL_IMAGE, FLAT_DEM, gsd=1e-6, occlusion=False)


# --------------------------------------------------------------------------- silently accepted


@pytest.mark.parametrize("f", [0.152, 0.0045, 0.999])
def test_camera_focal_length_in_metres_warns(f):
    with pytest.warns(PlausibilityWarning, match=r"camera 'c': focal length f = .* mm is below 1 mm: is it in metres"):
        Camera(0, 0, f, name="c")


@pytest.mark.parametrize("f", [1.0, 3.0, 4.5, 8.8, 152.14, 305.0])
def test_drone_and_metric_focal_lengths_do_not_warn(f):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Camera(0, 0, f)


@pytest.mark.parametrize(
    "make",
    [lambda: Camera(0, 0, "152"), lambda: Camera("0.01", 0, 152.0), lambda: Photo(CAMERA, "2", 3, 6, 0, 0, 1000)],
)
def test_text_is_no_number_for_the_orientation(make):
    with pytest.raises(InputError, match=r"must be a finite number.*got the text '.*': pass a number"):
        make()


@pytest.mark.parametrize(
    "M, message",
    [
        (np.ones((3, 3)), r"not a rotation matrix: det M = .*max \|M M\^T - I\| = 3 "),
        (np.full((3, 3), np.nan), "not a rotation matrix: it holds NaN or infinite entries"),
        (np.diag([1.0, 1.0, -1.0]), r"det M = -1 \(a reflection"),
        (2 * np.eye(3), r"det M = 8, max \|M M\^T - I\| = 3"),
        (np.stack([np.eye(3), np.ones((3, 3))]), r"not a rotation matrix \(matrix \[1\] of the stack\)"),
    ],
)
def test_angles_from_matrix_refuses_what_is_no_rotation(M, message):
    with pytest.raises(InputError, match=message):
        angles_from_matrix(M, "deg")


def test_angles_from_a_rotation_printed_with_four_decimals():
    w, p, k = angles_from_matrix(np.round(rotation_matrix(2, 3, 6.1, unit="deg"), 4), "deg")
    assert np.allclose([w, p, k], [2, 3, 6.1], atol=0.01)


@pytest.mark.parametrize("bad", [1e308, -1e7, -3.4028235e38])
def test_dem_refuses_non_physical_heights(bad):
    heights = np.full((3, 4), 100.0)
    heights[1, 2] = bad
    with pytest.raises(
        DemError, match=r"DEM heights: .* m at row 1, column 2 is not a terrain height \(\|Z\| <= 1e\+06"
    ):
        DEM(heights, 0.0, 0.0, 1.0)
    heights[1, 2] = -9999.0  # the nodata value: no height, fine
    assert DEM(heights, 0.0, 0.0, 1.0).nodata_count == 1


@pytest.fixture
def big_rgb_tiff(tmp_path):
    """A 30000 x 30000 RGB TIFF (zlib tiles of zeros: 3 MB on disk, 2.7 GB decoded)."""
    path, rows, cols, tile = tmp_path / "big.tif", 30000, 30000, 512
    block = np.zeros((tile, tile, 3), np.uint8)
    tiles = (block for _ in range(-(-rows // tile) * -(-cols // tile)))
    tifffile.imwrite(path, tiles, shape=(rows, cols, 3), dtype=np.uint8, photometric="rgb", tile=(tile, tile))
    return path


def test_image_size_is_checked_from_the_header_before_decoding(big_rgb_tiff, monkeypatch):
    def no_decoding(*args, **kwargs):
        raise AssertionError("pixels decoded before the size was checked")

    monkeypatch.setattr(tifffile.TiffPage, "asarray", no_decoding)
    sensor = Sensor(4000, 3000, 0.01, name="cam")
    header = image_header(big_rgb_tiff)
    assert header.shape == (30000, 30000, 3) and header.dtype == np.uint8
    with pytest.raises(
        ImageSizeError, match=r"is 30000 x 30000 px \(width x height\) but camera 'cam' has a 4000 x 3000"
    ):
        sensor.check_image(header, what=f"image '{big_rgb_tiff}'")
    with pytest.raises(ImageSizeError, match=r"image '.*big\.tif' is 30000 x 30000 px"):
        read_image(big_rgb_tiff, sensor=sensor)


# --------------------------------------------------------------------------- misleading messages


_GROUND = np.array(
    [[700, 500, 100], [1500, 450, 150], [1550, 1250, 120], [650, 1300, 220], [1100, 900, 300], [900, 700, 180]], float
)
_FITTERS = {
    "space resection": lambda xy, g: space_resection(CAMERA, xy, g),
    "DLT": lambda xy, g: dlt_resection(xy, g),
    "homography": lambda xy, g: projective_transformation(xy, g),
}


@pytest.mark.parametrize("fitter", list(_FITTERS))
@pytest.mark.parametrize("where", ["ground", "image"])
def test_a_gcp_at_1e308_is_not_called_collinear(fitter, where):
    xy, ground = collinearity(LECTURE_PHOTO, _GROUND), _GROUND.copy()
    (ground if where == "ground" else xy)[2, 1] = 1e308
    with pytest.raises(
        InputError, match=rf"{where} coordinates of point '3': 1e\+308 m?m is not a plausible coordinate"
    ) as e:
        _FITTERS[fitter](xy, ground)
    assert "collinear" not in str(e.value)


def test_damaged_geotiff_messages_show_plain_numbers(tmp_path):
    path = tmp_path / "short_scale.tif"
    tags = [(33550, "d", 1, (1.0,), False), (33922, "d", 6, (0, 0, 0, 100.0, 200.0, 0), False)]
    tifffile.imwrite(path, np.zeros((4, 4), np.float32), extratags=tags)
    with pytest.raises(
        RasterFormatError, match=r"malformed ModelPixelScaleTag \(1\.0,\) or ModelTiepointTag \(0\.0, "
    ) as e:
        read_geotiff(path)
    assert "np." not in str(e.value)


def test_validator_messages_show_plain_numbers():
    with pytest.raises(InputError, match=r"got -1\.5$"):
        positive_number(np.float64(-1.5), "tol")


# --------------------------------------------------------------------------- the plausibility layer


def test_one_layer_holds_the_rules():
    assert RAD_ANGLE_LIMIT == plausibility.RAD_ANGLE_LIMIT == 2 * math.pi
    assert RAD_TILT_LIMIT == plausibility.RAD_TILT_LIMIT == 0.5
    assert plausibility.MIN_FOCAL_MM == 1.0 and plausibility.MAX_ABS_HEIGHT == 1e6


def test_project_file_messages_through_the_layer(tmp_path):
    """io's rules and messages (its doctests are the spec) now come from photolib.plausibility."""
    doc = {
        "units": {"angles": "rad"},
        "cameras": {"c": {"x0": 0, "y0": 0, "f": 0.152}},
        "photos": {"1": {"camera": "c", "omega": 2, "phi": 3, "kappa": 6.1, "X0": 0, "Y0": 0, "Z0": 1000}},
    }
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_project(path)
    messages = [str(w.message) for w in caught if w.category is PlausibilityWarning]
    assert messages == [
        f'{path}: cameras["c"]: focal length f = 0.152 mm is below 1 mm: is it in metres? Give f in millimetres (152 mm)',
        f'{path}: photos["1"]: omega = 2 rad (115 deg) and phi = 3 rad (172 deg): a tilt this large is unusual for an '
        'aerial photo; if the angles are degrees, set "units": {"angles": "deg"}',
    ]
    doc["photos"]["1"]["kappa"] = 100
    with (
        pytest.raises(
            ProjectFileError, match=r'photos\["1"\]\.kappa: 100 is more than a full turn .* set "angles": "deg"'
        ),
        warnings.catch_warnings(),
    ):
        warnings.simplefilter("ignore", PlausibilityWarning)
        parse_project(doc)


def test_the_layer_for_the_command_line():
    """What the CLI can call: collect the notes instead of warning, and the same angle rule."""
    with plausibility.collect_notes() as notes:
        Camera(0, 0, 0.152, name="c")
        plausibility.radian_angles({"omega": 0.6, "phi": 0.0, "kappa": 3.0}, "--omega/--phi/--kappa", fix="use --deg")
    assert (
        len(notes) == 2 and "is it in metres" in notes[0] and notes[1].endswith("if the angles are degrees, use --deg")
    )
    with pytest.raises(InputError, match=r"--kappa\.kappa: 7 is more than a full turn"):
        plausibility.radian_angles({"kappa": 7.0}, "--kappa")


# --------------------------------------------------------------------------- Hypothesis: odd numbers

ODD = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 0, 0.0, -1.0, 1e-300, "152", "x", None, True]),
    st.sampled_from([[], [1.0, 2.0], [[1.0, 2.0, 3.0]], np.float64(3.0), np.nan * np.ones(3)]),
    st.floats(allow_nan=True, allow_infinity=True, width=64),
)


def _finite(result):
    """Every number in a result (tuples, arrays, objects with arrays) is finite."""
    if isinstance(result, (tuple, list)):
        return all(_finite(r) for r in result)
    if isinstance(result, np.ndarray):
        return result.dtype.kind not in "fc" or bool(np.isfinite(result).all())
    if isinstance(result, float):
        return math.isfinite(result)
    return True


def _with(shape, index, value):
    """An object array of zeros (ones on the diagonal for a 3 x 3) with ``value`` (anything) at ``index``."""
    a = np.empty(shape, dtype=object)
    a[...] = 100.0 if shape == (2, 2) else 0.0
    if shape == (3, 3):
        a[np.diag_indices(3)] = 1.0
    a[index] = value
    return a


#: A budget that keeps every rectification of the sweep small (a gsd of 1 mm would otherwise be 10 GB).
_BUDGET = 1 << 27

_CALLS = {
    "Camera": lambda v: Camera(0.0, 0.0, v),
    "Camera x0": lambda v: Camera(v, 0.0, 150.0),
    "Photo": lambda v: Photo(CAMERA, v, 0.0, 0.0, 0.0, 0.0, 1000.0, unit="rad").M,
    "Sensor": lambda v: Sensor(20, 10, v).photo_from_pixel,
    "nominal_gsd": lambda v: nominal_gsd(LECTURE_PHOTO, SMALL_SENSOR, v),
    "image_footprint": lambda v: image_footprint(VERTICAL, SMALL_SENSOR, v),
    "angles_from_matrix": lambda v: angles_from_matrix(_with((3, 3), (0, 1), v), "deg"),
    "resample": lambda v: resample(SMALL_IMAGE, np.asarray(v), np.asarray(v), "bicubic"),
    "hidden_from_camera": lambda v: hidden_from_camera(VERTICAL, FLAT_DEM, v),
    "hidden tolerance": lambda v: hidden_from_camera(VERTICAL, FLAT_DEM, [500.0, 500.0, 100.0], tolerance=v),
    "DEM": lambda v: _heights(DEM(_with((2, 2), (1, 1), v), 0.0, 0.0, 1.0)),  # NaN heights are no data
    "DEM cell": lambda v: DEM(np.zeros((2, 2)), 0.0, 0.0, v).heights,
    "rectify height": lambda v: _rectify(height=v),
    "rectify gsd": lambda v: _rectify(height=100.0, gsd=v),
    "rectify nodata": lambda v: _rectify(height=100.0, nodata=v),
    "homography": lambda v: (
        projective_transformation(
            [[0, 0], [1, 0], [1, 1], [0, v]], [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]]
        ).matrix
    ),
}


def _heights(dem):
    return dem.min_height, dem.max_height, dem.mean_height, float(dem.height(0.5, -0.5))


def _rectify(**options):
    r = rectify_object_space(VERTICAL, SMALL_SENSOR, SMALL_IMAGE, max_bytes=_BUDGET, **options)
    return r.image, r.georef.bounds, r.gsd


@pytest.mark.parametrize("name", list(_CALLS))
@settings(max_examples=50, deadline=None)
@given(value=ODD)
def test_odd_numbers_give_finite_results_or_a_photolib_error(name, value):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)  # f = 1e-300 mm warns, and is still a camera
        warnings.simplefilter("error", RuntimeWarning)  # overflow, invalid value: not silently
        try:
            result = _CALLS[name](value)
        except PhotolibError:
            return
    assert _finite(result), f"{name}({value!r}) returned {result!r}"
