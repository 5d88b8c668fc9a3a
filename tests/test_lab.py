"""The notebooks as students meet them in JupyterLab (headless Chromium, other hosts aborted).

Two JupyterLabs on 127.0.0.1. One over the repository: a Question renders as an admonition (MyST,
by jupyterlab-myst), the student edition (``_build/student``, made by ``make student``) holds no
model answer, and the solution edition's model answers are collapsed dropdowns. One over a fresh
workspace, as ``make lab`` starts it (``sbrlib.course.instructor.workspace``, its configuration):
Run All on the untouched Chapter 1 and on a robot chapter gives every code cell an execution count
and no error output, and shows the "not written yet" lines; a model answer typed into an exercise
turns its check to ✓; a concept question clicked, saved and opened again with no kernel shows the
answer and its explanation, and grading reads that answer from the file; a saved chapter, opened
again with no kernel, shows its slider, and does so still after it was changed, saved, closed and
opened again, time after time, with no cell run (its file keeps every widget model its outputs
show); an answer cell's prompt, followed key by key, puts the typed answer in that cell and
changes no other. Needs Debian's ``/usr/bin/chromium`` and the ``playwright`` package (which
downloads no browser).
"""

from __future__ import annotations

import json
import subprocess
import urllib.request
from pathlib import Path

import nbformat
import pytest

from sbrlib.course.contract import YOUR_ANSWER_TAG, tags
from sbrlib.course.instructor.student_edition import ANSWER_PROMPT, STUB_LINE, answer_written
from sbrlib.course.instructor.workspace import (
    CONFIG_DIR,
    SETTINGS_DIR,
    serve_lab,
    update_workspace,
)
from sbrlib.course.student.concepts import RIGHT, STATE_MIME, VIEW_MIME, answers_in, concepts_of

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = "05_policy_improvement.ipynb"
# JupyterLab renders only the cells in view unless windowing is off; no news, no update checks
SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings":
        {"fetchNews": "false", "checkForUpdates": False},
}
RENDERED = """() => ({
    admonitions: [...document.querySelectorAll('.jp-MarkdownCell aside.myst-admonition')]
        .map(a => a.querySelector('.myst-admonition-header-text')?.textContent.trim()),
    dropdowns: [...document.querySelectorAll('.jp-MarkdownCell details.myst-dropdown')]
        .map(d => [d.querySelector('summary')?.textContent.trim(), d.open]),
    raw: [...document.querySelectorAll('.jp-MarkdownCell .jp-RenderedMarkdown')]
        .filter(c => /\\{(admonition|dropdown)\\}/.test(c.innerText)).length,
})"""


def _start_lab(root: Path, folder: Path, scratch) -> tuple[str, subprocess.Popen]:
    """``serve_lab`` over ``root`` with the Jupyter configuration of ``folder``, laid out as a
    workspace (its ``CONFIG_DIR``), plus the tests' own user settings."""
    for name, value in SETTINGS.items():
        (folder / SETTINGS_DIR / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / SETTINGS_DIR / name).write_text(json.dumps(value))
    return serve_lab(root, folder / CONFIG_DIR, scratch.mktemp("lab-runtime"))


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    student = ROOT / "_build" / "student" / CHAPTER
    if not student.exists():
        pytest.fail("no student edition: run `make student` first")
    base, server = _start_lab(ROOT, tmp_path_factory.mktemp("lab-settings"), tmp_path_factory)
    yield base
    server.terminate()
    server.wait(timeout=30)


@pytest.fixture(scope="module")
def workspace_lab(tmp_path_factory):
    """JupyterLab as ``make lab`` starts it, on a new workspace; its URL and folder."""
    edition = ROOT / "_build" / "student"
    if not (edition / CHAPTER).exists():
        pytest.fail("no student edition: run `make student` first")
    workspace = tmp_path_factory.mktemp("workspace")
    update_workspace(edition, workspace)
    base, server = _start_lab(workspace, workspace, tmp_path_factory)
    yield base, workspace
    server.terminate()
    server.wait(timeout=30)


