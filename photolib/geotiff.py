"""GeoTIFF georeference: the tags and GeoKeys of a north-up grid, its CRS, and the units of its heights.

:func:`geotiff_tags` writes, and :func:`georeference_from_tags` reads, the georeference of a
:class:`~photolib.grid.Georeference` as GeoTIFF 1.0/1.1 (OGC 19-008r4) stores it:
ModelPixelScaleTag + ModelTiepointTag (or an axis-aligned ModelTransformationTag), the
GeoKeyDirectoryTag with its double and ASCII parameters, and GDAL_NODATA.

- **Pixel registration**: GTRasterTypeGeoKey = PixelIsArea (the default) ties raster position
  (i, j) to the upper-left *corner* of pixel (i, j); PixelIsPoint ties it to the pixel *centre*,
  i.e. the grid is half a cell further north-west than an area file with the same tiepoint.
- **CRS** (:mod:`photolib.crs`): an EPSG code as ProjectedCSTypeGeoKey; a user-defined
  transverse Mercator as ProjectedCSTypeGeoKey = ProjectionGeoKey = 32767 (user-defined),
  ProjCoordTransGeoKey = 1 (CT_TransverseMercator), the natural origin, scale and false
  easting/northing, GeographicTypeGeoKey (4326 for WGS 84) or a user-defined datum on an EPSG
  ellipsoid, ProjLinearUnitsGeoKey = 9001 (metre) -- as GDAL writes it and reads it back
  (:func:`crs_geo_keys`, :func:`crs_from_geo_keys`).
- **Heights** (:func:`height_factor`): VerticalUnitsGeoKey absent or 32767 (user-defined, what
  GDAL writes for a compound CRS such as "EGM2008 height"): metres; 9002 (foot), 9003 (US survey
  foot) and the other linear units of :data:`LINEAR_UNITS`: converted to metres; any other value
  is refused.  GDAL's per-band scale and offset (GDAL_METADATA) are applied too.

Examples
--------
>>> from photolib.crs import parse_crs
>>> g = Georeference(100.5, 299.5, 1.0, (200, 300), crs=parse_crs("+proj=tmerc +lon_0=25 +datum=WGS84"))
>>> tags = {code: value for code, _, _, value, _ in geotiff_tags(g)}
>>> keys = geo_keys(tags, "o.tif")
>>> keys[3072], keys[3075], keys[3080], keys[2048]
(32767, 1, 25.0, 4326)
>>> back, _ = georeference_from_tags(tags, (200, 300))
>>> back == g, back.crs.to_proj()
(True, '+proj=tmerc +lat_0=0 +lon_0=25 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m')
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ElementTree
from dataclasses import replace
from pathlib import Path

import numpy as np

from ._checks import shorten
from .crs import CRS, GEOGRAPHIC, USER_DEFINED, utm_epsg
from .errors import InputError, RasterFormatError
from .grid import Georeference

__all__ = [
    "TAG_GDAL_METADATA",
    "TAG_GDAL_NODATA",
    "LINEAR_UNITS",
    "geotiff_tags",
    "georeference_from_tags",
    "geo_keys",
    "crs_geo_keys",
    "crs_from_geo_keys",
    "height_factor",
    "gdal_scale_offset",
    "nodata_text",
]

PathLike = str | os.PathLike

# GeoTIFF tag and GeoKey numbers (GeoTIFF 1.0 specification / OGC 19-008r4).
_TAG_MODEL_PIXEL_SCALE = 33550
_TAG_MODEL_TIEPOINT = 33922
_TAG_MODEL_TRANSFORMATION = 34264
_TAG_GEO_KEY_DIRECTORY = 34735
_TAG_GEO_DOUBLE_PARAMS = 34736
_TAG_GEO_ASCII_PARAMS = 34737
TAG_GDAL_METADATA = 42112
TAG_GDAL_NODATA = 42113
_KEY_MODEL_TYPE = 1024  # GTModelTypeGeoKey: 1 projected, 2 geographic, 3 geocentric
_KEY_RASTER_TYPE = 1025  # GTRasterTypeGeoKey: 1 PixelIsArea, 2 PixelIsPoint
_KEY_CITATION = 1026  # GTCitationGeoKey
_KEY_GEOGRAPHIC = 2048  # GeographicTypeGeoKey
_KEY_GEODETIC_DATUM = 2050  # GeogGeodeticDatumGeoKey
_KEY_ANGULAR_UNITS = 2054  # GeogAngularUnitsGeoKey: 9102 = degree
_KEY_ELLIPSOID = 2056  # GeogEllipsoidGeoKey
_KEY_PROJECTED_CS = 3072  # ProjectedCSTypeGeoKey: EPSG code of the projected CRS
_KEY_PROJECTION = 3074  # ProjectionGeoKey
_KEY_COORD_TRANS = 3075  # ProjCoordTransGeoKey: 1 = CT_TransverseMercator
_KEY_PROJ_LINEAR_UNITS = 3076  # ProjLinearUnitsGeoKey: 9001 = metre
_KEY_PROJ_LINEAR_UNIT_SIZE = 3077  # ProjLinearUnitSizeGeoKey, m per unit of a user-defined unit
_KEY_NAT_ORIGIN_LONG = 3080
_KEY_NAT_ORIGIN_LAT = 3081
_KEY_FALSE_EASTING = 3082
_KEY_FALSE_NORTHING = 3083
_KEY_CENTER_LONG = 3088
_KEY_CENTER_LAT = 3089
_KEY_SCALE_AT_NAT_ORIGIN = 3092
_KEY_SCALE_AT_CENTER = 3093
_KEY_VERTICAL_CS = 4096  # VerticalCSTypeGeoKey
_KEY_VERTICAL_UNITS = 4099  # VerticalUnitsGeoKey: 9001 = metre
_MODEL_TYPE_PROJECTED = 1
_MODEL_TYPE_GEOGRAPHIC = 2
_RASTER_PIXEL_IS_AREA = 1
_RASTER_PIXEL_IS_POINT = 2
_CT_TRANSVERSE_MERCATOR = 1
_UNIT_METRE = 9001
_UNIT_DEGREE = 9102

#: EPSG linear units: code -> (metres per unit, name).
LINEAR_UNITS = {
    9001: (1.0, "metre"),
    9002: (0.3048, "foot"),
    9003: (1200.0 / 3937.0, "US survey foot"),
    9005: (0.3047972654, "Clarke's foot"),
    9014: (1.8288, "fathom"),
    9030: (1852.0, "nautical mile"),
    9036: (1000.0, "kilometre"),
    9096: (0.9144, "yard"),
}

# Vertical CRSs in feet, for files that name one but give no VerticalUnitsGeoKey.
_VERTICAL_CS_UNITS = {5702: 9003, 6360: 9003, 8228: 9002}

# The datum of a geographic CRS (EPSG 6xxx -> 4xxx) for user-defined geographic keys.
_DATUM_GEOGRAPHIC = {code + 2000: code for code, _ in GEOGRAPHIC.values()}


# --------------------------------------------------------------------------- #
# The GeoKey directory
# --------------------------------------------------------------------------- #


def geo_keys(tags: dict, path: PathLike = "raster") -> dict[int, object]:
    """The GeoKeys of a file: key -> int (short), float or tuple (double params) or str (ASCII params).

    Raises
    ------
    RasterFormatError
        A malformed directory, or a key that points outside its parameter tag.
    """
    if _TAG_GEO_KEY_DIRECTORY not in tags:
        return {}
    try:
        values = [int(v) for v in np.atleast_1d(tags[_TAG_GEO_KEY_DIRECTORY])]
    except (TypeError, ValueError, OverflowError):
        raise RasterFormatError(f"'{path}': malformed GeoKeyDirectoryTag") from None
    if len(values) < 4 or values[0] != 1:
        raise RasterFormatError(f"'{path}': malformed GeoKeyDirectoryTag (header {values[:4]})")
    count = values[3]
    if len(values) < 4 + 4 * count:
        raise RasterFormatError(f"'{path}': GeoKeyDirectoryTag announces {count} keys but is truncated")
    doubles = tags.get(_TAG_GEO_DOUBLE_PARAMS)
    doubles = () if doubles is None else tuple(np.atleast_1d(np.asarray(doubles, dtype=object)))
    ascii_text = tags.get(_TAG_GEO_ASCII_PARAMS, "")
    keys: dict[int, object] = {}
    for i in range(count):
        key, location, n, value = values[4 + 4 * i : 8 + 4 * i]
        if location == 0:
            keys[key] = value
        elif location == _TAG_GEO_DOUBLE_PARAMS and n > 0 and value + n <= len(doubles):
            v = tuple(float(d) for d in doubles[value : value + n])
            keys[key] = v[0] if n == 1 else v
        elif location == _TAG_GEO_ASCII_PARAMS and isinstance(ascii_text, str) and value + n <= len(ascii_text):
            keys[key] = ascii_text[value : value + n].rstrip("|\x00")
        elif location in (_TAG_GEO_DOUBLE_PARAMS, _TAG_GEO_ASCII_PARAMS):
            raise RasterFormatError(f"'{path}': GeoKey {key} points outside its parameter tag {location}")
    return keys


def _short(keys: dict, key: int, default: int | None = None) -> int | None:
    """A short-valued key (None or ``default`` when absent; a double or text where a short belongs: malformed)."""
    value = keys.get(key, default)
    return value if value is None or isinstance(value, int) else -1


def _double(keys: dict, *candidates: int, default: float = 0.0) -> float:
    for key in candidates:
        value = keys.get(key)
        if isinstance(value, float) and math.isfinite(value):
            return value
    return default


def crs_geo_keys(crs: CRS | None) -> list[tuple[int, object]]:
    """The GeoKeys of a projected CRS, (key, value) with int, float or str values (without the linear units).

    Examples
    --------
    >>> crs_geo_keys(CRS.from_epsg(32639))
    [(3072, 32639)]
    """
    if crs is None:
        return []
    if crs.epsg is not None:
        return [(_KEY_PROJECTED_CS, int(crs.epsg))]
    keys: list[tuple[int, object]] = [(_KEY_CITATION, str(crs) or "unnamed")]
    if crs.geographic is not None:
        keys.append((_KEY_GEOGRAPHIC, int(crs.geographic)))
    else:
        keys += [(_KEY_GEOGRAPHIC, USER_DEFINED), (_KEY_GEODETIC_DATUM, USER_DEFINED)]
        keys += [(_KEY_ANGULAR_UNITS, _UNIT_DEGREE), (_KEY_ELLIPSOID, int(crs.ellipsoid))]
    keys += [
        (_KEY_PROJECTED_CS, USER_DEFINED),
        (_KEY_PROJECTION, USER_DEFINED),
        (_KEY_COORD_TRANS, _CT_TRANSVERSE_MERCATOR),
        (_KEY_NAT_ORIGIN_LONG, float(crs.lon_0)),
        (_KEY_NAT_ORIGIN_LAT, float(crs.lat_0)),
        (_KEY_FALSE_EASTING, float(crs.x_0)),
        (_KEY_FALSE_NORTHING, float(crs.y_0)),
        (_KEY_SCALE_AT_NAT_ORIGIN, float(crs.k_0)),
    ]
    return keys


def crs_from_geo_keys(keys: dict[int, object]) -> CRS | None:
    """The projected CRS of a file's GeoKeys (:func:`geo_keys`); None for none, or one photolib cannot express.

    An EPSG ProjectedCSTypeGeoKey gives :meth:`CRS.from_epsg`; a user-defined one with a
    transverse Mercator (ProjCoordTransGeoKey = 1, or a UTM ProjectionGeoKey 16001..16160) on an
    EPSG geographic CRS or datum, or on an EPSG ellipsoid, gives the parameters.
    """
    name = keys.get(_KEY_CITATION)
    name = name if isinstance(name, str) else ""
    code = _short(keys, _KEY_PROJECTED_CS)
    if code is not None and 0 < code < USER_DEFINED:
        return CRS.from_epsg(code, name=name)
    if _short(keys, _KEY_ANGULAR_UNITS, _UNIT_DEGREE) != _UNIT_DEGREE:
        return None
    geographic, ellipsoid = _short(keys, _KEY_GEOGRAPHIC), None
    if geographic is None or not 0 < geographic < USER_DEFINED:
        geographic = _DATUM_GEOGRAPHIC.get(_short(keys, _KEY_GEODETIC_DATUM))
        ellipsoid = _short(keys, _KEY_ELLIPSOID)
        if geographic is None and (ellipsoid is None or not 0 < ellipsoid < USER_DEFINED):
            return None
    projection = _short(keys, _KEY_PROJECTION)
    if projection is not None and (16001 <= projection <= 16060 or 16101 <= projection <= 16160):
        zone, south = projection % 100, projection > 16100
        x = dict(lat_0=0.0, lon_0=zone * 6.0 - 183.0, k_0=0.9996, x_0=500000.0, y_0=1e7 if south else 0.0)
    elif _short(keys, _KEY_COORD_TRANS) == _CT_TRANSVERSE_MERCATOR:
        x = dict(
            lat_0=_double(keys, _KEY_NAT_ORIGIN_LAT, _KEY_CENTER_LAT),
            lon_0=_double(keys, _KEY_NAT_ORIGIN_LONG, _KEY_CENTER_LONG),
            k_0=_double(keys, _KEY_SCALE_AT_NAT_ORIGIN, _KEY_SCALE_AT_CENTER, default=1.0),
            x_0=_double(keys, _KEY_FALSE_EASTING),
            y_0=_double(keys, _KEY_FALSE_NORTHING),
        )
    else:
        return None
    crs = CRS(None, "tmerc", geographic=geographic, ellipsoid=None if geographic else ellipsoid, name=name, **x)
    return replace(crs, epsg=utm_epsg(crs))


def height_factor(tags: dict, path: PathLike = "raster") -> float:
    """Metres per unit of the heights a file stores (VerticalUnitsGeoKey), 1.0 for metres.

    Raises
    ------
    RasterFormatError
        A vertical unit that is not one of :data:`LINEAR_UNITS` (nor 32767 user-defined).
    """
    keys = geo_keys(tags, path)
    unit = _short(keys, _KEY_VERTICAL_UNITS)
    if unit is None:
        unit = _VERTICAL_CS_UNITS.get(_short(keys, _KEY_VERTICAL_CS), _UNIT_METRE)
    if unit == USER_DEFINED:
        return 1.0  # GDAL writes "user-defined" for a compound CRS's vertical part: heights in metres
    if unit not in LINEAR_UNITS:
        known = ", ".join(f"{k} {n}" for k, (_, n) in LINEAR_UNITS.items())
        raise RasterFormatError(
            f"'{path}': VerticalUnitsGeoKey = {unit} is not a linear unit photolib knows ({known}); "
            f"convert the heights to metres first (e.g. gdal_calc)"
        )
    return LINEAR_UNITS[unit][0]


def gdal_scale_offset(tags: dict, path: PathLike = "raster") -> tuple[float, float]:
    """GDAL's scale and offset of band 1 (GDAL_METADATA items ``role="scale"``/``"offset"``), (1, 0) if none."""
    text = tags.get(TAG_GDAL_METADATA)
    if not isinstance(text, str) or "role=" not in text:
        return 1.0, 0.0
    try:
        root = ElementTree.fromstring(text.strip("\x00 \n"))
    except ElementTree.ParseError as e:
        raise RasterFormatError(f"'{path}': malformed GDAL_METADATA tag: {e}") from None
    values = {"scale": 1.0, "offset": 0.0}
    for item in root.iter("Item"):
        role = item.get("role")
        if role in values and item.get("sample", "0") == "0":
            try:
                values[role] = float(item.text or "")
            except ValueError:
                raise RasterFormatError(f"'{path}': GDAL_METADATA {role} {item.text!r} is not a number") from None
    if not all(math.isfinite(v) for v in values.values()) or values["scale"] == 0.0:
        raise RasterFormatError(f"'{path}': GDAL_METADATA scale/offset {values} must be finite, scale not 0")
    return values["scale"], values["offset"]


