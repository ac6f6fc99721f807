"""Project files that cannot be used: refused with a short ProjectFileError, never another exception (issue 11).

The deterministic cases first (special files, size, encoding, nesting, duplicate keys, wrong types,
the plausibility rule for radians), then a Hypothesis campaign over project-file text: random
JSON-ish text, and mutations of data/lecture5.json (values replaced by any JSON value, keys removed
or repeated, bytes changed). Set PHOTOLIB_CAMPAIGN_EXAMPLES to run the campaign longer; with ``-s``
the counts of its outcomes are printed at the end of the module.
"""

import collections
import copy
import json
import os
import subprocess
import sys
import threading
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import photolib.io as project_io
from photolib.errors import InputError, PlausibilityWarning, ProjectFileError
from photolib.io import Project, load_project, parse_project
from photolib.workbook.datasets import data_path

LECTURE_TEXT = data_path("lecture5.json").read_text()
LECTURE = json.loads(LECTURE_TEXT)

#: A message a user reads must be short (the CLI prints it as one or two lines).
SHORT = 300


def write(folder, content, name="p.json"):
    path = folder / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content if isinstance(content, str) else json.dumps(content), encoding="utf-8")
    return path


def refused(path, match):
    with pytest.raises(ProjectFileError, match=match) as info:
        load_project(path)
    message = str(info.value)
    assert len(message) < SHORT and message.count("\n") == 0, message
    return message


def lecture(**changes):
    """A copy of the lecture's document with ``"a/b/c": value`` changes."""
    doc = copy.deepcopy(LECTURE)
    for where, value in changes.items():
        *keys, last = where.split("/")
        node = doc
        for key in keys:
            node = node[key]
        node[last] = value
    return doc


# --------------------------------------------------------------------------- files that are not project files


def test_directory_fifo_and_device_are_refused_before_reading(tmp_path):
    assert "is a directory, not a regular file" in refused(tmp_path, "not a regular file")
    if hasattr(os, "mkfifo"):
        fifo = tmp_path / "pipe.json"
        os.mkfifo(fifo)
        done = []
        reader = threading.Thread(target=lambda: done.append(refused(fifo, "not a regular file")), daemon=True)
        reader.start()
        reader.join(timeout=20)  # returns at once: the FIFO is not opened (nobody writes to it)
        if reader.is_alive():  # it waits for a writer: be one, so that the thread ends
            with open(fifo, "w"):
                pass
        assert done and "FIFO" in done[0]
    if os.path.exists("/dev/zero"):
        assert "is a device" in refused("/dev/zero", "not a regular file")


def test_too_large_is_refused_before_reading(tmp_path):
    big = tmp_path / "big.json"
    with open(big, "wb") as fh:  # sparse: 1 GiB + 1 byte of size, no data written
        fh.truncate(project_io.MAX_PROJECT_BYTES + 1)
    message = refused(big, "more than a project file may have")
    assert "1,073,741,825 bytes" in message and "MAX_PROJECT_BYTES" in message


def test_missing_unreadable_and_bad_paths(tmp_path):
    refused(tmp_path / "nope.json", "no such file")
    refused(str(tmp_path / "a\0b.json"), r"cannot read the file \(ValueError\)")
    refused(write(tmp_path, "{}") / "below-a-file.json", "cannot read the file")


def test_cli_refuses_special_files_quickly(tmp_path):
    """A FIFO used to hang the command forever and /dev/zero to read until MemoryError."""
    paths = [tmp_path]
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "pipe.json")
        paths.append(tmp_path / "pipe.json")
    if os.path.exists("/dev/zero"):
        paths.append("/dev/zero")
    for path in paths:
        p = subprocess.run(
            [sys.executable, "-m", "photolib", "intersect", str(path)], capture_output=True, text=True, timeout=60
        )
        assert p.returncode == 2 and p.stdout == "", (path, p.stderr)
        assert p.stderr.startswith("error: ") and "regular file" in p.stderr and "Traceback" not in p.stderr
        assert len(p.stderr.strip().splitlines()) <= 2


