"""Local frames on the WGS 84 ellipsoid and the exact move of an orientation into a projected CRS.

Structure-from-motion tools and drones give positions and attitudes in a *local* frame: OpenSfM's
topocentric east-north-up frame at its ``reference_lla``, a drone's north-east-down frame at each
photo.  A photogrammetric project lives in a *projected* CRS (UTM, a transverse Mercator) with the
ellipsoidal height as Z.  The two differ by more than a shift: the projected grid's north is turned
against true north by the meridian convergence (0.86 degrees in the OpenDroneMap example), its scale
is not 1, and a topocentric frame's "up" tilts away from the local vertical with the distance from
its origin.  Ignoring that turns every photo by the convergence.

:func:`reproject_orientation` moves photos exactly: each centre is transformed (through geocentric
coordinates, :class:`LocalFrame` and pyproj), and each rotation by the rotation part of the map's
Jacobian at that centre (its polar factor: the projection is conformal, so what is left is the
scale), found by central differences over :data:`JACOBIAN_STEP` m, accurate to about 1e-10 rad.
M' = M U^T with U the rotation from the source frame's axes to the CRS's grid axes at the centre.

pyproj is imported only inside the functions that need it (``import photolib`` stays light).

Examples
--------
>>> frame = LocalFrame(24.680944366323203, 120.9505624780138, 0.0)      # OpenDroneMap's reference_lla
>>> to_utm = frame.to_crs(crs_object("EPSG:32651"))
>>> [round(float(v), 4) + 0.0 for v in to_utm(np.zeros((1, 3)))[0]]    # its origin: whole metres of UTM
[292632.0, 2731169.0, 0.0]
>>> centres, M = reproject_orientation(to_utm, np.array([[100.0, 50.0, 180.0]]), np.eye(3)[None])
>>> from photolib.rotation import angles_from_matrix
>>> omega, phi, kappa = angles_from_matrix(M[0], "deg")                # the grid is turned by the convergence
>>> round(float(kappa), 4)
-0.8561
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import InputError

__all__ = [
    "WGS84_A",
    "WGS84_F",
    "JACOBIAN_STEP",
    "LocalFrame",
    "geodetic_to_ecef",
    "crs_object",
    "crs_label",
    "utm_crs_at",
    "ecef_to_crs",
    "geographic_to_crs",
    "crs_to_crs",
    "reproject_orientation",
    "nearest_rotation",
]

#: WGS 84: semi-major axis (m) and flattening.
WGS84_A = 6378137.0
WGS84_F = 1 / 298.257223563

#: Half the step of the central differences of :func:`reproject_orientation`, m: small enough for the
#: projection's curvature (error ~ (step / R)^2 ~ 1e-10), large enough for rounding (1e-9 m / step).
JACOBIAN_STEP = 50.0

Transform = Callable[[np.ndarray], np.ndarray]


def geodetic_to_ecef(lat: object, lon: object, h: object) -> np.ndarray:
    """Geocentric (ECEF) coordinates of WGS 84 latitude, longitude (degrees) and ellipsoidal height (m).

    Returns
    -------
    ndarray, shape (..., 3)
        X, Y, Z in m.

    Examples
    --------
    >>> geodetic_to_ecef(0.0, 0.0, 0.0).tolist()
    [6378137.0, 0.0, 0.0]
    """
    lat, lon, h = (np.asarray(v, dtype=float) for v in (lat, lon, h))
    phi, lam = np.radians(lat), np.radians(lon)
    e2 = WGS84_F * (2 - WGS84_F)
    N = WGS84_A / np.sqrt(1 - e2 * np.sin(phi) ** 2)
    return np.stack(
        [(N + h) * np.cos(phi) * np.cos(lam), (N + h) * np.cos(phi) * np.sin(lam), (N * (1 - e2) + h) * np.sin(phi)],
        axis=-1,
    )


@dataclass(frozen=True)
class LocalFrame:
    """The east-north-up (topocentric) frame at a point of the WGS 84 ellipsoid, as OpenSfM defines it.

    Parameters
    ----------
    lat, lon : float
        Latitude and longitude of the origin, degrees.
    h : float
        Its ellipsoidal height, m.

    Attributes
    ----------
    origin : ndarray, shape (3,)
        The origin's ECEF coordinates, m.
    axes : ndarray, shape (3, 3)
        ECEF = origin + axes @ (e, n, u): columns east, north, up.

    Examples
    --------
    >>> frame = LocalFrame(0.0, 90.0)                  # on the equator at 90 E: east is -X, up is +Y
    >>> (frame.axes[:, 0].round(12) + 0.0).tolist(), (frame.axes[:, 2].round(12) + 0.0).tolist()
    ([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    >>> frame.to_ecef([[0.0, 0.0, 10.0]]).round(6).tolist()
    [[0.0, 6378147.0, 0.0]]
    """

    lat: float
    lon: float
    h: float = 0.0

    def __post_init__(self) -> None:
        for key, limit in (("lat", 90.0), ("lon", 360.0)):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and abs(v) <= limit):
                raise InputError(f"local frame: {key} must be a number of degrees within +-{limit:g}, got {v!r}")
        if not math.isfinite(self.h):
            raise InputError(f"local frame: h must be a finite height (m), got {self.h!r}")

    @property
    def origin(self) -> np.ndarray:
        """ECEF coordinates of the origin, m, shape (3,)."""
        return geodetic_to_ecef(self.lat, self.lon, self.h)

    @property
    def axes(self) -> np.ndarray:
        """ECEF directions of east, north, up as columns, shape (3, 3)."""
        p, q = math.radians(self.lat), math.radians(self.lon)
        sp, cp, sq, cq = math.sin(p), math.cos(p), math.sin(q), math.cos(q)
        return np.array([[-sq, -sp * cq, cp * cq], [cq, -sp * sq, cp * sq], [0.0, cp, sp]])

    def to_ecef(self, xyz: np.ndarray) -> np.ndarray:
        """ECEF coordinates of local (e, n, u) points, shape (n, 3)."""
        return self.origin + np.asarray(xyz, dtype=float) @ self.axes.T

    def from_ecef(self, XYZ: np.ndarray) -> np.ndarray:
        """Local (e, n, u) of ECEF points, shape (n, 3)."""
        return (np.asarray(XYZ, dtype=float) - self.origin) @ self.axes

    def to_crs(self, crs: object) -> Transform:
        """The map local (e, n, u) -> the projected CRS ``crs`` (:func:`crs_object`) with ellipsoidal heights."""
        ecef = ecef_to_crs(crs)
        return lambda xyz: ecef(self.to_ecef(xyz))

    def from_crs(self, crs: object) -> Transform:
        """The map from the projected CRS ``crs`` (E, N, ellipsoidal h) -> local (e, n, u)."""
        ecef = _transformer(crs, "EPSG:4978")
        return lambda ENh: self.from_ecef(ecef(ENh))


def crs_object(text: object) -> object:
    """The pyproj CRS of a projected CRS in metres (EPSG code, PROJ string or WKT), as a 3D CRS.

    A compound CRS (with a vertical part) is taken by its horizontal part: heights stay ellipsoidal.

    Raises
    ------
    InputError
        Text pyproj cannot read, a geographic (degree) CRS, or axes not in metres.

    Examples
    --------
    >>> crs_object("EPSG:32651").name, len(crs_object("EPSG:32651").axis_info)
    ('WGS 84 / UTM zone 51N', 3)
    """
    from pyproj import CRS
    from pyproj.exceptions import CRSError

    if isinstance(text, CRS):
        crs = text
    else:
        try:
            crs = CRS.from_user_input(str(text).strip())
        except CRSError as e:
            raise InputError(f"crs {str(text)[:60]!r} is not a CRS pyproj can read ({str(e)[:120]})") from None
    if crs.is_compound:
        crs = crs.sub_crs_list[0]
    if not crs.is_projected:
        raise InputError(f"crs {crs.name!r} is not a projected CRS: give one in metres, e.g. its UTM zone EPSG:326..")
    units = {a.unit_name for a in crs.axis_info[:2]}
    if units != {"metre"}:
        raise InputError(f"crs {crs.name!r} has axes in {', '.join(sorted(units))}: photolib's ground is in metres")
    return crs.to_3d()


def crs_label(text: str) -> str:
    """``"EPSG:<code>"`` of a projected CRS (EPSG code, PROJ string or WKT) that pyproj identifies, else the text.

    Examples
    --------
    >>> crs_label("+proj=utm +zone=51 +datum=WGS84 +units=m")
    'EPSG:32651'
    >>> crs_label("+proj=tmerc +lon_0=25 +k=1 +datum=WGS84 +units=m")
    '+proj=tmerc +lon_0=25 +k=1 +datum=WGS84 +units=m'
    """
    from pyproj import CRS

    crs = crs_object(text)  # checks it
    horizontal = CRS.from_user_input(str(text).strip())
    if horizontal.is_compound:
        horizontal = horizontal.sub_crs_list[0]
    code = horizontal.to_epsg() if crs is not None else None
    return f"EPSG:{code}" if code is not None else " ".join(str(text).split())


def utm_crs_at(lat: float, lon: float) -> str:
    """``"EPSG:326zz"`` (north) or ``"EPSG:327zz"`` (south), the WGS 84 UTM zone at a point (degrees).

    Examples
    --------
    >>> utm_crs_at(24.68, 120.95), utm_crs_at(-33.7, 24.4)
    ('EPSG:32651', 'EPSG:32735')
    """
    zone = min(int((lon + 180.0) // 6.0) + 1, 60)
    return f"EPSG:{32600 + zone if lat >= 0 else 32700 + zone}"


def _transformer(src: object, dst: object) -> Transform:
    """pyproj's transformation ``src`` -> ``dst`` (3D, always x/east first) on arrays of shape (n, 3)."""
    from pyproj import CRS, Transformer

    a = src if isinstance(src, CRS) else CRS.from_user_input(src)
    b = dst if isinstance(dst, CRS) else CRS.from_user_input(dst)
    t = Transformer.from_crs(a, b, always_xy=True)

    def apply(points: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(np.asarray(points, dtype=float))
        out = np.column_stack(t.transform(p[:, 0], p[:, 1], p[:, 2], errcheck=True))
        if not np.isfinite(out).all():
            raise InputError(f"the transformation {a.name} -> {b.name} fails for some points (outside its area?)")
        return out

    return apply


def ecef_to_crs(crs: object) -> Transform:
    """The map geocentric (ECEF, WGS 84) X, Y, Z (m) -> the projected ``crs`` (E, N, ellipsoidal h).

    Examples
    --------
    >>> ecef_to_crs(crs_object("EPSG:32631"))(geodetic_to_ecef(0.0, 3.0, 5.0)[None]).round(6).tolist()
    [[500000.0, 0.0, 5.0]]
    """
    return _transformer("EPSG:4978", crs)


def geographic_to_crs(crs: object) -> Transform:
    """The map (longitude, latitude in degrees, ellipsoidal height in m) on WGS 84 -> the projected ``crs``.

    Examples
    --------
    >>> geographic_to_crs(crs_object("EPSG:32631"))(np.array([[3.0, 0.0, 5.0]])).round(6).tolist()
    [[500000.0, 0.0, 5.0]]
    """
    return _transformer("EPSG:4979", crs)


def crs_to_crs(src: object, dst: object) -> Transform:
    """The map between two projected CRSs (:func:`crs_object`), heights passed on as ellipsoidal heights.

    Examples
    --------
    >>> to_32 = crs_to_crs(crs_object("EPSG:32631"), crs_object("EPSG:32632"))
    >>> [round(float(v), 3) for v in to_32(np.array([[500000.0, 0.0, 5.0]]))[0]]   # 3 E from zone 32 (9 E)
    [-168881.689, 0.0, 5.0]
    """
    return _transformer(src, dst)


def nearest_rotation(J: np.ndarray) -> np.ndarray:
    """The rotation nearest to each matrix (the orthogonal polar factor U of J = U P), shape (..., 3, 3).

    Examples
    --------
    >>> np.round(nearest_rotation(np.diag([2.0, 2.0, 1.0])), 12).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    u, _, vt = np.linalg.svd(np.asarray(J, dtype=float))
    U = u @ vt
    if (np.linalg.det(U) < 0).any():
        raise InputError("the map between the frames reverses orientation (a left-handed CRS?)")
    return U


def reproject_orientation(
    transform: Transform, centres: np.ndarray, M: np.ndarray, *, step: float = JACOBIAN_STEP
) -> tuple[np.ndarray, np.ndarray]:
    """Move perspective centres and rotations from one frame into another through a map between them.

    Parameters
    ----------
    transform : callable
        Points (n, 3) in the source frame (m) -> points (n, 3) in the target frame (E, N, h in m);
        e.g. :meth:`LocalFrame.to_crs`.
    centres : ndarray, shape (n, 3)
        Perspective centres in the source frame, m.
    M : ndarray, shape (n, 3, 3)
        Source-frame -> image rotations (photolib's convention).
    step : float
        Half step of the central differences, m.

    Returns
    -------
    centres : ndarray, shape (n, 3)
        In the target frame.
    M : ndarray, shape (n, 3, 3)
        Target-frame -> image rotations: M U^T, U the rotation part of the map's Jacobian at the centre.

    Examples
    --------
    >>> turn = np.array([[0.0, -2.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 1.0]])   # a quarter turn with scale 2
    >>> centres, M = reproject_orientation(lambda p: p @ turn.T, np.array([[1.0, 0.0, 0.0]]), np.eye(3)[None])
    >>> centres.tolist(), M[0].round(12).tolist()
    ([[0.0, 2.0, 0.0]], [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    """
    c = np.atleast_2d(np.asarray(centres, dtype=float))
    M = np.asarray(M, dtype=float).reshape(-1, 3, 3)
    n = c.shape[0]
    offsets = np.concatenate([np.eye(3), -np.eye(3)]) * step  # +x, +y, +z, -x, -y, -z
    probes = (c[:, None, :] + offsets[None]).reshape(-1, 3)
    out = transform(np.concatenate([c, probes]))
    moved, probed = out[:n], out[n:].reshape(n, 6, 3)
    J = np.transpose(probed[:, :3] - probed[:, 3:], (0, 2, 1)) / (2 * step)  # J[:, i, j] = d out_i / d in_j
    U = nearest_rotation(J)
    return moved, M @ np.transpose(U, (0, 2, 1))
