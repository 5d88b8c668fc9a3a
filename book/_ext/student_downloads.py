"""The site's downloads are the student edition, never the solutions, and the course bundle.

sphinx-book-theme's download button (".ipynb") links to ``_sources/<page>.ipynb``, the copy of the
source notebook Sphinx makes: the solution edition. When the build has finished this extension
overwrites each of those copies with the student edition
(``sbrlib.course.instructor.student_edition``: solution cells stubbed, model answers removed,
outputs cleared), refusing to finish if an edition still holds a solution.

It then writes the course bundle, :data:`BUNDLE_NAME` at the site's root, one folder
``learning-to-balance/`` holding:

- ``edition/``: the student edition of every chapter;
- the ``sbrlib`` wheel, built from this repository (from a copy of its ``pyproject.toml``,
  ``README.md`` and ``sbrlib/``, so the build leaves nothing in the repository);
- ``requirements.txt``: that wheel with its ``lab`` extra, and torch at the course's tested pin
  (the ``torch==`` line of the repository's ``requirements.txt``);
- ``README.md``: ``book/bundle/README.md``, whose two commands set up a virtual environment and
  open JupyterLab on the student's workspace.

The page "Run it yourself" (``book/run.md``) offers the bundle through the role
``{course-bundle}`text```, a link to the zip relative to the page (so it works offline and from
``file://``), and every page's download menu links to that page.
"""

from __future__ import annotations

import io
import posixpath
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import nbformat
from docutils import nodes
from sphinx.errors import ExtensionError

BUNDLE_NAME = "learning-to-balance.zip"
FOLDER = "learning-to-balance"  # the one folder inside the zip
RUN_PAGE = "book/run"  # the page that offers the bundle


def course_bundle_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    env = inliner.document.settings.env
    target = posixpath.join(*([".."] * env.docname.count("/")), BUNDLE_NAME)
    node = nodes.reference(rawtext, text, refuri=target, classes=["course-bundle"])
    return [node], []


def add_run_it_yourself(app, pagename, templatename, context, doctree) -> None:
    """Add "Run it yourself" to the page's download menu (sphinx-book-theme's, which the theme
    fills at priority 501)."""
    for button in context.get("header_buttons", []):
        if button.get("label") == "download-buttons":
            button["buttons"].insert(0, {
                "type": "link", "url": context["pathto"](RUN_PAGE), "text": "Run it yourself",
                "icon": "fas fa-laptop-code", "label": "run-it-yourself-button",
                "tooltip": "The course on your computer: the bundle and its two commands"})


def _student_edition(path: Path, cited: dict) -> bytes:
    from sbrlib.course.instructor.student_edition import edition_of

    try:
        return nbformat.writes(edition_of(path, cited)).encode()
    except ValueError as error:
        raise ExtensionError(f"student edition of {error}") from None


def build_wheel(root: Path, out: Path) -> Path:
    """The sbrlib wheel of the repository at ``root``, written into ``out``; returns its path."""
    with tempfile.TemporaryDirectory() as scratch:
        copy = Path(scratch) / "sbrlib-source"
        copy.mkdir()
        for name in ("pyproject.toml", "README.md"):
            shutil.copy(root / name, copy / name)
        shutil.copytree(root / "sbrlib", copy / "sbrlib",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        result = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
             "--no-build-isolation", "--wheel-dir", str(out), str(copy)],
            capture_output=True, text=True)
        if result.returncode:
            raise ExtensionError(f"building the sbrlib wheel failed:\n{result.stderr}")
    return next(out.glob("sbrlib-*.whl"))


def _requirements(root: Path, wheel: Path) -> str:
    torch = next(line.split("#")[0].strip() for line in
                 (root / "requirements.txt").read_text().splitlines()
                 if line.startswith("torch=="))
    return ("# sbrlib and what the chapters need in JupyterLab (its lab extra); torch as the\n"
            "# course tests it. Paths are relative to this folder: install from here.\n"
            f"./{wheel.name}[lab]\n{torch}\n")


def write_student_downloads(app, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    from sbrlib.course.instructor.student_edition import citations

    root, outdir = Path(app.srcdir), Path(app.outdir)
    cited = {}
    for bibliography in app.config.bibtex_bibfiles:
        cited |= citations(root / bibliography)
    buffer = io.BytesIO()
    with tempfile.TemporaryDirectory() as scratch, \
            zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for docname in sorted(app.env.found_docs):
            source = Path(app.env.doc2path(docname))
            if source.suffix != ".ipynb":
                continue
            edition = _student_edition(source, cited)
            copy = outdir / "_sources" / f"{docname}.ipynb"  # html_sourcelink_suffix is ""
            if copy.exists():
                copy.write_bytes(edition)
            archive.writestr(f"{FOLDER}/edition/{source.name}", edition)
        wheel = build_wheel(root, Path(scratch))
        archive.write(wheel, f"{FOLDER}/{wheel.name}")
        archive.writestr(f"{FOLDER}/requirements.txt", _requirements(root, wheel))
        archive.write(root / "book" / "bundle" / "README.md", f"{FOLDER}/README.md")
    (outdir / BUNDLE_NAME).write_bytes(buffer.getvalue())


def setup(app):
    app.add_role("course-bundle", course_bundle_role)
    app.connect("html-page-context", add_run_it_yourself, priority=502)
    app.connect("build-finished", write_student_downloads)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
