"""``python -m photolib.workbook``: re-execute the solution notebooks and write the student copies."""

import sys

from .runner import main

sys.exit(main())
