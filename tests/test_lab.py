"""The notebooks as students meet them in JupyterLab: MyST rendered by jupyterlab-myst.

Starts JupyterLab on 127.0.0.1 over the repository, opens a chapter of the student edition
(``_build/student``, made by ``make student``) and of the solution edition (``notebooks/``) in
headless Chromium with every request to another host aborted, and checks that a Question renders
as an admonition, that the student edition holds no model answer, and that the solution
edition's model answers are collapsed dropdowns. Needs Debian's ``/usr/bin/chromium`` and the
``playwright`` package (which downloads no browser).
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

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


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    student = ROOT / "_build" / "student" / CHAPTER
    if not student.exists():
        pytest.fail("no student edition: run `make student` first")
    settings = tmp_path_factory.mktemp("lab-settings")
    for name, value in SETTINGS.items():
        (settings / name).parent.mkdir(parents=True, exist_ok=True)
        (settings / name).write_text(json.dumps(value))
    port = _free_port()
    # a workspace of its own, so that no notebook opened before (by a user or the other test)
    # is restored into the page beside the one under test
    env = os.environ | {"JUPYTERLAB_SETTINGS_DIR": str(settings),
                        "JUPYTERLAB_WORKSPACES_DIR": str(tmp_path_factory.mktemp("workspaces")),
                        "JUPYTER_RUNTIME_DIR": str(tmp_path_factory.mktemp("runtime"))}
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip=127.0.0.1",
         f"--port={port}", "--IdentityProvider.token=", "--ServerApp.password=",
         f"--ServerApp.root_dir={ROOT}", "--LabApp.news_url=", "--ServerApp.open_browser=False"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}/"
    for _ in range(120):
        try:
            urllib.request.urlopen(base + "api", timeout=1)
            break
        except OSError:
            time.sleep(0.5)
    else:
        server.kill()
        pytest.fail("JupyterLab did not start")
    yield base
    server.terminate()
    server.wait(timeout=30)


def _open(browser, base: str, path: str) -> dict:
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
        page.wait_for_selector(".jp-MarkdownCell aside.myst-admonition", timeout=90_000,
                               state="attached")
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
    rendered = _open(browser, lab, f"notebooks/{CHAPTER}")
    answers = [is_open for summary, is_open in rendered["dropdowns"] if summary == "Model answer"]
    assert answers and not any(answers), rendered["dropdowns"]
    assert "Question" in rendered["admonitions"] and rendered["raw"] == 0
