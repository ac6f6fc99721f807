"""Each student's own exercise data: variants of the lecture's data, seeded by the student's id.

The worked examples of the notebooks keep the lecture's data; the exercises draw theirs from
:func:`lecture5_exercise` (notebooks 02 and 03: both photos' exterior orientation moved by up to
1.5 deg and 40 m, points 1-8 moved by up to 40 m, their image coordinates projected, measured
with 2 micrometres of noise and rounded to 0.1 micrometre) and :func:`ortho_cell_exercise` (notebook 07:
the grid's origin shifted by up to half a cell, another cell). The check of an exercise computes its
references for the same variant, so the lesson's own variables (the DLT parameters of Example 1,
the iterations of Example 2, the orthophoto of the lesson) are not the student's answers, and one
student's numbers are not another's.

Whose variant: :func:`~photolib.workbook.exercises.students.student_id`; without an id, the
lecture's own data (self-study).

>>> a, b = lecture5_exercise("alice"), lecture5_exercise("bob")
>>> a.photos["1"].X0 != b.photos["1"].X0, lecture5_exercise(None).photos["1"].X0
(True, 1114.0)
"""

from __future__ import annotations

import copy
import json

import numpy as np

from photolib import Photo, Project, collinearity, collinearity_intersection
from photolib.io import parse_project

from ..datasets import data_path
from .students import student_id, variant_seed

__all__ = [
    "OWN",
    "ORTHO_CELL_LECTURE",
    "ROTATION_GROUND",
    "rotation_exercise",
    "lecture5_exercise",
    "lecture5_table",
    "exercise_points_xy",
    "ortho_cell_exercise",
]

#: The default of ``student``: the id in force (:func:`~photolib.workbook.exercises.students.student_id`).
OWN = "<own>"

#: The lecture's exercise of notebook 07 (the lesson's grid; a student's is shifted, :func:`ortho_cell_exercise`).
ORTHO_CELL_LECTURE = {
    "photo": "2",
    "project": "scene.json",
    "x_origin": 787.5,
    "y_origin": 2032.5,
    "cell_size": 5.0,
    "shape": (403, 420),
    "cell": (250, 150),
}


def _who(student: str | None) -> str | None:
    return student_id() if student == OWN else student


def lecture5_exercise(student: str | None = OWN) -> Project:
    """The data of exercises 5.1, 5.1a, 5.2, 5.2a and 5.2b for ``student`` (the lecture's own data for None).

    Parameters
    ----------
    student : str or None
        Default: the student in force (:func:`~photolib.workbook.exercises.students.student_id`).

    Returns
    -------
    Project
        Photos "1" and "2" (the lecture's camera) and points "1" ... "8" measured in both (mm).
    """
    raw = json.loads(data_path("lecture5.json").read_text(encoding="utf-8"))
    seed = variant_seed(_who(student), "lecture5")
    if seed is None:
        return parse_project(raw)
    rng = np.random.default_rng(seed)
    lecture = parse_project(raw)
    ids = sorted(lecture.points)
    xy = np.array([[lecture.points[p]["1"], lecture.points[p]["2"]] for p in ids])
    ground = collinearity_intersection([lecture.photos["1"], lecture.photos["2"]], xy).ground
    doc = copy.deepcopy(raw)
    doc["title"] = f"Lecture 5, exercise 5: the data of student {_who(student)}"
    doc.pop("note", None)
    for pid in ("1", "2"):
        p = doc["photos"][pid]
        for k in ("omega", "phi", "kappa"):
            p[k] = round(p[k] + rng.uniform(-1.5, 1.5), 2)
        for k, span in (("X0", 40.0), ("Y0", 40.0), ("Z0", 50.0)):
            p[k] = round(p[k] + rng.uniform(-span, span), 1)
    moved = parse_project(doc)
    ground = ground + rng.uniform([-40, -40, -15], [40, 40, 15], size=ground.shape)
    for k, pid in enumerate(ids):
        for ph in ("1", "2"):
            x, y = np.asarray(collinearity(moved.photos[ph], ground[k]), dtype=float) + rng.normal(0, 0.002, 2)
            doc["points"][pid][ph] = [round(float(x), 4), round(float(y), 4)]
    return parse_project(doc)


def exercise_points_xy(project: Project, points: tuple[str, ...]) -> np.ndarray:
    """The image coordinates (N, 2 photos, 2) of ``points`` in photos "1" and "2", mm."""
    return np.array([[project.points[p]["1"], project.points[p]["2"]] for p in points], dtype=float)


def lecture5_table(project: Project) -> str:
    """The exercise data as the task prints them: both photos' orientation, then each point's x', y', x'', y''."""
    who = student_id()
    lines = [f"the exercise data of student {who}" if who else "the lecture's exercise data (no student id)"]
    lines.append("photo   omega    phi  kappa (deg)      X0       Y0       Z0 (m)")
    for pid in ("1", "2"):
        ph = project.photos[pid]
        w, p, k = ph.angles_deg
        lines.append(f"{pid:>5} {w:7.2f} {p:6.2f} {k:6.2f}       {ph.X0:8.1f} {ph.Y0:8.1f} {ph.Z0:8.1f}")
    c = project.photos["1"].camera
    lines.append(f"camera: x0 = {c.x0:g} mm, y0 = {c.y0:g} mm, f = {c.f:g} mm")
    lines.append("point       x' (mm)    y' (mm)    x'' (mm)   y'' (mm)")
    for pid in sorted(project.points):
        (x1, y1), (x2, y2) = project.points[pid]["1"], project.points[pid]["2"]
        lines.append(f"{pid:>5}  {x1:11.4f} {y1:10.4f} {x2:11.4f} {y2:10.4f}")
    return "\n".join(lines)


