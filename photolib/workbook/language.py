"""The language of the workbook's own words: ``set_language("fa")`` in the first cell of a Persian notebook.

The Persian notebooks (``notebooks/fa/``, written by :mod:`photolib.workbook.translate`) start with
``from photolib.workbook import set_language; set_language("fa")``. The lessons' prose is translated
in the notebook itself; what the library prints (self-checks, reports) follows :func:`language`,
which the exercises' messages will read once they are translated. Until then the choice is only
recorded, so a Persian notebook runs and prints exactly what its English original prints.
"""

from __future__ import annotations

import os

__all__ = ["LANGUAGES", "LANGUAGE_VARIABLE", "language", "set_language"]

#: The languages of the workbook: English (the source) and Persian.
LANGUAGES = ("en", "fa")

#: The environment variable that holds the choice (so that a subprocess of the kernel sees it too).
LANGUAGE_VARIABLE = "PHOTOLIB_LANGUAGE"


def set_language(code: str | None) -> None:
    """Choose the language of the workbook's messages: "en", "fa", or None for the default (English).

    Examples
    --------
    >>> set_language("fa"); language()
    'fa'
    >>> set_language(None); language()
    'en'
    """
    if code is None:
        os.environ.pop(LANGUAGE_VARIABLE, None)
        return
    if code not in LANGUAGES:
        raise ValueError(f"language must be one of {LANGUAGES}, not {code!r}")
    os.environ[LANGUAGE_VARIABLE] = code


def language() -> str:
    """The language chosen by :func:`set_language` (or ``$PHOTOLIB_LANGUAGE``), else "en"."""
    code = os.environ.get(LANGUAGE_VARIABLE, "en")
    return code if code in LANGUAGES else "en"
