"""Grading a class in one command: submissions of every kind, made from the two editions of
Chapter 1, each graded in the sandbox without spoiling the others.

Needs Debian's bubblewrap (``bwrap``): without it the tests skip, unless ``SBRLIB_SANDBOX`` is
``required`` (as in CI), where they fail.
"""

from __future__ import annotations

import csv
import os
import shutil
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_notebook

from sbrlib.course.grading import (
    COURSE,
    Chapter,
    checked_arguments,
    find_submissions,
    grade_class,
    require_sandbox,
)
from sbrlib.course.student_edition import ANSWER_PROMPT, YOUR_ANSWER_TAG, make_student_notebook

ROOT = Path(__file__).resolve().parents[2]
CHAPTER = "01_discounted_rewards"
TIME_LIMIT = 25  # seconds: Chapter 1 runs in well under this, the endless loop reaches it

try:
    require_sandbox()
except SystemExit as missing:
    if os.environ.get("SBRLIB_SANDBOX") == "required":
        pytest.fail(str(missing), pytrace=False)
    pytest.skip(str(missing), allow_module_level=True)


def _solution():
    return nbformat.read(COURSE / f"{CHAPTER}.ipynb", as_version=4)


def _student():
    return make_student_notebook(_solution(), chapter=CHAPTER)


def _write(nb, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)


def _small(*sources: str):
    """A notebook that is Chapter 1 by its recorded chapter, holding only these code cells."""
    nb = new_notebook(cells=[new_code_cell("from sbrlib.course import checks")]
                      + [new_code_cell(source) for source in sources])
    nb.metadata["sbrlib"] = {"chapter": CHAPTER}
    return nb


def _half_done():
    """The student edition with run_rewards written, run_returns wrong, the question answered."""
    nb = _student()
    for cell in nb.cells:
        if cell.source.startswith("def run_rewards"):
            cell.source = ("def run_rewards(states, maze):\n"
                           "    return [0.0 if s == maze.goal else -1.0 for s in states[1:]]")
        elif cell.source.startswith("def run_returns"):
            cell.source = "def run_returns(rewards, gamma):\n    return list(rewards)"
        elif YOUR_ANSWER_TAG in cell.metadata.get("tags", []):
            cell.source = ANSWER_PROMPT + "\n\nIt keeps every return finite."
    return nb


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """Grade a class of every kind of submission once; the CSV rows by student, the summary,
    and the paths the misbehaving notebooks aimed at."""
    # outside /tmp, which the sandbox replaces by an empty one of its own: what is hidden and
    # what is read-only must be so by the sandbox's own rules
    base = ROOT / "_build" / "grading-test"
    shutil.rmtree(base, ignore_errors=True)
    submissions, canary = base / "submissions", base / "elsewhere" / "keep.txt"
    canary.parent.mkdir(parents=True)
    canary.write_text("still here")
    outside = ROOT / "written-by-a-submission.txt"
    _write(_student(), submissions / "untouched" / f"{CHAPTER}.ipynb")
    _write(_solution(), submissions / "solutions" / f"{CHAPTER}.ipynb")
    _write(_half_done(), submissions / f"half_done_{CHAPTER}.ipynb")
    _write(_small("while True:\n    pass"), submissions / "loops" / f"{CHAPTER}.ipynb")
    _write(_small("import sys\nsys.exit(3)", "checks.check_run_rewards(lambda s, m: [])"),
           submissions / "exits" / f"{CHAPTER}.ipynb")
    _write(_small("import os\nos._exit(1)"), submissions / "kills" / f"{CHAPTER}.ipynb")
    _write(_small("import no_such_module_anywhere", "checks.check_run_rewards(run_rewards)"),
           submissions / "bad_import" / f"{CHAPTER}.ipynb")
    _write(_small(f"import os\nassert os.listdir({str(submissions)!r}) == []",
                  f"os.remove({str(canary)!r})",
                  f"open({str(outside)!r}, 'w').write('x')"),
           submissions / "vandal" / f"{CHAPTER}.ipynb")
    (submissions / "empty").mkdir()
    (submissions / "empty" / f"{CHAPTER}.ipynb").write_text("")
    (submissions / "broken").mkdir()
    (submissions / "broken" / f"{CHAPTER}.ipynb").write_text('{"cells": [')
    renamed = make_student_notebook(nbformat.read(COURSE / "03_pid_expert.ipynb", as_version=4),
                                    chapter="03_pid_expert")
    _write(renamed, submissions / "renamed" / f"{CHAPTER}.ipynb")
    # metadata of the wrong types, where grading reads it: the notebook's, a cell's and, from
    # the student's code, a check cell's output's
    crafted = _small("x = 1")
    crafted.metadata["sbrlib"] = {"chapter": [CHAPTER]}
    _write(crafted, submissions / "crafted" / f"{CHAPTER}.ipynb")
    forger = _small("from IPython.display import display\n"
                    "checks.check_run_rewards(lambda states, maze: [])\n"
                    "display({'text/plain': 'x'}, raw=True, metadata={'sbrlib': 'x'})\n"
                    "display({'text/plain': 'x'}, raw=True,\n"
                    "        metadata={'sbrlib': {'exercise': ['x'], 'result': {}}})")
    forger.cells[0].metadata["sbrlib"] = "not a dict"
    _write(forger, submissions / "forger" / f"{CHAPTER}.ipynb")
    _write(_small("x = 1"), submissions / "renamed" / "my notes.ipynb")  # names no chapter
    out = base / "out" / "grades.csv"
    grade_class(submissions, out, time_limit=TIME_LIMIT, jobs=2)
    with out.open(encoding="utf-8") as file:
        rows = list(csv.DictReader(file))
    by_student = {row["student"]: row for row in rows if row["chapter"] == CHAPTER}
    with (base / "out" / "grades_summary.csv").open(encoding="utf-8") as file:
        summary = list(csv.DictReader(file))
    yield by_student, summary, canary, outside, rows
    shutil.rmtree(base)
    outside.unlink(missing_ok=True)


