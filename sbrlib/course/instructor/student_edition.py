"""The student edition: the notebooks with solutions stubbed, model answers removed, and a cell
for the student's answer under every question.

Authoring conventions this relies on (the tags and metadata keys are
:mod:`sbrlib.course.contract`'s):

- A code cell tagged ``solution`` holds the reference solution of an exercise, written as imports,
  functions and classes only. In the student edition each function keeps its signature and
  docstring and its body becomes ``raise NotImplementedError``; a class keeps its docstring and its
  methods are stubbed the same way.
- A markdown cell tagged ``answer`` holds a model answer (a ``{dropdown} Model answer`` block). The
  student edition drops it.
- A markdown cell holding a ``{admonition} Question`` block asks a question. In the student edition
  the cell after it is an answer cell: markdown, tagged ``your-answer``, with the question's number
  in the chapter (from 1) as ``metadata["sbrlib"]["question"]``, and as its text
  :data:`ANSWER_PROMPT` over two empty lines, where the student writes (:func:`answer_written`
  tells whether they did). The prompt says what to do in JupyterLab, where a double-click shows a
  markdown cell's text but leaves the notebook in command mode, in which keys are commands (A
  inserts a cell, M and Y change a cell's type): the click below the prompt's line puts the
  cursor on an empty line, in edit mode.
- The book's cross-references become plain text, since JupyterLab has no glossary or bibliography
  to resolve them: ``{term}`Adam``` becomes "Adam", ``{cite:t}`ross2011``` "Ross et al. (2011)"
  and ``{cite:p}`ross2011``` "(Ross et al., 2011)", from the bibliography the edition is given
  (:func:`citations`).
- Nothing outside the removed cells refers to them: :func:`problems` refuses an edition whose text
  names a removed block by its title ("model answer") or a name only a removed solution defines.
- The solution cells define exactly the chapter's declared exercises
  (:func:`sbrlib.course.student.checks.exercises_of`), and the chapter checks each of them with
  ``checks.check("NAME", NAME)``; :func:`problems` refuses an edition where that fails.

Every notebook of the edition records its chapter, the notebook's file stem, as
``metadata["sbrlib"]["chapter"]``, by which grading recognises a renamed file.

Usage: ``python -m sbrlib.course.instructor.student_edition notebooks _build/student``
"""

from __future__ import annotations

import argparse
import ast
import io
import re
import tokenize
import unicodedata
from pathlib import Path

import nbformat
from nbformat.v4 import new_markdown_cell

from sbrlib.course.contract import (
    ANSWER_TAG,
    CHAPTER_KEY,
    METADATA_KEY,
    QUESTION_KEY,
    SOLUTION_TAG,
    YOUR_ANSWER_TAG,
    tags,
)
from sbrlib.course.student.checks import EXERCISES, exercises_of

ANSWER_PROMPT = ("**Your answer.** *Double-click this cell, click below this line, write your "
                 "answer there, then press Shift+Enter.*")
STUB_LINE = 'raise NotImplementedError("Exercise: write this part, then run the check below.")'
_QUESTION = re.compile(r"\{admonition\}\s*Question")
_ROLE = re.compile(r"\{([a-z:-]+)\}`([^`]*)`")
_BIBTEX_ENTRY = re.compile(r"@\w+\{([^,\s]+),(.*?)\n\}", re.DOTALL)
_BLOCK_TITLE = re.compile(r"\{(?:dropdown|admonition)\}[ \t]*(\S[^\n]*)")


def _signature_and_docstring(node: ast.FunctionDef | ast.ClassDef, lines: list[str]) -> list[str]:
    """The source lines of a definition up to its body (decorators included), plus its docstring."""
    start = (node.decorator_list[0] if node.decorator_list else node).lineno
    first = node.body[0]
    kept = lines[start - 1:first.lineno - 1]
    if ast.get_docstring(node) is not None:
        kept += lines[first.lineno - 1:first.end_lineno]
    return kept


def _stub_function(node: ast.FunctionDef, lines: list[str]) -> list[str]:
    first = node.body[0]
    if first.lineno == node.lineno:
        raise ValueError(f"write the body of {node.name}() on its own lines so it can be stubbed")
    return _signature_and_docstring(node, lines) + [" " * first.col_offset + STUB_LINE]


