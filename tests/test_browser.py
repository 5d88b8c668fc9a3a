"""The built site as a reader meets it: headless Chromium, offline, on every page of the book.

Serves the built site (``SBR_SITE``, default ``_build/html``; build it first with ``make book``)
on 127.0.0.1 and aborts every request to another host, so a page that needs the network fails
here as it would for a reader offline. Needs the ``playwright`` package and Debian's
``/usr/bin/chromium`` (``SBR_CHROMIUM`` to point elsewhere); playwright downloads no browser.
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import re
import threading
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
SITE = Path(os.environ.get("SBR_SITE", ROOT / "_build" / "html"))
RAW_TEX = re.compile(r"\\\(|\\\[|\$\$|\\(gamma|frac|sum|le|text)\b")
WIDGETS_RENDERED = """() => [...document.querySelectorAll(
    'script[type="application/vnd.jupyter.widget-view+json"]')].every(
    s => s.parentElement.querySelector('.jupyter-widgets'))"""
# prose only: code cells may show TeX in strings (labels of plots)
PROSE = """() => { const a = document.querySelector('article').cloneNode(true);
    a.querySelectorAll('pre, code, script, .cell_input, mjx-container').forEach(e => e.remove());
    return a.textContent; }"""
# what a control box shows: its visible HTML outputs and images
SHOWN = """box => [...box.querySelectorAll('.widget-html, img')]
    .filter(e => e.offsetParent !== null)
    .map(e => e.tagName === 'IMG' ? e.src.slice(-60) + e.alt : e.innerText).join('|')"""
# html-manager's JSON-schema compiler (ajv) warns about its own schema on every widget page
HARMLESS = ("strict mode: use allowUnionTypes",)


def _pages() -> list[str]:
    if os.environ.get("SBR_PAGES"):  # a small test book names its own pages
        return os.environ["SBR_PAGES"].split()
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    return [f"{entry}.html" for entry in [toc["root"]] + [c["file"] for c in toc["chapters"]]]


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def base_url():
    if not (SITE / "index.html").exists():
        pytest.fail(f"no built site at {SITE}: run `make book` first")
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(_Quiet, directory=str(SITE)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()


class Visit:
    """A page opened offline, with everything that went wrong on the way."""

    def __init__(self, browser, base_url: str, path: str):
        self.path = path
        self.page = browser.new_page(viewport={"width": 1280, "height": 900})
        self.foreign, self.errors, self.failed = [], [], []
        self.page.route("**/*", self._route(base_url))
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(f"uncaught: {e}"))
        self.page.on("requestfailed", lambda r: self.failed.append(f"{r.url} {r.failure}"))
        self.page.on("response", lambda r: r.status >= 400 and self.failed.append(
            f"{r.status} {r.url}"))
        self.page.goto(base_url + path, wait_until="load")
        # MathJax typesets asynchronously; the widget manager renders after "load"
        self.page.evaluate("async () => { if (window.MathJax?.startup?.promise) "
                           "await MathJax.startup.promise; }")
        try:
            self.page.wait_for_function(WIDGETS_RENDERED, timeout=15_000)
        except Exception:  # noqa: BLE001 - test_every_widget_is_rendered_and_visible says which
            pass
        self.page.wait_for_timeout(300)

    def _route(self, base_url: str):
        def route(request_route):
            url = request_route.request.url
            if url.startswith(base_url) or url.startswith("data:"):
                request_route.continue_()
            else:
                self.foreign.append(url)
                request_route.abort()
        return route

    def close(self):
        self.page.close()


# One visit per page for all the checks below (pytest runs them page by page); the slider test,
# which moves the controls, and the solutions test, which opens the solutions, come last.
@pytest.fixture(scope="module", params=_pages())
def visit(request, browser, base_url):
    opened = Visit(browser, base_url, request.param)
    yield opened
    opened.close()


def test_nothing_is_requested_from_another_host(visit):
    assert not visit.foreign, f"requests to another host: {visit.foreign}"


def test_no_console_error_and_no_failed_request(visit):
    errors = [e for e in visit.errors if not any(h in e for h in HARMLESS)]
    assert not errors, errors
    assert not visit.failed, visit.failed


def test_math_is_rendered(visit):
    text = visit.page.evaluate(PROSE)
    assert not RAW_TEX.search(text), f"raw TeX on the page: {RAW_TEX.search(text).group()!r}"
    if visit.page.locator("article .math").count():
        assert visit.page.locator("article mjx-container").count() > 0


def test_every_widget_is_rendered_and_visible(visit):
    views = visit.page.locator('script[type="application/vnd.jupyter.widget-view+json"]')
    for i in range(views.count()):
        box = views.nth(i).locator("xpath=..").locator(".jupyter-widgets").first
        assert box.count(), f"widget {i} was not rendered (no widget manager, or no state)"
        size = box.bounding_box()
        assert size and size["height"] > 5 and size["width"] > 5, f"widget {i} is empty"


def test_images_load_and_have_alt_text(visit):
    # a slider's images are lazy: shown, they load as they come into view; of the positions
    # not shown, when first shown
    for image in visit.page.locator("article img[loading=lazy]").element_handles():
        # one at a time: an image only scrolled past is not loaded (nor sized, until it is)
        if image.evaluate("i => { if (i.offsetParent === null) return false; "
                          "i.scrollIntoView(); return true; }"):
            visit.page.wait_for_function("i => i.complete", arg=image, timeout=10_000)
    images = visit.page.evaluate("""() => [...document.querySelectorAll('article img')].map(
        i => ({src: i.src.slice(0, 80), alt: i.alt, loaded: i.complete && i.naturalWidth > 0,
               waits: i.loading === 'lazy' && i.offsetParent === null}))""")
    for image in images:
        assert image["loaded"] or image["waits"], f"image did not load: {image['src']}"
        assert image["alt"].strip(), f"image without alt text: {image['src']}"
        assert not re.search(r"\.(png|gif|jpe?g|svg)$|_build|jupyter_execute", image["alt"]), \
            f"alt text is a file path: {image['alt']}"


def test_code_and_printed_lines_fit_the_column(visit):
    wide = visit.page.evaluate("""() => [...document.querySelectorAll('article pre')]
        .filter(p => p.offsetParent !== null && p.scrollWidth > p.clientWidth + 1)
        .map(p => p.textContent.split('\\n').reduce((a, b) => a.length > b.length ? a : b))""")
    assert not wide, f"lines wider than the column (a horizontal scrollbar): {wide[:3]}"


WIDTHS = (390, 768, 1280)  # a phone, a tablet, a laptop
# what fits and what overflows at the current width
FIT = """() => {
    const width = document.documentElement.clientWidth;
    const column = document.querySelector('article.bd-article').getBoundingClientRect();
    const outside = r => r.width > 0 && (r.left < column.left - 1 || r.right > column.right + 1);
    const images = [...document.querySelectorAll('article .jupyter-widgets img')]
        .filter(i => outside(i.getBoundingClientRect())).map(i => i.alt.slice(0, 60));
    const readouts = [...document.querySelectorAll('article .widget-readout')]
        .filter(r => { const b = r.getBoundingClientRect();
                       return b.width === 0 || b.left < 0 || b.right > width + 1; })
        .map(r => r.textContent);
    // a widget's HTML (a progress bar's label and figures) wraps or scrolls, never overflows
    const cut = [...document.querySelectorAll('article .widget-html-content')]
        .filter(e => e.offsetParent !== null && getComputedStyle(e).overflowX !== 'auto'
                     && e.scrollWidth > e.clientWidth + 1)
        .map(e => e.textContent.slice(0, 40));
    return {scroll: document.documentElement.scrollWidth, width, images, readouts, cut};
}"""
# whether each sidebar takes room on the page or is open as a dialog
SIDEBARS = """() => Object.fromEntries(['primary', 'secondary'].map(side => {
    const bar = document.getElementById(`pst-${side}-sidebar`);
    const dialog = document.getElementById(`pst-${side}-sidebar-modal`);
    const shown = el => !!el && el.getBoundingClientRect().width > 0
        && getComputedStyle(el).visibility !== 'hidden';
    return [side, shown(bar) || !!(dialog && dialog.open)];
}))"""


def _away_from_tooltips(page) -> None:
    """The pointer off the toolbar, no focus and no tooltip: a toggle's tooltip, shown on hover
    or focus, stays up when a resize hides its toggle (a reader's window does not jump between
    widths), and would take the next click."""
    page.mouse.move(5, 895)
    page.evaluate("""() => { document.activeElement && document.activeElement.blur();
        document.querySelectorAll('[data-bs-toggle="tooltip"]')
            .forEach(e => window.bootstrap?.Tooltip.getInstance(e)?.hide()); }""")
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        page.wait_for_function("() => !document.querySelector('.tooltip')", timeout=3_000)
    except PlaywrightTimeout:  # one whose instance no hide() reached (seen once on a loaded
        # machine): an artefact of the jumps between widths, which no reader meets
        page.evaluate("() => document.querySelectorAll('.tooltip').forEach(t => t.remove())")


def _sidebar_becomes(page, side: str, state, message: str) -> None:
    """Wait until ``side``'s sidebar is in ``state`` (as SIDEBARS gives it), or fail."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        page.wait_for_function(f"(state) => JSON.stringify(({SIDEBARS})()['{side}']) === state",
                               arg=json.dumps(state), timeout=3_000)
    except PlaywrightTimeout:
        pytest.fail(message)


