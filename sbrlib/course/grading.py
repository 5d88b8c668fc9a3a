"""Grading a class: every submitted notebook executed in a sandbox, one CSV row per student and
chapter.

``python -m sbrlib.grade SUBMISSIONS --out grades.csv`` (``make grade SUBMISSIONS=DIR``) finds the
submissions in SUBMISSIONS (see :func:`find_submissions`): one folder per student
(``alice/03_pid_expert.ipynb``) or files named by student (``alice_03_pid_expert.ipynb``). Each
notebook is executed by nbclient from top to bottom, with checks reporting as they do for a
student (no ``SBRLIB_CHECKS``) and a failing cell not stopping the rest:

- in a process of its own, inside Debian's bubblewrap (``bwrap``, see :func:`sandbox_command`):
  the whole file system read-only, the submissions folder hidden, no network, the notebook in a
  working folder of its own on the sandbox's fresh ``/tmp``. Writing or deleting anywhere but in
  the sandbox's fresh temporary folders fails; what lands in those vanishes with the sandbox;
- within a time limit (``--time-limit`` seconds for the whole notebook): a cell still running
  then is stopped, no later cell starts, and the notebook is marked as timed out, with what ran
  before kept.

A file that is no notebook (empty, broken JSON, not valid nbformat; an older nbformat is
converted) or that holds another chapter than its name says (by the chapter the student edition
records, or the chapter's title) is not executed and is marked as such. A notebook that loops,
calls ``sys.exit``, kills its kernel or raises at import is marked and stops nothing else.

The CSV (``--out``) has one row per student and chapter that anyone handed in, and one per
notebook whose name holds no chapter, in these columns: student, chapter, outcome (``ran``,
``timed out after N s``, ``kernel died ...``, ``not a notebook: ...``, ``holds chapter ...``, ``not
a chapter of the course ...``, ``names no chapter of the course``, ``not handed in``, or, should
the grading itself fail, ``grading failed: ...`` and ``the grading process ended ...``), seconds,
exercises passed ("k of n"); for each exercise its name, result (``passed``, ``wrong``, ``not
written``, ``error`` when its check cell raised, ``not run``) and hint (the line the check showed,
unless it passed); the answers written ("k of n") and for each question whether its answer cell
holds text (``yes``, ``no``, ``no cell``); the first error a cell showed; and the student's other
files of the chapter, not graded. Beside it, ``NAME_summary.csv`` counts, per chapter and
exercise, how many handed-in notebooks had each result; it is also printed.

What the executed notebook shows is taken as it is: the sandbox protects the machine and the
other submissions, not a check's verdict from a student's code that rewrites the checks. It does
not cap a notebook's memory or processes.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import nbformat
from nbclient.exceptions import CellTimeoutError

from sbrlib.core.validation import require_count, require_number
from sbrlib.course import checks
from sbrlib.course.checks import PASSED, RESULTS, STRICT_VARIABLE, shown_result
from sbrlib.course.execution import KernelDied, execute
from sbrlib.course.student_edition import (
    YOUR_ANSWER_TAG,
    answer_written,
    checker_calls,
    is_question,
)

#: the course's chapters, in the repository (the solution edition)
COURSE = Path(__file__).resolve().parents[2] / "notebooks"
TIME_LIMIT = 600.0  # seconds a notebook, by default
NOT_RUN, ERROR = "not run", "error"
NOT_HANDED_IN, NAMES_NO_CHAPTER = "not handed in", "names no chapter of the course"


@dataclass(frozen=True)
class Chapter:
    """What grading expects of a chapter: its file stem, title, exercises and questions."""

    stem: str
    title: str
    exercises: tuple[str, ...]
    questions: int

    @classmethod
    def of(cls, path: Path) -> Chapter:
        nb = nbformat.read(path, as_version=4)
        exercises = tuple(getattr(checks, name).exercise for name in checker_calls(nb.cells))
        return cls(path.stem, _title(nb), exercises, sum(map(is_question, nb.cells)))


@dataclass
class Grade:
    """One student's result in one chapter (a row of the CSV)."""

    student: str
    chapter: Chapter
    outcome: str = NOT_HANDED_IN
    seconds: float | None = None
    results: dict[str, tuple[str, str]] = field(default_factory=dict)  # exercise -> result, hint
    answers: dict[int, str] = field(default_factory=dict)  # question number -> yes/no/no cell
    error: str = ""
    not_graded: list[str] = field(default_factory=list)  # more files of the chapter, ignored

    def result(self, exercise: str) -> tuple[str, str]:
        return self.results.get(exercise, (NOT_RUN, ""))


