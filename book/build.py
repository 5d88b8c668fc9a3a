"""``jupyter-book build`` with the documents read, and so the notebooks executed, by several
processes at once.

Jupyter Book 1's command line has no ``-j``, while Sphinx, which it drives, reads documents in
parallel when every extension declares that it may. This runs the same command line (the
arguments are ``jupyter-book build``'s) with ``jobs`` set to one process per document, at most
``JOBS`` (environment variable, default 8): on two cores the chapters' kernels share them, and the
build takes about as long as its longest chapter or half the sum of all, whichever is more,
instead of the sum. Every notebook is still executed once, in full.
"""

import functools
import os
import sys

import jupyter_book.sphinx
from jupyter_book.cli.main import main

JOBS = int(os.environ.get("JOBS", "8"))

if __name__ == "__main__":
    # jupyter_book.cli.main.build imports build_sphinx from jupyter_book.sphinx when it runs
    jupyter_book.sphinx.build_sphinx = functools.partial(jupyter_book.sphinx.build_sphinx,
                                                         jobs=JOBS)
    sys.exit(main(["build", *sys.argv[1:]]))
