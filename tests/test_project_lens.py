"""Project files with a camera's "lens" and observations in pixels ("units": {"image": "px"})."""

import copy

import numpy as np
import pytest

from photolib.brown import BrownConrady
from photolib.cli import main
from photolib.collinearity import collinearity
from photolib.errors import ProjectFileError
from photolib.intersection import collinearity_intersection
from photolib.io import parse_project
from photolib.orientation import Camera
from photolib.sensor import Sensor

CAMERA = {"x0": -0.02, "y0": -0.06, "f": 8.8}
SENSOR = {"width_px": 1368, "height_px": 912, "pixel_size": 0.00965}
LENS = {"model": "brown", "k1": -0.26, "k2": 0.10, "k3": -0.026, "p1": 0.0007, "p2": 0.0003}
PHOTOS = {
    "a": {"camera": "c", "omega": 1.0, "phi": -2.0, "kappa": 0.5, "X0": -30.0, "Y0": 0.0, "Z0": 100.0},
    "b": {"camera": "c", "omega": -1.5, "phi": 2.5, "kappa": 1.0, "X0": 30.0, "Y0": 5.0, "Z0": 101.0},
}
GROUND = np.array([[3.0, 12.0, 4.0], [-8.0, -20.0, -2.5], [15.0, 25.0, 1.0]])


def lens_model():
    return BrownConrady(
        Camera(**CAMERA, name="c"), Sensor(**SENSOR, name="c"), **{k: v for k, v in LENS.items() if k != "model"}
    )


def document(lens=LENS, sensor=SENSOR, image="px"):
    """Two photos seeing GROUND; the observations are where the lens images them ([col, row] px)."""
    camera = dict(CAMERA)
    if sensor is not None:
        camera["sensor"] = sensor
    if lens is not None:
        camera["lens"] = lens
    doc = {"units": {"image": image, "ground": "m", "angles": "deg"}, "cameras": {"c": camera}, "photos": PHOTOS}
    project = parse_project({**doc, "units": {"image": "mm", "ground": "m", "angles": "deg"}})
    model = lens_model()
    points = {}
    for i, X in enumerate(GROUND):
        obs = {}
        for pid, photo in project.photos.items():
            x, y = collinearity(photo, X)
            row, col = model.photo_to_pixel(x, y)
            obs[pid] = [float(col), float(row)]
        points[str(i + 1)] = obs
    doc["points"] = points
    return doc


def test_project_sensor_gives_the_lens_model():
    project = parse_project(document())
    assert isinstance(project.sensor("a"), BrownConrady)
    assert project.sensor("a") == project.lenses["c"]
    assert project.image_unit == "px"
    plain = parse_project(document(lens=None, image="mm"))
    assert isinstance(plain.sensor("a"), Sensor) and not plain.lenses


def test_px_observations_through_the_lens_intersect_to_the_ground_point():
    project = parse_project(document())
    for i, X in enumerate(GROUND):
        ids, xy = project.observations(str(i + 1))
        r = collinearity_intersection([project.photo(p) for p in ids], xy)
        np.testing.assert_allclose(np.ravel(r.ground), X, atol=1e-6)


def test_without_the_lens_the_same_pixels_miss():
    doc = document()
    del doc["cameras"]["c"]["lens"]
    project = parse_project(doc)  # px through the sensor alone: a pinhole
    ids, xy = project.observations("2")
    r = collinearity_intersection([project.photo(p) for p in ids], xy)
    assert np.abs(np.ravel(r.ground) - GROUND[1]).max() > 0.5


def test_mm_observations_stay_accepted_with_a_lens():
    doc = document(image="mm")
    doc["points"] = {"1": {"a": [0.1, 0.2], "b": [-0.1, 0.2]}}
    project = parse_project(doc)
    assert project.points["1"]["a"] == (0.1, 0.2)


def test_the_cli_intersects_px_observations(tmp_path):
    import io
    import json

    path = tmp_path / "p.json"
    path.write_text(json.dumps(document()))
    out, err = io.StringIO(), io.StringIO()
    assert main(["intersect", str(path)], stdout=out, stderr=err) == 0, err.getvalue()
    rows = [line.split(",") for line in out.getvalue().splitlines()[1:]]
    got = np.array([[float(v) for v in r[1:4]] for r in rows])
    np.testing.assert_allclose(got, GROUND, atol=1e-3)


