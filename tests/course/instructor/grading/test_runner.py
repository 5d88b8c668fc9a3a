"""Running a submission: every cell, none skipped by a tag, what its file showed ignored, the
time limit kept, and grading's own last cell run even after the time ran out."""

from __future__ import annotations

from pathlib import Path

from nbformat.v4 import new_output

from sbrlib.course.instructor.grading.grade import hidden_cases
from sbrlib.course.instructor.grading.probe import probe_source
from sbrlib.course.instructor.grading.runner import run
from sbrlib.course.student.checks import exercises_of

from .made import RUN_REWARDS, small

EXERCISES = exercises_of("01_discounted_rewards")


def _run(nb, tmp_path: Path, time_limit: float = 30) -> dict:
    cases = hidden_cases(3, EXERCISES)
    return run(nb, probe_source(EXERCISES, cases), time_limit, 30, tmp_path)


def test_no_cell_is_skipped_and_no_saved_output_counts(tmp_path):
    nb = small("ran = []", "ran.append(1)", "assert ran == [1], ran")
    nb.cells[2].metadata["tags"] = ["skip-execution"]
    nb.cells[3].outputs = [new_output("error", ename="Saved", evalue="by its author",
                                      traceback=[])]
    report = _run(nb, tmp_path)
    assert (report["outcome"], report["errors"], report["probe"]) == ("ran", [], "")
    assert {name: len(answers) for name, answers in report["answers"].items()} == {
        "run_rewards": 8, "run_returns": 8, "state_values": 6}  # the challenge's too


def test_the_exercises_are_called_after_the_time_ran_out(tmp_path):
    # the limit leaves a loaded machine time to start the kernel and define run_rewards
    report = _run(small(RUN_REWARDS, "while True:\n    pass", "never = 1"), tmp_path,
                  time_limit=10)
    assert report["outcome"] == "timed out after 10 s"
    assert all("value" in answer for answer in report["answers"]["run_rewards"])
    assert all(answer["raised"] == "NotImplementedError"
               for answer in report["answers"]["run_returns"])


def test_a_kernel_that_dies_gives_no_answers(tmp_path):
    report = _run(small(RUN_REWARDS, "import os\nos._exit(3)"), tmp_path)
    assert report["outcome"] == "kernel died (exit status 3) in code cell 3"
    assert (report["answers"], report["probe"]) == (
        None, "the kernel died before the exercises were called")
