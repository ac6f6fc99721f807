"""Digital sensors and scanned film: pixel <-> photo-coordinate conversion.

The collinearity equations work in photo coordinates (x, y) in millimetres, origin at
the fiducial centre, x to the right and y up.  An image file is an array of pixels
``image[row, col]``, row 0 at the top.  A :class:`Sensor` says how the two relate.

Nominal geometry (a digital frame camera, or a scan without fiducial measurements):
the fiducial centre is the centre of the image, pixels are square with side ``p`` mm,
and pixel (row r, column c) covers ``c <= u < c + 1``, ``r <= v < r + 1`` of the
continuous image plane (u right, v down, from the upper-left corner of the image), so
its centre is at u = c + 0.5, v = r + 0.5 and

    x = (c + 0.5 - W/2) p,        y = (H/2 - (r + 0.5)) p

for an image of W x H pixels.  Fractional ``(row, col)`` in this module are array
positions in that sense: whole numbers at pixel centres, the image's outer edge at
-0.5 and W - 0.5 (H - 0.5), which is what :func:`scipy.ndimage.map_coordinates`
expects.

The principal point (x0, y0) of the :class:`~photolib.orientation.Camera` is *not* the
image centre; it stays in the collinearity equations, so a sensor knows nothing of it.

Scanned film: the fiducial marks measured in the scan (pixels) and their calibrated
photo coordinates (mm) give an affine transformation with six parameters,
:func:`fiducial_transformation`, which then replaces the nominal one
(``Sensor(..., fiducials=...)``).

Examples
--------
>>> s = Sensor(width_px=400, height_px=300, pixel_size=0.5)
>>> s.pixel_to_photo(0, 0)            # centre of the upper-left pixel, mm
(-99.75, 74.75)
>>> s.photo_to_pixel(0.0, 0.0)        # the fiducial centre: between four pixels
(149.5, 199.5)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ._checks import coordinates, instance_of, json_number, number, positive_int, shorten
from .errors import ImageSizeError, InputError, ProjectFileError, SingularSystemError

__all__ = ["Sensor", "FiducialTransformation", "fiducial_transformation", "sensor_from_dict"]


@dataclass(frozen=True)
class FiducialTransformation:
    """Affine fiducial transformation from scan pixels to photo coordinates.

    ``x = a0 + a1 col + a2 row``, ``y = b0 + b1 col + b2 row`` with (row, col) the
    fractional pixel position of a point in the scan (pixel centres at whole numbers)
    and (x, y) in mm.

    Attributes
    ----------
    params : ndarray, shape (6,)
        (a0, a1, a2, b0, b1, b2); a0, b0 in mm, the others in mm/px.
    pixel : ndarray, shape (n, 2)
        Measured (row, col) of the fiducial marks, px.
    photo : ndarray, shape (n, 2)
        Calibrated (x, y) of the marks, mm.
    residuals : ndarray, shape (n, 2)
        Transformed minus calibrated coordinates, mm (zero for three marks).
    sigma0 : float
        sqrt(v^T v / (2n - 6)), mm; NaN for three marks (no redundancy).
    matrix : ndarray, shape (3, 3)
        (x, y, 1)^T = matrix @ (col, row, 1)^T.
    """

    params: np.ndarray
    pixel: np.ndarray = field(repr=False)
    photo: np.ndarray = field(repr=False)
    residuals: np.ndarray = field(repr=False)
    sigma0: float

    @property
    def matrix(self) -> np.ndarray:
        """(x, y, 1) = matrix @ (col, row, 1), shape (3, 3)."""
        a0, a1, a2, b0, b1, b2 = self.params
        return np.array([[a1, a2, a0], [b1, b2, b0], [0.0, 0.0, 1.0]])

    @property
    def scale(self) -> tuple[float, float]:
        """Pixel size along the scan's columns and rows, mm/px: (|(a1, b1)|, |(a2, b2)|)."""
        a0, a1, a2, b0, b1, b2 = self.params
        return float(np.hypot(a1, b1)), float(np.hypot(a2, b2))


