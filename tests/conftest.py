"""Shared test settings and fixtures.

The course's networks are tiny, so torch runs them on one thread (faster than several, and
unaffected by other work on the machine). The browser tests share one headless Chromium: Debian's
``/usr/bin/chromium`` (``SBR_CHROMIUM`` to point elsewhere), driven by playwright, which downloads
no browser of its own.
"""

import os
from pathlib import Path

import pytest
import torch

torch.set_num_threads(1)

CHROMIUM = os.environ.get("SBR_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]


@pytest.fixture(scope="session")
def browser():
    playwright = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.fail(f"no Chromium at {CHROMIUM}: apt-get install chromium")
    with playwright.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


# --- Until the Chapter 6 port lands ------------------------------------------------------------
# tests/test_discretisers.py comes unchanged from the ch6 branch (Chapter 7 uses its Grid); its
# last test loads the shipped ball-chase tables through load_policy(name, greedy=...), which the
# Chapter 6 port registers in sbrlib.shipped. Skipped here, with that reason, until then.
_NEEDS_CHAPTER_6 = "tests/test_discretisers.py::test_shipped_tables_catch_the_ball"


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.nodeid.startswith(_NEEDS_CHAPTER_6):
            item.add_marker(pytest.mark.skip(
                reason="needs Chapter 6's shipped ball-chase tables (the Chapter 6 port)"))
