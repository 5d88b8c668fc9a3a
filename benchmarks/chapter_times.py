"""Every chapter alone: each notebook of notebooks/ executed from top to bottom in a fresh kernel
by nbclient (sbrlib.course.maintainer.execution.execute, as the book build runs them), one after
another in a temporary folder, nothing else running. Prints each chapter's seconds beside the
course's aim of a minute a chapter (AIM), and its slowest cells.

With ``--student`` it runs the untouched student edition instead, as a student's Run All does:
checks report instead of raising (no ``SBRLIB_CHECKS``), a failing cell does not stop the rest,
and each chapter's line also counts the cells that showed an error and the checks that said
"not written yet".

With ``--against REV`` each chapter also runs as it was at the git revision REV, with that
revision's own sbrlib (its tree exported to a temporary folder and put first on the kernel's
``PYTHONPATH``), in the same run, and the line gives the ratio of the two times beside the
exercises' budgets: the solution edition in at most BUDGET times the revision's, the untouched
student edition in no more than the revision's. ``--rounds N`` runs each N times and keeps
the fastest, the rounds taking the two versions in turn: a second of noise decides a budget of
1 for a chapter of 15 s (measured: Chapter 3's student edition from 12.3 s to 17.6 s in one
afternoon), so judge a budget with two rounds or more.

    .venv/bin/python benchmarks/chapter_times.py [--student] [--against REV] [--rounds N]
        [NOTEBOOK ...]   (default: every chapter, one round)
"""

import argparse
import contextlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat

from sbrlib.course.instructor.student_edition import make_student_notebook
from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.maintainer.execution import execute
from sbrlib.course.student.checks import NOT_WRITTEN, STRICT_VARIABLE, shown_result

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
AIM = 60.0  # seconds a chapter
SLOWEST = 3  # cells named per chapter
BUDGET = {False: 2.0, True: 1.0}  # by --student: the most time a chapter may take, times REV's


def run(nb: nbformat.NotebookNode, name: str) -> tuple[float, list[tuple[float, int]]]:
    """Seconds to execute ``nb`` (in place), and its (seconds, code cell number) slowest cells."""
    started: dict[int, float] = {}
    cells: list[tuple[float, int]] = []
    code_cells = [i for i, cell in enumerate(nb.cells) if cell.cell_type == "code"]

    def start(cell, cell_index):
        started[cell_index] = time.perf_counter()

    def end(cell, cell_index, execute_reply):
        cells.append((time.perf_counter() - started[cell_index],
                      code_cells.index(cell_index) + 1))

    with tempfile.TemporaryDirectory() as folder:
        begin = time.perf_counter()
        execute(nb, cwd=folder, name=name, timeout=900, kernel_name="python3",
                on_cell_execute=start, on_cell_executed=end, allow_errors=True)
        seconds = time.perf_counter() - begin
    return seconds, sorted(cells, reverse=True)[:SLOWEST]


def shown(nb: nbformat.NotebookNode) -> tuple[int, int]:
    """How many code cells of an executed ``nb`` show an error, and how many checks said "not
    written yet"."""
    outputs = [(cell, output) for cell in nb.cells if cell.cell_type == "code"
               for output in cell.outputs]
    errors = {id(cell) for cell, output in outputs if output.output_type == "error"}
    unwritten = sum(getattr(shown_result(output), "result", None) == NOT_WRITTEN
                    for _, output in outputs)
    return len(errors), unwritten


@contextlib.contextmanager
def revision(rev: str):
    """The repository's tree at ``rev``, exported to a temporary folder (its path)."""
    root = NOTEBOOKS.parent
    with tempfile.TemporaryDirectory(prefix="chapter-times-") as folder:
        archive = subprocess.run(["git", "archive", rev], cwd=root, check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", folder], input=archive, check=True)
        yield Path(folder)


def edition(path: Path, student: bool, tree: Path | None) -> nbformat.NotebookNode:
    """The chapter at ``path``, or its untouched student edition made by ``tree``'s sbrlib (this
    checkout's when None)."""
    if not student:
        return nbformat.read(path, as_version=4)
    if tree is None:
        return make_student_notebook(nbformat.read(path, as_version=4), chapter=path.stem)
    with tempfile.TemporaryDirectory() as target:
        subprocess.run([sys.executable, "-m", "sbrlib.course.instructor.student_edition",
                        str(path.parent), target], check=True, capture_output=True, cwd=tree,
                       env={**os.environ, "PYTHONPATH": str(tree)})
        return nbformat.read(Path(target) / path.name, as_version=4)


def timed(versions, student: bool, rounds: int) -> list[tuple[float, str]]:
    """For each ``(path, tree)`` of ``versions`` (``tree``: the sbrlib put first on the kernel's
    path, None for this checkout's), the fewest seconds of ``rounds`` runs of that chapter and
    what that run's line says besides; the rounds take the versions in turn, so that a drift of
    the machine's speed, or a cold start, falls on each alike."""
    runs = [[_timed_once(path, student, tree) for path, tree in versions]
            for _ in range(rounds)]
    return [min(column) for column in zip(*runs, strict=True)]


def _timed_once(path: Path, student: bool, tree: Path | None) -> tuple[float, str]:
    nb = edition(path, student, tree)
    saved = os.environ.get("PYTHONPATH")
    if tree is not None:
        os.environ["PYTHONPATH"] = str(tree)
    try:
        seconds, slowest = run(nb, path.name)
    finally:
        if tree is not None:
            if saved is None:
                os.environ.pop("PYTHONPATH")
            else:
                os.environ["PYTHONPATH"] = saved
    cells = ", ".join(f"cell {number} {s:.0f} s" for s, number in slowest)
    errors, unwritten = shown(nb)
    return seconds, (f"slowest: {cells}; cells with an error: {errors}, checks not written "
                     f"yet: {unwritten}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--student", action="store_true", help="the untouched student edition")
    parser.add_argument("--against", metavar="REV",
                        help="also run each chapter as it was at this git revision")
    parser.add_argument("--rounds", type=int, default=1, help="runs of each, the fastest kept")
    parser.add_argument("notebooks", nargs="*", help="file names in notebooks/ (default: all)")
    args = parser.parse_args()
    paths = [NOTEBOOKS / name for name in args.notebooks] or chapter_notebooks()
    if args.student:
        os.environ.pop(STRICT_VARIABLE, None)
    over, beyond = [], []
    with contextlib.ExitStack() as stack:
        tree = stack.enter_context(revision(args.against)) if args.against else None
        for path in paths:
            old = None if tree is None else tree / "notebooks" / path.name
            versions = [(path, None)] + ([(old, tree)] if old is not None and old.exists() else [])
            (seconds, line), *then = timed(versions, args.student, args.rounds)
            verdict = "ok" if seconds <= AIM else "OVER"
            print(f"{path.stem:<28} {seconds:6.1f} s  (aim {AIM:.0f} s: {verdict}; {line})",
                  flush=True)
            if seconds > AIM:
                over.append(path.stem)
            for before, line in then:
                budget = BUDGET[args.student]
                within = "within" if seconds <= budget * before else "BEYOND"
                print(f"{'  at ' + args.against:<28} {before:6.1f} s  ({line}); now "
                      f"{seconds / before:.2f} times that: {within} the budget of {budget:g}",
                      flush=True)
                if within != "within":
                    beyond.append(path.stem)
    print(f"chapters over {AIM:.0f} s: {', '.join(over) if over else 'none'}")
    if args.against:
        print(f"chapters beyond their budget against {args.against}: "
              f"{', '.join(beyond) if beyond else 'none'}")


if __name__ == "__main__":
    main()