# --------------------------------------------------------------------------- #
# Writing
# --------------------------------------------------------------------------- #


def geotiff_tags(georef: Georeference, nodata: float | None = None) -> list[tuple]:
    """The GeoTIFF tags of a north-up raster, as tifffile ``extratags``.

    ModelPixelScaleTag (33550) = (cell, cell, 0); ModelTiepointTag (33922) ties raster
    (0, 0), the upper-left corner of the upper-left pixel, to (xmin, ymax);
    GeoKeyDirectoryTag (34735) with GTModelTypeGeoKey = projected, GTRasterTypeGeoKey =
    PixelIsArea, ProjLinearUnitsGeoKey = metre and the CRS's keys (:func:`crs_geo_keys`: an
    EPSG code as ProjectedCSTypeGeoKey, a transverse Mercator with its parameters in
    GeoDoubleParamsTag (34736) and its name in GeoAsciiParamsTag (34737)); GDAL_NODATA (42113)
    as ASCII text when ``nodata`` is given.

    Parameters
    ----------
    georef : Georeference
    nodata : float, optional

    Returns
    -------
    list of tuple
        ``(code, dtype, count, value, writeonce)`` entries for :func:`tifffile.imwrite`.

    Examples
    --------
    >>> tags = geotiff_tags(Georeference(100.5, 299.5, 1.0, (200, 300), epsg=32639), nodata=0)
    >>> [t[0] for t in tags]
    [33550, 33922, 34735, 42113]
    >>> tags[1][3], tags[2][3]
    ((0.0, 0.0, 0.0, 100.0, 300.0, 0.0), (1, 1, 0, 4, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 32639, 3076, 0, 1, 9001))
    """
    keys = [(_KEY_MODEL_TYPE, _MODEL_TYPE_PROJECTED), (_KEY_RASTER_TYPE, _RASTER_PIXEL_IS_AREA)]
    keys += crs_geo_keys(georef.crs)
    keys.append((_KEY_PROJ_LINEAR_UNITS, _UNIT_METRE))
    directory, doubles, text = [1, 1, 0, len(keys)], [], ""
    for key, value in sorted(keys):
        if isinstance(value, float):
            directory += [key, _TAG_GEO_DOUBLE_PARAMS, 1, len(doubles)]
            doubles.append(value)
        elif isinstance(value, str):
            value = value.replace("|", "/") + "|"
            directory += [key, _TAG_GEO_ASCII_PARAMS, len(value), len(text)]
            text += value
        else:
            directory += [key, 0, 1, value]
    xmin, _, _, ymax = georef.bounds
    tags = [
        (_TAG_MODEL_PIXEL_SCALE, "d", 3, (georef.cell_size, georef.cell_size, 0.0), True),
        (_TAG_MODEL_TIEPOINT, "d", 6, (0.0, 0.0, 0.0, xmin, ymax, 0.0), True),
        (_TAG_GEO_KEY_DIRECTORY, "H", len(directory), tuple(directory), True),
    ]
    if doubles:
        tags.append((_TAG_GEO_DOUBLE_PARAMS, "d", len(doubles), tuple(doubles), True))
    if text:
        tags.append((_TAG_GEO_ASCII_PARAMS, "s", 0, text, True))
    if nodata is not None:
        tags.append((TAG_GDAL_NODATA, "s", 0, nodata_text(nodata), True))
    return tags


