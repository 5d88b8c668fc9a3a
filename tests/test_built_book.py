"""What the book build produced (run after ``make book``): every notebook executed once, cleanly,
with finished progress bars; pages of a bearable weight; downloads that are the student edition.

The strict book build is the test run's one execution of the notebooks (myst-nb keeps the
executed copies in ``_build/jupyter_execute``, with their widget state); these checks read them.
"""

from __future__ import annotations

import base64
import hashlib
import html
import re
import zipfile
from pathlib import Path

import nbformat
import pytest

from sbrlib.course.contract import SOLUTION_TAG
from sbrlib.course.instructor.student_edition import problems
from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student.checks import exercises_of

pytestmark = pytest.mark.site

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "_build"
PAGE_LIMIT = 3_000_000  # bytes: HTML with its embedded widget state, plus the images it shows


def _chapters() -> list[str]:
    """The chapters as the book names them: "notebooks/01_discounted_rewards", ..."""
    return [f"notebooks/{path.stem}" for path in chapter_notebooks()]


@pytest.fixture(params=_chapters(), ids=lambda c: c.split("/")[-1])
def executed(request):
    path = BUILD / "jupyter_execute" / f"{request.param}.ipynb"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `make book` first")
    return request.param, nbformat.read(path, as_version=4)


def test_every_cell_ran_without_error_or_warning(executed):
    name, notebook = executed
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type != "code":
            continue
        assert cell.execution_count is not None, f"{name} cell {index} did not run"
        for output in cell.outputs:
            assert output.output_type != "error", f"{name} cell {index}: {output.get('ename')}"
            if output.output_type == "stream" and output.name == "stderr":
                pytest.fail(f"{name} cell {index} wrote to stderr: {output.text[:300]}")


def test_progress_bars_end_finished(executed):
    name, notebook = executed
    state = notebook.metadata.get("widgets", {}).get(
        "application/vnd.jupyter.widget-state+json", {}).get("state", {})
    bars = [m["state"] for m in state.values() if m["model_name"] == "FloatProgressModel"]
    for bar in bars:
        assert bar.get("bar_style") == "success" and bar["value"] == bar["max"], \
            f"{name}: a progress bar ends unfinished ({bar['value']}/{bar['max']})"


@pytest.mark.parametrize("chapter", _chapters(), ids=lambda c: c.split("/")[-1])
def test_pages_stay_light(chapter):
    page = BUILD / "html" / f"{chapter}.html"
    text = page.read_text()
    images = set(re.findall(r'src="\.\./(_images/[^"]+)"', text))
    weight = len(text.encode()) + sum((BUILD / "html" / image).stat().st_size for image in images)
    assert weight < PAGE_LIMIT, f"{chapter}: {weight / 1e6:.1f} MB"


def test_every_gif_is_a_file_on_its_page_with_the_alt_text_of_its_output(executed):
    name, notebook = executed
    shown = [re.fullmatch(r'<img src="data:image/gif;base64,([^"]+)" alt="([^"]+)" [^>]*>',
                          "".join(output["data"]["text/html"]))
             for cell in notebook.cells if cell.cell_type == "code"
             for output in cell.outputs if "text/html" in output.get("data", {})
             and "data:image/gif" in "".join(output["data"]["text/html"])]
    assert all(shown), f"{name}: a GIF output that is not sbrlib.show_gif's <img>"
    page = (BUILD / "html" / f"{name}.html").read_text()
    assert "data:image/gif" not in page, f"{name}: a GIF inlined in the page"
    on_page = {html.unescape(alt): digest for alt, digest in re.findall(
        r'<img alt="([^"]+)" src="\.\./_images/([0-9a-f]{64})\.gif"', page)}
    for gif in shown:
        alt, digest = html.unescape(gif[2]), hashlib.sha256(base64.b64decode(gif[1])).hexdigest()
        assert on_page.get(alt) == digest, f"{name}: GIF {alt!r} is not on the page as a file"
    assert len(on_page) == len(shown)


def test_widget_images_are_files_loaded_when_their_position_is_shown(executed):
    name, _ = executed
    page = (BUILD / "html" / f"{name}.html").read_text()
    assert "data:image/" not in page, f"{name}: an image inlined in the page"
    in_widgets = re.findall(r'<img\b[^>]*?src=\\"\.\./(_images/[^"\\]+)\\"([^>]*)>', page)
    for image, rest in in_widgets:
        assert (BUILD / "html" / image).is_file(), f"{name}: {image} is missing"
        assert 'loading=\\"lazy\\"' in rest, f"{name}: {image} loads before it is shown"


