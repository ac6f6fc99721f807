#!/usr/bin/env python
"""Make data/ngi_gcps_0182.csv: stand-in GCPs of NGI photo 0182 for ``rectify --model dlt|homography``.

Twelve tie points of data/ngi_ties.json spread over the photo, with ground coordinates from
intersecting them with NGI's orientation (photolib.workbook.ngi.stand_in_gcps); see data/README.md.

Usage::

    python scripts/make_ngi_gcps.py            # (re)write data/ngi_gcps_0182.csv
    python scripts/make_ngi_gcps.py --check    # exit 1 if the file differs from a fresh run
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
try:
    from photolib.workbook.ngi import GCPS_FILE, gcp_csv, stand_in_gcps
except ImportError:  # running from a checkout without photolib installed
    sys.path.insert(0, str(REPO))
    from photolib.workbook.ngi import GCPS_FILE, gcp_csv, stand_in_gcps


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare with the committed file, write nothing")
    args = parser.parse_args(argv)
    path = REPO / "data" / GCPS_FILE
    text = gcp_csv(*stand_in_gcps("0182"))
    if args.check:
        same = path.exists() and path.read_text(encoding="utf-8") == text
        print(f"{path.name} is {'up to date' if same else 'out of date: run scripts/make_ngi_gcps.py'}")
        return 0 if same else 1
    path.write_text(text, encoding="utf-8")
    print(f"wrote {path.name}: {text.count(chr(10)) - 1} GCPs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
