"""``jupyter-book build`` with the documents read, and so the notebooks executed, by as many
processes at once as the machine has cores.

Jupyter Book 1's command line has no ``-j``, while Sphinx, which it drives, reads documents in
parallel when every extension declares that it may. This runs the same command line (the
arguments are ``jupyter-book build``'s) with ``jobs`` set to ``JOBS`` (environment variable,
default the number of cores). Sphinx would cut the documents into one batch a process, in name
order, and one process would run most of the chapters one after another; here every document is
a batch of its own, the chapters first and the last chapter (which train the longest) first among
them, so that a process that finishes one takes the next. Every notebook is still executed once,
in full.
"""

import functools
import os
import sys

import jupyter_book.sphinx
import sphinx.builders
from jupyter_book.cli.main import main

JOBS = int(os.environ.get("JOBS", os.cpu_count() or 1))


def one_document_a_batch(docnames, nproc, maxbatch=10):
    """Sphinx's ``make_chunks``, a document a batch: the chapter notebooks first, from the
    last."""
    chapters = sorted((d for d in docnames if d.startswith("notebooks/")), reverse=True)
    return [[docname] for docname in chapters + [d for d in docnames if d not in chapters]]


if __name__ == "__main__":
    # jupyter_book.cli.main.build imports build_sphinx from jupyter_book.sphinx when it runs
    jupyter_book.sphinx.build_sphinx = functools.partial(jupyter_book.sphinx.build_sphinx,
                                                         jobs=JOBS)
    sphinx.builders.make_chunks = one_document_a_batch  # as sphinx.builders imported it
    sys.exit(main(["build", *sys.argv[1:]]))