def _stub_class(node: ast.ClassDef, lines: list[str]) -> list[str]:
    kept = _signature_and_docstring(node, lines)
    methods = [item for item in node.body if isinstance(item, ast.FunctionDef)]
    for method in methods:
        kept += [""] + _stub_function(method, lines)
    if not methods and ast.get_docstring(node) is None:
        kept.append(" " * node.body[0].col_offset + "pass")
    return kept


def stub_source(source: str) -> str:
    """The student's version of a solution cell: imports kept, every body replaced by a stub.

    Raises:
        ValueError: the cell holds a statement other than an import, a function or a class.
    """
    lines = source.splitlines()
    tree = ast.parse(source)
    out: list[str] = []
    for node in tree.body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            out += lines[node.lineno - 1:node.end_lineno]
        elif isinstance(node, ast.FunctionDef):
            out += ([""] if out else []) + _stub_function(node, lines)
        elif isinstance(node, ast.ClassDef):
            out += ([""] if out else []) + _stub_class(node, lines)
        else:
            raise ValueError(
                f"line {node.lineno}: a solution cell may hold only imports, functions and "
                f"classes, found {type(node).__name__}")
    return "\n".join(out)


def is_question(cell) -> bool:
    """True for a markdown cell that asks one of the chapter's questions."""
    return cell.cell_type == "markdown" and bool(_QUESTION.search(cell.source))


def answer_cell(question: int) -> nbformat.NotebookNode:
    """The student's answer cell for the chapter's question number ``question`` (from 1)."""
    # a fixed id, so that the same chapter makes the same edition, byte for byte
    return new_markdown_cell(ANSWER_PROMPT + "\n\n", id=f"your-answer-{question}",
                             metadata={"tags": [YOUR_ANSWER_TAG],
                                       METADATA_KEY: {QUESTION_KEY: question}})


def answer_written(cell) -> bool:
    """True when an answer cell holds text of the student's own beside the prompt (a line that
    begins as the prompt does, however its end was edited, is the prompt)."""
    opening = ANSWER_PROMPT.split("*", 3)[2]  # "Your answer."
    return any(line.strip() and opening not in line for line in cell.source.splitlines())


def citations(bibliography: Path) -> dict[str, tuple[str, str]]:
    """Each BibTeX entry of the file ``bibliography`` by its key: (authors, year), the authors as
    the book's author-year style names them ("Ross et al.", "Kingma and Ba", "Thomas")."""
    found = {}
    for key, body in _BIBTEX_ENTRY.findall(bibliography.read_text(encoding="utf-8")):
        fields = dict(re.findall(r"(\w+)\s*=\s*\{(.*?)\}\s*,?\s*$", body, re.MULTILINE))
        names = _plain_tex(fields.get("author", ""))
        surnames = [name.split(",")[0].strip() for name in names.split(" and ")]
        authors = (surnames[0] if len(surnames) == 1 else " and ".join(surnames)
                   if len(surnames) == 2 else f"{surnames[0]} et al.")
        found[key] = (authors, fields.get("year", ""))
    return found


_ACCENTS = {"'": "\u0301", "`": "\u0300", '"': "\u0308", "^": "\u0302", "~": "\u0303"}


def _plain_tex(text: str) -> str:
    """BibTeX's accents as letters ({\\'e} -> é) and its braces dropped."""
    accented = re.sub(r"\{?\\(['`\"^~])\{?(\w)\}?\}?",
                      lambda m: unicodedata.normalize("NFC", m.group(2) + _ACCENTS[m.group(1)]),
                      text)
    return accented.replace("{", "").replace("}", "")


def plain_roles(text: str, cited: dict[str, tuple[str, str]]) -> str:
    """``text`` with every MyST role written out as plain text (see the module's docstring); a
    citation of a key ``cited`` lacks keeps the key."""
    def plain(match: re.Match) -> str:
        role, body = match.groups()
        if role in ("cite:t", "cite:p") and body in cited:
            authors, year = cited[body]
            return f"{authors} ({year})" if role == "cite:t" else f"({authors}, {year})"
        explicit = re.fullmatch(r"(.+?)\s*<[^<>]+>", body)  # {term}`text <target>`
        return explicit.group(1) if explicit else body

    return _ROLE.sub(plain, text)


