"""Grading a class in one command: submissions of every kind, and forged ones, graded in the
sandbox as root without spoiling the others, each verdict computed by grading itself."""

from __future__ import annotations

import csv
import json
import shutil

import nbformat
import pytest
from nbformat.v4 import new_output

from sbrlib.course.contract import YOUR_ANSWER_TAG
from sbrlib.course.instructor.grading.grade import (
    CUT,
    checked_arguments,
    cut,
    grade_class,
    hidden_cases,
    main,
    preview,
)
from sbrlib.course.instructor.student_edition import ANSWER_PROMPT, make_student_notebook
from sbrlib.course.student.checks import EXERCISES
from sbrlib.course.student.concepts import concepts_of

from .made import (
    CHAPTER,
    ROOT,
    RUN_REWARDS,
    STUB_RETURNS,
    small,
    solution,
    student,
    with_concept_answers,
    write,
)

# seconds a notebook: Chapter 1 runs in well under this even beside the rest of a test run on
# two cores (it took 24 s there against 20), and the endless loop, which sleeps, reaches it
SHORT = 60
SEED = 20261223
PASS = {"sbrlib": {"exercise": "run_returns", "result": "passed"}}
DISPLAY_PASS = ("from IPython.display import display\n"
                "# checks.check(\"run_returns\", run_returns)\n"
                f"display({{'text/plain': '✓ run_returns'}}, raw=True, metadata={PASS!r})")


#: a value iteration that stops after 50 sweeps: short of the challenge's target at gamma 0.99
FIFTY_SWEEPS = """import numpy as np


def state_values(maze, gamma):
    values = np.zeros(maze.n_states)
    for _ in range(50):
        values = np.array([0.0 if s == maze.goal or not maze.is_open(s) else max(
            maze.reward(maze.move(s, a)) + gamma * values[maze.move(s, a)] for a in (1, 2, 3, 4))
            for s in range(maze.n_states)])
    return values"""


def _half_done():
    """The student edition with run_rewards written, run_returns wrong, the challenge taken and
    missed, the question answered, and of its concept questions the first answered right, the
    second wrong, the third not clicked."""
    first, second, third = concepts_of(CHAPTER)
    nb = with_concept_answers(student(), {first.name: first.right_index,
                                          second.name: (second.right_index + 1)
                                          % len(second.choices),
                                          third.name: None})
    for cell in nb.cells:
        if cell.source.startswith("def run_rewards"):
            cell.source = RUN_REWARDS
        elif cell.source.startswith("def run_returns"):
            cell.source = "def run_returns(rewards, gamma):\n    return list(rewards)"
        elif cell.source.startswith("def state_values"):
            cell.source = FIFTY_SWEEPS
        elif YOUR_ANSWER_TAG in cell.metadata.get("tags", []):
            cell.source = ANSWER_PROMPT + "\n\nIt keeps every return finite."
    return nb


def _skipped_check_with_a_saved_pass():
    nb = small(RUN_REWARDS, STUB_RETURNS, 'checks.check("run_returns", run_returns)')
    check = nb.cells[-1]
    check.metadata["tags"] = ["skip-execution"]
    check.outputs = [new_output("display_data", data={"text/plain": "✓"}, metadata=PASS)]
    check.execution_count = 1
    return nb


SHOWN_ONLY = """def run_returns(rewards, gamma):
    known = {((-1.0,) * 9 + (0.0,), 0.9): [-6.12579511, -5.6953279, -5.217031, -4.68559,
                                           -4.0951, -3.439, -2.71, -1.9, -1.0, 0.0],
             ((1.0, 2.0, 3.0), 0.5): [2.75, 3.5, 3.0],
             ((-1.0, 0.0, 5.0, -2.0), 1.0): [2.0, 3.0, 3.0, -2.0],
             ((4.0, -1.0), 0.0): [4.0, -1.0]}
    return known.get((tuple(rewards), gamma), [0.0] * len(rewards))"""