def test_the_page_fits_every_screen_and_its_toggles_work(visit):
    page = visit.page
    try:
        for width in WIDTHS:
            page.set_viewport_size({"width": width, "height": 900})
            page.wait_for_timeout(250)  # the sidebars' transitions at the new width
            fit = page.evaluate(FIT)
            assert fit["scroll"] == fit["width"], \
                f"at {width} px the page scrolls sideways ({fit['scroll']} px wide)"
            assert not fit["images"], f"at {width} px widget images overflow: {fit['images']}"
            assert not fit["readouts"], f"at {width} px slider readouts are hidden: " \
                                        f"{fit['readouts']}"
            assert not fit["cut"], f"at {width} px widget text overflows: {fit['cut']}"
            for side in ("primary", "secondary"):
                toggles = page.locator(f".{side}-toggle:visible")
                assert toggles.count() <= 1, f"at {width} px {side} toggles show twice"
                if not toggles.count():
                    continue
                before = page.evaluate(SIDEBARS)[side]
                _away_from_tooltips(page)
                toggles.first.click()
                _sidebar_becomes(page, side, not before,
                                 f"at {width} px the {side} toggle changes nothing")
                if page.evaluate("!!document.querySelector('dialog[open]')"):
                    page.keyboard.press("Escape")
                else:
                    _away_from_tooltips(page)
                    toggles.first.click()
                _sidebar_becomes(page, side, before,
                                 f"at {width} px the {side} toggle does not close what it opened")
            assert page.locator(".search-button-field:visible").count() <= 1, \
                f"at {width} px a second search field shows"
    finally:
        page.set_viewport_size({"width": 1280, "height": 900})