# --------------------------------------------------------------------------- text that is not a usable document


@pytest.mark.parametrize(
    "content, match",
    [
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
        ('{"a": ' + "[" * 100_000, "nested too deeply|not valid JSON"),
        (LECTURE_TEXT.replace("1114.0", "1" * 5000), r'photos\["1"\].X0: expected a finite number'),
        (LECTURE_TEXT.replace("1114.0", "-" + "9" * 5000 + ".5e10"), r'photos\["1"\].X0: expected a finite number'),
        (LECTURE_TEXT.replace("Space", "Sp\xe4ce").encode("latin-1"), r"not a text \(UTF-8\) file: byte 0xe4"),
        (bytes(range(256)) * 4, r"not a text \(UTF-8\) file|not valid JSON"),
        (b"\x89PNG\r\n\x1a\n" + bytes(200), r"not a text \(UTF-8\) file"),
        ("", "not valid JSON"),
        ("[]", "must hold a JSON object"),
        (LECTURE_TEXT.replace('"camera": "cam"', '"camera": ["cam"]', 1), r"unknown camera id \[\"cam\"\]"),
        (LECTURE_TEXT.replace('"camera": "cam"', '"camera": {"id": "cam"}', 1), r"unknown camera id \{"),
    ],
)
def test_unusable_text_gives_a_short_message(tmp_path, content, match):
    refused(write(tmp_path, content), match)


def test_5000_digit_number_in_an_unknown_key_is_harmless(tmp_path):
    project = load_project(write(tmp_path, LECTURE_TEXT.replace('"title"', '"big": ' + "7" * 5000 + ', "title"')))
    assert project.raw["big"] == float("inf") and sorted(project.photos) == ["1", "2"]


def test_long_values_are_shortened(tmp_path):
    doc = lecture(**{"points/1/1": list(range(100_000)), "photos/2/camera": "c" * 200_000})
    assert "cccc..." in refused(write(tmp_path, doc), "unknown camera id")
    doc = lecture(**{"points/1/1": list(range(100_000))})
    assert "[0, 1, 2," in refused(write(tmp_path, doc), r"expected image coordinates \[x, y\]")
    doc = lecture(**{"units/angles": "d" * 10_000})
    refused(write(tmp_path, doc), "units.angles must be")


# --------------------------------------------------------------------------- duplicate keys


@pytest.mark.parametrize(
    "old, new, where",
    [
        ('"photos": {', '"photos": {"2": {"camera": "cam"}, ', r'duplicate key "2" in photos:'),
        ('"omega": 2.0,', '"omega": 2.0, "omega": 3.0,', r'duplicate key "omega" in photos\["1"\]:'),
        ('"cameras": {', '"cameras": {"cam": {"x0": 0, "y0": 0, "f": 100}, ', r'duplicate key "cam" in cameras:'),
        ('"points": {', '"points": {"8": {}, ', r'duplicate key "8" in points:'),
        ('"1": [38.0049, 4.7325],', '"1": [1.0, 2.0], "1": [38.0049, 4.7325],', r'duplicate key "1" in points\["2"\]:'),
        ('"units": {', '"units": {"angles": "rad", ', r'duplicate key "angles" in units:'),
        ('"title"', '"units": {}, "title"', r'duplicate key "units" in the top-level object'),
    ],
)
def test_duplicate_keys_are_refused_naming_key_and_place(tmp_path, old, new, where):
    assert LECTURE_TEXT.count(old) >= 1
    message = refused(write(tmp_path, LECTURE_TEXT.replace(old, new, 1)), where)
    assert "may appear only once" in message


def test_duplicate_keys_in_nested_lists_and_unknown_keys(tmp_path):
    doc = LECTURE_TEXT.replace('"f": 152.14', '"f": 152.14, "sensor": {"fiducials": [{}, {"row": 1, "row": 2}]}')
    refused(write(tmp_path, doc), r'duplicate key "row" in cameras\["cam"\]\["sensor"\]\["fiducials"\]\[1\]')
    doc = LECTURE_TEXT.replace('"title"', '"extra": [[{"k": 1, "k": 1}]], "title"')
    refused(write(tmp_path, doc), r'duplicate key "k" in extra\[0\]\[0\]')


