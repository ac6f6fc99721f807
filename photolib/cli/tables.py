"""CSV in and out for the command line, at array speed.

:func:`read_points_csv` reads a CSV file of points (an id column and number columns) into an
array with one pass of the C parser; only when something is wrong does it go through the file
line by line to name the first bad line.

:class:`Table` holds an output table as columns (arrays of numbers, counts, texts, or one text
for every row) and :func:`write_table` writes it in blocks of rows: the numbers of a block are
formatted by one ``%`` template per row, so the text is exactly what :func:`csv.writer` with
:func:`photolib.report.csv_number` cells gives (no negative zero, an empty cell for NaN or
infinity, CSV quoting of ids), without a Python object per cell.

>>> import io
>>> out = io.StringIO()
>>> t = Table(("point", "X", "n", "method"), [Text(["1", "a,b"]), Number(np.array([-0.00001, np.nan]), 4),
...                                            Count(np.array([2, 3])), Constant("dlt")])
>>> write_table(out, t)
>>> print(out.getvalue(), end="")
point,X,n,method
1,0.0000,2,dlt
"a,b",,3,dlt
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from photolib import InputError
from photolib.outputs import check_inputs
from photolib.report import csv_number

__all__ = [
    "PointTable",
    "read_points_csv",
    "Text",
    "Number",
    "Count",
    "Constant",
    "Table",
    "write_table",
    "csv_cell",
    "BLOCK_ROWS",
]

#: Rows formatted and written at once.
BLOCK_ROWS = 1 << 16

_SPECIAL = (",", '"', "\r", "\n")


# --------------------------------------------------------------------------- CSV input


@dataclass(frozen=True)
class PointTable:
    """What a CSV file of points must hold, for :func:`read_points_csv` and its messages.

    Blanks around column names and ids are stripped; an empty or repeated id is refused.

    Attributes
    ----------
    kind : str
        What a row is, e.g. ``"point"`` or ``"GCP"``.
    columns : tuple of str
        The point id column first, then the number columns.
    units : str
        The number columns' units, for the message about a missing header.
    """

    kind: str
    columns: tuple[str, ...]
    units: str


def read_points_csv(path: str, table: PointTable) -> tuple[list[str], np.ndarray]:
    """The ids and the numbers of a CSV file of points with a header row.

    Returns
    -------
    ids : list of str
    values : ndarray, shape (N, len(table.columns) - 1)

    Raises
    ------
    InputError
        Not a regular file, missing file or columns, a non-numeric or non-finite value (with its
        line), an empty or repeated id, not text, malformed CSV, no rows.
    """
    check_inputs({f"the {table.kind} CSV": path})
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            found = _read_fast(path, fh, table)
        if found is None:  # something is wrong: find the first bad line
            with open(path, newline="", encoding="utf-8") as fh:
                found = _read_lines(path, fh, table)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text (UTF-8) CSV file") from None
    except csv.Error as e:
        raise InputError(f"{path}: malformed CSV ({e})") from None
    ids, values = found
    if not ids:
        raise InputError(f"{path}: no {table.kind}s in the CSV")
    return ids, values


def _header(path: str, reader: csv.reader, table: PointTable) -> list[int]:
    """The positions of ``table.columns`` in the header row (the last of equal names)."""
    names = next(reader, [])
    position = {name.strip(): k for k, name in enumerate(names)}
    if not set(table.columns) <= set(position):
        raise InputError(
            f"{path}: the {table.kind} CSV must have a header with the columns {','.join(table.columns)} "
            f"({table.units}); got {','.join(names)!r}"
        )
    return [position[c] for c in table.columns]


def _read_fast(path: str, fh: TextIO, table: PointTable) -> tuple[list[str], np.ndarray] | None:
    """The whole file at once; None when a line is wrong (then :func:`_read_lines` names it)."""
    reader = csv.reader(fh)
    where = _header(path, reader, table)
    rows = [r for r in reader if r]
    if not rows:
        return [], np.zeros((0, len(where) - 1))
    last = max(where)
    if any(len(r) <= last for r in rows):
        return None
    try:
        values = np.array([list(map(float, (r[k] for r in rows))) for k in where[1:]]).T.reshape(len(rows), -1)
    except ValueError:
        return None
    ids = [r[where[0]].strip() for r in rows]
    if not np.isfinite(values).all() or not all(ids) or len(set(ids)) != len(ids):
        return None
    return ids, values


def _read_lines(path: str, fh: TextIO, table: PointTable) -> tuple[list[str], np.ndarray]:
    """Line by line, raising for the first wrong line."""
    reader = csv.reader(fh)
    id_at, *number_at = _header(path, reader, table)
    numbers = ", ".join(table.columns[1:])
    ids, rows, seen = [], [], set()
    end = reader.line_num
    for row in reader:
        line, end = end + 1, reader.line_num  # where the row starts (a quoted field may hold line ends)
        if not row:
            continue
        try:
            values = [float(row[k]) for k in number_at]
        except (IndexError, ValueError):
            raise InputError(f"{path}, line {line}: {numbers} must be numbers") from None
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{path}, line {line}: {numbers} must be finite numbers")
        pid = row[id_at].strip() if id_at < len(row) else ""
        if not pid:
            raise InputError(f"{path}, line {line}: empty {table.columns[0]} id")
        if pid in seen:
            raise InputError(f"{path}, line {line}: {table.columns[0]} {pid!r} occurs twice")
        seen.add(pid)
        ids.append(pid)
        rows.append(values)
    return ids, np.array(rows, dtype=float).reshape(len(rows), len(number_at))


# --------------------------------------------------------------------------- CSV output


@dataclass(frozen=True)
class Text:
    """A column of texts (ids), quoted as :mod:`csv` quotes them."""

    values: Sequence[str]


@dataclass(frozen=True)
class Number:
    """A column of numbers with ``decimals`` decimals (:func:`photolib.report.csv_number`)."""

    values: np.ndarray
    decimals: int


@dataclass(frozen=True)
class Count:
    """A column of whole numbers."""

    values: np.ndarray


@dataclass(frozen=True)
class Constant:
    """The same text in every row."""

    text: str


Column = Text | Number | Count | Constant


@dataclass(frozen=True)
class Table:
    """An output table: its header and its columns (all of the same length but :class:`Constant`)."""

    header: Sequence[str]
    columns: Sequence[Column]

    def __len__(self) -> int:
        sizes = [len(c.values) for c in self.columns if not isinstance(c, Constant)]
        return sizes[0] if sizes else 0


def csv_cell(text: str) -> str:
    """``text`` as :func:`csv.writer` writes it in a row (quoted when it holds a comma, quote or line end)."""
    if not any(c in text for c in _SPECIAL):
        return text
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow([text, ""])
    return buffer.getvalue()[:-2]


def _texts(values: Sequence[str]) -> list[str]:
    values = list(values)
    joined = "".join(values)
    if any(c in joined for c in _SPECIAL):
        values = [csv_cell(v) for v in values]
    return values


def _no_negative_zero(values: np.ndarray, decimals: int) -> np.ndarray:
    """``values`` (a copy if needed) with +0.0 where ``%.<decimals>f`` would print a negative zero."""
    candidates = np.flatnonzero(np.signbit(values) & (values > -(10.0**-decimals)))
    if candidates.size:
        values = values.copy()
        for k in candidates:
            if float(f"{values[k]:.{decimals}f}") == 0.0:
                values[k] = 0.0
    return values


def _template(columns: Sequence[Column]) -> str:
    parts = []
    for c in columns:
        if isinstance(c, Text):
            parts.append("%s")
        elif isinstance(c, Number):
            parts.append(f"%.{int(c.decimals)}f")
        elif isinstance(c, Count):
            parts.append("%d")
        else:
            parts.append(csv_cell(c.text).replace("%", "%%"))
    return ",".join(parts)


def _exact_row(columns: Sequence[Column], k: int) -> str:
    """Row ``k`` cell by cell (for rows with an empty cell)."""
    cells = []
    for c in columns:
        if isinstance(c, Text):
            cells.append(csv_cell(c.values[k]))
        elif isinstance(c, Number):
            cells.append(csv_number(c.values[k], c.decimals))
        elif isinstance(c, Count):
            cells.append(str(int(c.values[k])))
        else:
            cells.append(csv_cell(c.text))
    return ",".join(cells)


def _block_lines(columns: Sequence[Column], template: str, a: int, b: int) -> list[str]:
    """The text lines of rows a:b."""
    data, empty = [], np.zeros(b - a, dtype=bool)
    for c in columns:
        if isinstance(c, Text):
            data.append(_texts(c.values[a:b]))
        elif isinstance(c, Number):
            v = np.asarray(c.values[a:b], dtype=float)
            empty |= ~np.isfinite(v)
            data.append(_no_negative_zero(v, int(c.decimals)).tolist())
        elif isinstance(c, Count):
            data.append(np.asarray(c.values[a:b]).tolist())
    lines = list(map(template.__mod__, zip(*data))) if data else [template] * (b - a)
    for k in np.flatnonzero(empty):
        lines[k] = _exact_row(columns, a + k)
    return lines


def write_table(out: TextIO, table: Table) -> None:
    """Write ``table`` as CSV (header row first, ``\\n`` line ends), :data:`BLOCK_ROWS` rows at a time."""
    csv.writer(out, lineterminator="\n").writerow(table.header)
    template = _template(table.columns)
    n = len(table)
    for a in range(0, n, BLOCK_ROWS):
        out.write("\n".join(_block_lines(table.columns, template, a, min(a + BLOCK_ROWS, n))) + "\n")
