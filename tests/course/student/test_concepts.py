"""Concept questions: declared once, each with one right choice; shown by a cell of their chapter
as radio buttons linked to their explanations in the browser; the answer read back from a saved
notebook as data, whatever the file holds."""

import json

import nbformat
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ipywidgets.embed import dependency_state, embed_data

from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student import checks
from sbrlib.course.student.concepts import (
    CONCEPTS,
    NOT_ANSWERED,
    RIGHT,
    STATE_MIME,
    VIEW_MIME,
    WRONG_CHOICE,
    answers_in,
    ask,
    concepts_of,
    declare_concept,
)

CHAPTER = "01_discounted_rewards"


def test_every_chapter_asks_each_of_its_concept_questions_once():
    for path in chapter_notebooks():
        nb = nbformat.read(path, as_version=4)
        asked = [cell.source for cell in nb.cells
                 if cell.cell_type == "code" and "checks.ask(" in cell.source]
        names = [c.name for c in concepts_of(path.stem)]
        assert len(names) >= 2, path.stem
        assert asked == [f'checks.ask("{name}")' for name in names], path.stem


def test_every_question_has_one_right_choice_and_an_explanation_for_each():
    for concept in CONCEPTS.values():
        assert sum(choice.right for choice in concept.choices) == 1
        assert all(choice.text.strip() and choice.why.strip() for choice in concept.choices)


def test_a_question_shows_no_choice_and_links_the_clicked_one_to_its_explanation():
    concept = concepts_of(CHAPTER)[0]
    box = checks.ask(concept.name)
    question, buttons, explanations = box.children
    assert concept.question.split("`")[0] in question.value
    assert buttons.index is None and explanations.selected_index is None
    assert list(buttons.options) == [choice.text for choice in concept.choices]
    assert buttons._dom_classes == ("sbrlib-concept", f"sbrlib-concept-{concept.name}")
    shown = [child.value for child in explanations.children]
    assert [text.startswith("<p><strong>✓ Right.") for text in shown] == [
        choice.right for choice in concept.choices]
    assert (box.link.source, box.link.target) == ((buttons, "index"),
                                                  (explanations, "selected_index"))
    with pytest.raises(ValueError, match="no concept question is called 'nope'"):
        ask("nope")


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"name": "Bad Name"}, "lower-case letters"),
    ({"name": "recorded_run_below_value"}, "declared twice"),
    ({"choices": [("a", True, "why")]}, "at least two choices"),
    ({"choices": [("a", True, "why"), ("b", True, "why")]}, "exactly one of them right"),
])
def test_a_bad_declaration_is_refused(kwargs, message):
    declaration = {"name": "fresh_name", "chapter": CHAPTER, "question": "q?",
                   "choices": [("a", True, "why"), ("b", False, "why")]} | kwargs
    with pytest.raises(ValueError, match=message):
        declare_concept(**declaration)
    assert "fresh_name" not in CONCEPTS


def _saved(clicks: dict) -> dict:
    """A notebook, as JupyterLab saves it, whose cells showed the questions of ``clicks`` and had
    the choice of index ``clicks[name]`` clicked."""
    boxes, cells = [], []
    for name, index in clicks.items():
        box = ask(name)
        box.children[1].index = index
        boxes.append(box)
        cells.append({"cell_type": "code", "source": f'checks.ask("{name}")', "outputs": [
            {"output_type": "display_data", "data": {VIEW_MIME: {"model_id": box.model_id}}}]})
    saved = embed_data(views=boxes, state=dependency_state(boxes))["manager_state"]
    state = json.loads(json.dumps(saved))  # as a file holds it
    return {"cells": cells, "metadata": {"widgets": {STATE_MIME: state}}}


def test_the_answers_saved_are_read_back_right_wrong_or_not_answered():
    first, second, third = concepts_of(CHAPTER)
    nb = _saved({first.name: first.right_index, second.name: 1 - second.right_index})
    assert answers_in(nb, CHAPTER) == {first.name: RIGHT, second.name: WRONG_CHOICE,
                                       third.name: NOT_ANSWERED}
    again = _saved({first.name: 1 - first.right_index})  # shown again, later: the last counts
    nb["cells"] += again["cells"]
    nb["metadata"]["widgets"][STATE_MIME]["state"] |= again["metadata"]["widgets"][STATE_MIME][
        "state"]
    assert answers_in(nb, CHAPTER)[first.name] == WRONG_CHOICE
    assert answers_in(_saved({first.name: None}), CHAPTER)[first.name] == NOT_ANSWERED
    assert set(answers_in(nb, "06_q_learning").values()) == {NOT_ANSWERED}  # another chapter's


def test_a_saved_index_that_is_no_choice_is_not_an_answer():
    first = concepts_of(CHAPTER)[0]
    nb = _saved({first.name: first.right_index})
    [buttons] = [model["state"] for model in nb["metadata"]["widgets"][STATE_MIME]["state"].values()
                 if "index" in model["state"]]
    for forged in (True, "0", 7, -1, 0.0, [0]):
        buttons["index"] = forged
        assert answers_in(nb, CHAPTER)[first.name] == NOT_ANSWERED, forged


JSON = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(),
                    lambda inner: st.lists(inner, max_size=4)
                    | st.dictionaries(st.text(max_size=8), inner, max_size=4), max_leaves=20)


@settings(max_examples=200, deadline=None)
@given(metadata=JSON, outputs=JSON)
def test_whatever_a_notebook_holds_reading_its_answers_never_fails(metadata, outputs):
    nb = {"metadata": {"widgets": {STATE_MIME: metadata}},
          "cells": [{"outputs": outputs}, {"outputs": [{"data": {VIEW_MIME: outputs}}]}]}
    assert set(answers_in(nb, CHAPTER).values()) <= {NOT_ANSWERED, RIGHT, WRONG_CHOICE}
    assert set(answers_in(metadata, CHAPTER).values()) <= {NOT_ANSWERED, RIGHT, WRONG_CHOICE}
