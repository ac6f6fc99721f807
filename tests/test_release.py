"""The release a course hands out: student copies, data, photolib, requirements, README -- and no answer.

The folder is searched for every line of every solution region of the solution notebooks (and of
their written answers), and for the numbers the solution notebooks print in their exercise cells.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from test_exercise_variants import EXERCISES, honest_answers

from photolib.errors import InputError
from photolib.workbook.exercises.release import write_release
from photolib.workbook.student_copies import BEGIN, END, NOTEBOOK_DIR, is_solution_cell

SOLUTIONS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
TEXT_SUFFIXES = {".ipynb", ".json", ".py", ".pyi", ".md", ".txt", ".csv", ".toml", ".yaml", ".prj", ".asc"}


def _source(cell):
    return "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]


def _solution_lines(nb):
    """The lines of every solution region (code) and every written answer (markdown), stripped."""
    lines = []
    for cell in nb["cells"]:
        if not is_solution_cell(cell):
            continue
        src = _source(cell).split("\n")
        if cell["cell_type"] == "markdown":
            lines += src
            continue
        inside = False
        for line in src:
            if line.strip() in (BEGIN, END):
                inside = line.strip() == BEGIN
            elif inside:
                lines.append(line)
    # short lines (")", "else:", "X = x") are everyone's; a solution's own lines are longer
    return {line.strip() for line in lines if len(line.strip()) >= 24 and not line.strip().startswith("#")}


def _printed_numbers(nb):
    """The numbers the solution cells print (at least 6 significant digits: answers, not inputs)."""
    numbers = set()
    for cell in nb["cells"]:
        if cell["cell_type"] != "code" or not is_solution_cell(cell):
            continue
        for out in cell.get("outputs", []):
            text = out.get("text") or "".join(out.get("data", {}).get("text/plain", ""))
            text = "".join(text) if isinstance(text, list) else text
            for m in re.findall(r"-?\d+\.\d+", text):
                if len(m.replace("-", "").replace(".", "").strip("0")) >= 6:
                    numbers.add(m)
    return numbers


@pytest.fixture(scope="module")
def release(tmp_path_factory):
    out = tmp_path_factory.mktemp("release") / "course"
    write_release(out, student="s0042")
    texts = {}
    for path in out.rglob("*"):
        if path.is_file() and path.suffix in TEXT_SUFFIXES:
            texts[path.relative_to(out).as_posix()] = path.read_text(encoding="utf-8", errors="replace")
    return out, texts


def test_release_holds_what_a_student_needs(release):
    out, texts = release
    assert (out / "README.md").is_file() and (out / "requirements.txt").is_file()
    assert (out / "photolib" / "workbook" / "exercises" / "__init__.py").is_file()
    assert (out / "data" / "lecture5.json").is_file() and (out / "data" / "terrain_dem.asc").is_file()
    names = {p.name for p in (out / "notebooks").glob("*.ipynb")}
    assert names == {p.name for p in SOLUTIONS}
    assert not list(out.rglob("exercises/*.ipynb")), "no second copy of the notebooks"
    assert not list(out.rglob("__pycache__"))
    assert json.loads((out / "notebooks" / "student.json").read_text()) == {"student": "s0042"}
    requirements = texts["requirements.txt"]
    assert "-e ." in requirements and "numpy" in requirements
    assert "nbgrader" not in requirements and "pytest" not in requirements


def test_release_holds_no_solution_line(release):
    _, texts = release
    found = []
    for path in SOLUTIONS:
        for line in _solution_lines(json.loads(path.read_text(encoding="utf-8"))):
            found += [(path.name, line, where) for where, text in texts.items() if line in text]
    assert not found, found[:5]


def test_release_holds_no_printed_answer(release):
    """The numbers the solution notebooks print; those of the exercises with own data are the lecture's (the
    worked example may show them), so for those the release's student's own answers are searched below."""
    _, texts = release
    found = []
    for path in SOLUTIONS:
        if path.name in EXERCISES:
            continue
        for n in _printed_numbers(json.loads(path.read_text(encoding="utf-8"))):
            # a DEM grid (.asc) holds some 10^5 heights of 3 decimals: any such number is in it by chance
            found += [
                (path.name, n, where) for where, text in texts.items() if n in text and not where.endswith(".asc")
            ]
    assert not found, found[:5]


def _numbers(value):
    try:
        values = np.ravel(np.asarray(value, dtype=float))
    except (TypeError, ValueError):  # a choice such as ("3", "x")
        return
    for v in values:
        for d in (3, 4, 6):
            text = f"{v:.{d}f}"
            if len(text.replace("-", "").replace(".", "").strip("0")) >= 6:
                yield text


def test_release_holds_no_answer_of_its_student(release):
    _, texts = release
    found = []
    for name in EXERCISES:
        for grade_id, answers in honest_answers(name, "s0042").items():
            values = answers.values() if isinstance(answers, dict) else [answers]
            numbers = {n for v in values for n in _numbers(v)}
            found += [(grade_id, n, w) for n in numbers for w, t in texts.items() if n in t and not w.endswith(".asc")]
    assert not found, found[:5]


def test_released_notebooks_have_no_outputs_in_exercises(release):
    out, _ = release
    for path in (out / "notebooks").glob("*.ipynb"):
        nb = json.loads(path.read_text(encoding="utf-8"))
        if any(is_solution_cell(c) for c in nb["cells"]):
            assert all(not c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code"), path.name


def test_release_refuses_a_folder_with_something_in_it(tmp_path):
    (tmp_path / "old.txt").write_text("x")
    with pytest.raises(InputError, match="not an empty folder"):
        write_release(tmp_path)
    with pytest.raises(InputError, match="student id"):
        write_release(tmp_path / "new", student="a b")
    assert not (tmp_path / "new").exists()


def test_release_command(tmp_path):
    from photolib.workbook.exercises.release import release_main

    assert release_main([str(tmp_path / "r")]) == 0
    assert not (Path(tmp_path / "r" / "notebooks" / "student.json")).exists()
    assert release_main([str(tmp_path / "r")]) == 2
