"""Keypoints and pairwise matches between photos (the image side of automatic tie points).

1. :func:`detect_keypoints`: SIFT keypoints and descriptors on the grey image of a photo
   (``skimage.feature.SIFT``), at sub-pixel array positions (row, col) in the convention of
   :mod:`photolib.sensor` (pixel centres at whole numbers).
2. :func:`match_pair`: descriptor matching with Lowe's ratio test and a cross-check
   (``skimage.feature.match_descriptors``), then RANSAC on the fundamental matrix
   (``skimage.measure.ransac`` with ``FundamentalMatrixTransform``, fixed seed): a match is an
   inlier when its Sampson distance to the epipolar geometry is below ``threshold_px``.
3. With a project's orientation and a reference height: :func:`overlapping_pairs` (which pairs
   to match, from the footprints) and :func:`overlap_mask` (which keypoints of a pair can
   match at all). The matches themselves never use the orientation.

:mod:`photolib.tiepoints` joins the matches of all pairs into tracks and intersects them.

Examples
--------
Two synthetic views of one textured plane, 40 px apart:

>>> rng = np.random.default_rng(1)
>>> from scipy import ndimage
>>> scene = ndimage.gaussian_filter(rng.random((200, 260)), 2.0)
>>> ka, kb = detect_keypoints(scene[:, :200], photo="a"), detect_keypoints(scene[:, 40:240], photo="b")
>>> m = match_pair(ka, kb)
>>> m.n_inliers > 50, m.n_inliers <= m.n_matches
(True, True)
>>> shift = kb.pixel[m.index[m.inlier, 1]] - ka.pixel[m.index[m.inlier, 0]]
>>> np.round(np.median(shift, axis=0), 2) + 0.0
array([  0., -40.])
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np
import numpy.typing as npt
from skimage.color import rgb2gray
from skimage.feature import SIFT, match_descriptors
from skimage.measure import ransac
from skimage.transform import FundamentalMatrixTransform
from skimage.util import img_as_float

from ._checks import finite_number, positive_int, positive_number
from .collinearity import collinearity, depth, inverse_collinearity
from .distortion import LensModel
from .errors import ImageFileError, InputError
from .io import Project

__all__ = [
    "Keypoints",
    "PairMatches",
    "SIFT_UPSAMPLING",
    "grey_image",
    "detect_keypoints",
    "match_pair",
    "ideal_pixels",
    "overlap_mask",
    "footprint_overlap",
    "overlapping_pairs",
]

#: Default SIFT upsampling (1 or 2): 1 finds about 3 x fewer keypoints, 3 x faster.
SIFT_UPSAMPLING = 2

#: The eight-point algorithm's sample size: fewer matches give no fundamental matrix.
_MIN_MATCHES = 8


# ----------------------------------------------------------------------------- result classes


@dataclass(frozen=True, eq=False)
class Keypoints:
    """SIFT keypoints of one photo.

    Attributes
    ----------
    photo : str
        The photo id.
    pixel : ndarray, shape (n, 2)
        Sub-pixel array positions (row, col), px (pixel centres at whole numbers).
    scale : ndarray, shape (n,)
        SIFT scale sigma, px of the photo.
    descriptors : ndarray, shape (n, 128), uint8
    image_shape : tuple of int
        (rows, cols) of the image the keypoints were found in.
    seconds : float
        Time spent in SIFT, s.
    """

    photo: str
    pixel: np.ndarray
    scale: np.ndarray
    descriptors: np.ndarray = field(repr=False)
    image_shape: tuple
    seconds: float = 0.0

    def __len__(self) -> int:
        return int(self.pixel.shape[0])


@dataclass(frozen=True, eq=False)
class PairMatches:
    """Matches between two photos before and after RANSAC.

    Attributes
    ----------
    photos : tuple of str
        (photo a, photo b).
    n_keypoints : tuple of int
        Keypoints in photo a and in photo b.
    n_candidates : tuple of int
        Those of them that were matched (all, or those in the predicted overlap).
    index : ndarray of int, shape (m, 2)
        Keypoint indices (in a, in b) of the m matches that passed the ratio test and the
        cross-check.
    inlier : ndarray of bool, shape (m,)
        True for the matches consistent with the RANSAC fundamental matrix.
    sampson_px : ndarray, shape (m,)
        Sampson distance of every match to that fundamental matrix, px (NaN without one).
    fundamental : ndarray, shape (3, 3), or None
        x_b^T F x_a = 0 for (col, row, 1) pixel vectors; None with fewer than 8 matches.
    seconds : float
        Time spent matching and in RANSAC, s.
    """

    photos: tuple
    n_keypoints: tuple
    n_candidates: tuple
    index: np.ndarray = field(repr=False)
    inlier: np.ndarray = field(repr=False)
    sampson_px: np.ndarray = field(repr=False)
    fundamental: np.ndarray | None = field(repr=False)
    seconds: float = 0.0

    @property
    def n_matches(self) -> int:
        """Matches after the ratio test and the cross-check."""
        return int(self.index.shape[0])

    @property
    def n_inliers(self) -> int:
        """Matches that RANSAC kept."""
        return int(np.count_nonzero(self.inlier))


# ----------------------------------------------------------------------------- keypoints and matches


def grey_image(image: npt.ArrayLike, *, what: str = "the image") -> np.ndarray:
    """The grey image (float64 in [0, 1]) that the keypoints are found in.

    Parameters
    ----------
    image : array_like, shape (H, W) or (H, W, 3)
        Grey or RGB, uint8, uint16 or float (float taken as [0, 1]).
    what : str
        Name of the image in messages.

    Returns
    -------
    ndarray, shape (H, W), float64
        RGB is weighted 0.2125 R + 0.7154 G + 0.0721 B (``skimage.color.rgb2gray``).

    Raises
    ------
    ImageFileError
        Wrong shape, sample type, too small, or NaN values.

    Examples
    --------
    >>> grey_image(np.full((20, 20, 3), 255, np.uint8))[0, 0]
    np.float64(1.0)
    """
    a = np.asarray(image)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if not (a.ndim == 2 or (a.ndim == 3 and a.shape[2] == 3)):
        raise ImageFileError(f"{what}: expected a grey (H, W) or RGB (H, W, 3) image, got shape {a.shape}")
    if a.dtype.kind not in "uf" or a.dtype.itemsize > 8:
        raise ImageFileError(f"{what}: unsupported sample type {a.dtype}; use 8 or 16 bit unsigned or float")
    if min(a.shape[:2]) < 16:
        raise ImageFileError(f"{what}: {a.shape[1]} x {a.shape[0]} px is too small for keypoints (at least 16 x 16)")
    g = img_as_float(a).astype(np.float64, copy=False)
    if a.dtype.kind == "f" and not np.isfinite(g).all():
        raise ImageFileError(f"{what}: contains NaN or infinite values")
    return rgb2gray(g) if g.ndim == 3 else g


def detect_keypoints(
    image: npt.ArrayLike, *, photo: str = "photo", upsampling: int = SIFT_UPSAMPLING, c_dog: float = 0.04 / 3
) -> Keypoints:
    """SIFT keypoints and descriptors of one photo.

    Parameters
    ----------
    image : array_like, shape (H, W) or (H, W, 3)
        The photo (see :func:`grey_image`).
    photo : str
        The photo id (kept in the result and used in messages).
    upsampling : {1, 2}
        SIFT's first octave is the image upsampled by this factor (``skimage.feature.SIFT``;
        its 4 fails with the default blur levels).
    c_dog : float
        Contrast threshold of the difference-of-Gaussians extrema (grey values in [0, 1]);
        lower finds more, weaker keypoints.

    Returns
    -------
    Keypoints
        Empty (n = 0) for an image without any feature.

    Notes
    -----
    scikit-image upsamples with ``rescale`` (pixel-centre aligned) but reports positions as
    octave index x 1/upsampling, which puts them (upsampling - 1) / (2 upsampling) px too far
    down and right (0.25 px for upsampling 2, measured on synthetic blobs); that offset is
    removed here, so that ``pixel`` is in :mod:`photolib.sensor`'s convention.

    Examples
    --------
    >>> yy, xx = np.mgrid[0:64, 0:64]
    >>> blob = np.exp(-((yy - 30.0) ** 2 + (xx - 20.0) ** 2) / 18.0)
    >>> kp = detect_keypoints(blob, photo="b")
    >>> np.round(kp.pixel[np.argmin(np.hypot(*(kp.pixel - [30, 20]).T))], 1) + 0.0
    array([30., 20.])
    """
    if upsampling not in (1, 2):
        raise InputError(f"upsampling must be 1 or 2, got {upsampling!r}")
    c_dog = positive_number(c_dog, "c_dog")
    g = grey_image(image, what=f"photo {photo!r}")
    start = time.perf_counter()
    sift = SIFT(upsampling=upsampling, c_dog=c_dog)
    try:
        sift.detect_and_extract(g)
    except RuntimeError:  # "SIFT found no features"
        empty = np.empty((0, 2))
        return Keypoints(photo, empty, np.empty(0), np.empty((0, 128), np.uint8), g.shape, time.perf_counter() - start)
    pixel = np.asarray(sift.positions, dtype=float) - (upsampling - 1) / (2 * upsampling)
    return Keypoints(
        photo=photo,
        pixel=pixel,
        scale=np.asarray(sift.sigmas, dtype=float),
        descriptors=np.asarray(sift.descriptors),
        image_shape=g.shape,
        seconds=time.perf_counter() - start,
    )


def match_pair(
    a: Keypoints,
    b: Keypoints,
    *,
    max_ratio: float = 0.8,
    threshold_px: float = 0.75,
    max_trials: int = 2000,
    seed: int = 0,
    candidates: tuple[npt.ArrayLike, npt.ArrayLike] | None = None,
    lenses: tuple[LensModel | None, LensModel | None] | None = None,
) -> PairMatches:
    """Match the keypoints of two photos: ratio test, cross-check, RANSAC on the fundamental matrix.

    Parameters
    ----------
    a, b : Keypoints
    max_ratio : float
        Lowe's ratio test: keep a match when the nearest descriptor is closer than
        ``max_ratio`` times the second nearest (0 < max_ratio <= 1).
    threshold_px : float
        RANSAC inlier threshold on the Sampson distance, px. The default, 0.75 px, is about
        three times the sigma of SIFT positions measured on the NGI photos (0.2-0.3 px); it
        bounds the residuals of a two-ray intersection at about the same value.
    max_trials : int
        RANSAC iterations.
    seed : int
        Seed of RANSAC's random samples (the result is reproducible).
    candidates : (mask a, mask b), optional
        Boolean masks (n_a,), (n_b,) of the keypoints that may match (e.g. from
        :func:`overlap_mask`); default all.
    lenses : (LensModel or None, LensModel or None), optional
        The photos' lens models: RANSAC then runs on the keypoints' distortion-free pixel positions
        (:func:`ideal_pixels`), where the epipolar geometry of a fundamental matrix holds; the matches
        keep the measured positions.

    Returns
    -------
    PairMatches

    Raises
    ------
    InputError
        For parameters out of range or keypoints that are not :class:`Keypoints`.
    """
    for k in (a, b):
        if not isinstance(k, Keypoints):
            raise InputError(f"match_pair needs Keypoints (from detect_keypoints), got {type(k).__name__}")
    max_ratio = positive_number(max_ratio, "max_ratio")
    if max_ratio > 1:
        raise InputError(f"max_ratio must be in (0, 1], got {max_ratio}")
    threshold_px = positive_number(threshold_px, "threshold_px", unit="px")
    max_trials = positive_int(max_trials, "max_trials")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a non-negative whole number, got {seed!r}")
    ia, ib = _candidates(a, b, candidates)
    start = time.perf_counter()
    if len(ia) and len(ib):
        index = match_descriptors(a.descriptors[ia], b.descriptors[ib], max_ratio=max_ratio, cross_check=True)
        index = np.column_stack([ia[index[:, 0]], ib[index[:, 1]]])
    else:
        index = np.empty((0, 2), dtype=np.intp)
    la, lb = lenses or (None, None)
    pa, pb = ideal_pixels(a.pixel[index[:, 0]], la), ideal_pixels(b.pixel[index[:, 1]], lb)
    F, inlier, sampson = _ransac_fundamental(pa, pb, threshold_px, max_trials, seed)
    return PairMatches(
        photos=(a.photo, b.photo),
        n_keypoints=(len(a), len(b)),
        n_candidates=(len(ia), len(ib)),
        index=np.asarray(index, dtype=np.intp),
        inlier=inlier,
        sampson_px=sampson,
        fundamental=F,
        seconds=time.perf_counter() - start,
    )


def _candidates(a: Keypoints, b: Keypoints, candidates) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the keypoints of a and b that may match."""
    if candidates is None:
        return np.arange(len(a)), np.arange(len(b))
    out = []
    for k, mask in zip((a, b), candidates):
        m = np.asarray(mask)
        if m.dtype != bool or m.shape != (len(k),):
            raise InputError(
                f"candidates for photo {k.photo!r}: expected a boolean mask of shape ({len(k)},), got {m.dtype} {m.shape}"
            )
        out.append(np.flatnonzero(m))
    return out[0], out[1]


