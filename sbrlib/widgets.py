"""Sliders that work without a kernel: every position's output is computed in advance and the
browser switches between them.

``PrecomputedSlider(values, render, ...)`` calls ``render(value)`` for every value now and puts
the results in an ``ipywidgets.Stack``; a ``SelectionSlider`` over the values is linked to the
stack in the browser (``jslink`` of the slider's ``index`` to the stack's ``selected_index``), so
moving it shows another precomputed output in JupyterLab and on the static site alike, where the
embedded widget state carries everything. ``render`` may return a matplotlib figure, a pandas
DataFrame or Styler, a string of HTML, or a list of those (shown one below the other).

Every precomputed figure is a PNG in the page: keep ``len(values)`` times the figure's size
within the page budget (a chapter page under ~3 MB; a 6 x 3 inch figure at the default 72 dpi is
about 25 kB).
"""

from __future__ import annotations

import base64
import html
import io

import ipywidgets as widgets

FIGURE_DPI = 72  # the PNGs' resolution: ~500 px for a 7 inch figure fits the book's column


class PrecomputedSlider(widgets.VBox):
    """A slider over ``values`` that shows ``render(v)`` for the value ``v`` it is set to.

    Every output is computed at construction; ``.slider`` (a ``SelectionSlider``), ``.stack``
    (one ``HTML`` page per value) and ``.link`` (the browser-side link between them) are the
    parts. ``.value`` is the value shown.

    Args:
        values: the positions, in order (at least two).
        render: ``render(v)`` -> figure, DataFrame, Styler, HTML string, or a list of them.
        description: the slider's label, e.g. the parameter's name.
        value: the starting position (default the first value).
        label: ``label(v)`` is the text the slider shows for ``v``.
        alt: alt text of the figures; ``{value}`` in it is replaced by ``label(v)``.

    Raises:
        ValueError: fewer than two values, or ``value`` is not one of them.
    """

    def __init__(self, values, render, *, description: str, value=None, label=str,
                 alt: str | None = None):
        values = list(values)
        if len(values) < 2:
            raise ValueError(f"a slider needs at least two values, got {values!r}")
        if value is not None and value not in values:
            raise ValueError(f"value {value!r} is not one of the slider's values {values!r}")
        start = 0 if value is None else values.index(value)
        self.values = values
        pages = [widgets.HTML(_as_html(render(v), (alt or description)
                                       .replace("{value}", label(v)))) for v in values]
        self.stack = widgets.Stack(pages, selected_index=start)
        self.slider = widgets.SelectionSlider(
            options=[label(v) for v in values], index=start, description=description,
            continuous_update=True, style={"description_width": "initial"},
            layout=widgets.Layout(width="95%"))
        self.link = widgets.jslink((self.slider, "index"), (self.stack, "selected_index"))
        super().__init__([self.slider, self.stack])

    @property
    def value(self):
        return self.values[self.slider.index]



def _as_html(output, alt: str) -> str:
    """One output (or a list of them) as HTML."""
    if isinstance(output, list | tuple):
        return "".join(_as_html(item, alt) for item in output)
    if isinstance(output, str):
        return output
    if hasattr(output, "to_html"):  # a pandas DataFrame or Styler
        return output.to_html()
    if hasattr(output, "savefig"):  # a matplotlib figure: a PNG, then closed
        import matplotlib.pyplot as plt

        buffer = io.BytesIO()
        output.savefig(buffer, format="png", dpi=FIGURE_DPI, bbox_inches="tight")
        plt.close(output)
        data = base64.b64encode(buffer.getvalue()).decode("ascii")
        return (f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}" '
                'style="max-width: 100%">')
    raise TypeError(f"render returned a {type(output).__name__}; return a matplotlib figure, "
                    "a DataFrame, a Styler, an HTML string or a list of them")