def _open(browser, base: str, path: str,
          rendered_once: str = ".jp-MarkdownCell aside.myst-admonition") -> dict:
    """What the notebook at ``path`` renders, read 2 s after ``rendered_once`` (a selector) is
    on the page."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    foreign = []

    def route(request_route):
        url = request_route.request.url
        if url.startswith(base) or url.startswith(("data:", "ws://127.0.0.1", "blob:")):
            request_route.continue_()
        else:
            foreign.append(url)
            request_route.abort()

    page.route("**/*", route)
    try:
        page.goto(base + "lab/tree/" + path + "?reset", wait_until="load")  # only this notebook
        page.wait_for_selector(rendered_once, timeout=90_000, state="attached")
        page.wait_for_timeout(2000)
        rendered = page.evaluate(RENDERED)
    finally:
        page.close()
    return rendered | {"foreign": foreign}


def test_student_edition_renders_questions_and_holds_no_answer(browser, lab):
    rendered = _open(browser, lab, f"_build/student/{CHAPTER}")
    assert "Question" in rendered["admonitions"], rendered["admonitions"]
    assert not any(summary == "Model answer" for summary, _ in rendered["dropdowns"])
    assert rendered["raw"] == 0, "MyST directives shown as raw text"


def test_solution_edition_keeps_model_answers_collapsed(browser, lab):
    # a dropdown rendered: on a loaded machine the chapter's admonitions can come seconds before
    rendered = _open(browser, lab, f"notebooks/{CHAPTER}",
                     rendered_once=".jp-MarkdownCell details.myst-dropdown")
    answers = [is_open for summary, is_open in rendered["dropdowns"] if summary == "Model answer"]
    assert answers and not any(answers), rendered["dropdowns"]
    assert "Question" in rendered["admonitions"] and rendered["raw"] == 0


# --- the student's loop in the workspace ------------------------------------------------------
NOTEBOOK_STATE = """() => {
    const panel = window.jupyterapp.shell.currentWidget;
    const cells = [...panel.content.model.cells];
    return {busy: panel.sessionContext.session?.kernel?.status !== 'idle',
            cells: cells.map(c => ({type: c.type, source: c.sharedModel.getSource(),
                count: c.type === 'code' ? c.executionCount : null,
                outputs: c.type === 'code' ? c.outputs.toJSON() : []}))};
}"""
RUN_ALL = "() => window.jupyterapp.commands.execute('notebook:run-all-cells')"


def _workspace_page(browser, base: str, notebook: str):
    """A page with ``notebook`` of the workspace open, its kernel started and idle."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.route("**/*", lambda r: r.continue_() if r.request.url.startswith(
        (base, "data:", "blob:", "ws://127.0.0.1")) else r.abort())
    page.goto(base + "lab/tree/" + notebook + "?reset", wait_until="load")
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=90_000)
    page.wait_for_function("() => window.jupyterapp.shell.currentWidget?.sessionContext"
                           "?.session?.kernel?.status === 'idle'", timeout=90_000)
    return page


def _run_all(page, seconds: float) -> list[dict]:
    """Run All and wait until every code cell has run; the cells as the notebook model holds
    them."""
    page.evaluate(RUN_ALL)
    page.wait_for_function(
        "() => { const cells = [...window.jupyterapp.shell.currentWidget.content.model.cells];"
        " return cells.every(c => c.type !== 'code' || c.executionCount) && "
        "window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.status === 'idle'"
        "; }", timeout=seconds * 1000, polling=500)
    return page.evaluate(NOTEBOOK_STATE)["cells"]


def _errors(cells: list[dict]) -> list[str]:
    return [f"{o['ename']}: {o['evalue']}" for c in cells for o in c["outputs"]
            if o["output_type"] == "error"]


def _shown_text(cells: list[dict]) -> str:
    return "\n".join("".join(o.get("text", "")) + "".join(o.get("data", {}).get("text/plain", ""))
                     for c in cells for o in c["outputs"])


def _check_untouched_run(cells: list[dict], unwritten: int) -> None:
    """Every code cell ran, none shows an error, ``unwritten`` checks said "not written yet",
    and a plot or GIF is shown."""
    code = [c for c in cells if c["type"] == "code"]
    assert code and all(c["count"] for c in code)
    assert _errors(cells) == []
    assert _shown_text(cells).count("is not written yet; the chapter goes on") == unwritten
    assert any("image/png" in o.get("data", {}) or "image/gif" in json.dumps(o.get("data", {}))
               for c in cells for o in c["outputs"]), "no plot or GIF shown"


def test_run_all_reaches_the_end_of_an_untouched_robot_chapter(browser, workspace_lab):
    base, _ = workspace_lab
    page = _workspace_page(browser, base, "03_pid_expert.ipynb")
    try:
        _check_untouched_run(_run_all(page, 240), unwritten=3)
        gifs = page.evaluate("() => [...document.querySelectorAll("
                             "'.jp-OutputArea-output img[src^=\"data:image/gif\"]')]"
                             ".map(i => i.alt)")
        assert len(gifs) == 3, gifs  # the falling robot, the expert, normal against harder
        assert all(alt.strip() for alt in gifs), f"a GIF without alt text in JupyterLab: {gifs}"
    finally:
        page.close()


# saves of a reopened chapter, each with no cell run before it: the second keeps what the first
# kept (tests/course/instructor/test_widget_state.py saves more times, without a browser)
CYCLES = 2
SLIDER = ".jp-Notebook .widget-slider"


def _save(page) -> None:
    """Ctrl+S, and wait until the notebook is saved."""
    page.keyboard.press("Control+s")
    page.wait_for_function("() => !window.jupyterapp.shell.currentWidget.context.model.dirty",
                           timeout=30_000)


def _check_saved(path: Path, concept) -> dict:
    """The models of the widget state saved in the notebook at ``path``, checked: they hold every
    model an output of the notebook shows, and grading reads the answer to ``concept`` there."""
    saved = json.loads(path.read_text())
    shown = {o["data"][VIEW_MIME]["model_id"] for c in saved["cells"]
             for o in c.get("outputs", []) if VIEW_MIME in o.get("data", {})}
    models = saved["metadata"].get("widgets", {}).get(STATE_MIME, {}).get("state", {})
    assert shown and shown <= models.keys(), f"models not saved: {sorted(shown - models.keys())}"
    assert answers_in(saved, path.stem)[concept.name] == RIGHT  # grading's reading
    return models


def _reopened(browser, base: str, notebook: str, concept):
    """A page with the saved ``notebook`` opened again, none of its cells run, once it shows its
    slider, checked: no widget fails to display, and the right answer to ``concept``, clicked
    before the first save, is shown clicked, with its explanation."""
    assert json.load(urllib.request.urlopen(base + "api/kernels")) == []  # opened cold
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.route("**/*", lambda r: r.continue_() if r.request.url.startswith(
        (base, "data:", "blob:", "ws://127.0.0.1")) else r.abort())
    try:
        page.goto(base + "lab/tree/" + notebook + "?reset", wait_until="load")
        page.wait_for_selector(SLIDER, timeout=90_000)
        page.wait_for_timeout(1000)
        shown = page.locator(".jp-Notebook .jp-OutputArea").all_inner_texts()
        assert not any("Error displaying widget" in text for text in shown)
        assert page.locator(SLIDER).first.is_visible()
        question = page.locator(f".sbrlib-concept-{concept.name}")
        assert question.locator("input[type=radio]").nth(concept.right_index).is_checked()
        box = question.locator("xpath=ancestor::div[contains(@class,'widget-vbox')][1]")
        assert box.inner_text().count("✓ Right.") == 1
    except BaseException:
        page.close()
        raise
    return page


