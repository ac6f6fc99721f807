"""The resampling kernels: one meaning of each name in photolib, for DEM heights and for images.

:data:`RESAMPLING` is the one registry of the names; a DEM lookup
(:meth:`photolib.dem.DEM.height`) and the resampling of a photo (:func:`resample`, used by
rectification and orthophotos) accept the same three:

* ``"nearest"``: the sample whose cell contains the point;
* ``"bilinear"``: bilinear interpolation of the 2 x 2 neighbouring cell centres;
* ``"bicubic"``: Keys' cubic convolution with a = -1/2 (Catmull-Rom) on 4 x 4 cells,
  :func:`keys_weights` (R. Keys, "Cubic convolution interpolation for digital image
  processing", IEEE Trans. ASSP 29(6), 1981).  It is local (no prefilter over the whole
  grid, unlike the cubic B-spline of ``scipy.ndimage.map_coordinates(order=3)``), so
  blocks and no-data cells affect only their 4 x 4 neighbourhood; it passes through the
  samples and reproduces planes and quadratics exactly.

Positions are fractional (row, col) with cell centres at whole numbers.  The two users
differ only at the edge: a DEM extrapolates the missing outer neighbour as in Keys' paper
(:func:`keys_pad`) and never interpolates beyond its outermost cell centres, whereas an
image replicates its edge pixels and is sampled up to the outer pixel edges.

Examples
--------
>>> [round(float(w), 4) for w in keys_weights(0.5)]
[-0.0625, 0.5625, 0.5625, -0.0625]
>>> check_method("cubic")
Traceback (most recent call last):
...
photolib.errors.InputError: method must be one of 'nearest', 'bilinear', 'bicubic'; got 'cubic'
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ._checks import choice
from .errors import InputError

__all__ = [
    "RESAMPLING",
    "WARP_ORDER",
    "EDGE_TOLERANCE",
    "check_method",
    "keys_weights",
    "keys_pad",
    "HoledGrid",
    "sample_nearest",
    "sample_bilinear",
    "sample_bicubic",
    "as_bands",
    "resample",
]

#: The resampling (interpolation) methods, for DEM heights and images alike.
RESAMPLING = ("nearest", "bilinear", "bicubic")

#: The spline order of each method in :func:`skimage.transform.warp` (order 3 there is Keys' kernel too).
WARP_ORDER = {"nearest": 0, "bilinear": 1, "bicubic": 3}

#: Points this close (in cells) beyond the edge of a grid's domain count as on the edge, so that
#: coordinates computed as x_origin + k * cell_size with a rounding error still find the outer cells.
EDGE_TOLERANCE = 1e-9


def check_method(method: object, name: str = "method") -> str:
    """Return ``method`` if it is one of :data:`RESAMPLING`, or raise :class:`~photolib.errors.InputError`."""
    return choice(method, name, RESAMPLING)


def keys_weights(t: npt.ArrayLike) -> tuple:
    """Keys' cubic convolution weights (a = -1/2) of the samples at offsets -1, 0, 1, 2 for 0 <= t <= 1."""
    return (
        ((2.0 - t) * t - 1.0) * t / 2.0,
        ((3.0 * t - 5.0) * t * t + 2.0) / 2.0,
        ((4.0 - 3.0 * t) * t + 1.0) * t / 2.0,
        (t - 1.0) * t * t / 2.0,
    )


def keys_pad(grid: np.ndarray, axis: int) -> np.ndarray:
    """Add one extrapolated row/column on both sides along `axis` (Keys' end condition).

    f(-1) = 3 f(0) - 3 f(1) + f(2) is exact for quadratics; with only two
    samples the linear rule f(-1) = 2 f(0) - f(1) is used. NaN propagates.
    """
    a = np.moveaxis(grid, axis, 0)
    if a.shape[0] >= 3:
        first, last = 3.0 * a[0] - 3.0 * a[1] + a[2], 3.0 * a[-1] - 3.0 * a[-2] + a[-3]
    else:
        first, last = 2.0 * a[0] - a[1], 2.0 * a[-1] - a[-2]
    return np.moveaxis(np.concatenate([first[None], a, last[None]]), 0, axis)


