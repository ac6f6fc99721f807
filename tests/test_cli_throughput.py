"""The command line at array speed (issue 13, item 2), with the same text as before: the project's
points read into arrays, the library called once per set of photos, the CSV formatted in blocks."""

import copy
import csv
import io
import json
import math
import warnings

import numpy as np
import pytest
from cli_run import run
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from photolib import collinearity, collinearity_intersection, dlt_from_orientation, dlt_intersection, load_project
from photolib.cli.project import read_project
from photolib.cli.tables import Constant, Count, Number, PointTable, Table, Text, read_points_csv, write_table
from photolib.errors import PhotolibError, ProjectFileError
from photolib.report import csv_number
from photolib.workbook.datasets import data_path

LECTURE = json.loads(data_path("lecture5.json").read_text())
CAMPAIGN = settings(
    max_examples=40, deadline=None, database=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


# --------------------------------------------------------------------------- the CSV text


def reference_text(header, columns, n):
    """What csv.writer with csv_number cells writes (the command line before the rewrite)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    for k in range(n):
        row = []
        for c in columns:
            if isinstance(c, Text):
                row.append(c.values[k])
            elif isinstance(c, Number):
                row.append(csv_number(c.values[k], c.decimals))
            elif isinstance(c, Count):
                row.append(str(int(c.values[k])))
            else:
                row.append(c.text)
        writer.writerow(row)
    return out.getvalue()


numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e-3, 1e-3),
    st.sampled_from([-0.0, 0.0, -5e-5, 5e-5, -4.9999e-5, 0.00005, -0.00005000001, 1e300, -1e-300]),
)


@CAMPAIGN
@given(
    st.integers(1, 40).flatmap(
        lambda n: st.tuples(
            st.just(n),
            st.lists(st.text(max_size=6), min_size=n, max_size=n),
            st.lists(numbers, min_size=n, max_size=n),
            st.integers(0, 8),
            st.lists(st.integers(-(10**6), 10**6), min_size=n, max_size=n),
        )
    ),
    st.text(max_size=5),
)
def test_the_table_text_is_what_csv_writer_wrote(data, constant):
    n, ids, values, decimals, counts = data
    columns = [Text(ids), Number(np.array(values), decimals), Count(np.array(counts)), Constant(constant)]
    out = io.StringIO()
    write_table(out, Table(("point", "X", "n", "c"), columns))
    assert out.getvalue() == reference_text(("point", "X", "n", "c"), columns, n)


def test_points_csv_fast_and_line_by_line_agree(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text('point,x,y\n a ,1.5,-2\n"b,c", 3e2 ,4_0\n\n"d\n",inf,1\n')
    with pytest.raises(PhotolibError, match="line 5: x, y must be finite numbers"):
        read_points_csv(str(path), PointTable("point", ("point", "x", "y"), "mm"))
    path.write_text('point,x,y,extra\n a ,1.5,-2,q\n"b,c", 3e2 ,4_0,\n\n"d\n",1,1\n')
    ids, values = read_points_csv(str(path), PointTable("point", ("point", "x", "y"), "mm"))
    assert ids == ["a", "b,c", "d"] and values.tolist() == [[1.5, -2.0], [300.0, 40.0], [1.0, 1.0]]


# --------------------------------------------------------------------------- the project file


def _same(project, points, reference):
    assert sorted(project.photos) == sorted(reference.photos) and project.control == reference.control
    assert points.ids == list(reference.points)
    for k, pid in enumerate(points.ids):
        photos = points.groups[points.group[k]]
        assert list(photos) == list(reference.points[pid])
        xy = points.xy(np.array([k]), points.group[k], range(len(photos)))[0]
        assert xy.tolist() == [list(v) for v in reference.points[pid].values()]


values = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.integers(-(10**6), 10**6),
    st.just(10**500),
    st.booleans(),
    st.none(),
    st.text(max_size=3),
    st.lists(st.floats(-100, 100), max_size=3),
)


@CAMPAIGN
@given(st.data())
def test_read_project_agrees_with_load_project(tmp_path, data):
    """On mutations of the lecture's file: the same project and points, or the same refusal."""
    doc = copy.deepcopy(LECTURE)
    for _ in range(data.draw(st.integers(0, 3))):
        clean = sorted(p for p, obs in doc["points"].items() if isinstance(obs, dict) and len(obs) == 2)
        if not clean:
            break
        pid = data.draw(st.sampled_from(clean))
        kind = data.draw(st.sampled_from(["value", "photo", "drop", "new", "point"]))
        obs = doc["points"][pid]
        if kind == "value" and all(isinstance(v, list) and len(v) == 2 for v in obs.values()):
            obs[data.draw(st.sampled_from(sorted(obs)))][data.draw(st.integers(0, 1))] = data.draw(values)
        elif kind == "photo":
            obs[data.draw(st.sampled_from(["1", "2", "3", ""]))] = data.draw(st.lists(values, max_size=3))
        elif kind == "drop":
            obs.pop(data.draw(st.sampled_from(sorted(obs))))
        elif kind == "new":
            doc["points"][data.draw(st.text(max_size=4))] = {"2": [1.0, 2.0], "1": [3.0, 4.0]}
        else:
            doc["points"][pid] = data.draw(values)
    if data.draw(st.booleans()):
        doc["photos"]["3"] = {"camera": "cam"}
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            reference = load_project(path)
    except ProjectFileError as e:
        with pytest.raises(ProjectFileError) as info:
            read_project(path)
        assert str(info.value) == str(e)
        return
    project, points = read_project(path)
    _same(project, points, reference)


def test_a_big_clean_file_takes_the_fast_path(tmp_path):
    doc = copy.deepcopy(LECTURE)
    doc["points"] = {str(k): {"1": [float(k), 1.0], "2": [2, -3.5]} for k in range(1000)}
    doc["points"]["x"] = {"2": [1.0, 2.0], "1": [5.0, 6.0]}
    doc["control"] = {}
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    project, points = read_project(path)
    _same(project, points, load_project(path))
    assert points.groups == [("1", "2"), ("2", "1")] and project.points == {}


# --------------------------------------------------------------------------- intersect: the same rows as point by point


def _mixed(tmp_path):
    """Points seen in photos 1-2, 2-1, 1-2-3 (3 oriented), 1-4 (4 not oriented), one photo, parallel rays."""
    doc = copy.deepcopy(LECTURE)
    doc["photos"]["3"] = {"camera": "cam", "omega": -1, "phi": 1, "kappa": 3, "X0": 1100, "Y0": 1700, "Z0": 1610}
    doc["photos"]["4"] = {"camera": "cam"}
    project = load_project(data_path("lecture5.json"))
    photos = {**project.photos}
    rng = np.random.default_rng(1)
    points = {}
    from photolib.io import parse_project

    photos["3"] = parse_project(doc).photos["3"]
    for k in range(60):
        g = np.array([rng.uniform(1200, 1700), rng.uniform(900, 1500), rng.uniform(100, 250)])
        seen = [("1", "2"), ("2", "1"), ("1", "2", "3"), ("1", "4"), ("1", "2", "4"), ("2",)][k % 6]
        points[f"q{k}"] = {
            p: (collinearity(photos[p], g) + rng.normal(0, 0.003, 2)).tolist() if p != "4" else [1.0, 2.0] for p in seen
        }
    far = np.array([1.0e9, 1.0e9, 0.0])  # rays meet at a tiny angle
    points["far"] = {p: collinearity(photos[p], far, check=False).tolist() for p in ("1", "2")}
    doc["points"] = points
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps(doc))
    return path