#: The lecture's ground point of notebook 01's exercise, m.
ROTATION_GROUND = (1500.0, 1300.0, 180.0)


def rotation_exercise(student: str | None = OWN) -> tuple:
    """The photo and the ground point of notebook 01's exercise for ``student`` (photo 1 of
    :func:`lecture5_exercise`, and a point moved by up to 60 m from :data:`ROTATION_GROUND`).

    Returns
    -------
    photo : Photo
    ground : tuple of float
        (X, Y, Z), m.
    """
    who = _who(student)
    photo = lecture5_exercise(who).photos["1"]
    seed = variant_seed(who, "rotation")
    if seed is None:
        return photo, ROTATION_GROUND
    rng = np.random.default_rng(seed)
    moved = np.array(ROTATION_GROUND) + rng.uniform([-60, -60, -20], [60, 60, 20])
    return photo, tuple(round(float(v), 1) for v in moved)


def ortho_cell_exercise(student: str | None = OWN) -> dict:
    """The grid and the cell of notebook 07's exercise for ``student`` (the lecture's for None).

    Returns
    -------
    dict
        ``photo``, ``project``, ``x_origin``, ``y_origin`` (m, the centre of cell [0, 0]), ``cell_size`` (m),
        ``shape`` (rows, cols) and ``cell`` (row, col), as :data:`ORTHO_CELL_LECTURE`.
    """
    spec = dict(ORTHO_CELL_LECTURE)
    seed = variant_seed(_who(student), "ortho-cell")
    if seed is None:
        return spec
    rng = np.random.default_rng(seed)
    half = spec["cell_size"] / 2
    spec["x_origin"] = round(spec["x_origin"] + rng.uniform(-half, half), 2)
    spec["y_origin"] = round(spec["y_origin"] + rng.uniform(-half, half), 2)
    spec["cell"] = (int(rng.integers(60, 340)), int(rng.integers(60, 360)))
    return spec


def scene_exercise_photo(photo_id: str = "2", student: str | None = OWN) -> Photo:
    """A photo of ``data/scene.json`` as an exercise of notebook 06 uses it: for a student turned by up to
    1.5 deg and moved by up to 25 m (60 m in height: the GSD differs) (their own), without an id the scene's own."""
    from ..scene import scene_photo

    photo = scene_photo(photo_id)[0]
    seed = variant_seed(_who(student), f"scene-photo-{photo_id}")
    if seed is None:
        return photo
    rng = np.random.default_rng(seed)
    w, p, k = (round(float(v), 2) for v in np.array(photo.angles_deg) + rng.uniform(-1.5, 1.5, 3))
    X0, Y0, Z0 = (round(float(v), 1) for v in np.array(photo.centre) + rng.uniform([-25, -25, -60], [25, 25, 60]))
    return Photo(photo.camera, w, p, k, X0, Y0, Z0, unit="deg", name=photo.name)


#: The lecture's exercise of notebook 06, section 8 (a student's pixel is their own).
IMAGE_RECTIFICATION_LECTURE = {
    "photo": "2",
    "project": "scene.json",
    "pixel": (103, 320),
    "x_origin": -120.75,
    "y_origin": 120.25,
    "pixel_size": 0.5,
}


def image_rectification_exercise(student: str | None = OWN) -> dict:
    """The vertical photo's pixel of notebook 06's second exercise for ``student`` (the lecture's for None)."""
    spec = dict(IMAGE_RECTIFICATION_LECTURE)
    seed = variant_seed(_who(student), "image-rectification")
    if seed is not None:
        rng = np.random.default_rng(seed)
        spec["pixel"] = (int(rng.integers(60, 340)), int(rng.integers(60, 340)))
    return spec


#: The lecture's exercise of notebook 09: feature A of photos 0182 and 0184 (a student's feature is a tie of their own).
REAL_PHOTOS_LECTURE = {
    "project": "ngi.json",
    "dem": "ngi/dem.tif",
    "feature": "A",
    "pixel": {"0182": (639.495, 519.279), "0184": (627.996, 100.518)},
}


def real_photos_exercise(student: str | None = OWN) -> dict:
    """The feature of notebook 09's exercise for ``student``: one of the tie points that photos 0182 and 0184
    share (``data/ngi_ties.json``), drawn for the student and measured again in 0184; without an id, the
    lecture's feature A."""
    spec = copy.deepcopy(REAL_PHOTOS_LECTURE)
    seed = variant_seed(_who(student), "real-photos")
    if seed is None:
        return spec
    tracks = json.loads(data_path("ngi_ties.json").read_text(encoding="utf-8"))["tracks"]
    shared = sorted(k for k, v in tracks.items() if "0182" in v and "0184" in v)
    rng = np.random.default_rng(seed)
    tie = shared[int(rng.integers(len(shared)))]
    # the student's own measurement of it in 0184: 0.5-1.5 px from the matcher's, so that the lesson's
    # intersection of the tie points (notebook 09, section 4) is not this answer
    angle, step = rng.uniform(0, 2 * np.pi), rng.uniform(0.5, 1.5)
    row, col = np.array(tracks[tie]["0184"]) + step * np.array([np.sin(angle), np.cos(angle)])
    spec["feature"] = tie
    spec["pixel"] = {"0182": tuple(float(v) for v in tracks[tie]["0182"]), "0184": (round(row, 3), round(col, 3))}
    return spec