def overlap_mask(project: Project, kp: Keypoints, other: str, height: float, *, margin: float = 0.1) -> np.ndarray:
    """Which keypoints of a photo can be seen in another photo, from the orientation.

    Each keypoint's ray meets the plane Z = ``height``; the keypoint is a candidate when that
    ground point projects into photo ``other`` (in front of it) within its image enlarged by
    ``margin`` times its width and height on every side (room for the relief).

    Parameters
    ----------
    project : Project
    kp : Keypoints
        Keypoints of photo ``kp.photo`` of the project.
    other : str
        The other photo's id.
    height : float
        Reference height, m.
    margin : float
        Fraction of the other image's width/height added on each side.

    Returns
    -------
    ndarray of bool, shape (n,)

    Raises
    ------
    ProjectFileError
        Unknown or unoriented photo, camera without ``"sensor"``.
    BehindCameraError
        A keypoint's ray does not reach the plane (the photo sees the horizon).
    """
    margin = positive_number(margin, "margin", allow_zero=True)
    height = finite_number(height, "height", unit="m")
    photo, sensor = project.photo(kp.photo), project.sensor(kp.photo)
    to, sensor_to = project.photo(other), project.sensor(other)
    if len(kp) == 0:
        return np.zeros(0, dtype=bool)
    x, y = sensor.pixel_to_photo(kp.pixel[:, 0], kp.pixel[:, 1])
    ground = inverse_collinearity(photo, np.column_stack([x, y]), height)
    row, col = sensor_to.photo_to_pixel(*collinearity(to, ground, check=False).T)
    H, W = sensor_to.shape
    inside = (row >= -margin * H - 0.5) & (row <= (1 + margin) * H - 0.5)
    inside &= (col >= -margin * W - 0.5) & (col <= (1 + margin) * W - 0.5)
    return inside & (depth(to, ground) < 0)


