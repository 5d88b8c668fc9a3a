"""The student edition: solutions stubbed, model answers gone, every checker left a stub to call."""

import ast
import re
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from sbrlib.course.contract import YOUR_ANSWER_TAG
from sbrlib.course.instructor.student_edition import (
    ANSWER_PROMPT,
    BIBLIOGRAPHY,
    STUB_LINE,
    answer_written,
    citations,
    defined_names,
    is_question,
    main,
    make_student_notebook,
    plain_roles,
    problems,
    stub_source,
    write_student_edition,
)
from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student.checks import exercises_of

ROOT = Path(__file__).resolve().parents[3]
NOTEBOOKS = chapter_notebooks()

SOLUTION = '''import math


def area(radius):
    """Area of a circle of ``radius`` metres, in m^2."""
    squared = radius ** 2
    return math.pi * squared


class Counter:
    """Counts calls."""

    def __init__(self):
        self.calls = 0

    def __call__(self):
        self.calls += 1
        return self.calls
'''


def test_stub_keeps_imports_signatures_and_docstrings():
    stub = stub_source(SOLUTION)
    assert stub == f'''import math

def area(radius):
    """Area of a circle of ``radius`` metres, in m^2."""
    {STUB_LINE}

class Counter:
    """Counts calls."""

    def __init__(self):
        {STUB_LINE}

    def __call__(self):
        {STUB_LINE}'''
    namespace = {}
    exec(compile(stub, "stub", "exec"), namespace)
    with pytest.raises(NotImplementedError):
        namespace["area"](1.0)


def test_a_solution_cell_with_other_statements_is_refused():
    with pytest.raises(ValueError, match="only imports, functions and classes"):
        stub_source("x = 42\n")


TINY = ("area", "Counter")  # what the tiny notebook's solution defines
QUESTION = "```{admonition} Question\nWhy square the radius?\n```"


def _tiny_notebook(after_the_answer: str = "Next, the volume."):
    solution = new_code_cell(SOLUTION, metadata={"tags": ["solution"]})
    answer = new_markdown_cell("````{dropdown} Model answer\nBecause `squared` is r^2.\n````",
                               metadata={"tags": ["answer"]})
    return new_notebook(cells=[new_markdown_cell("# Tiny"), solution,
                               new_code_cell('checks.check("area", area)\n'
                                             'checks.check("Counter", Counter)'),
                               new_markdown_cell(QUESTION), answer,
                               new_markdown_cell(after_the_answer)])


def test_tiny_notebook_edition():
    original = _tiny_notebook()
    student = make_student_notebook(original, chapter="00_tiny")
    assert [c.cell_type for c in student.cells] == ["markdown", "code", "code", "markdown",
                                                    "markdown", "markdown"]
    assert "squared" not in student.cells[1].source
    answer = student.cells[4]  # where the model answer was, under its question
    assert answer.source == ANSWER_PROMPT + "\n\n"  # the empty lines below it, to click on
    assert answer.metadata.tags == [YOUR_ANSWER_TAG]
    assert answer.metadata.sbrlib == {"question": 1}
    assert student.metadata.sbrlib == {"chapter": "00_tiny"}
    assert problems(original, student, TINY) == []


def test_an_answer_is_written_when_the_cell_holds_more_than_the_prompt():
    cell = make_student_notebook(_tiny_notebook()).cells[4]
    assert not answer_written(cell)
    cell.source = ANSWER_PROMPT + "\n\n  \n"
    assert not answer_written(cell)
    cell.source = ANSWER_PROMPT + "\n\nSo that area grows with r^2."
    assert answer_written(cell)
    cell.source = "I deleted the prompt and wrote this."
    assert answer_written(cell)
    cell.source = ANSWER_PROMPT.replace("then press", "press")  # a prompt edited, nothing more
    assert not answer_written(cell)


