"""The exercises' checks: each says whether an exercise is right, and never stops the chapter.

Every exercise is declared once, in its chapter's module of this package
(:func:`~sbrlib.course.student.checks.exercise.declare`): the name the student writes, the cases the
notebook's check shows, a generator of grading's hidden cases, sbrlib's reference, how an answer
is judged and the hints. ``check("run_rewards", run_rewards)``, the cell under an exercise, runs
the student's function on the shown cases, judges the answers against the reference, and shows
one line as the cell's output:

- ``✓ ...`` when every case agrees;
- ``✗ ...`` and a hint naming the first case that differs (or, when the student's code raised,
  the error, the case's input and the student's own lines of its traceback, none of sbrlib's);
- ``○ NAME is not written yet ...`` when the function still raises ``NotImplementedError``, the
  student edition's stub; the cells after it then use sbrlib's reference (see :func:`is_written`,
  and :func:`passes`, which also falls back on it for code that does not pass its check yet).

So a chapter runs top to bottom under JupyterLab's Run All whatever state its exercises are in.
A chapter's optional challenge (``Exercise.challenge``) is checked the same way: its check is the
command that measures it, and its ○ line says it is not taken.
``ask("NAME")`` shows one of the chapter's concept questions, which the same modules declare
(:mod:`sbrlib.course.student.concepts`).
The book build and nbval run the solution edition with the environment variable ``SBRLIB_CHECKS``
set to ``strict``: there a check that does not pass raises :class:`CheckFailed` instead, and the
build fails, so the reference solutions stay checked.

The line is shown broken at spaces into lines of at most :data:`LINE_WIDTH` characters
(:func:`shown_text`): JupyterLab breaks an output line that does not fit at any character, a
number's digits included. The shown line carries its result in the output's metadata (see
:mod:`sbrlib.course.contract`) for the benchmarks that count unwritten exercises. Grading does
not read it: it calls the student's functions on hidden cases itself
(:mod:`sbrlib.course.instructor.grading`).
"""

from __future__ import annotations

import os
import textwrap

from sbrlib.course.contract import (
    EXERCISE_KEY,
    METADATA_KEY,
    NOT_WRITTEN,
    PASSED,
    RESULT_KEY,
    RESULTS,
    WRONG,
    sbrlib_metadata,
)
from sbrlib.course.student.checks import (  # noqa: F401 - each declares its chapter's exercises
    deep_rl_cartpole,
    discounted_rewards,
    imitation_learning,
    pid_expert,
    policy_improvement,
    q_learning,
    reward_design,
)
from sbrlib.course.student.checks.answers import answer
from sbrlib.course.student.checks.exercise import (
    EXERCISES,
    SYMBOLS,
    CheckResult,
    Exercise,
    challenge_of,
    exercises_of,
    verdict,
)
from sbrlib.course.student.concepts import ask

__all__ = ["EXERCISES", "LINE_WIDTH", "NOT_WRITTEN", "PASSED", "RESULTS", "STRICT",
           "STRICT_VARIABLE", "WRONG", "CheckFailed", "CheckResult", "Exercise", "ask",
           "challenge_of", "check", "exercises_of", "is_written", "passes", "shown_result",
           "shown_text"]

#: the longest line a check shows, in characters: the notebooks' own line length
LINE_WIDTH = 88

#: the environment variable, and its value, under which a check that does not pass raises
STRICT_VARIABLE, STRICT = "SBRLIB_CHECKS", "strict"


class CheckFailed(AssertionError):
    """A check did not pass while ``SBRLIB_CHECKS=strict``; the message is the line it shows."""


def check(name: str, answer_given=None) -> None:
    """Check the student's ``answer_given`` (the function or class they wrote) for the exercise
    called ``name`` on its shown cases, and show the result (see the module's docstring). An
    exercise on a file the notebook saved (``Exercise.file``) is called with no answer: it
    judges that file, in the notebook's folder.

    Raises:
        ValueError: no exercise is called ``name``.
        CheckFailed: under ``SBRLIB_CHECKS=strict``, the exercise did not pass.
    """
    exercise = _exercise(name)
    found = outcome(exercise, answer_given if exercise.file is None else exercise.file)
    if found.result != PASSED and os.environ.get(STRICT_VARIABLE) == STRICT:
        if found.result == NOT_WRITTEN:
            raise CheckFailed(f"{name} raises NotImplementedError: under "
                              f"{STRICT_VARIABLE}={STRICT} every exercise is written")
        raise CheckFailed(found.message)
    _show(found)


