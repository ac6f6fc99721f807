"""The Persian edition: its catalogues, the Persian book, the Persian notebooks, Persian in JupyterLab.

- the catalogue of every page listed in ``photolib.workbook.translate.TRANSLATED`` is complete and
  keeps the English message's math, code and link targets, and uses the glossary's terms (the term
  table is read from the glossary cell of lesson 00, not typed here);
- one build of the Persian book (``-D language=fa``, as ``docs/locales/README.md`` says): right to
  left, and its translated pages' prose is Persian;
- ``notebooks/fa/`` is what ``python -m photolib.workbook.translate`` writes, its code and outputs are
  the English notebooks', and ``00_guide`` runs under nbval (the others are compared, not run);
- JupyterLab, with the repository's ``jupyter`` configuration folder, right-aligns a Persian paragraph
  (a real browser: skipped when chromium or playwright is missing).
"""

import html
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

from photolib.workbook import translate

ROOT = Path(__file__).resolve().parents[1]
ARABIC = re.compile(r"[\u0600-\u06FF\u0750-\u077F\uFB50-\uFDFF\uFE70-\uFEFF]")
LATIN = re.compile(r"[A-Za-z\u00C0-\u024F]")


# ----------------------------------------------------------------------------- catalogues


@pytest.mark.parametrize("page", translate.TRANSLATED)
def test_translated_catalogue_is_complete_and_consistent(page):
    problems = translate.check_catalogue(page)
    assert not problems, "\n".join(problems)


def test_every_page_has_a_catalogue():
    missing = [
        p
        for p in translate.catalogue_pages()
        if not (translate.LOCALE_DIR / "fa" / "LC_MESSAGES" / f"{p}.po").is_file()
    ]
    assert not missing, f"no catalogue (python -m photolib.workbook.translate --update-catalogues): {missing}"
    assert set(translate.TRANSLATED) <= set(translate.catalogue_pages())


def test_glossary_terms_come_from_the_glossary_cell():
    terms = dict(translate.glossary_terms())
    assert len(terms) >= 50
    assert terms["space intersection"] == "تقاطع فضایی"
    assert terms["analytical rectification"] == "ترمیم تحلیلی"
    assert terms["image space"] == "فضای عکسی" and terms["object space"] == "فضای شیایی"  # "a / b" rows
    assert terms["single-photo intersection"] == "تقاطع فضایی تک عکس"  # the parenthesis is no part of it


def test_the_check_sees_a_lost_placeholder_and_a_wrong_term():
    terms = translate.glossary_terms()
    english = "the collinearity equations of $M$ in `photolib` ({doc}`Guide <lessons/00_guide>`)"
    good = "معادلات شرط هم‌خطی $M$ در `photolib` ({doc}`راهنما <lessons/00_guide>`)"
    assert translate.placeholders(english) == translate.placeholders(good)
    assert not translate._terms_missing(english, good, terms)
    assert translate.placeholders(english)["math"] != translate.placeholders(good.replace("$M$", "M"))["math"]
    assert translate._terms_missing(english, "معادلات هم‌خطی $M$", terms)  # not the glossary's term


# ----------------------------------------------------------------------------- the Persian book


@pytest.fixture(scope="module")
def persian_book(tmp_path_factory):
    out = tmp_path_factory.mktemp("book_fa") / "fa"
    done = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-b", "html", "-D", "language=fa", "docs", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, f"the Persian book does not build:\n{done.stdout[-3000:]}\n{done.stderr[-6000:]}"
    assert "WARNING" not in done.stderr, done.stderr
    return out


def _article_prose(path: Path) -> str:
    """The text of a page's article, outside code, math, cell outputs, the toctree and names of API modules."""
    page = path.read_text(encoding="utf-8")
    page = page[page.find('<article class="bd-article"') : page.find("</article>")]
    page = re.sub(r"<(script|style|pre|code)\b.*?</\1>", " ", page, flags=re.DOTALL)
    # the table of contents lists the other pages' titles, translated or not yet
    page = re.sub(r'<div class="toctree-wrapper.*?</ul>\s*</div>', " ", page, flags=re.DOTALL)
    page = re.sub(r'<(span|div) class="math[^"]*">.*?</\1>', " ", page, flags=re.DOTALL)
    page = re.sub(
        r'<div class="cell_output.*?(?=<div class="cell docutils|<section|</section)', " ", page, flags=re.DOTALL
    )
    page = re.sub(r'<span dir="ltr" lang="en">.*?</span>', " ", page, flags=re.DOTALL)  # the glossary's English column
    page = re.sub(
        r'<a class="reference internal" href="[^"]*api/[^"]*".*?</a>', " ", page, flags=re.DOTALL
    )  # module names
    return html.unescape(re.sub(r"<[^>]+>", " ", page))