def test_a_comment_that_names_what_only_a_removed_solution_defines_is_refused():
    solution = new_code_cell("def f(x):\n    best_next = x + 1\n    return best_next",
                             metadata={"tags": ["solution"]})
    original = new_notebook(cells=[solution, new_code_cell('checks.check("f", f)'),
                                   new_code_cell("y = 2  # as best_next did above")])
    assert problems(original, make_student_notebook(original), ("f",)) == [
        "cell 2 names `best_next`, which only a removed solution defines"]


def test_the_same_chapters_make_the_same_edition_byte_for_byte(tmp_path):
    (tmp_path / "in").mkdir()
    tiny = _tiny_notebook()
    tiny.cells = [c for c in tiny.cells if c.cell_type == "markdown"]  # no exercise declared
    nbformat.write(tiny, tmp_path / "in" / "00_tiny.ipynb")
    [first] = write_student_edition(tmp_path / "in", tmp_path / "a")
    [second] = write_student_edition(tmp_path / "in", tmp_path / "b")
    assert first.read_bytes() == second.read_bytes()  # so a workspace sees no change


@pytest.mark.parametrize("sentence", [
    "As the MODEL ANSWER above says, area grows fast.",  # the removed block's title, any case
    "The variable `squared` holds r^2.",  # a name only the removed solution's body defines
])
def test_a_sentence_that_refers_to_removed_content_is_refused(sentence):
    original = _tiny_notebook(after_the_answer=sentence)
    found = problems(original, make_student_notebook(original), TINY)
    assert len(found) == 1 and "cell 5" in found[0], found


def test_a_question_without_its_answer_cell_is_refused():
    original = _tiny_notebook()
    student = make_student_notebook(original)
    del student.cells[4]
    assert "no answer cell under the question in cell 3" in problems(original, student, TINY)


def test_problems_finds_a_leak_and_a_missing_stub():
    original = _tiny_notebook()
    leaky = nbformat.from_dict(original)
    assert "a model answer survives" in problems(original, leaky, TINY)
    assert any("solution code survives" in p for p in problems(original, leaky, TINY))
    no_stub = make_student_notebook(original)
    no_stub.cells[1].source = "import math"
    assert any("no stub left for ['Counter', 'area']" in p
               for p in problems(original, no_stub, TINY))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_course_notebooks(path, tmp_path):
    original = nbformat.read(path, as_version=4)
    (tmp_path / "in").mkdir()
    nbformat.write(original, tmp_path / "in" / path.name)
    [written] = write_student_edition(tmp_path / "in", tmp_path / "out",
                                      bibliography=ROOT / BIBLIOGRAPHY)
    student = nbformat.read(written, as_version=4)
    nbformat.validate(student)
    text = "\n".join(c.source for c in student.cells if c.cell_type == "markdown")
    assert "{cite" not in text and "{term}" not in text
    assert [c.source for c in student.cells if "NBVAL" in c.source] == []  # no test machinery
    assert problems(original, student, tuple(e.name for e in exercises_of(path.stem))) == []
    solutions = [c for c in original.cells if "solution" in c.metadata.get("tags", [])]
    assert solutions, f"{path.name} has no exercise"
    stubs = [c for c in student.cells if STUB_LINE in c.source]
    assert len(stubs) == len(solutions)
    for cell in student.cells:
        if cell.cell_type == "code":
            ast.parse(cell.source.replace("%", "#"))  # every cell is still valid Python
    questions = [i for i, c in enumerate(student.cells) if is_question(c)]
    assert questions, f"{path.name} asks no question"
    assert all(YOUR_ANSWER_TAG in student.cells[i + 1].metadata.tags for i in questions)
    assert len(student.cells) == len(original.cells) + len(questions) - sum(
        "answer" in c.metadata.get("tags", []) for c in original.cells)
    assert student.metadata.sbrlib == {"chapter": path.stem}