# --------------------------------------------------------------------------- sensor values must be numbers


@pytest.mark.parametrize(
    "sensor, match",
    [
        (
            {"width_px": "4000", "height_px": 4000, "pixel_size": 0.0575},
            r'sensor.width_px: expected a number, got "4000"',
        ),
        ({"width_px": 4000, "height_px": "4000", "pixel_size": 0.0575}, r"sensor.height_px: expected a number"),
        ({"width_px": 4000, "height_px": 4000, "pixel_size": "0.0575"}, r"sensor.pixel_size: expected a number"),
        ({"width_px": True, "height_px": 4000, "pixel_size": 0.0575}, r"sensor.width_px: expected a number, got true"),
        ({"width_px": [1], "height_px": 4000, "pixel_size": 0.0575}, r"sensor.width_px: expected a number"),
        ({"width_px": 4000, "height_px": 4000, "pixel_size": None}, r"sensor.pixel_size: expected a number"),
    ],
)
def test_sensor_fields_given_as_strings_are_refused(tmp_path, sensor, match):
    project = load_project(write(tmp_path, lecture(**{"cameras/cam/sensor": sensor})))
    assert project.sensors == {}  # intersection still works; the sensor is refused where it is needed
    with pytest.raises(ProjectFileError, match=match):
        project.sensor("1")


def test_numeric_sensor_fields_still_work(tmp_path):
    sensor = {"width_px": 4000, "height_px": 4000.0, "pixel_size": 0.0575}
    assert load_project(write(tmp_path, lecture(**{"cameras/cam/sensor": sensor}))).sensor("1").shape == (4000, 4000)


# --------------------------------------------------------------------------- "angles": "rad" that look like degrees


def _rad(**angles):
    doc = lecture(**{"units/angles": "rad"})
    for pid, values in angles.items():
        doc["photos"][pid].update(values)
    return doc