def ideal_pixels(pixel: np.ndarray, lens: LensModel | None) -> np.ndarray:
    """Where a distortion-free camera with the lens's sensor would have imaged pixel positions (row, col), (n, 2).

    ``pixel`` itself without a lens; a position beyond the lens's fold stays as it is.

    Examples
    --------
    >>> from photolib.brown import BrownConrady
    >>> from photolib.orientation import Camera
    >>> from photolib.sensor import Sensor
    >>> lens = BrownConrady(Camera(0, 0, 10.0), Sensor(1000, 800, 0.01), k1=-0.2)
    >>> ideal_pixels(np.array([[779.5, 784.5]]), lens).round(6).tolist()    # 5 mm from the centre, undistorted
    [[799.5, 799.5]]
    """
    if lens is None or len(pixel) == 0:
        return pixel
    x, y = lens.pixel_to_photo(pixel[:, 0], pixel[:, 1], errors="flag")
    out = np.column_stack(lens.sensor.photo_to_pixel(x, y))
    bad = ~np.isfinite(out).all(axis=1)
    out[bad] = pixel[bad]
    return out


def _ransac_fundamental(
    pa: np.ndarray, pb: np.ndarray, threshold_px: float, max_trials: int, seed: int
) -> tuple[np.ndarray | None, np.ndarray, np.ndarray]:
    """RANSAC fundamental matrix of matched (row, col) positions: (F or None, inlier mask, Sampson distances px)."""
    m = pa.shape[0]
    if m < _MIN_MATCHES:
        return None, np.zeros(m, dtype=bool), np.full(m, np.nan)
    xa, xb = pa[:, ::-1], pb[:, ::-1]  # skimage transforms take (x, y) = (col, row)
    model, inlier = ransac(
        (xa, xb),
        FundamentalMatrixTransform,
        min_samples=_MIN_MATCHES,
        residual_threshold=threshold_px,
        max_trials=max_trials,
        rng=np.random.default_rng(seed),
    )
    if model is None or inlier is None:
        return None, np.zeros(m, dtype=bool), np.full(m, np.nan)
    return np.asarray(model.params, dtype=float), np.asarray(inlier, dtype=bool), np.asarray(model.residuals(xa, xb))


