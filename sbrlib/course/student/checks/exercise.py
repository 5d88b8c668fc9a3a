"""An exercise, declared once: what the student writes, how it is called and judged, on which
cases.

Each chapter's module in this package declares its exercises with :func:`declare`; the
notebook's check (:func:`sbrlib.course.student.checks.check`), the student edition and grading all
read those declarations from :data:`EXERCISES`. A verdict (:func:`verdict`) is the same wherever the
answers come from: called in the student's kernel by the notebook's check, or read back from an
executed notebook's kernel by grading, which judges them in its own process against sbrlib's
reference.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from sbrlib.course.contract import NOT_WRITTEN, PASSED, WRONG
from sbrlib.course.student.checks.answers import answer
from sbrlib.course.student.checks.compare import short

SYMBOLS = {PASSED: "✓", WRONG: "✗", NOT_WRITTEN: "○"}


@dataclass(frozen=True)
class Raised:
    """An answer that is an exception: its type's name, message and the student's frames."""

    kind: str
    message: str
    where: tuple[tuple[str, int, str], ...] = ()

    @classmethod
    def of(cls, found: dict) -> Raised:
        """The Raised an answer dict describes (see :mod:`sbrlib.course.student.checks.answers`)."""
        where = tuple((str(name), int(line), str(text)) for name, line, text in
                      found.get("where", ()))
        return cls(str(found["raised"]), str(found.get("message", "")), where)


@dataclass(frozen=True)
class Exercise:
    """One exercise of a chapter.

    Attributes:
        name: what the student writes: the function or class of this name that the chapter's
            solution cell defines (for an exercise on a ``file``, the name of what it holds).
        chapter: the file stem of the chapter's notebook ("01_discounted_rewards").
        call: ``call(function, case)`` runs the student's ``function`` (or class) on one case
            and returns what is judged. Grading runs it, from its source, in the executed
            notebook's kernel: it uses nothing but its arguments, the builtins and what it
            imports itself.
        expect: ``expect(case)``, sbrlib's answer to a case (what ``call`` returns for a right
            function); it may raise, as for input a right function must refuse.
        judge: ``judge(got, expected, case)`` is None when ``got`` is right, else what is wrong,
            with a hint that names the likely mistake. ``got`` and ``expected`` are data (see
            :func:`sbrlib.course.student.checks.answers.to_data`), or a :class:`Raised` where the
            call raised; ``got`` is one only where ``expected`` is one too (the verdict reports any
            other exception).
        shown: the cases the notebook's check runs, in order: plain data.
        hidden: ``hidden(rng)``, grading's cases, drawn from a ``numpy.random.Generator`` whose
            seed the grading run chooses: plain data, of the same kinds as ``shown``.
        passed: what the check's ✓ line says, ``{cases}`` standing for how many cases passed;
            or ``passed(cases, answers)``, the line from the cases and the answers given.
        references: the names of sbrlib's functions and classes that ``expect`` uses; a
            solution that uses one of them is flagged by grading's scan.
        seconds: how long its calls on the hidden cases may take in all, in grading.
        file: for an exercise that judges a file the notebook saves (a trained network) instead
            of a function the student writes: the file's name, in the notebook's folder, which
            ``call`` gets in place of a function. None for every other exercise.
        made_by: for an exercise on a ``file``: the function, defined by the chapter's
            solution cell and written by the student, whose result the notebook saves to the
            file (its stub is the student edition's); None where the chapter's earlier
            exercises make the file.
        challenge: True for the chapter's optional challenge (at most one a chapter): a
            measured target beyond the chapter's exercises, which no later cell uses; its check
            is the command that measures it, its ✓ and ✗ lines say the measured figure beside
            the target, and grading scores it in a column of its own, apart from the exercises
            passed.
    """

    name: str
    chapter: str
    call: Callable[[Any, Any], Any]
    expect: Callable[[Any], Any]
    judge: Callable[[Any, Any, Any], str | None]
    shown: tuple
    hidden: Callable[[Any], list]
    passed: str | Callable[[list, list], str]
    references: tuple[str, ...]
    seconds: float = 30.0
    file: str | None = None
    made_by: str | None = None
    challenge: bool = False


#: every exercise of the course, by its name
EXERCISES: dict[str, Exercise] = {}


def declare(**fields) -> Exercise:
    """Declare an exercise (the fields of :class:`Exercise`) and register it in
    :data:`EXERCISES`.

    Raises:
        ValueError: an exercise of that name is declared already, or a second challenge of its
            chapter.
    """
    exercise = Exercise(**{**fields, "shown": tuple(fields["shown"]),
                           "references": tuple(fields["references"])})
    if exercise.name in EXERCISES:
        raise ValueError(f"the exercise {exercise.name!r} is declared twice")
    if exercise.challenge and challenge_of(exercise.chapter) is not None:
        raise ValueError(f"{exercise.chapter} has a challenge already, "
                         f"{challenge_of(exercise.chapter).name!r}")
    EXERCISES[exercise.name] = exercise
    return exercise


def exercises_of(chapter: str) -> tuple[Exercise, ...]:
    """The exercises of the chapter whose notebook's file stem is ``chapter``, in order, its
    challenge (if any) among them."""
    return tuple(exercise for exercise in EXERCISES.values() if exercise.chapter == chapter)


def challenge_of(chapter: str) -> Exercise | None:
    """The optional challenge of the chapter whose notebook's file stem is ``chapter``, or
    None."""
    return next((e for e in exercises_of(chapter) if e.challenge), None)


@dataclass(frozen=True)
class CheckResult:
    """A verdict: the exercise's name, one of the contract's RESULTS, the line shown."""

    exercise: str
    result: str
    message: str


def _expected(exercise: Exercise, case) -> Any:
    found = answer(lambda expect, known: expect(known), exercise.expect, case)
    return Raised.of(found) if "raised" in found else found["value"]


def verdict(exercise: Exercise, cases, answers) -> CheckResult:
    """Judge the answers (see :mod:`~sbrlib.course.student.checks.answers`) to ``cases``, one each,
    in order: ``○`` not written when any raised NotImplementedError (the student edition's stub),
    ``✗`` at the first answer that is wrong or an exception the reference does not raise, ``✓`` when
    all are right."""
    values = []
    for case, found in zip(cases, answers, strict=True):
        got = Raised.of(found) if "raised" in found else found["value"]
        values.append(got)
        if isinstance(got, Raised) and got.kind == "NotImplementedError":
            return CheckResult(exercise.name, NOT_WRITTEN, _not_written_line(exercise))
        expected = _expected(exercise, case)
        if isinstance(got, Raised) and not isinstance(expected, Raised):
            return CheckResult(exercise.name, WRONG, _raised_line(exercise.name, got, case))
        try:
            hint = exercise.judge(got, expected, case)
        except Exception as error:  # noqa: BLE001 - what it returned is not what was asked for
            hint = (f"the check could not use what it returned ({type(error).__name__}: "
                    f"{error}). Hint: return what its docstring says, of the type it says.")
        if hint:
            return CheckResult(exercise.name, WRONG, f"{SYMBOLS[WRONG]} {exercise.name}: {hint}")
    line = (exercise.passed(cases, values) if callable(exercise.passed) else
            exercise.passed.format(cases=len(cases)))
    return CheckResult(exercise.name, PASSED, f"{SYMBOLS[PASSED]} {line}")


def _not_written_line(exercise: Exercise) -> str:
    """The ○ line of an exercise not written yet (its function's stub raised
    NotImplementedError, or its file is not saved), or of a challenge not taken."""
    if exercise.challenge:
        how = ("write it in the cell above, run that cell" if exercise.file is None else
               f"write {exercise.made_by} above, run the cells that save {exercise.file}")
        return (f"{SYMBOLS[NOT_WRITTEN]} {exercise.name}: the optional challenge is not taken; "
                f"nothing in the chapter needs it. To take it, {how}, then this check, which "
                "measures it.")
    if exercise.file is None:
        return (f"{SYMBOLS[NOT_WRITTEN]} {exercise.name} is not written yet; the chapter goes on "
                "with sbrlib's reference. Write it in the cell above, run that cell, then this "
                "check.")
    return (f"{SYMBOLS[NOT_WRITTEN]} {exercise.name}: no {exercise.file} is saved yet; the cell "
            "above saves it once your own network is trained, and this check then scores it.")


#: the most entries of a list that the ✗ line of an exception writes out of its case's input
CASE_ENTRIES = 20


def _raised_line(name: str, error: Raised, case) -> str:
    """The ✗ line for an exception from a call on ``case``: its type and message, the case's
    input (:func:`~sbrlib.course.student.checks.compare.short`, lists of up to
    :data:`CASE_ENTRIES` entries in full), then where in the student's code it happened. With no
    frame of the student's, their code did not raise: the call could not use what it
    returned."""
    what, given = f"{error.kind}: {error.message}", short(case, CASE_ENTRIES)
    if not error.where:
        return (f"{SYMBOLS[WRONG]} {name}: the check could not use what it returned ({what}) "
                f"on the check's case {given}. Hint: return what its docstring says, of the "
                "type it says.")
    where = "".join(f"\n    in {function}, line {line}" + (f": {text}" if text else "")
                    for function, line, text in error.where)
    return (f"{SYMBOLS[WRONG]} {name} raised {what}\n    on the check's case {given}{where}\n"
            "Hint: run your function on a small example of your own to see where it fails.")
