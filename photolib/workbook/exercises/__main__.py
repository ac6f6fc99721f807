"""``python -m photolib.workbook.exercises [--check]``: write (or check) the student copies of the notebooks.

``python -m photolib.workbook.exercises grade SUBMISSIONS_DIR --out grades.csv``: grade a folder of
submissions (:mod:`photolib.workbook.grading`).

``python -m photolib.workbook.exercises release OUT [--student ID]``: write what a course hands out
(:mod:`photolib.workbook.exercises.release`).

``python -m photolib.workbook.exercises check NOTEBOOK EXERCISE``: score one exercise's answers, read
as JSON from stdin, with the pristine check in this fresh process (what nbgrader's test cells call:
:mod:`photolib.workbook.grading_cell`).
"""

import sys

command = sys.argv[1:2]
if command == ["grade"]:
    from ..grading import main as grade

    sys.exit(grade(sys.argv[2:]))
if command == ["release"]:
    from .release import release_main

    sys.exit(release_main(sys.argv[2:]))
if command == ["check"]:
    from ..grading_cell import check_main

    sys.exit(check_main(sys.argv[2:]))
from ..student_copies import main  # noqa: E402

sys.exit(main())