def _load_warnings(path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        project = load_project(path)
    return project, [w for w in caught if issubclass(w.category, PlausibilityWarning)]


def test_degrees_in_a_radians_file_warn(tmp_path):
    """The issue's case: 2, 3, 6.1 read as radians put point 1 at Z = 1536 m, with no word."""
    project, caught = _load_warnings(write(tmp_path, _rad()))
    assert project.angle_unit == "rad" and len(caught) == 2  # read as the file says, but said
    text = str(caught[0].message)
    assert text.startswith(str(tmp_path)) and 'photos["1"]: omega = 2 rad (115 deg) and phi = 3 rad (172 deg)' in text
    assert '"angles": "deg"' in text and len(text) < SHORT
    assert caught[0].filename == __file__  # points at the caller, not at photolib


def test_angles_over_a_full_turn_in_radians_are_refused(tmp_path):
    message = refused(write(tmp_path, _rad(**{"2": {"kappa": 7.0}})), r'photos\["2"\].kappa: 7 is more than')
    assert '"angles": "deg"' in message
    refused(write(tmp_path, _rad(**{"1": {"omega": -6.3}})), r'photos\["1"\].omega: -6.3 is more than a full turn')
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a full turn exactly is still an angle, and kappa may be large
        _, caught = _load_warnings(
            write(tmp_path, _rad(**{pid: {"omega": 0.1, "phi": -0.2, "kappa": 2 * np.pi} for pid in "12"}))
        )
    assert caught == []


def test_plausible_radians_and_degrees_files_do_not_warn(tmp_path):
    doc = _rad(
        **{pid: {k: float(np.radians(LECTURE["photos"][pid][k])) for k in ("omega", "phi", "kappa")} for pid in "12"}
    )
    assert _load_warnings(write(tmp_path, doc))[1] == []
    assert (
        _load_warnings(write(tmp_path, _rad(**{pid: {"omega": 0.5, "phi": -0.5, "kappa": -3.1} for pid in "12"})))[1]
        == []
    )
    assert _load_warnings(write(tmp_path, lecture(**{"photos/1/omega": 50.0})))[1] == []  # the rule is for rad
    _, caught = _load_warnings(
        write(tmp_path, _rad(**{pid: {"omega": 0.0, "phi": -0.6 if pid == "1" else 0.0, "kappa": 0.0} for pid in "12"}))
    )
    assert len(caught) == 1 and "phi = -0.6 rad (-34 deg)" in str(caught[0].message)
    assert _load_warnings(data_path("resection_example.json"))[1] == []


def test_parse_project_warns_and_refuses_the_same(tmp_path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parse_project(_rad())
    assert [w.category for w in caught] == [PlausibilityWarning] * 2
    assert str(caught[1].message).startswith('photos["2"]: omega = 3.5 rad (201 deg) and phi = 2 rad (115 deg)')
    with pytest.raises(ProjectFileError, match=r'photos\["1"\].phi: 100 is more than a full turn'):
        parse_project(_rad(**{"1": {"phi": 100}}))


# --------------------------------------------------------------------------- the campaign

EXAMPLES = int(os.environ.get("PHOTOLIB_CAMPAIGN_EXAMPLES", "60"))
OUTCOMES = collections.Counter()


@pytest.fixture(scope="module", autouse=True)
def campaign_counts():
    yield
    if OUTCOMES:
        print("\nproject-file campaign:", dict(sorted(OUTCOMES.items())))


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("campaign")


def outcome(path, kind):
    """Load ``path``: a Project, or a ProjectFileError/InputError with a short message; nothing else."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            project = load_project(path)
        except (ProjectFileError, InputError) as e:
            message = str(e)
            assert 0 < len(message) < SHORT and message.count("\n") == 0, message
            assert message.startswith(str(path)), message
            OUTCOMES[f"{kind}: clear error"] += 1
            result = message
        else:
            assert isinstance(project, Project)
            for pid in [*project.photos, *project.unoriented]:
                assert np.all(np.isfinite(project.photos[pid].M)) if pid in project.photos else True
                try:
                    project.sensor(pid)
                except ProjectFileError as e:
                    assert len(str(e)) < SHORT, str(e)
            OUTCOMES[f"{kind}: loaded"] += 1
            result = project
    for w in caught:  # only photolib's own, short warnings: no RuntimeWarning, no DeprecationWarning
        assert issubclass(w.category, PlausibilityWarning) and len(str(w.message)) < SHORT, w
        OUTCOMES[f"{kind}: plausibility warnings"] += 1
    OUTCOMES[f"{kind}: cases"] += 1
    return result, len(caught)


class Pairs(list):
    """A JSON object written from its (key, value) pairs, so that a key can appear twice."""


def dump(value):
    if isinstance(value, Pairs):
        return "{" + ", ".join(f"{json.dumps(k)}: {dump(v)}" for k, v in value) + "}"
    if isinstance(value, dict):
        return dump(Pairs(value.items()))
    if isinstance(value, list):
        return "[" + ", ".join(map(dump, value)) + "]"
    return json.dumps(value)


scalars = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.integers(-(10**400), 10**400)
    | st.floats()  # NaN and infinities too (written as NaN, Infinity)
    | st.sampled_from([0, -1, 1e-300, 1e308, 2.0, 3.0, 6.1, 7.0, 100.0, 4000, "cam", "1", "2", "deg", "rad", ""])
    | st.text(max_size=20)
)
json_values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)


def _containers(doc):
    """Every (container, key) of the document: the places a mutation can change."""
    out, stack = [], [doc]
    while stack:
        node = stack.pop()
        keys = list(node) if isinstance(node, dict) else range(len(node)) if isinstance(node, list) else []
        for key in keys:
            out.append((node, key))
            stack.append(node[key])
    return out


ANGLES = ("omega", "phi", "kappa")


@st.composite
def mutated_lecture(draw):
    """The lecture's document with 1-4 changes; returns (text, has_duplicate_key)."""
    doc = copy.deepcopy(LECTURE)
    doc["cameras"]["cam"]["sensor"] = {"width_px": 4000, "height_px": 4000, "pixel_size": 0.0575}
    if draw(st.booleans()):
        doc["units"]["angles"] = "rad"
        for p in doc["photos"].values():
            p.update({k: float(np.radians(p[k])) for k in ANGLES})
    duplicate = False
    for _ in range(draw(st.integers(1, 4))):
        places = _containers(doc)
        node, key = places[draw(st.integers(0, len(places) - 1))]
        op = draw(st.sampled_from(["replace", "replace", "delete", "wrap", "duplicate", "rename", "angle"]))
        photos = doc.get("photos")
        if op == "angle" and isinstance(photos, dict) and photos and all(isinstance(p, dict) for p in photos.values()):
            node, key = photos[draw(st.sampled_from(sorted(photos)))], draw(st.sampled_from(ANGLES))
            node[key] = draw(st.floats(-10, 10) | st.sampled_from([0.5, 2 * np.pi, 2.0, 3.0, 6.1, 7.0]))
        elif op == "replace":
            node[key] = draw(json_values)
        elif op == "delete":
            del node[key]
        elif op == "wrap":
            node[key] = [node[key]]
        elif isinstance(node, dict) and op == "rename":
            node[draw(st.text(max_size=6))] = node.pop(key)
        elif op == "duplicate":  # a key of some object again, with another value
            objects = [(c, k) for c, k in places if isinstance(c[k], dict) and c[k]] + ([(None, None)] if doc else [])
            parent, at = objects[draw(st.integers(0, len(objects) - 1))]
            target = doc if parent is None else parent[at]
            pairs = Pairs([*target.items(), (draw(st.sampled_from(sorted(target))), draw(json_values))])
            if parent is None:
                doc = pairs
            else:
                parent[at] = pairs
            duplicate = True
            break  # a Pairs object is not walked as a dict: stop mutating
    return dump(doc), duplicate


def _flip(text, draw):
    data = bytearray(text.encode("utf-8"))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(data) - 1))
        op = draw(st.sampled_from(["set", "delete", "insert"]))
        if op == "set":
            data[i] = draw(st.integers(0, 255))
        elif op == "delete":
            del data[i]
        else:
            data[i:i] = draw(st.sampled_from([b"{", b"}", b"[", b"]", b'"', b",", b":", b"\\", b"\xff", b"1e999"]))
    return bytes(data)


