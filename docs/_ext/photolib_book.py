"""Sphinx extension of the photolib book: lessons read from ``notebooks/``, the API pages.

- :func:`read_notebook_link` is the myst-nb reader of ``docs/lessons/*.nblink`` (see ``conf.py``):
  a link file holds the path of a solution notebook relative to the repository root, and the
  book renders that notebook with its stored outputs.  The notebook is a dependency of its
  page, so an incremental build picks up a re-executed notebook.
- Every ``notebooks/*.ipynb`` must have a link file: a missing one is a warning (an error
  under ``-W``), so a new lesson cannot silently miss the book.
- ``.. photolib-api:: public`` writes the reference of ``photolib.__all__``, one section per
  module that defines the names (the names are documented as ``photolib.NAME``, the way they
  are imported); ``.. photolib-api:: workbook`` documents the public modules of
  :mod:`photolib.workbook`.  Both follow the code, so a name added to ``__all__`` or a module
  moved needs no edit here.  Each section has a label for links from other pages: ``api-`` and
  the module path after ``photolib.``, dots and underscores as hyphens (``api-dlt-resection``, ``api-workbook-scene``).
- The book shows a lesson as a reader needs it: nbval's ``# NBVAL_...`` markers are taken out of
  the code, a check cell's bare score (``5.0``) is labelled (``score: 5.0 of 5``), and the student
  edition keeps the outputs of the data cells that an exercise's task refers to.
- ``-D language=fa`` (the Persian edition, catalogues in ``docs/locales``) makes the pages right
  to left: ``<html lang="fa" dir="rtl">`` and ``_static/fa.css``.
- The docstrings are written to be read as plain text too, where ``|w|`` is an absolute value;
  reStructuredText would take it for a substitution.  :func:`escape_bars` escapes those bars
  (outside literals, literal blocks, directives and doctests) after numpydoc has done its work.
"""

import ast
import importlib
import inspect
import os
import pkgutil
import re
import sys
from pathlib import Path

import nbformat
from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.pycode import ModuleAnalyzer
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

LINK_SUFFIX = ".nblink"
LESSONS = "lessons"

logger = logging.getLogger(__name__)


# ----------------------------------------------------------------------------- lessons


# a markdown link to a sibling notebook, [text](02_intersection_dlt.ipynb) or (...ipynb#part)
_NOTEBOOK_LINK = re.compile(r"\]\((?![a-z]+:)([^()\s/#]+)\.ipynb(#[^()\s]*)?\)")


def lesson_path(text: str, root: str, student: bool = False) -> Path:
    """The notebook a link file names (its path relative to ``root``); in the student edition its student copy.

    The student copy is ``notebooks/exercises/NAME.ipynb`` where one exists (a lesson with exercises);
    a lesson without exercises is the same in both editions.
    """
    path = Path(root) / text.strip()
    copy = path.parent / "exercises" / path.name
    return copy if student and copy.exists() else path


def _nbgrader(cell) -> dict:
    return cell.get("metadata", {}).get("nbgrader", {})


def _names(source: str) -> tuple[set[str], set[str]]:
    """(names a cell's code reads, names it binds); IPython magics and shell lines are left out."""
    code = "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in source.splitlines())
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return {"<unparsable>"}, set()
    read, bound = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            (read if isinstance(node.ctx, ast.Load) else bound).add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            bound.add(node.name)
        elif isinstance(node, ast.alias):
            bound.add((node.asname or node.name).split(".")[0])
    return read, bound


