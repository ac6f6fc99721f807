"""``python -m photolib.workbook.exercises [--check]``: write (or check) the student copies of the notebooks."""

import sys

from ..student_copies import main

sys.exit(main())
