"""Automatic tie points: pairwise matches joined into tracks, written as a project file, intersected.

1. :func:`find_tie_points`: keypoints and pairwise matches of every overlapping pair
   (:mod:`photolib.matching`: SIFT, ratio test + cross-check, RANSAC on the fundamental
   matrix), joined into multi-photo tracks by :func:`build_tracks` (union-find; a track that
   would contain two different keypoints of one photo is dropped), the pixels converted to
   photo coordinates (mm) with the camera's :class:`~photolib.sensor.Sensor`.
2. :func:`write_tie_points`: a project file whose ``"points"`` are the tracks
   (``python -m photolib intersect ties.json`` takes it as it is), written atomically.
3. :func:`intersect_tracks`: every track intersected by
   :func:`~photolib.intersection.collinearity_intersection` (2-4 rays each, with sigma0,
   precision and data snooping), the tracks grouped by their set of photos.

Examples
--------
Two vertical photos (f = 100 mm, 0.1 mm pixels, 1000 m above flat ground at Z = 0, so 1 m per
pixel) 100 m apart, cut from one textured ground image:

>>> from scipy import ndimage
>>> from photolib.io import parse_project
>>> ground = ndimage.gaussian_filter(np.random.default_rng(1).random((200, 300)), 2.0)
>>> project = parse_project({"units": {"angles": "deg"},
...     "cameras": {"c": {"x0": 0, "y0": 0, "f": 100.0, "sensor": {"width_px": 200, "height_px": 200, "pixel_size": 0.1}}},
...     "photos": {p: {"camera": "c", "omega": 0, "phi": 0, "kappa": 0, "X0": X0, "Y0": 100, "Z0": 1000}
...                for p, X0 in (("a", 100), ("b", 200))}})
>>> ties = find_tie_points(project, {"a": ground[:, :200], "b": ground[:, 100:]}, upsampling=1)
>>> len(ties.tracks) > 30, ties.track_lengths().keys() == {2}
(True, True)
>>> r = intersect_tracks(project, ties)
>>> bool(abs(np.median(r.ground[r.ok, 2])) < 0.5), bool(np.median(r.sigma0_px[r.ok]) < 0.1)
(True, True)
"""

from __future__ import annotations

import json
import os
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import combinations
from pathlib import Path

import numpy as np

from ._checks import positive_number
from .atomic import atomic_outputs
from .errors import GeometryError, InputError, ProjectFileError
from .intersection import CollinearityIntersection, collinearity_intersection
from .io import EO_KEYS, Project
from .matching import (
    SIFT_UPSAMPLING,
    Keypoints,
    PairMatches,
    detect_keypoints,
    match_pair,
    overlap_mask,
    overlapping_pairs,
)
from .rasterfile import read_image

#: A-priori sigma of a SIFT tie-point coordinate, px: the w-test's default in :func:`intersect_tracks`
#: (measured on the NGI photos: sigma0 of the tracks 0.13 px median, 0.21 px RMS of the best 95 %).
TIE_POINT_SIGMA_PX = 0.3

__all__ = [
    "Track",
    "TiePoints",
    "TrackIntersection",
    "TIE_POINT_SIGMA_PX",
    "build_tracks",
    "find_tie_points",
    "tie_point_project",
    "tie_point_text",
    "write_tie_points",
    "intersect_tracks",
]


# ----------------------------------------------------------------------------- result classes


@dataclass(frozen=True)
class Track:
    """One tie point: the keypoints of the same ground point in two or more photos.

    Attributes
    ----------
    id : str
        ``"t000001"``, ... (numbered in the order of the photos and keypoints).
    keypoint : dict of str -> int
        Keypoint index per photo id (in the order of :attr:`TiePoints.photo_ids`).
    pixel : dict of str -> (float, float)
        Array position (row, col) per photo, px.
    mm : dict of str -> (float, float)
        Photo coordinates (x, y) per photo, mm.
    """

    id: str
    keypoint: dict
    pixel: dict
    mm: dict

    @property
    def photos(self) -> tuple:
        """The photo ids of the track."""
        return tuple(self.keypoint)


