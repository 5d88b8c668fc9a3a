"""The built site for every reader: axe-core on every page at a phone's, a tablet's and a laptop's
width, in light and dark mode; a focus ring on every control; sliders a screen reader can name and
read; animations that can be paused and replayed.

axe-core comes pinned from npm (``python book/assets.py --tests``, run by ``make setup``) and is
injected into each page served offline, as in ``test_browser.py`` (whose server and visits these
tests share). A page passes when axe finds no critical or serious violation: every rule at each
width in light mode, and the rules about colour again in dark mode (a page's colours change with
its mode, not with its width; its layout with its width, not with its mode).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from test_browser import WIDTHS, Visit, _pages, base_url  # noqa: F401 - base_url is a fixture

pytestmark = pytest.mark.browser

AXE = Path(sys.prefix) / "share" / "sbrlib-browser-tests" / "axe.min.js"
# the rules whose result depends on the colours, so on the mode (the others depend on the layout,
# so on the width, and not on the mode)
COLOUR_RULES = ["color-contrast", "link-in-text-block"]
# axe's critical and serious violations of the rules ``options`` selects
SERIOUS = """async (options) => (await axe.run(document, {resultTypes: ['violations'],
                                                  ...options}))
    .violations
    .filter(v => v.impact === 'serious' || v.impact === 'critical')
    .map(v => `${v.id} (${v.impact}): ${v.nodes.length} nodes, e.g. `
              + v.nodes[0].target.join(' '))"""
# every control of the page's toolbar and article that the keyboard reaches, focused in turn
FOCUS_RINGS = """() => [...document.querySelectorAll('.bd-header-article :is(a, button), '
        + 'article :is(a, button, summary, input, [tabindex="0"])')]
    .filter(e => e.offsetParent !== null).slice(0, 60)
    .map(e => { e.focus(); if (document.activeElement !== e) return null;
                const s = getComputedStyle(e);
                const ring = (s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2)
                             || s.boxShadow !== 'none';
                return ring ? null : e.outerHTML.slice(0, 100); })
    .filter(Boolean)"""


@pytest.fixture(scope="module", params=_pages())
def visit(request, browser, base_url):  # noqa: F811 - the fixture imported above
    if not AXE.exists():
        pytest.fail(f"no axe-core at {AXE}: run `make setup` (python book/assets.py --tests)")
    opened = Visit(browser, base_url, request.param)
    opened.page.add_script_tag(path=str(AXE))
    yield opened
    opened.close()


def test_no_serious_accessibility_violation_at_any_width_or_mode(visit):
    # every rule at every width in light mode, and the colour rules again in dark mode: a
    # layout rule finds in dark mode what it finds in light, a colour rule the same at every
    # width (the colour-contrast rule is axe's slowest, half of a page's run)
    page, found = visit.page, {}
    off = {"rules": {rule: {"enabled": False} for rule in COLOUR_RULES}}
    runs = [("light", width, {} if width == WIDTHS[-1] else off) for width in WIDTHS]
    runs.append(("dark", WIDTHS[-1], {"runOnly": COLOUR_RULES}))
    try:
        for scheme, width, options in runs:
            page.emulate_media(color_scheme=scheme)  # the theme's "auto" mode follows it
            page.wait_for_function(f"document.documentElement.dataset.theme === '{scheme}'")
            page.set_viewport_size({"width": width, "height": 900})
            page.wait_for_timeout(400)  # the theme re-marks scrollable blocks 300 ms after
            violations = page.evaluate(SERIOUS, options)
            if violations:
                found[f"{scheme} {width} px"] = violations
    finally:
        page.emulate_media(color_scheme="light")
        page.set_viewport_size({"width": 1280, "height": 900})
    assert not found, found


def test_every_control_shows_where_the_focus_is(visit):
    visit.page.keyboard.press("Tab")  # a keyboard user's focus: :focus-visible applies
    without = visit.page.evaluate(FOCUS_RINGS)
    assert not without, f"controls focused without a visible ring: {without[:3]}"


def test_a_slider_is_named_and_speaks_its_value(visit):
    sliders = visit.page.locator(".widget-slider")
    for i in range(sliders.count()):
        slider = sliders.nth(i)
        handle = slider.locator(".noUi-handle")
        label = slider.locator(".widget-label").inner_text().strip()
        for move in (None, "ArrowLeft", "ArrowRight"):
            if move:
                handle.focus()
                visit.page.keyboard.press(move)
                visit.page.wait_for_timeout(150)
            readout = slider.locator(".widget-readout").inner_text().strip()
            assert handle.get_attribute("aria-label") == label, f"slider {i} has no name"
            assert handle.get_attribute("aria-valuetext") == f"{label} = {readout}", \
                f"slider {i} does not say its value ({move})"


def test_an_animation_can_be_paused_and_replayed(visit):
    page = visit.page
    shown = "e => !e.hidden && e.getBoundingClientRect().width > 0"
    for i, image in enumerate(page.locator('article img[src*=".gif"]:visible').element_handles()):
        controls = image.evaluate_handle("i => i.parentElement.querySelector("
                                         "'.sbr-animation-controls')").as_element()
        still = image.evaluate_handle("i => i.parentElement.querySelector('canvas')").as_element()
        assert controls and still, f"animation {i} has no controls"
        controls.query_selector("button:text-is('Pause')").click()
        assert still.evaluate(shown) and not image.evaluate(shown), f"animation {i} does not pause"
        assert still.get_attribute("aria-label").startswith(image.get_attribute("alt"))
        source = image.get_attribute("src")
        controls.query_selector("button:text-is('Replay')").click()
        page.wait_for_function("i => i.complete && i.naturalWidth > 0", arg=image)
        assert image.evaluate(shown) and not still.evaluate(shown), f"animation {i} does not replay"
        assert image.get_attribute("src") != source  # a new image: the GIF plays from its start


def test_the_sidebar_gives_focus_back_to_its_toggle_when_closed_with_escape(visit):
    page = visit.page
    try:
        page.set_viewport_size({"width": 390, "height": 900})
        page.wait_for_timeout(250)
        toggle = page.locator(".primary-toggle:visible").first
        toggle.click()
        page.wait_for_function("!!document.querySelector('#pst-primary-sidebar-modal[open]')")
        page.keyboard.press("Escape")
        page.wait_for_function("!document.querySelector('dialog[open]')")
        assert toggle.evaluate("t => document.activeElement === t"), \
            page.evaluate("document.activeElement.outerHTML.slice(0, 100)")
    finally:
        page.set_viewport_size({"width": 1280, "height": 900})
