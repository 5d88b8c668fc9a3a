"""On the site, an image that a cell shows as HTML is a file of its own, with its alt text.

``sbrlib.show_gif`` displays a GIF as HTML, one ``<img>`` whose source is the GIF as a data URI,
because JupyterLab draws an ``image/gif`` output without alt text and an HTML one with it. Left in
a page, the GIF would weigh a third more than its file and load with the page's text. This
transform, applied to each page as it is read, turns every raw HTML output that is exactly one
such ``<img>`` into an image node with the same alt text, its file written beside myst-nb's own
output files and named, as theirs are, by the hash of its bytes; Sphinx then copies it to
``_images`` like a plot. Any other HTML output is left as it is.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import mimetypes
import os
import re
from html.parser import HTMLParser
from pathlib import Path

from docutils import nodes
from sphinx.transforms import SphinxTransform

DATA_URI = re.compile(r"data:(image/(?:gif|png|jpeg));base64,([A-Za-z0-9+/=\s]+)")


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
            attributes = _LoneImage(raw.astext()).attributes
            match = DATA_URI.fullmatch((attributes or {}).get("src", ""))
            if not match or not attributes.get("alt", "").strip():
                continue
            try:
                data = base64.b64decode(match[2], validate=False)
            except binascii.Error:
                continue
            path = folder / (hashlib.sha256(data).hexdigest() + mimetypes.guess_extension(match[1]))
            if not path.exists():
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(data)
            uri = "/" + os.path.relpath(path.resolve(), self.app.srcdir)  # from the source folder
            # as a plot's image: not replace_self, which would give it the raw output's classes
            raw.parent.replace(raw, nodes.image(uri=uri, alt=attributes["alt"]))


def setup(app):
    app.add_transform(ImageFiles)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
