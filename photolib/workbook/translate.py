"""The Persian edition: translation catalogues of the English lessons, their checks, the Persian notebooks.

One source of truth: the English notebooks and pages, and the gettext catalogues of their messages in
``docs/locales/fa/LC_MESSAGES/`` (one ``.po`` file per page: ``index.po``, ``conventions.po``,
``lessons/00_guide.po``, ...). The Persian book is built from them by Sphinx (``-D language=fa``);
the Persian notebooks ``notebooks/fa/NN_*.ipynb`` are written from them by this module.

    python -m photolib.workbook.translate                       # write notebooks/fa/ (translated lessons)
    python -m photolib.workbook.translate --check               # exit 1 if a catalogue or notebook is not right
    python -m photolib.workbook.translate --update-catalogues   # after an English change: new msgids

A page counts as translated when it is listed in :data:`TRANSLATED`; its catalogue must then pass
:func:`check_catalogue` (no fuzzy or empty message, math, code and link targets kept, the glossary's
terms used the glossary's way). The translator's guide is ``docs/locales/README.md``.
"""

from __future__ import annotations

import argparse
import copy
import re
import subprocess
import sys
import tempfile
import unicodedata
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from .student_copies import NOTEBOOK_DIR, notebook_text

__all__ = [
    "LANGUAGE",
    "TRANSLATED",
    "LOCALE_DIR",
    "PERSIAN_NOTEBOOK_DIR",
    "FIRST_CELL",
    "renumber_after_first_cell",
    "catalogue_pages",
    "read_messages",
    "glossary_terms",
    "check_catalogue",
    "translate_notebook",
    "write_notebooks",
    "update_catalogues",
    "main",
]

ROOT = NOTEBOOK_DIR.parent
DOCS = ROOT / "docs"
#: The language of the translation.
LANGUAGE = "fa"
#: Where the catalogues are: ``LOCALE_DIR / "fa" / "LC_MESSAGES" / "lessons" / "00_guide.po"``.
LOCALE_DIR = DOCS / "locales"
#: The Persian notebooks, one per translated lesson.
PERSIAN_NOTEBOOK_DIR = NOTEBOOK_DIR / LANGUAGE

#: The pages whose catalogue is complete and checked (docnames of the book). A translator who has
#: finished a lesson adds it here, e.g. "lessons/01_rotation_and_collinearity".
TRANSLATED = (
    "index",
    "conventions",
    "lessons/00_guide",
    "lessons/01_rotation_and_collinearity",
    "lessons/02_intersection_dlt",
    "lessons/03_intersection_collinearity",
    "lessons/04_multiphoto_precision",
    "lessons/05_monoplotting_dem",
    "lessons/06_analytical_rectification",
    "lessons/07_orthophoto",
    "lessons/08_rectification_from_gcps",
    "lessons/09_real_photos",
    "lessons/A1_code_generation",
)

#: The first cell of every Persian notebook.
FIRST_CELL = 'from photolib.workbook import set_language\n\nset_language("fa")'

# ----------------------------------------------------------------------------- catalogues


def catalogue_pages() -> list[str]:
    """The pages that have a catalogue: the front page, the conventions and every lesson."""
    lessons = sorted(p.stem for p in (DOCS / "lessons").glob("*.nblink"))
    return ["index", "conventions", *(f"lessons/{name}" for name in lessons)]


def _po_path(page: str) -> Path:
    return LOCALE_DIR / LANGUAGE / "LC_MESSAGES" / f"{page}.po"


def read_messages(page: str) -> list[tuple[str, str, bool]]:
    """The messages of a page's catalogue: (msgid, msgstr, fuzzy), in the catalogue's order."""
    from babel.messages.pofile import read_po

    with _po_path(page).open("rb") as f:
        catalogue = read_po(f)
    return [(m.id, m.string or "", m.fuzzy) for m in catalogue if m.id]


