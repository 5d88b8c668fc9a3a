"""Grading a class, and a student's preview of their own verdicts.

``python -m sbrlib.grade SUBMISSIONS --out grades.csv`` (``make grade SUBMISSIONS=DIR``, as root)
grades every notebook that :func:`~sbrlib.course.instructor.grading.submissions.find_submissions`
finds; ``python -m sbrlib.grade --self NOTEBOOK`` gives one student the verdicts grading would
compute, on hidden cases of its own, without a sandbox (it is the student's own code, on their own
machine). For each notebook (:func:`grade_notebook`):

1. A file that is no notebook, or holds another chapter than its name says, is marked and not run.
2. The scan (:mod:`~sbrlib.course.instructor.grading.scan`) flags code that uses the sbrlib
   function an exercise is graded against, or patches a module.
3. The notebook runs with its outputs cleared (what its file showed is ignored), every cell, in
   the sandbox (:mod:`~sbrlib.course.instructor.grading.sandbox`) within the time limit, and then
   grading's own last cell calls each exercise's function on hidden cases drawn at grading time from
   the run's seed, and gives their answers back as data
   (:mod:`~sbrlib.course.instructor.grading.runner`).
4. Grading judges those answers against sbrlib's reference in its own process
   (:func:`sbrlib.course.student.checks.exercise.verdict`): what a notebook's cells display, and any
   change they make to sbrlib's checks, take no part.

The CSV has one row per student and chapter that anyone handed in, and one per notebook whose name
holds no chapter: student, chapter, outcome (``ran``, ``timed out after N s``, ``kernel died ... in
code cell N``, ``memory limit 4 GiB exceeded in code cell N``, ``process limit 256 reached in code
cell N``, ``not a notebook: ...``, ``holds chapter ...``, ``not a chapter of the course ...``,
``names no chapter of the course``, ``not handed in``, ``grading failed: ...``), seconds, exercises
passed ("k of n"); for each exercise its name, result (``passed``, ``wrong``, ``not written``,
``not run``) and hint; the optional challenge's name, result and what its check says (the measured
figure beside the target, or why there is none), apart from the exercises passed; the flags; the
answers written ("k of n") and for each question whether its answer cell holds text (``yes``,
``no``, ``no cell``); the concept questions answered right ("k of n") and for each its name and the
answer the file saved (``right``, ``wrong``, ``not answered``:
:func:`sbrlib.course.student.concepts.answers_in`, read from the file as it was handed in, before
anything runs); the first error a cell showed; and the student's other files of the chapter, not
graded. Text from a notebook is cut to :data:`CUT` characters. Beside it, ``NAME_summary.csv``
counts, per chapter and exercise (the challenge among them), how many handed-in notebooks had each
result and how many were flagged; it is also printed.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import secrets
import signal
import subprocess
import sys
import tempfile
import threading
import time
import zlib
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sbrlib.core.validation import require_count, require_number
from sbrlib.course.contract import (
    NOT_WRITTEN,
    PASSED,
    QUESTION_KEY,
    WRONG,
    YOUR_ANSWER_TAG,
    sbrlib_metadata,
    tags,
)
from sbrlib.course.instructor.grading import runner
from sbrlib.course.instructor.grading.probe import probe_seconds, probe_source
from sbrlib.course.instructor.grading.sandbox import (
    Cgroup,
    Limits,
    require_sandbox,
    sandbox_command,
)
from sbrlib.course.instructor.grading.scan import flags
from sbrlib.course.instructor.grading.submissions import (
    Chapter,
    chapter_of,
    course_chapters,
    find_submissions,
    read_notebook,
)
from sbrlib.course.instructor.student_edition import answer_written
from sbrlib.course.student.checks import EXERCISES, exercises_of
from sbrlib.course.student.checks.exercise import Exercise, verdict
from sbrlib.course.student.concepts import NOT_ANSWERED, RIGHT, answers_in

TIME_LIMIT = 600.0  # seconds a notebook, by default
NOT_RUN = "not run"
NOT_HANDED_IN, NAMES_NO_CHAPTER = "not handed in", "names no chapter of the course"
#: the longest text from a notebook a CSV cell holds, in characters
CUT = 400
#: the most a sandboxed run may write to grading, in bytes (its report is far smaller)
MAX_REPORT = 16 * 2**20


def cut(text: str, length: int = CUT) -> str:
    """``text`` on one line, at most ``length`` characters (ending in "…" if cut)."""
    text = " ".join(str(text).split())
    return text if len(text) <= length else text[:length - 1] + "…"


@dataclass
class Grade:
    """One student's result in one chapter (a row of the CSV)."""

    student: str
    chapter: Chapter
    outcome: str = NOT_HANDED_IN
    seconds: float | None = None
    results: dict[str, tuple[str, str]] = field(default_factory=dict)  # exercise -> result, hint
    flags: list[str] = field(default_factory=list)
    answers: dict[int, str] = field(default_factory=dict)  # question number -> yes/no
    concepts: dict[str, str] = field(default_factory=dict)  # concept question -> its answer
    errors: list[tuple[int, str]] = field(default_factory=list)  # (code cell, error) in order
    not_graded: list[str] = field(default_factory=list)  # more files of the chapter, ignored

    def result(self, exercise: str) -> tuple[str, str]:
        return self.results.get(exercise, (NOT_RUN, ""))

    @property
    def error(self) -> str:
        """The first error a cell showed, with its code cell's number, or ""."""
        return f"code cell {self.errors[0][0]}: {self.errors[0][1]}" if self.errors else ""


