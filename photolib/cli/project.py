"""Project files for the command line: the entries as :func:`photolib.load_project` reads them,
the image points as arrays.

A project file with millions of points is read in one pass: while :mod:`json` parses, every
well-formed observation object ``{"photo id": [x, y], ...}`` goes straight into flat arrays
(:class:`Observations`: the coordinates, where each point's start, the set of photos it is seen
in), so that no dict per point is kept; the other entries (units, cameras, photos, control, crs)
are checked by :func:`photolib.io.parse_project` as usual. A file that is not clean -- not a
regular file of sane size, not UTF-8 JSON, a key repeated in an object, a malformed point, a
number too large for a float -- is left to :func:`photolib.load_project`, so that what is
refused and the messages are exactly the library's.

>>> from photolib.workbook.datasets import data_path
>>> project, points = read_project(data_path("lecture5.json"))
>>> sorted(project.photos), len(points.ids), points.groups
(['1', '2'], 8, [('1', '2')])
>>> points.xy(np.array([0]), 0, (0, 1)).tolist()
[[[29.5181, 51.43756], [-65.8298, 50.25667]]]
"""

from __future__ import annotations

import json
import os
import warnings
from array import array
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from photolib import Project, ProjectFileError, load_project
from photolib._checks import shorten
from photolib.io import parse_project, pixels_to_photo, read_project_bytes

__all__ = ["Observations", "read_project"]


@dataclass
class Observations:
    """The image points of a project file, as arrays.

    Attributes
    ----------
    ids : list of str
        Point ids, in the order of the file.
    groups : list of tuple of str
        The distinct sets of photos (ids in the order of the file) that points are seen in.
    group : ndarray of int, shape (N,)
        The group of each point.
    start : ndarray of int, shape (N,)
        Where a point's coordinates begin in ``coords``.
    coords : ndarray of float
        x, y (mm) of each point in each photo of its group, point after point.
    """

    ids: list[str]
    groups: list[tuple[str, ...]]
    group: np.ndarray
    start: np.ndarray
    coords: np.ndarray
    _index: dict[str, int] | None = field(default=None, repr=False)

    def index(self) -> dict[str, int]:
        """Point id -> its position in :attr:`ids`."""
        if self._index is None:
            self._index = {pid: k for k, pid in enumerate(self.ids)}
        return self._index

    def xy(self, points: np.ndarray, group: int, columns: Sequence[int]) -> np.ndarray:
        """Image coordinates (M, len(columns), 2) of ``points`` (all in ``group``) in the group's photos ``columns``."""
        offsets = (2 * np.asarray(columns, dtype=np.int64))[:, None] + np.arange(2)
        return self.coords[self.start[points][:, None, None] + offsets]

    def on_photo(self, photo: str) -> tuple[np.ndarray, np.ndarray]:
        """The points observed on ``photo``: their positions (M,) and image coordinates (M, 2)."""
        column = np.array([g.index(photo) if photo in g else -1 for g in self.groups], dtype=np.int64)
        points = np.flatnonzero(column[self.group] >= 0) if len(self.ids) else np.zeros(0, dtype=np.int64)
        first = self.start[points] + 2 * column[self.group[points]]
        return points, self.coords[first[:, None] + np.arange(2)]

    @classmethod
    def from_points(cls, points: dict[str, dict[str, tuple[float, float]]]) -> Observations:
        """From :attr:`photolib.Project.points`."""
        c = _Collector()
        for obs in points.values():
            c.add(tuple(obs), [v for xy in obs.values() for v in xy])
        return c.observations(list(points), 0)


class _DuplicateKey(ValueError):
    pass


class _Mark(int):
    """What the JSON parser keeps of an observation object: its number in the collector."""

    __slots__ = ()


@dataclass
class _PointsBlock:
    """What the JSON parser keeps of the ``points`` object: the ids and the first mark."""

    ids: list[str]
    first: int