def _title(nb) -> str:
    """The notebook's first level-1 heading, or ""."""
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            found = re.search(r"^# (.+)$", cell.source, re.MULTILINE)
            if found:
                return found.group(1).strip()
    return ""


# --- finding the submissions ------------------------------------------------------------------
@dataclass(frozen=True)
class Submissions:
    """What a submissions folder holds.

    Attributes:
        by_chapter: (student, chapter stem) -> the notebook files naming that chapter, the one
            graded first: the student's own before a "(updated)" copy, then by name.
        unnamed: (student, file) for each notebook whose name holds no chapter's stem.
    """

    by_chapter: dict[tuple[str, str], list[Path]]
    unnamed: list[tuple[str, Path]]


def find_submissions(folder: Path, chapters: dict[str, Chapter]) -> Submissions:
    """The ``*.ipynb`` files under ``folder``: in a folder per student (the student is the
    first folder under ``folder``) or named by student (the student is what comes before the
    chapter's stem). A chapter is found by its stem anywhere in the file's name, in any case
    (``2024_01_Discounted_Rewards (1).ipynb``). Hidden files and folders (``.name``, and
    ``__MACOSX`` of a zip made on a Mac) are skipped."""
    by_chapter: dict[tuple[str, str], list[Path]] = {}
    unnamed: list[tuple[str, Path]] = []
    for path in sorted(folder.rglob("*.ipynb"), key=lambda p: ("(updated" in p.name, p)):
        relative = path.relative_to(folder)
        if any(part.startswith(".") or part == "__MACOSX" for part in relative.parts):
            continue
        if not path.is_file():
            continue
        name = path.stem.lower()
        stem = max((stem for stem in chapters if stem in name), key=len, default=None)
        if len(relative.parts) > 1:
            student = relative.parts[0]
        elif stem is not None:
            student = path.stem[:name.index(stem)].rstrip(" _-") or "(unnamed)"
        else:
            student = path.stem
        if stem is None:
            unnamed.append((student, path))
        else:
            by_chapter.setdefault((student, stem), []).append(path)
    return Submissions(by_chapter, unnamed)


# --- running one notebook in the sandbox ------------------------------------------------------
#: inside the sandbox: the notebook's working folder, on the sandbox's own /tmp
WORK = Path("/tmp/submission")
#: the size of each of the sandbox's fresh temporary folders, in bytes
TMP_BYTES = 512 * 2**20


def sandbox_command(notebook: Path, hidden: list[Path]) -> list[str]:
    """bubblewrap's command line for a process that sees the file system read-only, with fresh
    temporary folders of TMP_BYTES each (``/tmp`` and the temporary folder Python uses here; the
    course's Python and sbrlib stay visible in them, read-only, if they live there), ``notebook``
    read-only in the working folder :data:`WORK`, each of ``hidden`` as an empty folder, and no
    network. What the process writes lands in the fresh folders, which vanish with it."""
    command = ["bwrap", "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc"]
    fresh = sorted({Path("/tmp"), Path(tempfile.gettempdir()).resolve()})
    for folder in fresh:
        command += ["--size", str(TMP_BYTES), "--tmpfs", str(folder)]
    course = {Path(sys.prefix).resolve(), Path(sys.base_prefix).resolve(), COURSE.parent}
    for folder in sorted(course):
        if any(folder.is_relative_to(temporary) for temporary in fresh):
            command += ["--ro-bind", str(folder), str(folder)]
    for folder in hidden:
        command += ["--tmpfs", str(folder.resolve())]
    return command + ["--ro-bind", str(notebook.resolve()), str(WORK / "submission.ipynb"),
                      "--chdir", str(WORK), "--unshare-net", "--unshare-pid",
                      "--die-with-parent", "--new-session", "--"]


