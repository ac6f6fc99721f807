"""Readers and writers on real files: JPEG/LZW/Deflate/PackBits images, GDAL-written DEMs, CRSs, damage.

The real data are orthority's NGI test files in data/ngi (see data/ngi/PROVENANCE.md): four
JPEG-compressed aerial photos and a float32 DEM written by GDAL with a compound CRS.
"""

import collections
import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import tifffile
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import photolib.raster as raster_module
from photolib.crs import CRS, parse_crs
from photolib.dem import DEM
from photolib.demfile import read_dem, read_geotiff_dem, write_esri_ascii, write_geotiff_dem
from photolib.errors import DemError, ImageFileError, InputError, MemoryBudgetError, RasterFormatError
from photolib.geotiff import geo_keys
from photolib.grid import Georeference
from photolib.rasterfile import read_geotiff, read_image, write_geotiff, write_image

REPO = Path(__file__).resolve().parents[1]
NGI = REPO / "data" / "ngi"
PHOTOS = sorted(NGI.glob("3324c_2015_1004_*_RGB.tif"))
NGI_CRS = (NGI / "ngi_xyz_opk.prj").read_text().strip()


def smooth(shape, dtype, top):
    """A smooth test image (JPEG keeps it well), grey or RGB."""
    y, x = np.mgrid[0 : shape[0], 0 : shape[1]]
    base = (np.sin(x / 15.0) * np.cos(y / 11.0) * 0.5 + 0.5) * top
    a = base if len(shape) == 2 else np.dstack([base, base[::-1], base[:, ::-1]])
    return a.astype(dtype)


# --------------------------------------------------------------------------- #
# Images: every compression, grey and RGB, 8 and 16 bit, strips and tiles
# --------------------------------------------------------------------------- #


@pytest.mark.parametrize("tile", [None, (32, 48)], ids=["strips", "tiles"])
@pytest.mark.parametrize("bits", [8, 16])
@pytest.mark.parametrize("bands", [1, 3], ids=["grey", "rgb"])
@pytest.mark.parametrize("compression", ["jpeg", "lzw", "deflate", "packbits", None])
def test_compressed_images(tmp_path, compression, bands, bits, tile):
    dtype = np.uint8 if bits == 8 else np.uint16
    # JPEG stores 16-bit samples as 12-bit JPEG: values below 4096
    top = 200 if bits == 8 else (4000 if compression == "jpeg" else 60000)
    a = smooth((70, 90) if bands == 1 else (70, 90, 3), dtype, top)
    path = tmp_path / "i.tif"
    tifffile.imwrite(path, a, compression=compression, tile=tile, photometric="rgb" if bands == 3 else "minisblack")
    b = read_image(path)
    assert b.dtype == dtype and b.shape == a.shape
    assert np.array_equal(b, tifffile.imread(path))
    if compression == "jpeg":
        assert np.abs(b.astype(float) - a).mean() < 0.02 * top
    else:
        assert np.array_equal(a, b)


def test_planar_and_palette_images(tmp_path):
    a = smooth((40, 50, 3), np.uint8, 250)
    tifffile.imwrite(
        tmp_path / "p.tif", np.moveaxis(a, -1, 0), photometric="rgb", planarconfig="separate", tile=(16, 16)
    )
    assert np.array_equal(read_image(tmp_path / "p.tif"), a)
    colormap = np.zeros((3, 256), np.uint16)
    colormap[:, 1] = (65535, 0, 0)
    colormap[:, 2] = (0, 0, 65535)
    tifffile.imwrite(
        tmp_path / "pal.tif", np.array([[0, 1], [2, 1]], np.uint8), photometric="palette", colormap=colormap
    )
    rgb = read_image(tmp_path / "pal.tif")
    assert rgb.dtype == np.uint8 and rgb[0, 1].tolist() == [255, 0, 0] and rgb[1, 0].tolist() == [0, 0, 255]
    tifffile.imwrite(tmp_path / "cmyk.tif", np.zeros((4, 4, 4), np.uint8), photometric="separated")
    with pytest.raises(ImageFileError, match="photometric interpretation SEPARATED"):
        read_image(tmp_path / "cmyk.tif")


