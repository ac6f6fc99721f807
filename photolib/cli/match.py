"""``python -m photolib match``: automatic tie points between the photos of a project file.

SIFT keypoints of every photo, matches of every overlapping pair (ratio test, cross-check, RANSAC
on the fundamental matrix) joined into tracks (:func:`photolib.tiepoints.find_tie_points`),
written as a project file whose ``"points"`` are the tracks in photo mm
(:func:`photolib.tiepoints.write_tie_points`): ``python -m photolib intersect OUT.json`` takes it
as it is. A summary goes to stdout.

:func:`photo_images` (which image belongs to which photo) is shared with ``mosaic``.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import TextIO

from photolib import InputError, Project
from photolib.tiepoints import find_tie_points, write_tie_points

from .common import EXIT_FAILED, EXIT_OK, Command, finite_float, load_project_file, naming_file

__all__ = ["COMMAND", "IMAGES_HELP", "IMAGE_SUFFIXES", "add_arguments", "photo_images", "project_photos", "run"]

#: File name endings taken as images in an ``--images`` folder.
IMAGE_SUFFIXES = (".tif", ".tiff", ".png", ".jpg", ".jpeg")

#: How the photos' images are found (``--help`` of ``match`` and ``mosaic``).
IMAGES_HELP = """\
Which image belongs to which photo:
  --images DIR   the image file in DIR (.tif, .tiff, .png, .jpg, .jpeg) whose name holds the
                 photo id as a whole number, e.g. photo "0182" -> 3324c_2015_1004_05_0182_RGB.tif
                 (not ..._10182_...); exactly one file must match;
  otherwise      the photo's key "image" in the project file, a path relative to the project
                 file's folder (data/ngi.json: "image": "ngi/3324c_2015_1004_05_0182_RGB.tif").
"""

_HELP = (
    """\
Find tie points between the photos of a project file and write them as a project file.

Every pair of photos whose footprints overlap (at --height, m; default: every pair) is matched:
SIFT keypoints and descriptors (scikit-image), Lowe's ratio test and a cross-check, RANSAC on
the fundamental matrix; the matches are joined into tracks over 2..n photos and their pixels
converted to photo coordinates (mm) with the camera's "sensor". The output (JSON) holds the
project's cameras, photos and "crs" and the tracks as "points": give it to
  python -m photolib intersect OUT.json
"""
    + "\n"
    + IMAGES_HELP
    + """
Exit status: 0 written; 1 written, but a pair of overlapping photos gave no tie point (named on
stderr); 2 the input cannot be used, or no tie point at all.
"""
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``match``."""
    p.add_argument("file", metavar="FILE", help="project file (JSON) with the oriented photos and their sensors")
    p.add_argument("--images", metavar="DIR", help="folder of the photos' images (see above)")
    p.add_argument("--photos", nargs="+", metavar="ID", help="the photos to match (default: all)")
    p.add_argument("--out", required=True, metavar="OUT.json", help="the tie-point project file to write")
    p.add_argument(
        "--height",
        type=finite_float,
        metavar="Z",
        help="terrain height, m: match only overlapping pairs, in their predicted overlap (default: all pairs)",
    )
    p.add_argument(
        "--upsampling", type=int, choices=(1, 2, 4), default=2, help="SIFT upsampling (default 2; 1 is ~4x faster)"
    )


def photo_images(project: Project, file: str, photo_ids: list[str], images: str | None) -> dict[str, Path]:
    """The image file of each photo: by its id in the folder ``images``, or its ``"image"`` key.

    Parameters
    ----------
    project : Project
    file : str
        The project file (its folder is the base of the ``"image"`` keys).
    photo_ids : list of str
    images : str or None
        The ``--images`` folder.

    Returns
    -------
    dict of str -> Path

    Raises
    ------
    InputError
        No folder, no or several matching files, no ``"image"`` key, a missing file.
    """
    if images is not None:
        folder = Path(images)
        if not folder.is_dir():
            raise InputError(f"--images: no such folder '{images}'")
        files = sorted(f for f in folder.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES)
        return {pid: _by_id(folder, files, pid) for pid in photo_ids}
    out = {}
    for pid in photo_ids:
        entry = project.raw.get("photos", {}).get(pid, {})
        name = entry.get("image") if isinstance(entry, dict) else None
        if not isinstance(name, str):
            raise InputError(f'{file}: photo {pid!r} has no key "image"; give the folder of the images with --images')
        path = Path(file).parent / name
        if not path.is_file():
            raise InputError(f"{file}: the image of photo {pid!r}, '{path}', does not exist")
        out[pid] = path
    return out


def project_photos(args: argparse.Namespace) -> tuple[Project, list[str], dict[str, Path]]:
    """The project file ``args.file``, the photos ``args.photos`` (default: all) and their images (``args.images``).

    Raises
    ------
    ProjectFileError
        The file cannot be used, or a photo or its camera's sensor is missing (the message names the file).
    InputError
        An image cannot be found (:func:`photo_images`).
    """
    project, _ = load_project_file(args.file)
    ids = list(args.photos) if args.photos else list(project.photos)
    with naming_file(args.file):
        for pid in ids:
            project.sensor(pid)
    return project, ids, photo_images(project, args.file, ids, args.images)


def _by_id(folder: Path, files: list[Path], pid: str) -> Path:
    pattern = re.compile(rf"(?<![0-9]){re.escape(pid)}(?![0-9])")
    found = [f for f in files if pattern.search(f.stem)]
    if len(found) != 1:
        what = "no image file" if not found else f"{len(found)} image files ({', '.join(f.name for f in found)})"
        raise InputError(f"--images: {what} in '{folder}' with the photo id {pid!r} in its name; exactly one must")
    return found[0]


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``match``; returns the exit status (unusable input is raised as PhotolibError)."""
    target = Path(args.out)
    if not target.parent.is_dir():
        raise InputError(f"cannot write '{args.out}': the folder '{target.parent}' does not exist")
    project, ids, images = project_photos(args)
    ties = find_tie_points(project, images, photo_ids=ids, height=args.height, upsampling=args.upsampling)
    if not ties.tracks:
        raise InputError(f"no tie points between the photos {', '.join(ids)}: check the images and the orientation")
    write_tie_points(target, project, ties)
    failed = []
    for a, b, _, _, _, _, matches, inliers in ties.pair_table():
        print(f"pair {a}-{b}: {matches} matches, {inliers} kept by RANSAC", file=out)
        if inliers == 0 and args.height is not None:
            failed.append(f"pair {a}-{b}: no tie point (their footprints overlap at --height, but nothing matched)")
    lengths = ", ".join(f"{n} of {k} photos" for k, n in ties.track_lengths().items())
    seconds = sum(ties.timings.values())
    print(f"wrote {target}: {len(ties.tracks)} tracks ({lengths}) in {seconds:.1f} s", file=out)
    for message in failed:
        print(message, file=err)
    return EXIT_FAILED if failed else EXIT_OK


#: The ``match`` entry of the command table.
COMMAND = Command("match", "automatic tie points between the photos, as a project file", _HELP, add_arguments, run)