def make_student_notebook(notebook: nbformat.NotebookNode, chapter: str = "",
                          cited: dict[str, tuple[str, str]] | None = None
                          ) -> nbformat.NotebookNode:
    """A copy of ``notebook`` with solution cells stubbed, answer cells dropped, an answer cell
    under every question, the book's roles in plain text (citations from ``cited``, see
    :func:`citations`), outputs cleared, and ``chapter`` recorded in its metadata."""
    student = nbformat.from_dict(notebook)
    cells = []
    for cell in student.cells:
        if ANSWER_TAG in tags(cell):
            continue
        if cell.cell_type == "markdown":
            cell.source = plain_roles(cell.source, cited or {})
        if cell.cell_type == "code":
            if SOLUTION_TAG in tags(cell):
                cell.source = stub_source(cell.source)
            cell.outputs = []
            cell.execution_count = None
        cells.append(cell)
        if is_question(cell):
            cells.append(answer_cell(sum(map(is_question, cells))))
    student.cells = cells
    student.metadata[METADATA_KEY] = {CHAPTER_KEY: chapter}
    nbformat.validate(student)
    return student


def check_calls(cells) -> list[str]:
    """The exercises that the code cells among ``cells`` check, ``checks.check("NAME", ...)``,
    in order (a cell that is no valid Python checks none)."""
    found = []
    for cell in cells:
        if cell.cell_type != "code":
            continue
        try:
            tree = ast.parse(_python(cell.source))
        except SyntaxError:
            continue
        found += [node.args[0].value for node in ast.walk(tree)
                  if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                  and node.func.attr == "check" and isinstance(node.func.value, ast.Name)
                  and node.func.value.id == "checks" and node.args
                  and isinstance(node.args[0], ast.Constant)
                  and isinstance(node.args[0].value, str)]
    return found


def defined_names(source: str) -> set[str]:
    """The functions and classes a cell's source defines at its top level (a solution cell's
    are the exercise's names)."""
    return {node.name for node in ast.parse(source).body
            if isinstance(node, ast.FunctionDef | ast.ClassDef)}


def _solution_lines(source: str) -> set[str]:
    """The lines of a solution that its stub does not keep and that say something: not blank,
    not a comment, not brackets alone (a ``)`` closing a call is in many cells)."""
    kept = {line.strip() for line in stub_source(source).splitlines()}
    return {line.strip() for line in source.splitlines()
            if any(c.isalnum() for c in line) and line.strip() not in kept
            and not line.strip().startswith("#")}


def problems(original: nbformat.NotebookNode, student: nbformat.NotebookNode,
             exercises: tuple[str, ...]) -> list[str]:
    """What is wrong with a student edition of ``original``, a chapter whose declared exercises
    are called ``exercises``: an empty list when nothing is."""
    found = []
    solutions = [c.source for c in original.cells if SOLUTION_TAG in tags(c)]
    student_code = "\n".join(c.source for c in student.cells if c.cell_type == "code")
    student_text = "\n".join(c.source for c in student.cells)
    if any(ANSWER_TAG in tags(c) for c in student.cells) or "Model answer" in student_text:
        found.append("a model answer survives")
    student_lines = {line.strip() for line in student_code.splitlines()}
    for source in solutions:
        leaked = sorted(_solution_lines(source) & student_lines - {"return", "pass"})
        if leaked:
            found.append(f"solution code survives: {leaked[:3]}")
    defined = set()
    for cell in student.cells:
        if cell.cell_type == "code":
            defined |= defined_names(cell.source)
    expected = set().union(*(defined_names(s) for s in solutions)) if solutions else set()
    if expected - defined:
        found.append(f"no stub left for {sorted(expected - defined)}")
    # an exercise on a saved file has no solution cell of its own, only the function (if any)
    # that makes the file
    written = {EXERCISES[name].made_by if name in EXERCISES and EXERCISES[name].file else name
               for name in exercises} - {None}
    if expected != written:
        found.append(f"the solution cells define {sorted(expected)}, the chapter's exercises "
                     f"are {sorted(written)}")
    calls = check_calls(original.cells)
    unchecked = [name for name in exercises if name not in calls]
    if unchecked:
        found.append(f"no checks.check of {unchecked}")
    if check_calls(student.cells) != calls:
        found.append("the checks differ from the original notebook's")
    for index, cell in enumerate(student.cells):
        if is_question(cell):
            following = student.cells[index + 1] if index + 1 < len(student.cells) else None
            if following is None or YOUR_ANSWER_TAG not in tags(following):
                found.append(f"no answer cell under the question in cell {index}")
    found += _references_to_removed(original, student)
    roles = sorted({m.group(0) for c in student.cells if c.cell_type == "markdown"
                    for m in _ROLE.finditer(c.source)})
    if roles:
        found.append(f"roles JupyterLab cannot resolve survive: {roles[:3]}")
    return found