def test_a_concept_question_explains_each_choice_when_it_is_clicked(visit):
    # every choice of every question, clicked in turn: its own explanation shows, and only it
    questions = visit.page.locator(".sbrlib-concept")
    for i in range(questions.count()):
        buttons = questions.nth(i)
        box = buttons.locator("xpath=ancestor::div[contains(@class,'widget-vbox')][1]")
        stack = box.locator("xpath=./div[3]")  # the question, its buttons, the explanations
        assert not stack.evaluate(SHOWN), f"question {i} explains a choice before any is clicked"
        choices = buttons.locator("input[type=radio]")
        assert choices.count() >= 2, f"question {i} offers {choices.count()} choices"
        shown = []
        for k in range(choices.count()):
            choices.nth(k).click()
            visit.page.wait_for_timeout(100)
            shown.append(stack.evaluate(SHOWN))
            assert shown[-1].startswith(("✓ Right.", "✗ Not this one.")), (i, k, shown[-1])
        assert len(set(shown)) == len(shown), f"question {i} explains two choices alike"
        assert sum(text.startswith("✓") for text in shown) == 1, f"question {i}: {shown}"


def test_moving_a_slider_changes_what_it_labels(visit):
    page = visit.page
    sliders = page.locator(".widget-slider")
    for i in range(sliders.count()):
        slider = sliders.nth(i)
        control = slider.locator("xpath=ancestor::div[contains(@class,'widget-vbox')][1]")
        assert control.count(), f"slider {i} labels nothing (it is not in a control box)"

        before, readout = control.evaluate(SHOWN), slider.locator(".widget-readout").inner_text()
        handle = slider.locator(".noUi-handle")
        handle.focus()
        at_end = handle.get_attribute("aria-valuenow") == handle.get_attribute("aria-valuemax")
        page.keyboard.press("ArrowLeft" if at_end else "ArrowRight")
        page.wait_for_timeout(300)
        assert slider.locator(".widget-readout").inner_text() != readout, f"slider {i} is stuck"
        assert control.evaluate(SHOWN) != before, f"slider {i} moves and changes nothing"


