"""The saved widget state a save of a reopened notebook would drop is kept, and only that."""

import asyncio
import json

from jupyter_server.services.contents.largefilemanager import AsyncLargeFileManager
from nbformat.v4 import new_code_cell, new_notebook, new_output
from traitlets.config import Config

from sbrlib.course.instructor.widget_state import (
    STATE_MIME,
    VIEW_MIME,
    keep_widget_state,
    state_to_save,
)
from sbrlib.course.instructor.workspace import CONFIG_DIR, SETTINGS


def _model(name: str, **state) -> dict:
    return {"model_name": name, "model_module": "@jupyter-widgets/controls",
            "model_module_version": "2.0.0", "state": state}


def _shows(*model_ids: str) -> dict:
    """A code cell whose outputs show the widgets ``model_ids``."""
    return new_code_cell("show()", outputs=[
        new_output("display_data", data={VIEW_MIME: {"model_id": name, "version_major": 2,
                                                     "version_minor": 0},
                                         "text/plain": "VBox()"})
        for name in model_ids])


def _notebook(cells: list, models: dict | None) -> dict:
    notebook = new_notebook(cells=cells)
    if models is not None:
        notebook.metadata["widgets"] = {
            STATE_MIME: {"version_major": 2, "version_minor": 0, "state": models}}
    return json.loads(json.dumps(notebook))


# A precomputed slider as a run saves it: a box showing the slider and the stack it switches, the
# slider's layout, the stack's one page, and the jslink between them, which no output shows and no
# model refers to; an Output widget whose own output shows a button; and a model of an earlier
# run of a cell that no output shows any more.
SAVED_BY_A_RUN = {
    "box": _model("VBoxModel", children=["IPY_MODEL_slider", "IPY_MODEL_stack"]),
    "slider": _model("SelectionSliderModel", index=3, layout="IPY_MODEL_layout"),
    "layout": _model("LayoutModel", width="auto"),
    "stack": _model("StackModel", children=["IPY_MODEL_page"], selected_index=3),
    "page": _model("HTMLModel", value="<img alt='g_0 against gamma'>"),
    "link": _model("LinkModel", source=["IPY_MODEL_slider", "index"],
                   target=["IPY_MODEL_stack", "selected_index"]),
    "output": _model("OutputModel", outputs=[{"output_type": "display_data", "data": {
        VIEW_MIME: {"model_id": "button", "version_major": 2, "version_minor": 0}}}]),
    "button": _model("ButtonModel", description="go"),
    "earlier": _model("IntSliderModel", value=1),
}
SHOWN = set(SAVED_BY_A_RUN) - {"earlier"}


def test_a_reopened_notebook_saved_with_no_live_model_keeps_every_model_its_outputs_show():
    previous = _notebook([_shows("box"), _shows("output")], SAVED_BY_A_RUN)
    for fresh in ({}, None):  # the widget manager's empty state, or no widget metadata at all
        saved = _notebook([_shows("box"), _shows("output")], fresh)
        before = json.dumps(saved)
        state = state_to_save(saved, previous)
        assert set(state["state"]) == SHOWN  # the earlier run's model is dropped
        assert all(state["state"][name] == SAVED_BY_A_RUN[name] for name in SHOWN)
        assert (state["version_major"], state["version_minor"]) == (2, 0)
        assert json.dumps(saved) == before  # the save itself is left to the hook


def test_the_fresh_state_wins_and_models_no_output_shows_are_dropped():
    previous = _notebook([_shows("box"), _shows("output")], SAVED_BY_A_RUN)
    # the slider's cell ran again: a new box and slider, live, which the fresh state holds
    fresh = {"box2": _model("VBoxModel", children=["IPY_MODEL_slider2"]),
             "slider2": _model("SelectionSliderModel", index=0),
             "button": _model("ButtonModel", description="pressed")}
    state = state_to_save(_notebook([_shows("box2"), _shows("output")], fresh), previous)
    assert state["state"] == fresh | {"output": SAVED_BY_A_RUN["output"]}
    # outputs cleared: nothing to keep, the save stands as it is
    assert state_to_save(_notebook([new_code_cell("show()")], {}), previous) is None
    # everything shown is live: nothing to add
    assert state_to_save(_notebook([_shows("box")], SAVED_BY_A_RUN), previous) is None


def test_a_new_file_or_one_that_is_no_notebook_keeps_nothing():
    saved = _notebook([_shows("box")], {})
    for previous in (None, [], {"metadata": {"widgets": {STATE_MIME: {"state": "?"}}}},
                     _notebook([_shows("box")], None)):
        assert state_to_save(saved, previous) is None


def test_the_shipped_server_configuration_runs_the_hook_on_every_save(tmp_path):
    config = Config(SETTINGS[CONFIG_DIR / "jupyter_server_config.json"])
    manager = AsyncLargeFileManager(root_dir=str(tmp_path), config=config)  # the server's default
    assert manager.pre_save_hook is keep_widget_state

    def save(notebook: dict) -> dict:
        asyncio.run(manager.save({"type": "notebook", "content": notebook}, "chapter.ipynb"))
        return json.loads((tmp_path / "chapter.ipynb").read_text())

    cells = [_shows("box"), _shows("output")]
    assert save(_notebook(cells, SAVED_BY_A_RUN))["metadata"]["widgets"][STATE_MIME]["state"] \
        == SAVED_BY_A_RUN  # a new file: saved as it came
    for _ in range(3):  # saved again and again with no live model
        written = save(_notebook(cells, {}))
        assert set(written["metadata"]["widgets"][STATE_MIME]["state"]) == SHOWN
    (tmp_path / "notes.txt").write_text("")
    asyncio.run(manager.save({"type": "file", "format": "text", "content": "hi"}, "notes.txt"))
    assert (tmp_path / "notes.txt").read_text() == "hi"
