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
the first exercise).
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
language = "en"

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    # MathJax 3 shipped inside the package and copied to _static/mathjax: no network at build or view time
    "sphinx-mathjax-offline",
    "photolib_book",
]

exclude_patterns = ["_build", "_ext", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints"]
templates_path = []

# ----------------------------------------------------------------------------- notebooks (myst-nb)
nb_execution_mode = "off"  # render the outputs stored in the notebooks
STUDENT_EDITION = tags.has("student")  # noqa: F821 (Sphinx puts `tags` into this file's namespace)
nb_custom_formats = {
    ".nblink": ("photolib_book.read_notebook_link", {"root": str(ROOT), "student": STUDENT_EDITION}, False)
}
nb_merge_streams = True  # one block per cell for consecutive print() output
myst_enable_extensions = ["dollarmath", "amsmath"]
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
html_css_files = ["rtl.css"]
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
