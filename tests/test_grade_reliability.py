"""The grade command keeps the command line's promises: usage errors first, one broken notebook never
stops the class, missing notebooks named, an atomic CSV, clean interrupts, no traceback ever.

Kernels are costly (about 2 s each): five notebooks are executed here in all, three of them by one
module-scoped run of the command over a class of broken submissions.
"""

import csv
import io
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from photolib.errors import InputError
from photolib.outputs import leftover_temporaries
from photolib.workbook import grading
from photolib.workbook.grading import COLUMNS, Graded, grade_folder, grade_notebook, main
from photolib.workbook.grading_files import MAX_NOTEBOOK_BYTES, NotebookReadError, read_notebook

try:
    import psutil
except ImportError:  # the interrupt test then reads /proc
    psutil = None

ROOT = Path(__file__).resolve().parent.parent
DLT = "02_intersection_dlt.ipynb"
ROWS_DLT = 11  # the items of exercises 5.1 (7 points) and 5.1-steps (4)


def _nb(*sources):
    cells = [
        {"cell_type": "code", "id": f"c{i}", "metadata": {}, "outputs": [], "execution_count": None, "source": s}
        for i, s in enumerate(sources)
    ]
    return json.dumps({"cells": cells, "metadata": {}, "nbformat": 4, "nbformat_minor": 5})