def _restore_lesson_outputs(copy: nbformat.NotebookNode, solution: nbformat.NotebookNode) -> None:
    """Give a student copy the solution's outputs of the lesson cells and of the exercises' data cells.

    A student copy has no outputs at all (as nbgrader releases it), which leaves a book page without
    its figures. The cells before the first exercise are the lesson itself, the same source in both
    notebooks: their outputs are what a student gets by running them. After that, only the data cells
    of a later exercise's task are restored: a plain cell (no exercise cell) between the previous
    exercise's check and the next solution, whose code reads no name that a solution cell (or a cell
    using one) binds, prints the data the task refers to (photo 2's orientation, the pixel to follow).
    Any other cell may show a solution's values and keeps no output.
    """
    tainted: set[str] = set()  # names bound by solutions and by the cells that use them
    exercise_started = False
    for index, (mine, theirs) in enumerate(zip(copy.cells, solution.cells)):
        grader = _nbgrader(theirs)
        if theirs.cell_type != "code":
            continue
        read, bound = _names(theirs.source)
        if grader.get("solution", False):
            exercise_started = True
            tainted |= bound
            continue
        if (read - bound) & tainted:  # (a name the cell binds itself is its own)
            tainted |= bound
            continue
        later = solution.cells[index + 1 :]
        before_task = any(_nbgrader(c).get("solution", False) for c in later if c.cell_type == "code")
        restore = not exercise_started or (not grader and before_task and _feeds_next_solution(later))
        if restore and mine.cell_type == "code" and mine.source == theirs.source:
            mine.outputs = theirs.outputs
            mine.execution_count = theirs.execution_count


def _feeds_next_solution(later: list) -> bool:
    """True when no exercise check comes before the next solution cell (the cell belongs to that task)."""
    for cell in later:
        grader = _nbgrader(cell)
        if grader.get("solution", False):
            return True
        if grader.get("grade", False):
            return False
    return False


_DISPLAY_MATH = re.compile(r"^([ \t]*)\$\$\n(.*?)\n[ \t]*\$\$[ \t]*$", re.MULTILINE | re.DOTALL)


def _top_level_splits(tex: str, separator: str) -> list[str]:
    """``tex`` cut at each ``separator`` outside braces and environments."""
    parts, depth, env, last, i = [], 0, 0, 0, 0
    while i < len(tex):
        if tex.startswith("\\begin{", i):
            env += 1
        elif tex.startswith("\\end{", i):
            env -= 1
        elif tex[i] == "{" and (i == 0 or tex[i - 1] != "\\"):
            depth += 1
        elif tex[i] == "}" and (i == 0 or tex[i - 1] != "\\"):
            depth -= 1
        elif (
            depth == 0
            and env == 0
            and tex.startswith(separator, i)
            and not tex[i + len(separator) : i + len(separator) + 1].isalpha()
        ):
            parts.append(tex[last:i])
            last = i + len(separator)
            i = last
            continue
        i += 1
    return [p.strip() for p in parts + [tex[last:]] if p.strip()]


def break_wide_equations(markdown: str) -> str:
    r"""Display equations set side by side with ``\qquad`` or ``\quad`` stacked one per line instead.

    The book's column is narrower than a Jupyter window, and MathJax 3 breaks no line by itself:
    ``$$ A,\qquad B $$`` becomes ``$$ \begin{gathered} A,\\ B \end{gathered} $$`` in the book.
    """

    def stack(m: re.Match) -> str:
        indent, tex = m.group(1), m.group(2)
        lines = [part for line in _top_level_splits(tex, "\\qquad") for part in _top_level_splits(line, "\\quad")]
        if len(lines) < 2:
            return m.group(0)
        body = "\\\\\n".join(lines)
        return f"{indent}$$\n\\begin{{gathered}}\n{body}\n\\end{{gathered}}\n{indent}$$"

    return _DISPLAY_MATH.sub(stack, markdown)


_NBVAL_MARKER = re.compile(r"^[ \t]*# ?NBVAL_[A-Z_]+[ \t]*\n?", re.MULTILINE)
_BARE_NUMBER = re.compile(r"[0-9]+(\.[0-9]+)?")


def tidy_for_reading(notebook: nbformat.NotebookNode) -> None:
    """What a book page shows of a notebook, in place: no nbval markers, labelled scores, stacked equations.

    A check cell's last line is ``report.score(points)``, whose value (a bare ``5.0``) nbgrader reads;
    in the book it reads ``score: 5.0 of 5``, with the points of the cell's nbgrader metadata.
    """
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            cell.source = break_wide_equations(cell.source)
        if cell.cell_type != "code":
            continue
        cell.source = _NBVAL_MARKER.sub("", cell.source)
        points = _nbgrader(cell).get("points")
        if not _nbgrader(cell).get("grade", False) or points is None:
            continue
        for output in cell.get("outputs", []):
            text = output.get("data", {}).get("text/plain") if output.get("output_type") == "execute_result" else None
            if isinstance(text, str) and _BARE_NUMBER.fullmatch(text.strip()):
                output["data"]["text/plain"] = f"score: {text.strip()} of {points:g}"