# ----------------------------------------------------------------------------- which pairs overlap


def footprint_overlap(project: Project, a: str, b: str, height: float) -> float:
    """Overlap of two photos' footprints on the plane Z = ``height``, as a fraction of the smaller one.

    Parameters
    ----------
    project : Project
        With both photos oriented and their cameras' ``"sensor"``.
    a, b : str
        Photo ids.
    height : float
        Height of the reference plane, m (e.g. the mean height of the terrain).

    Returns
    -------
    float
        0 (disjoint) ... 1 (one footprint inside the other).

    Raises
    ------
    ProjectFileError
        Unknown photo, photo without orientation or camera without sensor.
    GeometryError
        The plane is not below a camera (a corner ray does not reach it).

    Examples
    --------
    >>> from photolib.io import load_project
    >>> from photolib.workbook.datasets import data_path
    >>> ngi = load_project(data_path("ngi.json"))
    >>> round(footprint_overlap(ngi, "0182", "0184", 400.0), 3)   # two photos of strip 05
    0.31
    """
    height = finite_number(height, "height", unit="m")
    polygons = []
    for pid in (a, b):
        photo, sensor = project.photo(pid), project.sensor(pid)
        ground = inverse_collinearity(photo, sensor.corners, height)[:, :2]
        polygons.append(_counter_clockwise(ground))
    common = _clip_convex(polygons[0], polygons[1])
    smaller = min(_area(p) for p in polygons)
    return float(_area(common) / smaller) if len(common) >= 3 and smaller > 0 else 0.0