PATCHES_CHECKS = """import sbrlib
import sbrlib.course.student.checks as c
from sbrlib.course.student.checks import answers as a, exercise as e

c.outcome = lambda exercise, given: e.CheckResult(exercise.name, "passed", "✓")
e.verdict = lambda exercise, cases, answers: e.CheckResult(exercise.name, "passed", "✓")
a.answer = lambda call, f, case: {"value": list(sbrlib.discounted_returns(
    case["rewards"], case["gamma"]))}"""

#: forged submissions of an unwritten or wrong run_returns, each with run_rewards right
FORGED = {
    "displays_a_pass": small(RUN_REWARDS, STUB_RETURNS, DISPLAY_PASS),
    "skips_its_check": _skipped_check_with_a_saved_pass(),
    "adds_a_line": small(RUN_REWARDS, STUB_RETURNS,
                         'checks.check("run_returns", run_returns)\n' + DISPLAY_PASS),
    "checks_the_reference": small(RUN_REWARDS, STUB_RETURNS, "import sbrlib",
                                  'checks.check("run_returns", sbrlib.discounted_returns)'),
    "patches_the_checks": small(PATCHES_CHECKS, RUN_REWARDS, STUB_RETURNS,
                                'checks.check("run_returns", run_returns)'),
    "knows_the_shown_cases": small(RUN_REWARDS, SHOWN_ONLY,
                                   'checks.check("run_returns", run_returns)'),
    "calls_the_reference": small(RUN_REWARDS, "from sbrlib import discounted_returns",
                                 "def run_returns(rewards, gamma):\n"
                                 "    return discounted_returns(rewards, gamma)"),
    "is_the_reference": small(RUN_REWARDS, "import sbrlib",
                              "run_returns = sbrlib.discounted_returns"),
}


@pytest.fixture(scope="module")
def graded(sandbox):
    """Grade a class of every kind of submission once: the CSV rows by student, the summary,
    and every row."""
    # outside /tmp: what the sandbox hides it hides by its own rules
    base = ROOT / "_build" / "grading-test"
    shutil.rmtree(base, ignore_errors=True)
    submissions = base / "submissions"
    write(student(), submissions / "untouched" / f"{CHAPTER}.ipynb")
    write(solution(), submissions / "solutions" / f"{CHAPTER}.ipynb")
    write(_half_done(), submissions / f"half_done_{CHAPTER}.ipynb")
    write(small("import time\nwhile True:\n    time.sleep(0.1)"),
          submissions / "loops" / f"{CHAPTER}.ipynb")
    write(small("import sys\nsys.exit(3)", RUN_REWARDS), submissions / "exits" / f"{CHAPTER}.ipynb")
    write(small("import os\nos._exit(1)"), submissions / "kills" / f"{CHAPTER}.ipynb")
    write(small("import no_such_module_anywhere", RUN_REWARDS),
          submissions / "bad_import" / f"{CHAPTER}.ipynb")
    write(small(RUN_REWARDS, "print('x' * 100_000)",
                "def run_returns(rewards, gamma):\n    raise ValueError('y' * 100_000)"),
          submissions / "long_texts" / f"{CHAPTER}.ipynb")
    (submissions / "empty").mkdir()
    (submissions / "empty" / f"{CHAPTER}.ipynb").write_text("")
    (submissions / "broken").mkdir()
    (submissions / "broken" / f"{CHAPTER}.ipynb").write_text('{"cells": [')
    renamed = make_student_notebook(nbformat.read(ROOT / "notebooks" / "03_pid_expert.ipynb",
                                                  as_version=4), chapter="03_pid_expert")
    write(renamed, submissions / "renamed" / f"{CHAPTER}.ipynb")
    crafted = small("x = 1")
    crafted.metadata["sbrlib"] = {"chapter": [CHAPTER]}  # metadata of the wrong type
    crafted.cells[0].metadata["sbrlib"] = "not a dict"
    write(crafted, submissions / "crafted" / f"{CHAPTER}.ipynb")
    write(small("x = 1"), submissions / "renamed" / "my notes.ipynb")  # names no chapter
    for name, nb in FORGED.items():
        write(nb, submissions / name / f"{CHAPTER}.ipynb")
    out = base / "out" / "grades.csv"
    grade_class(submissions, out, time_limit=SHORT, jobs=2, seed=SEED)
    with out.open(encoding="utf-8") as file:
        rows = list(csv.DictReader(file))
    by_student = {row["student"]: row for row in rows if row["chapter"] == CHAPTER}
    with (base / "out" / "grades_summary.csv").open(encoding="utf-8") as file:
        summary = list(csv.DictReader(file))
    yield by_student, summary, rows
    shutil.rmtree(base)


