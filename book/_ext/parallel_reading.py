"""Lets Sphinx read the book's documents, and so execute its notebooks, in parallel.

Sphinx reads in parallel (``book/build.py`` asks for it) only if every loaded extension declares
``parallel_read_safe``. Two that Jupyter Book loads declare nothing, which Sphinx takes as unsafe:
``sphinx_multitoc_numbering``, which renumbers sections after reading, in the main process, from
the merged environment, and ``sphinx_jupyterbook_latex``, whose transforms act only for LaTeX
builders. Neither keeps state from reading one document to the next, so this declares both safe,
just before Sphinx decides how to read.
"""

from __future__ import annotations

UNDECLARED_BUT_SAFE = ("sphinx_multitoc_numbering", "sphinx_jupyterbook_latex")


def _declare(app, env, docnames) -> None:
    for name in UNDECLARED_BUT_SAFE:
        extension = app.extensions.get(name)
        if extension is not None and extension.parallel_read_safe is None:
            extension.parallel_read_safe = True


def setup(app):
    app.connect("env-before-read-docs", _declare)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
