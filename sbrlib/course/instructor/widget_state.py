"""Widget state that survives every save: a Jupyter server pre-save hook.

With ``saveState`` on, JupyterLab's widget manager (``@jupyter-widgets/jupyterlab-manager``)
replaces a notebook's widget state (``metadata["widgets"][STATE_MIME]``) on every save with the
state of the models it holds *live*, those a kernel created. A notebook opened again holds its
saved models but none of them live, so the first save before its cells run again writes an empty
state, and from then on its outputs show "Error displaying widget: model not found" (ipywidgets
issue 3888). :func:`keep_widget_state`, the server's ``ContentsManager.pre_save_hook``, puts back
what such a save drops, from the file it replaces (:func:`state_to_save` is the rule).

A model *refers* to another by an ``"IPY_MODEL_<id>"`` string anywhere in its state, or by a
:data:`VIEW_MIME` entry (an ``Output`` widget's outputs); an output refers to the model its
:data:`VIEW_MIME` entry shows.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

from sbrlib.course.student.concepts import STATE_MIME, VIEW_MIME

_PREFIX = "IPY_MODEL_"


def _references(node: Any) -> Iterator[str]:
    """The model ids that a JSON value (a model's state, an output) refers to."""
    if isinstance(node, str):
        if node.startswith(_PREFIX):
            yield node.removeprefix(_PREFIX)
    elif isinstance(node, dict):
        view = node.get(VIEW_MIME)
        if isinstance(view, dict) and isinstance(view.get("model_id"), str):
            yield view["model_id"]
        for value in node.values():
            yield from _references(value)
    elif isinstance(node, list):
        for value in node:
            yield from _references(value)


def _widget_state(notebook: Any) -> dict | None:
    """A notebook's saved widget state (``{"version_major", "version_minor", "state"}``), or None
    where it holds none in that shape."""
    metadata = notebook.get("metadata") if isinstance(notebook, dict) else None
    widgets = metadata.get("widgets") if isinstance(metadata, dict) else None
    state = widgets.get(STATE_MIME) if isinstance(widgets, dict) else None
    return state if isinstance(state, dict) and isinstance(state.get("state"), dict) else None


def state_to_save(saved: dict, previous: Any) -> dict | None:
    """The widget state to write for the notebook ``saved`` (nbformat 4 JSON, as a save sends it)
    over the file it replaces, ``previous`` (its JSON, or anything else: then nothing is kept).

    It is ``saved``'s own state, every model in it as it is, plus each model of ``previous``'s
    state that ``saved``'s lacks and that is linked, through references in either direction and
    models between, to a model an output of ``saved`` refers to: the slider an output shows, its
    children, layouts and styles, and the ``jslink`` that refers to it and to nothing refers.
    A model of ``previous`` linked to no output of ``saved`` is dropped.

    Returns None where that adds nothing to ``saved``'s state (leave the save as it is); the
    state otherwise, with ``saved``'s version numbers where it has them, else ``previous``'s.
    Changes neither argument.
    """
    old = _widget_state(previous)
    if old is None:
        return None
    fresh = _widget_state(saved) or {"version_major": 2, "version_minor": 0, "state": {}}
    models = old["state"] | fresh["state"]
    linked: dict[str, set[str]] = {name: set() for name in models}
    for name, model in models.items():
        for other in _references(model):
            if other in models:
                linked[name].add(other)
                linked[other].add(name)
    shown = [name for cell in saved.get("cells", []) if isinstance(cell, dict)
             for name in _references(cell.get("outputs", [])) if name in models]
    reached, queue = set(shown), list(shown)
    while queue:
        for other in linked[queue.pop()] - reached:
            reached.add(other)
            queue.append(other)
    kept = {name: old["state"][name] for name in sorted(reached - fresh["state"].keys())}
    if not kept:
        return None
    return {"version_major": fresh.get("version_major", old.get("version_major")),
            "version_minor": fresh.get("version_minor", old.get("version_minor")),
            "state": fresh["state"] | kept}


def keep_widget_state(model: dict, path: str, contents_manager, **kwargs) -> None:
    """A ``ContentsManager.pre_save_hook`` (jupyter_server calls it with these keywords before it
    writes ``model``, a contents model, to the API path ``path``): when ``model`` is a notebook,
    its widget state becomes :func:`state_to_save`'s over the notebook file at ``path``, read
    from disk through ``contents_manager`` (a file-backed one: jupyter_server's
    ``FileContentsManager`` or a subclass, the default). A new file, or one that is not JSON,
    keeps nothing. Other models are left as they are.
    """
    content = model.get("content")
    if model.get("type") != "notebook" or not isinstance(content, dict):
        return
    try:
        with open(contents_manager._get_os_path(path), encoding="utf-8") as file:
            previous = json.load(file)
    except (OSError, ValueError):  # no file yet, or not a notebook's JSON
        return
    state = state_to_save(content, previous)
    if state is not None:
        metadata = content.setdefault("metadata", {})
        metadata["widgets"] = (metadata.get("widgets") if isinstance(metadata.get("widgets"), dict)
                               else {}) | {STATE_MIME: state}