@pytest.mark.parametrize("path", PHOTOS, ids=lambda p: p.name[-12:-8])
def test_real_ngi_photos(path):
    with tifffile.TiffFile(path) as tif:
        page = tif.pages[0]
        assert page.compression == 7 and page.is_tiled  # JPEG, tiled, YCbCr
        raw = page.asarray()
    image = read_image(path)
    assert image.shape == (1152, 640, 3) and image.dtype == np.uint8
    assert np.array_equal(image, raw) and 100 < image.mean() < 160
    # the photos carry a rotated ModelTransformationTag: not a map, and read_geotiff says so
    with pytest.raises(RasterFormatError, match="rotated or sheared"):
        read_geotiff(path)


# --------------------------------------------------------------------------- #
# DEMs as GDAL writes them
# --------------------------------------------------------------------------- #


def test_real_ngi_dem():
    path = NGI / "dem.tif"
    dem = read_dem(path)
    with tifffile.TiffFile(path) as tif:
        raw = tif.pages[0].asarray()
        tags = {t.code: t.value for t in tif.pages[0].tags}
    assert raw.dtype == np.float32 and raw.shape == (508, 327)
    assert dem.shape == (508, 327) and dem.cell_size == 24.0  # 327 x 508 cells of 24 m
    assert np.array_equal(dem.heights, raw.astype(np.float64))
    assert round(dem.min_height, 1) == 148.6 and round(dem.max_height, 1) == 781.3
    assert geo_keys(tags, path)[4099] == 32767  # VerticalUnitsGeoKey user-defined: metres
    # PixelIsArea tiepoint (-60454, -3723500) is the upper-left corner; the origin is the cell centre
    assert (dem.x_origin, dem.y_origin) == (-60454.0 + 12.0, -3723500.0 - 12.0)
    assert dem.crs == parse_crs(NGI_CRS) and dem.crs.lon_0 == 25.0 and dem.epsg is None


def write_raw_dem(
    path,
    data,
    keys=(),
    doubles=(),
    *,
    tiepoint=(0, 0, 0, 1000.0, 2000.0, 0),
    scale=(10.0, 10.0, 0.0),
    nodata=None,
    metadata=None,
    transformation=None,
    **kwargs,
):
    """A GeoTIFF written tag by tag, as other tools write them; ``keys`` are (key, value) GeoKeys."""
    directory = [1, 1, 0, len(keys)]
    for key, value in keys:
        directory += [key, 34736, 1, doubles.index(value)] if isinstance(value, float) else [key, 0, 1, value]
    tags = [(34735, "H", len(directory), directory, True)]
    if doubles:
        tags.append((34736, "d", len(doubles), doubles, True))
    if transformation is not None:
        tags.append((34264, "d", 16, transformation, True))
    else:
        tags += [(33550, "d", 3, scale, True), (33922, "d", 6, tiepoint, True)]
    if nodata is not None:
        tags.append((42113, "s", 0, nodata, True))
    if metadata is not None:
        tags.append((42112, "s", 0, metadata, True))
    tifffile.imwrite(path, data, photometric="minisblack", metadata=None, extratags=tags, **kwargs)


HEIGHTS = np.array([[100.0, 110.0, 120.0], [130.0, 140.0, 150.0]], np.float32)


def test_pixel_is_point_refers_to_the_cell_centre(tmp_path):
    # a hand-made file: 10 m cells whose upper-left cell centre is at (1005, 1995)
    write_raw_dem(tmp_path / "point.tif", HEIGHTS, [(1024, 1), (1025, 2)], tiepoint=(0, 0, 0, 1005.0, 1995.0, 0))
    write_raw_dem(tmp_path / "area.tif", HEIGHTS, [(1024, 1), (1025, 1)], tiepoint=(0, 0, 0, 1000.0, 2000.0, 0))
    point, area = read_dem(tmp_path / "point.tif"), read_dem(tmp_path / "area.tif")
    assert (point.x_origin, point.y_origin) == (1005.0, 1995.0) == (area.x_origin, area.y_origin)
    # the same tiepoint read as area would put the grid half a cell south-east
    write_raw_dem(tmp_path / "same.tif", HEIGHTS, [(1024, 1), (1025, 1)], tiepoint=(0, 0, 0, 1005.0, 1995.0, 0))
    shifted = read_dem(tmp_path / "same.tif")
    assert (shifted.x_origin - point.x_origin, shifted.y_origin - point.y_origin) == (5.0, -5.0)


