"""Every chapter alone: each notebook of notebooks/ executed from top to bottom in a fresh kernel
by nbclient (sbrlib.course.maintainer.execution.execute, as the book build runs them), one after
another in a temporary folder, nothing else running. Prints each chapter's seconds beside the
course's aim of a minute a chapter (AIM), and its slowest cells.

With ``--student`` it runs the untouched student edition instead, as a student's Run All does:
checks report instead of raising (no ``SBRLIB_CHECKS``), a failing cell does not stop the rest,
and each chapter's line also counts the cells that showed an error and the checks that said
"not written yet".

    .venv/bin/python benchmarks/chapter_times.py [--student] [NOTEBOOK ...]  (default: every one)
"""

import argparse
import os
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--student", action="store_true", help="the untouched student edition")
    parser.add_argument("notebooks", nargs="*", help="file names in notebooks/ (default: all)")
    args = parser.parse_args()
    paths = [NOTEBOOKS / name for name in args.notebooks] or chapter_notebooks()
    if args.student:
        os.environ.pop(STRICT_VARIABLE, None)
    over = []
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        if args.student:
            nb = make_student_notebook(nb, chapter=path.stem)
        seconds, slowest = run(nb, path.name)
        cells = ", ".join(f"cell {number} {s:.0f} s" for s, number in slowest)
        verdict = "ok" if seconds <= AIM else "OVER"
        errors, unwritten = shown(nb)
        print(f"{path.stem:<28} {seconds:6.1f} s  (aim {AIM:.0f} s: {verdict}; slowest: {cells}); "
              f"cells with an error: {errors}, checks not written yet: {unwritten}", flush=True)
        if seconds > AIM:
            over.append(path.stem)
    print(f"chapters over {AIM:.0f} s: {', '.join(over) if over else 'none'}")


if __name__ == "__main__":
    main()