def hidden_cases(seed: int, exercises=None) -> dict[str, list]:
    """Every exercise's hidden cases (or only ``exercises``'), drawn from ``seed`` and the
    exercise's name: the same seed gives the same cases."""
    chosen = EXERCISES.values() if exercises is None else exercises
    return {e.name: e.hidden(np.random.default_rng([seed, zlib.crc32(e.name.encode())]))
            for e in chosen}


# --- running a notebook ------------------------------------------------------------------------
@dataclass(frozen=True)
class Run:
    """What running a notebook gave: the runner's report, seconds, the limits it hit, and the
    most memory (bytes) and tasks it held at once (0 where unknown)."""

    report: dict
    seconds: float
    hit: tuple[str, ...] = ()
    peak: tuple[int, int] = (0, 0)


def _read(stream, into: list, most: int, keep_last: bool = False) -> None:
    """Read ``stream`` to its end into ``into``, keeping at most ``most`` bytes: the first ones,
    or the last ones if ``keep_last``."""
    kept = 0
    while chunk := stream.read(65536):
        if keep_last:
            into.append(chunk)
            kept += len(chunk)
            while kept - len(into[0]) >= most:
                kept -= len(into.pop(0))
        elif kept < most:
            into.append(chunk[:most - kept])
            kept += len(into[-1])


def run_sandboxed(nb, probe: str, time_limit: float, probe_time: float,
                  limits: Limits) -> Run:
    """Run a notebook and its probe (:func:`sbrlib.course.instructor.grading.runner.run`) in the
    sandbox."""
    plan = json.dumps({"notebook": nb, "probe": probe, "time_limit": time_limit,
                       "probe_seconds": probe_time}).encode()
    cgroup = Cgroup(limits)
    command = cgroup.command([*sandbox_command(limits), sys.executable, "-m", runner.__name__])
    started = time.perf_counter()
    output, errors, readers, timed_out = [], [], [], False
    try:
        process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, env={"PATH": os.defpath},
                                   start_new_session=True)
        readers = [threading.Thread(target=_read, args=(process.stdout, output, MAX_REPORT)),
                   threading.Thread(target=_read, args=(process.stderr, errors, 65536, True))]
        for reader in readers:
            reader.start()
        try:
            process.stdin.write(plan)
            process.stdin.close()
        except BrokenPipeError:
            pass
        try:
            process.wait(timeout=time_limit + probe_time + 60)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            timed_out = True
    finally:
        hit, peak = tuple(cgroup.hit()), cgroup.peak()
        cgroup.close()  # whatever is left: then nothing holds the pipes open
        for reader in readers:
            reader.join()
    seconds = time.perf_counter() - started
    if timed_out:
        return Run({"outcome": f"timed out after {time_limit:g} s"}, seconds, hit, peak)
    try:
        report = json.loads(b"".join(output))
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError):
        report = None
    if isinstance(report, dict):
        return Run(report, seconds, hit, peak)
    last = (b"".join(errors).decode(errors="replace").strip().splitlines() or [""])[-1]
    return Run({"outcome": f"the grading process ended ({process.returncode}) with no result: "
                           f"{cut(last)}"}, seconds, hit, peak)


