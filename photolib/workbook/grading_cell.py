"""The score of an nbgrader test cell, from the pristine check in a fresh Python process.

A check cell ends with ``graded_score("5.1", answers_dlt, 7)``. :func:`graded_score` sends the
answers, as plain data (JSON), to ``python -m photolib.workbook.exercises check 5.1 --points 7`` in a
fresh process (:func:`check_main`), which scores them with the pristine check of
:data:`~photolib.workbook.grading.GRADED` for the student's data, as a grader scores
(:func:`~photolib.workbook.exercises.feedback.scoring`). Replacing the check functions in the kernel
therefore changes nothing.

nbgrader gives a test cell full marks when it shows neither an error nor a result, and partial credit
from the first ``execute_result`` it shows (``nbgrader.utils.determine_grade``). So that a student's
cell cannot make the score vanish (``get_ipython().ast_node_interactivity = "none"``, a hidden result),
the cell **raises unless the fresh process says full marks**: a missing score costs the points
instead of giving them. Under nbgrader's autograde the score is first published as the cell's result
through the shell's display hook (whatever the interactivity), so partial credit still reaches nbgrader
ahead of the error; so it is in the self-study mode (the book shows it as ``score: 7.0 of 7``). In the
course mode only "all answers right" or "not all answers are right yet" is said (a number would tell
how many of the counts that the course mode keeps back are right), and in the exam mode only
"recorded" (the cell always raises there: it says nothing of the score).

What a student's kernel can still do, plainly: it runs the cell, so a student who replaces
``graded_score`` itself, ``subprocess``, or the shell's display hook can forge a result. The test
cells make that harder, not impossible; the grade command
(``python -m photolib.workbook.exercises grade``), which never trusts the kernel with a score, is the
authoritative grader for exams.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Sequence

__all__ = ["NotFullMarks", "plain_data", "fresh_score", "graded_score", "check_main"]

#: How long the fresh process may take, s.
TIMEOUT = 300


class NotFullMarks(Exception):  # noqa: N818 (the name is what the student reads)
    """A test cell's exercise has not (yet) all its answers right: the cell fails, so a lost score costs points."""


def plain_data(value: object, depth: int = 0) -> object:
    """``value`` as JSON data (numpy arrays and numbers as lists and floats); anything else is None.

    >>> plain_data({"2": (1, 2.5)}), plain_data(object())
    ({'2': [1, 2.5]}, None)
    """
    if depth > 8:
        return None
    if value is None or type(value) in (bool, int, float, str):
        return value
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):
        return plain_data(value.tolist(), depth + 1)
    if type(value) in (list, tuple):
        return [plain_data(v, depth + 1) for v in value]
    if type(value) is dict:
        return {str(k): plain_data(v, depth + 1) for k, v in value.items()}
    return None


def fresh_score(exercise: str, answers: object, points: float) -> dict:
    """Score ``answers`` of ``exercise`` in a fresh process: ``{"score": s, "points": p, "feedback": text}``.

    The process inherits the kernel's working directory and environment (whose student, which mode).

    Raises
    ------
    NotFullMarks
        When the fresh process gives no score (it failed, or timed out).
    """
    payload = json.dumps({"answers": plain_data(answers)}, allow_nan=True)
    cmd = [sys.executable, "-m", "photolib.workbook.exercises", "check", exercise, "--points", repr(float(points))]
    try:
        proc = subprocess.run(cmd, input=payload, capture_output=True, text=True, timeout=TIMEOUT)
        result = json.loads(proc.stdout.strip().splitlines()[-1])
        float(result["score"])
    except (OSError, subprocess.SubprocessError, ValueError, IndexError, KeyError, TypeError):
        raise NotFullMarks(f"{exercise}: the check could not score the answers (0 points)") from None
    return result


def _publish(score: float) -> None:
    """The score as the cell's result (an ``execute_result``), through the shell's display hook directly."""
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is None:
        return
    shell.custom_exceptions = ()  # a student's handler must not swallow the error that follows
    hook = shell.displayhook
    hook.start_displayhook()
    hook.write_output_prompt()
    hook.write_format_data({"text/plain": repr(float(score))}, {})
    hook.finish_displayhook()


def graded_score(exercise: str, answers: object, points: float) -> None:
    """The test cell's score from the fresh process; raises :class:`NotFullMarks` unless it is full marks.

    Parameters
    ----------
    exercise : str
        The exercise (``"5.1"``; the names of :data:`~photolib.workbook.grading.GRADED`).
    answers : object
        The answer variable.
    points : float
        The points of the test cell (its nbgrader metadata).
    """
    from .exercises.feedback import feedback_mode

    result = fresh_score(exercise, answers, points)
    score, full = float(result["score"]), math.isclose(float(result["score"]), float(points))
    mode = feedback_mode()
    autograde = os.environ.get("NBGRADER_EXECUTION") == "autograde"
    if autograde:
        print(f"as graded (a fresh process, the pristine check):\n{result['feedback']}")
    if autograde or mode == "self-study":
        _publish(score)
        if not full:
            raise NotFullMarks(f"{exercise}: {score:g} of {points:g} points")
        return
    if mode == "exam":
        raise NotFullMarks(f"{exercise}: recorded (exam: scored when graded)")
    if not full:
        raise NotFullMarks(f"{exercise}: not all answers are right yet")
    print(f"{exercise}: all answers right")


def check_main(argv: Sequence[str]) -> int:
    """``check EXERCISE --points P``: the answers as JSON on stdin, one JSON line out (score, points, feedback)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m photolib.workbook.exercises check")
    parser.add_argument("exercise")
    parser.add_argument("--points", type=float, default=1.0)
    args = parser.parse_args(argv)
    from .exercises.feedback import scoring
    from .grading import GRADED

    checks = {name: check for exercises in GRADED.values() for name, _, check in exercises}
    if args.exercise not in checks:
        print(f"error: no exercise {args.exercise!r} (known: {', '.join(checks)})", file=sys.stderr)
        return 2
    try:
        answers = json.loads(sys.stdin.read() or "{}").get("answers")
    except (ValueError, AttributeError):
        answers = None
    with scoring():
        report = checks[args.exercise](answers)
        out = {"score": report.score(args.points), "points": args.points, "feedback": repr(report)}
    print(json.dumps(out))
    return 0