def read_notebook_link(text: str, root: str, student: bool = False) -> nbformat.NotebookNode:
    """The notebook named by a link file: its path relative to the repository ``root``.

    With ``student`` (the book built with ``-t student``) the lesson's student copy is read
    instead (:func:`lesson_path`): solutions replaced, and outputs only up to the first exercise.
    Links between the notebooks (``[next](02_intersection_dlt.ipynb)``, right in Jupyter)
    are pointed at the lessons' link files, so that they become links between the pages.
    """
    path = lesson_path(text, root, student)
    notebook = nbformat.read(path, as_version=4)
    if path.parent.name == "exercises":
        _restore_lesson_outputs(notebook, nbformat.read(Path(root) / text.strip(), as_version=4))
    tidy_for_reading(notebook)
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            cell.source = _NOTEBOOK_LINK.sub(r"](\1" + LINK_SUFFIX + r"\2)", cell.source)
    return notebook


def _link_target(app: Sphinx, docname: str) -> Path | None:
    path = Path(app.env.doc2path(docname))
    if path.suffix != LINK_SUFFIX:
        return None
    options = app.config.nb_custom_formats[LINK_SUFFIX][1]
    return lesson_path(path.read_text(encoding="utf-8"), options["root"], options.get("student", False))


def _note_notebook(app: Sphinx, docname: str, source: list[str]) -> None:
    target = _link_target(app, docname)
    if target is not None:
        app.env.note_dependency(str(target))


def _check_every_lesson_linked(app: Sphinx) -> None:
    root = Path(app.config.nb_custom_formats[LINK_SUFFIX][1]["root"])
    lessons = Path(app.srcdir) / LESSONS
    linked = {(root / p.read_text(encoding="utf-8").strip()).resolve() for p in lessons.glob("*" + LINK_SUFFIX)}
    for notebook in sorted((root / "notebooks").glob("*.ipynb")):
        if notebook.resolve() not in linked:
            rel = notebook.relative_to(root).as_posix()
            logger.warning(
                f"{rel} has no page in the book: add docs/{LESSONS}/{notebook.stem}{LINK_SUFFIX} containing the line {rel}"
            )


# ----------------------------------------------------------------------------- API reference

_INLINE_LITERAL = re.compile(r"``.+?``|`[^`]*`")
_LITERAL_START = re.compile(r"^\s*\.\. \S+::|::\s*$")


def _escape_line(line: str) -> str:
    out, last = [], 0
    for m in _INLINE_LITERAL.finditer(line):
        out += [line[last : m.start()].replace("|", "\\|"), m.group(0)]
        last = m.end()
    return "".join(out) + line[last:].replace("|", "\\|")


def escape_bars(lines: list[str]) -> None:
    """Escape ``|`` in reStructuredText ``lines`` (in place) where it is text, not markup."""
    literal_indent = None  # inside a literal block / directive: its introducing line's indent
    doctest = False
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None and (not stripped or indent > literal_indent):
            continue
        literal_indent = None
        if doctest and stripped:
            continue
        doctest = stripped.startswith(">>>")
        table_row = stripped.startswith("|") and stripped.endswith("|") and stripped.count("|") > 2
        if doctest or not stripped or table_row or stripped.startswith(("| ", "+-", "+=")):
            continue  # doctests, line blocks and tables keep their bars
        if _LITERAL_START.search(line):
            literal_indent = indent
        lines[i] = _escape_line(line)


def _escape_docstring_bars(app: Sphinx, what: str, name: str, obj, options, lines: list[str]) -> None:
    escape_bars(lines)


def _summary(module) -> str:
    """First line of a module's docstring (its one-sentence summary)."""
    doc = inspect.getdoc(module) or ""
    return doc.strip().splitlines()[0] if doc.strip() else ""