def test_search_finds_a_chapter_and_its_snippets_read_as_text(browser, base_url):
    opened = Visit(browser, base_url, "search.html?q=gamma")
    try:
        opened.page.wait_for_selector("#search-results ul.search li p.context",
                                      timeout=10_000)
        opened.page.wait_for_timeout(500)
        snippets = opened.page.locator("#search-results p.context").all_inner_texts()
        assert snippets and not [s for s in snippets if RAW_TEX.search(s)], snippets[:3]
        assert any("γ" in s for s in snippets)
        assert not opened.foreign and not opened.failed
    finally:
        opened.close()


def test_dark_mode_toggle_works(browser, base_url):
    chapter_1 = next((p for p in _pages() if p.startswith("notebooks/01")), None)
    opened = Visit(browser, base_url, chapter_1 or _pages()[0])
    try:
        # the widgets follow: a slider's readout is written in the page's own text colour, on
        # the page's background (the first opaque one behind it), not on a box of its own colour
        colours = """() => { const behind = e => { for (; e; e = e.parentElement) {
                const c = getComputedStyle(e).backgroundColor;
                if (c !== 'rgba(0, 0, 0, 0)') return c; } };
            return [getComputedStyle(document.body).color,
                ...[...document.querySelectorAll('article .widget-readout, article .widget-label')]
                   .filter(r => r.offsetParent !== null)
                   .map(r => getComputedStyle(r).color === behind(r) ? 'unreadable'
                             : getComputedStyle(r).color)]; }"""
        themes = []
        for _ in range(2):
            opened.page.locator(".theme-switch-button").first.click()
            opened.page.wait_for_timeout(200)
            themes.append(opened.page.evaluate("document.documentElement.dataset.theme"))
            if themes[-1] == "dark":
                body, *readouts = opened.page.evaluate(colours)
                assert all(c == body for c in readouts), (body, readouts)
                assert readouts or chapter_1 is None  # Chapter 1 has its gamma slider
        assert "dark" in themes and "light" in themes, themes
    finally:
        opened.close()


def test_solutions_are_behind_a_toggle(visit):
    # the page's last test: it opens the solutions it finds
    solutions = visit.page.locator("div.cell.tag_solution")
    for i in range(solutions.count()):
        cell = solutions.nth(i)
        assert not cell.locator(".cell_input").is_visible(), f"{visit.path}: solution {i} shows"
        cell.locator("details > summary").first.click()
        assert cell.locator(".cell_input").is_visible()
    answers = visit.page.locator("details.sd-dropdown")
    for i in range(answers.count()):
        assert not answers.nth(i).evaluate("d => d.open"), f"{visit.path}: answer {i} is open"
