"""The exercise of notebook 07: one orthophoto cell followed from the grid into the photo.

Each answer (the cell centre X, Y; its DEM height Z; its photo coordinates x, y; its pixel
position row, col) is graded on its own, in that order: a wrong answer that follows correctly from
the student's own wrong earlier answers says so, and otherwise the typical mistakes of that step
are recomputed and recognised.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from photolib import DEM, Camera, Georeference, Photo, Sensor, collinearity, load_project
from photolib.plausibility import collect_notes

from ..datasets import data_path
from ..scene import scene_photo
from .feedback import (
    ItemizedReport,
    PointFeedback,
    answer_dict,
    fixed_tolerance,
    grade_number,
    same_status,
    wrong_feedback,
)
from .mistakes import RADIANS_HINT, as_radians_mistake, transposed_mistake
from .variants import ORTHO_CELL_LECTURE, ortho_cell_exercise

__all__ = ["ORTHO_CELL_EXERCISE", "check_exercise_ortho_cell"]

#: The lecture's exercise of notebook 07: one cell of the 5 m orthophoto grid of photo 2 (cell centre of
#: [0, 0] at (x_origin, y_origin), rows to the south); each student's grid and cell are their own
#: (:func:`~photolib.workbook.exercises.variants.ortho_cell_exercise`).
ORTHO_CELL_EXERCISE = ORTHO_CELL_LECTURE

_ORTHO_KEYS = ("X", "Y", "Z", "x", "y", "row", "col")
_UNIT = {"X": "m", "Y": "m", "Z": "m", "x": "mm", "y": "mm", "row": "px", "col": "px"}
_ORTHO_HINTS = {
    "corner": "that is the cell's upper-left corner: x_origin, y_origin is the centre of cell [0, 0], so the "
    "centre of [row, col] is X = x_origin + col x cell size, Y = y_origin - row x cell size",
    "swapped cell": "row and column are swapped: the column counts along X (east), the row along -Y (south)",
    "north": "rows count southwards: Y = y_origin - row x cell size",
    "mean": "that is the mean terrain height: an orthophoto takes each cell's own height from the DEM "
    "(differential rectification)",
    "nearest": "that is the height of the nearest DEM cell: interpolate bilinearly between the four "
    "surrounding cell centres (dem.height's default)",
    "bicubic": "that is the bicubic height: the orthophoto uses the DEM's bilinear surface (dem.height's default)",
    "plane": "those are the image coordinates of the cell on the mean-height plane: with the DEM height of the "
    "cell they move by the relief displacement",
    "radians": RADIANS_HINT,
    "transpose": "M and R = M^T are mixed up: collinearity (ground -> image) uses M",
    "principal point": "the principal point is missing: x = x0 - f ..., y = y0 - f ...",
    "f sign": "the sign of f is wrong: the collinearity equations are x = x0 - f (m11 dX + m12 dY + m13 dZ) / "
    "(m31 dX + m32 dY + m33 dZ) and y = y0 - f (m21 dX + m22 dY + m23 dZ) / (the same), with dX = X - X0, "
    "dY = Y - Y0, dZ = Z - Z0 and f > 0",
    "pp sign": "the principal point has the wrong sign: x - x0 = -f (...) / (...), so x = x0 - f (...) / (...) and "
    "y = y0 - f (...) / (...): x0, y0 are added to the projected point, not subtracted",
    "metres": "x, y are in metres: photo coordinates are in mm, so keep x0, y0 and f in mm in "
    "x = x0 - f (...) / (...) (or multiply by 1000)",
    "swapped xy": "x and y are swapped",
    "units": "a unit is off by a factor of 1000: image coordinates and f in mm, ground coordinates in m",
    "half pixel": "that is half a pixel off: pixel centres are at whole numbers, col = (x / p) + W/2 - 1/2, "
    "row = H/2 - (y / p) - 1/2 (photolib.sensor)",
    "half pixel sign": "the half pixel has the wrong sign: pixel centres are at whole numbers, so "
    "col = x / p + W/2 - 1/2 and row = H/2 - y / p - 1/2 (minus a half, not plus)",
    "whole pixel": "that is a whole pixel: the cell's position in the photo is fractional (the orthophoto "
    "resamples there), give it to 2 decimals",
    "y down": "rows run downwards while y runs upwards: row = H/2 - y/p - 1/2",
    "mm": "that is still in mm: divide by the pixel size (mm per pixel)",
    "swapped rc": "row and column are swapped: the column follows x, the row follows -y",
    "follows": "it follows from your {what}: fix {fix} first",
}


def _project(photo: Photo, ground: object) -> np.ndarray:
    """Collinearity as a student's formula gives it: no check that the point is in front of the camera."""
    with np.errstate(all="ignore"):
        return collinearity(photo, ground, check=False)