def _run(argv):
    """The grade command in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    status = main([str(a) for a in argv], stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


def _command(*argv):
    return [sys.executable, "-m", "photolib.workbook.exercises", "grade", *map(str, argv)]


def _env():
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


def _rows(path):
    with open(path, encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


# --------------------------------------------------------------------------- a class of broken submissions

#: Student -> what is in place of their notebook, and the reason the CSV gives.
BROKEN = {
    "b_empty": (b"", "not a notebook (the file is empty)"),
    "b_text": (b"hello {", "not a notebook (invalid JSON at line 1, column 1: Expecting value)"),
    "b_binary": (bytes([0x89, 0x50, 0x4E, 0x47, 0xFF, 0xD8]) * 50, "not a notebook (not UTF-8 text: byte 0x89 at 0)"),
    "b_latin1": (
        b'{"cells": [], "metadata": {"author": "Jos\xe9"}, "nbformat": 4, "nbformat_minor": 5}',
        "not a notebook (not UTF-8 text: byte 0xe9 at 41)",
    ),
    "b_schema": (b'{"a": [1, 2]}', "not a notebook (an object without 'cells')"),
    "b_folder": ("dir", "not a notebook (a directory, not a file)"),
    "b_zero": ("/dev/zero", "not a notebook (a character device, not a file)"),
    "b_fifo": ("fifo", "not a notebook (a named pipe (FIFO), not a file)"),
    "b_large": ("large", "too large to grade (64.0 MiB, more than 32.0 MiB; clear its outputs)"),
    "d_died": (_nb("import os; os._exit(1)").encode(), "the kernel died in cell 0"),
}


def _place(path, what):
    if what == "dir":
        path.mkdir()
    elif what == "/dev/zero":
        path.symlink_to("/dev/zero")
    elif what == "fifo":
        os.mkfifo(path)
    elif what == "large":
        with open(path, "wb") as f:
            f.truncate(2 * MAX_NOTEBOOK_BYTES)  # sparse: no disk used
    else:
        path.write_bytes(what)


@pytest.fixture(scope="module")
def graded_class(tmp_path_factory):
    """One run of the command over a class of mostly broken submissions; three notebooks run (alice's, a
    time-out, a kernel that dies), the others are refused unopened or missing."""
    root = tmp_path_factory.mktemp("class")
    sub = root / "submissions"
    for student, (what, _) in BROKEN.items():
        (sub / student).mkdir(parents=True)
        _place(sub / student / DLT, what)
    (sub / "alice").mkdir()
    noise = "import os\nos.system('echo KERNEL-NOISE; echo KERNEL-NOISE >&2')"  # not on the grader's streams
    (sub / "alice" / DLT).write_text(_nb(noise, "answers_dlt = {'2': [[1.0], [2.0], [3.0]]}"), encoding="utf-8")
    (sub / "e_slow").mkdir()
    slow = _nb("answers_dlt = {'2': [[1.0], [2.0], [3.0]]}", "import time; time.sleep(60)", "answers_dlt = {}")
    (sub / "e_slow" / DLT).write_text(slow, encoding="utf-8")
    (sub / "m_misnamed").mkdir()
    (sub / "m_misnamed" / "02_intersection_DLT.ipynb").write_text(_nb("x = 1"), encoding="utf-8")
    (sub / "n_empty").mkdir()
    (sub / ".ipynb_checkpoints").mkdir()  # hidden: not a student
    os.mkdir(os.fsencode(sub) + b"/o_jos\xe9")  # a folder name that is not UTF-8
    out = root / "grades.csv"
    t = time.monotonic()
    proc = subprocess.run(
        _command(sub, "--out", out, "--timeout", 3), capture_output=True, text=True, timeout=300, env=_env()
    )
    return proc, out, time.monotonic() - t


def _mine(rows, student):
    return [r for r in rows if r["student"] == student]


def test_the_class_is_graded_despite_the_broken_notebooks(graded_class):
    proc, out, seconds = graded_class
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr and seconds < 120  # the FIFO did not hang it
    rows = _rows(out)
    assert list(rows[0]) == list(COLUMNS)
    alice = _mine(rows, "alice")
    assert len(alice) == ROWS_DLT and alice[0]["feedback"].startswith("wrong")
    assert all(r["feedback"] == "not attempted" for r in alice[1:])
    assert "alice" not in proc.stderr and "KERNEL-NOISE" not in proc.stderr + proc.stdout
    assert proc.stdout == f"{len(rows)} rows written to {out}\n"


@pytest.mark.parametrize("student", sorted(BROKEN))
def test_a_notebook_that_cannot_be_read_or_run_scores_zero_with_the_reason(graded_class, student):
    proc, out, _ = graded_class
    reason = BROKEN[student][1]
    rows = _mine(_rows(out), student)
    assert len(rows) == ROWS_DLT and all(r["score"] == "0" for r in rows)
    assert all(r["feedback"].startswith(f"not graded: {DLT}: {reason}") for r in rows), rows[0]["feedback"]
    assert f"{student}/{DLT}: not graded: {reason}" in proc.stderr


def test_a_time_out_scores_what_the_notebook_reached(graded_class):
    proc, out, _ = graded_class
    rows = _mine(_rows(out), "e_slow")
    assert rows[0]["item"] == "point 2" and rows[0]["feedback"].startswith("wrong")  # the answer before the time-out
    assert all(r["feedback"].endswith("the notebook stopped at cell 1: time-out (more than 3 s)") for r in rows)
    assert f"e_slow/{DLT}: did not run to the end: cell 1: time-out (more than 3 s)" in proc.stderr


def test_a_misnamed_notebook_is_named_with_the_near_miss(graded_class):
    proc, out, _ = graded_class
    hint = "02_intersection_DLT.ipynb looks like it: rename it to be graded"
    assert f"m_misnamed: no {DLT} (found: 02_intersection_DLT.ipynb; {hint})" in proc.stderr
    rows = _mine(_rows(out), "m_misnamed")
    assert len(rows) == ROWS_DLT and {(r["score"], r["feedback"]) for r in rows} == {("0", f"not submitted ({hint})")}


def test_an_empty_student_folder_scores_zero_and_is_named(graded_class):
    proc, out, _ = graded_class
    assert f"n_empty: no {DLT} (the folder is empty)" in proc.stderr
    rows = _mine(_rows(out), "n_empty")
    assert len(rows) == ROWS_DLT and {(r["score"], r["feedback"]) for r in rows} == {("0", "not submitted")}


def test_hidden_folders_are_no_students_and_odd_names_are_written(graded_class):
    _, out, _ = graded_class
    students = {r["student"] for r in _rows(out)}
    assert ".ipynb_checkpoints" not in students
    assert "o_jos\\udce9" in students  # a name that is not UTF-8, escaped


# --------------------------------------------------------------------------- usage errors: exit 2, nothing run or written


@pytest.fixture
def submissions(tmp_path, monkeypatch):
    """A class of one with a notebook that would run (it must not: the checks come first)."""
    sub = tmp_path / "sub"
    (sub / "bob").mkdir(parents=True)
    (sub / "bob" / DLT).write_text(_nb("answers_dlt = {}"), encoding="utf-8")

    def no_kernel(*args, **kwargs):
        raise AssertionError("a notebook ran before the usage checks")

    monkeypatch.setattr(grading, "run_submission", no_kernel)
    return sub


def _usage_error(tmp_path, argv, message):
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    status, out, err = _run(argv)
    assert status == 2 and out == "", err
    assert message in err and "error:" in err.splitlines()[0] and len(err.splitlines()) <= 2, err
    assert "Traceback" not in err
    assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == before
    assert not [p for p in tmp_path.rglob("*") if ".partial" in p.name]


def test_a_missing_submissions_folder(tmp_path):
    _usage_error(tmp_path, [tmp_path / "nope", "--out", tmp_path / "g.csv"], "no folder")


def test_a_submissions_folder_that_is_a_file(tmp_path):
    (tmp_path / "sub.zip").write_bytes(b"PK")
    _usage_error(tmp_path, [tmp_path / "sub.zip", "--out", tmp_path / "g.csv"], "is a file, not a folder")


def test_the_folder_of_one_student_instead_of_the_class(submissions, tmp_path):
    argv = [submissions / "bob", "--out", tmp_path / "g.csv"]
    _usage_error(tmp_path, argv, f"(it holds {DLT} itself: give the folder above it)")


@pytest.mark.parametrize("value", ["nan", "inf", "0", "-5", "abc"])
def test_a_timeout_that_is_not_a_positive_finite_number(submissions, tmp_path, value):
    argv = [submissions, "--out", tmp_path / "g.csv", "--timeout", value]
    _usage_error(tmp_path, argv, "argument --timeout: value must be a positive finite number (s)")


def test_out_in_a_missing_folder(submissions, tmp_path):
    _usage_error(tmp_path, [submissions, "--out", tmp_path / "no" / "g.csv"], "does not exist")


def test_out_that_is_a_directory(submissions, tmp_path):
    (tmp_path / "grades").mkdir()
    _usage_error(tmp_path, [submissions, "--out", tmp_path / "grades"], "it exists and is a directory")


def test_out_that_is_read_only(submissions, tmp_path):
    out = tmp_path / "g.csv"
    out.write_text("old\n")
    out.chmod(0o444)
    _usage_error(tmp_path, [submissions, "--out", out], "it is read-only")


@pytest.mark.parametrize("how", ["path", "symlink", "hardlink"])
def test_out_that_is_a_submitted_notebook(submissions, tmp_path, how):
    notebook = submissions / "bob" / DLT
    out = {"path": notebook, "symlink": tmp_path / "g.csv", "hardlink": tmp_path / "g.csv"}[how]
    if how == "symlink":
        out.symlink_to(notebook)
    elif how == "hardlink":
        os.link(notebook, out)
    _usage_error(tmp_path, [submissions, "--out", out], f"--out is the same file as the submitted file bob/{DLT}")


def test_out_named_as_a_notebook(submissions, tmp_path):
    _usage_error(tmp_path, [submissions, "--out", tmp_path / "g.ipynb"], "is a notebook's name")


def test_an_unknown_expected_notebook(submissions, tmp_path):
    argv = [submissions, "--out", tmp_path / "g.csv", "--notebooks", "02_intersection_DLT.ipynb"]
    _usage_error(tmp_path, argv, f"is not a graded notebook; did you mean {DLT}?")


def test_an_unexpected_failure_is_one_line(submissions, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(grading, "check_grades_output", broken)
    _usage_error(tmp_path, [submissions, "--out", tmp_path / "g.csv"], "error: unexpected ZeroDivisionError")


def test_a_failure_while_writing_leaves_the_earlier_csv_as_it_was(submissions, tmp_path, monkeypatch):
    out = tmp_path / "g.csv"
    out.write_bytes(b"student,score\nalice,35\n")
    good = dict.fromkeys(COLUMNS, "x")
    monkeypatch.setattr(grading, "grade_notebook", lambda *a: Graded([good] * 100 + [dict(good, extra=1)], True))
    _usage_error(tmp_path, [submissions, "--out", out], "error: unexpected ValueError")
    assert out.read_bytes() == b"student,score\nalice,35\n" and not list(leftover_temporaries(tmp_path))


def test_help_documents_the_exit_statuses():
    status, out, _ = _run(["--help"])
    assert status == 0 and "exit status:" in out and "130" in out and "--notebooks" in out


# --------------------------------------------------------------------------- the library functions, without kernels


def test_expected_notebooks_not_submitted_score_zero(tmp_path):
    (tmp_path / "ann").mkdir()
    (tmp_path / "ann" / "notes.txt").write_text("x")
    names = [DLT, "03_intersection_collinearity.ipynb"]
    lines = []
    rows, failed = grade_folder(tmp_path, notebooks=names, report=lines.append)
    assert failed == lines == [f"ann: no {n} (found: notes.txt)" for n in names]
    assert len(rows) == ROWS_DLT + 24 and {r["feedback"] for r in rows} == {"not submitted"}
    with pytest.raises(InputError, match="none of the 1 student folders"):
        grade_folder(tmp_path)  # nobody handed in a graded notebook


def test_a_notebook_in_a_subfolder_is_pointed_out(tmp_path):
    (tmp_path / "ann" / "hw2").mkdir(parents=True)
    (tmp_path / "ann" / "hw2" / DLT).write_text(_nb("x = 1"))
    _, failed = grade_folder(tmp_path)
    assert failed == [f"ann: no {DLT} (found: hw2; hw2/{DLT} looks like it: move it up to be graded)"]


# --------------------------------------------------------------------------- corrupted bytes never reach a kernel

VALID = _nb("import numpy as np", "answers_dlt = {'2': [[1.0], [2.0], [3.0]]}").encode()


@st.composite
def corrupted(draw):
    data = bytearray(VALID)
    kind = draw(st.sampled_from(["truncate", "flip", "insert", "random"]))
    if kind == "random":
        return draw(st.binary(max_size=300))
    at = draw(st.integers(0, len(data) - 1))
    if kind == "truncate":
        return bytes(data[:at])
    if kind == "flip":
        data[at] ^= draw(st.integers(1, 255))
        return bytes(data)
    return bytes(data[:at] + draw(st.binary(min_size=1, max_size=8)) + data[at:])


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(corrupted())
def test_corrupted_notebooks_are_refused_with_a_reason_before_any_kernel(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / DLT
        path.write_bytes(data)
        try:
            nb = read_notebook(path)
        except NotebookReadError as e:
            assert str(e).startswith("not a notebook ("), e
            with mock.patch.object(grading, "run_submission", side_effect=AssertionError("a kernel for it")):
                g = grade_notebook("eve", path, timeout=5)
            assert not g.ran and not g.graded and len(g.rows) == ROWS_DLT
            assert {r["score"] for r in g.rows} == {0}
            assert all(r["feedback"] == f"not graded: {DLT}: {e}" for r in g.rows)
            return
    assert all(isinstance(c.source, str) and isinstance(c.metadata, dict) for c in nb.cells)


# --------------------------------------------------------------------------- interrupts


def _children(pid):
    """The live descendants of ``pid`` (psutil when installed, else /proc)."""
    if psutil is not None:
        return [c.pid for c in psutil.Process(pid).children(recursive=True)]
    parents = {}
    for entry in filter(str.isdigit, os.listdir("/proc")):
        state = _state(int(entry))
        if state and state[0] != "Z":
            parents.setdefault(int(state[1]), []).append(int(entry))
    found, todo = [], [pid]
    while todo:
        kids = parents.get(todo.pop(), [])
        found += kids
        todo += kids
    return found


def _state(pid):
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def _alive(pid):
    if psutil is not None:
        try:
            return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False
    state = _state(pid)
    return state is not None and state[0] != "Z"


SLEEPER = (
    "import subprocess, time\n"
    "child = subprocess.Popen(['sleep', '60'])  # started by the kernel: must go too\n"
    "open('started', 'w').close()\n"
    "time.sleep(60)"
)


@pytest.mark.parametrize("sig, status, name", [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")])
def test_an_interrupt_stops_the_kernel_and_writes_nothing(tmp_path, sig, status, name):
    student = tmp_path / "sub" / "al"
    student.mkdir(parents=True)
    (student / DLT).write_text(_nb(SLEEPER), encoding="utf-8")
    out = tmp_path / "grades.csv"
    out.write_bytes(b"earlier grades\n")
    p = subprocess.Popen(_command(tmp_path / "sub", "--out", out), stderr=subprocess.PIPE, text=True, env=_env())
    try:
        start = time.monotonic()
        while not (student / "started").exists() and p.poll() is None and time.monotonic() - start < 120:
            time.sleep(0.05)
        assert p.poll() is None, p.communicate()
        kernels = _children(p.pid)
        assert len(kernels) >= 2  # the kernel and its sleep
        t = time.monotonic()
        p.send_signal(sig)
        _, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert (p.returncode, err) == (status, f"interrupted ({name})\n")
    assert time.monotonic() - t < 10
    assert [k for k in kernels if _alive(k)] == []  # gone when the grader ended, not later
    assert out.read_bytes() == b"earlier grades\n" and not list(leftover_temporaries(tmp_path))
