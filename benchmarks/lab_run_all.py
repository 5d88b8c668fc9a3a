"""Run All in JupyterLab, as a student meets each chapter: the untouched student edition copied
into a new workspace (``sbrlib.course.instructor.workspace``), JupyterLab started on it with the
workspace's settings, as ``make lab`` does, and each chapter opened in headless Chromium (Debian's
``/usr/bin/chromium``, driven by playwright) and run with Run All. Prints, per chapter, the seconds
from Run All until every code cell has run and the kernel is idle, the cells that show an error and
the checks that said "not written yet"; each chapter's kernel is shut down before the next opens.

    .venv/bin/python benchmarks/lab_run_all.py [NOTEBOOK ...]   (default: every chapter)
"""

import json
import sys
import tempfile
import time
from pathlib import Path

from sbrlib.course.instructor.student_edition import write_student_edition
from sbrlib.course.instructor.workspace import (
    CONFIG_DIR,
    SETTINGS_DIR,
    serve_lab,
    update_workspace,
)
from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student.checks import NOT_WRITTEN, shown_result

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
LIMIT = 600  # seconds a chapter may take before the benchmark gives up on it
# every cell rendered (JupyterLab windows long notebooks otherwise)
WINDOWING = {"@jupyterlab/notebook-extension/tracker.jupyterlab-settings":
             {"windowingMode": "none"}}
PANEL = "window.jupyterapp.shell.currentWidget"
DONE = (f"() => {{ const p = {PANEL}; const cells = [...p.content.model.cells]; return "
        "cells.every(c => c.type !== 'code' || c.executionCount) && "
        "p.sessionContext.session.kernel.status === 'idle'; }")
OUTPUTS = (f"() => [...{PANEL}.content.model.cells].filter(c => c.type === 'code')"
           ".map(c => c.outputs.toJSON())")


def run_all(browser, base: str, notebook: str) -> tuple[float, int, int]:
    """Seconds of Run All on ``notebook``, its cells with an error, its not-written lines."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    try:
        page.goto(f"{base}lab/tree/{notebook}?reset", wait_until="load")
        page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
        page.wait_for_function("() => window.jupyterapp?.shell?.currentWidget?.sessionContext"
                               "?.session?.kernel?.status === 'idle'", timeout=120_000)
        started = time.perf_counter()
        page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        page.wait_for_function(DONE, timeout=LIMIT * 1000, polling=200)
        seconds = time.perf_counter() - started
        outputs = page.evaluate(OUTPUTS)
        page.evaluate("() => window.jupyterapp.serviceManager.sessions.shutdownAll()")
    finally:
        page.close()
    errors = sum(any(o["output_type"] == "error" for o in cell) for cell in outputs)
    unwritten = sum(getattr(shown_result(o), "result", None) == NOT_WRITTEN
                    for cell in outputs for o in cell)
    return seconds, errors, unwritten


def main() -> None:
    from playwright.sync_api import sync_playwright

    names = sys.argv[1:] or [path.name for path in chapter_notebooks()]
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        write_student_edition(ROOT / "notebooks", scratch / "edition")
        update_workspace(scratch / "edition", scratch / "workspace")
        for name, value in WINDOWING.items():
            path = scratch / "workspace" / SETTINGS_DIR / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(value))
        (scratch / "runtime").mkdir()
        workspace = scratch / "workspace"
        base, server = serve_lab(workspace, workspace / CONFIG_DIR, scratch / "runtime")
        try:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=CHROMIUM,
                                            args=["--headless", "--no-sandbox", "--disable-gpu"])
                for name in names:
                    seconds, errors, unwritten = run_all(browser, base, name)
                    print(f"{Path(name).stem:<28} Run All {seconds:6.1f} s; cells with an error: "
                          f"{errors}, checks not written yet: {unwritten}", flush=True)
                browser.close()
        finally:
            server.terminate()
            server.wait(timeout=30)


if __name__ == "__main__":
    main()
