"""Grading one notebook of each chapter, as a class's grading runs it (as root): the solution
edition and the untouched student edition, each in the sandbox with the default limits, then its
exercises judged on hidden cases. Prints, per chapter and edition, the seconds it took, the most
memory and tasks it held at once against the limits, its outcome and its verdicts; and
CartPole-v1's steps per second in the same run, since machines here differ by up to 2x.

    sudo .venv/bin/python benchmarks/grading.py [CHAPTER_STEM ...]  (default: every chapter)
"""

import argparse
import os

from env_throughput import steps_per_second

from sbrlib.course.instructor.grading.grade import hidden_cases, run_sandboxed
from sbrlib.course.instructor.grading.probe import probe_seconds, probe_source
from sbrlib.course.instructor.grading.sandbox import GIB, Limits, require_sandbox
from sbrlib.course.instructor.grading.submissions import read_notebook
from sbrlib.course.instructor.student_edition import make_student_notebook
from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student.checks import exercises_of
from sbrlib.course.student.checks.exercise import verdict

TIME_LIMIT = 600.0
SEED = 2026


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("chapters", nargs="*", help="chapter stems (default: all)")
    args = parser.parse_args()
    if os.geteuid() != 0:
        print("grading's sandbox needs root: run this as root")
        return
    limits = Limits()
    require_sandbox(limits)
    print(f"CartPole-v1: {steps_per_second('CartPole-v1'):,.0f} steps/s")
    print(f"limits: {limits.memory}, {limits.processes} tasks")
    for path in chapter_notebooks():
        if args.chapters and path.stem not in args.chapters:
            continue
        solution, _ = read_notebook(path)
        exercises = exercises_of(path.stem)
        cases = hidden_cases(SEED, exercises)
        probe = probe_source(exercises, cases)
        for edition, nb in (("solution", solution),
                            ("student", make_student_notebook(solution, chapter=path.stem))):
            run = run_sandboxed(nb, probe, TIME_LIMIT, probe_seconds(exercises), limits)
            answers = run.report.get("answers") or {}
            results = [verdict(e, cases[e.name], answers[e.name]).result
                       if e.name in answers else "not run" for e in exercises]
            memory, tasks = run.peak
            print(f"{path.stem:<24} {edition:<8} {run.seconds:6.1f} s  peak {memory / GIB:5.2f} "
                  f"GiB ({memory / limits.memory_bytes:4.0%} of the limit), {tasks:3d} tasks  "
                  f"{run.report.get('outcome')}: {', '.join(results)}", flush=True)


if __name__ == "__main__":
    main()
