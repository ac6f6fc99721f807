"""Each student's own exercise data: the honest solution scores full marks on one's own data, another
student's numbers typed in score at most 10 %, and two students' variants differ.

The honest solution is the solution notebook's own code (its solution cells), run on each student's
data in this process (no kernel): M and a point (notebook 01), exercises 5.1, 5.1a (02), 5.2, 5.2a,
5.2b (03) and the orthophoto cell (07).
"""

import json

import numpy as np
import pytest

from photolib import (
    collinearity,
    collinearity_intersection,
    dlt_design_matrix,
    dlt_from_orientation,
    dlt_intersection,
    ground_jacobian,
    parallax_initial_values,
    rotation_matrix,
)
from photolib.report import fmt, show
from photolib.workbook.exercises import (
    EXERCISE_POINTS,
    check_collinearity_steps,
    check_dlt_steps,
    check_dlt_vs_collinearity,
    check_exercise_5_1,
    check_exercise_5_2,
    check_exercise_image_rectification,
    check_exercise_monoplot,
    check_exercise_multiphoto,
    check_exercise_ortho_cell,
    check_exercise_real_photos,
    check_exercise_rectify_corners,
    check_exercise_resection,
    check_monoplot_steps,
    check_resection_steps,
    check_rotation_steps,
    lecture5_exercise,
    ortho_cell_exercise,
    rotation_exercise,
)
from photolib.workbook.exercises.feedback import scoring
from photolib.workbook.exercises.students import grading_student, student_id
from photolib.workbook.student_copies import NOTEBOOK_DIR

STUDENTS = ("s1001", "s1002", "s1003")

#: Per notebook: the solution cells run, the answer variable of each exercise and its check.
EXERCISES = {
    "01_rotation_and_collinearity.ipynb": {"ex1_rotation_solution": ("answers_rotation", check_rotation_steps)},
    "02_intersection_dlt.ipynb": {
        "ex5_1_solution": ("answers_dlt", check_exercise_5_1),
        "ex5_1a_solution": ("answers_dlt_steps", check_dlt_steps),
    },
    "03_intersection_collinearity.ipynb": {
        "ex5_2_solution": ("answers_col", check_exercise_5_2),
        "ex5_2a_solution": ("answers_col_steps", check_collinearity_steps),
        "ex5_2b_solution": ("differences", check_dlt_vs_collinearity),
    },
    "04_multiphoto_precision.ipynb": {"ex_multiphoto_solution": ("answers_precision", check_exercise_multiphoto)},
    "05_monoplotting_dem.ipynb": {
        "monoplot_steps_solution": ("answers_mono_steps", check_monoplot_steps),
        "monoplot_solution": ("answers_mono", check_exercise_monoplot),
    },
    "06_analytical_rectification.ipynb": {
        "rectify_corners_solution": ("answers", check_exercise_rectify_corners),
        "image_rectification_solution": ("answers_resampling", check_exercise_image_rectification),
    },
    "07_orthophoto.ipynb": {"ortho_cell_solution": ("answers", check_exercise_ortho_cell)},
    "09_real_photos.ipynb": {"real_photos_solution": ("answers", check_exercise_real_photos)},
    "08_rectification_from_gcps.ipynb": {"resection_solution": ("answers_resection_steps", check_resection_steps)},
}

#: Exercises whose solution cell holds a second answer: (notebook, grade_id) -> (variable, check).
SECOND = {("08_rectification_from_gcps.ipynb", "resection_solution"): ("answer", check_exercise_resection)}


def _solution_sources(name):
    nb = json.loads((NOTEBOOK_DIR / name).read_text(encoding="utf-8"))
    return {
        c["metadata"]["nbgrader"]["grade_id"]: "".join(c["source"])
        for c in nb["cells"]
        if c.get("metadata", {}).get("nbgrader", {}).get("solution") and c["cell_type"] == "code"
    }