def test_gdal_nodata_float32_tiled_deflate(tmp_path):
    h = np.full((40, 50), 321.5, np.float32)
    h[3, 4], h[10, 11] = -32767.0, np.nan
    write_raw_dem(
        tmp_path / "d.tif", h, [(1024, 1)], nodata="-32767", compression="deflate", predictor=3, tile=(16, 16)
    )
    dem = read_dem(tmp_path / "d.tif")
    assert dem.nodata == -32767.0 and dem.nodata_count == 2 and dem.max_height == 321.5
    write_raw_dem(tmp_path / "n.tif", h, [(1024, 1)], nodata="nan")
    nan_only = read_dem(tmp_path / "n.tif")  # GDAL_NODATA nan: only the NaN cell; -32767 is a height there
    assert nan_only.nodata_count == 1 and nan_only.min_height == -32767.0


def test_undeclared_no_data_is_not_a_height(tmp_path):
    h = HEIGHTS.copy()
    h[0, 1] = np.finfo(np.float32).min  # the usual float32 no-data value, here not declared
    write_raw_dem(tmp_path / "u.tif", h, [(1024, 1)])
    with pytest.raises(RasterFormatError, match=r"-3.40282e\+38 m is no terrain height.*gdal_edit.py -a_nodata"):
        read_dem(tmp_path / "u.tif")
    write_raw_dem(tmp_path / "d.tif", h, [(1024, 1)], nodata="-3.4028234663852886e+38")
    assert read_dem(tmp_path / "d.tif").nodata_count == 1


FT, US_FT = 0.3048, 1200.0 / 3937.0


@pytest.mark.parametrize(
    "keys, factor",
    [
        ([], 1.0),  # no vertical keys: metres
        ([(4096, 32767), (4099, 32767)], 1.0),  # compound CRS, user-defined vertical (GDAL): metres
        ([(4099, 9001)], 1.0),
        ([(4099, 9002)], FT),
        ([(4099, 9003)], US_FT),
        ([(4099, 9036)], 1000.0),
        ([(4096, 6360)], US_FT),  # NAVD88 height (ftUS), no units key
    ],
)
def test_vertical_units(tmp_path, keys, factor):
    write_raw_dem(tmp_path / "v.tif", HEIGHTS, [(1024, 1), *keys], nodata="-9999")
    dem = read_dem(tmp_path / "v.tif")
    assert np.allclose(dem.heights, HEIGHTS.astype(np.float64) * factor, rtol=1e-12)


def test_unknown_vertical_unit_and_gdal_scale_offset(tmp_path):
    write_raw_dem(tmp_path / "u.tif", HEIGHTS, [(1024, 1), (4099, 9999)])
    with pytest.raises(RasterFormatError, match=r"u.tif': VerticalUnitsGeoKey = 9999 is not a linear unit"):
        read_dem(tmp_path / "u.tif")
    ints = np.array([[1000, 1100], [-1, 1300]], np.int16)
    meta = (
        '<GDALMetadata><Item name="OFFSET" sample="0" role="offset">50</Item>'
        '<Item name="SCALE" sample="0" role="scale">0.1</Item></GDALMetadata>'
    )
    write_raw_dem(tmp_path / "s.tif", ints, [(1024, 1), (4099, 9002)], nodata="-1", metadata=meta)
    dem = read_dem(tmp_path / "s.tif")
    assert np.allclose(dem.heights[0], (ints[0] * 0.1 + 50) * FT) and dem.nodata_count == 1


def test_projected_crs_of_a_file(tmp_path):
    write_raw_dem(tmp_path / "e.tif", HEIGHTS, [(1024, 1), (3072, 32735)])
    dem = read_dem(tmp_path / "e.tif")
    assert dem.epsg == 32735 and dem.crs == parse_crs("+proj=utm +zone=35 +south +datum=WGS84")
    tm = [
        (1024, 1),
        (2048, 4326),
        (3072, 32767),
        (3074, 32767),
        (3075, 1),
        (3080, 31.0),
        (3082, 50000.0),
        (3092, 0.9999),
    ]
    write_raw_dem(tmp_path / "t.tif", HEIGHTS, tm, doubles=(31.0, 50000.0, 0.9999))
    crs = read_dem(tmp_path / "t.tif").crs
    assert crs.to_proj() == "+proj=tmerc +lat_0=0 +lon_0=31 +k=0.9999 +x_0=50000 +y_0=0 +datum=WGS84 +units=m"
    write_raw_dem(tmp_path / "lcc.tif", HEIGHTS, [(1024, 1), (3072, 32767), (3075, 8)])
    assert read_dem(tmp_path / "lcc.tif").crs is None  # a projection photolib cannot express: none