def nodata_text(nodata: float) -> str:
    """GDAL_NODATA as text: ``"0"``, ``"-9999"``, ``"nan"``, ``"0.5"``."""
    v = float(nodata)
    if math.isnan(v):
        return "nan"
    return str(int(v)) if v == int(v) else repr(v)


# --------------------------------------------------------------------------- #
# Reading
# --------------------------------------------------------------------------- #


def georeference_from_tags(
    tags: dict, shape: tuple, path: PathLike = "raster", *, vertical_units: bool = False
) -> tuple[Georeference, float | None]:
    """Georeference and nodata value of a GeoTIFF from its tags.

    Accepts ModelPixelScaleTag + one ModelTiepointTag (at any raster position) or an
    axis-aligned ModelTransformationTag.  GTRasterTypeGeoKey selects the pixel
    registration: PixelIsArea (the default) puts raster position (i, j) at the upper-left
    *corner* of pixel (i, j); PixelIsPoint puts it at the pixel *centre*.  The CRS comes from
    :func:`crs_from_geo_keys` (an EPSG ProjectedCSTypeGeoKey also becomes ``epsg``).

    Parameters
    ----------
    tags : dict of int -> value
        Tag code -> value, as tifffile gives them.
    shape : tuple
        Shape of the raster (rows, cols, ...).
    path : str
        For messages.
    vertical_units : bool
        Also check that the heights' unit is known (:func:`height_factor`).

    Returns
    -------
    georef : Georeference
    nodata : float or None
        The GDAL_NODATA value, if the file has one.

    Raises
    ------
    RasterFormatError
        Missing or malformed georeference, rotation/shear, several tiepoints, non-square
        or south-up pixels, geographic coordinates or non-metre units, a GDAL_NODATA
        tag that is not a number.
    """
    path = Path(path)
    try:
        return _georeference(tags, shape, path, vertical_units)
    except RasterFormatError:
        raise
    except InputError as e:
        raise RasterFormatError(f"'{path}': {e}") from None
    except Exception as e:  # tag values of unexpected types in a damaged file
        raise RasterFormatError(f"'{path}': malformed georeference tags ({e.__class__.__name__}: {e})") from None


