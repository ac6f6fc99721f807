"""Rasters in memory: a georeferenced raster (:class:`GeoRaster`), image arrays and the memory budget.

Images (photos) are NumPy arrays ``image[row, col]`` (grey) or ``image[row, col, band]``
(RGB), 8 or 16 bit unsigned or float (:data:`IMAGE_DTYPES`, :func:`check_image_array`).
A raster on the ground has a :class:`~photolib.grid.Georeference`; files are read and
written by :mod:`photolib.rasterfile`.

Before a large array is allocated (a decoded image, an in-memory orthophoto),
:func:`check_memory` compares its size with the memory budget -- half of what the
system still has (:func:`available_memory`) unless told otherwise -- and raises
:class:`~photolib.errors.MemoryBudgetError` instead of letting the machine swap.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ImageFileError, MemoryBudgetError
from .grid import Georeference

__all__ = ["GeoRaster", "IMAGE_DTYPES", "check_image_array", "available_memory", "check_memory"]

#: Sample types accepted for images.
IMAGE_DTYPES = (np.uint8, np.uint16, np.float32, np.float64)


@dataclass
class GeoRaster:
    """A raster read from a GeoTIFF.

    Attributes
    ----------
    data : ndarray, shape (rows, cols) or (rows, cols, bands)
    georef : Georeference
    nodata : float or None
        The GDAL_NODATA value, if the file has one.
    path : pathlib.Path
    """

    data: np.ndarray
    georef: Georeference
    nodata: float | None
    path: Path

    @property
    def valid(self) -> np.ndarray:
        """Boolean (rows, cols): True where no band holds the nodata value (or NaN)."""
        d = self.data if self.data.ndim == 3 else self.data[..., None]
        bad = np.zeros(d.shape[:2], dtype=bool)
        if d.dtype.kind == "f":
            bad |= np.isnan(d).any(axis=2)
        if self.nodata is not None and not math.isnan(self.nodata):
            bad |= (d == self.nodata).all(axis=2)
        return ~bad


def check_image_array(a: np.ndarray, what: str) -> np.ndarray:
    """``a`` as a grey (rows, cols) or RGB (rows, cols, 3) image of a sample type in :data:`IMAGE_DTYPES`.

    A single band (rows, cols, 1) becomes (rows, cols).

    Raises
    ------
    ImageFileError
        Another shape or sample type (``what`` names the image).
    """
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] != 3):
        raise ImageFileError(f"{what}: expected a grey (rows, cols) or RGB (rows, cols, 3) image, got shape {a.shape}")
    if a.dtype.type not in IMAGE_DTYPES:
        raise ImageFileError(f"{what}: unsupported sample type {a.dtype}; use 8 or 16 bit unsigned or float")
    return a


# --------------------------------------------------------------------------- #
# Memory
# --------------------------------------------------------------------------- #


def _size(n: float) -> str:
    """A number of bytes for messages: MB, GB, TB; beyond a petabyte in bytes with an exponent."""
    n = int(n)
    if n >= 10**15:  # a Python int of any size (a grid of 1e-300 m cells): beyond float range, its digits
        return f"{float(n):.3g} bytes" if n < 10**300 else f"10^{len(str(n)) - 1} bytes"
    if n >= 10**12:
        return f"{n / 1e12:.1f} TB"
    return f"{n / 1e9:.2f} GB" if n >= 1e9 else f"{n / 1e6:.1f} MB" if n >= 1e5 else f"{n} bytes"


def available_memory() -> int:
    """Memory the process may still use, bytes: MemAvailable of /proc/meminfo (Linux), else free pages.

    Returns 4 GiB where neither can be read.
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 4 << 30


def check_memory(nbytes: int, what: str, *, max_bytes: int | None = None, hint: str = "") -> None:
    """Raise :class:`~photolib.errors.MemoryBudgetError` if ``nbytes`` exceed the budget.

    Parameters
    ----------
    nbytes : int
        Estimated size of what is about to be allocated, bytes.
    what : str
        What it is, for the message.
    max_bytes : int, optional
        The budget; default half of :func:`available_memory`.
    hint : str
        How to need less (appended to the message).

    Examples
    --------
    >>> check_memory(3 << 30, "the orthophoto (40000 x 40000 x 2 bytes)", max_bytes=1 << 30,
    ...              hint="write it to a file (out=...)")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    photolib.errors.MemoryBudgetError: the orthophoto (40000 x 40000 x 2 bytes) needs about 3.22 GB but the memory budget is 1.07 GB; write it to a file (out=...)
    """
    budget = available_memory() // 2 if max_bytes is None else int(max_bytes)
    if nbytes > budget:
        msg = f"{what} needs about {_size(nbytes)} but the memory budget is {_size(budget)}"
        raise MemoryBudgetError(msg + (f"; {hint}" if hint else ""))
