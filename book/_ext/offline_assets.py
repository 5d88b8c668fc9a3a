"""The site's JavaScript served from the site itself (see ``book/assets.py``, which fetches it).

As a Sphinx extension (``sphinx: local_extensions: {offline_assets: _ext}``) it fails the build
when the fetched files are missing, drops the duplicate inline scripts Sphinx 7.4 writes
(``Identifier 'THEBE_JS_URL' has already been declared``), and warns, which fails a ``-W`` build,
when a page would still load a script or stylesheet from another host.

It also keeps what a page loads to what it shows: MathJax (1.2 MB with its fonts) only on a page
with maths (Sphinx counts the maths of a page's whole toctree, so the book's front page, whose
toctree is every chapter, would load it), and no Font Awesome script (1.45 MB), which only redraws
as SVG the icons that the theme's stylesheet already draws from its webfont: the template
``book/_templates/layout.html`` drops it with the ``without_script`` filter registered here.
"""

from __future__ import annotations

import json
import posixpath
import re
from pathlib import Path

from docutils import nodes

#: where ``book/assets.py`` puts the files, with its manifest
OFFLINE = Path(__file__).resolve().parents[1] / "_static" / "offline"
MANIFEST = OFFLINE / "MANIFEST.json"


def _check_present(app) -> None:
    from sphinx.errors import ConfigError

    required = json.loads(MANIFEST.read_text())["required"] if MANIFEST.exists() else []
    missing = [path for path in required if not (OFFLINE / path).exists()]
    if not MANIFEST.exists() or missing:
        what = ", ".join(missing) or MANIFEST.name
        raise ConfigError(f"the site's offline JavaScript is missing ({what} in {OFFLINE}): "
                          "run `make setup` (python book/assets.py)")


def _shows_maths(doctree) -> bool:
    """Whether the page's doctree holds a formula."""
    return doctree is not None and any(doctree.findall(
        lambda node: isinstance(node, nodes.math | nodes.math_block)))


def _page_assets(app, pagename, templatename, context, doctree) -> None:
    """Drop duplicate inline scripts and, from a page without maths, MathJax; warn about assets
    from another host."""
    from sphinx.util import logging

    scripts = context.get("script_files", [])
    seen, unique = set(), []
    for script in scripts:
        # Sphinx 7.4 keeps both _JavaScript(None, body=...) (from app.add_js_file after
        # Builder.init) and _JavaScript('', body=...) (re-added in prepare_writing); None != ''
        # (sphinx-doc/sphinx#13402, fixed in Sphinx 8.2). sphinx-thebe's `const THEBE_JS_URL`
        # declared twice is a SyntaxError on every page.
        key = (script.filename or "", script.priority, tuple(sorted(script.attributes.items())))
        if key not in seen:
            seen.add(key)
            unique.append(script)
    scripts[:] = unique
    if not _shows_maths(doctree):
        mathjax = posixpath.join("_static", app.config.mathjax_path)  # as add_js_file keeps it
        scripts[:] = [script for script in scripts if script.filename != mathjax
                      and not (script.attributes.get("body") or "").startswith("window.MathJax")
                      and script.attributes.get("body") != MATHJAX2_SHIM]
    remote = [a.filename for a in [*scripts, *context.get("css_files", [])]
              if a.filename and "://" in a.filename]
    if remote:
        logging.getLogger(__name__).warning(
            f"{pagename} loads from another host: {', '.join(remote)}", type="offline",
            subtype="remote")


# ipywidgets 8 typesets widget labels with MathJax 2's API (MathJax.Hub.Queue) whenever a
# window.MathJax exists; with MathJax 3 that throws "Cannot read properties of undefined (reading
# 'Queue')" for every label. Defer scripts (MathJax) have run by DOMContentLoaded; the widgets
# render at "load".
MATHJAX2_SHIM = """document.addEventListener("DOMContentLoaded", () => {
  const mj = window.MathJax;
  if (!mj || mj.Hub || !mj.startup) return;
  mj.Hub = {Queue: (command) => {
    const element = Array.isArray(command) ? command[2] : undefined;
    if (element) mj.startup.promise.then(() => mj.typesetPromise([element]));
  }};
});"""


def without_script(html: str, path: str) -> str:
    """``html`` less every ``<script>`` element whose ``src`` ends in ``path`` (with any query)."""
    pattern = rf'<script\b[^>]*\bsrc="[^"]*{re.escape(path)}(\?[^"]*)?"[^>]*>\s*</script>'
    return re.sub(pattern, "", html)


def _register_filters(app) -> None:
    if hasattr(app.builder, "templates"):  # the HTML builders
        app.builder.templates.environment.filters["without_script"] = without_script


def setup(app):
    app.connect("builder-inited", _check_present)
    app.connect("builder-inited", _register_filters)
    app.add_js_file(None, body=MATHJAX2_SHIM)
    app.connect("html-page-context", _page_assets, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