def test_persian_book_is_right_to_left(persian_book):
    pages = [p for p in sorted(persian_book.rglob("*.html")) if "_static" not in p.parts]
    assert pages
    for path in pages:
        tag = re.search(r"<html\b[^>]*>", path.read_text(encoding="utf-8")).group(0)
        assert 'lang="fa"' in tag and 'dir="rtl"' in tag, f"{path.relative_to(persian_book)}: {tag}"
    page = (persian_book / "lessons" / "00_guide.html").read_text(encoding="utf-8")
    assert 'href="../_static/fa.css' in page
    css = (persian_book / "_static" / "fa.css").read_text(encoding="utf-8")
    for ltr in ("pre", ".math", "mjx-container", ".cell_input", ".cell_output"):
        assert ltr in css, f"{ltr} stays left to right"
    assert "direction: ltr" in css


@pytest.mark.parametrize("page", translate.TRANSLATED)
def test_translated_pages_are_persian(persian_book, page):
    text = _article_prose(persian_book / f"{page}.html")
    arabic, latin = len(ARABIC.findall(text)), len(LATIN.findall(text))
    assert arabic > 500, f"{page}: {arabic} Persian letters"
    assert arabic / (arabic + latin) >= 0.8, f"{page}: only {arabic / (arabic + latin):.0%} of the letters are Persian"


# ----------------------------------------------------------------------------- Persian notebooks


def test_persian_notebooks_are_up_to_date():
    done = subprocess.run(
        [sys.executable, "-m", "photolib.workbook.translate", "--check"], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_persian_notebooks_have_the_english_code_and_outputs():
    persian = sorted(translate.PERSIAN_NOTEBOOK_DIR.glob("*.ipynb"))
    lessons = [p.removeprefix("lessons/") for p in translate.TRANSLATED if p.startswith("lessons/")]
    assert [p.stem for p in persian] == sorted(lessons)
    for path in persian:
        fa = nbformat.read(path, as_version=4)
        en = nbformat.read(ROOT / "notebooks" / path.name, as_version=4)
        assert fa.cells[0].source == translate.FIRST_CELL
        assert len(fa.cells) == len(en.cells) + 1
        codes = [c.execution_count for c in fa.cells if c.cell_type == "code"]
        assert codes == list(range(1, len(codes) + 1)), f"{path.name}: not numbered as a run top to bottom"
        en.cells.insert(0, fa.cells[0])  # the English outputs, numbered as a run with the added first cell
        translate.renumber_after_first_cell(en)
        en.cells.pop(0)
        for mine, theirs in zip(fa.cells[1:], en.cells):
            assert mine.cell_type == theirs.cell_type
            if theirs.cell_type == "code":
                assert mine.source == theirs.source, f"{path.name}: code differs"
                assert mine.outputs == theirs.outputs, f"{path.name}: outputs differ (re-run the translate command)"


def test_persian_guide_runs_under_nbval():
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "-n",
            "0",
            "--nbval",
            "--nbval-current-env",
            "notebooks/fa/00_guide.ipynb",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout[-4000:]


# ----------------------------------------------------------------------------- JupyterLab in a browser


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def jupyterlab(tmp_path_factory):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("no chromium on this machine (apt-get install chromium)")
    pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install playwright)")
    port, token = _free_port(), "photolib-test"
    runtime = tmp_path_factory.mktemp("jupyter_runtime")
    env = dict(
        os.environ,
        JUPYTER_CONFIG_DIR=str(ROOT / "jupyter"),
        JUPYTER_RUNTIME_DIR=str(runtime),
        JUPYTERLAB_WORKSPACES_DIR=str(runtime / "workspaces"),
        JUPYTERLAB_SETTINGS_DIR=str(runtime / "settings"),
    )
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "jupyter",
            "lab",
            "--no-browser",
            "--ip=127.0.0.1",
            f"--port={port}",
            f"--IdentityProvider.token={token}",
            "--ServerApp.open_browser=False",
            "--allow-root",  # (CI runs as root)
            str(ROOT / "notebooks"),
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(120):
            try:
                urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2)
                break
            except OSError:
                time.sleep(0.5)
        else:
            pytest.fail("JupyterLab did not start within 60 s")
        yield chromium, base, token
    finally:
        server.terminate()
        server.wait(timeout=30)


def test_jupyterlab_right_aligns_persian(jupyterlab):
    from playwright.sync_api import sync_playwright

    chromium, base, token = jupyterlab
    args = [
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
    ]
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=args)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.goto(f"{base}/lab/tree/fa/00_guide.ipynb?token={token}", timeout=120_000)
            paragraph = page.locator(".jp-RenderedHTMLCommon [dir='rtl'] p").first
            paragraph.wait_for(timeout=120_000)
            style = paragraph.evaluate("e => { const s = getComputedStyle(e); return [s.direction, s.textAlign] }")
        finally:
            browser.close()
    direction, align = style
    assert direction == "rtl", style
    assert align in ("right", "start"), f"a Persian paragraph is aligned {align!r}"