@dataclass(frozen=True, eq=False)
class TiePoints:
    """Result of :func:`find_tie_points`.

    Attributes
    ----------
    photo_ids : list of str
    keypoints : dict of str -> Keypoints
    pairs : dict of (str, str) -> PairMatches
        The photo pairs that were matched.
    tracks : list of Track
        Tracks of two or more photos.
    conflicts : list of dict of str -> list of int
        Dropped tracks: keypoint indices per photo of the joined matches that reached one photo
        in two different keypoints.
    timings : dict of str -> float
        ``"keypoints"``, ``"matching"`` (matching + RANSAC, all pairs), ``"tracks"``, s.
    """

    photo_ids: list
    keypoints: dict = field(repr=False)
    pairs: dict = field(repr=False)
    tracks: list = field(repr=False)
    conflicts: list = field(repr=False)
    timings: dict = field(default_factory=dict)

    def track_lengths(self) -> dict:
        """Number of tracks by their number of photos, e.g. ``{2: 900, 3: 120, 4: 10}``."""
        return dict(sorted(Counter(len(t.keypoint) for t in self.tracks).items()))

    def pair_table(self) -> list:
        """Per pair: (photo a, photo b, keypoints a, keypoints b, candidates a, candidates b, matches, inliers)."""
        return [(a, b, *m.n_keypoints, *m.n_candidates, m.n_matches, m.n_inliers) for (a, b), m in self.pairs.items()]

    def rejected(self, a: str, b: str) -> tuple[np.ndarray, np.ndarray]:
        """The matches of pair (a, b) that RANSAC rejected: pixel (row, col) in a and in b, shape (k, 2) each."""
        if (a, b) not in self.pairs:
            raise InputError(f"photos {a!r} and {b!r} were not matched (pairs: {', '.join(map(str, self.pairs))})")
        m = self.pairs[(a, b)]
        out = m.index[~m.inlier]
        return self.keypoints[a].pixel[out[:, 0]], self.keypoints[b].pixel[out[:, 1]]