def test_rotated_grid_is_refused(tmp_path):
    rotated = (10.0, 0.5, 0, 1000.0, 0.5, -10.0, 0, 2000.0, 0, 0, 0, 0, 0, 0, 0, 1)
    write_raw_dem(tmp_path / "r.tif", HEIGHTS, [(1024, 1)], transformation=rotated)
    with pytest.raises(RasterFormatError, match=r"rotated or sheared .* 0.5, 0.5\); only north-up grids"):
        read_dem(tmp_path / "r.tif")


# --------------------------------------------------------------------------- #
# CRS: EPSG, PROJ and WKT, written as GeoKeys
# --------------------------------------------------------------------------- #

WKT1 = (
    'PROJCS["unknown",GEOGCS["unknown",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,'
    'AUTHORITY["EPSG","7030"]],AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],'
    'PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",25],'
    'PARAMETER["scale_factor",1],PARAMETER["false_easting",0],PARAMETER["false_northing",0],UNIT["metre",1],'
    'AXIS["Easting",EAST],AXIS["Northing",NORTH]]'
)
WKT2 = (
    'PROJCRS["unknown",BASEGEOGCRS["unknown",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,'
    '298.257223563,LENGTHUNIT["metre",1]],ID["EPSG",6326]],PRIMEM["Greenwich",0,ANGLEUNIT["degree",'
    '0.0174532925199433]]],CONVERSION["unknown",METHOD["Transverse Mercator",ID["EPSG",9807]],'
    'PARAMETER["Latitude of natural origin",0,ANGLEUNIT["degree",0.0174532925199433]],'
    'PARAMETER["Longitude of natural origin",25,ANGLEUNIT["degree",0.0174532925199433]],'
    'PARAMETER["Scale factor at natural origin",1,SCALEUNIT["unity",1]],'
    'PARAMETER["False easting",0,LENGTHUNIT["metre",1]],PARAMETER["False northing",0,LENGTHUNIT["metre",1]]],'
    'CS[Cartesian,2],AXIS["(E)",east,ORDER[1],LENGTHUNIT["metre",1]],AXIS["(N)",north,ORDER[2],LENGTHUNIT["metre",1]]]'
)
ESRI_UTM = (
    'PROJCS["WGS_1984_UTM_Zone_35S",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,'
    '298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],'
    'PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",10000000.0],PARAMETER["Central_Meridian",27.0],'
    'PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]'
)


def test_crs_texts():
    ngi = parse_crs(NGI_CRS)
    assert parse_crs(WKT1) == ngi == parse_crs(WKT2) and ngi.epsg is None
    assert parse_crs(ESRI_UTM).epsg == 32735 == parse_crs("EPSG:32735").epsg == parse_crs("+init=epsg:32735").epsg
    assert parse_crs("EPSG:2056") == CRS(epsg=2056) and parse_crs(None) is None
    assert parse_crs("+proj=utm +zone=17 +datum=NAD83").epsg == 26917
    assert parse_crs("+proj=tmerc +lon_0=33 +ellps=GRS80").ellipsoid == 7019
    refused = {
        "+proj=lcc +lat_1=33 +datum=WGS84": "projection 'lcc'",
        "+proj=tmerc +lon_0=25 +datum=WGS84 +units=us-ft": "units 'us-ft'",
        "+proj=tmerc +lon_0=25": "names no datum",
        "+proj=tmerc +lon_0=25 +ellps=bessel +towgs84=598.1,73.7,418.2": "towgs84",
        "+proj=tmerc +lon_0=25 +datum=WGS84 +lat_ts=3": r"\+lat_ts",
        'GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]]]': "not a projected CRS",
        WKT1.replace('UNIT["metre",1]', 'UNIT["foot",0.3048]'): "linear unit 'foot'",
        WKT1.replace("Transverse_Mercator", "Lambert_Conformal_Conic_2SP"): "lambertconformalconic2sp",
        "WGS 84 / UTM 39N": "not a CRS photolib can read",
        'PROJCS["a",': "malformed WKT",
    }
    for text, message in refused.items():
        with pytest.raises(InputError, match=message):
            parse_crs(text)