def _georeference(tags: dict, shape: tuple, path: Path, vertical_units: bool) -> tuple[Georeference, float | None]:
    keys = geo_keys(tags, path)
    raster_type = _check_geo_keys(keys, path)
    if vertical_units:
        height_factor(tags, path)
    sx, sy, i, j, x_tie, y_tie = _pixel_scale_and_tiepoint(tags, path)
    if not (sx > 0.0 and sy > 0.0):
        raise RasterFormatError(
            f"'{path}': pixel size ({sx!r}, {sy!r}) must be positive in X and Y (a north-up grid with row 0 north)"
        )
    if abs(sx - sy) > 1e-9 * sx:
        raise RasterFormatError(f"'{path}': non-square pixels {sx!r} x {sy!r} m are not supported")
    # Raster position of the centre of pixel (0, 0): (0.5, 0.5) for PixelIsArea, (0, 0) for PixelIsPoint.
    centre = 0.5 if raster_type == _RASTER_PIXEL_IS_AREA else 0.0
    x0, y0 = x_tie + (centre - i) * sx, y_tie - (centre - j) * sy
    if not all(math.isfinite(v) for v in (x0, y0, sx)):
        raise RasterFormatError(f"'{path}': the georeference gives a non-finite origin or cell size")
    georef = Georeference(x0, y0, sx, tuple(shape[:2]), crs=crs_from_geo_keys(keys))
    return georef, _nodata(tags, path)