def require_sandbox() -> None:
    """Raise SystemExit saying what is missing when bubblewrap cannot make the sandbox here."""
    if shutil.which("bwrap") is None:
        raise SystemExit("grading runs every notebook in bubblewrap, which is not installed: "
                         "sudo apt-get install bubblewrap")
    tried = subprocess.run([*sandbox_command(Path(__file__), []), "true"], capture_output=True,
                           text=True)
    if tried.returncode != 0:
        raise SystemExit(f"bubblewrap cannot make a sandbox here: {tried.stderr.strip()}")


def run_sandboxed(path: Path, time_limit: float, hidden: list[Path]) -> tuple[dict, float]:
    """Execute the notebook at ``path`` in the sandbox; returns what :func:`_execute_here`
    reports (``{"notebook": ..., "outcome": ...}``, or ``{"outcome": ...}`` alone if it left
    nothing) and the seconds it took."""
    environment = {key: value for key, value in os.environ.items()
                   if key != STRICT_VARIABLE and not key.startswith("JUPYTER")}
    environment |= {"HOME": str(WORK), "MPLCONFIGDIR": str(WORK / ".matplotlib"),
                    "IPYTHONDIR": str(WORK / ".ipython"), "TMPDIR": "/tmp",
                    "JUPYTER_RUNTIME_DIR": str(WORK / ".jupyter-runtime")}
    command = [*sandbox_command(path, hidden), sys.executable, "-m", __name__,
               "--execute", str(WORK / "submission.ipynb"), "--time-limit", str(time_limit)]
    started = time.perf_counter()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               env=environment, start_new_session=True)
    try:
        # the notebook's own limit is kept inside; this one catches a runner that hangs
        output, errors = process.communicate(timeout=time_limit + 60)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        return {"outcome": f"timed out after {time_limit:.0f} s"}, time_limit
    seconds = time.perf_counter() - started
    try:
        return json.loads(output), seconds
    except json.JSONDecodeError:
        last = (errors.decode(errors="replace").strip().splitlines() or [""])[-1][:300]
        return {"outcome": f"the grading process ended ({process.returncode}) with no result: "
                           f"{last}"}, seconds


class _OutOfTime(Exception):
    """The notebook's time is up before its next cell."""


def _execute_here(path: Path, time_limit: float) -> dict:
    """Execute the notebook at ``path`` (in the sandbox, working in :data:`WORK`): every cell,
    errors allowed, the whole notebook within ``time_limit`` seconds (a cell running then is
    stopped, and no cell starts after); returns the executed notebook and its outcome."""
    nb = nbformat.read(path, as_version=4)
    deadline = time.monotonic() + time_limit

    def before_each_cell(cell, cell_index):  # nbclient's on_cell_execute hook
        if time.monotonic() >= deadline:
            raise _OutOfTime

    outcome = "ran"
    try:
        execute(nb, cwd=str(WORK), name=path.name, kernel_name="python3", allow_errors=True,
                on_cell_execute=before_each_cell,
                timeout_func=lambda cell: max(0.1, deadline - time.monotonic()))
    except (CellTimeoutError, _OutOfTime):
        outcome = f"timed out after {time_limit:.0f} s"
    except KernelDied as died:
        outcome = f"kernel died ({died.ended}) in code cell {died.cell}"
    return {"notebook": nb, "outcome": outcome}


