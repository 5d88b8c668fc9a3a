"""The book executes its notebooks through :func:`sbrlib.course.maintainer.execution.execute`, so
that a kernel that dies fails the build with a report: the code cell it was running, how the process
ended and the kernel's last output, in a warning on the chapter (whose path the warning names).

myst-nb runs each notebook with jupyter-cache's ``single_nb_execution`` (in the execution modes
``force``, which the book uses, ``auto`` and ``cache``; not ``inline``), which calls
``nbclient.execute`` and turns a failing cell (``CellExecutionError``) into that warning, which
``-W`` makes fatal and ``show_tb`` (in ``_config.yml``) prints in full. A dead kernel's
``DeadKernelError`` escapes it, and Sphinx stops with a bare "Kernel died"; sbrlib's ``execute``
raises ``KernelDied``, a ``CellExecutionError``, instead.

The book is the solution edition: its kernels run with ``SBRLIB_CHECKS=strict``, so an exercise's
check that does not pass raises, and fails the build, where a student's would only report.
"""

from __future__ import annotations

import os

import jupyter_cache.executors.utils

from sbrlib.course.maintainer.execution import execute
from sbrlib.course.student import checks


def setup(app):
    # the name single_nb_execution calls (jupyter-cache imports nbclient.execute as executenb)
    jupyter_cache.executors.utils.executenb = execute
    os.environ[checks.STRICT_VARIABLE] = checks.STRICT  # the kernels inherit it
    return {"parallel_read_safe": True, "parallel_write_safe": True}