def update_catalogues() -> list[str]:
    """Bring every catalogue up to date with the English pages (``sphinx -b gettext``, then sphinx-intl).

    New messages arrive with an empty msgstr, changed ones as fuzzy with the old translation; the
    translations of unchanged messages are kept. Returns the pages whose catalogue was written.
    """
    from sphinx_intl.basic import update

    with tempfile.TemporaryDirectory() as tmp:
        out, pots = Path(tmp) / "gettext", Path(tmp) / "pot"
        subprocess.run(
            [sys.executable, "-m", "sphinx", "-q", "-b", "gettext", str(DOCS), str(out)], check=True, cwd=ROOT
        )
        for page in catalogue_pages():
            target = pots / f"{page}.pot"
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes((out / f"{page}.pot").read_bytes())
        update(str(LOCALE_DIR), str(pots), (LANGUAGE,), line_width=100, jobs=1)
    return catalogue_pages()


# ----------------------------------------------------------------------------- checks

_MATH = re.compile(r"\$\$.+?\$\$|\$[^$]+\$")
_ROLE = re.compile(r"\{([\w:.-]+)\}`([^`]*)`")
_CODE = re.compile(r"(?<![}`])`([^`]+)`")
_LINK = re.compile(r"\]\(([^()\s]+)\)")
_ENGLISH_SPAN = re.compile(r'<span\b[^>]*\blang="en"[^>]*>.*?</span>', re.DOTALL)
_GLOSSARY_ROW = re.compile(r"^\|\s*([^|]+?)\s*\|\s*<span[^>]*>([^<]+)</span>\s*\|\s*$", re.MULTILINE)
_PERSIAN_SUFFIX = "(?:ها|های|هایی|ی|ای|ات)?"


def _role_target(body: str) -> str:
    m = re.search(r"<([^<>]+)>\s*$", body)
    return (m.group(1) if m else body).strip()


def placeholders(text: str) -> dict[str, Counter]:
    """What a translation keeps as it is: math, code spans, roles' targets, link targets."""
    without_roles = _ROLE.sub(" ", text)
    return {
        "math": Counter(_MATH.findall(text)),
        "code": Counter(_CODE.findall(_MATH.sub(" ", without_roles))),
        "roles": Counter(f"{{{r}}}{_role_target(b)}" for r, b in _ROLE.findall(text)),
        "links": Counter(_LINK.findall(text)),
    }


def _normal(text: str) -> str:
    """Persian text for comparing terms: Arabic letter forms made Persian, no ezafe mark, no spaces or zero-width
    joiners."""
    text = unicodedata.normalize("NFC", text).replace("ي", "ی").replace("ك", "ک").replace("ة", "ه")
    text = text.replace("\u06c0", "\u0647").replace("\u0654", "")  # ۀ / هٔ (the ezafe): the term's own letters
    return re.sub(r"[\s\u200c\u200f\u200e-]+", "", text)


def glossary_terms(guide: str | Path = NOTEBOOK_DIR / "00_guide.ipynb") -> list[tuple[str, str]]:
    """The glossary of lesson 00 as (English term, Persian term) pairs, longest English term first.

    Read from the glossary cell itself (its table rows ``| فارسی | <span ...>English</span> |``):
    a parenthesis is an explanation, not part of the term, and "a / b" on both sides are two terms.
    """
    import nbformat

    cell = next(c for c in nbformat.read(guide, as_version=4).cells if "Glossary" in c.source and "|---|" in c.source)
    pairs = []
    for persian, english in _GLOSSARY_ROW.findall(cell.source):
        if english.strip() == "English":
            continue
        strip = lambda s: re.sub(r"\s+", " ", re.sub(r"\([^)]*\)", " ", s)).strip()  # noqa: E731
        fa_terms, en_terms = strip(persian).split(" / "), strip(english).split(" / ")
        if len(fa_terms) != len(en_terms):
            fa_terms = fa_terms[:1] * len(en_terms)
        pairs += [(e.strip(), f.strip()) for e, f in zip(en_terms, fa_terms)]
    return sorted(pairs, key=lambda p: -len(p[0]))