def test_every_submission_has_a_row(graded):
    by_student = graded[0]
    assert sorted(by_student) == sorted(["untouched", "solutions", "half_done", "loops", "exits",
                                         "kills", "bad_import", "vandal", "empty", "broken",
                                         "renamed", "crafted", "forger"])
    [notes] = [row for row in graded[4] if row["chapter"] == "my notes.ipynb"]
    assert (notes["student"], notes["outcome"]) == ("renamed", "names no chapter of the course")
    assert len(graded[4]) == len(by_student) + 1


def test_the_two_editions_and_a_half_done_one(graded):
    by_student = graded[0]
    untouched, solutions, half = (by_student[s] for s in ("untouched", "solutions", "half_done"))
    assert untouched["outcome"] == "ran" and untouched["first error"] == ""
    assert (untouched["result 1"], untouched["result 2"]) == ("not written", "not written")
    assert "is not written yet" in untouched["hint 1"]
    assert untouched["answers written"] == "0 of 1" and untouched["question 1"] == "no"
    assert solutions["exercises passed"] == "2 of 2" and solutions["hint 1"] == ""
    assert solutions["question 1"] == "no cell"  # the solution edition has no answer cell
    assert (half["exercise 1"], half["result 1"]) == ("run_rewards", "passed")
    assert (half["exercise 2"], half["result 2"]) == ("run_returns", "wrong")
    assert "Hint: work backwards" in half["hint 2"]
    assert half["exercises passed"] == "1 of 2" and half["question 1"] == "yes"
    assert float(half["seconds"]) < TIME_LIMIT


def test_misbehaving_notebooks_are_marked(graded):
    by_student = graded[0]
    assert by_student["loops"]["outcome"] == f"timed out after {TIME_LIMIT} s"
    assert by_student["exits"]["outcome"] == "ran"
    assert by_student["exits"]["first error"].startswith("SystemExit: 3")
    assert by_student["exits"]["result 1"] == "wrong"  # the cells after it ran
    assert by_student["kills"]["outcome"] == "kernel died (exit status 1) in code cell 2"
    assert by_student["bad_import"]["first error"].startswith("ModuleNotFoundError")
    assert by_student["bad_import"]["result 1"] == "error"
    assert by_student["empty"]["outcome"] == "not a notebook: empty file"
    assert by_student["broken"]["outcome"].startswith("not a notebook: broken JSON")
    assert by_student["renamed"]["outcome"] == (
        f"holds chapter 03_pid_expert, not {CHAPTER}")
    # metadata of the wrong types: no recorded chapter, and no title either
    assert by_student["crafted"]["outcome"] == (
        f"not a chapter of the course (named as {CHAPTER})")
    forger = by_student["forger"]
    assert (forger["outcome"], forger["result 1"], forger["first error"]) == ("ran", "wrong", "")