def test_every_gif_of_the_site_plays_once():
    gifs = {gif for page in (BUILD / "html" / "notebooks").glob("*.html")
            for gif in re.findall(r"_images/[0-9a-f]{64}\.gif", page.read_text())}
    assert gifs, "no GIF on the site"
    looping = [gif for gif in sorted(gifs) if b"NETSCAPE2.0" in (BUILD / "html" / gif).read_bytes()]
    assert not looping, f"GIFs that loop: {looping}"


@pytest.mark.parametrize("page", sorted((BUILD / "html").glob("**/*.html")) or [None],
                         ids=lambda p: p and p.name)
def test_a_page_loads_mathjax_only_if_it_has_maths_and_no_icon_script(page):
    if page is None:
        pytest.fail("no built site: run `make book` first")
    text = page.read_text()
    if {"_sources", "_static"} & set(page.parts) or page.name == "genindex.html":
        return
    assert ("tex-mml-chtml.js" in text) == ('class="math' in text), page.name
    assert "fontawesome.js" not in text, f"{page.name} loads Font Awesome's script"


def test_downloads_are_the_student_edition():
    archive = zipfile.ZipFile(BUILD / "html" / "learning-to-balance.zip")
    names = [name for name in archive.namelist() if name.endswith(".ipynb")]
    assert all(name.startswith("learning-to-balance/edition/") for name in names)
    for chapter in _chapters():
        original = nbformat.read(ROOT / f"{chapter}.ipynb", as_version=4)
        for student in (nbformat.reads(archive.read(next(n for n in names if n.endswith(
                f"/{Path(chapter).name}.ipynb"))).decode(), as_version=4),
                        nbformat.read(BUILD / "html" / "_sources" / f"{chapter}.ipynb",
                                      as_version=4)):
            declared = tuple(e.name for e in exercises_of(Path(chapter).name))
            assert problems(original, student, declared) == [], chapter
            assert not any(SOLUTION_TAG in c.metadata.get("tags", []) and
                           "NotImplementedError" not in c.source for c in student.cells)
    assert len(names) == len(_chapters())  # every chapter once


def test_every_citation_links_to_its_entry_labelled_by_author_and_year():
    site = BUILD / "html"
    references = (site / "book" / "references.html").read_text(encoding="utf-8")
    entries = set(re.findall(r'<div class="citation" id="([^"]+)"', references))
    labels = re.findall(r'<span class="label"><span class="fn-bracket">\[</span>(.*?)<span',
                        references)
    assert entries and len(labels) == len(entries)
    # "Ross et al. 2011", "Kingma and Ba 2015": the surnames and the year, not pybtex's "[RGB11]"
    assert all(re.fullmatch(r"\D+ \d{4}", label) for label in labels), labels
    cited = 0
    for page in sorted(site.glob("notebooks/*.html")) + [site / "book" / "glossary.html"]:
        for target in re.findall(r'href="(?:\.\./book/)?references\.html#([^"]+)"',
                                 page.read_text(encoding="utf-8")):
            assert target in entries, f"{page.name}: a citation links to #{target}, no entry"
            cited += 1
    assert cited >= 10  # the chapters' {cite:t} and {cite:p} roles


def test_every_page_links_to_run_it_yourself_which_offers_the_bundle():
    pages = [BUILD / "html" / f"{entry}.html" for entry in
             ["book/intro", *_chapters(), "book/glossary", "book/instructors", "book/references"]]
    for page in pages:
        menu = r'<a href="([^"]+)"[^>]*>(?:(?!</a>).)*Run it yourself'
        links = re.findall(menu, page.read_text(), re.S)
        assert links, f"{page.name}: no 'Run it yourself' in its download menu"
        assert all((page.parent / link).resolve() == BUILD / "html" / "book" / "run.html"
                   for link in links), f"{page.name}: {links}"
    intro = (BUILD / "html" / "book" / "intro.html").read_text()
    assert 'href="run.html"' in intro  # in its text too, not only in the menu
    run = (BUILD / "html" / "book" / "run.html").read_text()
    bundle, = set(re.findall(r'href="([^"]+\.zip)"', run))
    assert (BUILD / "html" / "book" / bundle).resolve() == \
        BUILD / "html" / "learning-to-balance.zip"
    assert "pip install -r requirements.txt" in run and "--index-url" in run  # the README in full
