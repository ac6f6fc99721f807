"""The NGI aerial block (``data/ngi.json``, ``data/ngi/``) for notebook 09, and its cached tie points.

Matching the four photos takes tens of seconds, so notebook 09 reads the tie points from
``data/ngi_ties.json``, written by ``scripts/make_ngi_ties.py`` (``--check`` compares the file with a
fresh run). The file holds the matching's settings, per pair the match counts and the matches RANSAC
rejected (pixels), and per track its keypoint pixels; :func:`load_ties` turns it back into a
:class:`~photolib.tiepoints.TiePoints` (without the keypoints and their descriptors) that
:func:`~photolib.tiepoints.intersect_tracks` takes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photolib import InputError, Project, load_project
from photolib.tiepoints import TiePoints, Track, find_tie_points

from .datasets import DATA_DIR, data_path

__all__ = [
    "TIES_FILE",
    "GCPS_FILE",
    "HEIGHT",
    "CachedTies",
    "ngi_project",
    "ngi_images",
    "match_ngi",
    "ties_document",
    "load_ties",
    "stand_in_gcps",
    "gcp_csv",
]

#: The cached tie points, in ``data/``.
TIES_FILE = "ngi_ties.json"

#: The stand-in GCPs of photo 0182 (tie points with ground coordinates from NGI's orientation), for ``rectify --gcps``.
GCPS_FILE = "ngi_gcps_0182.csv"
#: Reference height of the terrain for choosing the pairs and the candidate keypoints, m (DEM mean 411 m).
HEIGHT = 400.0


@dataclass(frozen=True)
class CachedTies:
    """The tie points of :func:`load_ties`.

    Attributes
    ----------
    ties : TiePoints
        Tracks with pixels and mm; ``keypoints`` and ``pairs`` are empty.
    settings : dict
        ``upsampling``, ``height`` (m), ``photos``.
    pairs : dict of (str, str) -> dict
        ``keypoints`` (a, b), ``matches``, ``inliers`` per matched pair.
    rejected : dict of (str, str) -> ndarray, shape (k, 4)
        The matches RANSAC rejected: (row, col) in a, then in b, px.
    """

    ties: TiePoints
    settings: dict
    pairs: dict
    rejected: dict


def ngi_project() -> Project:
    """``data/ngi.json``: the four photos with NGI's orientation, camera ``dmc`` with its sensor."""
    return load_project(data_path("ngi.json"))


def ngi_images(project: Project) -> dict[str, Path]:
    """Photo id -> image file, from the photos' ``"image"`` keys (relative to ``data/``)."""
    return {pid: DATA_DIR / project.raw["photos"][pid]["image"] for pid in project.photos}


def match_ngi(photo_ids: list[str] | None = None, *, upsampling: int = 2) -> tuple[Project, TiePoints]:
    """Find the tie points of the NGI photos (:func:`~photolib.tiepoints.find_tie_points` at :data:`HEIGHT`)."""
    project = ngi_project()
    images = ngi_images(project)
    ids = list(images) if photo_ids is None else list(photo_ids)
    return project, find_tie_points(project, images, photo_ids=ids, height=HEIGHT, upsampling=upsampling)


def ties_document(ties: TiePoints, *, upsampling: int) -> dict:
    """The JSON document of the cache: settings, pairs (with the rejected matches) and tracks (pixels, 3 decimals)."""

    def px(a: np.ndarray) -> list:
        return np.round(np.asarray(a, dtype=float), 3).tolist()

    pairs = {}
    for (a, b), m in ties.pairs.items():
        ra, rb = ties.rejected(a, b)
        pairs[f"{a}-{b}"] = {
            "keypoints": list(m.n_keypoints),
            "matches": m.n_matches,
            "inliers": m.n_inliers,
            "rejected": px(np.hstack([ra, rb]).reshape(-1, 4)),
        }
    tracks = {t.id: {pid: px(t.pixel[pid]) for pid in t.photos} for t in ties.tracks}
    settings = {"upsampling": int(upsampling), "height": HEIGHT, "photos": list(ties.photo_ids)}
    return {"title": "Tie points of the NGI photos (scripts/make_ngi_ties.py)", "settings": settings,
            "pairs": pairs, "tracks": tracks}  # fmt: skip


