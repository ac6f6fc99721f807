"""Which tool's project a path is, and its import: one entry point for ``python -m photolib import``.

:func:`detect_source` looks at the path(s) and says which importer reads them
(:data:`photolib.imported.SOURCE_KINDS`):

- a folder with ``opensfm/reconstruction.json`` -> ``"odm"`` (:func:`photolib.opensfm.import_odm`);
  with only ``opensfm/reconstruction.topocentric.json`` -> ``"opensfm"`` on that file;
- a ``reconstruction.json`` file, or a folder holding one -> ``"opensfm"``
  (:func:`photolib.opensfm.import_opensfm`), unless it is the ``opensfm/`` folder (or file) of an
  OpenDroneMap dataset (an ``odm_*`` folder beside it) -> ``"odm"`` on the dataset;
- a folder with ``cameras.txt`` and ``images.txt`` (or ``cameras.bin``: refused with the command
  that converts it), or one of those files -> ``"colmap"`` (:func:`photolib.colmap.import_colmap`);
- a ``.yaml``/``.yml`` file and a ``.csv``/``.txt``/``.geojson``/``.json`` file, or a folder with exactly
  one of each kind -> ``"orthority"`` (:func:`photolib.orthority_files.import_orthority`);
- photos (``.jpg``, ``.jpeg``, ``.tif``, ``.tiff``) or a folder of them -> ``"exif"``
  (:func:`photolib.exif.import_exif`, a rough orientation).

Anything else is an :class:`~photolib.errors.InputError` that names the path and what was looked for.

Examples
--------
>>> from photolib.workbook.datasets import data_path
>>> odm = data_path("odm/PROVENANCE.md").parent
>>> detect_source([odm])[0], detect_source([odm / "opensfm" / "reconstruction.json"])[0], detect_source([odm / "images"])[0]
('odm', 'odm', 'exif')
"""

from __future__ import annotations

from pathlib import Path

from .colmap import import_colmap
from .errors import InputError
from .exif import IMAGE_SUFFIXES, import_exif
from .imported import SOURCE_KINDS, ImportedProject
from .opensfm import import_odm, import_opensfm
from .orthority_files import import_orthority

__all__ = ["detect_source", "import_source", "INTERIOR_SUFFIXES", "EXTERIOR_SUFFIXES"]

#: orthority's interior and exterior parameter files, by ending.
INTERIOR_SUFFIXES = (".yaml", ".yml")
EXTERIOR_SUFFIXES = (".csv", ".txt", ".geojson", ".json")

#: Folders an OpenDroneMap dataset has beside ``opensfm/``.
_ODM_MARKS = ("odm_dem", "odm_georeferencing", "odm_orthophoto", "odm_report", "odm_texturing", "odm_filterpoints")


def _is_odm(folder: Path) -> bool:
    return (folder / "opensfm").is_dir() and any((folder / m).exists() for m in _ODM_MARKS)


def _photos(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)


def _folder(folder: Path) -> tuple[str, list[Path]]:
    """The kind of a folder (see the module's text)."""
    if (folder / "opensfm" / "reconstruction.json").is_file():
        return "odm", [folder]
    if (folder / "opensfm" / "reconstruction.topocentric.json").is_file():
        return "opensfm", [folder / "opensfm" / "reconstruction.topocentric.json"]
    if (folder / "reconstruction.json").is_file():
        return (
            ("odm", [folder.parent])
            if folder.name == "opensfm" and _is_odm(folder.parent)
            else ("opensfm", [folder / "reconstruction.json"])
        )
    if (folder / "images.txt").is_file() or (folder / "cameras.bin").is_file():
        return "colmap", [folder]
    interior = sorted(p for p in folder.iterdir() if p.suffix.lower() in INTERIOR_SUFFIXES and p.is_file())
    exterior = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".csv", ".geojson") and p.is_file())
    if len(interior) == 1 and len(exterior) == 1:
        return "orthority", [interior[0], exterior[0]]
    photos = _photos(folder)
    if photos:
        return "exif", photos
    raise InputError(
        f"{folder}: none of the formats photolib imports: no opensfm/reconstruction.json (OpenDroneMap), "
        "reconstruction.json (OpenSfM), cameras.txt + images.txt (COLMAP), one .yaml + one .csv/.geojson "
        "(orthority) or photos (.jpg, .tif: EXIF)"
    )


