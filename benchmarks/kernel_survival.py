"""Kernels that survive: every chapter of the book, whole, each executed in KERNELS fresh Jupyter
kernels (through sbrlib.course.maintainer.execution.execute, as the book build runs them, each in
a temporary folder), two at a time. Prints, for each chapter, how many kernels survived, how each
of the others ended, and the median time of a run that survived. The aim is all of them: garbage
collection on a kernel's own threads once made Chipmunk abort about one kernel in four running
Chapter 5's opening cells (sbrlib.worlds.chipmunk says why); ten kernels of a chapter that did so
would all survive with a chance of 6%.

    python benchmarks/kernel_survival.py [--kernels 10] [--chapters 05_policy_improvement ...]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor

import nbformat

from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.maintainer.execution import KernelDied, execute

CHAPTERS = {path.stem: path for path in chapter_notebooks()}
KERNELS = 10


def run(chapter: str) -> tuple[str, float]:
    """One fresh kernel through the whole chapter: ("survived", or how it died or failed,
    seconds)."""
    start = time.perf_counter()
    try:
        with tempfile.TemporaryDirectory() as folder:  # what a chapter saves lands there
            execute(nbformat.read(CHAPTERS[chapter], as_version=4), cwd=folder, name=chapter,
                    timeout=900)
        ended = "survived"
    except KernelDied as died:
        ended = died.ended
    except Exception as error:  # a failing cell or a timeout: counted, and the others still run
        ended = f"failed: {type(error).__name__}"
    return ended, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--kernels", type=int, default=KERNELS)
    parser.add_argument("--chapters", nargs="+", choices=list(CHAPTERS), default=list(CHAPTERS))
    args = parser.parse_args()
    print(f"{'chapter':<24} {'survived':>9}  {'median s':>8}  the others")
    with ProcessPoolExecutor(2) as pool:
        for chapter in args.chapters:
            results = list(pool.map(run, [chapter] * args.kernels))
            ends = collections.Counter(ended for ended, _ in results)
            survived = ends.pop("survived", 0)
            others = ", ".join(f"{count} {ended}" for ended, count in ends.items()) or "none"
            survivors = [seconds for ended, seconds in results if ended == "survived"]
            median = statistics.median(survivors) if survivors else float("nan")
            print(f"{chapter:<24} {survived:>4}/{args.kernels:<4}  {median:8.1f}  "
                  f"{others}", flush=True)


if __name__ == "__main__":
    main()
