"""The one set of input validators used across photolib.

Each validator takes the value, the name the user knows it by (``name``) and, optionally, where it
came from (``what``: a photo, a camera, a project-file entry, ...), and returns the cleaned value or
raises ``error`` (:class:`~photolib.errors.InputError` unless told otherwise) with a message that
says which value was wrong, what was expected and what was given.

Numeric text (``"2.5"``) is a number by default: the command line's arguments arrive as text.
The objects of the orientation (:class:`~photolib.orientation.Camera`,
:class:`~photolib.orientation.Photo`, :class:`~photolib.sensor.Sensor`) pass ``text=False``: a
string there is a value read from a file and never converted, and is refused.

>>> finite_number("2.5", "f", what="camera 'cam'")
2.5
>>> finite_number("152", "f", what="camera 'cam'", unit="mm", text=False)
Traceback (most recent call last):
...
photolib.errors.InputError: camera 'cam': f must be a finite number (mm), got the text '152': pass a number (convert text when it is read, e.g. float(text))
>>> positive_number(0, "tol", unit="m")
Traceback (most recent call last):
...
photolib.errors.InputError: tol must be a positive finite number (m), got 0
>>> positive_int(True, "width_px", what="camera 'cam'")
Traceback (most recent call last):
...
photolib.errors.InputError: camera 'cam': width_px must be a positive whole number, got True
>>> choice("cubic", "method", ("nearest", "bilinear"))
Traceback (most recent call last):
...
photolib.errors.InputError: method must be one of 'nearest', 'bilinear'; got 'cubic'
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TypeVar

import numpy as np

from .errors import InputError

__all__ = [
    "shorten",
    "finite_number",
    "positive_number",
    "positive_int",
    "choice",
    "epsg_code",
    "errors_mode",
    "number",
    "json_number",
    "instance_of",
    "coordinates",
    "positive_numbers",
    "probability",
    "json_text",
    "file_path",
]

T = TypeVar("T")

#: GeoTIFF's "user-defined" key value; EPSG codes are 1..32766.
USER_DEFINED = 32767


def _plain(value: object) -> object:
    """NumPy scalars and arrays (also inside a tuple or list) as Python numbers and lists, for messages."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, list)) and any(isinstance(v, (np.generic, np.ndarray)) for v in value):
        return type(value)(_plain(v) for v in value)
    return value


