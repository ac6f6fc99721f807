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
- :mod:`~photolib.workbook.exercises.rotation_steps`: M from omega, phi, kappa, a point by collinearity (notebook 01);
- :mod:`~photolib.workbook.exercises.dlt_collinearity`: exercise 5.1 / 5.2 (notebooks 02, 03);
- :mod:`~photolib.workbook.exercises.intersection_steps`: the steps of Examples 1 and 2 for point 1 (notebooks 02, 03);
- :mod:`~photolib.workbook.exercises.multiphoto`: the precision of a point in four photos, a blunder to find (notebook 04);
- :mod:`~photolib.workbook.exercises.monoplot`: monoplotting with the DEM (notebook 05);
- :mod:`~photolib.workbook.exercises.monoplot_steps`: the steps of the DEM loop for one point (notebook 05);
- :mod:`~photolib.workbook.exercises.rectification`: the corners on the mean-height plane (notebook 06);
- :mod:`~photolib.workbook.exercises.resampling`: one pixel of the vertical photo, resampled by hand (notebook 06);
- :mod:`~photolib.workbook.exercises.orthophoto`: one orthophoto cell into the photo (notebook 07);
- :mod:`~photolib.workbook.exercises.resection`: space resection from GCPs (notebook 08);
- :mod:`~photolib.workbook.exercises.resection_steps`: the steps of that resection, written with numpy (notebook 08);
- :mod:`~photolib.workbook.exercises.real_photos`: a feature of two real photos intersected (notebook 09).

Each student's exercise data are drawn for their id (:mod:`~photolib.workbook.exercises.students`);
what a course hands out is written by :mod:`~photolib.workbook.exercises.release`.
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
from .monoplot_steps import MONOPLOT_STEPS_POINT, MONOPLOT_STEPS_TOLERANCE, check_monoplot_steps
from .multiphoto import MULTIPHOTO_TOLERANCE, MultiphotoExercise, check_exercise_multiphoto, multiphoto_exercise_data
from .orthophoto import ORTHO_CELL_EXERCISE, check_exercise_ortho_cell
from .real_photos import REAL_PHOTOS_EXERCISE, check_exercise_real_photos
from .rectification import RECTIFY_CORNERS_EXERCISE, check_exercise_rectify_corners
from .resampling import IMAGE_RECTIFICATION_EXERCISE, IMAGE_RECTIFICATION_TOLERANCE, check_exercise_image_rectification
from .resection import (
    RESECTION_EXERCISE_PHOTO,
    RESECTION_EXERCISE_SIGMA_PX,
    RESECTION_TOLERANCE,
    ResectionExercise,
    ResectionReport,
    check_exercise_resection,
    resection_exercise_data,
)
from .resection_steps import RESECTION_STEPS_TOLERANCE, check_resection_steps
from .rotation_steps import ROTATION_EXERCISE, ROTATION_STEPS_TOLERANCE, check_rotation_steps
from .students import StudentUnknown, register_student, student_id
from .variants import (
    exercise_points_xy,
    image_rectification_exercise,
    lecture5_exercise,
    lecture5_table,
    ortho_cell_exercise,
    real_photos_exercise,
    rotation_exercise,
    scene_exercise_photo,
)

__all__ = [
    # reports
    "PointFeedback",
    "ExerciseReport",
    "ItemizedReport",
    "ResectionReport",
    # M from omega, phi, kappa and the collinearity equations (notebook 01)
    "ROTATION_EXERCISE",
    "ROTATION_STEPS_TOLERANCE",
    "check_rotation_steps",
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
    # multi-photo precision and a blunder (notebook 04)
    "MULTIPHOTO_TOLERANCE",
    "MultiphotoExercise",
    "multiphoto_exercise_data",
    "check_exercise_multiphoto",
    # feedback modes ("self-study" says how far off; "course" (alias "graded") only right / wrong / the hint;
    # "exam" only "recorded"; fixed by the instructor's PHOTOLIB_FEEDBACK)
    "feedback_mode",
    "set_feedback_mode",
    # monoplotting (notebook 05)
    "MONOPLOT_DEM",
    "check_exercise_monoplot",
    "MONOPLOT_STEPS_POINT",
    "MONOPLOT_STEPS_TOLERANCE",
    "check_monoplot_steps",
    # rectification and orthophoto (notebooks 06, 07)
    "RECTIFY_CORNERS_EXERCISE",
    "IMAGE_RECTIFICATION_EXERCISE",
    "IMAGE_RECTIFICATION_TOLERANCE",
    "check_exercise_image_rectification",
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
    "RESECTION_STEPS_TOLERANCE",
    "check_resection_steps",
    # real photos (notebook 09)
    "REAL_PHOTOS_EXERCISE",
    "check_exercise_real_photos",
    # whose exercise data (photolib.workbook.exercises.students)
    "StudentUnknown",
    "register_student",
    "student_id",
    # each student's own exercise data (photolib.workbook.exercises.variants)
    "lecture5_exercise",
    "lecture5_table",
    "exercise_points_xy",
    "ortho_cell_exercise",
    "rotation_exercise",
    "scene_exercise_photo",
    "image_rectification_exercise",
    "real_photos_exercise",
    # student copies (photolib.workbook.student_copies)
    "NOTEBOOK_DIR",
    "student_copy",
    "write_student_copies",
]
