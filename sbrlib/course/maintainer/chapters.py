"""The course's chapters, in order, as the book's table of contents lists them: the tests, grading
and the benchmarks take them from here (a test checks that the contents list every notebook of
``notebooks/`` and no other file). Needs the repository, where the book lives."""

from __future__ import annotations

from pathlib import Path

import yaml

#: the book's table of contents, in the repository
TOC = Path(__file__).resolve().parents[3] / "book" / "_toc.yml"


def chapter_notebooks(toc: Path = TOC) -> list[Path]:
    """The chapters' notebooks, in the order of the table of contents ``toc``."""
    entries = yaml.safe_load(toc.read_text(encoding="utf-8"))["chapters"]
    return [toc.parents[1] / f"{entry['file']}.ipynb" for entry in entries
            if entry["file"].startswith("notebooks/")]