@pytest.mark.parametrize(
    "lens, sensor, match",
    [
        ({"model": "brown", "K1": 0.1}, SENSOR, r'cameras\["c"\]\.lens: a brown lens .*unknown \'K1\''),
        ({"k1": 0.1}, SENSOR, r'cameras\["c"\]\.lens: missing key \'model\''),
        ({"model": "zeiss"}, SENSOR, r'cameras\["c"\]\.lens: lens model must be one of'),
        ({"model": "brown", "k1": "x"}, SENSOR, r'cameras\["c"\]\.lens\.k1'),
        ([1, 2], SENSOR, r'cameras\["c"\]\.lens: expected an object'),
        (LENS, None, r'cameras\["c"\]\.lens: a lens needs the camera\'s pixel grid; add "sensor"'),
        (LENS, {"width_px": 10}, r'cameras\["c"\]\.lens: cannot be used without a valid sensor'),
    ],
)
def test_bad_lens_entries_are_named(lens, sensor, match):
    doc = document(image="mm")
    doc["points"] = {"1": {"a": [0.1, 0.2], "b": [-0.1, 0.2]}}
    doc["cameras"]["c"]["lens"] = lens
    if sensor is None:
        del doc["cameras"]["c"]["sensor"]
    else:
        doc["cameras"]["c"]["sensor"] = sensor
    project = parse_project(doc)  # mm observations: intersection needs no lens
    with pytest.raises(ProjectFileError, match=match):
        project.sensor("a")
    px = copy.deepcopy(doc)
    px["units"]["image"] = "px"
    with pytest.raises(ProjectFileError, match=r"points: image coordinates in px .*" + match):
        parse_project(px)


def test_px_without_a_sensor_and_unknown_units_are_refused():
    doc = document(lens=None)
    del doc["cameras"]["c"]["sensor"]
    with pytest.raises(ProjectFileError, match=r'in px .*has no "sensor" entry'):
        parse_project(doc)
    doc["units"]["image"] = "um"
    with pytest.raises(ProjectFileError, match=r'units\.image must be "mm" or "px"'):
        parse_project(doc)


def test_px_beyond_the_fold_is_refused_naming_the_point():
    doc = document(lens={"model": "brown", "k1": -0.9})
    doc["points"]["1"]["a"] = [-20000.0, -20000.0]
    with pytest.raises(ProjectFileError, match=r'points\["1"\]\["a"\]: pixel position .*beyond the fold'):
        parse_project(doc)


def _ties(project):
    from photolib.tiepoints import TiePoints, Track

    tracks = []
    for qid, obs in document()["points"].items():
        pixel = {pid: (row, col) for pid, (col, row) in obs.items()}
        mm = {pid: project.sensor(pid).pixel_to_photo(*rc) for pid, rc in pixel.items()}
        tracks.append(Track(id=f"t{qid}", keypoint={}, pixel=pixel, mm=mm))
    return TiePoints(photo_ids=["a", "b"], keypoints={}, pairs={}, tracks=tracks, conflicts=[])


def test_tie_points_of_a_camera_with_a_lens_are_written_as_raw_pixels():
    from photolib.tiepoints import tie_point_project

    project = parse_project(document(image="mm") | {"points": {}})
    ties = _ties(project)
    doc = tie_point_project(project, ties)
    assert doc["units"]["image"] == "px" and doc["cameras"]["c"]["lens"] == LENS
    t = ties.tracks[0]
    assert doc["points"][t.id]["a"] == [t.pixel["a"][1], t.pixel["a"][0]]  # [col, row]
    back = parse_project(doc)
    for t in ties.tracks:
        for pid, xy in t.mm.items():
            np.testing.assert_allclose(back.points[t.id][pid], xy, atol=1e-9)
        ids, xy = back.observations(t.id)
        r = collinearity_intersection([back.photo(p) for p in ids], xy)
        np.testing.assert_allclose(r.ground[0], GROUND[int(t.id[1:]) - 1], atol=1e-6)


def test_tie_points_without_a_lens_stay_in_mm():
    from photolib.tiepoints import tie_point_project

    project = parse_project(document(lens=None, image="mm") | {"points": {}})
    doc = tie_point_project(project, _ties(project))
    assert doc["units"]["image"] == "mm"
    assert doc["points"]["t1"]["a"] == list(_ties(project).tracks[0].mm["a"])


def test_monoplot_of_px_observations_through_the_lens():
    from photolib.dem import DEM
    from photolib.monoplot import monoplot

    slope = lambda X, Y: 2.0 + 0.05 * X - 0.02 * Y  # noqa: E731
    ground = GROUND.copy()
    ground[:, 2] = slope(ground[:, 0], ground[:, 1])
    xs, ys = np.arange(-60.0, 61.0, 1.0), np.arange(60.0, -61.0, -1.0)
    dem = DEM(slope(xs[None, :], ys[:, None]), x_origin=-60.0, y_origin=60.0, cell_size=1.0)
    doc = document()
    model = lens_model()
    project = parse_project({**doc, "points": {}})
    doc["points"] = {}
    for i, X in enumerate(ground):
        row, col = model.photo_to_pixel(*collinearity(project.photo("a"), X))
        doc["points"][str(i)] = {"a": [float(col), float(row)]}
    project = parse_project(doc)
    xy = [project.points[str(i)]["a"] for i in range(len(ground))]
    r = monoplot(project.photo("a"), dem, xy)
    np.testing.assert_allclose(r.ground, ground, atol=2e-3)
