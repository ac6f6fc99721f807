#!/usr/bin/env python
"""Make data/ngi_ties.json: the tie points of the four NGI photos, cached for notebook 09.

SIFT keypoints, ratio test + cross-check and RANSAC on every overlapping pair at the reference
height 400 m (photolib.tiepoints.find_tie_points, via photolib.workbook.ngi.match_ngi), joined
into tracks; the file holds the settings, per pair the counts and the rejected matches, and the
tracks' pixels (photolib.workbook.ngi.ties_document). About 20 s of CPU at upsampling 2.

Usage::

    python scripts/make_ngi_ties.py                 # (re)write data/ngi_ties.json
    python scripts/make_ngi_ties.py --out FILE      # write FILE instead
    python scripts/make_ngi_ties.py --check         # exit 1 if the file differs from a fresh run
    python scripts/make_ngi_ties.py --photos 0182 0184 --upsampling 1 --out FILE   # a quick subset

The matching is deterministic (fixed RANSAC seed), so two runs give identical bytes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
try:
    from photolib.workbook.ngi import TIES_FILE, match_ngi, ties_document
except ImportError:  # running from a checkout without photolib installed
    sys.path.insert(0, str(REPO))
    from photolib.workbook.ngi import TIES_FILE, match_ngi, ties_document


def make(photos: list[str] | None, upsampling: int) -> str:
    """The file's text for these photos and this SIFT upsampling."""
    _, ties = match_ngi(photos, upsampling=upsampling)
    return json.dumps(ties_document(ties, upsampling=upsampling), indent=1) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO / "data" / TIES_FILE, help="default data/ngi_ties.json")
    parser.add_argument("--check", action="store_true", help="compare the file with a fresh run instead")
    parser.add_argument("--photos", nargs="+", metavar="ID", help="default: all four")
    parser.add_argument("--upsampling", type=int, choices=(1, 2), default=2, help="SIFT upsampling (default 2)")
    args = parser.parse_args(argv)
    text = make(args.photos, args.upsampling)
    if args.check:
        same = args.out.is_file() and args.out.read_text(encoding="utf-8") == text
        print(f"{args.out}: {'up to date' if same else 'differs from a fresh run'}")
        return 0 if same else 1
    args.out.write_text(text, encoding="utf-8")
    print(f"wrote {args.out}: {len(json.loads(text)['tracks'])} tracks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