def _terms_missing(msgid: str, msgstr: str, terms: list[tuple[str, str]]) -> list[str]:
    """The glossary terms of the English message that its translation does not render the glossary's way."""
    english = _ENGLISH_SPAN.sub(" ", _MATH.sub(" ", _CODE.sub(" ", _ROLE.sub(" ", msgid))))
    english = re.sub(r"\\text\{[^{}]*\}", " ", english)  # a label inside display math stays as it is
    taken: list[tuple[int, int]] = []
    persian = _normal(msgstr)
    missing = []
    for en, fa in terms:
        for m in re.finditer(rf"(?<![\w-]){re.escape(en)}(?:s|es)?(?![\w-])", english, flags=re.IGNORECASE):
            if any(m.start() < end and start < m.end() for start, end in taken):
                continue
            taken.append((m.start(), m.end()))
            words = [re.escape(_normal(w)) for w in fa.split()]
            if not re.search(_PERSIAN_SUFFIX.join(words) + _PERSIAN_SUFFIX, persian):
                missing.append(f"{en!r} -> {fa!r}")
    return missing


def check_catalogue(page: str, terms: list[tuple[str, str]] | None = None) -> list[str]:
    """What is not right in a translated page's catalogue (empty when it is complete and consistent)."""
    terms = glossary_terms() if terms is None else terms
    problems = []
    for msgid, msgstr, fuzzy in read_messages(page):
        short = msgid if len(msgid) < 70 else msgid[:67] + "..."
        if fuzzy:
            problems.append(f"{page}: fuzzy (the English changed; check the translation, then drop the flag): {short}")
        if not msgstr.strip():
            problems.append(f"{page}: not translated: {short}")
            continue
        mine, theirs = placeholders(msgid), placeholders(msgstr)
        for kind in mine:
            if mine[kind] != theirs[kind]:
                lost, added = mine[kind] - theirs[kind], theirs[kind] - mine[kind]
                problems.append(f"{page}: {kind} changed (lost {sorted(lost)}, added {sorted(added)}): {short}")
        for term in _terms_missing(msgid, msgstr, terms):
            problems.append(f"{page}: glossary term {term} not used: {short}")
    return problems


# ----------------------------------------------------------------------------- Persian notebooks


def _markdown_parser():
    from markdown_it import MarkdownIt
    from mdit_py_plugins.dollarmath import dollarmath_plugin

    return MarkdownIt("commonmark").enable("table").use(dollarmath_plugin)


def _message_key(text: str) -> str:
    return " ".join(text.split())


def _translate_table_row(line: str, messages: dict[str, str]) -> str:
    cells = re.split(r"(?<!\\)\|", line)
    inner = [
        f" {messages.get(_message_key(c), c.strip())} " if c.strip() else c for c in cells[1:-1]
    ]  # the first and last pieces lie outside the row's bars
    return "|".join([cells[0], *inner, cells[-1]])


def translate_markdown(source: str, messages: dict[str, str]) -> str:
    """A markdown cell with each message (paragraph, heading, list item, table cell) replaced by its translation.

    ``messages`` maps a message (its whitespace collapsed) to its translation; a message without
    one stays English. Raw HTML blocks and display math are left as they are.
    """
    lines = source.split("\n")
    tokens = _markdown_parser().parse(source)
    replace: dict[int, str | None] = {}  # line number -> new text (None: the line is dropped)
    for i, token in enumerate(tokens):
        if token.type == "tr_open" and token.map:
            row = token.map[0]
            if not re.fullmatch(r"[\s|:-]+", lines[row]):
                replace[row] = _translate_table_row(lines[row], messages)
            continue
        if token.type != "inline" or not token.map or tokens[i - 1].type not in ("paragraph_open", "heading_open"):
            continue
        start, end = token.map
        if any(n in replace for n in range(start, end)):
            continue
        translated = messages.get(_message_key(token.content))
        if translated is None:
            continue
        first = lines[start]
        head = first[: len(first) - len(first.lstrip())] if tokens[i - 1].type == "paragraph_open" else ""
        if tokens[i - 1].type == "heading_open":
            head = first[: first.index("#")] + tokens[i - 1].markup + " "
        else:
            marker = re.match(r"^(\s*(?:[-*+]|\d+[.)])\s+)", first)
            head = marker.group(1) if marker and token.content.split("\n")[0] in first[marker.end() :] else head
        replace[start] = head + translated
        for n in range(start + 1, end):
            replace[n] = None
    out = [replace.get(n, line) for n, line in enumerate(lines)]
    return "\n".join(line for line in out if line is not None)


