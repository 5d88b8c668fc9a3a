"""The chapters come from the book's table of contents, in its order, and they are the notebooks
of notebooks/, every one of them."""

from pathlib import Path

from sbrlib.course.maintainer.chapters import chapter_notebooks

ROOT = Path(__file__).resolve().parents[3]


def test_the_chapters_are_the_notebooks_the_contents_list_in_their_order(tmp_path):
    chapters = chapter_notebooks()
    assert chapters == sorted((ROOT / "notebooks").glob("*.ipynb"))  # named in reading order
    assert all(path.is_file() for path in chapters)
    (tmp_path / "book").mkdir()
    (tmp_path / "book" / "_toc.yml").write_text(
        "format: jb-book\nroot: book/intro\nchapters:\n  - file: notebooks/02_b\n"
        "  - file: book/page\n  - file: notebooks/01_a\n")
    assert chapter_notebooks(tmp_path / "book" / "_toc.yml") == [
        tmp_path / "notebooks" / "02_b.ipynb", tmp_path / "notebooks" / "01_a.ipynb"]
