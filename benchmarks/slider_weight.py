"""What a precomputed slider adds to a page: embedded widget state per position.

Every position of an ``sbrlib.course.student.widgets.precomputed_slider`` is stored in the page's
widget state: a matplotlib PNG as base64 in an ``<img>`` (a third bigger than the PNG), tables as
HTML, plus three small widget models. Prints the PNG size of a chapter-sized figure (6 x 3.2 in) at
two resolutions and the state's JSON size per position, for the rule "a chapter page under ~3 MB".
"""

import io
import json

import matplotlib

matplotlib.use("agg")
import ipywidgets as widgets  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from sbrlib.course.student.widgets import precomputed_slider  # noqa: E402

GAMMAS = np.linspace(0, 1, 101)


def figure(gamma: float):
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for steps, style in ((9, "-"), (5, "--")):
        ax.plot(GAMMAS, -(1 - GAMMAS**steps) / np.maximum(1 - GAMMAS, 1e-9), style)
    ax.plot([gamma], [-(1 - gamma**9) / max(1 - gamma, 1e-9)], "ko")
    ax.set(xlabel="discount factor", ylabel="return", xlim=(0, 1), ylim=(-10, 0.5))
    return fig


def table(gamma: float):
    values = np.round(np.random.default_rng(0).normal(size=(4, 4)) * gamma, 3)
    return pd.DataFrame(values).style.format("{:.3f}").background_gradient(axis=None)


def state_bytes(control: widgets.Widget) -> int:
    """JSON size of the widget models reachable from ``control`` (the slider's links included)."""
    seen, todo = {}, [control, *control.links]
    while todo:
        widget = todo.pop()
        if widget.model_id in seen:
            continue
        seen[widget.model_id] = {"model_name": widget._model_name, "state": widget.get_state()}
        for value in widget.get_state().values():
            for ref in (value if isinstance(value, list | tuple) else [value]):
                if isinstance(ref, str) and ref.startswith("IPY_MODEL_"):
                    todo.append(widgets.Widget._active_widgets[ref[10:]])
    return len(json.dumps({"state": seen}))


def main() -> None:
    for dpi in (72, 100):
        buffer = io.BytesIO()
        fig = figure(0.9)
        fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
        plt.close(fig)
        print(f"6 x 3.2 in figure at {dpi} dpi: PNG {len(buffer.getvalue()) / 1e3:.1f} kB")
    for positions, with_tables, dpi in ((21, False, 72), (21, False, 100), (21, True, 72),
                                        (51, True, 72)):
        render = (lambda gamma: [table(gamma), table(gamma), figure(gamma)]) if with_tables \
            else figure
        control = precomputed_slider(render, {"gamma": list(np.linspace(0, 1, positions))},
                                     alt="a plot", dpi=dpi, max_bytes=10**9)
        size = state_bytes(control)
        print(f"{positions} positions, figure at {dpi} dpi{' + 2 tables' if with_tables else ''}:"
              f" widget state {size / 1e6:.2f} MB, {size / positions / 1e3:.1f} kB a position")


if __name__ == "__main__":
    main()
