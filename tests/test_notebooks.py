"""Notebook hygiene: stored without outputs, all in the book's table of contents, valid."""

from pathlib import Path

import nbformat
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def _toc_files():
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    return [toc["root"]] + [entry["file"] for entry in toc["chapters"]]


def test_there_are_notebooks():
    assert NOTEBOOKS, "notebooks/ holds no notebooks"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_stored_with_outputs_cleared(path):
    notebook = nbformat.read(path, as_version=4)
    nbformat.validate(notebook)
    dirty = [i for i, cell in enumerate(notebook.cells)
             if cell.cell_type == "code" and (cell.outputs or cell.execution_count)]
    assert not dirty, f"{path.name}: cells {dirty} have outputs; clear them before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_uses_the_plain_python3_kernel(path):
    assert nbformat.read(path, as_version=4).metadata.kernelspec.name == "python3"


def test_toc_lists_every_notebook_and_only_existing_files():
    listed = _toc_files()
    for entry in listed:
        assert any((ROOT / f"{entry}{ext}").exists() for ext in (".md", ".ipynb")), entry
    assert sorted(f"notebooks/{p.stem}" for p in NOTEBOOKS) == sorted(
        e for e in listed if e.startswith("notebooks/"))


def test_chapter_1_slider_redraws_the_tables():
    """Moving the gamma slider replaces the run table's g_t row: g_0 = -1.996 at gamma = 0.5
    (nine steps of -1: -(1 - 0.5**9) / 0.5) instead of -6.126 at gamma = 0.9."""
    import json

    from nbclient import NotebookClient

    path = ROOT / "notebooks" / "01_discounted_rewards.ipynb"
    notebook = nbformat.read(path, as_version=4)
    notebook.cells.append(nbformat.v4.new_code_cell("gamma_slider.value = 0.5"))
    NotebookClient(notebook, timeout=120, kernel_name="python3", store_widget_state=True,
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    widget_state = json.dumps(notebook.metadata["widgets"])
    assert "-1.996" in widget_state and "-6.126" not in widget_state