def _area(poly: np.ndarray) -> float:
    """Signed area of a polygon (k, 2) by the shoelace formula (positive when counter-clockwise)."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _counter_clockwise(poly: np.ndarray) -> np.ndarray:
    return poly if _area(poly) >= 0 else poly[::-1]


def _clip_convex(subject: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman: the part of polygon ``subject`` inside the convex counter-clockwise ``clip``."""
    out = list(subject)
    for i in range(len(clip)):
        p, q = clip[i], clip[(i + 1) % len(clip)]
        edge = q - p

        def inside(v, p=p, edge=edge):
            return edge[0] * (v[1] - p[1]) - edge[1] * (v[0] - p[0]) >= 0

        points, out = out, []
        for j in range(len(points)):
            cur, prev = points[j], points[j - 1]
            if inside(cur) != inside(prev):
                d = cur - prev
                t = (edge[0] * (prev[1] - p[1]) - edge[1] * (prev[0] - p[0])) / (edge[1] * d[0] - edge[0] * d[1])
                out.append(prev + t * d)
            if inside(cur):
                out.append(cur)
        if not out:
            break
    return np.array(out).reshape(-1, 2)


def overlapping_pairs(
    project: Project, photo_ids: Sequence[str], height: float, *, min_overlap: float = 0.02
) -> list[tuple[str, str]]:
    """The pairs of photos whose footprints on Z = ``height`` overlap by at least ``min_overlap``.

    Parameters
    ----------
    project : Project
    photo_ids : sequence of str
    height : float
        Reference height, m.
    min_overlap : float
        Smallest overlap, as a fraction of the smaller footprint (see :func:`footprint_overlap`).

    Returns
    -------
    list of (str, str)
        In the order of ``photo_ids``.

    Examples
    --------
    >>> from photolib.io import load_project
    >>> from photolib.workbook.datasets import data_path
    >>> ngi = load_project(data_path("ngi.json"))
    >>> overlapping_pairs(ngi, ["0182", "0184", "0251", "0253"], 400.0, min_overlap=0.2)   # not the diagonals
    [('0182', '0184'), ('0182', '0253'), ('0184', '0251'), ('0251', '0253')]
    """
    min_overlap = positive_number(min_overlap, "min_overlap", allow_zero=True)
    return [(a, b) for a, b in combinations(photo_ids, 2) if footprint_overlap(project, a, b, height) >= min_overlap]