class _Collector:
    """``object_pairs_hook`` of :func:`json.loads`: observation objects into arrays, duplicate keys refused."""

    def __init__(self) -> None:
        self.groups: dict[tuple[str, ...], int] = {}
        self.order: list[tuple[str, ...]] = []
        self.group, self.start, self.coords = array("i"), array("q"), array("d")
        self.hook = self._hook()

    def add(self, photos: tuple[str, ...], values: list[float]) -> _Mark:
        g = self.groups.get(photos)
        if g is None:
            g = self.groups[photos] = len(self.order)
            self.order.append(photos)
        self.group.append(g)
        self.start.append(len(self.coords))
        self.coords.extend(values)
        return _Mark(len(self.group) - 1)

    def _hook(self) -> Any:
        """The hook, as a closure over the arrays (it runs once per JSON object: millions of times)."""
        groups, order, group, start, coords = self.groups, self.order, self.group, self.start, self.coords
        extend, numbers = coords.extend, (float, int)

        def hook(pairs: list[tuple[str, Any]]) -> Any:
            if len(pairs) == 2:  # the common case, two photos, inline
                (k0, a), (k1, b) = pairs
                if (
                    type(a) is list
                    and type(b) is list
                    and len(a) == 2
                    and len(b) == 2
                    and type(a[0]) in numbers
                    and type(a[1]) in numbers
                    and type(b[0]) in numbers
                    and type(b[1]) in numbers
                    and k0 != k1
                ):
                    n = len(coords)
                    try:
                        extend(a)
                        extend(b)
                    except OverflowError:  # an integer beyond float: the library says so
                        del coords[n:]
                    else:
                        key = (k0, k1)
                        g = groups.get(key)
                        if g is None:
                            g = groups[key] = len(order)
                            order.append(key)
                        group.append(g)
                        start.append(n)
                        return _Mark(len(group) - 1)
            elif pairs and all(
                type(v) is list and len(v) == 2 and {type(v[0]), type(v[1])} <= {float, int} for _, v in pairs
            ):
                photos = tuple(k for k, _ in pairs)
                if len(set(photos)) == len(photos):
                    try:
                        return self.add(photos, [float(c) for _, v in pairs for c in v])
                    except OverflowError:
                        pass
            return self.other(pairs)

        return hook

    def other(self, pairs: list[tuple[str, Any]]) -> Any:
        """An object that is not an observation: the points block, or a dict (duplicate keys refused)."""
        if pairs and all(type(v) is _Mark for _, v in pairs):
            ids = [k for k, _ in pairs]
            _refuse_duplicates(ids)
            return _PointsBlock(ids, int(pairs[0][1]))
        d = dict(pairs)
        if len(d) != len(pairs):
            _refuse_duplicates([k for k, _ in pairs])
        return d

    def as_dict(self, mark: int) -> dict[str, list[float]]:
        photos = self.order[self.group[mark]]
        s = self.start[mark]
        return {p: list(self.coords[s + 2 * k : s + 2 * k + 2]) for k, p in enumerate(photos)}

    def restore(self, value: Any) -> Any:
        """``value`` with every mark and points block turned back into the parsed objects."""
        if type(value) is _Mark:
            return self.as_dict(value)
        if isinstance(value, _PointsBlock):
            return {pid: self.as_dict(value.first + k) for k, pid in enumerate(value.ids)}
        if isinstance(value, dict):
            return {k: self.restore(v) for k, v in value.items()}
        if isinstance(value, list):
            return [self.restore(v) for v in value]
        return value

    def observations(self, ids: list[str], first: int) -> Observations:
        n = len(ids)
        group = np.frombuffer(self.group, dtype=np.intc)[first : first + n] if n else np.zeros(0, dtype=np.intc)
        start = np.frombuffer(self.start, dtype=np.int64)[first : first + n] if n else np.zeros(0, dtype=np.int64)
        coords = np.frombuffer(self.coords, dtype=float) if len(self.coords) else np.zeros(0)
        return Observations(ids, list(self.order), group, start, coords)


