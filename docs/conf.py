"""Sphinx configuration of the photolib book: the workbook's lessons and the API reference.

Build (warnings are errors):

    .venv/bin/python -m sphinx -W -b html docs docs/_build/html

The lessons are the solution notebooks of ``notebooks/*.ipynb``, rendered with their stored
outputs (nothing is executed).  Sphinx reads only files below ``docs/``, so each lesson is a
one-line link file ``docs/lessons/NAME.nblink`` holding the notebook's path from the repository
root; :mod:`photolib_book` (in ``docs/_ext``) reads the notebook itself, so nothing is copied.
The student copies in ``notebooks/exercises/`` have no link file of their own: built with
``-t student`` (``sphinx -W -b html -t student docs docs/_build/student``), the book shows each
lesson's student copy instead, the edition to give students (no solutions; outputs only up to
the first exercise, and the data a later exercise's task prints).

The Persian edition is the same book with the translations of ``docs/locales/fa/LC_MESSAGES``
(``-D language=fa``, right to left; see ``docs/locales/README.md``):

    .venv/bin/python -m sphinx -W -b html -D language=fa docs docs/_build/fa
"""

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))

import photolib  # noqa: E402

project = "photolib"
author = "the photolib authors"
version = release = photolib.__version__
language = "en"  # the source language; -D language=fa builds the Persian edition

# ----------------------------------------------------------------------------- translations (gettext)
# One catalogue per page (docs/locales/fa/LC_MESSAGES/lessons/00_guide.po, index.po, ...), made from
# the English pages by `python -m photolib.workbook.translate update`; `sphinx -b gettext` alone
# writes the templates (.pot) of every page, the API pages included, which are not translated.
locale_dirs = ["locales/"]
gettext_compact = False
gettext_uuid = False
gettext_location = False  # no line numbers in the catalogues: a change above a message does not touch it
gettext_last_translator = "the photolib authors"

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    # MathJax 3 shipped inside the package and copied to _static/mathjax: no network at build or view time
    "sphinx-mathjax-offline",
    "photolib_book",
]

exclude_patterns = ["_build", "_ext", "locales", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints"]
templates_path = []

# ----------------------------------------------------------------------------- notebooks (myst-nb)
nb_execution_mode = "off"  # render the outputs stored in the notebooks
STUDENT_EDITION = tags.has("student")  # noqa: F821 (Sphinx puts `tags` into this file's namespace)
nb_custom_formats = {
    ".nblink": ("photolib_book.read_notebook_link", {"root": str(ROOT), "student": STUDENT_EDITION}, False)
}
nb_merge_streams = True  # one block per cell for consecutive print() output
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 2  # links to a section of a page: readme.md#the-book
# no scripts from a CDN: a page with a widget shows its stored static outputs, nothing is loaded from the network
nb_ipywidgets_js = {}

# ----------------------------------------------------------------------------- API reference
autodoc_typehints = "none"  # numpydoc's Parameters and Returns give the types, with units and shapes
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": True}
numpydoc_show_class_members = False  # autodoc's :members: lists them, without stub pages
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# ----------------------------------------------------------------------------- HTML
html_theme = "sphinx_book_theme"
html_title = "photolib — space intersection workbook" + (" (student edition)" if STUDENT_EDITION else "")
html_static_path = ["_static"]
html_css_files = ["rtl.css", "book.css"]  # (the Persian edition adds fa.css: photolib_book)
html_js_files = ["search-offline.js"]
html_last_updated_fmt = None
html_show_copyright = False
html_theme_options = {
    "home_page_in_toc": True,
    "show_navbar_depth": 1,
    "show_toc_level": 2,
    "use_download_button": False,  # the page sources are link files; the notebooks are in the repository
    "use_fullscreen_button": False,
    "use_repository_button": False,
    "navbar_persistent": [],  # the sidebar has the search field; no second one in a header bar
}
