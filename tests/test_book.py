"""The book's configuration: a strict build fails when a notebook cell fails or the toc is broken.

Builds a one-page book with the course's own _config.yml (about 10 s): the guarantee behind
"make book fails if any notebook cell fails".
"""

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
    return subprocess.run(
        [str(JUPYTER_BOOK), "build", ".", "--toc", "book/_toc.yml", "--config",
         "book/_config.yml", "--all", "-W", "--keep-going"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300)


def test_a_failing_cell_fails_the_strict_build(tmp_path):
    (tmp_path / "notebooks").mkdir()
    notebook = new_notebook(
        cells=[new_markdown_cell("# Broken"), new_code_cell("raise RuntimeError('boom')")],
        metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}})
    nbformat.write(notebook, tmp_path / "notebooks" / "broken.ipynb")
    result = _build(tmp_path, "notebooks/broken")
    assert result.returncode != 0
    assert "Executing notebook failed" in result.stdout + result.stderr


def test_a_toc_entry_without_a_file_fails_the_strict_build(tmp_path):
    result = _build(tmp_path, "notebooks/missing")
    assert result.returncode != 0
