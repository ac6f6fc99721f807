"""Exception classes of photolib.

Every error that photolib raises on purpose derives from :class:`PhotolibError`,
so that a program (or the command line) can tell a problem with the input or the
geometry apart from a bug.  Each class names one kind of problem; the message says
what was wrong and how to fix it.
"""

__all__ = [
    "PhotolibError",
    "InputError",
    "ProjectFileError",
    "GeometryError",
    "ParallelRaysError",
    "BehindCameraError",
    "ZeroParallaxError",
    "SingularSystemError",
    "ConvergenceError",
    "DistortionFoldError",
    "DemError",
    "OutsideDemError",
    "DemFileNotFoundError",
    "RasterFormatError",
    "CriticalConfigurationError",
    "InsufficientControlError",
    "ImageSizeError",
    "ImageFileError",
    "MemoryBudgetError",
    "PlausibilityWarning",
]


class PhotolibError(Exception):
    """Base class of all errors raised by photolib."""


class InputError(PhotolibError, ValueError):
    """An argument has the wrong shape, type, unit or value (NaN, zero focal length, ...)."""


class ProjectFileError(InputError):
    """A project file cannot be used: not JSON, a missing or non-numeric field, an unknown id."""


class GeometryError(PhotolibError):
    """The geometry of the problem does not allow a (unique) solution."""


class ParallelRaysError(GeometryError):
    """The image rays of a point are (nearly) parallel: the intersection angle is too small."""


class BehindCameraError(GeometryError):
    """A ground point lies behind (or in the plane of) a camera's perspective centre."""


class ZeroParallaxError(GeometryError):
    """The x-parallax is (nearly) zero, so the parallax equation cannot give a height."""


class SingularSystemError(GeometryError):
    """The normal matrix of a least-squares problem is singular or numerically singular."""


class ConvergenceError(PhotolibError):
    """An iteration did not converge within its iteration limit (or oscillates)."""


class DistortionFoldError(ConvergenceError, GeometryError):
    """A distorted image point lies beyond the radius where the lens-distortion model folds back.

    Beyond that radius (where the distorted radius stops growing with the ideal one) a point has no
    unique undistorted position, so the inverse (undistortion) cannot converge to the right one.
    """


class DemError(PhotolibError):
    """A digital elevation model cannot be used (bad grid, bad georeference, no data)."""


class OutsideDemError(DemError):
    """A point or ray lies outside the DEM's extent or in a no-data hole."""


class DemFileNotFoundError(DemError, FileNotFoundError):
    """A DEM file does not exist (both a :class:`DemError` and a :class:`FileNotFoundError`)."""


class RasterFormatError(DemError, InputError):
    """A raster or grid file (ESRI ASCII grid, GeoTIFF, image) is malformed or unsupported."""


class CriticalConfigurationError(GeometryError):
    """The control points lie in a critical configuration (collinear, coplanar for the DLT, ...)."""


class InsufficientControlError(InputError):
    """Fewer control points than the method needs (3 for resection, 4 for a homography, 6 for the DLT)."""


class ImageSizeError(InputError):
    """An image's size in pixels differs from the sensor of the camera that is said to have taken it."""


class ImageFileError(InputError):
    """An image file is missing, cannot be decoded, or has an unsupported layout (bands, sample type)."""


class MemoryBudgetError(InputError):
    """A result would need more memory than allowed; the message gives the estimate and how to reduce it."""


class PlausibilityWarning(UserWarning):
    """The input can be used but looks like nonsense (e.g. angles said to be radians that look like degrees)."""