def test_user_defined_tmerc_written_as_geokeys(tmp_path):
    g = Georeference(-53000.5, -3730000.5, 1.0, (10, 12), crs=NGI_CRS)
    path = write_geotiff(tmp_path / "o.tif", np.ones((10, 12), np.uint8), g, nodata=0)
    with tifffile.TiffFile(path) as tif:
        tags = {t.code: t.value for t in tif.pages[0].tags}
    keys = geo_keys(tags, path)
    assert {k: keys[k] for k in (1024, 2048, 3072, 3074, 3075, 3076)} == {
        1024: 1,
        2048: 4326,
        3072: 32767,
        3074: 32767,
        3075: 1,
        3076: 9001,
    }
    assert (keys[3080], keys[3081], keys[3092], keys[3082], keys[3083]) == (25.0, 0.0, 1.0, 0.0, 0.0)
    back = read_geotiff(path)
    assert back.georef == g and back.georef.crs == parse_crs(NGI_CRS) and back.georef.epsg is None
    # the DEM writer carries the CRS too
    dem = DEM(HEIGHTS, 1005.0, 1995.0, 10.0, crs=NGI_CRS)
    write_geotiff_dem(dem, tmp_path / "d.tif", dtype="float32")
    assert read_dem(tmp_path / "d.tif").crs == dem.crs
    with pytest.raises(InputError, match="disagree"):
        Georeference(0, 0, 1, (2, 2), epsg=32639, crs=NGI_CRS)


def gdal_dem(rasterio, path, crs, **tags):
    """A 3 x 4 float32 DEM of 10 m cells written by GDAL (upper-left corner at 1000, 2000)."""
    transform = rasterio.Affine(10.0, 0.0, 1000.0, 0.0, -10.0, 2000.0)
    options = dict(driver="GTiff", width=4, height=3, count=1, dtype="float32", crs=crs, transform=transform)
    with rasterio.open(path, "w", **options) as ds:
        ds.update_tags(**tags)
        ds.write(np.full((1, 3, 4), 100.0, np.float32))
    return path


def test_rasterio_reads_the_ngi_crs_and_transform(tmp_path):
    rasterio = pytest.importorskip("rasterio")
    g = Georeference(-53000.5, -3730000.5, 2.0, (30, 40), crs=NGI_CRS)
    path = write_geotiff(tmp_path / "ngi.tif", np.full((30, 40), 7, np.uint8), g, nodata=0)
    with rasterio.open(path) as ds:
        crs = ds.crs.to_dict()
        assert crs["proj"] == "tmerc" and crs["lon_0"] == 25 and crs["lat_0"] == 0 and crs["k"] == 1
        assert crs.get("datum") == "WGS84" or crs.get("ellps") == "WGS84"
        assert ds.crs.to_epsg() is None and ds.nodata == 0
        assert tuple(ds.transform)[:6] == (2.0, 0.0, -53001.5, 0.0, -2.0, -3729999.5)
        assert ds.xy(0, 0) == pytest.approx(g.xy_of(0, 0))
    # and the other way: a file GDAL writes with the same CRS reads back as photolib's
    dem = read_dem(gdal_dem(rasterio, tmp_path / "gdal.tif", NGI_CRS))
    assert dem.crs == parse_crs(NGI_CRS) and (dem.x_origin, dem.y_origin) == (1005.0, 1995.0)
    # GDAL's PixelIsPoint: the tiepoint at the cell centre, and the same cell centres
    gdal_dem(rasterio, tmp_path / "point.tif", "EPSG:32735", AREA_OR_POINT="Point")
    with tifffile.TiffFile(tmp_path / "point.tif") as tif:
        assert geo_keys({t.code: t.value for t in tif.pages[0].tags})[1025] == 2
    point = read_dem(tmp_path / "point.tif")
    assert (point.x_origin, point.y_origin, point.epsg) == (1005.0, 1995.0, 32735)


# --------------------------------------------------------------------------- #
# Size guards and damaged files
# --------------------------------------------------------------------------- #