def _nodata(tags: dict, path: Path) -> float | None:
    if TAG_GDAL_NODATA not in tags:
        return None
    text = str(tags[TAG_GDAL_NODATA]).strip().strip("\x00")
    try:
        return float(text)
    except ValueError:
        raise RasterFormatError(f"'{path}': GDAL_NODATA tag {text[:40]!r} is not a number") from None


def _check_geo_keys(keys: dict[int, object], path: Path) -> int:
    """The raster type of the GeoKeys; projected coordinates in metres only."""
    model = _short(keys, _KEY_MODEL_TYPE, _MODEL_TYPE_PROJECTED)
    if model != _MODEL_TYPE_PROJECTED:
        kind = "geographic (longitude/latitude)" if model == _MODEL_TYPE_GEOGRAPHIC else "non-projected"
        raise RasterFormatError(
            f"'{path}': the grid is in {kind} coordinates (GTModelTypeGeoKey = {keys[_KEY_MODEL_TYPE]}); "
            f"photolib needs projected coordinates in metres: reproject it first"
        )
    units = _short(keys, _KEY_PROJ_LINEAR_UNITS, _UNIT_METRE)
    if units == USER_DEFINED and keys.get(_KEY_PROJ_LINEAR_UNIT_SIZE) == 1.0:
        units = _UNIT_METRE
    if units != _UNIT_METRE:
        raise RasterFormatError(
            f"'{path}': ProjLinearUnitsGeoKey = {keys[_KEY_PROJ_LINEAR_UNITS]}, but only metres (9001) are supported"
        )
    raster_type = _short(keys, _KEY_RASTER_TYPE, _RASTER_PIXEL_IS_AREA)
    if raster_type not in (_RASTER_PIXEL_IS_AREA, _RASTER_PIXEL_IS_POINT):
        raise RasterFormatError(f"'{path}': unknown GTRasterTypeGeoKey value {raster_type} (1 = area, 2 = point)")
    return raster_type


