"""Exercises of the workbook: the self-checks students call, one module per notebook's exercise.

A student computes an answer and passes it to a check function, e.g.::

    answers = {"2": (X, Y, Z), "3": (X, Y, Z), ...}
    check_exercise_5_1(answers)

The check recomputes the exercise with photolib, says for every point whether the answer
is right or how far off it is, and -- when the answer matches a typical mistake (angles in
degrees taken as radians, millimetres mixed with metres, the photos swapped, M used where
M^T belongs) -- gives a hint. It never prints the correct answer.

- :mod:`~photolib.workbook.exercises.feedback`: the report classes and what every check shares;
- :mod:`~photolib.workbook.exercises.mistakes`: the typical mistakes, made on purpose to recognise them;
- :mod:`~photolib.workbook.exercises.dlt_collinearity`: exercise 5.1 / 5.2 (notebooks 02, 03);
- :mod:`~photolib.workbook.exercises.intersection_steps`: the steps of Examples 1 and 2 for point 1 (notebooks 02, 03);
- :mod:`~photolib.workbook.exercises.monoplot`: monoplotting with the DEM (notebook 05);
- :mod:`~photolib.workbook.exercises.rectification`: the corners on the mean-height plane (notebook 06);
- :mod:`~photolib.workbook.exercises.orthophoto`: one orthophoto cell into the photo (notebook 07);
- :mod:`~photolib.workbook.exercises.resection`: space resection from GCPs (notebook 08);
- :mod:`~photolib.workbook.exercises.real_photos`: a feature of two real photos intersected (notebook 09).

The student copies of the notebooks are made by :mod:`photolib.workbook.student_copies`
(``python -m photolib.workbook.exercises [--check]``); its names are re-exported here.
"""

from ..student_copies import NOTEBOOK_DIR, student_copy, write_student_copies
from .dlt_collinearity import (
    EXERCISE_POINTS,
    check_dlt_vs_collinearity,
    check_exercise_5_1,
    check_exercise_5_2,
    check_points,
)
from .feedback import ExerciseReport, ItemizedReport, PointFeedback, feedback_mode, set_feedback_mode
from .intersection_steps import (
    COLLINEARITY_STEPS_TOLERANCE,
    DLT_STEPS_TOLERANCE,
    check_collinearity_steps,
    check_dlt_steps,
)
from .monoplot import MONOPLOT_DEM, check_exercise_monoplot
from .orthophoto import ORTHO_CELL_EXERCISE, check_exercise_ortho_cell
from .real_photos import REAL_PHOTOS_EXERCISE, check_exercise_real_photos
from .rectification import RECTIFY_CORNERS_EXERCISE, check_exercise_rectify_corners
from .resection import (
    RESECTION_EXERCISE_PHOTO,
    RESECTION_EXERCISE_SIGMA_PX,
    RESECTION_TOLERANCE,
    ResectionExercise,
    ResectionReport,
    check_exercise_resection,
    resection_exercise_data,
)

__all__ = [
    # reports
    "PointFeedback",
    "ExerciseReport",
    "ItemizedReport",
    "ResectionReport",
    # exercise 5.1 / 5.2 (notebooks 02, 03)
    "EXERCISE_POINTS",
    "check_points",
    "check_exercise_5_1",
    "check_exercise_5_2",
    "check_dlt_vs_collinearity",
    # the steps of Examples 1 and 2 (notebooks 02, 03)
    "DLT_STEPS_TOLERANCE",
    "check_dlt_steps",
    "COLLINEARITY_STEPS_TOLERANCE",
    "check_collinearity_steps",
    # feedback modes ("self-study" says how far off; "graded" only right / wrong / which step)
    "feedback_mode",
    "set_feedback_mode",
    # monoplotting (notebook 05)
    "MONOPLOT_DEM",
    "check_exercise_monoplot",
    # rectification and orthophoto (notebooks 06, 07)
    "RECTIFY_CORNERS_EXERCISE",
    "check_exercise_rectify_corners",
    "ORTHO_CELL_EXERCISE",
    "check_exercise_ortho_cell",
    # space resection (notebook 08)
    "RESECTION_EXERCISE_PHOTO",
    "RESECTION_EXERCISE_SIGMA_PX",
    "RESECTION_TOLERANCE",
    "ResectionExercise",
    "resection_exercise_data",
    "check_exercise_resection",
    # real photos (notebook 09)
    "REAL_PHOTOS_EXERCISE",
    "check_exercise_real_photos",
    # student copies (photolib.workbook.student_copies)
    "NOTEBOOK_DIR",
    "student_copy",
    "write_student_copies",
]
