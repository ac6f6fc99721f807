"""What a reader of the book sees of the lessons, checked on the notebooks (no book build).

Each test stands for a reading defect that was fixed: code wider than the book's column, a figure
title that said the wrong thing, a demo output that gave an answer away, the student edition
without the data of a task, nbval's markers and bare scores.
"""

import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
#: The widest code line of a lesson: the book's text column shows about 88 characters of code.
CODE_WIDTH = 88


@pytest.fixture(scope="module")
def book_ext():
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        import photolib_book
    finally:
        sys.path.pop(0)
    return photolib_book


def test_lesson_code_fits_the_book_column():
    wide = []
    for path in NOTEBOOKS:
        for i, cell in enumerate(nbformat.read(path, as_version=4).cells):
            if cell.cell_type == "code":
                wide += [
                    f"{path.name} cell {i}: {len(line)}" for line in cell.source.splitlines() if len(line) > CODE_WIDTH
                ]
    assert not wide, f"code lines longer than {CODE_WIDTH} characters (notebooks/ruff.toml formats to 88): {wide}"


def test_tie_point_title_says_where_the_ties_are():
    from photolib.workbook.ngi import load_ties, ngi_project
    from photolib.workbook.plotting import where_in_photos

    ties = load_ties(project=ngi_project()).ties
    a, b = "0182", "0184"
    pairs = [t for t in ties.tracks if a in t.pixel and b in t.pixel]
    good = [np.array([t.pixel[p] for t in pairs]) for p in (a, b)]
    text = where_in_photos([a, b], good, (1152, 640))
    assert "of 0182 (the right side)" in text and "of 0184 (the left side)" in text and text.endswith("all rows")
    cell = next(
        c
        for c in nbformat.read(ROOT / "notebooks" / "09_real_photos.ipynb", 4).cells
        if "suptitle" in c.source and "tie points" in c.source
    )
    assert "where_in_photos(" in cell.source and "half" not in cell.source


def test_guide_demo_of_a_self_check_gives_nothing_away():
    nb = nbformat.read(ROOT / "notebooks" / "00_guide.ipynb", as_version=4)
    cell = next(c for c in nb.cells if c.cell_type == "code" and "check_exercise_5_1(" in c.source)
    text = "".join(o.get("text", "") + o.get("data", {}).get("text/plain", "") for o in cell.outputs)
    assert "point 2: wrong" in text and "off by" not in text, text


def test_book_hides_nbval_markers_and_labels_scores(book_ext):
    nb = book_ext.read_notebook_link("notebooks/04_multiphoto_precision.ipynb", str(ROOT))
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "NBVAL" not in code and "base_height_explorer(" in code
    scores = [
        o.data["text/plain"]
        for c in nb.cells
        if c.cell_type == "code" and c.metadata.get("nbgrader", {}).get("grade")
        for o in c.outputs
        if o.output_type == "execute_result"
    ]
    assert scores == ["score: 9.0 of 9"], scores


def test_student_edition_keeps_the_data_an_exercise_task_prints(book_ext):
    nb = book_ext.read_notebook_link("notebooks/06_analytical_rectification.ipynb", str(ROOT), student=True)
    shown = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "photo 2: omega = 3.5 deg" in shown and "the pixel: [103, 320]" in shown
    first = next(i for i, c in enumerate(nb.cells) if "nbgrader" in c.metadata)
    for cell in nb.cells[first:]:
        if cell.get("outputs"):
            assert "nbgrader" not in cell.metadata, "no exercise cell shows an output"
            assert "BEGIN SOLUTION" not in cell.source