def test_a_submission_changes_nothing_outside_its_folder_and_sees_no_other(graded):
    by_student, _, canary, outside, _ = graded
    vandal = by_student["vandal"]
    # the other submissions were hidden (the first cell's assert held), the deletion failed
    assert vandal["first error"].startswith("OSError: [Errno 30] Read-only file system")
    assert canary.read_text() == "still here"
    assert not outside.exists()


def test_the_summary_counts_each_result(graded):
    summary = graded[1]
    rows = {row["exercise"]: row for row in summary}
    assert list(rows) == ["run_rewards", "run_returns"]
    assert rows["run_rewards"]["handed in"] == "13"
    assert (rows["run_rewards"]["passed"], rows["run_returns"]["passed"]) == ("2", "1")
    assert rows["run_returns"]["wrong"] == "1" and rows["run_rewards"]["not written"] == "1"
    assert rows["run_rewards"]["wrong"] == "2"  # the one after sys.exit, and the forger's
    assert rows["run_rewards"]["error"] == "1"


def test_files_named_by_student_and_folders_per_student(tmp_path):
    chapters = {path.stem: Chapter.of(path) for path in sorted(COURSE.glob("*.ipynb"))}
    for name in ("ann/01_discounted_rewards.ipynb", "ann/03_pid_expert (updated).ipynb",
                 "ann/03_pid_expert.ipynb", "ann/2024_04_Imitation_Learning (1).ipynb",
                 "ben_02_reward_design.ipynb", "cho-02_reward_design copy.ipynb",
                 "notes.ipynb", "ann/imitation_agent.gif", "__MACOSX/._01_discounted_rewards.ipynb",
                 "ann/.ipynb_checkpoints/01_discounted_rewards-checkpoint.ipynb"):
        (tmp_path / name).parent.mkdir(exist_ok=True)
        (tmp_path / name).write_text("")
    found = find_submissions(tmp_path, chapters)
    assert {key: [p.name for p in paths] for key, paths in found.by_chapter.items()} == {
        ("ann", "01_discounted_rewards"): ["01_discounted_rewards.ipynb"],
        # the student's own first, an update after it (not graded)
        ("ann", "03_pid_expert"): ["03_pid_expert.ipynb", "03_pid_expert (updated).ipynb"],
        ("ann", "04_imitation_learning"): ["2024_04_Imitation_Learning (1).ipynb"],
        ("ben", "02_reward_design"): ["ben_02_reward_design.ipynb"],
        ("cho", "02_reward_design"): ["cho-02_reward_design copy.ipynb"],
    }
    assert [(student, path.name) for student, path in found.unnamed] == [
        ("notes", "notes.ipynb")]
    assert chapters["01_discounted_rewards"].exercises == ("run_rewards", "run_returns")
    assert chapters["04_imitation_learning"].questions == 4


def test_a_folder_that_holds_the_course_itself_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="a folder of their own"):
        grade_class(ROOT, tmp_path / "grades.csv")


def test_bad_arguments_are_refused_before_anything_runs(tmp_path):
    (tmp_path / "class").mkdir()
    good = (tmp_path / "class", tmp_path / "grades.csv", 600, 2)
    assert checked_arguments(*good) == (tmp_path / "class", tmp_path / "grades.csv", 600.0, 2)
    for position, bad, message in ((0, tmp_path / "none", "is not a folder of submissions"),
                                   (1, tmp_path, "is a folder; name the CSV file"),
                                   (1, tmp_path / "class" / "g.csv", "lies in the submissions"),
                                   (2, 0, r"time_limit \(seconds\) must be a finite number > 0"),
                                   (2, "600", "must be a real number"),
                                   (3, 0, "jobs must be an integer >= 1")):
        arguments = list(good)
        arguments[position] = bad
        with pytest.raises(ValueError, match=message):
            checked_arguments(*arguments)