def _point_by_point(path, method):
    """The rows and failures as the command line computed them before: DLT point by point, collinearity per set of photos."""
    project = load_project(path)
    rows, failures, groups = {}, {}, {}
    for pid, obs in project.points.items():
        ids = tuple(i for i in obs if i in project.photos)
        if len(ids) < 2:
            failures[pid] = f"seen in {len(ids)} oriented photo(s); intersection needs at least two"
        else:
            groups.setdefault(ids, []).append(pid)
    for ids, pts in groups.items():
        photos = [project.photos[i] for i in ids]
        xy = np.array([[project.points[p][i] for i in ids] for p in pts])
        if method == "dlt":
            for k, pid in enumerate(pts):
                try:
                    r = dlt_intersection([dlt_from_orientation(p) for p in photos], xy[k])
                except PhotolibError as e:
                    failures[pid] = str(e)
                    continue
                cells = [csv_number(v, 4) for v in r.ground[0]] + [str(len(ids))]
                rows[pid] = [pid, *cells, csv_number(np.abs(r.residuals[0]).max(), 6), csv_number(r.condition[0], 3)]
            continue
        r = collinearity_intersection(photos, xy, errors="flag", history=False)
        for k, pid in enumerate(pts):
            if r.status[k] != "ok":
                failures[pid] = str(r.errors[k]).split(": ", 1)[-1]
                continue
            s = r.suspect[k]
            rows[pid] = [
                pid,
                *[csv_number(v, 4) for v in r.ground[k]],
                *[csv_number(v, 6) for v in [*r.sigma[k], r.sigma0[k]]],
                str(r.redundancy),
                str(len(ids)),
                str(int(r.iterations[k])),
                r.initial_method,
                csv_number(np.abs(r.residuals[k]).max(), 6),
                f"{s[0]}:{s[1]}" if s else "",
            ]
    return rows, failures, list(project.points)


