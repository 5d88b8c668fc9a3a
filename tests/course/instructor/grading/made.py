"""Notebooks the grading tests hand in: Chapter 1's two editions, and small notebooks that are
Chapter 1 by their recorded chapter."""

from __future__ import annotations

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_notebook

from sbrlib.course.contract import CHAPTER_KEY, METADATA_KEY
from sbrlib.course.instructor.student_edition import make_student_notebook
from sbrlib.course.maintainer.chapters import chapter_notebooks

ROOT = Path(__file__).resolve().parents[4]
CHAPTER = "01_discounted_rewards"
RUN_REWARDS = ("def run_rewards(states, maze):\n"
               "    return [0.0 if s == maze.goal else -1.0 for s in states[1:]]")
#: the course's chapters' notebooks by their stems
CHAPTERS = {path.stem: path for path in chapter_notebooks()}
STUB_RETURNS = "def run_returns(rewards, gamma):\n    raise NotImplementedError"


def solution():
    return nbformat.read(CHAPTERS[CHAPTER], as_version=4)


def student():
    return make_student_notebook(solution(), chapter=CHAPTER)


def small(*sources: str):
    """A notebook that is Chapter 1 by its recorded chapter, holding only these code cells."""
    nb = new_notebook(cells=[new_code_cell("from sbrlib.course.student import checks")]
                      + [new_code_cell(source) for source in sources])
    nb.metadata[METADATA_KEY] = {CHAPTER_KEY: CHAPTER}
    return nb


def write(nb, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)
    return path
