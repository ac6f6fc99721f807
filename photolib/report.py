"""Presentation helpers for the workbook: fixed-precision numbers, matrices, and
computed-versus-slide comparisons.

A comparison prints as plain text in a terminal and shows as an HTML table in Jupyter and the
book. Everything here returns or prints deterministic text (no ``np.float64(...)`` reprs, no
``-0.0``), so that notebook outputs are stable under nbval.
"""

from __future__ import annotations

import html
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

__all__ = [
    "fmt",
    "csv_number",
    "matrix_text",
    "show",
    "SlideComparison",
    "compare_with_slide",
    "printed_decimals",
    "html_table",
    "HTML_DIFFERS_STYLE",
]


def fmt(value: float, decimals: int = 4) -> str:
    """A number with a fixed number of decimals and never a negative zero.

    Examples
    --------
    >>> fmt(-0.00001, 3), fmt(2.5, 1), fmt(1234.56789, 2)
    ('0.000', '2.5', '1234.57')
    """
    v = float(value)
    if not np.isfinite(v):
        return str(v)
    text = f"{v:.{decimals}f}"
    if text.startswith("-") and float(text) == 0:
        text = text[1:]
    return text


def csv_number(value: float | None, decimals: int) -> str:
    """A number for a CSV cell: :func:`fmt`, or an empty cell for None, NaN or infinity.

    Examples
    --------
    >>> csv_number(-0.00001, 3), csv_number(float("nan"), 3), csv_number(None, 2)
    ('0.000', '', '')
    """
    if value is None or not np.isfinite(float(value)):
        return ""
    return fmt(value, decimals)


def matrix_text(a: npt.ArrayLike, decimals: int = 4, width: int | None = None) -> str:
    """A 1-D or 2-D array as aligned text with fixed decimals.

    Examples
    --------
    >>> print(matrix_text([[1, -0.00001], [0.5, 12.25]], 2))
    [  1.00   0.00 ]
    [  0.50  12.25 ]
    """
    a = np.atleast_2d(np.asarray(a, dtype=float))
    cells = [[fmt(v, decimals) for v in row] for row in a]
    w = width or max(len(c) for row in cells for c in row)
    return "\n".join("[ " + "  ".join(c.rjust(w) for c in row) + " ]" for row in cells)


def show(label: str, a: npt.ArrayLike, decimals: int = 4) -> None:
    """Print ``label`` and the array ``a`` as aligned fixed-precision text."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 0:
        print(f"{label} = {fmt(a, decimals)}")
    elif a.ndim == 1:
        print(f"{label} = {matrix_text(a, decimals)}")
    else:
        print(f"{label} =")
        print(matrix_text(a, decimals))


def printed_decimals(text: object) -> int:
    """Number of decimals of a number as printed, e.g. ``"-0.00999"`` -> 5."""
    text = str(text).strip()
    return len(text.split(".")[1]) if "." in text else 0


class SlideComparison:
    """Computed values beside the slide's printed values (see :func:`compare_with_slide`).

    Attributes
    ----------
    rows : list of tuple
        (label, computed, printed text, difference, agrees) per entry.
    agrees : ndarray of bool
        Whether each computed value, rounded to the printed decimals, equals the printed value.
    """

    def __init__(self, title: str, rows: list[tuple[str, float, str, float, bool]]) -> None:
        self.title = title
        self.rows = rows
        self.agrees = np.array([r[4] for r in rows])

    @property
    def all_agree(self) -> bool:
        """True when every entry agrees with the slide at the slide's precision."""
        return bool(self.agrees.all())

    def formatted_rows(self) -> list[tuple[str, str, str, str, bool]]:
        """The rows as shown: label, computed and difference with two more decimals than the slide
        prints, the slide's text exactly as printed, and whether the entry agrees."""
        rows = []
        for label, c, p, d, ok in self.rows:
            dec = printed_decimals(p)
            rows.append((str(label), fmt(c, dec + 2), str(p), fmt(d, dec + 2), bool(ok)))
        return rows

    @property
    def summary(self) -> str:
        """The closing sentence of the table: all agree, or how many entries differ."""
        n_bad = int((~self.agrees).sum())
        if n_bad == 0:
            return "all entries agree with the slide at its printed precision"
        return f"{n_bad} of {len(self.rows)} entries differ from the slide at its printed precision"

    def __repr__(self) -> str:
        head = ("entry", "computed", "slide", "difference", "")
        body = [(lab, c, p, d, "" if ok else "<- differs") for lab, c, p, d, ok in self.formatted_rows()]
        widths = [max(len(str(r[i])) for r in [head] + body) for i in range(5)]
        lines = [self.title] if self.title else []
        lines.append("  ".join(str(h).ljust(w) for h, w in zip(head, widths)).rstrip())
        for r in body:
            lines.append(
                "  ".join(
                    [r[0].ljust(widths[0])] + [str(v).rjust(w) for v, w in zip(r[1:4], widths[1:4])] + [r[4]]
                ).rstrip()
            )
        lines.append(self.summary)
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        """The comparison as an HTML table (Jupyter and the book); entries that differ from the slide
        carry the class ``differs`` and an inline highlight, so the table reads the same without the
        book's stylesheet."""
        return html_table(self)


