"""Shared test settings and fixtures.

The course's networks are tiny, so torch runs them on one thread (faster than several, and
unaffected by other work on the machine). The browser tests share one headless Chromium: Debian's
``/usr/bin/chromium`` (``SBR_CHROMIUM`` to point elsewhere), driven by playwright, which downloads
no browser of its own.

Checks run as in the book build, ``SBRLIB_CHECKS=strict``: one that does not pass raises. The
tests of what a student sees lift it.

Property-based tests (hypothesis) run the ``ci`` profile: few examples, the same ones every run,
no example database written. ``HYPOTHESIS_PROFILE=long`` (``benchmarks/bad_input.py``) runs many.
"""

import os
from pathlib import Path

import pytest
import torch
from hypothesis import HealthCheck, settings

from sbrlib.course.checks import STRICT, STRICT_VARIABLE

torch.set_num_threads(1)

settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=1000, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

CHROMIUM = os.environ.get("SBR_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]


@pytest.fixture(autouse=True)
def strict_checks(monkeypatch):
    monkeypatch.setenv(STRICT_VARIABLE, STRICT)


@pytest.fixture(scope="session")
def browser():
    playwright = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.fail(f"no Chromium at {CHROMIUM}: apt-get install chromium")
    with playwright.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()