def run_here(nb, probe: str, time_limit: float, probe_time: float) -> Run:
    """Run a notebook and its probe in a kernel of this machine's, in a temporary folder."""
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="sbrlib-self-") as folder:
        report = runner.run(nb, probe, time_limit, probe_time, Path(folder))
    return Run(report, time.perf_counter() - started)


# --- one notebook ------------------------------------------------------------------------------
def _outcome(report: dict, hit: tuple[str, ...], errors: list[tuple[int, str]]) -> str:
    """The outcome in words: the runner's, or which limit the notebook hit and where."""
    outcome = cut(report.get("outcome"), 300)
    if not hit:
        return outcome
    died = outcome.rsplit(" in code cell ", 1)
    where = died[1] if outcome.startswith("kernel died") and len(died) == 2 else (
        str(errors[0][0]) if errors else "")
    said = " and ".join(f"{limit} {'exceeded' if limit.startswith('memory') else 'reached'}"
                        for limit in hit)
    return f"{said} in code cell {where}" if where else said


def _errors(report: dict) -> list[tuple[int, str]]:
    found = report.get("errors")
    if not isinstance(found, list):
        return []
    return [(item[0], cut(item[1], 300)) for item in found
            if isinstance(item, list) and len(item) == 2 and isinstance(item[0], int)]


def _judge(exercise: Exercise, cases: list, report: dict) -> tuple[str, str]:
    """The result and hint of one exercise from the answers a run gave back."""
    answers = report.get("answers")
    found = answers.get(exercise.name) if isinstance(answers, dict) else None
    if not (isinstance(found, list) and len(found) == len(cases)
            and all(isinstance(a, dict) and ("value" in a or isinstance(a.get("raised"), str))
                    for a in found)):
        why = report.get("probe") or "its answers could not be read"
        return NOT_RUN, cut(why)
    try:
        judged = verdict(exercise, cases, found)
    except Exception as error:  # noqa: BLE001 - answers of any shape, judged or refused
        return WRONG, cut(f"its answers could not be judged: {type(error).__name__}: {error}")
    kept = judged.result != PASSED or exercise.challenge  # a met challenge says its figure
    return judged.result, cut(judged.message) if kept else ""


