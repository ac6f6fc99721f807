"""Plausibility of units: the one place where photolib decides that a number looks like the wrong unit.

photolib takes focal lengths and image coordinates in millimetres, ground coordinates and heights in
metres, and angles in the unit the caller declares.  A number can be valid (finite, positive) and
still be in another unit; the rules here catch the usual mix-ups, and every part of photolib that
reads such a number (:class:`~photolib.orientation.Camera`, the project files of :mod:`photolib.io`,
the DEM readers, the control-point fitters, the command line) uses them:

- focal length f below :data:`MIN_FOCAL_MM` (1 mm): a :class:`~photolib.errors.PlausibilityWarning`,
  it looks like metres (0.152 for 152 mm); drone lenses (3-9 mm) and metric cameras never warn;
- an angle declared as radians with magnitude over :data:`RAD_ANGLE_LIMIT` (2 pi): an error, no
  angle needs more than a full turn, so it is degrees;
- omega or phi declared as radians with magnitude over :data:`RAD_TILT_LIMIT` (0.5 rad, about
  29 deg): a PlausibilityWarning, a tilt that large is what degrees such as 2 or 3 look like;
- a terrain height with magnitude over :data:`MAX_ABS_HEIGHT` (1e6 m): an error naming the cell (a
  no-data value not declared, a damaged file, heights in millimetres);
- a control point's ground coordinate over :data:`MAX_ABS_GROUND` (1e8 m) or image coordinate over
  :data:`MAX_ABS_IMAGE` (1e6 mm): an error naming the point.

Warnings go through :func:`note`: a :class:`~photolib.errors.PlausibilityWarning`, or, inside
:func:`collect_notes` (e.g. while a project file is parsed), a list that the caller issues with
its own context (the file name) or prints (the command line).

Examples
--------
>>> with collect_notes() as notes:
...     _ = focal_length(0.152, what="camera 'cam'")
>>> print(notes[0])
camera 'cam': focal length f = 0.152 mm is below 1 mm: is it in metres? Give f in millimetres (152 mm)
>>> radian_angles({"omega": 2.0, "phi": 0.01, "kappa": 100.0}, "photo '1'")
Traceback (most recent call last):
...
photolib.errors.InputError: photo '1'.kappa: 100 is more than a full turn (2 pi) in radians, as unit="rad" says the angles are; if they are degrees, pass unit="deg"
"""

from __future__ import annotations

import contextvars
import math
import warnings
from collections.abc import Iterator, Mapping
from contextlib import contextmanager

import numpy as np
import numpy.typing as npt

from .errors import InputError, PlausibilityWarning

__all__ = [
    "MIN_FOCAL_MM",
    "RAD_ANGLE_LIMIT",
    "RAD_TILT_LIMIT",
    "MAX_ABS_HEIGHT",
    "MAX_ABS_GROUND",
    "MAX_ABS_IMAGE",
    "note",
    "collect_notes",
    "focal_length",
    "focal_length_note",
    "radian_angles",
    "implausible_height",
    "check_heights",
    "check_coordinate_range",
]

#: A focal length below this (mm) gives a PlausibilityWarning: metres taken for millimetres.
MIN_FOCAL_MM = 1.0

#: An angle declared as radians with a larger magnitude (rad) is refused as degrees.
RAD_ANGLE_LIMIT = 2 * math.pi

#: omega or phi declared as radians with a larger magnitude (rad) gives a PlausibilityWarning.
RAD_TILT_LIMIT = 0.5

#: No terrain height is this far from the datum (m): Mount Everest is 8.8 km, the Mariana Trench -11 km.
#: A larger one is a damaged file, an undeclared no-data value (-3.4e38 in float32 files) or millimetres.
#: (The bound the DEM readers used before it moved here; heights converted from a file's unit, e.g.
#: kilometres, are checked after the conversion.)
MAX_ABS_HEIGHT = 1e6

#: No ground coordinate of a control point is this large (m): UTM northings stay below 1e7 m.
MAX_ABS_GROUND = 1e8

#: No image coordinate is this far from the principal point (mm), nor a pixel position in pixels.
MAX_ABS_IMAGE = 1e6

_notes: contextvars.ContextVar[list[str] | None] = contextvars.ContextVar("photolib_plausibility_notes", default=None)


def note(message: str, *, stacklevel: int = 2) -> None:
    """Report an input that can be used but looks like the wrong unit.

    A :class:`~photolib.errors.PlausibilityWarning` (``stacklevel`` as for :func:`warnings.warn`
    called where :func:`note` is called), or appended to the list of the innermost
    :func:`collect_notes` of this thread (context).
    """
    collected = _notes.get()
    if collected is None:
        warnings.warn(message, PlausibilityWarning, stacklevel=stacklevel + 1)
    else:
        collected.append(message)


@contextmanager
def collect_notes() -> Iterator[list[str]]:
    """Collect the :func:`note` messages of the block (this thread only) instead of warning.

    Yields the list they are appended to; the caller issues them with its own context (a project
    file's name) or prints them (the command line).
    """
    collected: list[str] = []
    token = _notes.set(collected)
    try:
        yield collected
    finally:
        _notes.reset(token)


def _prefix(what: str | None) -> str:
    return f"{what}: " if what else ""


def focal_length_note(f: float, *, what: str | None = None) -> str | None:
    """The message for a focal length ``f`` (mm) below :data:`MIN_FOCAL_MM`, or None if it is plausible.

    >>> focal_length_note(4.5) is None    # a drone lens
    True
    """
    if f >= MIN_FOCAL_MM:
        return None
    return (
        f"{_prefix(what)}focal length f = {f:g} mm is below {MIN_FOCAL_MM:g} mm: is it in metres? "
        f"Give f in millimetres ({f * 1000:g} mm)"
    )