@pytest.mark.parametrize("method", ["collinearity", "dlt"])
def test_intersect_gives_the_rows_of_the_point_by_point_computation(tmp_path, method):
    path = _mixed(tmp_path)
    rows, failures, order = _point_by_point(path, method)
    code, out, err = run(["intersect", path, "--method", method])
    got = list(csv.reader(io.StringIO(out)))[1:]
    assert got == [rows[p] for p in order if p in rows]
    assert err.splitlines() == [f"point {p}: {failures[p]}" for p in order if p in failures]
    assert code == 1 and "far" in failures and len(rows) == 40


def test_intersect_points_option_keeps_the_given_order_and_repeats(tmp_path):
    path = _mixed(tmp_path)
    code, out, err = run(["intersect", path, "--points", "q7", "q0", "q5", "q7"])
    assert [r[0] for r in csv.reader(io.StringIO(out))][1:] == ["q7", "q0", "q7"]
    assert err == "point q5: seen in 1 oriented photo(s); intersection needs at least two\n" and code == 1
    code, _, err = run(["intersect", path, "--points", "q1", "nope"])
    assert code == 2 and "no point(s) nope" in err


def test_normalized_dlt_is_close_to_the_plain_dlt():
    a = list(csv.DictReader(io.StringIO(run(["intersect", data_path("lecture5.json"), "--method", "dlt"])[1])))
    b = run(["intersect", data_path("lecture5.json"), "--method", "dlt", "--normalize"])[1]
    for r, s in zip(a, csv.DictReader(io.StringIO(b))):
        assert all(math.isclose(float(r[k]), float(s[k]), abs_tol=2e-4) for k in "XYZ")


def test_coinciding_photos_fail_every_point_of_the_group_quickly(tmp_path):
    doc = copy.deepcopy(LECTURE)
    doc["photos"]["2"].update(X0=1114.0, Y0=862.0, Z0=1600.0)
    doc["points"] = {str(k): LECTURE["points"]["1"] for k in range(20000)}
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    code, out, err = run(["intersect", path, "--method", "dlt"])
    assert code == 1 and out.count("\n") == 1 and err.count("same perspective centre") == 20000