class _CellGrader:
    """The answers of the ortho-cell exercise against the reference values, graded entry by entry.

    ``given`` holds the answers that are numbers; ``out`` the entries decided so far (the correct,
    missing and invalid ones first, then the wrong ones stage by stage).
    """

    def __init__(self, answers: Mapping, ref: Mapping[str, float], tol: Mapping[str, float]) -> None:
        self.ref, self.tol = ref, tol
        self.given: dict[str, float] = {}
        self.out: dict[str, PointFeedback] = {}
        for k in _ORTHO_KEYS:
            v, done = grade_number(
                k,
                answers.get(k),
                ref[k],
                tol[k],
                invalid=f"{k} must be one finite number, {_UNIT[k]}",
                correct=f"correct (within {tol[k]:g} {_UNIT[k]})",
            )
            if v is not None:
                self.given[k] = v
            if done is not None:
                self.out[k] = done

    def open(self, *keys: str) -> list[str]:
        """Those of ``keys`` answered with a number that is not correct (still to be graded)."""
        return [k for k in keys if k in self.given and k not in self.out]

    def close(self, k: str, w: float | None) -> bool:
        """Whether answer k equals the value w (a variant) within its tolerance."""
        return w is not None and bool(np.isfinite(w)) and abs(self.given[k] - w) <= self.tol[k]

    def wrong(self, *keys: str) -> bool:
        """Whether any of ``keys`` was graded wrong."""
        return any(k in self.out and self.out[k].status == "wrong" for k in keys)

    def own(self, key: str) -> float:
        """The student's value of ``key`` where given, the reference's otherwise."""
        return self.given.get(key, self.ref[key])

    def fail(self, k: str, hint: str | None, fallback: str) -> None:
        """Grade answer k wrong, with the hint or else the fallback advice."""
        self.out[k] = wrong_feedback(k, abs(self.given[k] - self.ref[k]), _UNIT[k], hint, fallback)

    def first_hint(self, k: str, i: int, variants: list) -> str | None:
        """The hint of the first variant (key, values) whose component i answer k matches."""
        return next((_ORTHO_HINTS[n] for n, v in variants if self.close(k, v[i])), None)

    def report(self, title: str, labels: Mapping[str, str]) -> ItemizedReport:
        return ItemizedReport(title, [self.out[k] for k in _ORTHO_KEYS], labels)


def _grade_centre(g: _CellGrader, grid: Georeference, spec: Mapping) -> None:
    """X, Y: the cell centre; mistakes: the cell's corner, row and column swapped, rows counted northwards."""
    r, c = spec["cell"]
    cell = grid.cell_size
    xmin, _, _, ymax = grid.bounds
    variants = [
        ("corner", (xmin + c * cell, ymax - r * cell)),
        ("swapped cell", grid.xy_of(c, r)),
        ("north", (g.ref["X"], spec["y_origin"] + r * cell)),
    ]
    for k in g.open("X", "Y"):
        hint = g.first_hint(k, "XY".index(k), variants)
        g.fail(k, hint, "the cell centre is X = x_origin + col x cell, Y = y_origin - row x cell")


def _grade_height(g: _CellGrader, dem: DEM) -> None:
    """Z: the DEM's bilinear height at the cell centre (or at the student's own X, Y)."""
    if not g.open("Z"):
        return

    def dem_at(X: float, Y: float, method: str = "bilinear") -> float | None:
        h = dem.height(X, Y, method=method, outside="mask")
        return None if np.ma.is_masked(h) else float(h)

    X, Y = g.ref["X"], g.ref["Y"]
    hint = None
    if g.wrong("X", "Y") and g.close("Z", dem_at(g.own("X"), g.own("Y"))):
        hint = _ORTHO_HINTS["follows"].format(what="X, Y", fix="them")
    elif g.close("Z", dem.mean_height):
        hint = _ORTHO_HINTS["mean"]
    elif g.close("Z", dem_at(X, Y, "nearest")):
        hint = _ORTHO_HINTS["nearest"]
    elif g.close("Z", dem_at(X, Y, "bicubic")):
        hint = _ORTHO_HINTS["bicubic"]
    g.fail("Z", hint, "Z = the DEM's bilinear height at the cell centre")


