"""``python -m photolib.workbook.exercises [--check]``: write (or check) the student copies of the notebooks.

``python -m photolib.workbook.exercises grade SUBMISSIONS_DIR --out grades.csv``: grade a folder of
submissions (:mod:`photolib.workbook.grading`).
"""

import sys

from ..grading import main as grade
from ..student_copies import main

if sys.argv[1:2] == ["grade"]:
    sys.exit(grade(sys.argv[2:]))
sys.exit(main())