HTML_DIFFERS_STYLE = "background-color:#fde2e1;color:#8b0000;font-weight:bold"
"""Inline style of a cell that differs from the slide (kept in the HTML, so no stylesheet is needed)."""

_HEAD = ("entry", "computed", "slide", "difference")
_NUM = "text-align:right;font-family:monospace;white-space:nowrap"


def html_table(comparison: SlideComparison) -> str:
    """The HTML form of a :class:`SlideComparison` (what its ``_repr_html_`` returns).

    One row per entry: the label, the computed value and the difference with two more decimals
    than the slide prints, the slide's value as printed; the computed and slide cells of an entry
    that differs carry ``class="differs"`` and :data:`HTML_DIFFERS_STYLE`. Deterministic text.

    Examples
    --------
    >>> t = compare_with_slide([0.09301, -0.009934], ["0.0930", "-0.00999"], labels=["L1", "L5"])
    >>> out = html_table(t)
    >>> out.count('class="differs"'), "<td style" in out, "-0.00999" in out
    (2, True, True)
    """
    esc = html.escape
    head = "".join(f'<th style="text-align:{a}">{h}</th>' for h, a in zip(_HEAD, ("left", "right", "right", "right")))
    lines = ['<table class="photolib-slide-comparison" style="border-collapse:collapse">']
    if comparison.title:
        lines.append(f'<caption style="text-align:left;font-weight:bold">{esc(comparison.title)}</caption>')
    lines.append(f"<thead><tr>{head}<th></th></tr></thead>")
    lines.append("<tbody>")
    for label, c, p, d, ok in comparison.formatted_rows():
        mark = "" if ok else ' class="differs"'
        hl = "" if ok else ";" + HTML_DIFFERS_STYLE
        cells = [
            f'<td style="text-align:left;font-family:monospace">{esc(label)}</td>',
            f'<td{mark} style="{_NUM}{hl}">{esc(c)}</td>',
            f'<td{mark} style="{_NUM}{hl}">{esc(p)}</td>',
            f'<td style="{_NUM}">{esc(d)}</td>',
            f"<td>{'' if ok else '&larr; differs'}</td>",
        ]
        row_class = "" if ok else ' class="differs-row"'
        lines.append(f"<tr{row_class}>" + "".join(cells) + "</tr>")
    lines.append("</tbody>")
    lines.append(f'<tfoot><tr><td colspan="5" style="text-align:left">{esc(comparison.summary)}</td></tr></tfoot>')
    lines.append("</table>")
    return "\n".join(lines)


def compare_with_slide(
    computed: npt.ArrayLike,
    printed: Sequence,
    labels: Sequence[str] | None = None,
    title: str = "",
    slack: int = 0,
) -> SlideComparison:
    """Compare computed numbers with the slide's printed ones, at the printed precision.

    Parameters
    ----------
    computed : array_like
        Computed values (any shape).
    printed : nested list of str
        The slide's values exactly as printed (same shape), e.g. ``[["0.0930", "-105.0332"]]``.
    labels : list of str, optional
        A label per entry (default: index such as ``[1,2]``, 1-based).
    title : str
        Printed above the table.
    slack : int
        Units in the last printed place still counted as agreeing (0: must round equal).

    Returns
    -------
    SlideComparison
        Its text form is a table: computed (two more decimals than printed), slide, difference.

    Examples
    --------
    >>> compare_with_slide([0.09301, -0.009934], ["0.0930", "-0.00999"], labels=["L1", "L5"])
    entry  computed    slide     difference
    L1       0.093010    0.0930    0.000010
    L5     -0.0099340  -0.00999   0.0000560  <- differs
    1 of 2 entries differ from the slide at its printed precision
    """
    c = np.asarray(computed, dtype=float)
    p = np.array(printed, dtype=object)
    if c.shape != p.shape:
        raise ValueError(f"computed has shape {c.shape} but printed has shape {p.shape}")
    rows = []
    for idx in np.ndindex(c.shape):
        text = str(p[idx])
        dec = printed_decimals(text)
        value = float(c[idx])
        ok = abs(round(value, dec) - float(text)) <= 10.0**-dec * (slack + 0.5)
        label = labels[len(rows)] if labels is not None else "[" + ",".join(str(i + 1) for i in idx) + "]"
        rows.append((label, value, text, value - float(text), ok))
    return SlideComparison(title, rows)
