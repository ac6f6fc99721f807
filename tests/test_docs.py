"""The book (docs/) builds with no warning and has what a reader needs offline.

One build per test session, exactly the README's command but into a temporary folder
(``python -m sphinx -W -b html docs OUT``); about 15 s on two cores. The tests then read the HTML.
"""

import html
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

import photolib

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
EXTERNAL = re.compile(r"""<(?:script|link|img)\b[^>]*\b(?:src|href)=["'](?:https?:)?//""", re.IGNORECASE)


@pytest.fixture(scope="module")
def book(tmp_path_factory):
    out = tmp_path_factory.mktemp("book") / "html"
    done = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-b", "html", "docs", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, f"the book does not build:\n{done.stdout[-3000:]}\n{done.stderr[-6000:]}"
    assert "WARNING" not in done.stderr, done.stderr
    return out


def _text(path: Path) -> str:
    """The visible text of an HTML page, tags removed, entities decoded, spaces collapsed."""
    page = re.sub(r"<(script|style)\b.*?</\1>", " ", path.read_text(encoding="utf-8"), flags=re.DOTALL)
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", page)).split())


def test_every_notebook_has_a_page(book):
    assert NOTEBOOKS
    for notebook in NOTEBOOKS:
        page = book / "lessons" / f"{notebook.stem}.html"
        assert page.is_file(), f"{notebook.name} has no page in the book"
    pages = {p.relative_to(book).as_posix() for p in book.rglob("*.html")}
    assert not [p for p in pages if "exercises/" in p], "the student copies must not be in the book"


def test_lesson_pages_show_stored_outputs_and_navigation(book):
    page = (book / "lessons" / f"{NOTEBOOKS[1].stem}.html").read_text(encoding="utf-8")
    assert 'class="cell_output' in page, "stored outputs are rendered"
    assert 'class="left-prev"' in page and 'class="right-next"' in page, "Previous/Next links"
    index = (book / "index.html").read_text(encoding="utf-8")
    for notebook in NOTEBOOKS:
        assert f'href="lessons/{notebook.stem}.html"' in index, f"the landing page links {notebook.name}"
    assert (book / "search.html").is_file() and (book / "searchindex.js").is_file()


def test_api_reference_lists_the_public_api_with_docstrings(book):
    pages = sorted((book / "api").glob("api-*.html"))
    assert len(pages) > 10, "one page per module"
    page = "".join(p.read_text(encoding="utf-8") for p in pages)
    missing = [name for name in photolib.__all__ if f'id="photolib.{name}"' not in page]
    assert not missing, f"not in the API reference: {missing}"
    summary = inspect.getdoc(photolib.collinearity_intersection).splitlines()[0]
    assert summary in _text(book / "api" / "api-intersection.html")
    index = (book / "api.html").read_text(encoding="utf-8")
    assert len(index) < 60_000, "the API's index is short: a table of the modules"
    assert all(f'href="api/{p.name}' in index for p in pages), "the index links every module's page"
    workbook = (book / "workbook.html").read_text(encoding="utf-8")
    assert 'id="module-photolib.workbook.datasets"' in workbook


def _prose(path: Path) -> str:
    """A page's text outside math, code and cell outputs."""
    page = path.read_text(encoding="utf-8")
    page = re.sub(r"<(script|style|pre|code)\b.*?</\1>", " ", page, flags=re.DOTALL)
    page = re.sub(r'<(span|div) class="math[^"]*">.*?</\1>', " ", page, flags=re.DOTALL)
    page = re.sub(
        r'<div class="cell_output.*?(?=<div class="cell docutils|<section|</section)', " ", page, flags=re.DOTALL
    )
    return html.unescape(re.sub(r"<[^>]+>", " ", page))


def test_no_raw_tex_in_the_prose(book):
    """Math that myst did not parse shows as raw TeX: stray $, \\frac, \\mathbf in the text."""
    raw = []
    for path in sorted(book.glob("lessons/*.html")) + [book / "index.html", book / "conventions.html"]:
        text = _prose(path)
        raw += [
            f"{path.name}: ...{text[max(0, m.start() - 60) : m.end() + 30]}..."
            for m in re.finditer(r"\$|\\frac|\\mathbf", text)
        ]
    assert not raw, raw


def test_front_page_has_every_lesson_and_links_the_readme(book):
    index = (book / "index.html").read_text(encoding="utf-8")
    rows = re.findall(r"<tr.*?</tr>", index, flags=re.DOTALL)
    for notebook in NOTEBOOKS:
        assert any(f'href="lessons/{notebook.stem}.html"' in row for row in rows), (
            f"no row of the lecture map: {notebook.stem}"
        )
    assert 'href="readme.html#the-book"' in index
    assert (book / "readme.html").is_file()


def test_book_css_wraps_code_and_cues_wide_math(book):
    css = (book / "_static" / "book.css").read_text(encoding="utf-8")
    assert "white-space: pre-wrap" in css and "overflow-x: auto" in css
    page = (book / "lessons" / "01_rotation_and_collinearity.html").read_text(encoding="utf-8")
    assert 'href="../_static/book.css' in page


def test_conventions_page(book):
    text = _text(book / "conventions.html")
    for fact in ("mm", 'unit="deg"', "Mᵀ", "centre", "exit status", "PhotolibError"):
        assert fact in text, fact


def test_math_is_served_from_the_book_itself(book):
    assert (book / "_static" / "mathjax" / "tex-chtml.js").is_file()
    page = (book / "lessons" / f"{NOTEBOOKS[1].stem}.html").read_text(encoding="utf-8")
    sources = re.findall(r"<script\b[^>]*\bsrc=\"([^\"]*mathjax[^\"]*)\"", page, flags=re.IGNORECASE)
    assert sources == ["../_static/mathjax/tex-chtml.js"], sources
    for path in book.rglob("*.html"):
        found = EXTERNAL.findall(path.read_text(encoding="utf-8"))
        assert not found, f"{path.relative_to(book)} loads from the network: {found}"


def test_persian_is_right_to_left(book):
    page = (book / "lessons" / "00_guide.html").read_text(encoding="utf-8")
    assert 'dir="rtl"' in page
    assert 'href="../_static/rtl.css' in page
    css = (book / "_static" / "rtl.css").read_text(encoding="utf-8")
    assert "direction: rtl" in css and "text-align: right" in css


def test_student_edition_reads_the_student_copies():
    """``-t student`` builds the book from the student copies: no solution, no output from the first exercise on."""
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        import photolib_book
    finally:
        sys.path.pop(0)
    copies = {p.name for p in (ROOT / "notebooks" / "exercises").glob("*.ipynb")}
    assert copies, "lessons with exercises have student copies"
    for nb in NOTEBOOKS:
        link = f"notebooks/{nb.name}"
        student = photolib_book.read_notebook_link(link, str(ROOT), student=True)
        text = "\n".join(c.source for c in student.cells)
        if nb.name in copies:
            assert "BEGIN SOLUTION" not in text and "raise NotImplementedError()" in text, nb.name
            first = next(i for i, c in enumerate(student.cells) if "nbgrader" in c.metadata)
            code = [c for c in student.cells[:first] if c.cell_type == "code"]
            assert any(c.outputs for c in code), f"{nb.name}: the lesson keeps its outputs"
            exercise = [c for c in student.cells[first:] if "nbgrader" in c.metadata]
            assert not any(c.get("outputs") for c in exercise), f"{nb.name}: no exercise cell has an output"
        else:  # a lesson without exercises is the same in both editions
            solution = photolib_book.read_notebook_link(link, str(ROOT))
            assert text == "\n".join(c.source for c in solution.cells), nb.name