# --- reading an executed notebook -------------------------------------------------------------
def read_notebook(path: Path) -> tuple[nbformat.NotebookNode | None, str]:
    """The notebook at ``path``, or None and why it is no notebook."""
    data = path.read_bytes()
    if not data.strip():
        return None, "not a notebook: empty file"
    try:
        content = json.loads(data)
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        where = f", line {error.lineno}" if isinstance(error, json.JSONDecodeError) else ""
        return None, f"not a notebook: broken JSON ({getattr(error, 'msg', error)}{where})"
    try:
        nb = nbformat.reads(json.dumps(content), as_version=4)
        nbformat.validate(nb)
    except Exception as error:  # noqa: BLE001 - nbformat raises several kinds for a bad file
        return None, f"not a notebook: {type(error).__name__}: {str(error).splitlines()[0]}"
    return nb, ""


def _dict(value) -> dict:
    """``value`` if it is a dict, else an empty one (a notebook's metadata is the student's)."""
    return value if isinstance(value, dict) else {}


def chapter_of(nb, chapters: dict[str, Chapter]) -> str | None:
    """The chapter a notebook holds: the stem the student edition recorded, else the chapter
    whose title it has; None for neither."""
    recorded = _dict(nb.metadata.get("sbrlib")).get("chapter")
    if isinstance(recorded, str) and recorded in chapters:
        return recorded
    title = _title(nb)
    return next((stem for stem, chapter in chapters.items() if chapter.title == title), None)


def read_results(nb, grade: Grade) -> None:
    """Fill ``grade`` from an executed notebook: each check's result and line (from the check
    cells' outputs), each answer cell, the first error a cell showed."""
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        exercises = [getattr(checks, name).exercise for name in checker_calls([cell])]
        for output in cell.get("outputs", []):
            if output.get("output_type") == "error":
                error = f"{output.get('ename')}: {output.get('evalue')}"[:300]
                grade.error = grade.error or error
                for exercise in exercises:
                    grade.results.setdefault(exercise, (ERROR, error))
            shown = shown_result(output)
            if shown is not None and shown.exercise in exercises:
                grade.results[shown.exercise] = (shown.result,
                                                 "" if shown.result == PASSED else shown.message)
    for cell in nb.cells:
        tags = _dict(cell.get("metadata")).get("tags")
        if isinstance(tags, list) and YOUR_ANSWER_TAG in tags:
            number = _dict(cell.metadata.get("sbrlib")).get("question")
            if isinstance(number, int):
                grade.answers[number] = "yes" if answer_written(cell) else "no"


def grade_one(grade: Grade, path: Path, chapters: dict[str, Chapter], time_limit: float,
              hidden: list[Path]) -> Grade:
    """Grade one submitted notebook into ``grade``, executing it only if it holds the chapter
    its name says; whatever the file holds, this returns."""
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
        report, grade.seconds = run_sandboxed(path, time_limit, hidden)
        grade.outcome = str(report.get("outcome"))
        if "notebook" in report:
            read_results(nbformat.from_dict(report["notebook"]), grade)
    except Exception as error:  # noqa: BLE001 - one submission never stops the others
        grade.outcome = f"grading failed: {type(error).__name__}: {error}"[:300]
    return grade


# --- the class's tables -----------------------------------------------------------------------
def rows(grades: list[Grade]) -> tuple[list[str], list[list[str]]]:
    """The CSV's header and rows."""
    exercises = max((len(g.chapter.exercises) for g in grades), default=0)
    questions = max((g.chapter.questions for g in grades), default=0)
    header = ["student", "chapter", "outcome", "seconds", "exercises passed"]
    for number in range(1, exercises + 1):
        header += [f"exercise {number}", f"result {number}", f"hint {number}"]
    header += ["answers written"] + [f"question {n}" for n in range(1, questions + 1)]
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
        answers = [grade.answers.get(n, "no cell") for n in range(1, chapter.questions + 1)]
        row += [f"{answers.count('yes')} of {len(answers)}"]
        row += answers + [""] * (questions - len(answers))
        row += [grade.error, "; ".join(grade.not_graded)]
        table.append(row)
    return header, table