@dataclass(frozen=True, eq=False)
class TrackIntersection:
    """Result of :func:`intersect_tracks` for N tracks over the P photos of the tie points.

    Attributes
    ----------
    track_ids : list of str, length N
    photo_ids : list of str, length P
        Column order of the per-photo arrays.
    ground : ndarray, shape (N, 3)
        X, Y, Z, m (NaN where ``status`` is not "ok").
    sigma : ndarray, shape (N, 3)
        sigma_X, sigma_Y, sigma_Z, m.
    sigma0 : ndarray, shape (N,)
        A-posteriori sigma0, mm (from 2n - 3 >= 1 redundant observations).
    sigma0_px : ndarray, shape (N,)
        The same in pixels of the sensor.
    n_photos : ndarray of int, shape (N,)
        Rays of each track (its redundancy is 2 n_photos - 3).
    sigma0_prior : float
        A-priori sigma of an image coordinate used by the w-test, mm.
    residuals_mm, residuals_px : ndarray, shape (N, P, 2)
        v = computed - observed (x, y) per photo, mm and px; NaN where a track has no ray.
    w : ndarray, shape (N, P, 2)
        Baarda's w-test per observation (NaN where not observed or uncontrolled).
    suspect : list of (str, str) or None, length N
        The observation data snooping names as a blunder (photo id, "x"/"y").
    intersection_angle : ndarray, shape (N,)
        Largest angle between two rays of a track, degrees.
    status : ndarray of str, shape (N,)
        "ok" or the error class name; ``errors`` holds the exceptions by track index.
    groups : dict of tuple of str -> (ndarray of int, CollinearityIntersection)
        The track indices and the raw result of every set of photos.
    """

    track_ids: list
    photo_ids: list
    ground: np.ndarray
    sigma: np.ndarray
    sigma0: np.ndarray
    sigma0_px: np.ndarray
    n_photos: np.ndarray
    sigma0_prior: float
    residuals_mm: np.ndarray = field(repr=False)
    residuals_px: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    suspect: list = field(repr=False)
    intersection_angle: np.ndarray = field(repr=False)
    status: np.ndarray = field(repr=False)
    errors: dict = field(repr=False)
    groups: dict = field(repr=False)

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the tracks that were intersected, shape (N,)."""
        return self.status == "ok"

    @property
    def max_residual_px(self) -> np.ndarray:
        """Largest |residual| of each track over its photos and axes, px, shape (N,)."""
        r = np.abs(self.residuals_px).reshape(len(self.track_ids), -1)
        return np.where(np.isnan(r).all(axis=1), np.nan, np.nanmax(np.where(np.isnan(r), -1.0, r), axis=1))


# ----------------------------------------------------------------------------- tracks


def build_tracks(
    pairs: Sequence[PairMatches], keypoints: Mapping[str, Keypoints]
) -> tuple[list[dict[str, int]], list[dict[str, list[int]]]]:
    """Join the RANSAC inliers of all pairs into tracks by union-find.

    Parameters
    ----------
    pairs : sequence of PairMatches
    keypoints : mapping of photo id -> Keypoints
        Its order is the order of the photos in every track.

    Returns
    -------
    tracks : list of dict of str -> int
        Keypoint index per photo, for every connected set of matches that reaches each of its
        photos in exactly one keypoint; ordered by (first photo, keypoint index).
    conflicts : list of dict of str -> list of int
        The connected sets that reach a photo in two or more keypoints (dropped).

    Examples
    --------
    >>> k = {p: Keypoints(p, np.zeros((5, 2)), np.ones(5), np.zeros((5, 128), np.uint8), (9, 9)) for p in "abc"}
    >>> def pm(p, q, index):
    ...     n = len(index)
    ...     return PairMatches((p, q), (5, 5), (5, 5), np.array(index), np.ones(n, bool), np.zeros(n), None)
    >>> tracks, conflicts = build_tracks([pm("a", "b", [[0, 1], [2, 2]]), pm("b", "c", [[1, 4], [2, 0]]),
    ...                                   pm("a", "c", [[3, 0]])], k)
    >>> tracks
    [{'a': 0, 'b': 1, 'c': 4}]
    >>> conflicts
    [{'a': [2, 3], 'b': [2], 'c': [0]}]
    """
    order = list(keypoints)
    offset = dict(zip(order, np.cumsum([0] + [len(keypoints[p]) for p in order[:-1]]).tolist()))
    parent = list(range(sum(len(keypoints[p]) for p in order)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    used = set()
    for m in pairs:
        a, b = m.photos
        for i, j in m.index[m.inlier].tolist():
            u, v = offset[a] + i, offset[b] + j
            used.update((u, v))
            ru, rv = find(u), find(v)
            if ru != rv:
                parent[max(ru, rv)] = min(ru, rv)
    members: dict[int, list[int]] = {}
    for u in sorted(used):
        members.setdefault(find(u), []).append(u)
    starts = sorted(offset.items(), key=lambda kv: kv[1])
    tracks, conflicts = [], []
    for root in sorted(members):
        group: dict[str, list[int]] = {}
        for u in members[root]:
            photo, start = next((p, s) for p, s in reversed(starts) if s <= u)
            group.setdefault(photo, []).append(u - start)
        if all(len(v) == 1 for v in group.values()):
            tracks.append({p: group[p][0] for p in order if p in group})
        else:
            conflicts.append({p: group[p] for p in order if p in group})
    return tracks, conflicts


# ----------------------------------------------------------------------------- the whole chain


def _project_images(project: Project, images: Mapping[str, object], photo_ids: Sequence[str] | None) -> dict:
    """Read / check the images of the photos: photo id -> array (H, W[, 3])."""
    if not isinstance(project, Project):
        raise InputError(f"find_tie_points needs a photolib Project (load_project), got {type(project).__name__}")
    if not isinstance(images, Mapping):
        raise InputError("images must map photo ids to image arrays or file paths")
    ids = list(images) if photo_ids is None else list(photo_ids)
    if len(ids) < 2:
        raise InputError(f"tie points need at least two photos, got {len(ids)}")
    out = {}
    for pid in ids:
        if pid not in images:
            raise InputError(f"no image given for photo {pid!r} (images for: {', '.join(map(repr, images))})")
        project.photo(pid)  # unknown or unoriented: ProjectFileError
        image = images[pid]
        if isinstance(image, (str, Path)):
            image = read_image(image, sensor=project.sensor(pid))  # the size from the header, before decoding
        project.sensor(pid).check_image(image, what=f"the image of photo {pid!r}")
        out[pid] = np.asarray(image)
    return out


def find_tie_points(
    project: Project,
    images: Mapping[str, object],
    *,
    photo_ids: Sequence[str] | None = None,
    height: float | None = None,
    min_overlap: float = 0.02,
    margin: float | None = 0.1,
    upsampling: int = SIFT_UPSAMPLING,
    c_dog: float = 0.04 / 3,
    max_ratio: float = 0.8,
    threshold_px: float = 0.75,
    max_trials: int = 2000,
    seed: int = 0,
) -> TiePoints:
    """Tie points between every overlapping pair of a project's photos, joined into tracks.

    Parameters
    ----------
    project : Project
        The photos' cameras with their ``"sensor"`` (pixel -> mm) and orientation (used only to
        choose the pairs and the candidate keypoints, with ``height``).
    images : mapping of photo id -> ndarray or path
        The photos (arrays of the sensor's size, or image files read by
        :func:`photolib.raster.read_image`).
    photo_ids : sequence of str, optional
        The photos to use, in this order (default: all of ``images``).
    height : float, optional
        Reference height of the terrain, m (e.g. the mean of the DEM). With it, only the pairs
        of :func:`overlapping_pairs` are matched, and (unless ``margin`` is None) only the
        keypoints of :func:`overlap_mask`. None: every pair, every keypoint.
    min_overlap : float
        See :func:`overlapping_pairs`.
    margin : float or None
        See :func:`overlap_mask`; None matches all keypoints of a pair.
    upsampling, c_dog
        See :func:`detect_keypoints`.
    max_ratio, threshold_px, max_trials, seed
        See :func:`match_pair` (the same seed for every pair).

    Returns
    -------
    TiePoints

    Raises
    ------
    ProjectFileError
        Unknown or unoriented photo, camera without ``"sensor"``.
    ImageFileError, ImageSizeError
        An image cannot be read or does not fit its sensor.
    InputError
        Fewer than two photos, parameters out of range.
    """
    images = _project_images(project, images, photo_ids)
    ids = list(images)
    start = time.perf_counter()
    kps = {pid: detect_keypoints(images[pid], photo=pid, upsampling=upsampling, c_dog=c_dog) for pid in ids}
    t_kp = time.perf_counter()
    if height is None:
        pair_ids = list(combinations(ids, 2))
    else:
        pair_ids = overlapping_pairs(project, ids, height, min_overlap=min_overlap)
    opts = dict(max_ratio=max_ratio, threshold_px=threshold_px, max_trials=max_trials, seed=seed)
    pairs = {}
    for a, b in pair_ids:
        cand = None
        if height is not None and margin is not None:
            cand = (
                overlap_mask(project, kps[a], b, height, margin=margin),
                overlap_mask(project, kps[b], a, height, margin=margin),
            )
        lenses = tuple(project.lenses.get(project.camera(p).name) for p in (a, b))
        pairs[(a, b)] = match_pair(kps[a], kps[b], candidates=cand, lenses=lenses, **opts)
    t_match = time.perf_counter()
    tracks, conflicts = _tracks(project, kps, pairs)
    timings = {"keypoints": t_kp - start, "matching": t_match - t_kp, "tracks": time.perf_counter() - t_match}
    return TiePoints(photo_ids=ids, keypoints=kps, pairs=pairs, tracks=tracks, conflicts=conflicts, timings=timings)


def _tracks(project: Project, kps: dict, pairs: dict) -> tuple[list[Track], list]:
    """:func:`build_tracks` with pixel and mm coordinates: (tracks, conflicts)."""
    groups, conflicts = build_tracks(list(pairs.values()), kps)
    tracks = []
    for k, group in enumerate(groups, start=1):
        pixel = {pid: tuple(kps[pid].pixel[i].tolist()) for pid, i in group.items()}
        mm = {pid: project.sensor(pid).pixel_to_photo(*pixel[pid]) for pid in group}
        tracks.append(Track(id=f"t{k:06d}", keypoint=dict(group), pixel=pixel, mm=mm))
    return tracks, conflicts


# ----------------------------------------------------------------------------- project file


def tie_point_project(project: Project, ties: TiePoints, *, title: str | None = None) -> dict:
    """A project-file document (dict) with the project's cameras and photos and the tracks as ``"points"``.

    Parameters
    ----------
    project : Project
        Its file's ``"units"``, ``"cameras"`` and ``"crs"`` are copied as they are, and of the
        photos of the tie points their camera and exterior orientation.
    ties : TiePoints
    title : str, optional
        Default: "Tie points of photos ...".

    Returns
    -------
    dict
        ``{"title", "units", "cameras", "photos", "crs"?, "points": {track id: {photo id: [x, y]}}}``,
        image coordinates in mm; :func:`photolib.io.parse_project` reads it back.  When a camera of the
        tie points has a ``"lens"`` the observations are the raw pixel positions ``[col, row]`` instead,
        with ``"units": {"image": "px"}``: the reader undistorts them through the lens (what is measured
        stays in the file, whatever lens model is used later).
    """
    raw = project.raw
    for key in ("units", "cameras", "photos"):
        if not isinstance(raw.get(key), dict):
            raise ProjectFileError(f"the project has no {key!r} object to copy (build it with load_project)")
    photos = {pid: {k: raw["photos"][pid][k] for k in ("camera", *EO_KEYS)} for pid in ties.photo_ids}
    cams = {c["camera"]: raw["cameras"][c["camera"]] for c in photos.values()}
    pixels = any(c["camera"] in project.lenses for c in photos.values())
    doc = {
        "title": title or f"Tie points of photos {', '.join(ties.photo_ids)} ({len(ties.tracks)} tracks)",
        "units": {**raw["units"], "image": "px"} if pixels else raw["units"],
        "cameras": cams,
        "photos": photos,
    }
    if project.crs is not None:
        doc["crs"] = project.crs
    if pixels:  # raw [col, row], x-like first as in the px files photolib reads
        doc["points"] = {t.id: {pid: [float(c), float(r)] for pid, (r, c) in t.pixel.items()} for t in ties.tracks}
    else:
        doc["points"] = {t.id: {pid: [float(x), float(y)] for pid, (x, y) in t.mm.items()} for t in ties.tracks}
    return doc


def tie_point_text(project: Project, ties: TiePoints, *, title: str | None = None) -> str:
    """:func:`tie_point_project` as the text of a JSON project file, one point per line.

    See :func:`write_tie_points`, which writes it atomically.
    """
    doc = tie_point_project(project, ties, title=title)
    points = doc.pop("points")
    head = json.dumps(doc, indent=1)[:-2]  # without the closing "\n}"
    lines = [f" {json.dumps(pid)}: {json.dumps(obs)}" for pid, obs in points.items()]
    return head + ',\n "points": {\n' + ",\n".join(lines) + "\n }\n}\n"


def write_tie_points(path: str | Path, project: Project, ties: TiePoints, *, title: str | None = None) -> Path:
    """Write :func:`tie_point_project` to a JSON project file, one point per line, atomically.

    The text goes into a temporary file beside ``path`` that replaces it only when complete
    (:func:`photolib.atomic.atomic_outputs`): a full disk or a file size limit leaves an earlier
    file at ``path`` as it was, never a truncated one.

    Parameters
    ----------
    path : str or Path
        The file to write (replaced if it exists; through a symbolic link, the file it points to).
    project, ties, title
        See :func:`tie_point_project`.

    Returns
    -------
    Path
        ``path``; ``python -m photolib intersect PATH`` intersects the tracks.

    Raises
    ------
    InputError
        The file cannot be written (nothing at ``path`` changed).
    """
    text = tie_point_text(project, ties, title=title)
    path = Path(path)
    try:
        with atomic_outputs(os.path.realpath(path)) as (tmp,):
            tmp.write_text(text, encoding="utf-8")
    except OSError as e:
        raise InputError(f"cannot write the tie points to '{path}': {e.strerror or e}") from None
    return path


# ----------------------------------------------------------------------------- intersection


def intersect_tracks(
    project: Project,
    ties: TiePoints,
    *,
    sigma0_prior: float | None = None,
    alpha: float = 0.001,
    tol: float = 1e-5,
    max_iter: int = 20,
) -> TrackIntersection:
    """Intersect every track by the collinearity equations, grouping the tracks by their photos.

    Parameters
    ----------
    project : Project
        The oriented photos (and sensors, for the residuals in px).
    ties : TiePoints
    sigma0_prior : float, optional
        A-priori sigma of an image coordinate for Baarda's w-test, mm; default
        :data:`TIE_POINT_SIGMA_PX` pixels of the first photo's sensor (the lecture's 5 um suits
        measured points, not automatic tie points on 144 um pixels).
    alpha, tol, max_iter
        See :func:`photolib.intersection.collinearity_intersection`.

    Returns
    -------
    TrackIntersection
        Tracks that fail (parallel rays, behind a camera, no convergence) have a status and an
        error, not an exception.
    """
    if not isinstance(ties, TiePoints):
        raise InputError(f"intersect_tracks needs TiePoints (from find_tie_points), got {type(ties).__name__}")
    N, P = len(ties.tracks), len(ties.photo_ids)
    pixel = np.array([project.sensor(pid).pixel_size for pid in ties.photo_ids])
    if sigma0_prior is None:
        sigma0_prior = TIE_POINT_SIGMA_PX * float(pixel[0])
    sigma0_prior = positive_number(sigma0_prior, "sigma0_prior", unit="mm")
    col = {pid: j for j, pid in enumerate(ties.photo_ids)}
    out = {key: np.full((N, *shape), np.nan) for key, shape in _ARRAYS.items()}
    out["residuals_mm"] = np.full((N, P, 2), np.nan)
    out["w"] = np.full((N, P, 2), np.nan)
    suspect, status, errors, groups = [None] * N, np.full(N, "ok", dtype=object), {}, {}
    by_photos: dict[tuple, list[int]] = {}
    for k, t in enumerate(ties.tracks):
        by_photos.setdefault(t.photos, []).append(k)
    for photos, members in by_photos.items():
        idx = np.array(members)
        xy = np.array([[ties.tracks[k].mm[pid] for pid in photos] for k in members])
        r = _intersect_group(project, photos, xy, sigma0_prior=sigma0_prior, alpha=alpha, tol=tol, max_iter=max_iter)
        if isinstance(r, Exception):  # the whole group cannot be intersected (e.g. two photos coincide)
            status[idx] = type(r).__name__
            errors.update(
                {k: type(r)(f"track {ties.tracks[k].id} on photos {', '.join(photos)}: {r}") for k in members}
            )
            continue
        groups[photos] = (idx, r)
        _scatter_group(out, idx, [col[p] for p in photos], r)
        for i, k in enumerate(members):
            suspect[k], status[k] = r.suspect[i], r.status[i]
            if i in r.errors:  # "point index i: why" -> "track t000123: why"
                errors[k] = type(r.errors[i])(f"track {ties.tracks[k].id}: {str(r.errors[i]).split(': ', 1)[-1]}")
    first = np.array([col[t.photos[0]] for t in ties.tracks], dtype=int)
    return TrackIntersection(
        track_ids=[t.id for t in ties.tracks],
        photo_ids=list(ties.photo_ids),
        sigma0_px=out["sigma0"] / pixel[first],
        n_photos=np.array([len(t.keypoint) for t in ties.tracks], dtype=int),
        sigma0_prior=sigma0_prior,
        residuals_px=out["residuals_mm"] / pixel[None, :, None],
        suspect=suspect,
        status=status,
        errors=errors,
        groups=groups,
        **out,
    )


#: Per-track result arrays of :func:`intersect_tracks` and their shapes after the track axis.
_ARRAYS = {"ground": (3,), "sigma": (3,), "sigma0": (), "intersection_angle": ()}


def _intersect_group(
    project: Project, photos: tuple, xy: np.ndarray, **options: float
) -> CollinearityIntersection | GeometryError:
    """collinearity_intersection of one group (errors flagged), or the GeometryError of the whole group."""
    try:
        return collinearity_intersection(
            [project.photo(p) for p in photos], xy, errors="flag", history=False, **options
        )
    except GeometryError as e:
        return e


def _scatter_group(out: dict, idx: np.ndarray, cols: list, r: CollinearityIntersection) -> None:
    """Copy one group's results into the per-track arrays (photo columns ``cols``)."""
    out["ground"][idx] = r.ground
    out["sigma"][idx] = r.sigma
    out["sigma0"][idx] = r.sigma0
    out["intersection_angle"][idx] = r.intersection_angle
    n = len(cols)
    out["residuals_mm"][idx[:, None], np.array(cols)[None, :]] = r.residuals.reshape(len(idx), n, 2)
    out["w"][idx[:, None], np.array(cols)[None, :]] = np.asarray(r.w).reshape(len(idx), n, 2)
