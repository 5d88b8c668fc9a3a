"""Notebooks the grading tests hand in: Chapter 1's two editions, and small notebooks that are
Chapter 1 by their recorded chapter."""

from __future__ import annotations

import json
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


def with_concept_answers(nb, chosen: dict):
    """``nb`` as JupyterLab saves it after its concept questions were shown and clicked: the cell
    ``checks.ask(NAME)`` of each name in ``chosen`` with its widget's output, the radio buttons
    at the index ``chosen[NAME]`` (None: not clicked), and the widget state in the metadata."""
    from ipywidgets.embed import dependency_state, embed_data

    from sbrlib.course.student.concepts import STATE_MIME, VIEW_MIME, ask

    boxes = []
    for cell in nb.cells:
        name = next((n for n in chosen if cell.source == f'checks.ask("{n}")'), None)
        if name is None:
            continue
        box = ask(name)
        box.children[1].index = chosen[name]
        boxes.append(box)
        cell.outputs = [nbformat.v4.new_output(
            "display_data", data={"text/plain": "VBox(...)", VIEW_MIME: {
                "version_major": 2, "version_minor": 0, "model_id": box.model_id}})]
        cell.execution_count = 1
    saved = embed_data(views=boxes, state=dependency_state(boxes))["manager_state"]
    nb.metadata["widgets"] = {STATE_MIME: json.loads(json.dumps(saved))}
    return nb