def _heading(text: str, underline: str) -> list[str]:
    return [text, underline * len(text), ""]


def _data_module(name: str, obj) -> str:
    """The photolib module that defines the data object ``name`` (where its ``#:`` comment is)."""
    for modname, module in sorted(sys.modules.items()):  # importing photolib imported them all
        defines = modname.startswith("photolib.") and getattr(module, name, None) is obj
        if defines and ("", name) in ModuleAnalyzer.for_module(modname).find_attr_docs():
            return modname
    return "photolib"


def _object_lines(full: str, obj, module: str) -> list[str]:
    """Directive documenting ``obj`` as ``full`` (data: with the ``#:`` comment of ``module``)."""
    if inspect.isclass(obj) and issubclass(obj, BaseException):
        return [f".. autoexception:: {full}", "   :no-members:", ""]
    if inspect.isclass(obj):
        return [f".. autoclass:: {full}", ""]
    if callable(obj):
        return [f".. autofunction:: {full}", ""]
    namespace, name = full.rsplit(".", 1)
    docs = ModuleAnalyzer.for_module(module).find_attr_docs().get(("", name), []) if module != "photolib" else []
    value = repr(obj)
    # no machine-specific paths, no screenfuls of data in the signature line
    show = not isinstance(obj, os.PathLike) and "\n" not in value and len(value) <= 120
    options = [f"   :module: {namespace}"] + ([f"   :value: {value}"] if show else [])
    return [f".. py:data:: {name}", *options, ""] + [f"   {line}" for line in docs] + [""]


def public_groups() -> dict[str, list[str]]:
    """``photolib.__all__`` grouped by defining module, in ``__all__`` order: module -> names."""
    photolib = importlib.import_module("photolib")
    groups: dict[str, list[str]] = {}
    for name in photolib.__all__:
        obj = getattr(photolib, name)
        module = obj.__module__ if inspect.isclass(obj) or inspect.isfunction(obj) else _data_module(name, obj)
        groups.setdefault(module, []).append(name)
    return groups


def api_label(module: str) -> str:
    """The label of a module's API page: ``api-`` and the path after ``photolib.``, dots and underscores as hyphens."""
    return "api-" + module.removeprefix("photolib.").replace(".", "-").replace("_", "-")


def module_api_lines(module: str, names: list[str] | None = None) -> list[str]:
    """reStructuredText of the public names that ``module`` defines (documented as ``photolib.NAME``)."""
    photolib = importlib.import_module("photolib")
    names = public_groups()[module] if names is None else names
    lines = [_summary(importlib.import_module(module)), ""]
    lines += [f"Defined in ``{module}``; import them from ``photolib``: ``from photolib import {names[0]}``.", ""]
    for name in names:
        lines += _object_lines(f"photolib.{name}", getattr(photolib, name), module)
    return lines


def public_api_lines() -> list[str]:
    """reStructuredText of all of ``photolib.__all__`` on one page, one section per module."""
    lines: list[str] = []
    for module, names in public_groups().items():
        lines += [f".. _{api_label(module)}:", ""] + _heading(module, "-") + module_api_lines(module, names)
    return lines


def api_index_lines() -> list[str]:
    """The API's index: a table of the modules (link, summary, names) and the toctree of their pages."""
    lines = [
        ".. list-table::",
        "   :header-rows: 1",
        "   :widths: 25 75",
        "",
        "   * - module",
        "     - what it holds",
        "",
    ]
    for module, names in public_groups().items():
        lines += [f"   * - :ref:`{module} <{api_label(module)}>`"]
        lines += [f"     - {_summary(importlib.import_module(module))} ({', '.join(f'``{n}``' for n in names)})"]
    lines += ["", ".. toctree::", "   :hidden:", ""]
    lines += [f"   {API_FOLDER}/{api_label(module)}" for module in public_groups()]
    return lines + [""]


API_FOLDER = "api"


