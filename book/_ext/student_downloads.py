"""The site's downloads are the student edition, never the solutions.

sphinx-book-theme's download button (".ipynb") links to ``_sources/<page>.ipynb``, the copy of the
source notebook Sphinx makes: the solution edition. When the build has finished this extension
overwrites each of those copies with the student edition (``sbrlib.course.student_edition``:
solution cells stubbed, model answers removed, outputs cleared), refusing to finish if an edition
still holds a solution, and writes every student notebook into one zip at the site's root.

The role ``{student-notebooks}`text``` links to that zip from any page (the intro does), with a
path relative to the page, so the link works offline and from ``file://`` too.
"""

from __future__ import annotations

import io
import posixpath
import zipfile
from pathlib import Path

import nbformat
from docutils import nodes
from sphinx.errors import ExtensionError

ZIP_NAME = "learning-to-balance-student-notebooks.zip"


def student_notebooks_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    env = inliner.document.settings.env
    depth = env.docname.count("/")
    target = posixpath.join(*([".."] * depth), env.config.student_zip_name) if depth \
        else env.config.student_zip_name
    node = nodes.reference(rawtext, text, refuri=target, classes=["student-notebooks"])
    return [node], []


def _student_edition(path: Path, cited: dict) -> bytes:
    from sbrlib.course.student_edition import make_student_notebook, problems

    original = nbformat.read(path, as_version=4)
    student = make_student_notebook(original, chapter=path.stem, cited=cited)
    issues = problems(original, student)
    if issues:
        raise ExtensionError(f"student edition of {path.name}: {'; '.join(issues)}")
    return nbformat.writes(student).encode()


def write_student_downloads(app, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    from sbrlib.course.student_edition import citations

    outdir = Path(app.outdir)
    cited = {}
    for bibliography in app.config.bibtex_bibfiles:
        cited |= citations(Path(app.srcdir) / bibliography)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for docname in sorted(app.env.found_docs):
            source = Path(app.env.doc2path(docname))
            if source.suffix != ".ipynb":
                continue
            edition = _student_edition(source, cited)
            copy = outdir / "_sources" / f"{docname}.ipynb"  # html_sourcelink_suffix is ""
            if copy.exists():
                copy.write_bytes(edition)
            archive.writestr(f"learning-to-balance/{source.name}", edition)
    (outdir / app.config.student_zip_name).write_bytes(buffer.getvalue())


def setup(app):
    app.add_config_value("student_zip_name", ZIP_NAME, "html")
    app.add_role("student-notebooks", student_notebooks_role)
    app.connect("build-finished", write_student_downloads)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