def grade_notebook(grade: Grade, path: Path, chapters: dict[str, Chapter], cases: dict,
                   time_limit: float, limits: Limits | None) -> Grade:
    """Grade the notebook at ``path`` into ``grade``, running it only if it holds the chapter its
    name says; in the sandbox with ``limits``, or in a kernel of this machine's where ``limits``
    is None. Whatever the file holds, this returns."""
    try:
        nb, why = read_notebook(path)
        if nb is None:
            grade.outcome = why
            return grade
        holds = chapter_of(nb, chapters)
        if holds != grade.chapter.stem:
            grade.outcome = (f"holds chapter {holds}, not {grade.chapter.stem}" if holds else
                             f"not a chapter of the course (named as {grade.chapter.stem})")
            return grade
        exercises = exercises_of(holds)
        grade.flags = [cut(flag) for flag in flags(nb, exercises)]
        for cell in nb.cells:
            number = sbrlib_metadata(cell).get(QUESTION_KEY)
            if YOUR_ANSWER_TAG in tags(cell) and isinstance(number, int):
                grade.answers[number] = "yes" if answer_written(cell) else "no"
        grade.concepts = answers_in(nb, holds)
        probe = probe_source(exercises, cases)
        run = (run_here(nb, probe, time_limit, probe_seconds(exercises)) if limits is None else
               run_sandboxed(nb, probe, time_limit, probe_seconds(exercises), limits))
        grade.seconds = run.seconds
        grade.errors = _errors(run.report)
        grade.outcome = _outcome(run.report, run.hit, grade.errors)
        for exercise in exercises:
            grade.results[exercise.name] = _judge(exercise, cases[exercise.name], run.report)
    except Exception as error:  # noqa: BLE001 - one submission never stops the others
        grade.outcome = cut(f"grading failed: {type(error).__name__}: {error}", 300)
    return grade


# --- the class's tables ------------------------------------------------------------------------
def rows(grades: list[Grade]) -> tuple[list[str], list[list[str]]]:
    """The CSV's header and rows."""
    exercises = max((len(g.chapter.exercises) for g in grades), default=0)
    questions = max((g.chapter.questions for g in grades), default=0)
    concepts = max((len(g.chapter.concepts) for g in grades), default=0)
    header = ["student", "chapter", "outcome", "seconds", "exercises passed"]
    for number in range(1, exercises + 1):
        header += [f"exercise {number}", f"result {number}", f"hint {number}"]
    header += ["challenge", "challenge result", "challenge measured"]
    header += ["flags", "answers written"] + [f"question {n}" for n in range(1, questions + 1)]
    header += ["concepts right"]
    for number in range(1, concepts + 1):
        header += [f"concept {number}", f"concept answer {number}"]
    header += ["first error", "not graded"]
    table = []
    for grade in grades:
        chapter = grade.chapter
        results = [grade.result(exercise) for exercise in chapter.exercises]
        passed = sum(result == PASSED for result, _ in results)
        row = [grade.student, chapter.stem, grade.outcome,
               "" if grade.seconds is None else f"{grade.seconds:.1f}",
               f"{passed} of {len(results)}"]
        for number in range(exercises):
            if number < len(results):
                row += [chapter.exercises[number], *results[number]]
            else:
                row += ["", "", ""]
        row += ([chapter.challenge, *grade.result(chapter.challenge)] if chapter.challenge else
                ["", "", ""])
        answers = [grade.answers.get(n, "no cell") for n in range(1, chapter.questions + 1)]
        row += ["; ".join(grade.flags), f"{answers.count('yes')} of {len(answers)}"]
        row += answers + [""] * (questions - len(answers))
        chosen = [grade.concepts.get(name, NOT_ANSWERED) for name in chapter.concepts]
        row += [f"{chosen.count(RIGHT)} of {len(chosen)}"]
        for number in range(concepts):
            row += ([chapter.concepts[number], chosen[number]] if number < len(chosen) else
                    ["", ""])
        row += [grade.error, "; ".join(grade.not_graded)]
        table.append(row)
    return header, table


def summary(grades: list[Grade]) -> tuple[list[str], list[list[str]]]:
    """Per chapter and exercise, how many handed-in notebooks had each result, and how many of
    them were flagged for it."""
    kinds = [PASSED, WRONG, NOT_WRITTEN, NOT_RUN]
    header = ["chapter", "exercise", "handed in", *kinds, "flagged"]
    table = []
    chapters = {g.chapter.stem: g.chapter for g in grades}
    for stem, chapter in chapters.items():
        graded = [g for g in grades if g.chapter.stem == stem and g.outcome != NOT_HANDED_IN]
        for exercise in (*chapter.exercises, *filter(None, [chapter.challenge])):
            counts = Counter(g.result(exercise)[0] for g in graded)
            flagged = sum(any(f.startswith(f"{exercise} ") for f in g.flags) for g in graded)
            table.append([stem, exercise, str(len(graded)), *(str(counts[k]) for k in kinds),
                          str(flagged)])
    return header, table