def _references_to_removed(original, student) -> list[str]:
    """Where the edition's text refers to what it removed: the title of a removed block ("Model
    answer", in any case) anywhere; or a name that only a removed solution's body defines, in
    backticks in a markdown cell or as a name-like word (with an underscore) in a comment."""
    removed = [c for c in original.cells if ANSWER_TAG in tags(c)]
    titles = {title.strip().lower() for c in removed for title in _BLOCK_TITLE.findall(c.source)}
    code = [c.source for c in student.cells if c.cell_type == "code"]
    kept = set().union(set(), *map(_kept_names, code))
    solution_only = set().union(set(), *(_kept_names(c.source) for c in original.cells
                                         if SOLUTION_TAG in tags(c))) - kept
    found = []
    for index, cell in enumerate(student.cells):
        if YOUR_ANSWER_TAG in tags(cell):
            continue
        found += [f"cell {index} refers to a removed {title!r}" for title in sorted(titles)
                  if title in cell.source.lower()]
        if cell.cell_type == "markdown":
            named = set(re.findall(r"`([A-Za-z_]\w*)`", cell.source))
        else:
            named = {word for word in re.findall(r"\w+", _comments(cell.source))
                     if "_" in word.strip("_")}
        found += [f"cell {index} names `{name}`, which only a removed solution defines"
                  for name in sorted(named & solution_only)]
    return found


def _python(source: str) -> str:
    """A code cell's source with its IPython magics and shell lines blanked."""
    return "\n".join("" if line.lstrip().startswith(("%", "!")) else line
                     for line in source.splitlines())


def _kept_names(source: str) -> set[str]:
    """The names a code cell's Python binds, uses or defines (its arguments, attributes,
    functions and classes included), and the words of its strings (docstrings)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(_python(source))):
        if isinstance(node, ast.Name):
            names.add(node.id)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
        elif isinstance(node, ast.Attribute):
            names.add(node.attr)
        elif isinstance(node, ast.FunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.alias):  # an import binds its name
            names.add((node.asname or node.name).split(".")[0])
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            names |= set(re.findall(r"\w+", node.value))
    return names


def _comments(source: str) -> str:
    """The text of a code cell's comments."""
    tokens = tokenize.generate_tokens(io.StringIO(_python(source)).readline)
    return "\n".join(token.string for token in tokens if token.type == tokenize.COMMENT)


#: the book's bibliography, beside the notebooks' folder in the repository
BIBLIOGRAPHY = Path("book") / "references.bib"


def edition_of(path: Path, cited: dict[str, tuple[str, str]]) -> nbformat.NotebookNode:
    """The student edition of the chapter notebook at ``path``, its citations from ``cited``.

    Raises:
        ValueError: the edition has :func:`problems` (named in the message).
    """
    original = nbformat.read(path, as_version=4)
    student = make_student_notebook(original, chapter=path.stem, cited=cited)
    issues = problems(original, student, tuple(e.name for e in exercises_of(path.stem)))
    if issues:
        raise ValueError(f"{path.name}: " + "; ".join(issues))
    return student


def write_student_edition(source_dir: Path, target_dir: Path,
                          bibliography: Path | None = None) -> list[Path]:
    """Write the student edition of every notebook in ``source_dir`` into ``target_dir``, its
    citations from ``bibliography`` (default: :data:`BIBLIOGRAPHY` beside ``source_dir``)."""
    bibliography = bibliography or source_dir.resolve().parent / BIBLIOGRAPHY
    cited = citations(bibliography) if bibliography.exists() else {}
    target_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(source_dir.glob("*.ipynb")):
        nbformat.write(edition_of(path, cited), target_dir / path.name)
        written.append(target_dir / path.name)
    return written


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])  # its first paragraph
    parser.add_argument("source", type=Path, help="folder of the course notebooks")
    parser.add_argument("target", type=Path, help="folder to write the student edition into")
    args = parser.parse_args(argv)
    for path in write_student_edition(args.source, args.target):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
