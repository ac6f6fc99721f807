"""The projected coordinate reference system (CRS) of the ground: EPSG codes, PROJ strings and WKT.

A project file's ``"crs"`` is the text that real data come with: ``"EPSG:32735"``, a PROJ string
such as orthority's ``ngi_xyz_opk.prj`` (``+proj=tmerc +lat_0=0 +lon_0=25 +k=1 +x_0=0 +y_0=0
+datum=WGS84 +units=m``), or the WKT of a ``.prj`` file.  :func:`parse_crs` turns it into a
:class:`CRS`, which GeoTIFF outputs carry in their GeoKeys so that GDAL and QGIS place them right
(:mod:`photolib.geotiff`):

- a CRS with an EPSG code is written as that code;
- a user-defined **transverse Mercator** (``+proj=tmerc``, ``+proj=utm`` of any datum, WKT
  ``Transverse_Mercator``) is written with its projection parameters and its datum (an EPSG
  geographic CRS such as WGS 84, or a datum known by its ellipsoid).

Anything else -- another projection, a non-metre unit, a prime meridian other than Greenwich, a
geographic (degree) system -- is **refused** with :class:`~photolib.errors.InputError` when the
text is parsed, before anything is computed.  So is an EPSG code that is not a projected CRS in
metres (``"EPSG:4326"`` is latitude and longitude in degrees, but photolib's ground coordinates
are metres east and north; :func:`check_projected_epsg` asks PROJ through pyproj, imported only
then, and knows the UTM zones and the common geographic codes without it).  A CRS written only as a citation text would be
read by GDAL as an unknown engineering CRS: the output would look georeferenced but be placed
nowhere, which is worse than a clear refusal.  Give such a system as ``EPSG:<code>``.

Examples
--------
>>> ngi = parse_crs("+proj=tmerc +lat_0=0 +lon_0=25 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs=True")
>>> ngi.method, ngi.lon_0, ngi.geographic, ngi.epsg
('tmerc', 25.0, 4326, None)
>>> ngi.to_proj()
'+proj=tmerc +lat_0=0 +lon_0=25 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m'
>>> parse_crs("+proj=utm +zone=35 +south +datum=WGS84") == parse_crs("EPSG:32735")
True
>>> parse_crs("+proj=lcc +lat_1=33 +lat_2=45 +datum=WGS84")
Traceback (most recent call last):
...
photolib.errors.InputError: crs '+proj=lcc +lat_1=33 +lat_2=45 +datum=WGS84': projection 'lcc' cannot be written to a GeoTIFF by photolib (transverse Mercator and UTM only); give the CRS as "EPSG:<code>"
>>> parse_crs("EPSG:4326")
Traceback (most recent call last):
...
photolib.errors.InputError: crs EPSG:4326 (WGS 84) is a geographic CRS, latitude and longitude in degrees, but photolib's ground coordinates are metres east and north: give the projected CRS of the coordinates, e.g. their UTM zone ("EPSG:326zz" north, "EPSG:327zz" south)
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field, replace

from ._checks import epsg_code, shorten
from .errors import InputError

__all__ = [
    "CRS",
    "parse_crs",
    "utm_epsg",
    "check_projected_epsg",
    "GEOGRAPHIC",
    "ELLIPSOIDS",
    "USER_DEFINED",
    "parse_wkt",
]

#: The GeoKey (and EPSG) value "user-defined"; EPSG codes are 1..32766.
USER_DEFINED = 32767

#: Datums PROJ names with ``+datum=``: name -> (EPSG code of the geographic CRS, its name).
GEOGRAPHIC = {
    "WGS84": (4326, "WGS 84"),
    "NAD83": (4269, "NAD83"),
    "NAD27": (4267, "NAD27"),
    "OSGB36": (4277, "OSGB36"),
    "GGRS87": (4121, "GGRS87"),
}

#: Ellipsoids PROJ names with ``+ellps=``: name -> EPSG code of the ellipsoid.
ELLIPSOIDS = {"WGS84": 7030, "GRS80": 7019, "intl": 7022, "bessel": 7004, "clrk66": 7008}

# UTM zones with an EPSG code of their own: geographic CRS -> (base code north, base code south, last zone).
_UTM_CODES = {4326: (32600, 32700, 60), 4269: (26900, None, 23), 4267: (26700, None, 22)}

# PROJ keys that do not change where a point is.
_IGNORED = {"no_defs", "type", "wktext", "towgs84_none"}


@dataclass(frozen=True)
class CRS:
    """A projected ground CRS that photolib can carry into GeoTIFF outputs.

    Parameters
    ----------
    epsg : int or None
        EPSG code of the projected CRS, if it has one.
    method : {"tmerc", None}
        "tmerc" for a transverse Mercator whose parameters follow; None for a CRS known only by
        its EPSG code.
    lat_0, lon_0 : float
        Latitude and longitude of the natural origin, degrees.
    k_0 : float
        Scale factor at the natural origin.
    x_0, y_0 : float
        False easting and northing, m.
    geographic : int or None
        EPSG code of the geographic CRS (the datum): 4326 WGS 84, 4269 NAD83, ...
    ellipsoid : int or None
        EPSG code of the ellipsoid, for a datum known only by its ellipsoid (``geographic`` None).
    name : str
        A name for people (not compared).

    Examples
    --------
    >>> CRS.from_epsg(32735).to_proj()
    '+proj=utm +zone=35 +south +datum=WGS84 +units=m'
    >>> CRS.from_epsg(2056).to_proj()
    'EPSG:2056'
    """

    epsg: int | None = None
    method: str | None = None
    lat_0: float = 0.0
    lon_0: float = 0.0
    k_0: float = 1.0
    x_0: float = 0.0
    y_0: float = 0.0
    geographic: int | None = None
    ellipsoid: int | None = None
    name: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if self.epsg is not None:
            check_projected_epsg(self.epsg)
        if self.method not in (None, "tmerc"):
            raise InputError(f"CRS method must be None or 'tmerc', got {shorten(self.method)}")
        if self.method is None and self.epsg is None:
            raise InputError("a CRS needs an EPSG code or a transverse Mercator's parameters")
        if self.method == "tmerc":
            if self.geographic is None and self.ellipsoid is None:
                raise InputError("a transverse Mercator CRS needs its datum: a geographic CRS or an ellipsoid")
            if not all(math.isfinite(v) for v in self.parameters()) or not self.k_0 > 0:
                raise InputError(f"transverse Mercator parameters must be finite with k_0 > 0, got {self.parameters()}")

    @classmethod
    def from_epsg(cls, code: object, name: str = "") -> CRS:
        """The CRS of an EPSG code; the WGS 84, NAD83 and NAD27 UTM zones also get their parameters."""
        code = epsg_code(code, "crs EPSG code")
        for geographic, (north, south, last) in _UTM_CODES.items():
            for base, is_south in ((north, False), (south, True)):
                if base is not None and base < code <= base + last:
                    return replace(_utm(code - base, is_south, geographic), epsg=code, name=name)
        return cls(epsg=code, name=name)

    def to_proj(self) -> str:
        """The CRS as a PROJ string (``"EPSG:<code>"`` for a CRS known only by its code).

        A datum that photolib knows only by the EPSG code of its geographic CRS (read from a
        file) shows as ``+geographic=EPSG:<code>``, which is not PROJ syntax.
        """
        if self.method is None:
            return f"EPSG:{self.epsg}"
        zone = _utm_zone(self)
        datum = _datum_text(self)
        if zone is not None:
            south = " +south" if self.y_0 else ""
            return f"+proj=utm +zone={zone}{south} {datum} +units=m"
        p = " ".join(f"+{k}={_g(v)}" for k, v in zip(("lat_0", "lon_0", "k", "x_0", "y_0"), self.parameters()))
        return f"+proj=tmerc {p} {datum} +units=m"

    def parameters(self) -> tuple[float, float, float, float, float]:
        """(lat_0, lon_0, k_0, x_0, y_0) of the transverse Mercator."""
        return (self.lat_0, self.lon_0, self.k_0, self.x_0, self.y_0)

    def __str__(self) -> str:
        return self.name or self.to_proj()


def check_projected_epsg(code: object) -> int:
    """``code`` as an int if it is the EPSG code of a projected CRS in metres, else :class:`InputError`.

    The UTM zones of WGS 84, NAD83 and NAD27 and the geographic CRSs of :data:`GEOGRAPHIC` are
    known here; any other code is looked up in PROJ's database (pyproj, imported only then; the
    answers are cached). Refused: a geographic CRS (degrees), a geocentric, vertical or compound
    CRS, a projected CRS in feet, a code PROJ does not know, and any code other than the UTM
    zones when pyproj is not installed (the message says so).

    Examples
    --------
    >>> check_projected_epsg(32639)
    32639
    >>> check_projected_epsg(4269)
    Traceback (most recent call last):
    ...
    photolib.errors.InputError: crs EPSG:4269 (NAD83) is a geographic CRS, latitude and longitude in degrees, but photolib's ground coordinates are metres east and north: give the projected CRS of the coordinates, e.g. their UTM zone ("EPSG:326zz" north, "EPSG:327zz" south)
    """
    code = epsg_code(code, "crs EPSG code")
    problem = _epsg_problem(code)
    if problem is not None:
        raise InputError(f"crs EPSG:{code} {problem}")
    return code


_GEOGRAPHIC_HINT = (
    "but photolib's ground coordinates are metres east and north: give the projected CRS of the coordinates, "
    'e.g. their UTM zone ("EPSG:326zz" north, "EPSG:327zz" south)'
)


@functools.lru_cache(maxsize=512)
def _epsg_problem(code: int) -> str | None:
    """What makes ``code`` unusable as the ground CRS (the end of a message), or None."""
    for north, south, last in _UTM_CODES.values():
        if any(base is not None and base < code <= base + last for base in (north, south)):
            return None
    for geographic, name in GEOGRAPHIC.values():
        if code == geographic:
            return f"({name}) is a geographic CRS, latitude and longitude in degrees, {_GEOGRAPHIC_HINT}"
    try:
        import pyproj  # lazily: only for codes other than the UTM zones
    except ImportError:
        return (
            "cannot be checked: the package pyproj, which tells a projected CRS from a geographic one, is "
            "not installed (python -m pip install pyproj)"
        )
    try:
        crs = pyproj.CRS.from_epsg(code)
    except Exception:  # pyproj.exceptions.CRSError: not in PROJ's database
        return 'is not a CRS that PROJ knows: check the code (e.g. "EPSG:32735" for UTM zone 35S)'
    return _proj_kind_problem(crs)


def _proj_kind_problem(crs: object) -> str | None:
    """The problem of a pyproj CRS as the ground CRS: not projected, or not in metres; None if fine."""
    name, kind = getattr(crs, "name", "?"), str(getattr(crs, "type_name", "?"))
    if getattr(crs, "is_geographic", False):
        return f"({name}) is a geographic CRS, latitude and longitude in degrees, {_GEOGRAPHIC_HINT}"
    if kind != "Projected CRS":
        horizontal = [c for c in getattr(crs, "sub_crs_list", []) if getattr(c, "is_projected", False)]
        code = horizontal[0].to_epsg() if horizontal else None
        hint = f'give its horizontal part, "EPSG:{code}"' if code else "give the projected CRS of the coordinates"
        return f"({name}) is a {kind[:1].lower() + kind[1:]}, not a projected CRS in metres: {hint}"
    units = [(a.unit_name, a.unit_conversion_factor) for a in getattr(crs, "axis_info", [])[:2]]
    off = [unit for unit, factor in units if abs(factor - 1.0) > 1e-12]
    if off:
        return f"({name}) measures in {off[0]}, but photolib's ground coordinates are metres: give a CRS in metres"
    return None


def _g(v: float) -> str:
    return repr(int(v)) if float(v).is_integer() else repr(float(v))


def _datum_text(crs: CRS) -> str:
    for key, (code, _) in GEOGRAPHIC.items():
        if code == crs.geographic:
            return f"+datum={key}"
    if crs.geographic is not None:
        return f"+geographic=EPSG:{crs.geographic}"
    for key, code in ELLIPSOIDS.items():
        if code == crs.ellipsoid:
            return f"+ellps={key}"
    return ""


def _utm(zone: int, south: bool, geographic: int | None, ellipsoid: int | None = None) -> CRS:
    """The transverse Mercator of a UTM zone (with its EPSG code where it has one)."""
    y_0 = 10000000.0 if south else 0.0
    name = f"UTM zone {zone}{'S' if south else 'N'}"
    crs = CRS(None, "tmerc", 0.0, zone * 6.0 - 183.0, 0.9996, 500000.0, y_0, geographic, ellipsoid, name)
    return replace(crs, epsg=utm_epsg(crs))


def _utm_zone(crs: CRS) -> int | None:
    """The UTM zone that a transverse Mercator is, or None."""
    if crs.method != "tmerc" or (crs.lat_0, crs.k_0, crs.x_0) != (0.0, 0.9996, 500000.0):
        return None
    if crs.y_0 not in (0.0, 10000000.0):
        return None
    zone = (crs.lon_0 + 183.0) / 6.0
    return int(zone) if zone.is_integer() and 1 <= zone <= 60 else None


def utm_epsg(crs: CRS) -> int | None:
    """The EPSG code of a transverse Mercator that is a UTM zone of WGS 84, NAD83 or NAD27, else None.

    Examples
    --------
    >>> utm_epsg(parse_crs("+proj=tmerc +lon_0=51 +k=0.9996 +x_0=500000 +datum=WGS84"))
    32639
    """
    zone = _utm_zone(crs)
    if zone is None or crs.geographic not in _UTM_CODES:
        return None
    north, south, last = _UTM_CODES[crs.geographic]
    base = south if crs.y_0 else north
    return base + zone if base is not None and zone <= last else None


# --------------------------------------------------------------------------- #
# Parsing
# --------------------------------------------------------------------------- #


def parse_crs(text: object) -> CRS | None:
    """The :class:`CRS` of a project file's ``"crs"``: ``EPSG:<n>``, a PROJ string or WKT (None for None).

    Raises
    ------
    InputError
        Text that is none of these, or a CRS photolib cannot write to a GeoTIFF (see the module
        notes): the message says why and suggests ``EPSG:<code>``.
    """
    if text is None or isinstance(text, CRS):
        return text
    if not isinstance(text, str):
        raise InputError(f"crs must be a text (EPSG:<code>, a PROJ string or WKT), got {shorten(text)}")
    s = text.strip()
    m = re.fullmatch(r"(?:EPSG|urn:ogc:def:crs:EPSG:[\d.]*):(\d{1,5})", s, flags=re.IGNORECASE)
    if m:
        return CRS.from_epsg(int(m.group(1)), name=f"EPSG:{m.group(1)}")
    if s.startswith("+") or s.lower().startswith("proj="):
        return _from_proj(s, text)
    if re.match(r"[A-Za-z_]+\s*[\[(]", s):
        return _from_wkt(parse_wkt(s, text), text)
    raise InputError(
        f'crs {shorten(text)} is not a CRS photolib can read: give it as "EPSG:<code>" (e.g. "EPSG:32639"), '
        f"a PROJ string (+proj=tmerc ...) or WKT"
    )


def _refuse(text: str, why: str) -> InputError:
    return InputError(f'crs {shorten(text)}: {why}; give the CRS as "EPSG:<code>"')


def _proj_parameters(s: str, text: str) -> dict[str, str]:
    params: dict[str, str] = {}
    for token in s.split():
        key, _, value = token.lstrip("+").partition("=")
        if not key or key in params:
            raise _refuse(text, f"malformed or repeated PROJ parameter {token!r}")
        params[key] = value
    return params


def _proj_float(params: dict[str, str], key: str, default: float, text: str) -> float:
    value = params.pop(key, None)
    if value is None:
        return default
    try:
        v = float(value)
    except ValueError:
        raise _refuse(text, f"+{key}={value!r} is not a number") from None
    if not math.isfinite(v):
        raise _refuse(text, f"+{key} must be finite")
    return v


def _proj_datum(params: dict[str, str], text: str) -> tuple[int | None, int | None]:
    """(geographic CRS, ellipsoid) of +datum / +ellps (+towgs84 must be all zero)."""
    towgs84 = params.pop("towgs84", None)
    try:
        shifts = [float(v) for v in (towgs84 or "").split(",") if v.strip()]
    except ValueError:
        raise _refuse(text, f"+towgs84={towgs84!r} is not a list of numbers") from None
    if any(v != 0.0 for v in shifts):
        raise _refuse(text, "a datum given by +towgs84 shifts cannot be written to a GeoTIFF by photolib")
    datum, ellps = params.pop("datum", None), params.pop("ellps", None)
    if datum is not None:
        if datum not in GEOGRAPHIC:
            raise _refuse(text, f"datum {datum!r} is not one photolib knows ({', '.join(GEOGRAPHIC)})")
        return GEOGRAPHIC[datum][0], None
    if ellps is not None:
        if ellps not in ELLIPSOIDS:
            raise _refuse(text, f"ellipsoid {ellps!r} is not one photolib knows ({', '.join(ELLIPSOIDS)})")
        return (4326, None) if ellps == "WGS84" and towgs84 is not None else (None, ELLIPSOIDS[ellps])
    raise _refuse(text, "the PROJ string names no datum or ellipsoid (+datum=WGS84, +ellps=GRS80, ...)")


def _from_proj(s: str, text: str) -> CRS:
    params = _proj_parameters(s, text)
    if "init" in params:
        m = re.fullmatch(r"epsg:(\d{1,5})", params.pop("init"), flags=re.IGNORECASE)
        if not m or set(params) - _IGNORED:
            raise _refuse(text, "+init= is read only as +init=epsg:<code>, alone")
        return CRS.from_epsg(int(m.group(1)), name=f"EPSG:{m.group(1)}")
    proj = params.pop("proj", None)
    if proj not in ("tmerc", "utm"):
        raise _refuse(
            text, f"projection {proj!r} cannot be written to a GeoTIFF by photolib (transverse Mercator and UTM only)"
        )
    units, to_meter = params.pop("units", "m"), _proj_float(params, "to_meter", 1.0, text)
    if units != "m" or to_meter != 1.0:
        raise _refuse(text, f"units {units!r} (to_meter {to_meter}): photolib's ground coordinates are metres")
    pm = params.pop("pm", "greenwich")
    if pm not in ("greenwich", "0"):
        raise _refuse(text, f"prime meridian {pm!r}: only Greenwich is supported")
    if params.pop("axis", "enu") != "enu":
        raise _refuse(text, "axes other than east, north, up are not supported")
    geographic, ellipsoid = _proj_datum(params, text)
    if proj == "utm":
        zone = _proj_float(params, "zone", math.nan, text)
        south = params.pop("south", None) is not None
        if not (zone.is_integer() and 1 <= zone <= 60):
            raise _refuse(text, "+proj=utm needs +zone=1..60")
        crs = _utm(int(zone), south, geographic, ellipsoid)
    else:
        lat_0, lon_0 = _proj_float(params, "lat_0", 0.0, text), _proj_float(params, "lon_0", 0.0, text)
        k_0 = _proj_float(params, "k_0", _proj_float(params, "k", 1.0, text), text)
        x_0, y_0 = _proj_float(params, "x_0", 0.0, text), _proj_float(params, "y_0", 0.0, text)
        crs = CRS(None, "tmerc", lat_0, lon_0, k_0, x_0, y_0, geographic, ellipsoid)
        crs = replace(crs, epsg=utm_epsg(crs))
    unknown = set(params) - _IGNORED
    if unknown:
        raise _refuse(text, f"PROJ parameter(s) {', '.join(sorted('+' + k for k in unknown))} are not supported")
    return replace(crs, name=str(text).strip())


# --------------------------------------------------------------------------- #
# WKT (1 and 2, OGC and ESRI flavours)
# --------------------------------------------------------------------------- #

#: A WKT node: (KEYWORD, [arguments]); an argument is a str (quoted text or bare word), float or node.
WktNode = tuple


def parse_wkt(s: str, text: object = None) -> WktNode:
    """The tree of a WKT text: ``(KEYWORD, [arguments])``, keywords in upper case.

    Examples
    --------
    >>> parse_wkt('UNIT["metre",1,AUTHORITY["EPSG","9001"]]')
    ('UNIT', ['metre', 1.0, ('AUTHORITY', ['EPSG', '9001'])])
    """
    tokens = re.findall(r'"(?:[^"]|"")*"|[\[\](),]|[^\s\[\](),"]+', s)
    stack: list[WktNode] = []
    root = None
    name = None
    for token in tokens:
        if token in "[(":
            if name is None:
                raise _refuse(str(text or s), "malformed WKT")
            node = (name.upper(), [])
            if stack:
                stack[-1][1].append(node)
            stack.append(node)
            name = None
        elif token in "])":
            if name is not None and stack:
                stack[-1][1].append(_wkt_value(name))
            if not stack:
                raise _refuse(str(text or s), "malformed WKT (unbalanced brackets)")
            root, name = stack.pop(), None
        elif token == ",":
            if name is not None and stack:
                stack[-1][1].append(_wkt_value(name))
            name = None
        else:
            name = token
    if stack or root is None:
        raise _refuse(str(text or s), "malformed WKT (unbalanced brackets)")
    return root


def _wkt_value(token: str) -> str | float:
    if token.startswith('"'):
        return token[1:-1].replace('""', '"')
    try:
        return float(token)
    except ValueError:
        return token


def _children(node: WktNode, *names: str) -> list[WktNode]:
    return [a for a in node[1] if isinstance(a, tuple) and a[0] in names]


def _norm(name: object) -> str:
    return re.sub(r"[^a-z0-9]", "", str(name).lower())


def _authority_code(node: WktNode) -> int | None:
    for a in _children(node, "AUTHORITY", "ID"):
        if len(a[1]) >= 2 and str(a[1][0]).upper() == "EPSG":
            try:
                code = int(float(a[1][1]))
            except ValueError:
                return None
            return code if 0 < code < USER_DEFINED else None
    return None


_WKT_PARAMETERS = {
    "latitudeoforigin": "lat_0",
    "latitudeofnaturalorigin": "lat_0",
    "centralmeridian": "lon_0",
    "longitudeofnaturalorigin": "lon_0",
    "scalefactor": "k_0",
    "scalefactoratnaturalorigin": "k_0",
    "falseeasting": "x_0",
    "falsenorthing": "y_0",
}

_WKT_DATUMS = {
    "wgs1984": 4326,
    "dwgs1984": 4326,
    "worldgeodeticsystem1984": 4326,
    "northamericandatum1983": 4269,
    "dnorthamerican1983": 4269,
    "northamericandatum1927": 4267,
    "dnorthamerican1927": 4267,
}


def _from_wkt(root: WktNode, text: str) -> CRS:
    if root[0] in ("COMPD_CS", "COMPOUNDCRS"):
        horizontal = _children(root, "PROJCS", "PROJCRS", "PROJECTEDCRS")
        if not horizontal:
            raise _refuse(text, "the compound CRS has no projected part")
        root = horizontal[0]
    if root[0] not in ("PROJCS", "PROJCRS", "PROJECTEDCRS"):
        raise _refuse(text, f"a {root[0]} is not a projected CRS in metres")
    name = str(root[1][0]) if root[1] else ""
    code = _authority_code(root)
    if code is not None:
        return CRS.from_epsg(code, name=name)
    conversion = (_children(root, "CONVERSION") or [root])[0]
    method = _children(conversion, "PROJECTION", "METHOD")
    method_name = _norm(method[0][1][0]) if method and method[0][1] else ""
    if method_name not in ("transversemercator", "gausskruger"):
        raise _refuse(
            text,
            f"projection {method_name or '?'!r} cannot be written to a GeoTIFF by photolib (transverse Mercator only)",
        )
    _check_wkt_units(root, text)
    values = {}
    for p in _children(conversion, "PARAMETER"):
        key = _WKT_PARAMETERS.get(_norm(p[1][0])) if p[1] else None
        if key is not None and len(p[1]) > 1 and isinstance(p[1][1], float):
            values[key] = p[1][1]
    geographic, ellipsoid = _wkt_datum(root, text)
    crs = CRS(None, "tmerc", geographic=geographic, ellipsoid=ellipsoid, name=name, **values)
    return replace(crs, epsg=utm_epsg(crs))


def _check_wkt_units(root: WktNode, text: str) -> None:
    """The projected CRS's linear unit must be the metre (and the angles degrees)."""
    units = _children(root, "UNIT", "LENGTHUNIT")
    for cs in _children(root, "CS"):
        units += _children(cs, "UNIT", "LENGTHUNIT")
    for axis in _children(root, "AXIS"):
        units += _children(axis, "LENGTHUNIT")
    for conversion in _children(root, "CONVERSION"):
        units += [u for p in _children(conversion, "PARAMETER") for u in _children(p, "LENGTHUNIT")]
    for u in units:
        if len(u[1]) > 1 and u[1][1] != 1.0:
            raise _refuse(text, f"linear unit {u[1][0]!r}: photolib's ground coordinates are metres")
    base = _children(root, "GEOGCS", "BASEGEOGCRS", "BASEGEODCRS")
    conversion = _children(root, "CONVERSION")
    angles = [u for b in base for u in _children(b, "UNIT", "ANGLEUNIT")]
    angles += [u for c in conversion for p in _children(c, "PARAMETER") for u in _children(p, "ANGLEUNIT")]
    for u in angles:
        if len(u[1]) > 1 and isinstance(u[1][1], float) and abs(u[1][1] - math.pi / 180) > 1e-12:
            raise _refuse(text, f"angular unit {u[1][0]!r}: only degrees are supported")
    for b in base:
        for pm in _children(b, "PRIMEM", "PRIMEMERIDIAN"):
            if len(pm[1]) > 1 and pm[1][1] != 0.0:
                raise _refuse(text, f"prime meridian {pm[1][0]!r}: only Greenwich is supported")


def _wkt_datum(root: WktNode, text: str) -> tuple[int | None, int | None]:
    base = _children(root, "GEOGCS", "BASEGEOGCRS", "BASEGEODCRS")
    if not base:
        raise _refuse(text, "the WKT has no geographic base CRS (GEOGCS)")
    code = _authority_code(base[0])
    if code is not None:
        return code, None
    for datum in _children(base[0], "DATUM"):
        known = _WKT_DATUMS.get(_norm(datum[1][0]) if datum[1] else "")
        if known is not None:
            return known, None
        for ellipsoid in _children(datum, "SPHEROID", "ELLIPSOID"):
            code = _authority_code(ellipsoid)
            if code is not None:
                return None, code
            by_name = {"wgs84": 7030, "grs1980": 7019, "international1924": 7022, "bessel1841": 7004}
            if ellipsoid[1] and _norm(ellipsoid[1][0]) in by_name:
                return None, by_name[_norm(ellipsoid[1][0])]
    raise _refuse(text, "its datum is not one photolib knows (WGS 84, NAD83, NAD27 or a named ellipsoid)")