json_text_chars = st.text(
    alphabet=st.sampled_from(list('{}[]":,0123456789.-+eE \n\\tnulfasr"ucam\x00\u00e4')), max_size=200
)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(json_text_chars | st.text(max_size=100) | st.binary(max_size=200) | json_values.map(dump))
def test_campaign_random_text(folder, text):
    outcome(write(folder, text, "random.json"), "random text")


@settings(max_examples=2 * EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutated_lecture())
def test_campaign_mutated_lecture(folder, case):
    text, duplicate = case
    result, warned = outcome(write(folder, text, "mutated.json"), "mutated lecture")
    if duplicate:
        assert isinstance(result, str) and "duplicate key" in result, result
        OUTCOMES["mutated lecture: duplicate key, refused"] += 1
    if isinstance(result, Project):  # the plausibility rule, as documented
        photos = result.photos.values()
        rad = result.angle_unit == "rad"
        assert not rad or all(abs(a) <= 2 * np.pi for p in photos for a in (p.omega, p.phi, p.kappa))
        assert warned == (sum(rad and max(abs(p.omega), abs(p.phi)) > 0.5 for p in photos))


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_campaign_changed_bytes(folder, data):
    outcome(write(folder, _flip(LECTURE_TEXT, data.draw), "bytes.json"), "changed bytes")