def fiducial_transformation(pixel: npt.ArrayLike, photo: npt.ArrayLike) -> FiducialTransformation:
    """Affine fiducial transformation (6 parameters) by least squares from >= 3 fiducial marks.

    Parameters
    ----------
    pixel : array_like, shape (n, 2)
        Measured positions (row, col) of the marks in the scan, px (pixel centres at
        whole numbers, as everywhere in :mod:`photolib.sensor`).
    photo : array_like, shape (n, 2)
        Calibrated photo coordinates (x, y) of the same marks, mm (camera calibration
        certificate).

    Returns
    -------
    FiducialTransformation

    Raises
    ------
    InputError
        Fewer than three marks, mismatched shapes or non-finite values.
    SingularSystemError
        The marks are collinear (the normal matrix is singular).

    Examples
    --------
    >>> ft = fiducial_transformation([[0, 0], [0, 999], [999, 999], [999, 0]],
    ...                              [[-110.0, 110.0], [110.0, 110.0], [110.0, -110.0], [-110.0, -110.0]])
    >>> [round(float(v), 6) + 0.0 for v in ft.params]   # + 0.0 turns -0.0 into 0.0
    [-110.0, 0.22022, 0.0, 110.0, 0.0, -0.22022]
    >>> round(ft.sigma0, 9)
    0.0
    """
    px = coordinates(pixel, 2, "fiducial marks' pixel positions (row, col)", rows=True)
    ph = coordinates(photo, 2, "fiducial marks' photo coordinates (x, y)", rows=True)
    if ph.shape != px.shape:
        raise InputError(f"fiducial marks: pixel and photo must both have shape (n, 2); got {px.shape} and {ph.shape}")
    n = px.shape[0]
    if n < 3:
        raise InputError(f"the affine fiducial transformation has 6 parameters and needs at least 3 marks, got {n}")
    # One design matrix for x and y: [1, col, row].
    A = np.column_stack([np.ones(n), px[:, 1], px[:, 0]])
    N = A.T @ A
    if np.linalg.cond(N) > 1e12:
        raise SingularSystemError(
            "the fiducial marks are (nearly) collinear: measure at least three marks "
            "that span the frame (corners or side midpoints)"
        )
    coef = np.linalg.solve(N, A.T @ ph)  # columns: (a0, a1, a2), (b0, b1, b2)
    params = np.concatenate([coef[:, 0], coef[:, 1]])
    residuals = A @ coef - ph
    dof = 2 * n - 6
    sigma0 = float(np.sqrt((residuals**2).sum() / dof)) if dof > 0 else float("nan")
    return FiducialTransformation(params=params, pixel=px, photo=ph, residuals=residuals, sigma0=sigma0)