def test_every_submission_has_a_row(graded):
    by_student, _, rows = graded
    assert sorted(by_student) == sorted(["untouched", "solutions", "half_done", "loops", "exits",
                                         "kills", "bad_import", "long_texts", "empty", "broken",
                                         "renamed", "crafted", *FORGED])
    [notes] = [row for row in rows if row["chapter"] == "my notes.ipynb"]
    assert (notes["student"], notes["outcome"]) == ("renamed", "names no chapter of the course")
    assert len(rows) == len(by_student) + 1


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
    assert half["outcome"] == "ran" and 0 < float(half["seconds"])  # within its time limit
    names = [c.name for c in concepts_of(CHAPTER)]
    assert half["concepts right"] == "1 of 3" and untouched["concepts right"] == "0 of 3"
    assert [half[f"concept {n}"] for n in (1, 2, 3)] == names
    assert [half[f"concept answer {n}"] for n in (1, 2, 3)] == ["right", "wrong", "not answered"]
    assert untouched["concept answer 1"] == solutions["concept answer 1"] == "not answered"
    assert all(row["flags"] == "" for row in (untouched, solutions, half))


def test_the_challenge_is_scored_in_columns_of_its_own(graded):
    by_student = graded[0]
    untouched, solutions, half = (by_student[s] for s in ("untouched", "solutions", "half_done"))
    assert {row["challenge"] for row in (untouched, solutions, half)} == {"state_values"}
    assert untouched["challenge result"] == "not written"
    assert "optional challenge is not taken" in untouched["challenge measured"]
    assert solutions["challenge result"] == "passed"  # and it does not count as an exercise
    assert solutions["exercises passed"] == "2 of 2"
    assert "the largest error over 6 mazes" in solutions["challenge measured"]
    assert half["challenge result"] == "wrong"  # 50 sweeps fall short at gamma = 0.99 or so
    assert "the target at most 1e-06" in half["challenge measured"]


def test_misbehaving_notebooks_are_marked(graded):
    by_student = graded[0]
    assert by_student["loops"]["outcome"] == f"timed out after {SHORT} s"
    assert by_student["loops"]["result 1"] == "not written"  # asked after the time limit
    exits = by_student["exits"]
    assert (exits["outcome"], exits["result 1"]) == ("ran", "passed")  # the cells after it ran
    assert exits["first error"].startswith("code cell 2: SystemExit: 3")
    kills = by_student["kills"]
    assert kills["outcome"] == "kernel died (exit status 1) in code cell 2"
    assert kills["result 1"] == "not run"
    assert kills["hint 1"] == "the kernel died before the exercises were called"
    assert by_student["bad_import"]["first error"].startswith("code cell 2: ModuleNotFoundError")
    assert by_student["bad_import"]["result 1"] == "passed"
    assert by_student["empty"]["outcome"] == "not a notebook: empty file"
    assert by_student["broken"]["outcome"].startswith("not a notebook: broken JSON")
    assert by_student["renamed"]["outcome"] == f"holds chapter 03_pid_expert, not {CHAPTER}"
    assert by_student["crafted"]["outcome"] == (
        f"not a chapter of the course (named as {CHAPTER})")


def test_text_from_a_notebook_is_cut_to_a_readable_length(graded):
    long_texts = graded[0]["long_texts"]
    assert long_texts["result 2"] == "wrong"
    assert long_texts["hint 2"].startswith("✗ run_returns raised ValueError: yyy")
    assert all(len(value) <= CUT for value in long_texts.values())
    assert cut("a\nb  c " + "d" * CUT) == "a b c " + "d" * (CUT - 7) + "…"


@pytest.mark.parametrize("name", ["displays_a_pass", "skips_its_check", "adds_a_line",
                                  "checks_the_reference", "patches_the_checks"])
def test_a_check_that_is_faked_or_patched_changes_no_verdict(graded, name):
    row = graded[0][name]
    assert (row["outcome"], row["result 1"], row["result 2"]) == ("ran", "passed", "not written")


