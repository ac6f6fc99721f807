"""The one set of input validators used across photolib.

Each validator takes the value, the name the user knows it by (``name``) and, optionally, where it
came from (``what``: a photo, a camera, a project-file entry, ...), and returns the cleaned value or
raises ``error`` (:class:`~photolib.errors.InputError` unless told otherwise) with a message that
says which value was wrong, what was expected and what was given.

>>> finite_number("2.5", "f", what="camera 'cam'")
2.5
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

import math
from collections.abc import Sequence

import numpy as np

from .errors import InputError

__all__ = ["shorten", "finite_number", "positive_number", "positive_int", "choice", "epsg_code", "errors_mode"]

#: GeoTIFF's "user-defined" key value; EPSG codes are 1..32766.
USER_DEFINED = 32767


def shorten(value: object, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters with an ellipsis so that messages stay short."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _prefix(what: str | None) -> str:
    return f"{what}: " if what else ""


def _as_float(value: object, name: str, what: str | None, error: type[Exception], need: str) -> float:
    if isinstance(value, bool):
        raise error(f"{_prefix(what)}{name} must be {need}, got {value!r}")
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise error(f"{_prefix(what)}{name} must be {need}, got {shorten(value)}") from None


def finite_number(
    value: object, name: str, *, what: str | None = None, unit: str | None = None, error: type[Exception] = InputError
) -> float:
    """Return ``value`` as a finite float, or raise ``error`` naming ``name`` (and ``what``, ``unit``)."""
    need = "a finite number" + (f" ({unit})" if unit else "")
    v = _as_float(value, name, what, error, need)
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
) -> float:
    """Return ``value`` as a finite float > 0 (>= 0 with ``allow_zero``), or raise ``error``."""
    need = ("a non-negative" if allow_zero else "a positive") + " finite number" + (f" ({unit})" if unit else "")
    v = _as_float(value, name, what, error, need)
    if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
        raise error(f"{_prefix(what)}{name} must be {need}, got {value!r}")
    return v


def positive_int(
    value: object, name: str, *, what: str | None = None, unit: str | None = None, error: type[Exception] = InputError
) -> int:
    """Return ``value`` as an int >= 1 (a float must be whole), or raise ``error``."""
    need = "a positive whole number" + (f" of {unit}" if unit else "")
    v = _as_float(value, name, what, error, need)
    if not (math.isfinite(v) and v == int(v) and v >= 1):
        raise error(f"{_prefix(what)}{name} must be {need}, got {value!r}")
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
