"""Sliders that work without a kernel: every position's output is computed in advance.

A notebook's ipywidgets with Python callbacks do nothing on the static site (there is no kernel to
run the callback), so a slider there moves and changes nothing. :func:`precomputed_slider` renders
the output for every value up front and puts them in a ``Stack`` whose ``selected_index`` is linked
in the browser (``jslink``) to the slider's ``index``. The embedded widget state carries everything,
so the static site, JupyterLab and a notebook whose kernel has died all behave alike.

Each position is one ``HTML`` widget: tables as HTML, matplotlib figures and GIFs as ``<img>``
with a data URI and real alt text. Precomputed images weigh on the page (a PNG is embedded base64,
a third bigger): the helper refuses to embed more than ``max_bytes``, and :func:`embedded_bytes`
tells what a control will cost.

Several sliders (one per parameter) nest stacks: the outer stack follows the first slider and each
of its children is a stack that follows the second, and so on. The outputs are the product of the
value lists, so keep them short.
"""

from __future__ import annotations

import html
import io
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import ipywidgets as widgets

from sbrlib.core.validation import require_alt_text
from sbrlib.drawing.gif import image_html

#: A chapter page should stay under ~3 MB; one control may take this much of it by default.
DEFAULT_MAX_BYTES = 1_500_000

Alt = str | Callable[..., str] | None


def _label(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _figure_png(figure, dpi: float | None) -> bytes:
    import matplotlib.pyplot as plt

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(figure)  # or the inline backend shows it once more below the control
    return buffer.getvalue()


def to_html(item: Any, alt: str | None = None, *, dpi: float | None = None,
            uuid: str | None = None) -> str:
    """The HTML of one output: a matplotlib figure, a pandas DataFrame or Styler, an
    ``IPython.display`` object (Image, HTML, Markdown-free), a PIL image, or plain text.

    Images need ``alt``: a figure without alt text is a figure a screen reader cannot describe.
    """
    if hasattr(item, "savefig"):  # a matplotlib Figure
        return image_html(_figure_png(item, dpi), "image/png", require_alt_text(alt, "a figure"))
    if hasattr(item, "save") and hasattr(item, "mode"):  # a PIL image
        alt = require_alt_text(alt)
        buffer = io.BytesIO()
        item.save(buffer, format="PNG")
        return image_html(buffer.getvalue(), "image/png", alt)
    if type(item).__name__ == "Image" and hasattr(item, "format") and hasattr(item, "data"):
        # IPython.display.Image (sbrlib.show_gif's InlineGif brings its own alt text, below)
        return image_html(item.data, f"image/{item.format or 'png'}", require_alt_text(alt))
    if hasattr(item, "set_uuid") and hasattr(item, "to_html"):  # a pandas Styler
        if uuid:
            item.set_uuid(uuid)  # unique per position and the same every run
        return item.to_html()
    if hasattr(item, "_repr_html_"):  # DataFrame, IPython.display.HTML, ...
        return item._repr_html_()
    if isinstance(item, str):
        return f'<pre style="margin:0">{html.escape(item)}</pre>'
    raise TypeError(f"cannot show a {type(item).__name__} in a precomputed slider: return a "
                    "matplotlib figure, a DataFrame/Styler, an IPython.display object or a str")


def _position_html(outputs: Any, alt: str | None, dpi: float | None, uuid: str) -> str:
    items = outputs if isinstance(outputs, list | tuple) else [outputs]
    return "\n".join(to_html(item, alt, dpi=dpi, uuid=f"{uuid}_{i}")
                     for i, item in enumerate(items))


def _slider(name: str, values: Sequence, labels: Sequence[str] | None, value: Any,
            width: str) -> widgets.SelectionSlider:
    values = list(values)
    if not values:
        raise ValueError(f"{name}: give at least one value")
    labels = [_label(v) for v in values] if labels is None else list(labels)
    if len(labels) != len(values):
        raise ValueError(f"{name}: {len(labels)} labels for {len(values)} values")
    if len(set(labels)) != len(labels):
        raise ValueError(f"{name}: labels must differ from one another, got {labels}")
    start = values[len(values) // 2] if value is None else value
    if start not in values:
        raise ValueError(f"{name}: the start value {start!r} is not one of {values}")
    return widgets.SelectionSlider(
        options=list(zip(labels, range(len(values)), strict=True)), index=values.index(start),
        description=name, continuous_update=True, style={"description_width": "initial"},
        layout=widgets.Layout(width="100%", max_width=width))


def precomputed_slider(render: Callable[..., Any], params: Mapping[str, Sequence], *,
                       alt: Alt = None, labels: Mapping[str, Sequence[str]] | None = None,
                       value: Mapping[str, Any] | None = None, dpi: float | None = None,
                       max_bytes: int = DEFAULT_MAX_BYTES, width: str = "420px",
                       uuid: str = "sbr") -> widgets.VBox:
    """Sliders over ``params`` that switch between outputs of ``render`` computed in advance.

    ``render(**point)`` is called once for every combination of the parameters' values and returns
    what to show there: a figure, a table, a GIF, text, or a list of these (shown one under the
    other). ``alt`` is the alt text of its images: a string, or a function of the same keyword
    arguments as ``render``. The result works with no kernel: on the static site, in JupyterLab and
    after a restart. ``width`` (a CSS length) is each slider's largest width: in a narrower column,
    a phone's, a slider takes the column's width and keeps its value readout in view.

    Raises:
        ValueError: no parameter, an empty value list, a start value not among the values, an
            image without alt text, or more than ``max_bytes`` of outputs.
    """
    if not params:
        raise ValueError("give at least one parameter: params={'gamma': [0.5, 0.9, 0.99]}")
    names = list(params)
    labels = labels or {}
    value = value or {}
    sliders = [_slider(name, params[name], labels.get(name), value.get(name), width)
               for name in names]

    total = 0
    pages: dict[tuple[int, ...], str] = {}
    for index in itertools.product(*(range(len(params[name])) for name in names)):
        point = {name: params[name][i] for name, i in zip(names, index, strict=True)}
        text = alt(**point) if callable(alt) else alt
        pages[index] = _position_html(render(**point), text, dpi,
                                      f"{uuid}_{'_'.join(map(str, index))}")
        total += len(pages[index].encode())
        if total > max_bytes:
            raise ValueError(
                f"the outputs take more than {max_bytes / 1e6:.1f} MB after "
                f"{len(pages)} of {math.prod(map(len, params.values()))} positions: use fewer "
                f"values, a smaller figure or a lower dpi (a chapter page should stay under ~3 MB)")

    links = []

    def stack(prefix: tuple[int, ...]) -> widgets.Widget:
        level = len(prefix)
        if level == len(names):
            return widgets.HTML(pages[prefix])
        children = [stack(prefix + (i,)) for i in range(len(params[names[level]]))]
        box = widgets.Stack(children, selected_index=sliders[level].index)
        links.append(widgets.jslink((sliders[level], "index"), (box, "selected_index")))
        return box

    control = widgets.VBox([*sliders, stack(())])
    control.links = links  # the browser-side links, slider index -> stack selected_index
    control.embedded_bytes = total  # what the outputs add to the page, before JSON escaping
    return control


def embedded_bytes(control: widgets.Widget) -> int:
    """The bytes of precomputed output that ``control`` adds to the page (HTML, images base64)."""
    return control.embedded_bytes
