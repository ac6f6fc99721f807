"""The typical mistakes the self-checks recognise, made on purpose.

A check recomputes the exercise from a deliberately wrong copy of a photo (degrees read as
radians, M^T in place of M) or compares an answer with the right one scaled by 1000, and when
the answer matches, prints the hint for that mistake.
"""

from __future__ import annotations

import copy

import numpy as np

from photolib import Photo

__all__ = ["RADIANS_HINT", "UNITS_HINT", "units_hint", "as_radians_mistake", "transposed_mistake"]

#: Hint for angles given in degrees but used as radians.
RADIANS_HINT = 'the angles are in degrees: convert them (np.radians, or unit="deg") before taking sines and cosines'

#: Hint for an answer off by a factor of 1000.
UNITS_HINT = "millimetres and metres are mixed: image coordinates, x0, y0 and f are in mm, ground coordinates in m"


def units_hint(answer: np.ndarray, reference: np.ndarray, tolerance: float) -> str | None:
    """:data:`UNITS_HINT` when the answer is the reference off by a factor of 1000 (mm for m or m for mm), else None.

    Examples
    --------
    >>> units_hint(np.array([1200.0, 1300.0, 150.0]), np.array([1.2, 1.3, 0.15]), 0.01) == UNITS_HINT
    True
    """
    if any(np.linalg.norm(answer * s - reference) <= tolerance for s in (1e-3, 1e3)):
        return UNITS_HINT
    return None


def as_radians_mistake(photo: Photo) -> Photo:
    """The photo with its angles (given in degrees) read as radians."""
    w, p, k = photo.angles_deg
    return Photo(photo.camera, w, p, k, photo.X0, photo.Y0, photo.Z0, unit="rad", name=photo.name)


def transposed_mistake(photo: Photo) -> Photo:
    """The photo with M^T in place of M (a deliberately wrong copy for recognising the mistake)."""
    wrong = copy.copy(photo)
    object.__setattr__(wrong, "M", np.ascontiguousarray(photo.M.T))
    return wrong