def _exercise(name: str) -> Exercise:
    """The exercise called ``name``.

    Raises:
        ValueError: no exercise is called ``name``.
    """
    if name not in EXERCISES:
        raise ValueError(f"no exercise is called {name!r}; the course's are "
                         f"{', '.join(EXERCISES)}")
    return EXERCISES[name]


def outcome(exercise: Exercise, answer_given) -> CheckResult:
    """The verdict on ``answer_given`` (for an exercise on a file, the file's name) for
    ``exercise``'s shown cases, whatever its code does."""
    if exercise.file is None and not callable(answer_given):
        return CheckResult(exercise.name, WRONG, (
            f"{SYMBOLS[WRONG]} {exercise.name}: the check takes your {exercise.name} itself (a "
            f"function or class, not its result), got {answer_given!r} "
            f"({type(answer_given).__name__})."[:400]))
    answers = [answer(exercise.call, answer_given, case) for case in exercise.shown]
    return verdict(exercise, exercise.shown, answers)


def passes(name: str, answer_given) -> bool:
    """True when the student's ``answer_given`` passes the check of the exercise ``name`` (its
    shown cases): later cells run on the student's code where it passes, on sbrlib's reference
    where not, so that a mistake the check names stops no later cell. One printed line says so
    for code that is written but does not pass yet.

    Raises:
        ValueError: no exercise is called ``name``.
    """
    found = outcome(_exercise(name), answer_given)
    if found.result == WRONG:
        print(f"{name} does not pass its check yet; the cells below use sbrlib's reference")
    return found.result == PASSED


def is_written(function, *example_args) -> bool:
    """True when ``function(*example_args)`` runs: later cells use the student's code where it
    is written, sbrlib's where not. False when it raises NotImplementedError, the student
    edition's stub, and also when it raises anything else, which one printed line names (the
    cells then go on with sbrlib's reference, and the exercise's check says what is wrong)."""
    try:
        function(*example_args)
    except NotImplementedError:
        return False
    except (Exception, SystemExit) as error:  # noqa: BLE001 - a student's error stops nothing
        name = getattr(function, "__name__", "it")
        print(f"{name} raised {type(error).__name__}: {error}; the cells below use sbrlib's "
              "reference instead")
        return False
    return True


def shown_text(message: str, width: int = LINE_WIDTH) -> str:
    """``message`` as a check shows it: each of its lines broken at spaces into lines of at most
    ``width`` characters, a continuation indented two spaces more than its line. A word, a number
    included, is never broken, and one longer than ``width`` stays whole on a line of its own;
    the words and their order are the message's."""
    lines = []
    for line in message.splitlines():
        indent = line[:len(line) - len(line.lstrip())]
        lines += textwrap.wrap(line, width, subsequent_indent=indent + "  ",
                               break_long_words=False, break_on_hyphens=False) or [""]
    return "\n".join(lines)


def _show(found: CheckResult) -> None:
    """Show the line (:func:`shown_text`) as the cell's output, its result in the output's
    metadata (plain print outside IPython)."""
    text = shown_text(found.message)
    try:
        from IPython import get_ipython
    except ImportError:
        get_ipython = None
    if get_ipython is None or get_ipython() is None:
        print(text)
        return
    from IPython.display import display

    display({"text/plain": text}, raw=True,
            metadata={METADATA_KEY: {EXERCISE_KEY: found.exercise, RESULT_KEY: found.result}})


def shown_result(output: dict) -> CheckResult | None:
    """The check result a notebook output shows (an output as nbformat stores it, a dict), or
    None for any other output, whatever its metadata holds."""
    shown = sbrlib_metadata(output)
    if shown.get(RESULT_KEY) not in RESULTS:
        return None
    exercise, data = shown.get(EXERCISE_KEY), output.get("data")
    line = data.get("text/plain", "") if isinstance(data, dict) else ""
    return CheckResult(exercise if isinstance(exercise, str) else "", shown[RESULT_KEY],
                       str(line))