def checked_arguments(submissions, out, time_limit, jobs) -> tuple[Path, Path, float, int]:
    """:func:`grade_class`'s arguments, checked (see there), in their plain types."""
    submissions, out = Path(submissions), Path(out)
    if not submissions.is_dir():
        raise ValueError(f"submissions: {submissions} is not a folder of submissions")
    if out.is_dir():
        raise ValueError(f"out: {out} is a folder; name the CSV file to write")
    if out.resolve().is_relative_to(submissions.resolve()):
        raise ValueError(f"out: {out} lies in the submissions folder; write the grades elsewhere")
    course = [Path(p).resolve() for p in (sys.prefix, sys.base_prefix, __file__)]
    if any(path.is_relative_to(submissions.resolve()) for path in course):
        raise ValueError(f"submissions: {submissions} holds the course's Python or sbrlib; put "
                         "the submissions in a folder of their own")
    return (submissions, out,
            require_number("time_limit (seconds)", time_limit, 0.0, include_low=False),
            require_count("jobs", jobs))


def grade_class(submissions: Path, out: Path, time_limit: float = TIME_LIMIT, jobs: int = 1,
                limits: Limits | None = None, seed: int | None = None) -> list[Grade]:
    """Grade every submission in ``submissions``, each in the sandbox within ``limits`` (default
    :class:`~sbrlib.course.instructor.grading.sandbox.Limits`' own), on hidden cases drawn from
    ``seed`` (default: a fresh one); write ``out`` and its summary beside it.

    Raises:
        ValueError: ``submissions`` is not a folder or holds the course's Python or sbrlib,
            ``out`` is a folder or lies in ``submissions``, a time limit that is not a positive
            number of seconds, or jobs that are not an integer >= 1 (before anything runs).
        SystemExit: no sandbox can be made here (see
            :func:`~sbrlib.course.instructor.grading.sandbox.require_sandbox`).
    """
    submissions, out, time_limit, jobs = checked_arguments(submissions, out, time_limit, jobs)
    limits = Limits() if limits is None else limits
    require_sandbox(limits)
    chapters = course_chapters()
    cases = hidden_cases(secrets.randbits(63) if seed is None else seed)
    found = find_submissions(submissions, chapters)
    students = sorted({student for student, _ in found.by_chapter}
                      | {student for student, _ in found.unnamed})
    handed_in = sorted({stem for _, stem in found.by_chapter})
    work = []
    for student in students:
        for stem in handed_in:
            paths = found.by_chapter.get((student, stem), [])
            grade = Grade(student, chapters[stem],
                          not_graded=[str(p.relative_to(submissions)) for p in paths[1:]])
            work.append((grade, paths[0] if paths else None))
        for named, path in found.unnamed:
            if named == student:
                nowhere = Chapter(path.name, "", (), 0)
                work.append((Grade(student, nowhere, outcome=NAMES_NO_CHAPTER), None))

    def one(item) -> Grade:
        grade, path = item
        return grade if path is None else grade_notebook(grade, path, chapters, cases,
                                                         time_limit, limits)

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        grades = list(pool.map(one, work))
    out.parent.mkdir(parents=True, exist_ok=True)
    for path, (header, table) in ((out, rows(grades)), (summary_path(out), summary(grades))):
        with path.open("w", newline="", encoding="utf-8") as file:
            csv.writer(file).writerows([header, *table])
    return grades


def summary_path(out: Path) -> Path:
    """Where the summary of the CSV ``out`` goes: ``NAME_summary.csv`` beside it."""
    return out.with_name(f"{out.stem}_summary{out.suffix}")