def _grade_image(g: _CellGrader, ph: Photo, dem: DEM) -> None:
    """x, y: collinearity of the cell's ground point.

    Mistakes: radians, M^T, no principal point, the sign of f (x = x0 + f ...), the sign of the principal
    point (x = -x0 - f ...), the plane, f in m, x and y in m (x0, y0, f converted to m: x / 1000).
    """
    if not g.open("x", "y"):
        return
    ground = [g.ref["X"], g.ref["Y"], g.ref["Z"]]
    own_xy = _project(ph, [g.own("X"), g.own("Y"), g.own("Z")]) if g.wrong("X", "Y", "Z") else None
    cam = ph.camera
    eo = (ph.omega, ph.phi, ph.kappa, ph.X0, ph.Y0, ph.Z0)
    with collect_notes():  # f in metres on purpose (the mistake's variant): no PlausibilityWarning
        f_m = Photo(Camera(cam.x0, cam.y0, cam.f / 1000.0), *eo, unit="rad")
    no_pp = Photo(Camera(0.0, 0.0, cam.f), *eo, unit="rad")
    x, y = g.ref["x"], g.ref["y"]
    variants = [
        ("radians", _project(as_radians_mistake(ph), ground)),
        ("transpose", _project(transposed_mistake(ph), ground)),
        ("principal point", _project(no_pp, ground)),
        ("f sign", (2 * cam.x0 - x, 2 * cam.y0 - y)),  # x = x0 + f (...) / (...)
        ("pp sign", (x - 2 * cam.x0, y - 2 * cam.y0)),  # x = -x0 - f (...) / (...)
        ("plane", _project(ph, [ground[0], ground[1], dem.mean_height])),
        ("units", _project(f_m, ground)),
        # x, y in m (x0, y0, f all converted to m), rather than the pixel size in m: that one gives rows and
        # columns of tens of thousands of px, far outside the photo, which a student sees at once; x, y in m is silent
        ("metres", (x / 1000.0, y / 1000.0)),
    ]
    for k in g.open("x", "y"):
        i = "xy".index(k)
        hint = None
        if own_xy is not None and g.close(k, own_xy[i]):
            hint = _ORTHO_HINTS["follows"].format(what="X, Y, Z", fix="them")
        if hint is None:
            hint = g.first_hint(k, i, variants)
        if hint is None and g.close(k, g.ref["xy"[1 - i]]):
            hint = _ORTHO_HINTS["swapped xy"]
        g.fail(k, hint, "x, y = the collinearity equations of (X, Y, Z), in mm")


def _grade_pixel(g: _CellGrader, sensor: Sensor) -> None:
    """row, col: the sensor's pixel position; mistakes: half a pixel, row not flipped, still in mm, swapped."""
    if not g.open("row", "col"):
        return
    p = sensor.pixel_size
    H, W = sensor.shape
    x, y, prow, pcol = (g.ref[k] for k in ("x", "y", "row", "col"))
    own_rc = sensor.photo_to_pixel(g.own("x"), g.own("y")) if g.wrong("x", "y") else None
    variants = [
        ("half pixel", (prow + 0.5, pcol + 0.5)),
        ("half pixel", (prow - 0.5, pcol - 0.5)),
        ("half pixel sign", (prow + 1.0, pcol + 1.0)),
        ("half pixel sign", (prow - 1.0, pcol - 1.0)),
        ("y down", (H / 2 + y / p - 0.5, pcol)),
        ("mm", (prow * p, pcol * p)),
        ("mm", (-y, x)),
        ("mm", (H / 2 * p - y, W / 2 * p + x)),
    ]
    for k in g.open("row", "col"):
        i = ("row", "col").index(k)
        hint = None
        if own_rc is not None and g.close(k, own_rc[i]):
            hint = _ORTHO_HINTS["follows"].format(what="x, y", fix="them")
        if hint is None:
            hint = g.first_hint(k, i, variants)
        if hint is None and g.close(k, (prow, pcol)[1 - i]):
            hint = _ORTHO_HINTS["swapped rc"]
        if hint is None and np.isclose(g.own(k), round(g.own(k)), atol=1e-9):
            hint = _ORTHO_HINTS["whole pixel"]
        g.fail(k, hint, "row, col from x, y by the sensor (Sensor.photo_to_pixel)")