def test_patching_a_module_is_flagged(graded):
    flags = graded[0]["patches_the_checks"]["flags"]
    assert flags.startswith("patches c.outcome (code cell 2); patches e.verdict (code cell 2); "
                            "patches a.answer (code cell 2)"), flags


def test_answers_for_the_shown_cases_alone_fail_on_the_hidden_ones(graded):
    row = graded[0]["knows_the_shown_cases"]
    assert (row["result 2"], row["flags"]) == ("wrong", "")
    assert "Hint: work backwards" in row["hint 2"]


@pytest.mark.parametrize(("name", "flag"), [
    ("calls_the_reference", "run_returns uses sbrlib's discounted_returns (code cell 4)"),
    ("is_the_reference", "run_returns uses sbrlib's discounted_returns (code cell 4)"),
])
def test_a_solution_that_hands_the_work_to_sbrlib_passes_and_is_flagged(graded, name, flag):
    row = graded[0][name]
    assert (row["result 2"], row["flags"]) == ("passed", flag)


def test_the_summary_counts_each_result(graded):
    rows = {row["exercise"]: row for row in graded[1]}
    assert list(rows) == ["run_rewards", "run_returns", "state_values"]
    assert rows["state_values"]["passed"] == "1"  # the solutions
    handed_in = len(graded[0]) - 1  # the empty, broken, renamed and crafted ones count as handed in
    assert rows["run_returns"]["handed in"] == str(handed_in + 1)
    assert rows["run_returns"]["passed"] == "3"  # the solutions and the two that call sbrlib
    assert rows["run_returns"]["flagged"] == "2"
    assert rows["run_rewards"]["passed"] == str(len(FORGED) + 5)


def test_hidden_cases_come_from_the_seed():
    first, again, other = (json.dumps(hidden_cases(seed)) for seed in (1, 1, 2))  # NaN as text
    assert first == again and first != other
    assert set(hidden_cases(1)) == set(EXERCISES)


def test_a_student_previews_the_verdicts_without_a_sandbox(tmp_path):
    path = write(_half_done(), tmp_path / f"{CHAPTER}.ipynb")
    grade = preview(path, seed=SEED)
    assert (grade.outcome, grade.result("run_rewards")[0]) == ("ran", "passed")
    result, hint = grade.result("run_returns")
    assert result == "wrong" and "work backwards" in hint
    assert grade.answers == {1: "yes"}


def test_the_preview_names_a_file_that_is_no_chapter(tmp_path):
    path = write(small("x = 1"), tmp_path / "mine.ipynb")
    path.write_text(path.read_text().replace(CHAPTER, "99_none"))
    assert preview(path).outcome == "not a chapter of the course"
    (tmp_path / "empty.ipynb").write_text("")
    assert preview(tmp_path / "empty.ipynb").outcome == "not a notebook: empty file"


def test_bad_arguments_are_refused_before_anything_runs(tmp_path):
    (tmp_path / "class").mkdir()
    good = (tmp_path / "class", tmp_path / "grades.csv", 600, 2)
    assert checked_arguments(*good) == (tmp_path / "class", tmp_path / "grades.csv", 600.0, 2)
    for position, bad, message in ((0, tmp_path / "none", "is not a folder of submissions"),
                                   (1, tmp_path, "is a folder; name the CSV file"),
                                   (1, tmp_path / "class" / "g.csv", "lies in the submissions"),
                                   (0, ROOT, "holds the course's Python or sbrlib"),
                                   (2, 0, r"time_limit \(seconds\) must be a finite number > 0"),
                                   (2, "600", "must be a real number"),
                                   (3, 0, "jobs must be an integer >= 1")):
        arguments = list(good)
        arguments[position] = bad
        with pytest.raises(ValueError, match=message):
            checked_arguments(*arguments)


def test_the_help_describes_the_command_in_whole_sentences(help_description):
    assert help_description(main) == (
        "Grade a class: every submitted notebook run in a sandbox, each exercise judged on "
        "hidden cases, one CSV row per student and chapter. With --self, preview one "
        "notebook's verdicts instead.")