def _floats(value: object, name: str, path: Path) -> np.ndarray:
    try:
        a = np.atleast_1d(np.asarray(value, dtype=np.float64)).ravel()
    except (TypeError, ValueError):
        raise RasterFormatError(f"'{path}': malformed {name}") from None
    if not np.isfinite(a).all():
        raise RasterFormatError(f"'{path}': {name} holds non-finite values")
    return a


def _pixel_scale_and_tiepoint(tags: dict, path: Path) -> tuple[float, ...]:
    """(sx, sy, i, j, X, Y): pixel size along X and (southwards) Y, and raster position (i, j) at (X, Y)."""
    scale, tiepoint = tags.get(_TAG_MODEL_PIXEL_SCALE), tags.get(_TAG_MODEL_TIEPOINT)
    transformation = tags.get(_TAG_MODEL_TRANSFORMATION)
    if transformation is not None:
        if scale is not None or tiepoint is not None:
            raise RasterFormatError(f"'{path}': has both ModelTransformationTag and ModelPixelScale/ModelTiepoint tags")
        m = _floats(transformation, "ModelTransformationTag", path)
        if m.size != 16:
            raise RasterFormatError(f"'{path}': ModelTransformationTag must hold 16 values, has {m.size}")
        m = m.reshape(4, 4).tolist()
        if m[0][1] != 0.0 or m[1][0] != 0.0:
            raise RasterFormatError(
                f"'{path}': the grid is rotated or sheared (ModelTransformationTag off-diagonal terms "
                f"{m[0][1]!r}, {m[1][0]!r}); only north-up grids are supported: resample it first (e.g. gdalwarp)"
            )
        return m[0][0], -m[1][1], 0.0, 0.0, m[0][3], m[1][3]
    if scale is None or tiepoint is None:
        raise RasterFormatError(
            f"'{path}' has no georeference: it needs ModelPixelScaleTag (33550) and ModelTiepointTag "
            f"(33922), or ModelTransformationTag (34264)"
        )
    scale = _floats(scale, "ModelPixelScaleTag", path)
    tiepoint = _floats(tiepoint, "ModelTiepointTag", path)
    if len(scale) < 2 or len(tiepoint) < 6 or len(tiepoint) % 6:
        raise RasterFormatError(
            f"'{path}': malformed ModelPixelScaleTag {shorten(tuple(scale.tolist()), 80)} or ModelTiepointTag "
            f"{shorten(tuple(tiepoint.tolist()), 80)}: expected (ScaleX, ScaleY[, ScaleZ]) and one (I, J, K, X, Y, Z)"
        )
    if len(tiepoint) > 6:
        raise RasterFormatError(
            f"'{path}': {len(tiepoint) // 6} tiepoints (a control-point georeference) are not supported; "
            f"only one tiepoint plus a pixel scale"
        )
    i, j, _, x_tie, y_tie, _ = (float(v) for v in tiepoint)
    return float(scale[0]), float(scale[1]), i, j, x_tie, y_tie
