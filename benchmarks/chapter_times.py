"""Every chapter alone: each notebook of notebooks/ executed from top to bottom in a fresh kernel
by nbclient (sbrlib.course.execution.execute, as the book build runs them), one after another in
a temporary folder, nothing else running. Prints each chapter's seconds beside the course's aim
of a minute a chapter (AIM), and its slowest cells.

    .venv/bin/python benchmarks/chapter_times.py [NOTEBOOK ...]   (default: every chapter)
"""

import sys
import tempfile
import time
from pathlib import Path

import nbformat

from sbrlib.course.execution import execute

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
AIM = 60.0  # seconds a chapter
SLOWEST = 3  # cells named per chapter


def run(path: Path) -> tuple[float, list[tuple[float, int]]]:
    """Seconds to execute the notebook at ``path``, and its (seconds, code cell number) slowest
    cells."""
    nb = nbformat.read(path, as_version=4)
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
        execute(nb, cwd=folder, name=path.name, timeout=900, kernel_name="python3",
                on_cell_execute=start, on_cell_executed=end)
        seconds = time.perf_counter() - begin
    return seconds, sorted(cells, reverse=True)[:SLOWEST]


def main() -> None:
    paths = [NOTEBOOKS / name for name in sys.argv[1:]] or sorted(NOTEBOOKS.glob("*.ipynb"))
    over = []
    for path in paths:
        seconds, slowest = run(path)
        cells = ", ".join(f"cell {number} {s:.0f} s" for s, number in slowest)
        verdict = "ok" if seconds <= AIM else "OVER"
        print(f"{path.stem:<28} {seconds:6.1f} s  (aim {AIM:.0f} s: {verdict}; slowest: {cells})",
              flush=True)
        if seconds > AIM:
            over.append(path.stem)
    print(f"chapters over {AIM:.0f} s: {', '.join(over) if over else 'none'}")


if __name__ == "__main__":
    main()
