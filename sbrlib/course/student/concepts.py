"""Concept questions: a question on what a chapter's outputs show, its choices each with an
explanation, answered with a click, in JupyterLab and on the static site alike.

A chapter's module of :mod:`sbrlib.course.student.checks` declares its questions with
:func:`declare_concept`: a name, the question, and its choices, each with whether it is right and
why. The notebook's cell ``checks.ask("NAME")`` (:func:`ask`) shows the question, its choices as
radio buttons and, under them, the explanation of the choice clicked. The explanations are
switched in the browser, as the precomputed sliders are (:mod:`sbrlib.course.student.widgets`):
a ``Stack`` of one ``HTML`` an explanation, its ``selected_index`` linked (``jslink``) to the radio
buttons' ``index``, so a click needs no kernel. On the static site the page's embedded widget
state holds it all; in JupyterLab the widget manager saves the state with the notebook (the
workspace's ``saveState`` setting), the choice clicked included.

Grading reads the answers from the submitted file, as data, running nothing
(:func:`answers_in`): the output of a question's cell names its box's model in the saved widget
state, the box's children name the radio buttons, and those carry the question's name as a CSS
class (:data:`sbrlib.course.contract.CONCEPT_CLASS` and the name) and the index clicked.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass

from sbrlib.course.contract import CONCEPT_CLASS

#: the MIME types of a widget's output and of the widget state a notebook saves
VIEW_MIME = "application/vnd.jupyter.widget-view+json"
STATE_MIME = "application/vnd.jupyter.widget-state+json"
RIGHT, WRONG_CHOICE, NOT_ANSWERED = "right", "wrong", "not answered"
#: the radio buttons' labels are one fixed line high in ipywidgets' CSS; a choice that wraps
#: would lie under the next one. The question's HTML brings this rule along, so that it holds in
#: JupyterLab and on the static site alike.
WRAPPING_CHOICES = (f"<style>.{CONCEPT_CLASS} .widget-radio-box label {{height: auto; "
                    "line-height: 1.4; margin-bottom: 0.4em;}</style>")


@dataclass(frozen=True)
class Choice:
    """One choice of a concept question: its text, whether it is right, and why (shown once it
    is clicked). Texts may hold `code` in backticks."""

    text: str
    right: bool
    why: str


@dataclass(frozen=True)
class Concept:
    """A concept question of a chapter: its ``name`` (unique in the course), the chapter's file
    stem, the question and its choices, exactly one of them right."""

    name: str
    chapter: str
    question: str
    choices: tuple[Choice, ...]

    @property
    def right_index(self) -> int:
        return next(i for i, choice in enumerate(self.choices) if choice.right)


#: every concept question of the course, by its name
CONCEPTS: dict[str, Concept] = {}


def declare_concept(*, name: str, chapter: str, question: str, choices) -> Concept:
    """Declare a concept question and register it in :data:`CONCEPTS`; ``choices`` are
    ``(text, right, why)`` triples.

    Raises:
        ValueError: a name declared already or not a plain identifier, fewer than two choices,
            or not exactly one right choice.
    """
    concept = Concept(name, chapter, question, tuple(Choice(*choice) for choice in choices))
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
        raise ValueError(f"a concept question's name is lower-case letters, digits and _, got "
                         f"{name!r}")
    if name in CONCEPTS:
        raise ValueError(f"the concept question {name!r} is declared twice")
    if len(concept.choices) < 2 or sum(c.right for c in concept.choices) != 1:
        raise ValueError(f"{name}: give at least two choices, exactly one of them right")
    CONCEPTS[name] = concept
    return concept


def concepts_of(chapter: str) -> tuple[Concept, ...]:
    """The concept questions of the chapter whose notebook's file stem is ``chapter``, in
    order."""
    return tuple(c for c in CONCEPTS.values() if c.chapter == chapter)


def _html(text: str) -> str:
    """Plain text as HTML, `backticks` as code."""
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(text, quote=False))


def ask(name: str):
    """The widget of the concept question called ``name``: the question, its choices as radio
    buttons (none chosen) and the explanation of the choice clicked (see the module's docstring).

    Raises:
        ValueError: no concept question is called ``name``.
    """
    import ipywidgets as widgets

    if name not in CONCEPTS:
        raise ValueError(f"no concept question is called {name!r}; the course's are "
                         f"{', '.join(CONCEPTS)}")
    concept = CONCEPTS[name]
    question = widgets.HTML(f"{WRAPPING_CHOICES}<p><strong>Concept check.</strong> "
                            f"{_html(concept.question)}</p>")
    buttons = widgets.RadioButtons(options=[c.text for c in concept.choices], index=None,
                                   layout=widgets.Layout(width="auto"))
    buttons.add_class(CONCEPT_CLASS)
    buttons.add_class(f"{CONCEPT_CLASS}-{name}")
    explanations = widgets.Stack(
        [widgets.HTML(f"<p><strong>{'✓ Right.' if c.right else '✗ Not this one.'}</strong> "
                      f"{_html(c.why)}</p>") for c in concept.choices], selected_index=None)
    box = widgets.VBox([question, buttons, explanations])
    box.link = widgets.jslink((buttons, "index"), (explanations, "selected_index"))
    return box


def answers_in(nb, chapter: str) -> dict[str, str]:
    """The answer a notebook (as nbformat reads it; whatever its author wrote) saved to each of
    ``chapter``'s concept questions: :data:`RIGHT`, :data:`WRONG_CHOICE` or :data:`NOT_ANSWERED`
    (no choice clicked, the question's cell not run, or no widget state saved). Where a question
    is shown more than once, its last output counts."""
    models = _get(_get(_get(_get(nb, "metadata"), "widgets"), STATE_MIME), "state")
    concepts = {c.name: c for c in concepts_of(chapter)}
    found = dict.fromkeys(concepts, NOT_ANSWERED)
    for cell in _items(_get(nb, "cells")):
        for output in _items(_get(cell, "outputs")):
            box = _state(models, _get(_get(_get(output, "data"), VIEW_MIME), "model_id"))
            for child in _items(_get(box, "children")):
                buttons = _state(models, child.removeprefix("IPY_MODEL_")
                                 if isinstance(child, str) else None)
                for name in _named(buttons, concepts):
                    index, concept = buttons.get("index"), concepts[name]
                    if isinstance(index, bool) or not isinstance(index, int) or \
                            not 0 <= index < len(concept.choices):
                        found[name] = NOT_ANSWERED
                    else:
                        found[name] = RIGHT if index == concept.right_index else WRONG_CHOICE
    return found


def _get(node, key):
    """``node[key]`` where ``node`` is a dict that holds it, else None."""
    return node.get(key) if isinstance(node, dict) else None


def _items(node) -> list:
    """``node`` if it is a list, else no items."""
    return node if isinstance(node, list) else []


def _state(models, model_id) -> dict:
    """The state of the saved model ``model_id``, or an empty dict."""
    state = _get(_get(models, model_id), "state") if isinstance(model_id, str) else None
    return state if isinstance(state, dict) else {}


def _named(buttons: dict, concepts: dict) -> list[str]:
    """The names of ``concepts`` that a saved model's CSS classes give it."""
    classes = buttons.get("_dom_classes")
    prefix = f"{CONCEPT_CLASS}-"
    return [c.removeprefix(prefix) for c in classes if isinstance(c, str) and c.startswith(prefix)
            and c.removeprefix(prefix) in concepts] if isinstance(classes, list | tuple) else []