def sparse_tiff(path, width, height, *, bits=64, sample_format=3, samples=1):
    """A TIFF header announcing a huge image whose single strip is sparse (offset 0, 0 bytes)."""
    entries = [
        (256, 4, 1, width),
        (257, 4, 1, height),
        (258, 3, 1, bits),
        (259, 3, 1, 1),
        (262, 3, 1, 1 if samples == 1 else 2),
        (273, 4, 1, 0),
        (277, 3, 1, samples),
        (278, 4, 1, height),
        (279, 4, 1, 0),
        (339, 3, 1, sample_format),
        (33550, 12, 3, None),
        (33922, 12, 6, None),
    ]
    doubles = struct.pack("<9d", 1.0, 1.0, 0.0, 0, 0, 0, 0.0, 0.0, 0)
    data_offset = 8 + 2 + 12 * len(entries) + 4
    ifd = struct.pack("<H", len(entries))
    for tag, kind, count, value in entries:
        if value is None:
            value = data_offset + (0 if tag == 33550 else 24)
        ifd += (
            struct.pack("<HHIHH", tag, kind, count, value, 0)
            if kind == 3
            else struct.pack("<HHII", tag, kind, count, value)
        )
    path.write_bytes(b"II*\x00" + struct.pack("<I", 8) + ifd + struct.pack("<I", 0) + doubles)
    return path


def test_a_huge_sparse_dem_is_refused_from_its_header(tmp_path, monkeypatch):
    monkeypatch.setattr(raster_module, "available_memory", lambda: 16 << 30)
    path = sparse_tiff(tmp_path / "huge.tif", 100_000, 100_000)
    assert path.stat().st_size < 1000
    start = time.perf_counter()
    with pytest.raises(MemoryBudgetError, match=r"huge.tif' needs about 240.00 GB but the memory budget is 8.59 GB"):
        read_dem(path)
    assert time.perf_counter() - start < 5
    with pytest.raises(MemoryBudgetError, match=r"cut the DEM"):
        read_geotiff_dem(path, max_bytes=1 << 20)
    rgb = sparse_tiff(tmp_path / "huge_rgb.tif", 100_000, 100_000, bits=8, sample_format=1, samples=3)
    with pytest.raises(MemoryBudgetError, match=r"image '.*huge_rgb.tif' needs about 30.00 GB"):
        read_image(rgb)


def small_photo(folder):
    """A crop of a real NGI photo as a small JPEG-compressed tiled TIFF."""
    path = Path(folder) / "small_jpeg.tif"
    crop = read_image(PHOTOS[0])[:64, :96]
    tifffile.imwrite(path, crop, photometric="rgb", compression="jpeg", tile=(32, 32))
    return path