def load_ties(path: str | Path | None = None, project: Project | None = None) -> CachedTies:
    """Read the cached tie points (default ``data/ngi_ties.json``) with their mm from the sensors.

    Raises
    ------
    InputError
        A missing or malformed file.
    """
    path = data_path(TIES_FILE) if path is None else Path(path)
    project = ngi_project() if project is None else project
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
        settings, pair_doc, track_doc = doc["settings"], doc["pairs"], doc["tracks"]
    except (OSError, ValueError, KeyError) as e:
        raise InputError(f"cannot read the tie points '{path}': {e}") from None
    tracks = []
    for tid, obs in track_doc.items():
        pixel = {pid: tuple(rc) for pid, rc in obs.items()}
        mm = {pid: project.sensor(pid).pixel_to_photo(*rc) for pid, rc in pixel.items()}
        tracks.append(Track(id=tid, keypoint={pid: -1 for pid in obs}, pixel=pixel, mm=mm))
    ties = TiePoints(photo_ids=list(settings["photos"]), keypoints={}, pairs={}, tracks=tracks, conflicts=[])
    pairs, rejected = {}, {}
    for name, p in pair_doc.items():
        key = tuple(name.split("-"))
        pairs[key] = {k: p[k] for k in ("keypoints", "matches", "inliers")}
        rejected[key] = np.array(p["rejected"], dtype=float).reshape(-1, 4)
    return CachedTies(ties, settings, pairs, rejected)


def stand_in_gcps(photo: str = "0182", grid: tuple[int, int] = (3, 4)) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Stand-in GCPs of one NGI photo: tie points spread over it, their ground points from NGI's orientation.

    The block has no surveyed control points. Instead, the tie points of :data:`TIES_FILE` are
    intersected with NGI's aero-triangulation (:func:`~photolib.tiepoints.intersect_tracks`), and of
    those seen in ``photo`` the one nearest each node of a ``grid`` (columns x rows) over 80 % of the
    frame is taken. They stand for GCPs in exercise 5.3's methods on a real photo (``python -m photolib
    rectify --model dlt --gcps``); they are only as good as the orientation they came from.

    Returns
    -------
    ids : list of str
        The tracks' ids.
    xy : ndarray, shape (n, 2)
        Their image coordinates in ``photo``, mm.
    ground : ndarray, shape (n, 3)
        Their ground coordinates, m (the project's CRS).
    """
    from photolib.tiepoints import intersect_tracks

    project = ngi_project()
    ties = load_ties(project=project).ties
    ground = intersect_tracks(project, ties).ground
    on = [k for k, t in enumerate(ties.tracks) if photo in t.photos and np.isfinite(ground[k]).all()]
    xy = np.array([ties.tracks[k].mm[photo] for k in on])
    half = np.array(project.sensor(photo).frame_mm) / 2
    nodes = [[x, y] for y in np.linspace(-0.8, 0.8, grid[1]) for x in np.linspace(-0.8, 0.8, grid[0])]
    pick: list[int] = []
    for target in np.array(nodes) * half:
        d = np.hypot(*(xy - target).T)
        d[pick] = np.inf
        pick.append(int(np.argmin(d)))
    return [ties.tracks[on[k]].id for k in pick], xy[pick], ground[on][pick]


def gcp_csv(ids: list[str], xy: np.ndarray, ground: np.ndarray) -> str:
    """GCPs as the CSV that ``resect`` and ``rectify --gcps`` read: ``point,x,y,X,Y,Z`` (mm, m)."""
    rows = [f"{p},{a:.4f},{b:.4f},{X:.3f},{Y:.3f},{Z:.3f}" for p, (a, b), (X, Y, Z) in zip(ids, xy, ground)]
    return "\n".join(["point,x,y,X,Y,Z", *rows]) + "\n"
