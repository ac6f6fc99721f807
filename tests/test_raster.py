import numpy as np
import pytest
import tifffile

from photolib.demfile import read_geotiff_dem
from photolib.errors import ImageFileError, InputError, MemoryBudgetError, RasterFormatError
from photolib.grid import Georeference, epsg_from_crs
from photolib.raster import check_memory
from photolib.rasterfile import read_geotiff, read_image, read_world_file, world_file_path, write_geotiff, write_image

GEO = Georeference(x_origin=500_000.25, y_origin=4_100_000.75, cell_size=0.5, shape=(300, 517), epsg=32639)


def test_georeference_grid():
    g = Georeference.from_bounds(10.2, -3.0, 20.1, 7.4, 2.0)
    assert g.bounds == (10.0, -4.0, 22.0, 8.0) and g.shape == (6, 6)
    r, c = g.rowcol_of(*g.xy_of(np.array([0.0, 5.0, 2.5]), np.array([0.0, 3.0, 1.25])))
    assert np.allclose(r, [0, 5, 2.5]) and np.allclose(c, [0, 3, 1.25])
    X, Y = g.cell_centres()
    assert X[0] == 11.0 and Y[0] == 7.0 and np.allclose(np.diff(X), 2) and np.allclose(np.diff(Y), -2)
    # whole multiples stay as they are (no extra row from rounding)
    assert Georeference.from_bounds(0, 0, 4.7 * 100, 4.7 * 50, 4.7).shape == (50, 100)
    assert g.rows(2, 4).xy_of(0, 0) == g.xy_of(2, 0)
    with pytest.raises(InputError, match="xmin < xmax"):
        Georeference.from_bounds(5, 0, 1, 1, 1.0)
    with pytest.raises(InputError, match="cell size"):
        Georeference(0, 0, -1.0, (2, 2))


def _tags(path):
    with tifffile.TiffFile(path) as tif:
        page = tif.pages[0]
        return {t.code: t.value for t in page.tags}, page


