"""Issue 14: the resection check names flipped angle signs, kappa + 180 deg, a wrong principal-point sign and a rounded answer."""

import numpy as np
import pytest

from photolib import Camera, space_resection
from photolib.workbook.exercises import check_exercise_resection, resection_exercise_data, set_feedback_mode

EX = resection_exercise_data()
IDS = list(EX.control)
GROUND = np.array([EX.control[i] for i in IDS])
RC = np.array([EX.measurements[i] for i in IDS])
XY = np.column_stack(EX.sensor.pixel_to_photo(RC[:, 0], RC[:, 1]))
KEYS = ("omega", "phi", "kappa", "X0", "Y0", "Z0")


def _answer(camera=EX.camera):
    photo = space_resection(camera, XY, GROUND, ids=IDS, history=False).photo
    return dict(zip(KEYS, [*photo.angles_deg, photo.X0, photo.Y0, photo.Z0]))


RIGHT = _answer()


def _flipped(*names):
    return dict(RIGHT, **{n: -RIGHT[n] for n in names})


MISTAKES = {
    "all signs flipped": (_flipped("omega", "phi", "kappa"), "flipped angle signs (omega, phi, kappa"),
    "omega flipped": (_flipped("omega"), "flipped angle signs (omega with"),
    "phi, kappa flipped": (_flipped("phi", "kappa"), "flipped angle signs (phi, kappa"),
    "kappa + 180": (dict(RIGHT, kappa=RIGHT["kappa"] + 180.0), "kappa is 180 deg off"),
    "kappa - 180": (dict(RIGHT, kappa=RIGHT["kappa"] - 180.0), "kappa is 180 deg off"),
    "pp sign": (_answer(Camera(-EX.camera.x0, -EX.camera.y0, EX.camera.f)), "sign of the principal point"),
    "rounded to 0.1": ({k: round(v, 1) for k, v in RIGHT.items()}, "rounded too coarsely"),
    "centre rounded to 1 m": (dict(RIGHT, **{k: round(RIGHT[k]) for k in KEYS[3:]}), "rounded too coarsely"),
}


@pytest.mark.parametrize("name", sorted(MISTAKES))
def test_resection_hint(name):
    answer, words = MISTAKES[name]
    report = check_exercise_resection(answer)
    assert not report.all_correct and report.hint and words in report.hint, (name, repr(report))
    assert "use all GCPs with equal weights" not in report.hint


def test_the_misleading_hint_is_gone_and_graded_mode_keeps_hints():
    assert check_exercise_resection(RIGHT).all_correct
    assert check_exercise_resection({k: round(v, 3) for k, v in RIGHT.items()}).all_correct  # as the task asks
    set_feedback_mode("graded")
    try:
        report = check_exercise_resection(MISTAKES["kappa + 180"][0])
        rounded = check_exercise_resection(MISTAKES["rounded to 0.1"][0])
    finally:
        set_feedback_mode(None)
    assert "kappa is 180 deg off" in report.hint and "off by" not in repr(report)
    assert "rounded" not in rounded.hint and "0.001 deg" in rounded.hint  # no oracle of closeness when graded
