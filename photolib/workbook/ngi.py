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

__all__ = ["TIES_FILE", "HEIGHT", "CachedTies", "ngi_project", "ngi_images", "match_ngi", "ties_document", "load_ties"]

#: The cached tie points, in ``data/``.
TIES_FILE = "ngi_ties.json"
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