@fixed_tolerance
def check_exercise_ortho_cell(
    answers: dict | None,
    *,
    tolerance_ground: float = 0.01,
    tolerance_image: float = 0.001,
    tolerance_pixel: float = 0.01,
) -> ItemizedReport:
    """Self-check of notebook 07's exercise: one orthophoto cell followed to the photo.

    The task (the student's :func:`~photolib.workbook.exercises.variants.ortho_cell_exercise`, without an
    id :data:`ORTHO_CELL_EXERCISE`): on the 5 m orthophoto grid of photo "2" of ``data/scene.json``
    (centre of cell [0, 0] at (787.5, 2032.5) m, 403 x 420 cells), take the cell (row 250, col 150) and give its centre X, Y (m), its terrain height Z from the scene's DEM
    (bilinear, m), its photo coordinates x, y by the collinearity equations (mm) and its pixel
    position row, col in the photo (px, pixel centres at whole numbers, :mod:`photolib.sensor`).

    Each answer is compared with photolib (:meth:`~photolib.raster.Georeference.xy_of`,
    :meth:`~photolib.dem.DEM.height`, :func:`~photolib.collinearity.collinearity`,
    :meth:`~photolib.sensor.Sensor.photo_to_pixel`). A wrong answer that follows correctly from the
    student's own (wrong) earlier answers says so; otherwise the typical mistakes get a hint: the
    cell's corner instead of its centre, row and column swapped, rows counted northwards, the mean
    height or the nearest/bicubic DEM height, degrees as radians, M^T for M, no principal point,
    the wrong sign of f (x = x0 + f ...) or of the principal point (x = -x0 - f ...), the plane's
    image point, x and y swapped, f in m, x and y answered in m, half a pixel, row not flipped, mm
    not divided by the pixel size. The correct answer is never printed.

    Parameters
    ----------
    answers : dict
        Keys "X", "Y", "Z" (m), "x", "y" (mm), "row", "col" (px); missing keys are "not attempted".
    tolerance_ground, tolerance_image, tolerance_pixel : float
        Largest errors counted as correct: m, mm, px.

    Returns
    -------
    ItemizedReport

    Examples
    --------
    >>> check_exercise_ortho_cell(None)
    exercise: orthophoto cell (250, 150) of photo 2: not attempted yet
      X: not attempted
      Y: not attempted
      Z: not attempted
      x: not attempted
      y: not attempted
      row: not attempted
      col: not attempted
    """
    spec = ortho_cell_exercise()
    r, c = spec["cell"]
    title = f"exercise: orthophoto cell ({r}, {c}) of photo {spec['photo']}"
    labels = {k: k for k in _ORTHO_KEYS}
    answers = answer_dict(answers)
    if answers is None:
        msg = 'answers must be a dict {"X": ..., "Y": ..., ...}'
        return ItemizedReport(title, same_status(_ORTHO_KEYS, "invalid", msg), labels)
    ph, sensor, dem = scene_photo(spec["photo"], project=load_project(data_path(spec["project"])))
    grid = Georeference(spec["x_origin"], spec["y_origin"], spec["cell_size"], spec["shape"])
    X, Y = grid.xy_of(r, c)
    Z = float(np.asarray(dem.height(X, Y)))
    x, y = collinearity(ph, [X, Y, Z])
    prow, pcol = sensor.photo_to_pixel(x, y)
    ref = {"X": X, "Y": Y, "Z": Z, "x": x, "y": y, "row": prow, "col": pcol}
    tol = {k: {"m": tolerance_ground, "mm": tolerance_image, "px": tolerance_pixel}[_UNIT[k]] for k in _ORTHO_KEYS}
    g = _CellGrader(answers, ref, tol)
    _grade_centre(g, grid, spec)
    _grade_height(g, dem)
    _grade_image(g, ph, dem)
    _grade_pixel(g, sensor)
    return g.report(title, labels)
