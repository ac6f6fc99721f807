"""Image-space warping of a photo by a projective map, block by block of output rows (:func:`photolib.rectify.rectify_image_space`).

The map from an output pixel to the input is a 3 x 3 matrix on (col, row, 1) for a sensor (skimage's fast
projective warp) or, for a :class:`~photolib.distortion.LensModel`, the matrix into ideal photo mm followed by
the lens's :meth:`~photolib.distortion.LensModel.photo_to_pixel` (a coordinate map per block).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from .distortion import PixelGeometry
from .kernels import WARP_ORDER

__all__ = ["block_transform", "block_map", "valid_output", "warp_bands"]


def block_transform(T: np.ndarray, r0: int) -> np.ndarray:
    """The output-to-input pixel map of the output block that starts at row r0."""
    return T @ np.array([[1.0, 0.0, 0.0], [0.0, 1.0, r0], [0.0, 0.0, 1.0]])


def block_map(T: np.ndarray, r0: int, nb: int, cols: int, lens: PixelGeometry | None) -> np.ndarray:
    """warp's inverse map of the output block at row r0: the matrix (a sensor), or through a lens model the
    input (row, col) of every output pixel, shape (2, nb, cols), -1e6 where the lens has none (beyond its fold)."""
    Tb = block_transform(T, r0)
    if lens is None:
        return Tb
    cc, rr = np.meshgrid(np.arange(cols, dtype=float), np.arange(nb, dtype=float))
    q = Tb[2, 0] * cc + Tb[2, 1] * rr + Tb[2, 2]
    x = (Tb[0, 0] * cc + Tb[0, 1] * rr + Tb[0, 2]) / q
    y = (Tb[1, 0] * cc + Tb[1, 1] * rr + Tb[1, 2]) / q
    m = np.stack(lens.photo_to_pixel(x, y))
    return np.where(np.isfinite(m), m, -1e6)


def valid_output(
    T: np.ndarray,
    blocks: list,
    cols: int,
    sensor: PixelGeometry,
    invalid: npt.ArrayLike | None,
    method: str,
    lens: PixelGeometry | None = None,
) -> np.ndarray:
    """Where the output pixels come from: inside the photo and on valid pixels."""
    from skimage.transform import warp

    bad_src = None
    if invalid is not None:
        bad_src = np.asarray(invalid, dtype=bool)
        if method == "bicubic":  # the 4 x 4 stencil reaches one pixel further than the 2 x 2 one
            bad_src = ndimage.binary_dilation(bad_src, np.ones((3, 3), bool))
        bad_src = bad_src.astype(np.float64)
    valid = np.empty((blocks[-1][0] + blocks[-1][1], cols), dtype=bool)
    for r0, nb in blocks:
        Tb = block_map(T, r0, nb, cols, lens)
        if lens is not None:
            ok = sensor.inside(Tb[0], Tb[1])
        else:
            cc, rr = np.meshgrid(np.arange(cols, dtype=float), np.arange(nb, dtype=float))
            q = Tb[2, 0] * cc + Tb[2, 1] * rr + Tb[2, 2]
            ok = sensor.inside(
                (Tb[1, 0] * cc + Tb[1, 1] * rr + Tb[1, 2]) / q, (Tb[0, 0] * cc + Tb[0, 1] * rr + Tb[0, 2]) / q
            )
        if bad_src is not None:
            order = min(WARP_ORDER[method], 1)
            ok &= ~(warp(bad_src, Tb, output_shape=(nb, cols), order=order, mode="edge", preserve_range=True) > 0)
        valid[r0 : r0 + nb] = ok
    return valid


def warp_bands(
    src: np.ndarray, T: np.ndarray, blocks: list, cols: int, order: int, lens: PixelGeometry | None = None
) -> np.ndarray:
    """Every band of ``src`` warped onto the output, block by block (integer types rounded into their range)."""
    from skimage.transform import warp

    rows = blocks[-1][0] + blocks[-1][1]
    out = np.empty((rows, cols) + src.shape[2:], dtype=src.dtype)
    src3 = src if src.ndim == 3 else src[..., None]
    out3 = out if out.ndim == 3 else out[..., None]
    for b in range(src3.shape[2]):
        # warp casts the matrix to the image's sample type: in float64 the block offsets stay exact, so the
        # block size does not change the result (and warp does not convert the whole image at every block)
        work = src3[..., b].astype(np.float64)
        lo, hi = work.min(), work.max()
        for r0, nb in blocks:
            vals = warp(
                work,
                block_map(T, r0, nb, cols, lens),
                output_shape=(nb, cols),
                order=order,
                mode="edge",
                preserve_range=True,
                clip=True,
            )
            if src.dtype.kind in "iu":
                vals = np.clip(np.rint(vals), lo, hi)
            out3[r0 : r0 + nb, :, b] = vals
        del work
    return out


# --------------------------------------------------------------------------- #
# Object space, on the block engine of photolib.gridmap
# --------------------------------------------------------------------------- #