def _refuse_duplicates(keys: list[str]) -> None:
    if len(set(keys)) != len(keys):
        raise _DuplicateKey("a key occurs twice in one object")  # load_project says which and where


def _document(path: Path) -> tuple[Any, _Collector] | None:
    """The parsed JSON of a regular file of sane size, its points collected; None if anything is unusual."""
    try:
        text = read_project_bytes(path).decode("utf-8")
        collector = _Collector()
        return json.loads(text, object_pairs_hook=collector.hook, parse_constant=float), collector
    except (
        ProjectFileError,
        ValueError,
        RecursionError,
        MemoryError,
    ):  # ValueError: not UTF-8, not JSON, a repeated key
        return None


def _fast(path: Path) -> tuple[Project, Observations] | None:
    """The project and its points when the file is clean and every point well-formed (else None)."""
    parsed = _document(path)
    if parsed is None:
        return None
    doc, collector = parsed
    if not isinstance(doc, dict) or not isinstance(doc.get("points"), _PointsBlock):
        return None
    block = doc["points"]
    rest = {k: collector.restore(v) for k, v in doc.items() if k != "points"}
    try:
        with warnings.catch_warnings(record=True) as notes:
            warnings.simplefilter("always")
            project = parse_project(rest)
    except (ProjectFileError, RecursionError):
        return None
    observations = collector.observations(block.ids, block.first)
    known = {*project.photos, *project.unoriented}
    used = [observations.groups[g] for g in np.unique(observations.group)]
    if not all(set(g) <= known for g in used) or not np.isfinite(observations.coords).all():
        return None
    if project.image_unit == "px" and not _to_photo_mm(project, observations):
        return None  # load_project says which observation cannot be used
    for note in notes:  # as load_project words them
        warnings.warn(f"{path}: {note.message}", note.category, stacklevel=3)
    return project, observations


def _to_photo_mm(project: Project, observations: Observations) -> bool:
    """Pixel observations [col, row] to ideal photo mm in place, photo by photo (False: one cannot be)."""
    coords = observations.coords.copy()
    for photo in {p for g in observations.groups for p in g}:
        points, cr = observations.on_photo(photo)
        if not points.size:
            continue
        try:
            x, y = pixels_to_photo(project, photo, cr[:, 0], cr[:, 1])
        except ProjectFileError:
            return False
        column = np.array([g.index(photo) if photo in g else -1 for g in observations.groups], dtype=np.int64)
        first = observations.start[points] + 2 * column[observations.group[points]]
        coords[first], coords[first + 1] = x, y
    observations.coords = coords
    return True


def read_project(path: str | os.PathLike) -> tuple[Project, Observations]:
    """Read a project file: :class:`photolib.Project` (its ``points`` left empty) and the :class:`Observations`.

    A file that is not clean (not a regular file, not JSON, a repeated key, a malformed point, ...)
    is read by :func:`photolib.load_project`, which says what is wrong.

    Raises
    ------
    ProjectFileError
        As :func:`photolib.load_project`.
    """
    path = Path(path)
    fast = _fast(path)
    if fast is None:
        project = load_project(path)
        fast = project, Observations.from_points(project.points)
        project.points = {}
    _check_text(path, fast[1].ids, [*fast[0].photos, *fast[0].unoriented])
    return fast


def _check_text(path: Path, *ids: list[str]) -> None:
    """Refuse an id that cannot be written out (a lone surrogate such as ``"\\ud800"`` in the JSON)."""
    for group in ids:
        try:
            "".join(group).encode("utf-8")
        except UnicodeEncodeError:
            bad = next(i for i in group if not _encodes(i))
            raise ProjectFileError(f"{path}: the id {shorten(bad)} is not valid Unicode text; rename it") from None


def _encodes(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True