@pytest.fixture(scope="module")
def damage_sources(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sources")
    return {
        "terrain_dem": (REPO / "data" / "terrain_dem.tif", read_dem),
        "ngi_dem": (NGI / "dem.tif", read_dem),
        "jpeg_image": (small_photo(folder), read_image),
    }


CLEAR = (RasterFormatError, ImageFileError, MemoryBudgetError, DemError)


def test_damaged_files_name_the_file(tmp_path, damage_sources, capfd):
    for name, (source, read) in damage_sources.items():
        raw = source.read_bytes()
        for label, data in [
            ("5 bytes", raw[:5]),
            ("half", raw[: len(raw) // 2]),
            ("header", raw[:4] + b"\xff" * 60 + raw[64:]),
        ]:
            path = tmp_path / f"{name}_{label.replace(' ', '_')}.tif"
            path.write_bytes(data)
            with pytest.raises(CLEAR) as info:
                read(path)
            assert str(path) in str(info.value), (name, label, info.value)
    out, err = capfd.readouterr()
    assert err == "" and out == ""  # no tifffile log lines, no warnings


def damaged(raw, cut, flips):
    data = bytearray(raw if cut is None else raw[: int(cut * len(raw))])
    for region, where, bit in flips:
        if not data:
            break
        span = min(len(data), 1024)
        pos = {"head": int(where * span), "tail": len(data) - 1 - int(where * span), "any": int(where * len(data))}[
            region
        ]
        data[min(pos, len(data) - 1)] ^= 1 << bit
    return bytes(data)


CAMPAIGN = collections.Counter()
EXAMPLES = int(os.environ.get("PHOTOLIB_CAMPAIGN_EXAMPLES", "150"))


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
@given(
    name=st.sampled_from(["terrain_dem", "ngi_dem", "jpeg_image"]),
    cut=st.one_of(st.none(), st.floats(0.0, 1.0)),
    flips=st.lists(
        st.tuples(st.sampled_from(["head", "tail", "any"]), st.floats(0.0, 0.999), st.integers(0, 7)), max_size=6
    ),
)
def test_campaign_truncations_and_bit_flips(damage_sources, name, cut, flips):
    """Read either succeeds or raises a photolib error naming the file; never anything else."""
    source, read = damage_sources[name]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / source.name
        path.write_bytes(damaged(source.read_bytes(), cut, flips))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                read(path)
            except CLEAR as e:
                assert str(path) in str(e)
                CAMPAIGN[(name, "clear error")] += 1
            else:
                CAMPAIGN[(name, "read")] += 1
        assert not caught, [str(w.message) for w in caught]


def test_campaign_counts():
    """The counts of the campaign above (printed with -s; PHOTOLIB_CAMPAIGN_EXAMPLES sets its size)."""
    print("\ncampaign:", json.dumps({f"{k[0]} {k[1]}": v for k, v in sorted(CAMPAIGN.items())}))
    if CAMPAIGN:
        assert sum(CAMPAIGN.values()) >= EXAMPLES
        assert any(k[1] == "clear error" for k in CAMPAIGN) and any(k[1] == "read" for k in CAMPAIGN)


# --------------------------------------------------------------------------- #
# Atomic writes and interrupts
# --------------------------------------------------------------------------- #


def test_failed_writes_leave_the_earlier_files(tmp_path):
    g = Georeference(0.5, 99.5, 1.0, (300, 270))
    data = np.random.default_rng(1).integers(0, 255, (300, 270), dtype=np.uint8)
    good = write_geotiff(tmp_path / "o.tif", data, g, nodata=0)
    before = good.read_bytes(), good.with_suffix(".tfw").read_bytes()

    def failing():
        yield data[:100]
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_geotiff(good, failing(), g, dtype=np.uint8, bands=1)
    with pytest.raises(InputError, match="hold 100 rows"):
        write_geotiff(good, iter([data[:100]]), g, dtype=np.uint8, bands=1)
    assert (good.read_bytes(), good.with_suffix(".tfw").read_bytes()) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.tfw", "o.tif"]
    dem = DEM(HEIGHTS, 0.0, 10.0, 10.0)
    for writer, name in ((write_geotiff_dem, "d.tif"), (write_esri_ascii, "d.asc")):
        writer(dem, tmp_path / name)
        mode = (tmp_path / name).stat().st_mode & 0o777
        assert mode == 0o666 & ~_umask()
    write_image(tmp_path / "i.png", data)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.asc", "d.tif", "i.png", "o.tfw", "o.tif"]


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


INTERRUPTED = textwrap.dedent(
    """
    import sys
    import numpy as np
    from photolib import Camera, Photo, Sensor
    from photolib.rectify import rectify_object_space
    photo = Photo(Camera(0, 0, 100.0), 0, 0, 0, 500, 500, 1200)
    image = np.random.default_rng(0).integers(0, 255, (400, 400), dtype=np.uint8)
    print("ready", flush=True)
    rectify_object_space(photo, Sensor(400, 400, 0.1), image, height=0.0, gsd=0.05, out=sys.argv[1],
                         mask_out=sys.argv[2], block_rows=16, threads=2)
    print("finished", flush=True)
    """
)


def test_sigint_during_a_streamed_write_with_a_mask(tmp_path):
    """Ctrl-C stops the writer threads promptly, removes the temporaries and keeps the earlier files."""
    for name in ("o.tif", "o.tfw", "m.tif", "m.tfw"):
        (tmp_path / name).write_text(f"earlier {name}")
    script = tmp_path / "run.py"
    script.write_text(INTERRUPTED)
    proc = subprocess.Popen(
        [sys.executable, str(script), str(tmp_path / "o.tif"), str(tmp_path / "m.tif")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    try:
        assert proc.stdout.readline().strip() == "ready"
        deadline = time.monotonic() + 120
        while not list(tmp_path.glob(".m.tif.*")) and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)  # both writes under way
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert time.monotonic() - sent < 10, "the process did not stop promptly"
    assert "finished" not in out and proc.returncode != 0 and "KeyboardInterrupt" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.tfw", "m.tif", "o.tfw", "o.tif", "run.py"]
    for name in ("o.tif", "o.tfw", "m.tif", "m.tfw"):
        assert (tmp_path / name).read_text() == f"earlier {name}"
