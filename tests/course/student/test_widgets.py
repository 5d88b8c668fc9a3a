"""sbrlib.course.student.widgets: sliders whose positions are computed in advance."""

import ipywidgets as widgets
import matplotlib

matplotlib.use("agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from sbrlib.course.student.widgets import precomputed_slider, to_html  # noqa: E402


def _parts(control):
    slider, stack = control.children
    return slider, stack


def test_one_position_per_value_linked_in_the_browser():
    control = precomputed_slider(lambda gamma: f"gamma is {gamma}", {"gamma": [0.5, 0.9, 0.99]},
                                 value={"gamma": 0.9})
    slider, stack = _parts(control)
    assert isinstance(slider, widgets.SelectionSlider) and isinstance(stack, widgets.Stack)
    assert slider.label == "0.9" and stack.selected_index == slider.index == 1
    assert ["0.5" in c.value for c in stack.children] == [True, False, False]
    assert [(link.source, link.target) for link in control.links] == [
        ((slider, "index"), (stack, "selected_index"))]


def test_figures_become_images_with_alt_text_and_are_closed():
    def render(gamma):
        fig, ax = plt.subplots(figsize=(2, 1))
        ax.plot([0, 1], [0, gamma])
        return fig

    before = len(plt.get_fignums())
    control = precomputed_slider(render, {"gamma": [0.1, 0.2]},
                                 alt=lambda gamma: f"a line, {gamma}")
    html = _parts(control)[1].children[0].value
    assert html.startswith('<img src="data:image/png;base64,') and 'alt="a line, 0.1"' in html
    assert len(plt.get_fignums()) == before, "figures must be closed, or they show twice"
    assert control.embedded_bytes > 0


def test_a_figure_without_alt_text_is_refused():
    fig = plt.figure()
    with pytest.raises(ValueError, match="alt text"):
        to_html(fig)
    plt.close(fig)


def test_tables_keep_their_html_and_get_a_unique_stable_id():
    frame = pd.DataFrame({"a": [1.0, 2.0]})
    control = precomputed_slider(lambda k: frame.style.format("{:.1f}"), {"k": [1, 2]})
    first, second = (child.value for child in _parts(control)[1].children)
    assert "<table" in first and "T_sbr_0_0" in first and "T_sbr_1_0" in second


def test_two_parameters_nest_stacks():
    control = precomputed_slider(lambda a, b: f"{a}-{b}", {"a": [1, 2], "b": [3, 4, 5]})
    slider_a, slider_b, outer = control.children
    assert len(outer.children) == 2 and all(len(inner.children) == 3 for inner in outer.children)
    assert "2-5" in outer.children[1].children[2].value


@pytest.mark.parametrize("params, kwargs, message", [
    ({}, {}, "at least one parameter"),
    ({"g": []}, {}, "at least one value"),
    ({"g": [1, 2]}, {"value": {"g": 3}}, "not one of"),
    ({"g": [1, 2]}, {"labels": {"g": ["x"]}}, "1 labels for 2 values"),
    ({"g": [1, 2]}, {"max_bytes": 10}, "fewer values"),
])
def test_bad_input_is_refused_with_a_clear_error(params, kwargs, message):
    with pytest.raises(ValueError, match=message):
        precomputed_slider(lambda **point: "x" * 100, params, **kwargs)


def test_a_gif_in_a_slider_keeps_its_own_alt_text():
    from sbrlib.drawing.gif import show_gif

    frames = [np.zeros((4, 4, 3), np.uint8), np.full((4, 4, 3), 255, np.uint8)]
    shown = show_gif(frames, alt="a square turns white")
    assert to_html(shown) == shown._repr_html_()
    assert 'alt="a square turns white"' in to_html(shown) and "data:image/gif" in to_html(shown)
