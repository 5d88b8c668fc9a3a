"""Grading's last cell of a notebook: the exercises' functions called on hidden cases.

:func:`probe_source` writes a code cell that runs, in the executed notebook's kernel, the text of
:mod:`sbrlib.course.student.checks.answers` and of each exercise's ``call`` function, compiled
afresh in a namespace of their own, so that nothing a notebook's cell replaced in sbrlib (a check, a
private helper) takes part. The cell's value is the answers as JSON text
(:func:`~sbrlib.course.student.checks.answers.answers_json`); grading judges them in its own
process.
"""

from __future__ import annotations

import inspect
import json
import textwrap

from sbrlib.course.student.checks import answers
from sbrlib.course.student.checks.exercise import Exercise

#: the file name the probe's code is compiled under (its frames are never the student's)
PROBE_FILE = "<sbrlib grading>"


def probe_source(exercises: tuple[Exercise, ...], cases: dict[str, list]) -> str:
    """The probe cell for ``exercises``, calling each on ``cases[exercise.name]``.

    Raises:
        ValueError: two exercises' call functions share a name but not their code.
    """
    calls: dict[str, str] = {}
    for exercise in exercises:
        source = textwrap.dedent(inspect.getsource(exercise.call))
        if calls.setdefault(exercise.call.__name__, source) != source:
            raise ValueError(f"two call functions are named {exercise.call.__name__}")
    code = "\n\n".join([inspect.getsource(answers), *calls.values()])
    plan = {e.name: {"call": e.call.__name__, "cases": cases[e.name], "seconds": e.seconds,
                     "file": e.file} for e in exercises}
    namespace = {"__name__": "sbrlib_grading", "__file__": PROBE_FILE}
    return (f"__sbrlib_grading = {namespace!r}\n"
            f"exec(compile({code!r}, {PROBE_FILE!r}, 'exec'), __sbrlib_grading)\n"
            f"__sbrlib_grading['answers_json']({json.dumps(plan)!r}, globals())")


def probe_seconds(exercises: tuple[Exercise, ...]) -> float:
    """How long the probe cell may run: every exercise's time, and 30 s to start."""
    return 30.0 + sum(exercise.seconds for exercise in exercises)