@dataclass(frozen=True)
class Sensor:
    """The pixel grid of a camera's images and its relation to photo coordinates.

    Parameters
    ----------
    width_px, height_px : int
        Image size W x H, pixels (columns x rows).
    pixel_size : float
        Side of a (square) pixel, mm.  With ``fiducials`` it is the nominal value
        used for the ground sample distance; the geometry comes from the marks.
    name : str, optional
        Label for messages (the camera id when read from a project file).
    fiducials : FiducialTransformation, optional
        Affine fiducial transformation of a scanned photo; replaces the nominal
        pixel -> photo conversion.

    Attributes
    ----------
    photo_from_pixel : ndarray, shape (3, 3)
        (x, y, 1)^T = photo_from_pixel @ (col, row, 1)^T, x, y in mm.
    pixel_from_photo : ndarray, shape (3, 3)
        Its inverse.

    Examples
    --------
    >>> s = Sensor(4, 2, 0.01)
    >>> s.photo_from_pixel
    array([[ 0.01 ,  0.   , -0.015],
           [ 0.   , -0.01 ,  0.005],
           [ 0.   ,  0.   ,  1.   ]])
    >>> s.frame_mm
    (0.04, 0.02)
    """

    width_px: int
    height_px: int
    pixel_size: float
    name: str = "sensor"
    fiducials: FiducialTransformation | None = None
    photo_from_pixel: np.ndarray = field(init=False, repr=False, compare=False)
    pixel_from_photo: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        what = f"sensor {self.name!r}"
        for key in ("width_px", "height_px"):
            object.__setattr__(self, key, positive_int(getattr(self, key), key, what=what, unit="pixels", text=False))
        p = number(self.pixel_size, "pixel_size", what=what, unit="mm", text=False)
        if not (np.isfinite(p) and p > 0):
            raise InputError(
                f"{what}: pixel_size must be a positive number of millimetres, got {shorten(self.pixel_size)}"
            )
        if p > 1.0:
            raise InputError(f"{what}: pixel_size {p} mm is implausibly large: give it in mm (e.g. 0.012 for 12 µm)")
        object.__setattr__(self, "pixel_size", p)
        if self.fiducials is not None:
            A = instance_of(self.fiducials, FiducialTransformation, "fiducials", what=what).matrix
        else:
            W, H = self.width_px, self.height_px
            # x = (c + 0.5 - W/2) p,  y = (H/2 - (r + 0.5)) p
            A = np.array([[p, 0.0, (0.5 - W / 2) * p], [0.0, -p, (H / 2 - 0.5) * p], [0.0, 0.0, 1.0]])
        Ainv = np.linalg.inv(A)
        A.setflags(write=False)
        Ainv.setflags(write=False)
        object.__setattr__(self, "photo_from_pixel", A)
        object.__setattr__(self, "pixel_from_photo", Ainv)

    # ------------------------------------------------------------------ conversions

    def pixel_to_photo(self, row: npt.ArrayLike, col: npt.ArrayLike) -> tuple:
        """Photo coordinates of (fractional) pixel positions.

        Parameters
        ----------
        row, col : array_like
            Array positions, px (pixel centres at whole numbers), broadcast together.
            float32 input stays float32.

        Returns
        -------
        x, y : ndarray or float
            Photo coordinates, mm (x right, y up, origin at the fiducial centre).

        Examples
        --------
        >>> Sensor(400, 400, 0.5).pixel_to_photo([0, 399], [0, 399])
        (array([-99.75,  99.75]), array([ 99.75, -99.75]))
        """
        return _apply(self.photo_from_pixel, col, row)

    def photo_to_pixel(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple:
        """Fractional pixel positions of photo coordinates (inverse of :meth:`pixel_to_photo`).

        Parameters
        ----------
        x, y : array_like
            Photo coordinates, mm, broadcast together.  float32 input stays float32.

        Returns
        -------
        row, col : ndarray or float
            Array positions, px (pixel centres at whole numbers; the image area is
            -0.5 <= row <= H - 0.5, -0.5 <= col <= W - 0.5).

        Examples
        --------
        >>> Sensor(400, 400, 0.5).photo_to_pixel(99.75, -99.75)
        (399.0, 399.0)
        """
        col, row = _apply(self.pixel_from_photo, x, y)
        return row, col

    # ------------------------------------------------------------------ geometry

    @property
    def shape(self) -> tuple[int, int]:
        """(height_px, width_px): the shape of a grey image from this sensor."""
        return (self.height_px, self.width_px)

    @property
    def frame_mm(self) -> tuple[float, float]:
        """Nominal frame size (width, height), mm."""
        return (self.width_px * self.pixel_size, self.height_px * self.pixel_size)

    @property
    def corners(self) -> np.ndarray:
        """Photo coordinates of the image's four outer corners, mm, shape (4, 2).

        Order: upper left, upper right, lower right, lower left (the corners of
        the pixel area, not pixel centres).
        """
        H, W = self.height_px, self.width_px
        row = np.array([-0.5, -0.5, H - 0.5, H - 0.5])
        col = np.array([-0.5, W - 0.5, W - 0.5, -0.5])
        return np.column_stack(self.pixel_to_photo(row, col))

    def edge_pixels(self, spacing: float = 16.0) -> np.ndarray:
        """Points along the image's outer edge, (row, col), px, shape (n, 2), corners included.

        Parameters
        ----------
        spacing : float
            Largest distance between neighbouring points, px.
        """
        H, W = self.height_px, self.width_px
        nc = int(np.ceil(W / spacing)) + 1
        nr = int(np.ceil(H / spacing)) + 1
        cols = np.linspace(-0.5, W - 0.5, nc)
        rows = np.linspace(-0.5, H - 0.5, nr)
        top = np.column_stack([np.full(nc, -0.5), cols])
        bottom = np.column_stack([np.full(nc, H - 0.5), cols])
        left = np.column_stack([rows, np.full(nr, -0.5)])
        right = np.column_stack([rows, np.full(nr, W - 0.5)])
        return np.concatenate([top, right, bottom[::-1], left[::-1]])

    def inside(self, row: npt.ArrayLike, col: npt.ArrayLike) -> np.ndarray:
        """True where a fractional pixel position lies inside the image area (edges included)."""
        row = np.asarray(row)
        col = np.asarray(col)
        return (row >= -0.5) & (row <= self.height_px - 0.5) & (col >= -0.5) & (col <= self.width_px - 0.5)

    def check_image(self, image: npt.ArrayLike, *, what: str = "the image") -> None:
        """Raise :class:`~photolib.errors.ImageSizeError` unless ``image`` has this sensor's size.

        Parameters
        ----------
        image : ndarray, shape (H, W) or (H, W, bands), or anything with a ``shape``
            E.g. a :class:`photolib.rasterfile.ImageHeader` (:func:`photolib.rasterfile.image_header`):
            the size of an image file from its header, checked before its pixels are decoded.
        what : str
            How to call the image in the message (e.g. its file name).

        Examples
        --------
        >>> Sensor(4, 3, 0.01, name="cam").check_image(np.zeros((4, 3)))  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        photolib.errors.ImageSizeError: the image is 3 x 4 px (width x height) but camera 'cam' has a 4 x 3 px sensor; ...
        """
        shape = np.shape(image)
        if len(shape) not in (2, 3):
            raise ImageSizeError(f"{what} must be a 2-D (grey) or 3-D (rows, cols, bands) array, got shape {shape}")
        if shape[:2] != self.shape:
            raise ImageSizeError(
                f"{what} is {shape[1]} x {shape[0]} px (width x height) but camera {self.name!r} has a "
                f"{self.width_px} x {self.height_px} px sensor; use the image taken with this camera or "
                f'correct the camera\'s "sensor" entry'
            )


def _apply(A: np.ndarray, a: npt.ArrayLike, b: npt.ArrayLike) -> tuple:
    """(A @ (a, b, 1))[:2] for broadcast arrays a, b; keeps float32 (matrix entries as Python floats)."""
    a = np.asarray(a) if not np.isscalar(a) else a
    b = np.asarray(b) if not np.isscalar(b) else b
    (p, q, r), (s, t, u) = A[0].tolist(), A[1].tolist()
    out1 = p * a + q * b + r
    out2 = s * a + t * b + u
    if np.ndim(out1) == 0 and np.ndim(out2) == 0:
        return float(out1), float(out2)
    return np.asarray(out1), np.asarray(out2)


def sensor_from_dict(doc: object, *, name: str = "sensor", where: str | None = None) -> Sensor:
    """Build a :class:`Sensor` from a project file's ``"sensor"`` entry.

    Parameters
    ----------
    doc : dict
        ``{"width_px": W, "height_px": H, "pixel_size": p}`` with p in mm, and
        optionally ``"fiducials": [{"row": r, "col": c, "x": x, "y": y}, ...]``
        (measured scan position in px, calibrated position in mm; at least three).
    name : str
        The camera id.
    where : str, optional
        Location in the file for messages, e.g. ``cameras["cam"].sensor``.

    Returns
    -------
    Sensor

    Raises
    ------
    ProjectFileError
        Naming the key that is missing or wrong. The values must be JSON numbers (finite, not
        strings such as ``"100"`` nor true/false), then valid for :class:`Sensor`.

    Examples
    --------
    >>> sensor_from_dict({"width_px": 400, "height_px": 400, "pixel_size": 0.5}, name="test")
    Sensor(width_px=400, height_px=400, pixel_size=0.5, name='test', fiducials=None)
    >>> sensor_from_dict({"width_px": "400", "height_px": 400, "pixel_size": 0.5}, name="test")
    Traceback (most recent call last):
    ...
    photolib.errors.ProjectFileError: sensor of camera 'test'.width_px: expected a number, got "400"
    """
    where = where or f"sensor of camera {name!r}"
    if not isinstance(doc, dict):
        raise ProjectFileError(
            f'{where}: expected an object {{"width_px": ..., "height_px": ..., '
            f'"pixel_size": mm}}, got {type(doc).__name__}'
        )
    for key in ("width_px", "height_px", "pixel_size"):
        if key not in doc:
            raise ProjectFileError(
                f"{where}: missing required key {key!r}" + (" (mm)" if key == "pixel_size" else " (pixels)")
            )
        json_number(doc[key], f"{where}.{key}", error=ProjectFileError)  # a JSON number, not a string such as "100"
    fid = None
    if "fiducials" in doc:
        marks = doc["fiducials"]
        if not isinstance(marks, list) or not all(isinstance(m, dict) for m in marks):
            raise ProjectFileError(f'{where}.fiducials: expected a list of {{"row", "col", "x", "y"}} objects')
        try:
            for i, m in enumerate(marks):
                for key in ("row", "col", "x", "y"):
                    if key not in m:
                        raise ProjectFileError(f"{where}.fiducials[{i}]: missing key {key!r}")
                    json_number(m[key], f"{where}.fiducials[{i}].{key}", error=ProjectFileError)
            fid = fiducial_transformation([[m["row"], m["col"]] for m in marks], [[m["x"], m["y"]] for m in marks])
        except (InputError, SingularSystemError) as e:
            if isinstance(e, ProjectFileError):
                raise
            raise ProjectFileError(f"{where}.fiducials: {e}") from None
    try:
        return Sensor(doc["width_px"], doc["height_px"], doc["pixel_size"], name=name, fiducials=fid)
    except InputError as e:
        raise ProjectFileError(f"{where}: {str(e).split(': ', 1)[-1]}") from None
