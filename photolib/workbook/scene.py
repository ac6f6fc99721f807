"""A synthetic but realistic test scene: ground texture, ridge DEM and rendered aerial photos.

Rectification and orthophotos are judged by what they do to straight lines, right
angles and fine detail.  :func:`ground_texture` paints a deterministic ground image on
any north-up grid: fields on a rotated grid with dark hedges along their (straight)
edges and crop stripes inside, a 100 m survey grid of thin dark lines along X and Y,
three straight roads, trees, and noise at three scales from ``detail`` metres up.
Every value depends on the ground position only (never on the window or the cell size
asked for), so two windows agree where they overlap and a test can build just the
piece it needs.

:func:`synthetic_photo` renders what a camera sees: for every pixel centre it follows
the image ray to the first crossing with the DEM (:func:`photolib.monoplot.monoplot_robust`,
block by block) and samples the texture there bilinearly.  Pixels whose ray leaves the
DEM or the texture get the nodata value.  The renderer is therefore the exact inverse
of an orthophoto of the same DEM, which lets the tests close the loop.

:func:`ridge_dem` is a terrain whose hidden ground can be computed by hand.

Examples
--------
>>> from photolib import Georeference
>>> t = ground_texture(Georeference(1000.5, 999.5, 1.0, (4, 5)))
>>> t.dtype, t.shape
(dtype('uint8'), (4, 5))
>>> bool((ground_texture(Georeference(1001.5, 998.5, 1.0, (2, 2))) == t[1:3, 1:3]).all())  # window-independent
True
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from photolib import (
    DEM,
    Georeference,
    InputError,
    Photo,
    Project,
    Sensor,
    load_project,
    monoplot_robust,
    read_dem,
    read_geotiff,
    read_image,
    resample,
    write_geotiff,
    write_image,
)
from photolib._blocks import block_starts
from photolib._checks import positive_number
from photolib.raster import check_memory
from photolib.visibility import footprint_on_dem

from .datasets import data_path

__all__ = [
    "ground_texture",
    "synthetic_photo",
    "SyntheticPhoto",
    "ridge_dem",
    "photo_footprint_bounds",
    "texture_for_photo",
    "truth_on",
    "Scene",
    "scene_photo",
    "load_scene",
    "cache_dir",
    "SEED",
]

#: Default seed of the texture.
SEED = 20260505

# Texture layout, m.
_FIELD_ANGLE = np.radians(17.0)  # field grid rotation (anticlockwise from X)
_FIELD_SIZE = (120.0, 80.0)  # field length along / across the rotated axes
_GRID_SPACING = 100.0  # survey grid lines along X and Y
_TREE_CELL = 25.0  # at most one tree per 25 m x 25 m cell
_ROADS = ((1100.0, 900.0, 32.0), (1500.0, 600.0, 101.0), (700.0, 1300.0, -8.0))  # through (X, Y) m, at deg from X


def _mix(h):
    """SplitMix64 finaliser on uint64 arrays (wrapping arithmetic)."""
    h = np.asarray(h, dtype=np.uint64)
    h = (h ^ (h >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    h = (h ^ (h >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return h ^ (h >> np.uint64(31))


def _hash01(i, j, seed):
    """Uniform numbers in [0, 1) for integer lattice points (i, j): deterministic, window-independent."""
    i = np.asarray(i, dtype=np.int64).astype(np.uint64)
    j = np.asarray(j, dtype=np.int64).astype(np.uint64)
    salt = np.uint64((int(seed) * 0x632BE59BD9B4E019) % (1 << 64))
    h = _mix(i * np.uint64(0x9E3779B97F4A7C15) + _mix(j + salt))
    return (h >> np.uint64(11)).astype(np.float64) / float(1 << 53)


def _value_noise(X, Y, scale, seed):
    """Value noise in [-0.5, 0.5) on the grid X (cols,) x Y (rows,), smoothstep between lattice values."""
    u, v = X / scale, Y / scale
    i0, j0 = np.floor(u).astype(np.int64), np.floor(v).astype(np.int64)
    fu, fv = u - i0, v - j0
    su, sv = fu * fu * (3 - 2 * fu), fv * fv * (3 - 2 * fv)
    ib, jb = i0.min(), j0.min()
    lattice = _hash01(np.arange(ib, i0.max() + 2)[None, :], np.arange(jb, j0.max() + 2)[:, None], seed) - 0.5
    a, b = (j0 - jb)[:, None], (i0 - ib)[None, :]
    top = lattice[a, b] * (1 - su) + lattice[a, b + 1] * su
    bottom = lattice[a + 1, b] * (1 - su) + lattice[a + 1, b + 1] * su
    return top * (1 - sv[:, None]) + bottom * sv[:, None]


def _line(distance, width):
    """Soft line profile, 1 on the line, ~0 beyond ``width`` (Gaussian, band-limited)."""
    return np.exp(-((distance / (0.6 * width)) ** 2))


def _texture_block(X, Y, detail, seed):
    """Grey values (float64, 0..255) on the grid X (cols,) x Y (rows,)."""
    Xg, Yg = X[None, :], Y[:, None]
    c, s = np.cos(_FIELD_ANGLE), np.sin(_FIELD_ANGLE)
    a = Xg * c + Yg * s  # along the field rows
    b = -Xg * s + Yg * c
    fa, fb = np.floor(a / _FIELD_SIZE[0]), np.floor(b / _FIELD_SIZE[1])
    ia, ib = fa.astype(np.int64), fb.astype(np.int64)
    a0, b0 = ia.min(), ib.min()
    na, nb = ia.max() - a0 + 1, ib.max() - b0 + 1
    ja, jb = np.arange(a0, a0 + na), np.arange(b0, b0 + nb)
    grey = 70 + 120 * _hash01(ja[None, :], jb[:, None], seed + 1)
    kind = _hash01(ja[None, :], jb[:, None], seed + 2)
    k = (ib - b0, ia - a0)
    value = grey[k]
    # crop stripes in most fields, along or across the field (straight, parallel lines)
    period = max(6.0 * detail, 3.0)
    along = kind[k] < 0.45
    across = (kind[k] >= 0.45) & (kind[k] < 0.8)
    value = value + 12 * np.sin(2 * np.pi * np.where(along, b, a) / period) * (along | across)
    # hedges along every field edge (distance to the nearest edge of the rotated cell)
    da = np.minimum(a - fa * _FIELD_SIZE[0], (fa + 1) * _FIELD_SIZE[0] - a)
    db = np.minimum(b - fb * _FIELD_SIZE[1], (fb + 1) * _FIELD_SIZE[1] - b)
    hedge = _line(np.minimum(da, db), max(2.0, 1.5 * detail))
    value = value + (45 - value) * hedge
    # survey grid along X and Y
    gx = np.abs(Xg - _GRID_SPACING * np.round(Xg / _GRID_SPACING))
    gy = np.abs(Yg - _GRID_SPACING * np.round(Yg / _GRID_SPACING))
    grid = _line(np.minimum(gx, gy), max(1.2, 1.5 * detail))
    value = value + (25 - value) * grid
    # roads: light surface with soft shoulders
    for xr, yr, angle in _ROADS:
        t = np.radians(angle)
        dist = np.abs(-(Xg - xr) * np.sin(t) + (Yg - yr) * np.cos(t))
        half = max(4.0, 2.0 * detail)
        road = np.clip((half + detail - dist) / max(detail, 1e-9), 0.0, 1.0)
        road = road * road * (3 - 2 * road)
        value = value + (215 - value) * road
    # trees: dark round crowns, at most one per 25 m cell
    ti, tj = np.floor(X / _TREE_CELL).astype(np.int64), np.floor(Y / _TREE_CELL).astype(np.int64)
    tib, tjb = ti.min(), tj.min()
    li, lj = np.arange(tib, ti.max() + 1)[None, :], np.arange(tjb, tj.max() + 1)[:, None]
    present = _hash01(li, lj, seed + 3) < 0.3
    radius = max(1.5, detail) + 2.5 * _hash01(li, lj, seed + 4)
    cx = li * _TREE_CELL + radius + (_TREE_CELL - 2 * radius) * _hash01(li, lj, seed + 5)
    cy = lj * _TREE_CELL + radius + (_TREE_CELL - 2 * radius) * _hash01(li, lj, seed + 6)
    kk = ((tj - tjb)[:, None], (ti - tib)[None, :])
    d = np.hypot(Xg - cx[kk], Yg - cy[kk]) / radius[kk]
    crown = present[kk] * np.exp(-(d**4))
    value = value + (35 - value) * crown
    # noise at three scales
    for n, (scale, amp) in enumerate(((1.0, 28.0), (4.0, 20.0), (16.0, 16.0))):
        value = value + amp * _value_noise(X, Y, scale * detail, seed + 10 + n)
    return np.clip(value, 0.0, 255.0)


def ground_texture(
    georef: Georeference, *, detail: float = 1.0, seed: int = SEED, block_rows: int | None = None
) -> np.ndarray:
    """The synthetic ground texture on a north-up grid.

    Parameters
    ----------
    georef : photolib.raster.Georeference
        Where to evaluate it: the cell centres.
    detail : float
        Finest feature size, m (noise scale, line widths); use about twice the cell
        size (or the photo's GSD) to keep the texture free of aliasing.
    seed : int
        Any integer; the same seed gives the same texture.
    block_rows : int, optional
        Rows evaluated at once (default: about 128 k cells, i.e. bounded memory).

    Returns
    -------
    ndarray of uint8, shape georef.shape
        Grey values.  Deterministic: a function of (X, Y, detail, seed) only.

    Examples
    --------
    >>> from photolib import Georeference
    >>> t = ground_texture(Georeference(0.5, 199.5, 1.0, (200, 200)), detail=2.0)
    >>> bool(t.std() > 20)     # plenty of contrast
    True
    """
    detail = positive_number(detail, "detail", unit="m")
    check_memory(georef.size, f"a {georef.shape[0]} x {georef.shape[1]} texture")
    X, Y = georef.cell_centres()
    block_rows = max(1, (1 << 17) // X.size) if block_rows is None else int(block_rows)
    out = np.empty(georef.shape, dtype=np.uint8)
    for s in block_starts(georef.shape[0], block_rows):
        out[s : s + block_rows] = np.rint(_texture_block(X, Y[s : s + block_rows], detail, int(seed)))
    return out


def photo_footprint_bounds(
    photo: Photo, sensor: Sensor, dem: DEM, *, margin: float = 0.0
) -> tuple[float, float, float, float]:
    """Bounding box (xmin, ymin, xmax, ymax), m, of a photo's footprint on the DEM (edge rays).

    Rays that miss the DEM are ignored; raises nothing as long as one edge ray hits it.
    """
    ground, status = footprint_on_dem(photo, sensor, dem, spacing=8.0)
    ok = status == "ok"
    if not ok.any():
        raise InputError(f"no edge ray of photo {photo.name!r} reaches the DEM")
    g = ground[ok]
    return (g[:, 0].min() - margin, g[:, 1].min() - margin, g[:, 0].max() + margin, g[:, 1].max() + margin)


def texture_for_photo(
    photo: Photo,
    sensor: Sensor,
    dem: DEM,
    *,
    cell: float | None = None,
    detail: float | None = None,
    seed: int = SEED,
) -> tuple[np.ndarray, Georeference]:
    """The texture on the part of the DEM that a photo sees (its footprint plus a margin).

    Parameters
    ----------
    photo : Photo
    sensor : Sensor
    dem : DEM
    cell : float, optional
        Texture cell size, m (default: half the photo's nominal GSD at the DEM's mean
        height, at least 0.5 m).
    detail : float, optional
        Finest feature size, m (default: twice ``cell``).
    seed : int

    Returns
    -------
    texture : ndarray of uint8
    georef : Georeference
    """
    if cell is None:
        gsd = sensor.pixel_size * (photo.Z0 - dem.mean_height) / photo.camera.f
        cell = max(0.5, 0.5 * gsd)
    detail = 2.0 * cell if detail is None else detail
    bounds = photo_footprint_bounds(photo, sensor, dem, margin=4 * cell + 2 * dem.cell_size)
    georef = Georeference.from_bounds(*bounds, cell)
    return ground_texture(georef, detail=detail, seed=seed), georef


def truth_on(georef: Georeference, texture: np.ndarray, texture_georef: Georeference) -> tuple[np.ndarray, np.ndarray]:
    """The ground truth on another grid: the texture resampled bilinearly at the grid's cell centres.

    What a perfect rectification or orthophoto on ``georef`` would show, to compare one with.

    Parameters
    ----------
    georef : Georeference
        The grid to resample onto (e.g. a rectification's or an orthophoto's ``georef``).
    texture : ndarray, shape texture_georef.shape
        The ground texture (:func:`ground_texture`, or ``Scene.texture``).
    texture_georef : Georeference
        Where the texture's cells are.

    Returns
    -------
    values : ndarray, shape georef.shape
        Grey values (:func:`photolib.rectify.resample`, bilinear: the texture's type, 0 where not ``ok``).
    ok : ndarray of bool, shape georef.shape
        Cell centres inside the texture's area.

    Examples
    --------
    >>> tex_ref = Georeference(0.5, 99.5, 1.0, (100, 100))
    >>> tex = ground_texture(tex_ref, detail=2.0)
    >>> v, ok = truth_on(Georeference(10.5, 89.5, 1.0, (3, 4)), tex, tex_ref)   # cells on texture cells
    >>> bool(ok.all()), bool((v == tex[10:13, 10:14]).all())
    (True, True)
    >>> v, ok = truth_on(Georeference(99.75, 50.0, 1.0, (1, 2)), tex, tex_ref)  # the second centre is outside
    >>> ok.tolist()
    [[True, False]]
    """
    X, Y = georef.cell_centres()
    r, c = np.broadcast_arrays(*texture_georef.rowcol_of(X[None, :], Y[:, None]))
    return resample(texture, r, c, "bilinear")


@dataclass
class SyntheticPhoto:
    """A rendered aerial photo.

    Attributes
    ----------
    image : ndarray of uint8, shape (H, W)
        Grey values; ``nodata`` where the ray leaves the DEM or the texture (a valid
        pixel that would equal ``nodata`` is raised by one grey level).
    valid : ndarray of bool, shape (H, W)
    nodata : int
    ground : ndarray, shape (H, W, 3) or None
        The ground point seen by each pixel, m (NaN where not valid), if kept.
    """

    image: np.ndarray
    valid: np.ndarray
    nodata: int
    ground: np.ndarray | None = None


def synthetic_photo(
    photo: Photo,
    sensor: Sensor,
    dem: DEM,
    texture: np.ndarray,
    texture_georef: Georeference,
    *,
    nodata: int = 0,
    block_rows: int | None = None,
    keep_ground: bool = False,
) -> SyntheticPhoto:
    """Render the photo a camera takes of the textured DEM.

    For every pixel centre (row, col): photo coordinates by the sensor, the first
    crossing of the image ray with the DEM by :func:`~photolib.monoplot.monoplot_robust`
    (bilinear DEM), and the texture's grey value there by bilinear interpolation
    (:func:`scipy.ndimage.map_coordinates`, order 1).  Point sampling: the texture should
    carry no detail finer than about two pixels' footprint (see ``detail`` of
    :func:`ground_texture`), or the photo aliases.

    Parameters
    ----------
    photo : Photo
    sensor : Sensor
    dem : DEM
    texture : ndarray of uint8, shape texture_georef.shape
    texture_georef : Georeference
    nodata : int
        Grey value of pixels that see no textured ground (0..255).
    block_rows : int, optional
        Image rows rendered at once (default: about 64 k pixels per block).
    keep_ground : bool
        Also return the ground point of every pixel (H x W x 3 float64).

    Returns
    -------
    SyntheticPhoto

    Examples
    --------
    >>> from photolib.orientation import Camera, Photo
    >>> from photolib import Georeference
    >>> dem = DEM.from_function(lambda X, Y: 0 * X + 100.0, x_origin=0.0, y_origin=200.0,
    ...                         cell_size=10.0, shape=(21, 21))
    >>> tex_ref = Georeference(0.5, 199.5, 1.0, (200, 200))
    >>> tex = ground_texture(tex_ref, detail=2.0)
    >>> ph = Photo(Camera(0, 0, 100.0), 0, 0, 0, 100.0, 100.0, 600.0)
    >>> shot = synthetic_photo(ph, Sensor(20, 20, 1.0), dem, tex, tex_ref)   # 5 m pixels
    >>> shot.image.shape, bool(shot.valid.all())
    ((20, 20), True)
    >>> # pixel (3, 4): x = (4.5 - 10) mm, y = (10 - 3.5) mm, i.e. X = 72.5 m, Y = 132.5 m = texture cell [67, 72]
    >>> int(shot.image[3, 4]) == int(tex[67, 72])
    True
    """
    if not isinstance(photo, Photo) or not isinstance(sensor, Sensor) or not isinstance(dem, DEM):
        raise InputError("synthetic_photo needs a Photo, a Sensor and a DEM")
    texture = np.asarray(texture)
    if texture.shape != texture_georef.shape:
        raise InputError(f"texture shape {texture.shape} differs from its georeference {texture_georef.shape}")
    nodata = int(nodata)
    if not 0 <= nodata <= 255:
        raise InputError(f"nodata must be a grey value 0..255, got {nodata}")
    H, W = sensor.shape
    check_memory(H * W * (2 + (24 if keep_ground else 0)), f"a {W} x {H} synthetic photo")
    block_rows = max(1, 65536 // W) if block_rows is None else int(block_rows)
    image = np.full((H, W), nodata, dtype=np.uint8)
    valid = np.zeros((H, W), dtype=bool)
    ground = np.full((H, W, 3), np.nan) if keep_ground else None
    tex = texture.astype(np.float32)
    cols = np.arange(W, dtype=float)
    for r0 in block_starts(H, block_rows):
        rows = np.arange(r0, min(H, r0 + block_rows), dtype=float)
        rr, cc = np.meshgrid(rows, cols, indexing="ij")
        xy = np.column_stack([a.ravel() for a in sensor.pixel_to_photo(rr, cc)])
        hit = monoplot_robust(photo, dem, xy, errors="flag")
        ok = hit.status == "ok"
        g = hit.ground
        tr, tc = texture_georef.rowcol_of(np.where(ok, g[:, 0], 0.0), np.where(ok, g[:, 1], 0.0))
        ok &= (tr >= 0) & (tr <= tex.shape[0] - 1) & (tc >= 0) & (tc <= tex.shape[1] - 1)
        v = ndimage.map_coordinates(tex, [np.where(ok, tr, 0.0), np.where(ok, tc, 0.0)], order=1, mode="nearest")
        v = np.rint(v).astype(np.uint8)
        v[ok & (v == nodata)] = nodata + 1 if nodata < 255 else nodata - 1
        blk = slice(r0, r0 + rows.size)
        image[blk] = np.where(ok, v, nodata).reshape(rows.size, W)
        valid[blk] = ok.reshape(rows.size, W)
        if keep_ground:
            ground[blk] = np.where(ok[:, None], g, np.nan).reshape(rows.size, W, 3)
    return SyntheticPhoto(image=image, valid=valid, nodata=nodata, ground=ground)


def ridge_dem(
    *,
    base: float = 100.0,
    crest_x: float = 1000.0,
    crest_height: float = 250.0,
    front: float = 300.0,
    back: float = 10.0,
    cell_size: float = 10.0,
    extent: tuple[float, float, float, float] = (0.0, 0.0, 2000.0, 1500.0),
) -> DEM:
    """A straight north-south ridge on flat ground, for occlusion tests.

    Height ``base`` everywhere except a ridge whose crest runs along X = ``crest_x`` at
    ``crest_height``: it rises linearly over ``front`` metres from the west and drops
    over ``back`` metres to the east.  With the crest and both feet on cell centres,
    the bilinear DEM is exactly this piecewise-linear profile, so which ground a camera
    cannot see follows from plane geometry alone.

    Parameters
    ----------
    base, crest_height : float
        Heights, m.
    crest_x : float
        X of the crest line, m (a multiple of ``cell_size`` from ``extent[0]``).
    front, back : float
        Horizontal widths of the western and eastern flanks, m (multiples of the cell).
    cell_size : float
        m.
    extent : tuple
        (xmin, ymin, xmax, ymax) of the cell centres, m.

    Returns
    -------
    DEM

    Examples
    --------
    >>> dem = ridge_dem()
    >>> float(dem.height(1000.0, 700.0)), float(dem.height(850.0, 700.0)), float(dem.height(1005.0, 700.0))
    (250.0, 175.0, 175.0)
    """
    xmin, ymin, xmax, ymax = extent
    nx = int(round((xmax - xmin) / cell_size)) + 1
    ny = int(round((ymax - ymin) / cell_size)) + 1

    def profile(X, Y):
        rise = np.clip((X - (crest_x - front)) / front, 0, None)
        fall = np.clip(((crest_x + back) - X) / back, 0, None)
        return base + (crest_height - base) * np.clip(np.minimum(rise, fall), 0, 1) + 0 * Y

    return DEM.from_function(profile, x_origin=xmin, y_origin=ymax, cell_size=cell_size, shape=(ny, nx))


def cache_dir() -> Path:
    """Folder for generated scene files: ``$PHOTOLIB_CACHE``, else ``~/.cache/photolib`` (created)."""
    d = Path(os.environ.get("PHOTOLIB_CACHE") or Path.home() / ".cache" / "photolib")
    d.mkdir(parents=True, exist_ok=True)
    return d


@dataclass
class Scene:
    """A photo of the synthetic scene with everything needed to check its rectification.

    Attributes
    ----------
    photo : Photo
    sensor : Sensor
    dem : DEM
    image : ndarray of uint8, shape sensor.shape
        The rendered photo (nodata 0 where it sees no textured ground).
    texture : ndarray of uint8
        The ground truth.
    texture_georef : Georeference
    paths : dict of str -> Path
        Cached files ("image", "texture"), if any.
    """

    photo: Photo
    sensor: Sensor
    dem: DEM
    image: np.ndarray
    texture: np.ndarray
    texture_georef: Georeference
    paths: dict


def scene_photo(photo_id: str = "1", *, project: Project | None = None) -> tuple[Photo, Sensor, DEM]:
    """The photo, its sensor and the terrain of a photo of the scene project, without rendering anything.

    Parameters
    ----------
    photo_id : str
        A photo of the project ("1", "2", "1-4k", "2-4k").
    project : Project, optional
        Default: ``data/scene.json``; its ``"scene"`` entry names the DEM (default ``terrain_dem.asc``).

    Returns
    -------
    photo : Photo
    sensor : Sensor
    dem : DEM

    Raises
    ------
    InputError
        If the project has no such photo.

    Examples
    --------
    >>> photo, sensor, dem = scene_photo("2")
    >>> photo.name, sensor.shape, dem.shape
    ('2', (400, 400), (321, 401))
    """
    project = load_project(data_path("scene.json")) if project is None else project
    photo = project.photos.get(photo_id, None)
    if photo is None:
        raise InputError(f"no photo {photo_id!r} in the scene project (photos: {', '.join(project.photos)})")
    dem = read_dem(data_path(project.raw.get("scene", {}).get("dem", "terrain_dem.asc")))
    return photo, project.sensor(photo_id), dem


def load_scene(
    photo_id: str = "1",
    *,
    project: Project | None = None,
    cache: bool = True,
    refresh: bool = False,
    cell: float | None = None,
    detail: float | None = None,
) -> Scene:
    """A photo of ``data/scene.json`` rendered over the course terrain, from the cache or made now.

    The texture and the photo are deterministic, so they are not kept in the
    repository: the first call renders them (seconds for the 400 x 400 px test camera,
    about a minute for the 4000 x 4000 px frame) and stores them in :func:`cache_dir`
    as ``scene_<id>.tif`` (the photo) and ``scene_<id>_texture.tif`` (a GeoTIFF).

    Parameters
    ----------
    photo_id : str
        A photo of the project ("1", "2", "1-4k", "2-4k").
    project : Project, optional
        Default: ``data/scene.json``.
    cache : bool
        Read and write the cache.
    refresh : bool
        Render anew even if cached.
    cell, detail : float, optional
        Texture cell size and finest detail, m (see :func:`texture_for_photo`); a
        non-default value is part of the cache file names.

    Returns
    -------
    Scene
    """
    project = load_project(data_path("scene.json")) if project is None else project
    photo, sensor, dem = scene_photo(photo_id, project=project)
    seed = int(project.raw.get("scene", {}).get("seed", SEED))
    tag = "".join(f"_{k}{v:g}" for k, v in (("cell", cell), ("detail", detail)) if v is not None)
    paths = {}
    if cache:
        folder = cache_dir()
        paths = {
            "image": folder / f"scene_{photo_id}{tag}.tif",
            "texture": folder / f"scene_{photo_id}{tag}_texture.tif",
        }
        if not refresh and all(p.is_file() for p in paths.values()):
            tex = read_geotiff(paths["texture"])
            image = read_image(paths["image"])
            if image.shape == sensor.shape:
                return Scene(photo, sensor, dem, image, tex.data, tex.georef, paths)
    texture, georef = texture_for_photo(photo, sensor, dem, cell=cell, detail=detail, seed=seed)
    shot = synthetic_photo(photo, sensor, dem, texture, georef)
    if cache:
        write_geotiff(paths["texture"], texture, georef, world=False)
        write_image(paths["image"], shot.image)
    return Scene(photo, sensor, dem, shot.image, texture, georef, paths)