def test_chapter_1_runs_through_takes_a_typed_answer_and_keeps_its_widgets_saved_again(
        browser, workspace_lab):
    base, workspace = workspace_lab
    notebook = "01_discounted_rewards.ipynb"
    page = _workspace_page(browser, base, notebook)
    try:
        cells = _run_all(page, 120)
        _check_untouched_run(cells, unwritten=2)
        stub = next(i for i, c in enumerate(cells) if c["source"].startswith("def run_rewards"))
        assert STUB_LINE in cells[stub]["source"]
        editor = page.locator(".jp-Notebook .jp-Cell").nth(stub).locator(".cm-content")
        editor.click()
        page.keyboard.press("Control+a")
        page.keyboard.insert_text(
            "def run_rewards(states, maze):\n"
            "    return [0.0 if s == maze.goal else -1.0 for s in states[1:]]\n")
        page.keyboard.press("Shift+Enter")  # runs the exercise, moves to its check
        page.keyboard.press("Shift+Enter")  # runs the check
        page.wait_for_function(
            f"() => {{ const c = window.jupyterapp.shell.currentWidget.content.model.cells"
            f".get({stub + 1}); return JSON.stringify(c.outputs.toJSON()).includes('✓'); }}",
            timeout=30_000)
        check = page.evaluate(NOTEBOOK_STATE)["cells"][stub + 1]
        assert _shown_text([check]).startswith("✓ run_rewards"), check
        first, *_ = concepts_of(notebook.removesuffix(".ipynb"))
        question = page.locator(f".sbrlib-concept-{first.name}")
        question.locator("input[type=radio]").nth(first.right_index).click()
        page.wait_for_function(  # the click reaches the kernel's model, and the explanation shows
            "() => [...document.querySelectorAll('.jp-OutputArea .widget-html-content')]"
            ".some(e => e.offsetParent !== null && e.innerText.startsWith('✓ Right.'))",
            timeout=30_000)
        page.evaluate("() => window.jupyterapp.commands.execute('docmanager:save')")
        page.wait_for_function("() => !window.jupyterapp.shell.currentWidget.context.model"
                               ".dirty", timeout=30_000)
        page.evaluate("() => window.jupyterapp.serviceManager.sessions.shutdownAll()")
    finally:
        page.close()
    # closed, opened again with no cell run, changed and saved, CYCLES times; then opened again
    models = _check_saved(workspace / notebook, first)
    for cycle in range(1, CYCLES + 1):
        page = _reopened(browser, base, notebook, first)
        try:
            page.locator(".jp-Notebook .jp-CodeCell .cm-content").first.click()
            page.keyboard.press("Control+End")
            page.keyboard.type(f"\n# opened again and saved, time {cycle}")
            _save(page)
            page.evaluate("() => window.jupyterapp.serviceManager.sessions.shutdownAll()")
        finally:
            page.close()
        assert _check_saved(workspace / notebook, first) == models  # as the run saved them
        saved = json.loads((workspace / notebook).read_text())
        code = next(c for c in saved["cells"] if c["cell_type"] == "code")
        assert "".join(code["source"]).endswith(f"# opened again and saved, time {cycle}")
    _reopened(browser, base, notebook, first).close()