def translate_notebook(notebook, messages: dict[str, str]):
    """The Persian notebook: :data:`FIRST_CELL` first, markdown translated, code and outputs unchanged.

    A translated markdown cell is wrapped in ``<div dir="rtl" lang="fa">`` so that Jupyter lays it out
    right to left (``jupyter/custom/custom.css`` keeps its code and math left to right).
    """
    import nbformat

    nb = copy.deepcopy(notebook)
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            translated = translate_markdown(cell.source, messages)
            if translated != cell.source:  # right to left in Jupyter (the markdown inside is still parsed)
                translated = f'<div dir="rtl" lang="{LANGUAGE}">\n\n{translated}\n\n</div>'
            cell.source = translated
    first = nbformat.v4.new_code_cell(FIRST_CELL)
    first.id = "set-language-fa"
    first.metadata = {"tags": ["set-language"]}
    nb.cells.insert(0, first)
    renumber_after_first_cell(nb)
    return nb


def renumber_after_first_cell(nb) -> None:
    """Execution counts as a run top to bottom in a fresh kernel gives them with the added first cell: it is 1,
    every code cell after it (and its ``execute_result``) one more than in the English notebook."""
    count = 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        count += 1
        cell.execution_count = count
        for output in cell.get("outputs", []):
            if output.get("output_type") == "execute_result":
                output["execution_count"] = count


def _lesson_notebooks() -> list[tuple[str, Path]]:
    out = []
    for page in TRANSLATED:
        if page.startswith("lessons/"):
            link = DOCS / f"{page}.nblink"
            out.append((page, ROOT / link.read_text(encoding="utf-8").strip()))
    return out


def _as_notebook_links(text: str) -> str:
    """A message as the notebook has it: the book's links to a lesson (``NAME.nblink``) as ``NAME.ipynb``."""
    return re.sub(r"\]\(([^()\s/#]+)\.nblink(#[^()\s]*)?\)", r"](\1.ipynb\2)", text)


def write_notebooks(check: bool = False) -> list[str]:
    """Write (or, with ``check``, compare) ``notebooks/fa/`` for the translated lessons; the stale ones' names."""
    import nbformat

    stale = []
    PERSIAN_NOTEBOOK_DIR.mkdir(exist_ok=True)
    wanted = set()
    for page, english in _lesson_notebooks():
        messages = {
            _message_key(_as_notebook_links(m)): _as_notebook_links(s)
            for m, s, fuzzy in read_messages(page)
            if s.strip() and not fuzzy
        }
        notebook = nbformat.read(english, as_version=4)
        persian = translate_notebook(notebook, messages)
        persian.metadata["photolib"] = {"language": LANGUAGE, "translated_from": f"notebooks/{english.name}"}
        target = PERSIAN_NOTEBOOK_DIR / english.name
        wanted.add(target.name)
        text = notebook_text(persian)
        if not target.exists() or target.read_text(encoding="utf-8") != text:
            stale.append(target.name)
            if not check:
                target.write_text(text, encoding="utf-8")
    for extra in sorted(PERSIAN_NOTEBOOK_DIR.glob("*.ipynb")):
        if extra.name not in wanted:
            stale.append(extra.name)
            if not check:
                extra.unlink()
    return stale


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: write the Persian notebooks, check everything (``--check``), or update the catalogues."""
    parser = argparse.ArgumentParser(prog="python -m photolib.workbook.translate", description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if a check fails")
    parser.add_argument("--update-catalogues", action="store_true", help="new English messages into the .po files")
    args = parser.parse_args(argv)
    if args.update_catalogues:
        update_catalogues()
        print(f"catalogues updated in {LOCALE_DIR.relative_to(ROOT)}/{LANGUAGE}/LC_MESSAGES")
        return 0
    terms = glossary_terms()
    problems = [p for page in TRANSLATED for p in check_catalogue(page, terms)]
    for problem in problems:
        print(problem)
    stale = write_notebooks(check=args.check)
    if args.check:
        for name in stale:
            print(f"notebooks/{LANGUAGE}/{name} is out of date: python -m photolib.workbook.translate")
        ok = not problems and not stale
        print(f"{len(TRANSLATED)} translated pages: {'all right' if ok else 'see above'}")
        return 0 if ok else 1
    print(f"Persian notebooks written: {', '.join(stale) if stale else 'none changed'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