def detect_source(paths: list[str | Path]) -> tuple[str, list[Path]]:
    """The kind of source ``paths`` are (one of :data:`~photolib.imported.SOURCE_KINDS`) and what to import.

    Returns
    -------
    kind : str
    paths : list of Path
        The folder or files the importer of that kind takes.

    Raises
    ------
    InputError
        A missing path, or paths that are none of the formats (naming them).

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> ngi = data_path("ngi/dem.tif").parent
    >>> kind, paths = detect_source([ngi / "camera_pos_ori.txt", ngi / "ngi_int_param.yaml"])
    >>> kind, [p.name for p in paths]
    ('orthority', ['ngi_int_param.yaml', 'camera_pos_ori.txt'])
    """
    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no source given")
    for p in paths:
        if not p.exists():
            raise InputError(f"{p}: no such file or folder")
    if len(paths) == 1 and paths[0].is_dir():
        return _folder(paths[0])
    suffixes = [p.suffix.lower() for p in paths]
    if len(paths) == 2 and sorted(s in INTERIOR_SUFFIXES for s in suffixes) == [False, True]:
        interior = paths[0] if suffixes[0] in INTERIOR_SUFFIXES else paths[1]
        exterior = paths[1] if interior is paths[0] else paths[0]
        if exterior.suffix.lower() not in EXTERIOR_SUFFIXES:
            raise InputError(f"{exterior}: orthority's exterior parameters are a .csv, .txt or .geojson file")
        return "orthority", [interior, exterior]
    if all(s in IMAGE_SUFFIXES for s in suffixes) and all(p.is_file() for p in paths):
        return "exif", paths
    if len(paths) == 1:
        p = paths[0]
        if p.name in ("reconstruction.json", "reconstruction.topocentric.json") or p.suffix.lower() == ".json":
            is_odm = p.name == "reconstruction.json" and p.parent.name == "opensfm" and _is_odm(p.parent.parent)
            return ("odm", [p.parent.parent]) if is_odm else ("opensfm", [p])
        if p.name in ("cameras.txt", "images.txt", "points3D.txt"):
            return "colmap", [p.parent]
        if p.suffix.lower() in INTERIOR_SUFFIXES:
            raise InputError(f"{p}: orthority's interior parameters need the exterior file too (a .csv or .geojson)")
        if p.suffix.lower() in (".csv", ".geojson", ".txt"):
            raise InputError(f"{p}: orthority's exterior parameters need the interior parameter file too (a .yaml)")
    raise InputError(
        f"{', '.join(map(str, paths))}: none of the formats photolib imports ({'; '.join(SOURCE_KINDS.values())})"
    )


def import_source(
    paths: list[str | Path],
    *,
    crs: str | None = None,
    pixel_size: float | None = None,
    images: str | Path | None = None,
    radians: bool = False,
) -> ImportedProject:
    """Import another tool's project (:func:`detect_source` says which).

    Parameters
    ----------
    paths : list of path
        A folder, a file, two orthority files, or photos.
    crs : str, optional
        The output CRS (see each importer; for COLMAP the CRS the model was georegistered in).
    pixel_size : float, optional
        mm, instead of the one found in the EXIF tags or the camera table.
    images : str or Path, optional
        The folder of the photos' images (not for ``"exif"``: the photos are the images).
    radians : bool
        orthority CSV angles in radians.

    Returns
    -------
    ImportedProject

    Examples
    --------
    >>> from photolib.workbook.datasets import data_path
    >>> project = import_source([data_path("odm/PROVENANCE.md").parent])
    >>> project.kind, project.crs, len(project.photos), project.rough
    ('odm', 'EPSG:32651', 4, False)
    """
    kind, found = detect_source(paths)
    options = {"crs": crs, "pixel_size": pixel_size}
    if kind == "exif":
        if images is not None:
            raise InputError("--images is for the other sources: EXIF's photos are the images")
        if len(paths) == 1 and Path(paths[0]).is_dir():
            try:
                return import_exif(found, **options)
            except InputError as e:
                raise InputError(f"{paths[0]}: read as a folder of photos (their EXIF/XMP tags): {e}") from None
        return import_exif(found, **options)
    if kind == "odm":
        return import_odm(found[0], images=images, **options)
    if kind == "opensfm":
        return import_opensfm(found[0], images=images, **options)
    if kind == "colmap":
        return import_colmap(found[0], images=images, **options)
    return import_orthority(found[0], found[1], images=images, radians=radians, **options)