def test_an_answer_cell_takes_an_answer_written_as_its_prompt_says(browser, workspace_lab):
    base, workspace = workspace_lab
    notebook = "02_reward_design.ipynb"
    before = nbformat.read(workspace / notebook, as_version=4)
    index = next(i for i, c in enumerate(before.cells) if YOUR_ANSWER_TAG in tags(c))
    sentence = "Discounting makes a far-off penalty matter less, so the path may bend by a fire."
    page = _workspace_page(browser, base, notebook)
    try:
        cell = page.locator(".jp-Notebook .jp-Cell").nth(index)
        assert cell.inner_text().strip() == (
            "Your answer. Double-click this cell, click below this line, write your answer "
            "there, then press Shift+Enter.")  # what the student is told, and the test does:
        cell.dblclick()
        cell.locator(".cm-line").last.click()  # a line below the prompt's, in the editor
        page.keyboard.type(sentence)  # keys, as typed: in command mode each would be a command
        page.keyboard.press("Shift+Enter")
        assert sentence in cell.inner_text()  # rendered again, with the answer
        _save(page)
        page.evaluate("() => window.jupyterapp.serviceManager.sessions.shutdownAll()")
    finally:
        page.close()
    after = nbformat.read(workspace / notebook, as_version=4)  # as grading reads it
    assert [(c.id, c.cell_type) for c in after.cells] == [
        (c.id, c.cell_type) for c in before.cells]  # none inserted, none changed type
    answer = after.cells[index]
    assert answer.metadata == before.cells[index].metadata  # its tags, its question's number
    assert answer.source.startswith(ANSWER_PROMPT + "\n")
    assert sentence in answer.source.splitlines() and answer_written(answer)
    assert [c.source for c in after.cells if c is not answer] == [
        c.source for i, c in enumerate(before.cells) if i != index]
