"""The student edition: the notebooks with solutions stubbed and model answers removed.

Authoring conventions this relies on (see the README):

- A code cell tagged ``solution`` holds the reference solution of an exercise, written as imports,
  functions and classes only. In the student edition each function keeps its signature and
  docstring and its body becomes ``raise NotImplementedError``; a class keeps its docstring and its
  methods are stubbed the same way.
- A markdown cell tagged ``answer`` holds a model answer (a ``{dropdown} Model answer`` block). The
  student edition drops it.

Usage: ``python -m sbrlib.course.student_edition notebooks _build/student``
"""

from __future__ import annotations

import argparse
import ast
import re
from pathlib import Path

import nbformat

SOLUTION_TAG = "solution"
ANSWER_TAG = "answer"
STUB_LINE = 'raise NotImplementedError("Exercise: write this part, then run the check below.")'
_CHECKER_CALL = re.compile(r"checks\.(check_\w+)\(")


def _tags(cell) -> list[str]:
    return cell.get("metadata", {}).get("tags", [])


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


def make_student_notebook(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """A copy of ``notebook`` with solution cells stubbed, answer cells dropped, outputs cleared."""
    student = nbformat.from_dict(notebook)
    cells = []
    for cell in student.cells:
        tags = _tags(cell)
        if ANSWER_TAG in tags:
            continue
        if cell.cell_type == "code":
            if SOLUTION_TAG in tags:
                cell.source = stub_source(cell.source)
            cell.outputs = []
            cell.execution_count = None
        cells.append(cell)
    student.cells = cells
    nbformat.validate(student)
    return student


def _defined_names(source: str) -> set[str]:
    return {node.name for node in ast.parse(source).body
            if isinstance(node, ast.FunctionDef | ast.ClassDef)}


def _solution_lines(source: str) -> set[str]:
    """The non-blank lines of a solution that its stub does not keep."""
    kept = {line.strip() for line in stub_source(source).splitlines()}
    return {line.strip() for line in source.splitlines()
            if line.strip() and line.strip() not in kept and not line.strip().startswith("#")}


def problems(original: nbformat.NotebookNode, student: nbformat.NotebookNode) -> list[str]:
    """What is wrong with a student edition of ``original``: an empty list when nothing is."""
    found = []
    solutions = [c.source for c in original.cells if SOLUTION_TAG in _tags(c)]
    student_code = "\n".join(c.source for c in student.cells if c.cell_type == "code")
    student_text = "\n".join(c.source for c in student.cells)
    if any(ANSWER_TAG in _tags(c) for c in student.cells) or "Model answer" in student_text:
        found.append("a model answer survives")
    student_lines = {line.strip() for line in student_code.splitlines()}
    for source in solutions:
        leaked = sorted(_solution_lines(source) & student_lines - {"return", "pass"})
        if leaked:
            found.append(f"solution code survives: {leaked[:3]}")
    defined = set()
    for cell in student.cells:
        if cell.cell_type == "code":
            defined |= _defined_names(cell.source)
    expected = set().union(*(_defined_names(s) for s in solutions)) if solutions else set()
    if expected - defined:
        found.append(f"no stub left for {sorted(expected - defined)}")
    checker_calls = [m for c in original.cells if c.cell_type == "code"
                     for m in _CHECKER_CALL.findall(c.source)]
    if len(checker_calls) < len(solutions):
        found.append(f"{len(solutions)} solution cells but only {len(checker_calls)} checker calls")
    student_calls = [m for c in student.cells if c.cell_type == "code"
                     for m in _CHECKER_CALL.findall(c.source)]
    if student_calls != checker_calls:
        found.append("the checker calls differ from the original notebook's")
    return found


def write_student_edition(source_dir: Path, target_dir: Path) -> list[Path]:
    """Write the student edition of every notebook in ``source_dir`` into ``target_dir``."""
    target_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(source_dir.glob("*.ipynb")):
        original = nbformat.read(path, as_version=4)
        student = make_student_notebook(original)
        issues = problems(original, student)
        if issues:
            raise ValueError(f"{path.name}: " + "; ".join(issues))
        nbformat.write(student, target_dir / path.name)
        written.append(target_dir / path.name)
    return written


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=Path, help="folder of the course notebooks")
    parser.add_argument("target", type=Path, help="folder to write the student edition into")
    args = parser.parse_args(argv)
    for path in write_student_edition(args.source, args.target):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
