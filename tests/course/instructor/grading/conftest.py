"""The grading tests' sandbox: a test that needs it asks for the ``sandbox`` fixture. Without
root, bubblewrap, setpriv or a cgroup it skips, unless ``SBRLIB_SANDBOX`` is ``required`` (as in
CI), where it fails."""

from __future__ import annotations

import os

import pytest

from sbrlib.course.instructor.grading.sandbox import require_sandbox


@pytest.fixture(scope="session")
def sandbox():
    try:
        require_sandbox()
    except SystemExit as missing:
        if os.environ.get("SBRLIB_SANDBOX") == "required":
            pytest.fail(str(missing), pytrace=False)
        pytest.skip(str(missing))
