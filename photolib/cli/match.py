"""``python -m photolib match``: automatic tie points between the photos of a project file.

SIFT keypoints of every photo, matches of every overlapping pair (ratio test, cross-check, RANSAC
on the fundamental matrix) joined into tracks (:func:`photolib.tiepoints.find_tie_points`),
written as a project file whose ``"points"`` are the tracks in photo mm
(:func:`photolib.tiepoints.tie_point_text`), atomically (:class:`photolib.outputs.AtomicOutputs`):
``python -m photolib intersect OUT.json`` takes it as it is. A summary goes to stdout.

Refused before any work (exit 2): ``--out`` that is the project file or one of the images (links
resolved), a read-only file, a directory or a missing folder there; a photo named twice in
``--photos``, fewer than two photos.

:func:`photo_images` (which image belongs to which photo), :func:`project_photos` and
:func:`check_images` are shared with ``mosaic``.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import TextIO

from photolib import InputError, Project
from photolib.outputs import AtomicOutputs, check_distinct, check_inputs
from photolib.tiepoints import find_tie_points, tie_point_text

from .common import EXIT_FAILED, EXIT_OK, Command, Files, finite_float, load_project_file, naming_file

__all__ = [
    "COMMAND",
    "IMAGES_HELP",
    "IMAGE_SUFFIXES",
    "add_arguments",
    "photo_images",
    "project_photos",
    "check_images",
    "files",
    "run",
]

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
converted to photo coordinates (mm) with the camera's "sensor"; when a camera has a "lens", the
tracks are stored as the raw pixels [col, row] ("units": {"image": "px"}), which intersect reads
through the lens. The output (JSON) holds the project's cameras, photos and "crs" and the tracks
as "points": give it to
  python -m photolib intersect OUT.json
"""
    + "\n"
    + IMAGES_HELP
    + """
The file is written to a temporary file beside OUT.json and moved into place only when complete:
a failed or interrupted run leaves an earlier OUT.json as it was.
Refused (exit 2) before anything is computed or written: OUT.json that is the project file or
an image (links resolved), a read-only file, a directory or a missing folder at OUT.json; a
photo named twice in --photos, fewer than two photos.

Exit status: 0 written; 1 written, but a pair of overlapping photos gave no tie point (named on
stderr); 2 the input cannot be used, or no tie point at all (nothing written); 130/143
interrupted (nothing replaced).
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


def project_photos(args: argparse.Namespace, least: int = 1) -> tuple[Project, list[str], dict[str, Path]]:
    """The project file ``args.file``, the photos ``args.photos`` (default: all) and their images (``args.images``).

    Parameters
    ----------
    args : argparse.Namespace
    least : int
        The fewest photos the command can use (``match``: 2).

    Raises
    ------
    ProjectFileError
        The file cannot be used, or a photo or its camera's sensor is missing (the message names the file).
    InputError
        A photo named twice in ``--photos``, fewer than ``least`` photos, an image that cannot be
        found (:func:`photo_images`).
    """
    project, _ = load_project_file(args.file)
    ids = list(args.photos) if args.photos else list(project.photos)
    twice = sorted({p for p in ids if ids.count(p) > 1})
    if twice:
        raise InputError(f"--photos names photo {twice[0]!r} {ids.count(twice[0])} times: give each photo once")
    if len(ids) < least:
        given = f"--photos {' '.join(ids)}" if args.photos else f"{args.file} has {len(ids)}"
        raise InputError(
            f"{getattr(args, 'command', None) or 'this command'} needs at least {least} photos, got {len(ids)} ({given})"
        )
    with naming_file(args.file):
        for pid in ids:
            project.sensor(pid)
    return project, ids, photo_images(project, args.file, ids, args.images)


def check_images(images: dict[str, Path], outputs: dict[str, str | None]) -> None:
    """Refuse, before any work, an image that is not a regular file or that is one of the ``outputs``
    (or a world file written beside one), links resolved (:mod:`photolib.outputs`)."""
    named = {f"the image of photo {pid!r}": path for pid, path in images.items()}
    check_inputs(named)
    check_distinct(named, outputs)


def _by_id(folder: Path, files: list[Path], pid: str) -> Path:
    pattern = re.compile(rf"(?<![0-9]){re.escape(pid)}(?![0-9])")
    found = [f for f in files if pattern.search(f.stem)]
    if len(found) != 1:
        what = "no image file" if not found else f"{len(found)} image files ({', '.join(f.name for f in found)})"
        raise InputError(f"--images: {what} in '{folder}' with the photo id {pid!r} in its name; exactly one must")
    return found[0]


def files(args: argparse.Namespace) -> Files:
    """The files of a ``match`` run known before the project is read (:attr:`photolib.cli.common.Command.files`);
    the images are checked once found (:func:`check_images`)."""
    return {"the project file": args.file}, {"--out": args.out}


def run(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """Run ``match``; returns the exit status (unusable input is raised as PhotolibError)."""
    target = Path(args.out)
    project, ids, images = project_photos(args, least=2)
    check_images(images, {"--out": args.out})
    ties = find_tie_points(project, images, photo_ids=ids, height=args.height, upsampling=args.upsampling)
    if not ties.tracks:
        raise InputError(f"no tie points between the photos {', '.join(ids)}: check the images and the orientation")
    text = tie_point_text(project, ties)
    try:
        with AtomicOutputs() as outputs:  # replaces OUT only when complete
            outputs.temporary(target, world=False).write_text(text, encoding="utf-8")
            outputs.commit()
    except OSError as e:
        raise InputError(f"cannot write the tie points to '{target}': {e.strerror or e}") from None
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
COMMAND = Command(
    "match", "automatic tie points between the photos, as a project file", _HELP, add_arguments, run, files
)