@pytest.mark.parametrize(
    "dtype, bands, nodata", [(np.uint8, 1, 0), (np.uint16, 1, 65535), (np.uint8, 3, 0), (np.float32, 1, -9999.0)]
)
def test_geotiff_tags_read_back(tmp_path, dtype, bands, nodata):
    rng = np.random.default_rng(0)
    shape = GEO.shape + ((bands,) if bands > 1 else ())
    data = (rng.random(shape) * 250).astype(dtype)
    path = write_geotiff(tmp_path / "o.tif", data, GEO, nodata=nodata)
    tags, page = _tags(path)
    # the raw tags, as any GeoTIFF reader sees them
    assert tags[33550] == (0.5, 0.5, 0.0)  # ModelPixelScaleTag
    assert tags[33922] == (0.0, 0.0, 0.0, 500_000.0, 4_100_001.0, 0.0)  # raster (0,0) = UL corner
    keys = tags[34735]
    assert keys[:4] == (1, 1, 0, len(keys) // 4 - 1)
    entries = {keys[i]: keys[i + 3] for i in range(4, len(keys), 4)}
    assert entries == {1024: 1, 1025: 1, 3072: 32639, 3076: 9001}  # projected, PixelIsArea, EPSG, metre
    assert float(tags[42113].strip("\x00")) == nodata  # GDAL_NODATA
    assert tags[259] == 8 and page.is_tiled and (page.tilewidth, page.tilelength) == (256, 256)  # deflate, tiled
    back = read_geotiff(path)
    assert back.georef == GEO and back.nodata == nodata
    assert back.data.dtype == dtype and np.array_equal(back.data, data)


def test_world_file_by_hand(tmp_path):
    path = write_geotiff(tmp_path / "o.tif", np.zeros(GEO.shape, np.float32), GEO, nodata=-9999)
    A, D, B, E, C, F = (float(line) for line in world_file_path(path).read_text().split())
    assert read_world_file(world_file_path(path)) == (A, D, B, E, C, F)
    tags, _ = _tags(path)
    scale, tie = tags[33550], tags[33922]
    for row, col in [(0, 0), (299, 516), (17, 400)]:
        # world file: the centre of pixel (row, col)
        X, Y = A * col + B * row + C, D * col + E * row + F
        # GeoTIFF PixelIsArea: raster position (col + 0.5, row + 0.5) is that centre
        assert pytest.approx((tie[3] + (col + 0.5) * scale[0], tie[4] - (row + 0.5) * scale[1]), abs=1e-6) == (X, Y)
        assert pytest.approx(GEO.xy_of(row, col), abs=1e-6) == (X, Y)
    # photolib.dem's own GeoTIFF reader (written independently) agrees on the cell centres
    dem = read_geotiff_dem(path)
    assert (dem.x_origin, dem.y_origin, dem.cell_size, dem.epsg) == (C, F, A, 32639)


def test_independent_reader_rasterio(tmp_path):
    rasterio = pytest.importorskip("rasterio")
    path = write_geotiff(tmp_path / "o.tif", np.ones(GEO.shape, np.uint8), GEO, nodata=0)
    with rasterio.open(path) as ds:
        assert ds.crs.to_epsg() == 32639 and ds.nodata == 0
        assert ds.transform.a == 0.5 and ds.transform.c == 500_000.0 and ds.transform.f == 4_100_001.0
        assert ds.xy(0, 0) == pytest.approx(GEO.xy_of(0, 0))


def test_row_blocks_stream_into_tiles(tmp_path):
    g = Georeference(0.5, 99.5, 1.0, (300, 270))
    data = np.random.default_rng(1).integers(0, 255, (300, 270, 3), dtype=np.uint8)
    blocks = (data[s : s + n] for s, n in zip([0, 7, 100, 201], [7, 93, 101, 99]))
    a = write_geotiff(tmp_path / "a.tif", blocks, g, nodata=0, dtype=np.uint8, bands=3)
    b = write_geotiff(tmp_path / "b.tif", data, g, nodata=0)
    assert np.array_equal(read_geotiff(a).data, data) and a.read_bytes() == b.read_bytes()
    with pytest.raises(InputError, match="hold 299 rows, the raster has 300"):
        write_geotiff(tmp_path / "c.tif", iter([data[:299]]), g, dtype=np.uint8, bands=3)
    with pytest.raises(InputError, match="give dtype and bands"):
        write_geotiff(tmp_path / "c.tif", iter([data]), g)


def test_read_errors(tmp_path):
    with pytest.raises(ImageFileError, match="not found"):
        read_image(tmp_path / "none.png")
    bad = tmp_path / "bad.tif"
    bad.write_bytes(b"II*\x00garbage")
    with pytest.raises(ImageFileError, match="not a readable TIFF"):
        read_image(bad)
    bad.with_suffix(".jpg").write_text("not a jpeg")
    with pytest.raises(ImageFileError, match="cannot be decoded"):
        read_image(bad.with_suffix(".jpg"))
    plain = tmp_path / "plain.tif"
    tifffile.imwrite(plain, np.zeros((4, 4), np.uint8))
    with pytest.raises(RasterFormatError, match="no georeference"):
        read_geotiff(plain)
    tifffile.imwrite(plain, np.zeros((4, 4, 2), np.uint8), photometric="minisblack", planarconfig="contig")
    with pytest.raises(ImageFileError, match="grey .* or RGB"):
        read_image(plain)
    tifffile.imwrite(plain, np.zeros((4, 4), np.int8))
    with pytest.raises(ImageFileError, match="unsupported sample type int8"):
        read_image(plain)


@pytest.mark.parametrize("suffix", [".png", ".tif"])
def test_images_round_trip(tmp_path, suffix):
    rng = np.random.default_rng(2)
    for a in (
        rng.integers(0, 255, (30, 40), dtype=np.uint8),
        rng.integers(0, 255, (30, 40, 3), dtype=np.uint8),
        rng.integers(0, 65535, (30, 40), dtype=np.uint16),
    ):
        write_image(tmp_path / f"i{suffix}", a)
        b = read_image(tmp_path / f"i{suffix}")
        assert b.dtype == a.dtype and np.array_equal(a, b)
    rgba = rng.integers(0, 255, (5, 6, 4), dtype=np.uint8)
    tifffile.imwrite(tmp_path / "rgba.tif", rgba, photometric="rgb", extrasamples=["unassalpha"])
    assert np.array_equal(read_image(tmp_path / "rgba.tif"), rgba[..., :3])


def test_memory_budget(tmp_path):
    write_image(tmp_path / "i.tif", np.zeros((100, 100), np.uint8))
    with pytest.raises(MemoryBudgetError, match=r"needs about 10000 bytes but the memory budget is 1000 bytes"):
        read_image(tmp_path / "i.tif", max_bytes=1000)
    check_memory(10, "x", max_bytes=100)


def test_crs_strings():
    assert epsg_from_crs("epsg:2056") == 2056 and epsg_from_crs(None) is None
    with pytest.raises(InputError, match="EPSG:<code>"):
        epsg_from_crs("WGS 84 / UTM 39N")
