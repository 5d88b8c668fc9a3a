"""On the site, an image that a cell shows as HTML is a file of its own, with its alt text.

``sbrlib.show_gif`` displays a GIF as HTML, one ``<img>`` whose source is the GIF as a data URI,
because JupyterLab draws an ``image/gif`` output without alt text and an HTML one with it. Left in
a page, the GIF would weigh a third more than its file and load with the page's text. This
transform, applied to each page as it is read, turns every raw HTML output that is exactly one
such ``<img>`` into an image node with the same alt text, its file written beside myst-nb's own
output files and named, as theirs are, by the hash of its bytes; Sphinx then copies it to
``_images`` like a plot. Any other HTML output is left as it is.

The same goes for the images inside widgets: a precomputed slider
(``sbrlib.course.student.widgets``) holds one HTML output per position, each image a data URI,
all of them in the page's embedded widget state (Chapter 2's 41 frames were 2.1 MB of its
HTML). In that state each such ``<img>`` gets a file of its own in the site's ``_images``, its
``src`` the file's URL from the page, and ``loading="lazy"``: a position's image loads when the
slider first shows it. The notebook itself keeps its data URIs (JupyterLab has no site to load
files from).
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import json
import mimetypes
import os
import re
from html.parser import HTMLParser
from pathlib import Path

from docutils import nodes
from sphinx.transforms import SphinxTransform

DATA_URI = re.compile(r"data:(image/(?:gif|png|jpeg));base64,([A-Za-z0-9+/=\s]+)")
#: an ``<img`` tag's ``src`` attribute holding a data URI, in HTML that a widget shows
IMG_DATA_SRC = re.compile(r'(<img\b[^>]*?)\bsrc="(data:image/[^"]+)"')
#: where myst-nb keeps a page's embedded widget state (sphinx_.NbMetadataCollector's js files)
WIDGET_STATE_KEY = "ipywidgets_state"


def _decoded(uri: str) -> tuple[bytes, str] | None:
    """The bytes and file extension of an image data URI, or None if it is not one."""
    match = DATA_URI.fullmatch(uri)
    if not match:
        return None
    try:
        data = base64.b64decode(match[2], validate=False)
    except binascii.Error:
        return None
    return data, mimetypes.guess_extension(match[1])


def _written(folder: Path, data: bytes, extension: str) -> Path:
    """The file of ``data`` in ``folder``, named by the SHA-256 of its bytes (written once)."""
    path = folder / (hashlib.sha256(data).hexdigest() + extension)
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    return path


class _LoneImage(HTMLParser):
    """Reads an HTML fragment; ``attributes`` are those of its only tag if that is an ``<img>``
    and nothing but white space surrounds it, else None."""

    def __init__(self, fragment: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict[str, str]]] = []
        self.text = ""
        self.feed(fragment)
        self.close()
        lone = len(self.tags) == 1 and self.tags[0][0] == "img" and not self.text.strip()
        self.attributes = self.tags[0][1] if lone else None

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, {name: value or "" for name, value in attrs}))

    def handle_data(self, data):
        self.text += data


class ImageFiles(SphinxTransform):
    default_priority = 500  # after parsing (myst-nb renders the outputs there), before reading ends

    def apply(self, **kwargs) -> None:
        folder = Path(self.env.mystnb_config.output_folder)  # where myst-nb writes its files
        for raw in list(self.document.findall(nodes.raw)):
            if "html" not in raw.get("format", "").split():
                continue
            if "data:image/" not in raw.astext():  # a table, a widget: nothing to parse
                continue
            attributes = _LoneImage(raw.astext()).attributes or {}
            image = _decoded(attributes.get("src", ""))
            if not image or not attributes.get("alt", "").strip():
                continue
            path = _written(folder, *image)
            uri = "/" + os.path.relpath(path.resolve(), self.app.srcdir)  # from the source folder
            # as a plot's image: not replace_self, which would give it the raw output's classes
            raw.parent.replace(raw, nodes.image(uri=uri, alt=attributes["alt"]))
        self._widget_images_to_files()

    def _widget_images_to_files(self) -> None:
        from myst_nb.core.render import sanitize_script_content
        from myst_nb.sphinx_ import NbMetadataCollector

        scripts = NbMetadataCollector.get_js_files(self.env, self.env.docname)
        if WIDGET_STATE_KEY not in scripts or not hasattr(self.app.builder, "imagedir"):
            return
        _, attributes = scripts[WIDGET_STATE_KEY]
        # the JSON myst-nb writes inside a <script>, "</script>" escaped as "<\\/script>", which
        # JSON reads back as it was
        state = json.loads(attributes["body"])
        images = Path(self.app.outdir) / self.app.builder.imagedir
        to_site = "../" * self.env.docname.count("/")  # the page's way back to the site's root

        def to_file(match: re.Match) -> str:
            image = _decoded(match[2])
            if not image:
                return match[0]
            name = _written(images, *image).name
            return f'{match[1]}src="{to_site}{self.app.builder.imagedir}/{name}" loading="lazy"'

        for model in state.get("state", {}).values():
            value = model.get("state", {}).get("value")
            if isinstance(value, str) and "data:image/" in value:
                model["state"]["value"] = IMG_DATA_SRC.sub(to_file, value)
        attributes["body"] = sanitize_script_content(json.dumps(state))  # as myst-nb wrote it


def setup(app):
    app.add_transform(ImageFiles)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
