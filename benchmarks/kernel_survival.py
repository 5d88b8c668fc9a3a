"""Kernels that survive: the opening cells of every chapter that plays many robot or ball-chase
episodes, each executed in KERNELS fresh Jupyter kernels (through sbrlib.course.execution.execute,
as the book build runs them), two at a time. Prints, for each chapter, how many kernels survived,
how each of the others ended, and the median time of a run that survived. The aim is all of them:
garbage collection on a kernel's own threads once made Chipmunk abort about one kernel in four
running Chapter 5's opening cells (sbrlib.worlds.chipmunk says why).

    python benchmarks/kernel_survival.py [--kernels 20] [--chapters 05_policy_improvement ...]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import nbformat

from sbrlib.course.execution import KernelDied, execute

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
KERNELS = 20
#: code cells run (numbered from 1 among the notebook's code cells), each chapter through its
#: first cell that plays many episodes
CELLS = {
    "03_pid_expert": range(1, 15),  # the controllers on both robots
    "04_imitation_learning": range(1, 12),  # the expert's labelled states
    "05_policy_improvement": range(1, 7),  # the PID and imitation networks on both robots
    "06_q_learning": range(1, 10),  # the report's table: 300 training and 50 test episodes
    "07_deep_rl_cartpole": (1, 18),  # the imports, then every policy on both robots
}


def opening(chapter: str) -> nbformat.NotebookNode:
    """The chapter's notebook with only the code cells of CELLS[chapter]."""
    nb = nbformat.read(NOTEBOOKS / f"{chapter}.ipynb", as_version=4)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    nb.cells = [code[number - 1] for number in CELLS[chapter]]
    return nb


def run(chapter: str) -> tuple[str, float]:
    """One fresh kernel through the chapter's opening: ("survived", or how it died or failed,
    seconds)."""
    start = time.perf_counter()
    try:
        execute(opening(chapter), cwd=str(NOTEBOOKS), name=chapter, timeout=600)
        ended = "survived"
    except KernelDied as died:
        ended = died.ended
    except Exception as error:  # a failing cell or a timeout: counted, and the others still run
        ended = f"failed: {type(error).__name__}"
    return ended, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--kernels", type=int, default=KERNELS)
    parser.add_argument("--chapters", nargs="+", choices=sorted(CELLS), default=sorted(CELLS))
    args = parser.parse_args()
    print(f"{'chapter':<24} {'code cells':<12} {'survived':>9}  {'median s':>8}  the others")
    with ProcessPoolExecutor(2) as pool:
        for chapter in args.chapters:
            results = list(pool.map(run, [chapter] * args.kernels))
            ends = collections.Counter(ended for ended, _ in results)
            survived = ends.pop("survived", 0)
            cells = CELLS[chapter]
            shown = f"{cells[0]}-{cells[-1]}" if isinstance(cells, range) else \
                ", ".join(map(str, cells))
            others = ", ".join(f"{count} {ended}" for ended, count in ends.items()) or "none"
            survivors = [seconds for ended, seconds in results if ended == "survived"]
            median = statistics.median(survivors) if survivors else float("nan")
            print(f"{chapter:<24} {shown:<12} {survived:>4}/{args.kernels:<4}  {median:8.1f}  "
                  f"{others}", flush=True)


if __name__ == "__main__":
    main()
