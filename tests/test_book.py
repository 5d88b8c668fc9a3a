"""The book's configuration: a strict build fails when a notebook cell fails or the toc is broken.

Builds a one-page book with the course's own _config.yml (about 10 s): the guarantee behind
"make book fails if any notebook cell fails".
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

ROOT = Path(__file__).resolve().parents[1]
JUPYTER_BOOK = Path(sys.executable).with_name("jupyter-book")


def _build(tmp_path, chapter: str) -> subprocess.CompletedProcess:
    shutil.copytree(ROOT / "book", tmp_path / "book")
    (tmp_path / "book" / "_toc.yml").write_text(
        f"format: jb-book\nroot: book/intro\nchapters:\n  - file: {chapter}\n")
    # without pytest's PYTEST_CURRENT_TEST, whose presence changes how ipykernel treats output,
    # and without the tests' SBRLIB_CHECKS: the build sets that itself
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("PYTEST_CURRENT_TEST", "SBRLIB_CHECKS")}
    result = subprocess.run(
        [str(JUPYTER_BOOK), "build", ".", "--toc", "book/_toc.yml", "--config",
         "book/_config.yml", "--all", "-W", "--keep-going"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300, env=environment)
    result.output = re.sub(r"\x1b\[[0-9;]*m", "", result.stdout + result.stderr)  # no colours
    return result


def _notebook(tmp_path, name: str, *sources: str) -> str:
    """A notebook of a title and these code cells in tmp_path/notebooks; its toc entry."""
    (tmp_path / "notebooks").mkdir()
    notebook = new_notebook(
        cells=[new_markdown_cell(f"# {name}"), *map(new_code_cell, sources)],
        metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}})
    nbformat.write(notebook, tmp_path / "notebooks" / f"{name}.ipynb")
    return f"notebooks/{name}"


def test_a_failing_cell_fails_the_strict_build(tmp_path):
    result = _build(tmp_path, _notebook(tmp_path, "broken", "raise RuntimeError('boom')"))
    assert result.returncode != 0
    output = result.output
    assert "Executing notebook failed" in output
    assert "RuntimeError: boom" in output  # the traceback, shown in full


def test_a_check_that_does_not_pass_fails_the_strict_build(tmp_path):
    # where a student's Run All would show the ✗ and go on
    wrong = "def run_returns(rewards, gamma):\n    return list(rewards)"
    result = _build(tmp_path, _notebook(tmp_path, "wrong",
                                        "from sbrlib.course.student import checks", wrong,
                                        'checks.check("run_returns", run_returns)'))
    assert result.returncode != 0
    assert "CheckFailed" in result.output and "Hint: work backwards" in result.output


def test_a_kernel_that_dies_fails_the_strict_build_with_a_report(tmp_path):
    # as Chipmunk aborted the kernel: a cell prints and works on; a C library writes its last
    # words to stderr and aborts the process
    dies = ("import os, time\nprint('still here', flush=True)\ntime.sleep(0.5)\n"
            "os.write(2, b'last words\\n')\nos.abort()")
    result = _build(tmp_path, _notebook(tmp_path, "dying", "x = 1", dies, "y = 2"))
    assert result.returncode != 0
    output = result.output
    warning = next(line for line in output.splitlines() if "Executing notebook failed" in line)
    assert "notebooks/dying.ipynb" in warning and "KernelDied" in warning
    report = output[output.index("the kernel died"):]
    assert report.startswith("the kernel died (killed by SIGABRT) while running code cell 2 of")
    assert "import os, time" in report  # the cell, as it begins
    last_output = report[report.index("the kernel's last output:"):]
    assert "still here" in last_output and "last words" in last_output


def test_a_toc_entry_without_a_file_fails_the_strict_build(tmp_path):
    result = _build(tmp_path, "notebooks/missing")
    assert result.returncode != 0