def write_api_pages(app: Sphinx) -> None:
    """One page per module of the public API, ``docs/api/api-MODULE.rst`` (generated, not committed).

    Each page has the module's label at its top, so ``{ref}`rotation <api-rotation>``` links to it.
    A page is rewritten only when its text changes (an incremental build re-reads only those).
    """
    folder = Path(app.srcdir) / API_FOLDER
    folder.mkdir(exist_ok=True)
    wanted = set()
    for module in public_groups():
        label = api_label(module)
        text = "\n".join([f".. _{label}:", "", *_heading(module, "="), f".. photolib-api:: module {module}", ""])
        path = folder / f"{label}.rst"
        wanted.add(path.name)
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
    for stale in folder.glob("*.rst"):
        if stale.name not in wanted:
            stale.unlink()


def workbook_api_lines() -> list[str]:
    """reStructuredText of the public modules of :mod:`photolib.workbook`: docstring, then ``__all__``."""
    workbook = importlib.import_module("photolib.workbook")
    lines: list[str] = []
    for info in pkgutil.iter_modules(workbook.__path__, "photolib.workbook."):
        short = info.name.rsplit(".", 1)[-1]
        if short.startswith("_"):
            continue
        module = importlib.import_module(info.name)
        lines += [f".. _api-workbook-{short.replace('_', '-')}:", ""] + _heading(info.name, "-")
        lines += [f".. automodule:: {info.name}", "   :no-members:", ""]
        for name in getattr(module, "__all__", ()):
            lines += _object_lines(f"{info.name}.{name}", getattr(module, name), info.name)
    return lines


class PhotolibApi(SphinxDirective):
    """``.. photolib-api:: index``, ``public``, ``module photolib.NAME`` or ``workbook``."""

    required_arguments = 1
    optional_arguments = 1

    def run(self) -> list[nodes.Node]:
        which = self.arguments[0]
        makers = {"index": api_index_lines, "public": public_api_lines, "workbook": workbook_api_lines}
        if which == "module" and len(self.arguments) == 2:
            lines = module_api_lines(self.arguments[1])
        elif which in makers:
            lines = makers[which]()
        else:
            raise self.error(f"photolib-api: expected one of {sorted(makers) + ['module NAME']}, got {which!r}")
        source = self.get_source_info()[0]
        content = StringList(lines, source=source)
        section = nodes.section()
        nested_parse_with_titles(self.state, content, section)
        return section.children


# ----------------------------------------------------------------------------- the Persian edition

#: The book's title in the Persian edition.
PERSIAN_TITLE = "photolib — کتاب کار تقاطع فضایی"
_HTML_TAG = re.compile(r'<html\b(?![^>]*\bdir=)([^>]*\blang="fa"[^>]*)>')


def _persian_config(app: Sphinx, config) -> None:
    if config.language == "fa":
        student = " (ویرایش دانشجو)" if app.tags.has("student") else ""
        config.html_title = PERSIAN_TITLE + student


def _persian_style(app: Sphinx) -> None:
    if app.config.language == "fa" and app.builder.format == "html":
        app.add_css_file("fa.css")


def right_to_left(page: str) -> str:
    """The page with ``dir="rtl"`` on its ``<html lang="fa">`` tag (the theme writes ``lang`` only).

    >>> right_to_left('<html lang="fa" data-content_root="./">')
    '<html lang="fa" dir="rtl" data-content_root="./">'
    """
    return _HTML_TAG.sub(lambda m: m.group(0).replace('lang="fa"', 'lang="fa" dir="rtl"', 1), page, count=1)


def _persian_pages(app: Sphinx, exception: Exception | None) -> None:
    if exception is not None or app.config.language != "fa" or app.builder.format != "html":
        return
    for path in Path(app.outdir).rglob("*.html"):
        page = path.read_text(encoding="utf-8")
        rtl = right_to_left(page)
        if rtl != page:
            path.write_text(rtl, encoding="utf-8")


def setup(app: Sphinx) -> dict:
    app.connect("config-inited", _persian_config)
    app.connect("builder-inited", _persian_style)
    app.connect("builder-inited", write_api_pages)
    app.connect("build-finished", _persian_pages)
    app.connect("source-read", _note_notebook)
    app.connect("autodoc-process-docstring", _escape_docstring_bars, priority=900)  # after numpydoc
    app.connect("builder-inited", _check_every_lesson_linked)
    app.add_directive("photolib-api", PhotolibApi)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