def focal_length(f: float, *, what: str | None = None, stacklevel: int = 2) -> float:
    """Return ``f`` (mm, finite and positive); :func:`note` it when it is below :data:`MIN_FOCAL_MM`."""
    message = focal_length_note(f, what=what)
    if message is not None:
        note(message, stacklevel=stacklevel + 1)
    return f


def radian_angles(
    angles: Mapping[str, float],
    where: str,
    *,
    declared: str = 'as unit="rad" says the angles are',
    fix: str = 'pass unit="deg"',
    tilt_fix: str | None = None,
    error: type[Exception] = InputError,
    stacklevel: int = 2,
) -> None:
    """The rules for angles declared as radians: refuse more than a full turn, note a large tilt.

    Parameters
    ----------
    angles : mapping of str -> float
        ``{"omega": ..., "phi": ..., "kappa": ...}`` in radians as declared (any of the three).
    where : str
        Where they come from, e.g. ``photos["1"]``; an angle is named ``where.key``.
    declared : str
        How the unit was declared, for the message (a project file: ``("units": {"angles": "rad"})``).
    fix : str
        What to do if they are degrees (a project file: ``set "angles": "deg"``).
    tilt_fix : str, optional
        The same for the note about a large tilt (default ``fix``).
    error : type
        The error class of a full turn.

    Raises
    ------
    error
        An angle with magnitude over :data:`RAD_ANGLE_LIMIT` (2 pi).

    Warns
    -----
    PlausibilityWarning
        omega or phi with magnitude over :data:`RAD_TILT_LIMIT` (through :func:`note`).
    """
    for key, value in angles.items():
        if abs(value) > RAD_ANGLE_LIMIT:
            raise error(
                f"{where}.{key}: {value:g} is more than a full turn (2 pi) in radians, {declared}; "
                f"if they are degrees, {fix}"
            )
    tilted = [
        f"{key} = {angles[key]:g} rad ({math.degrees(angles[key]):.0f} deg)"
        for key in ("omega", "phi")
        if key in angles and abs(angles[key]) > RAD_TILT_LIMIT
    ]
    if tilted:
        note(
            f"{where}: {' and '.join(tilted)}: a tilt this large is unusual for an aerial photo; "
            f"if the angles are degrees, {fix if tilt_fix is None else tilt_fix}",
            stacklevel=stacklevel + 1,
        )


def implausible_height(heights: npt.ArrayLike, *, ignore: float | None = None) -> tuple[tuple[int, ...], float] | None:
    """The first height (index, value) with magnitude over :data:`MAX_ABS_HEIGHT`, or None.

    NaN (no data) and ``ignore`` (a no-data value) are not heights.

    >>> implausible_height([[10.0, 1e308], [np.nan, -9999.0]])
    ((0, 1), 1e+308)
    """
    h = np.asarray(heights, dtype=float)
    with np.errstate(invalid="ignore"):
        far = np.abs(h) > MAX_ABS_HEIGHT
        if ignore is not None:
            far &= h != ignore
    if not far.any():
        return None
    index = tuple(int(i) for i in np.unravel_index(int(np.argmax(far)), h.shape))
    return index, float(h[index])


def check_heights(heights: npt.ArrayLike, what: str, *, error: type[Exception] = InputError, hint: str = "") -> None:
    """Refuse a grid of heights (m) with a magnitude over :data:`MAX_ABS_HEIGHT`, naming the first such cell.

    >>> check_heights([[1.0, 2.0], [3.0, -1e7]], "DEM heights")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: DEM heights: -1e+07 m at row 1, column 1 is not a terrain height (|Z| <= 1e+06 m expected)
    """
    found = implausible_height(heights)
    if found is None:
        return
    index, value = found
    at = f" at row {index[0]}, column {index[1]}" if len(index) == 2 else (f" at index {index}" if index else "")
    raise error(
        f"{what}: {value:g} m{at} is not a terrain height (|Z| <= {MAX_ABS_HEIGHT:g} m expected)"
        + (f"; {hint}" if hint else "")
    )


def check_coordinate_range(
    points: np.ndarray,
    limit: float,
    name: str,
    unit: str,
    *,
    ids: list[str] | None = None,
    error: type[Exception] = InputError,
    hint: str = "check the value and its unit",
) -> None:
    """Refuse finite coordinates (shape (N, k)) with a magnitude over ``limit``, naming the first point.

    The point is named by its id (``ids``) or its number (1, 2, ...), unless there is only one.

    Such numbers are finite but no coordinate (1e308, a mistyped exponent, a no-data value); the
    geometry computed from them would overflow and be reported as collinear or singular.

    >>> check_coordinate_range(np.array([[0.0, 0.0, 0.0], [1e308, 2.0, 3.0]]), MAX_ABS_GROUND,
    ...                        "ground coordinates", "m", ids=["a", "b"])
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: ground coordinates of point 'b': 1e+308 m is not a plausible coordinate (magnitude <= 1e+08 m expected); check the value and its unit
    """
    far = np.abs(points) > limit
    if not far.any():
        return
    row, col = (int(i) for i in np.unravel_index(int(np.argmax(far)), far.shape))
    who = f" of point {ids[row]!r}" if ids is not None else (f" of point {row + 1}" if len(points) > 1 else "")
    raise error(
        f"{name}{who}: {float(points[row, col]):g} {unit} is not a plausible coordinate "
        f"(magnitude <= {limit:g} {unit} expected); {hint}"
    )