def summary(grades: list[Grade]) -> tuple[list[str], list[list[str]]]:
    """Per chapter and exercise, how many handed-in notebooks had each result."""
    kinds = [*RESULTS, ERROR, NOT_RUN]
    header = ["chapter", "exercise", "handed in", *kinds]
    table = []
    chapters = {g.chapter.stem: g.chapter for g in grades}
    for stem, chapter in chapters.items():
        graded = [g for g in grades if g.chapter.stem == stem and g.outcome != NOT_HANDED_IN]
        for exercise in chapter.exercises:
            counts = Counter(g.result(exercise)[0] for g in graded)
            table.append([stem, exercise, str(len(graded)), *(str(counts[k]) for k in kinds)])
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
    return (submissions, out,
            require_number("time_limit (seconds)", time_limit, 0.0, include_low=False),
            require_count("jobs", jobs))


def grade_class(submissions: Path, out: Path, time_limit: float = TIME_LIMIT, jobs: int = 1,
                course: Path = COURSE) -> list[Grade]:
    """Grade every submission in ``submissions``; write ``out`` and its summary beside it.

    Raises:
        ValueError: ``submissions`` is not a folder, ``out`` is a folder or lies in
            ``submissions``, a time limit that is not a positive number of seconds, or jobs that
            are not an integer >= 1 (before anything runs).
        SystemExit: no sandbox here, or ``submissions`` holds the course itself.
    """
    submissions, out, time_limit, jobs = checked_arguments(submissions, out, time_limit, jobs)
    require_sandbox()
    needed = [Path(p).resolve() for p in (sys.prefix, sys.base_prefix, __file__)]
    if any(path.is_relative_to(submissions.resolve()) for path in needed):
        raise SystemExit(f"{submissions} holds the course's Python or sbrlib, which the sandbox "
                         "would hide with the submissions: put the submissions in a folder of "
                         "their own")
    chapters = {path.stem: Chapter.of(path) for path in sorted(course.glob("*.ipynb"))}
    found = find_submissions(submissions, chapters)
    students = sorted({student for student, _ in found.by_chapter}
                      | {student for student, _ in found.unnamed})
    handed_in = sorted({stem for _, stem in found.by_chapter})
    hidden = [submissions]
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
        return grade if path is None else grade_one(grade, path, chapters, time_limit, hidden)

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        grades = list(pool.map(one, work))
    out.parent.mkdir(parents=True, exist_ok=True)
    for path, (header, table) in ((out, rows(grades)),
                                  (out.with_name(f"{out.stem}_summary{out.suffix}"),
                                   summary(grades))):
        with path.open("w", newline="", encoding="utf-8") as file:
            csv.writer(file).writerows([header, *table])
    return grades


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m sbrlib.grade",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("submissions", type=Path, nargs="?",
                        help="a folder per student, or notebooks named by student")
    parser.add_argument("--out", type=Path, default=Path("grades.csv"), help="the CSV to write")
    parser.add_argument("--time-limit", type=float, default=TIME_LIMIT,
                        help=f"seconds a notebook may run (default {TIME_LIMIT:.0f})")
    parser.add_argument("--jobs", type=int, default=1, help="notebooks run side by side")
    parser.add_argument("--execute", type=Path, help=argparse.SUPPRESS)  # inside the sandbox
    args = parser.parse_args(argv)
    if args.execute:
        report = _execute_here(args.execute, args.time_limit)
        sys.stdout.write(json.dumps(report))
        return
    if args.submissions is None:
        parser.error("name the folder of submissions")
    try:
        checked_arguments(args.submissions, args.out, args.time_limit, args.jobs)
    except ValueError as error:
        parser.error(str(error))
    grades = grade_class(args.submissions, args.out, args.time_limit, args.jobs)
    header, table = summary(grades)
    print(f"graded {len(grades)} notebooks of {len({g.student for g in grades})} students: "
          f"{args.out}, {args.out.with_name(f'{args.out.stem}_summary{args.out.suffix}')}")
    widths = [max(len(row[i]) for row in [header, *table]) for i in range(len(header))]
    for row in [header, *table]:
        print("  ".join(cell.ljust(width) for cell, width in zip(row, widths, strict=True)))


if __name__ == "__main__":
    main()