def _loaded_names(source: str) -> set[str]:
    tree = ast.parse("\n".join("" if line.lstrip().startswith("%") else line
                               for line in source.splitlines()))
    return {node.id for node in ast.walk(tree)
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load)}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_no_cell_but_its_check_calls_an_exercise_unguarded(path):
    """So that Run All on the untouched edition never reaches a stub: outside its check, an
    exercise is used only in a cell that first asks ``checks.is_written`` or ``checks.passes``
    about it (the browser tests and ``benchmarks/chapter_times.py --student`` run the chapters
    themselves), or in a function of that cell which that cell passes to one of them."""
    original = nbformat.read(path, as_version=4)
    exercises = set().union(*(defined_names(c.source) for c in original.cells
                              if "solution" in c.metadata.get("tags", [])))
    unguarded = []
    for index, cell in enumerate(original.cells):
        if cell.cell_type != "code" or "solution" in cell.metadata.get("tags", []):
            continue
        tries = {node.name: _loaded_names(ast.unparse(node)) for node in
                 ast.parse(cell.source).body if isinstance(node, ast.FunctionDef)}
        for name in sorted(_loaded_names(cell.source) & exercises):
            checked = re.search(rf'checks\.check\("{name}", {name}\)', cell.source)
            guards = [name] + [tried for tried, used in tries.items() if name in used]
            if not checked and not any(
                    re.search(rf'is_written\(\s*{g}\b|passes\(\s*"{g}", {g}\b', cell.source)
                    for g in guards):
                unguarded.append(f"cell {index} uses {name}")
    assert unguarded == []


BIBTEX = r"""@inproceedings{ross2011,
  author    = {Ross, St{\'e}phane and Gordon, Geoffrey and Bagnell, Drew},
  title     = {A Reduction of Imitation Learning},
  year      = {2011}
}

@inproceedings{kingma2015,
  author    = {Kingma, Diederik P. and Ba, Jimmy},
  year      = {2015}
}

@book{thomas2014,
  author = {Thomas, Philip},
  year   = {2014}
}
"""


def test_the_books_roles_become_plain_text(tmp_path):
    (tmp_path / "refs.bib").write_text(BIBTEX)
    cited = citations(tmp_path / "refs.bib")
    assert cited == {"ross2011": ("Ross et al.", "2011"), "kingma2015": ("Kingma and Ba", "2015"),
                     "thomas2014": ("Thomas", "2014")}
    text = ("{cite:t}`ross2011` and {cite:p}`kingma2015`; an {term}`epoch`, a "
            "{term}`log-softmax <softmax>`, {cite:p}`unknown2020`")
    assert plain_roles(text, cited) == ("Ross et al. (2011) and (Kingma and Ba, 2015); an epoch, "
                                        "a log-softmax, unknown2020")
    original = new_notebook(cells=[new_markdown_cell("As {term}`Adam` does.")])
    student = make_student_notebook(original)
    assert student.cells[0].source == "As Adam does." and problems(original, student, ()) == []
    student.cells[0].source = original.cells[0].source
    assert problems(original, student, ()) == [
        "roles JupyterLab cannot resolve survive: ['{term}`Adam`']"]


def test_a_bracket_that_closes_a_call_elsewhere_is_no_leak():
    original = _tiny_notebook()
    original.cells[1].source += "\n\n\ndef total(values):\n    return sum(\n        values\n    )"
    original.cells += [nbformat.v4.new_code_cell('checks.check("total", total)'),
                       nbformat.v4.new_code_cell("print(\n    1\n)")]
    student = make_student_notebook(original)
    assert problems(original, student, TINY + ("total",)) == []
    student.cells[-1].source += "\nvalues"  # a line of the solution's body, leaked
    assert any("solution code survives: ['values']" in p
               for p in problems(original, student, TINY + ("total",)))


def test_the_help_describes_the_command_in_a_whole_sentence(help_description):
    assert help_description(main) == (
        "The student edition: the notebooks with solutions stubbed, model answers removed, "
        "and a cell for the student's answer under every question.")