def preview(path: Path, time_limit: float = TIME_LIMIT, seed: int | None = None) -> Grade:
    """The verdicts grading would compute for the notebook at ``path``, on hidden cases of a
    fresh seed (or ``seed``), run in a kernel of this machine's without the sandbox."""
    chapters = course_chapters()
    nb, _ = read_notebook(path)
    stem = chapter_of(nb, chapters) if nb is not None else None
    chapter = chapters.get(stem) or Chapter(path.name, "", (), 0)
    cases = hidden_cases(secrets.randbits(63) if seed is None else seed,
                         exercises_of(chapter.stem))
    grade = Grade("you", chapter)
    if nb is not None and stem is None:
        grade.outcome = "not a chapter of the course"
        return grade
    return grade_notebook(grade, path, chapters, cases, time_limit, limits=None)


def _print_table(header: list[str], table: list[list[str]]) -> None:
    widths = [max(len(row[i]) for row in [header, *table]) for i in range(len(header))]
    for row in [header, *table]:
        print("  ".join(cell.ljust(width) for cell, width in zip(row, widths, strict=True)))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m sbrlib.grade",
        description=("Grade a class: every submitted notebook run in a sandbox, each exercise "
                     "judged on hidden cases, one CSV row per student and chapter. With --self, "
                     "preview one notebook's verdicts instead."))
    parser.add_argument("submissions", type=Path, nargs="?",
                        help="a folder per student, or notebooks named by student")
    parser.add_argument("--self", dest="own", type=Path, metavar="NOTEBOOK",
                        help="preview the verdicts of your own NOTEBOOK (no sandbox)")
    parser.add_argument("--out", type=Path, default=Path("grades.csv"), help="the CSV to write")
    parser.add_argument("--time-limit", type=float, default=TIME_LIMIT,
                        help=f"seconds a notebook may run (default {TIME_LIMIT:.0f})")
    parser.add_argument("--jobs", type=int, default=1, help="notebooks run side by side")
    parser.add_argument("--memory-limit", type=float, default=Limits().memory_bytes / 2**30,
                        help=f"GiB a notebook may use (default {Limits().memory})")
    parser.add_argument("--process-limit", type=int, default=Limits().processes,
                        help=f"processes and threads a notebook may run (default "
                             f"{Limits().processes})")
    parser.add_argument("--seed", type=int, help="the hidden cases' seed (default: a fresh one)")
    args = parser.parse_args(argv)
    if args.own is not None:
        if not args.own.is_file():
            parser.error(f"--self: {args.own} is not a file")
        grade = preview(args.own, args.time_limit, args.seed)
        print(f"{args.own}: {grade.outcome}")
        for exercise in grade.chapter.exercises:
            result, hint = grade.result(exercise)
            print(f"  {exercise}: {result}" + (f" ({hint})" if hint else ""))
        if grade.chapter.challenge:
            result, measured = grade.result(grade.chapter.challenge)
            print(f"  challenge {grade.chapter.challenge} (optional): {result}"
                  + (f" ({measured})" if measured else ""))
        for name in grade.chapter.concepts:
            print(f"  concept question {name}: {grade.concepts.get(name, NOT_ANSWERED)}")
        for flag in grade.flags:
            print(f"  flag: {flag}")
        return
    if args.submissions is None:
        parser.error("name the folder of submissions (or --self NOTEBOOK)")
    try:
        checked_arguments(args.submissions, args.out, args.time_limit, args.jobs)
        limits = Limits.of(args.memory_limit, args.process_limit)
    except ValueError as error:
        parser.error(str(error))
    seed = secrets.randbits(63) if args.seed is None else args.seed
    grades = grade_class(args.submissions, args.out, args.time_limit, args.jobs, limits, seed)
    print(f"graded {len(grades)} notebooks of {len({g.student for g in grades})} students, "
          f"hidden cases from seed {seed}: {args.out}, {summary_path(args.out)}")
    _print_table(*summary(grades))
