"""Progress bars for the course's long loops: ``tqdm.auto``, ended as finished when a loop stops
early because it reached its goal."""

from __future__ import annotations


def finish_early(bar) -> None:
    """Close a tqdm bar whose loop stopped before ``total`` as finished, not failed.

    ``tqdm.auto`` in a notebook is a widget; closing it with ``n < total`` turns it red
    (``bar_style="danger"``, e.g. "70% 7/10"), and that is what a reader of the page sees,
    although stopping early (the goal was reached) is success. ``leave=False`` does not help (the
    bar stays, red). This makes ``total`` what was done and, for the notebook bar, the progress
    widget's ``max`` too (``bar.total = bar.n`` alone gives a green "100% 7/7" bar drawn 70%
    long), so it ends green and full.
    """
    bar.total = bar.n
    container = getattr(bar, "container", None)  # tqdm.notebook: HBox(label, FloatProgress, text)
    if container is not None:
        container.children[1].max = bar.n or 1
    bar.refresh()
    bar.close()