def _namespace(name):
    ns = dict(
        np=np, fmt=fmt, show=show, EXERCISE_POINTS=EXERCISE_POINTS, collinearity=collinearity,
        dlt_design_matrix=dlt_design_matrix, dlt_from_orientation=dlt_from_orientation,
        dlt_intersection=dlt_intersection, collinearity_intersection=collinearity_intersection,
        parallax_initial_values=parallax_initial_values, ground_jacobian=ground_jacobian,
        rotation_matrix=rotation_matrix,
    )  # fmt: skip
    if name.startswith("07"):
        from photolib import Georeference
        from photolib.workbook.scene import scene_photo

        photo2, sensor2, dem = scene_photo("2")
        project = None
        spec = ortho_cell_exercise()
        grid2 = Georeference(spec["x_origin"], spec["y_origin"], spec["cell_size"], spec["shape"])
        ns.update(spec=spec, grid2=grid2, dem=dem, photo2=photo2, sensor2=sensor2, project=project)
    elif name.startswith("06"):
        from photolib import inverse_collinearity, load_project, nominal_gsd
        from photolib.workbook.datasets import data_path
        from photolib.workbook.exercises import image_rectification_exercise, scene_exercise_photo
        from photolib.workbook.exercises.resampling import _rendered_image

        project = load_project(data_path("scene.json"))
        from photolib.workbook.scene import scene_photo

        ns.update(
            project=project, photo2=scene_exercise_photo("2"), sensor2=project.sensor("2"),
            dem=scene_photo("2")[2], inverse_collinearity=inverse_collinearity, nominal_gsd=nominal_gsd,
            ex=image_rectification_exercise(), image2=_rendered_image("scene.json", "2"),
        )  # fmt: skip
    elif name.startswith("09"):
        from photolib import load_project, read_dem
        from photolib.workbook.datasets import data_path
        from photolib.workbook.exercises import real_photos_exercise

        ns.update(
            spec=real_photos_exercise(), project=load_project(data_path("ngi.json")),
            dem=read_dem(data_path("ngi/dem.tif")),
        )  # fmt: skip
    elif name.startswith("08"):
        from photolib.workbook.exercises import resection_exercise_data

        ns["ex"] = resection_exercise_data()
    elif name.startswith("05"):
        from photolib import read_dem
        from photolib.workbook.datasets import data_path

        exercise = lecture5_exercise()
        ns.update(exercise=exercise, ex_photo2=exercise.photos["2"], dem=read_dem(data_path("terrain_dem.asc")))
    elif name.startswith("04"):
        from photolib.workbook.exercises import multiphoto_exercise_data
        from photolib.workbook.figures import observation_name

        ns.update(ex=multiphoto_exercise_data(), observation_name=observation_name)
    elif name.startswith("01"):
        my_photo, my_point = rotation_exercise()
        ns.update(my_photo=my_photo, my_point=my_point, camera=my_photo.camera)
    else:
        ns["exercise"] = lecture5_exercise()
    return ns


def honest_answers(name, student):
    """The answers of the solution notebook's own code on ``student``'s data: {grade_id: answers}."""
    with grading_student(student):
        ns = _namespace(name)
        out = {}
        for grade_id, source in _solution_sources(name).items():
            if grade_id in EXERCISES[name]:
                exec(compile(source, grade_id, "exec"), ns)
                out[grade_id] = ns[EXERCISES[name][grade_id][0]]
                if (name, grade_id) in SECOND:
                    out[grade_id + ":2"] = ns[SECOND[name, grade_id][0]]
    return out


def _honest(name, student, capsys):
    out = honest_answers(name, student)
    capsys.readouterr()
    return out


def _score(name, grade_id, answers, student):
    check = SECOND[name, grade_id[:-2]][1] if grade_id.endswith(":2") else EXERCISES[name][grade_id][1]
    with grading_student(student), scoring():
        return check(answers).score(1.0)


@pytest.mark.parametrize("name", sorted(EXERCISES))
def test_own_numbers_full_marks_others_at_most_a_tenth(name, capsys):
    answers = {s: _honest(name, s, capsys) for s in STUDENTS}
    for k, student in enumerate(STUDENTS):
        other = STUDENTS[(k + 1) % len(STUDENTS)]
        for grade_id in answers[student]:
            assert _score(name, grade_id, answers[student][grade_id], student) == 1.0, (student, grade_id)
            copied = _score(name, grade_id, answers[other][grade_id], student)
            # (a count or choice the same for two students -- 04's redundancy 2n - 3, a blunder in the same
            # observation, 5.2a's iterations -- counts only with the steps it follows from)
            assert copied <= 0.1, (student, grade_id, "another student's numbers", copied)


def test_two_students_variants_differ_and_no_id_is_the_lecture():
    a, b, lecture = lecture5_exercise("s1001"), lecture5_exercise("s1002"), lecture5_exercise(None)
    assert a.points["3"]["1"] != b.points["3"]["1"] and a.photos["2"].Z0 != b.photos["2"].Z0
    assert lecture.points["1"]["1"] == (29.5181, 51.43756) and lecture.photos["2"].X0 == 1966.0
    assert ortho_cell_exercise("s1001")["cell"] != ortho_cell_exercise("s1002")["cell"]
    assert ortho_cell_exercise(None)["cell"] == (250, 150)


def test_variant_answers_are_not_round_numbers():
    with grading_student("s1001"):
        project = lecture5_exercise()
        photos = [project.photos["1"], project.photos["2"]]
        xy = np.array([[project.points[p]["1"], project.points[p]["2"]] for p in EXERCISE_POINTS])
        ground = collinearity_intersection(photos, xy).ground
    assert not np.any(np.isclose(ground, np.round(ground, -1), atol=1e-3))


def test_the_student_id_comes_from_autograde_env_file(tmp_path, monkeypatch):
    from photolib.workbook.exercises.students import StudentUnknown, register_student

    monkeypatch.delenv("PHOTOLIB_STUDENT", raising=False)
    monkeypatch.delenv("NBGRADER_EXECUTION", raising=False)
    assert student_id(tmp_path) is None
    register_student("s77", tmp_path)
    assert student_id(tmp_path) == "s77"
    monkeypatch.setenv("PHOTOLIB_STUDENT", "s88")
    assert student_id(tmp_path) == "s88"
    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    folder = tmp_path / "autograded" / "s99" / "ws"
    folder.mkdir(parents=True)
    assert student_id(folder) == "s99"  # under autograde the folder wins over the file and the variable
    with pytest.raises(StudentUnknown, match="autograded"):
        student_id(tmp_path)  # never the shared data under autograde
