"""What grading tells the instructor about a notebook's code, beside the verdicts: where a
solution uses the sbrlib function it is graded against, and where the code patches a module.

A verdict comes from calling the student's function; a function that hands the work to sbrlib's
reference passes like one written by hand. :func:`flags` reads the submitted notebook's code (it
runs nothing) and says, for the instructor to decide:

- ``uses sbrlib's NAME``: the code that defines an exercise (its ``def`` or ``class``, a
  top-level assignment or import of its name, and the notebook's own functions and classes these
  use, followed through) names one of the exercise's references (a name, an attribute, an
  import), or imports the exercise's name from sbrlib;
- ``patches MODULE.NAME``: a cell assigns to or deletes an attribute of an imported module, or
  calls ``setattr``/``delattr`` on one, or writes ``sys.modules``: the way to replace a check or
  a helper of sbrlib's.

Each flag names the code cell, counted from 1 among the code cells.
"""

from __future__ import annotations

import ast
import threading
from collections.abc import Iterator

from sbrlib.course.student.checks.exercise import Exercise


def _python(source: str) -> str:
    """A code cell's source with its IPython magics and shell lines blanked."""
    return "\n".join("" if line.lstrip().startswith(("%", "!")) else line
                     for line in source.splitlines())


def _cells(nb) -> Iterator[tuple[int, ast.Module]]:
    """Each code cell's number (from 1) and syntax tree; cells that do not parse are left out."""
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    for number, cell in enumerate(code, start=1):
        try:
            yield number, ast.parse(_python(cell.source))
        except (SyntaxError, ValueError):
            continue


def _bound_names(node: ast.stmt) -> set[str]:
    """The names a top-level statement binds."""
    if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
        return {node.name}
    if isinstance(node, ast.Import | ast.ImportFrom):
        return {(alias.asname or alias.name).split(".")[0] for alias in node.names}
    targets = node.targets if isinstance(node, ast.Assign) else (
        [node.target] if isinstance(node, ast.AnnAssign | ast.AugAssign) else [])
    return {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}


def _uses(node: ast.AST, references: set[str]) -> list[str]:
    """The references a piece of code names, as a name (not one of its own local variables), an
    attribute or an import."""
    own = {inner.arg for inner in ast.walk(node) if isinstance(inner, ast.arg)} | {
        inner.id for inner in ast.walk(node)
        if isinstance(inner, ast.Name) and isinstance(inner.ctx, ast.Store)}
    if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
        own = set()  # a top-level statement's names are the notebook's
    found = []
    for inner in ast.walk(node):
        if isinstance(inner, ast.Name) and inner.id in references and inner.id not in own:
            found.append(inner.id)
        elif isinstance(inner, ast.Attribute) and inner.attr in references:
            found.append(inner.attr)
        elif isinstance(inner, ast.ImportFrom):
            found += [alias.name for alias in inner.names if alias.name in references]
    return found


def _imports_from_sbrlib(node: ast.stmt, name: str) -> bool:
    return (isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "sbrlib"
            and any((alias.asname or alias.name) == name for alias in node.names))


def _is_code(node: ast.stmt) -> bool:
    """A function, a class, or a name given to another name (``helper = other``)."""
    return isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef) or (
        isinstance(node, ast.Assign) and isinstance(node.value, ast.Name | ast.Attribute))


def _reference_uses(trees: list[tuple[int, ast.Module]], exercise: Exercise) -> list[str]:
    definitions: dict[str, list[tuple[int, ast.stmt]]] = {}
    for number, tree in trees:
        for node in tree.body:
            for name in _bound_names(node):
                definitions.setdefault(name, []).append((number, node))
    references = set(exercise.references) - {exercise.name}
    found, seen, todo = [], set(), [exercise.name]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for number, node in definitions.get(name, []):
            if _imports_from_sbrlib(node, exercise.name):
                found.append(f"{exercise.name} is sbrlib's own (code cell {number})")
            elif name == exercise.name or _is_code(node):
                found += [f"{exercise.name} uses sbrlib's {used} (code cell {number})"
                          for used in dict.fromkeys(_uses(node, references))]
                todo += [n.id for n in ast.walk(node)
                         if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)]
    return list(dict.fromkeys(found))


def _patches(trees: list[tuple[int, ast.Module]]) -> list[str]:
    modules = {(alias.asname or alias.name).split(".")[0]
               for _, tree in trees for node in ast.walk(tree)
               if isinstance(node, ast.Import | ast.ImportFrom)
               for alias in node.names
               if isinstance(node, ast.Import) or alias.name[:1].islower()}
    found = []
    for number, tree in trees:
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Assign | ast.Delete):
                targets = node.targets
            elif isinstance(node, ast.AugAssign | ast.AnnAssign):
                targets = [node.target]
            elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                  and node.func.id in ("setattr", "delattr") and len(node.args) >= 2):
                name = node.args[1]
                targets = [ast.Attribute(value=node.args[0], attr=name.value if isinstance(
                    name, ast.Constant) and isinstance(name.value, str) else "(a name)")]
            for target in targets:
                where = _patched(target, modules)
                if where:
                    found.append(f"patches {where} (code cell {number})")
    return list(dict.fromkeys(found))


def _patched(target: ast.AST, modules: set[str]) -> str | None:
    """The module attribute (or ``sys.modules`` entry) an assignment target replaces, if any."""
    if isinstance(target, ast.Subscript):
        base = target.value
        if isinstance(base, ast.Attribute) and base.attr == "modules" and \
                isinstance(base.value, ast.Name) and base.value.id == "sys":
            return "sys.modules"
        return None
    if not isinstance(target, ast.Attribute):
        return None
    root = target.value
    while isinstance(root, ast.Attribute):
        root = root.value
    if isinstance(root, ast.Name) and root.id in modules:
        return ast.unparse(target)
    return None


#: CPython 3.11's ast.parse is not safe in threads side by side ("AST constructor recursion depth
#: mismatch", python/cpython#106905), and grading reads its notebooks in threads
_PARSING = threading.Lock()


def flags(nb, exercises: tuple[Exercise, ...]) -> list[str]:
    """The flags of a notebook's code (see the module's docstring), in order."""
    with _PARSING:
        trees = list(_cells(nb))
    found = [flag for exercise in exercises for flag in _reference_uses(trees, exercise)]
    return found + _patches(trees)