def shorten(value: object, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters with an ellipsis so that messages stay short.

    NumPy numbers are shown as plain numbers (``1.5``, not ``np.float64(1.5)``).

    >>> shorten((np.float64(1.5), np.int32(2))), shorten("x" * 100, 10)
    ('(1.5, 2)', "'xxxxxx...")
    """
    text = repr(_plain(value))
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _prefix(what: str | None) -> str:
    return f"{what}: " if what else ""


def _as_float(
    value: object, name: str, what: str | None, error: type[Exception], need: str, text: bool = True
) -> float:
    if isinstance(value, bool):
        raise error(f"{_prefix(what)}{name} must be {need}, got {value!r}")
    if not text and isinstance(value, (str, bytes)):
        raise error(
            f"{_prefix(what)}{name} must be {need}, got the text {shorten(value)}: pass a number "
            "(convert text when it is read, e.g. float(text))"
        )
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise error(f"{_prefix(what)}{name} must be {need}, got {shorten(value)}") from None


def finite_number(
    value: object,
    name: str,
    *,
    what: str | None = None,
    unit: str | None = None,
    error: type[Exception] = InputError,
    text: bool = True,
) -> float:
    """Return ``value`` as a finite float, or raise ``error`` naming ``name`` (and ``what``, ``unit``).

    With ``text=False`` a string is refused (module docstring: where text is no number).
    """
    need = "a finite number" + (f" ({unit})" if unit else "")
    v = _as_float(value, name, what, error, need, text)
    if not math.isfinite(v):
        raise error(f"{_prefix(what)}{name} must be {need}, got {v}")
    return v


def positive_number(
    value: object,
    name: str,
    *,
    what: str | None = None,
    unit: str | None = None,
    allow_zero: bool = False,
    error: type[Exception] = InputError,
    text: bool = True,
) -> float:
    """Return ``value`` as a finite float > 0 (>= 0 with ``allow_zero``), or raise ``error``.

    With ``text=False`` a string is refused.
    """
    need = ("a non-negative" if allow_zero else "a positive") + " finite number" + (f" ({unit})" if unit else "")
    v = _as_float(value, name, what, error, need, text)
    if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
        raise error(f"{_prefix(what)}{name} must be {need}, got {shorten(value)}")
    return v


def positive_int(
    value: object,
    name: str,
    *,
    what: str | None = None,
    unit: str | None = None,
    error: type[Exception] = InputError,
    text: bool = True,
) -> int:
    """Return ``value`` as an int >= 1 (a float must be whole), or raise ``error``.

    With ``text=False`` a string is refused.
    """
    need = "a positive whole number" + (f" of {unit}" if unit else "")
    v = _as_float(value, name, what, error, need, text)
    if not (math.isfinite(v) and v == int(v) and v >= 1):
        raise error(f"{_prefix(what)}{name} must be {need}, got {shorten(value)}")
    return int(v)


def choice(value: object, name: str, choices: Sequence[str], *, error: type[Exception] = InputError) -> str:
    """Return ``value`` if it is one of ``choices`` (strings), or raise ``error`` listing them."""
    if not isinstance(value, str) or value not in choices:
        raise error(f"{name} must be one of {', '.join(map(repr, choices))}; got {shorten(value)}")
    return value


def errors_mode(value: object) -> str:
    """The ``errors=`` argument of the batch functions: ``'raise'`` or ``'flag'``."""
    return choice(value, "errors", ("raise", "flag"))


def epsg_code(value: object, name: str = "epsg", *, error: type[Exception] = InputError) -> int | None:
    """Return ``None`` or an EPSG code 1..32766 as an int, or raise ``error``."""
    if value is None:
        return None
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and 0 < value < USER_DEFINED:
        return int(value)
    raise error(f"{name} must be None or an EPSG code 1..32766, got {shorten(value)}")


# --------------------------------------------------------------------------- added for the core modules


def number(
    value: object,
    name: str,
    *,
    what: str | None = None,
    unit: str | None = None,
    error: type[Exception] = InputError,
    text: bool = True,
) -> float:
    """Return ``value`` as a float (NaN and infinity included), or raise ``error`` if it is not a number.

    The first stage of a check whose range test has a message of its own. With ``text=False`` a
    string is refused.

    >>> number("a", "pixel_size", unit="mm")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: pixel_size must be a number (mm), got 'a'
    """
    return _as_float(value, name, what, error, "a number" + (f" ({unit})" if unit else ""), text)


def json_number(value: object, where: str, *, error: type[Exception] = InputError) -> float:
    """Return a number of a parsed JSON document (a JSON number: not a string, not true/false) as a finite float.

    ``where`` is the value's place in the document, e.g. ``photos["1"].omega``; the message starts with it.

    >>> json_number("2", 'photos["1"].omega')
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: photos["1"].omega: expected a number, got "2"
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        text = json.dumps(value, default=repr)
        raise error(f"{where}: expected a number, got {text if len(text) <= 60 else text[:57] + '...'}")
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    if not math.isfinite(v):
        raise error(f"{where}: expected a finite number, got {shorten(value)}")
    return v


def instance_of(
    value: T, cls: type, name: str | None = None, *, what: str | None = None, error: type[Exception] = InputError
) -> T:
    """Return ``value`` if it is an instance of the photolib class ``cls``, or raise ``error``.

    >>> instance_of(3, InputError)
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: expected a photolib InputError, got int
    >>> instance_of(3, InputError, "camera", what="photo '1'")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: photo '1': camera must be a photolib InputError, got int
    """
    if not isinstance(value, cls):
        got = type(value).__name__
        kind = _CLASS_NAMES.get(cls.__name__, cls.__name__)
        if name is None:
            raise error(f"{_prefix(what)}expected a photolib {kind}, got {got}")
        raise error(f"{_prefix(what)}{name} must be a photolib {kind}, got {got}")
    return value


#: How a message names a class whose own name a user does not know (a protocol several classes satisfy).
_CLASS_NAMES = {"PixelGeometry": "Sensor or lens model (BrownConrady, ...)"}


def coordinates(
    value: object, width: int, name: str, *, rows: bool = False, error: type[Exception] = InputError
) -> np.ndarray:
    """Return ``value`` as a float array of finite coordinates, shape ``(..., width)``.

    With ``rows=True`` the shape must be ``(N, width)``; a single point of shape ``(width,)``
    becomes ``(1, width)``.

    >>> coordinates([1.0, 2.0], 2, "image coordinates", rows=True)
    array([[1., 2.]])
    >>> coordinates([[0.0, 0.0, 0.0]], 2, "image coordinates", rows=True)
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: image coordinates must have shape (N, 2) or (2,) for one point, got (1, 3)
    """
    shape = f"(N, {width})" if rows else f"(..., {width})"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be numeric, shape {shape}") from None
    given = arr.shape
    if rows and arr.ndim == 1:
        arr = arr[None]
    if (arr.ndim != 2 if rows else arr.ndim == 0) or arr.shape[-1] != width:
        single = f" or ({width},) for one point" if rows else ""
        raise error(f"{name} must have shape {shape}{single}, got {given}")
    finite = np.isfinite(arr).all(axis=-1)
    if not finite.all():
        bad = int(np.count_nonzero(~finite))
        raise error(f"{name} contains NaN or infinite values ({bad} point(s)); remove or fix them")
    return arr


def positive_numbers(
    value: object, name: str, *, unit: str | None = None, allow_zero: bool = False, error: type[Exception] = InputError
) -> np.ndarray:
    """Element-wise :func:`positive_number`: ``value`` (a number or an array) as a float ndarray.

    >>> positive_numbers([500.0, -1.0], "air base B", unit="m")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: air base B must be positive finite number(s) (m), got -1.0
    """
    need = ("non-negative" if allow_zero else "positive") + " finite number(s)" + (f" ({unit})" if unit else "")
    try:
        if isinstance(value, bool):
            raise TypeError
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be {need}, got {shorten(value)}") from None
    ok = np.isfinite(v) & ((v >= 0) if allow_zero else (v > 0))
    if not np.all(ok):
        raise error(f"{name} must be {need}, got {float(np.ravel(v[~ok])[0])!r}")
    return v


def probability(value: object, name: str = "probability", *, error: type[Exception] = InputError) -> float:
    """Return ``value`` as a float strictly between 0 and 1 (a probability, power or confidence level).

    >>> probability(1, "power")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: power must be a number strictly between 0 and 1, got 1
    """
    need = "a number strictly between 0 and 1"
    v = _as_float(value, name, None, error, need)
    if not 0.0 < v < 1.0:
        raise error(f"{name} must be {need}, got {shorten(value)}")
    return v


def json_text(value: object, limit: int = 60) -> str:
    """A value of a parsed JSON document as JSON text, cut to ``limit`` characters with an ellipsis (for messages).

    >>> json_text("cam")
    '"cam"'
    >>> json_text(list(range(100)), 20)
    '[0, 1, 2, 3, 4, 5...'
    """
    try:
        text = json.dumps(value, default=repr)
    except (RecursionError, ValueError):  # nested too deeply, or a circular structure built in Python
        return f"(a nested {type(value).__name__})"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def file_path(value: object, name: str = "path", *, error: type[Exception] = InputError) -> Path:
    """Return ``value`` (a ``str`` or :class:`os.PathLike` naming a file) as a :class:`pathlib.Path`, or raise ``error``.

    >>> file_path(None, "out")
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: out must be a file path (str or pathlib.Path), got NoneType
    """
    if isinstance(value, (str, os.PathLike)):
        try:
            return Path(value)
        except TypeError:  # an os.PathLike that gives bytes
            pass
    raise error(f"{name} must be a file path (str or pathlib.Path), got {type(value).__name__}")
