"""Shared test settings and fixtures.

The course's networks are tiny, so torch runs them on one thread (faster than several, and
unaffected by other work on the machine). The browser tests share one headless Chromium: Debian's
``/usr/bin/chromium`` (``SBR_CHROMIUM`` to point elsewhere), driven by playwright, which downloads
no browser of its own.

Checks run as in the book build, ``SBRLIB_CHECKS=strict``: one that does not pass raises. The
tests of what a student sees lift it.

Property-based tests (hypothesis) run the ``ci`` profile: few examples, the same ones every run,
no example database written. ``HYPOTHESIS_PROFILE=long`` (``benchmarks/bad_input.py``) runs many.

``assert_same_steps`` compares two envs step by step: an observation wrapper against the env
option it stands for.
"""

import os
from pathlib import Path

import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, settings

from sbrlib.course.student.checks import STRICT, STRICT_VARIABLE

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


@pytest.fixture
def assert_same_steps():
    """A check that two envs answer alike: for seeds 0, 1 and 2, the same reset observation,
    then, for up to 200 steps of the actions 0, 1, ..., ``actions - 1`` in turn (until the
    episode ends), the same observation, reward, termination and truncation."""
    def check(first, second, actions: int) -> None:
        for seed in range(3):
            assert np.array_equal(first.reset(seed=seed)[0], second.reset(seed=seed)[0])
            for step in range(200):
                ours, theirs = first.step(step % actions), second.step(step % actions)
                assert np.array_equal(ours[0], theirs[0]) and ours[1:4] == theirs[1:4]
                if ours[2] or ours[3]:
                    break
    return check


@pytest.fixture
def help_description(capsys):
    """``help_description(main)``: the description a command's ``--help`` prints, its lines
    joined by single spaces."""
    def described(main) -> str:
        with pytest.raises(SystemExit):
            main(["--help"])
        return " ".join(capsys.readouterr().out.split("\n\n")[1].split())
    return described


@pytest.fixture(scope="session")
def browser():
    playwright = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.fail(f"no Chromium at {CHROMIUM}: apt-get install chromium")
    with playwright.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()