# --------------------------------------------------------------------------- #
# Grids with holes (DEM heights): flat arrays of fractional row/col
# --------------------------------------------------------------------------- #


@dataclass(frozen=True)
class HoledGrid:
    """A grid with NaN holes split into finite values (holes set to 0) and a hole mask."""

    values: np.ndarray
    missing: np.ndarray
    any_missing: bool = True

    @classmethod
    def of(cls, grid: np.ndarray) -> HoledGrid:
        """Split ``grid`` (NaN = hole)."""
        missing = np.isnan(grid)
        return cls(np.ascontiguousarray(np.where(missing, 0.0, grid)), missing, bool(missing.any()))


def _inside(rows: np.ndarray, cols: np.ndarray, lo: float, hi_row: float, hi_col: float) -> np.ndarray:
    tol = EDGE_TOLERANCE
    return (rows >= lo - tol) & (rows <= hi_row + tol) & (cols >= lo - tol) & (cols <= hi_col + tol)


def sample_nearest(heights: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> tuple:
    """Nearest-cell values, the outside flags (beyond the outer cell edges) and the hole flags."""
    ny, nx = heights.shape
    out = ~_inside(rows, cols, -0.5, ny - 0.5, nx - 0.5)
    r = np.clip(np.floor(rows + 0.5), 0, ny - 1).astype(np.intp)
    c = np.clip(np.floor(cols + 0.5), 0, nx - 1).astype(np.intp)
    values = heights[r, c]
    missing = np.isnan(values)
    return np.where(missing, 0.0, values), out, missing


def _cell_and_fraction(pos: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower stencil index i0 in 0..n-2 and fraction t in [0, 1] with pos = i0 + t (clipped into the grid)."""
    pos = np.clip(pos, 0.0, n - 1.0)
    i0 = np.minimum(np.floor(pos), n - 2).astype(np.intp)
    return i0, pos - i0


def _convolve(grid: HoledGrid, r0: np.ndarray, c0: np.ndarray, row_weights: tuple, col_weights: tuple) -> tuple:
    """Sum of w_row[k] * w_col[l] * grid[r0 + k, c0 + l]; a hole counts where the weight is non-zero."""
    values = np.zeros(r0.shape)
    missing = np.zeros(r0.shape, dtype=bool)
    nx = grid.values.shape[1]
    flat = grid.values.ravel()
    holes = grid.missing.ravel()
    base = r0 * nx + c0  # flat indices: one gather per neighbour instead of 2-D fancy indexing
    for k, wr in enumerate(row_weights):
        for l, wc in enumerate(col_weights):
            w = wr * wc
            idx = base + (k * nx + l)
            values += w * flat.take(idx)
            if grid.any_missing:
                missing |= (w != 0.0) & holes.take(idx)
    return values, missing


def sample_bilinear(grid: HoledGrid, rows: np.ndarray, cols: np.ndarray) -> tuple:
    """Bilinear values, the outside flags (beyond the outer cell centres) and the hole flags."""
    ny, nx = grid.values.shape
    out = ~_inside(rows, cols, 0.0, ny - 1.0, nx - 1.0)
    r0, t = _cell_and_fraction(rows, ny)
    c0, u = _cell_and_fraction(cols, nx)
    values, missing = _convolve(grid, r0, c0, (1.0 - t, t), (1.0 - u, u))
    return values, out, missing


def sample_bicubic(padded: HoledGrid, rows: np.ndarray, cols: np.ndarray) -> tuple:
    """Keys bicubic values on a grid padded by :func:`keys_pad` on both axes, with outside and hole flags."""
    ny, nx = padded.values.shape[0] - 2, padded.values.shape[1] - 2
    out = ~_inside(rows, cols, 0.0, ny - 1.0, nx - 1.0)
    r0, t = _cell_and_fraction(rows, ny)
    c0, u = _cell_and_fraction(cols, nx)
    # In the padded grid, original index i sits at i + 1, so offsets -1..2 start at r0.
    values, missing = _convolve(padded, r0, c0, keys_weights(t), keys_weights(u))
    return values, out, missing


# --------------------------------------------------------------------------- #
# Images
# --------------------------------------------------------------------------- #


def as_bands(image: npt.ArrayLike) -> np.ndarray:
    """The image as (rows, cols, bands): a grey image gets one band."""
    a = np.asarray(image)
    if a.ndim == 2:
        return a[..., None]
    if a.ndim == 3:
        return a
    raise InputError(f"an image must have shape (rows, cols) or (rows, cols, bands), got {a.shape}")


def resample(
    image: npt.ArrayLike,
    rows: npt.ArrayLike,
    cols: npt.ArrayLike,
    method: str = "bilinear",
    *,
    invalid: npt.ArrayLike | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Grey values of an image at fractional pixel positions (lecture 5, section 5, step 5).

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, bands)
        Any numeric sample type.
    rows, cols : ndarray, same shape S
        Array positions, px (pixel centres at whole numbers, the image area from -0.5
        to H - 0.5 / W - 0.5; see :mod:`photolib.sensor`).
    method : {"nearest", "bilinear", "bicubic"}
        See the module notes (bicubic = Keys' cubic convolution, a = -1/2).  Nearest and
        bilinear use :func:`scipy.ndimage.map_coordinates` (orders 0 and 1); bicubic
        values overshooting the range of an integer sample type are clipped to it.
    invalid : ndarray of bool, shape (H, W), optional
        Source pixels without data: a result that gives one of them a non-zero weight is
        not valid.

    Returns
    -------
    values : ndarray, shape S (grey) or S + (bands,)
        float32 for float images; for integer images rounded and clipped to the type.
        0 where not ``ok``.
    ok : ndarray of bool, shape S
        Inside the image area and not touching an invalid pixel (False at NaN positions).

    Raises
    ------
    InputError
        An unknown method, an image that is not a 2-D or 3-D array of numbers, ``rows`` and
        ``cols`` of different shapes or not numbers, ``invalid`` not of shape (H, W).

    Examples
    --------
    >>> img = np.array([[0, 10], [20, 30]], dtype=np.uint8)
    >>> v, ok = resample(img, np.array([0.5, 0.0, 2.0]), np.array([0.5, 1.0, 0.0]))
    >>> v.tolist(), ok.tolist()
    ([15, 10, 0], [True, True, False])
    >>> resample(img, np.array([0.25]), np.array([0.0]), "nearest")[0].tolist()
    [0]
    """
    method = check_method(method, "resampling")
    src = as_bands(image)
    H, W, _ = src.shape
    rows, cols = _positions(src, rows, cols, invalid)
    ok = (rows >= -0.5) & (rows <= H - 0.5) & (cols >= -0.5) & (cols <= W - 0.5)
    if method == "bicubic":
        out, bad = _resample_keys(src, rows, cols, invalid)
    else:
        out, bad = _resample_spline(src, rows, cols, 0 if method == "nearest" else 1, invalid)
    if bad is not None:
        ok &= ~bad
    out[~ok] = 0
    return (out[..., 0] if np.ndim(image) == 2 else out), ok


def _positions(src: np.ndarray, rows: npt.ArrayLike, cols: npt.ArrayLike, invalid: npt.ArrayLike | None) -> tuple:
    """The checked inputs of :func:`resample`: a numeric image, rows and cols of one shape, invalid (H, W)."""
    if src.dtype.kind not in "uif" or 0 in src.shape[:2]:
        raise InputError(f"the image must be a non-empty array of numbers, got {src.dtype} of shape {src.shape[:2]}")
    rows, cols = np.asarray(rows), np.asarray(cols)
    if rows.dtype.kind not in "uif" or cols.dtype.kind not in "uif":
        raise InputError(f"rows and cols must be pixel positions (numbers, px), got {rows.dtype} and {cols.dtype}")
    if rows.shape != cols.shape:
        raise InputError(
            f"rows and cols must have the same shape (one row and one column per position), got {rows.shape} "
            f"and {cols.shape}"
        )
    if invalid is not None and np.shape(invalid) != src.shape[:2]:
        raise InputError(f"invalid must have the image's shape {src.shape[:2]}, got {np.shape(invalid)}")
    return rows, cols


def _resample_keys(src: np.ndarray, rows: np.ndarray, cols: np.ndarray, invalid: npt.ArrayLike | None) -> tuple:
    """Keys bicubic values of every band (edge pixels replicated) and the flags of touched invalid pixels."""
    H, W, nb = src.shape
    # fmax/fmin (not clip): a NaN position becomes the edge (it is not ok anyway) instead of NaN indices
    r = np.fmin(np.fmax(rows, -0.5), H - 0.5).astype(np.float32)
    c = np.fmin(np.fmax(cols, -0.5), W - 0.5).astype(np.float32)
    stencil = _keys_stencil(r, c, H, W)
    out = np.empty(rows.shape + (nb,), dtype=np.float32)
    for b in range(nb):
        flat = src[..., b].ravel()
        acc = np.zeros(rows.shape, dtype=np.float32)
        for idx, w in zip(*stencil):
            acc += w * flat[idx]
        out[..., b] = acc
    if src.dtype.kind != "f":
        info = np.iinfo(src.dtype)
        out = np.clip(np.rint(out), info.min, info.max).astype(src.dtype)
    if invalid is None:
        return out, None
    bad = np.zeros(rows.shape, dtype=bool)
    flat = np.asarray(invalid, dtype=bool).ravel()
    for idx, w in zip(*stencil):
        bad |= flat[idx] & (w != 0)
    return out, bad


def _keys_stencil(r: np.ndarray, c: np.ndarray, H: int, W: int) -> tuple[list, list]:
    """Flat indices and weights of the 4 x 4 Keys stencil at (r, c); edge pixels replicated."""
    r0, c0 = np.floor(r), np.floor(c)
    wr, wc = keys_weights(r - r0), keys_weights(c - c0)
    ri = [np.clip(r0 + k - 1, 0, H - 1).astype(np.intp) * W for k in range(4)]
    ci = [np.clip(c0 + k - 1, 0, W - 1).astype(np.intp) for k in range(4)]
    idx, w = [], []
    for k in range(4):
        for l in range(4):
            idx.append(ri[k] + ci[l])
            w.append(wr[k] * wc[l])
    return idx, w


def _resample_spline(
    src: np.ndarray, rows: np.ndarray, cols: np.ndarray, order: int, invalid: npt.ArrayLike | None
) -> tuple:
    """Nearest (order 0) or bilinear (order 1) values of every band and the flags of touched invalid pixels.

    map_coordinates clamps positions beyond the edge (mode "nearest") and, for an integer output
    type, rounds to the nearest integer; bilinear and nearest values never leave the input's range.
    """
    H, W, nb = src.shape
    # positions beyond the edge give the edge's values (mode "nearest"); bounded first so that float32 holds
    # them (1e308 would overflow) and NaN becomes the edge (such positions are not ok anyway)
    r = np.fmin(np.fmax(rows, -1.0), H).astype(np.float32)
    c = np.fmin(np.fmax(cols, -1.0), W).astype(np.float32)
    coords = np.stack([r, c])
    dtype = np.float32 if src.dtype.kind == "f" else src.dtype
    out = np.empty(rows.shape + (nb,), dtype=dtype)
    for b in range(nb):
        out[..., b] = ndimage.map_coordinates(src[..., b], coords, order=order, mode="nearest", output=dtype)
    if invalid is None:
        return out, None
    bad = ndimage.map_coordinates(
        np.asarray(invalid, dtype=np.float32), coords, order=order, mode="nearest", output=np.float32
    )
    return out, bad > 0
