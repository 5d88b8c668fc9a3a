"""Precomputed sliders: one page per value, linked in the browser, figures as PNGs with alt text."""

import matplotlib.pyplot as plt
import pandas as pd
import pytest

from sbrlib import discounted_returns
from sbrlib.widgets import PrecomputedSlider


def returns_table(gamma):
    # nine steps of -1 and one of 0, the homework run: g_0 = -(1 - gamma^9) / (1 - gamma)
    return pd.DataFrame({"g_0": [f"{discounted_returns([-1.0] * 9 + [0.0], gamma)[0]:.3f}"]})


def test_one_page_per_value_switched_by_a_browser_link():
    box = PrecomputedSlider([0.5, 0.9], returns_table, description="gamma", value=0.9)
    assert box.children == (box.slider, box.stack) and box.value == 0.9
    assert [type(page).__name__ for page in box.stack.children] == ["HTML", "HTML"]
    assert "-1.996" in box.stack.children[0].value  # -(1 - 0.5^9) / 0.5
    assert "-6.126" in box.stack.children[1].value  # -(1 - 0.9^9) / 0.1
    assert box.slider.index == box.stack.selected_index == 1
    assert box.link.source == (box.slider, "index")
    assert box.link.target == (box.stack, "selected_index")
    assert type(box.link).__name__ == "Link"  # jslink: runs in the browser, needs no kernel


def test_figures_become_pngs_with_alt_text_and_are_closed():
    def plot(k):
        fig, ax = plt.subplots()
        ax.plot([0, k])
        return [fig, "<p>caption</p>"]

    before = len(plt.get_fignums())
    box = PrecomputedSlider([1, 2, 3], plot, description="k", alt="a line to {value}")
    page = box.stack.children[2].value
    assert page.startswith('<img src="data:image/png;base64,') and 'alt="a line to 3"' in page
    assert page.endswith("<p>caption</p>") and len(plt.get_fignums()) == before


def test_bad_arguments():
    with pytest.raises(ValueError, match="at least two values"):
        PrecomputedSlider([1], str, description="x")
    with pytest.raises(ValueError, match="not one of the slider's values"):
        PrecomputedSlider([1, 2], str, description="x", value=3)
    with pytest.raises(TypeError, match="render returned a int"):
        PrecomputedSlider([1, 2], lambda v: v, description="x")
