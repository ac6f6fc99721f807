#!/usr/bin/env python
"""Render the synthetic scene of data/scene.json: ground texture and aerial photos.

Usage::

    python scripts/make_scene.py                      # photo "1" (400 x 400 px) into the cache
    python scripts/make_scene.py --photo 1-4k         # the 4000 x 4000 px frame (about a minute)
    python scripts/make_scene.py --photo 2 --out DIR  # into DIR instead of the cache
    python scripts/make_scene.py --all                # every photo of the project

For each photo it writes ``scene_<id>.tif`` (the photo, 8-bit grey TIFF),
``scene_<id>_texture.tif`` (the ground truth, a GeoTIFF with world file) and prints
their paths. The files are deterministic (the same bytes on every run on the same
NumPy build) and are not kept in the repository; the cache is ``$PHOTOLIB_CACHE`` or
``~/.cache/photolib`` (see data/README.md, section "scene").
"""

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
try:
    import photolib  # noqa: F401
except ImportError:  # a checkout without photolib installed
    sys.path.insert(0, str(REPO))

from photolib import write_geotiff, write_image  # noqa: E402
from photolib.errors import PhotolibError  # noqa: E402
from photolib.io import load_project  # noqa: E402
from photolib.workbook.datasets import data_path  # noqa: E402
from photolib.workbook.scene import load_scene  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--photo", default="1", help="photo id of data/scene.json (default 1)")
    p.add_argument("--all", action="store_true", help="every photo of the project")
    p.add_argument("--out", type=Path, help="output folder (default: the cache, $PHOTOLIB_CACHE or ~/.cache/photolib)")
    p.add_argument("--refresh", action="store_true", help="render anew even if the cache has the files")
    a = p.parse_args(argv)
    project = load_project(data_path("scene.json"))
    ids = list(project.photos) if a.all else [a.photo]
    try:
        for pid in ids:
            t = time.perf_counter()
            scene = load_scene(pid, project=project, refresh=a.refresh, cache=a.out is None)
            paths = scene.paths
            if a.out is not None:
                a.out.mkdir(parents=True, exist_ok=True)
                paths = {"image": a.out / f"scene_{pid}.tif", "texture": a.out / f"scene_{pid}_texture.tif"}
                write_image(paths["image"], scene.image)
                write_geotiff(paths["texture"], scene.texture, scene.texture_georef)
            H, W = scene.image.shape
            print(
                f"photo {pid}: {W} x {H} px -> {paths['image']}; texture {scene.texture.shape[1]} x "
                f"{scene.texture.shape[0]} cells of {scene.texture_georef.cell_size:g} m -> {paths['texture']} "
                f"({time.perf_counter() - t:.1f} s)"
            )
    except PhotolibError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
