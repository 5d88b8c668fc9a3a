"""Running one submitted notebook, then asking its kernel for the exercises' answers.

:func:`run` executes a notebook, outputs cleared, every cell (none skipped by a tag; a failing
cell does not stop the rest) in a fresh kernel, all within a time limit (a cell running then is
interrupted, and no later cell of the notebook starts), then runs one more cell of grading's own,
the *probe* (:func:`sbrlib.course.instructor.grading.probe.probe_source`), which calls the
exercises' functions on grading's hidden cases and gives back their answers as data. It reports::

    {"outcome": "ran" | "timed out after N s" | "kernel died (HOW) in code cell N",
     "errors": [[code cell number, "Name: message"], ...],
     "answers": {exercise: [answer, ...]} or None, "probe": why there are no answers, or ""}

In a class's grading this runs inside the sandbox, as ``python -m
sbrlib.course.instructor.grading.runner``: the plan (``{"notebook": ..., "probe": ..., "time_limit":
..., "probe_seconds": ...}``) on its standard input, the report on its standard output. Nothing it
reports is taken on trust: grading judges the answers in its own process.
"""

from __future__ import annotations

import ast
import json
import os
import secrets
import sys
import time
from pathlib import Path

#: the longest text of a cell's error a report keeps, in characters
MAX_ERROR = 300


def _cleared(nb):
    """A copy of ``nb`` (a notebook node or its dict) with no outputs and no execution counts."""
    import nbformat

    nb = nbformat.from_dict(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return nb


def run(nb, probe: str, time_limit: float, probe_seconds: float, cwd: Path) -> dict:
    """Execute ``nb`` in ``cwd`` within ``time_limit`` seconds, then the cell ``probe`` within
    ``probe_seconds``; the report described in the module's docstring."""
    from nbformat.v4 import new_code_cell

    from sbrlib.course.maintainer.execution import KernelDied, execute

    nb = _cleared(nb)
    probe_cell = new_code_cell(probe)
    nb.cells.append(probe_cell)
    deadline = time.monotonic() + time_limit
    probe_started = []

    def before_each_cell(cell, cell_index):  # nbclient's on_cell_start hook
        if cell is probe_cell:
            probe_started.append(time.monotonic())
        elif time.monotonic() >= deadline:
            cell.source = ""  # nbclient skips an empty cell

    def time_left(cell) -> float:
        return probe_seconds if cell is probe_cell else max(0.1, deadline - time.monotonic())

    outcome = "ran"
    try:
        execute(nb, cwd=str(cwd), name="the submission", kernel_name="python3",
                allow_errors=True, timeout_func=time_left, on_cell_start=before_each_cell,
                interrupt_on_timeout=True,  # then goes on, with this as the cell's reply
                error_on_timeout={"ename": "TimeoutError", "evalue": "out of time"},
                skip_cells_with_tag=f"never-{secrets.token_hex(16)}")  # no cell is skipped
    except KernelDied as died:
        outcome = f"kernel died ({died.ended}) in code cell {died.cell}"
    if outcome == "ran" and (not probe_started or probe_started[0] >= deadline):
        outcome = f"timed out after {time_limit:g} s"
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    errors = [[number, f"{output.get('ename')}: {output.get('evalue')}"[:MAX_ERROR]]
              for number, cell in enumerate(code[:-1], start=1)
              for output in cell.get("outputs", []) if output.get("output_type") == "error"]
    answers, why = _answers(probe_cell, outcome)
    return {"outcome": outcome, "errors": errors, "answers": answers, "probe": why}


def _answers(probe_cell, outcome: str) -> tuple[dict | None, str]:
    """The answers the probe cell gave back, or None and why there are none."""
    if outcome.startswith("kernel died"):
        return None, "the kernel died before the exercises were called"
    for output in probe_cell.get("outputs", []):
        if output.get("output_type") == "error":
            return None, f"{output.get('ename')}: {output.get('evalue')}"[:MAX_ERROR]
        if output.get("output_type") == "execute_result":
            try:
                return json.loads(ast.literal_eval(output["data"]["text/plain"])), ""
            except (KeyError, ValueError, SyntaxError, TypeError, MemoryError):
                return None, "the answers could not be read"
    return None, "the exercises' calls gave nothing back (out of time?)"


def main() -> None:
    """Read the plan from standard input, run it in :data:`WORK`, write the report to standard
    output (which nothing else of this process or its kernel writes to)."""
    from sbrlib.course.instructor.grading.sandbox import WORK

    # nbformat's validator imports jsonschema, which imports rfc3987_syntax (for IRI formats no
    # notebook has) if it is installed; it builds a grammar at import, 2.5 s of every run here
    sys.modules.setdefault("rfc3987_syntax", None)

    report_to = os.fdopen(os.dup(sys.stdout.fileno()), "w")  # not inherited by the kernel
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    plan = json.load(sys.stdin)
    WORK.mkdir(mode=0o700, exist_ok=True)
    report = run(plan["notebook"], plan["probe"], float(plan["time_limit"]),
                 float(plan["probe_seconds"]), WORK)
    report_to.write(json.dumps(report))
    report_to.close()


if __name__ == "__main__":
    main()
