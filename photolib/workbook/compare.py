"""Comparing an image with its ground truth: the sub-pixel shift of tiles, by phase correlation.

The notebooks judge a rectification or an orthophoto by registering it, tile by tile, onto the
ground truth resampled to the same grid (:func:`photolib.workbook.scene.truth_on`). A tile that
is still shifted shows a geometric error left (tilt or relief displacement); the tile centres are
grid positions with cell centres at whole numbers, as :meth:`~photolib.raster.Georeference.xy_of`
takes them.
"""

from __future__ import annotations

import numpy as np
from skimage.registration import phase_cross_correlation

from photolib import InputError
from photolib._checks import positive_int

__all__ = ["tile_centre", "tile_shifts"]


def tile_centre(start: int, size: int) -> float:
    """Centre of the tile of ``size`` pixels from pixel ``start`` on, in pixel-index coordinates.

    Pixel centres are at whole numbers (pixel k covers k - 1/2 .. k + 1/2), so the tile covers
    ``start - 1/2 .. start + size - 1/2`` and its centre is ``start + (size - 1) / 2``; in edge
    coordinates (pixel k covering k .. k + 1) that is ``start + size / 2``.

    Examples
    --------
    >>> tile_centre(0, 2), tile_centre(10, 48), tile_centre(3, 1)
    (0.5, 33.5, 3.0)
    """
    return start + (size - 1) / 2


def tile_shifts(
    reference: np.ndarray, moving: np.ndarray, valid: np.ndarray, *, size: int = 48, n: int = 6
) -> np.ndarray:
    """Sub-pixel shifts that register ``moving`` onto ``reference``, on an n x n layout of tiles.

    The tiles, ``size`` x ``size`` pixels, are spread evenly from the first row and column to the
    last; only tiles that are ``valid`` everywhere are measured, by phase correlation
    (:func:`skimage.registration.phase_cross_correlation`, upsampled to 1/100 pixel).

    Parameters
    ----------
    reference, moving : ndarray, shape (H, W)
        The two images on the same grid (e.g. the ground truth and an orthophoto).
    valid : ndarray of bool, shape (H, W)
        Where both have data.
    size : int
        Tile size, px (at most H and W).
    n : int
        Tiles per row and per column, at least 2.

    Returns
    -------
    ndarray, shape (k, 4)
        One row per fully valid tile: its centre (row, col) in pixel-index coordinates (pixel
        centres at whole numbers, :func:`tile_centre`) and the shift (row, col), px, that moves
        ``moving`` onto ``reference``.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> ref = rng.random((64, 64))
    >>> moved = np.roll(ref, (2, -3), axis=(0, 1))            # moved content: 2 rows down, 3 columns left
    >>> s = tile_shifts(ref, moved, np.ones((64, 64), bool), size=32, n=2)
    >>> s[:, :2].tolist()                                      # the centres of the four 32 x 32 tiles
    [[15.5, 15.5], [15.5, 47.5], [47.5, 15.5], [47.5, 47.5]]
    >>> np.round(s[0, 2:], 2).tolist()                         # the shift that moves it back
    [-2.0, 3.0]
    """
    size = positive_int(size, "size", unit="px")
    n = positive_int(n, "n")
    H, W = reference.shape
    if n < 2 or size > min(H, W):
        raise InputError(f"tile_shifts needs n >= 2 tiles of size <= {min(H, W)} px, got n = {n}, size = {size}")
    out = []
    for i in range(n):
        for j in range(n):
            r0, c0 = (H - size) * i // (n - 1), (W - size) * j // (n - 1)
            tile = (slice(r0, r0 + size), slice(c0, c0 + size))
            if valid[tile].all():
                s, _, _ = phase_cross_correlation(
                    reference[tile].astype(float), moving[tile].astype(float), upsample_factor=100
                )
                out.append((tile_centre(r0, size), tile_centre(c0, size), s[0], s[1]))
    return np.array(out).reshape(-1, 4)
