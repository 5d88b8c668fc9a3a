"""A student's answer to one case of an exercise, as plain data.

:func:`answer` calls a student's function on one case, through the exercise's ``call``, and
writes what came back as an *answer*, a dict of plain data:

- ``{"value": DATA}``: what the call returned, as :func:`to_data` writes it;
- ``{"raised": "TypeError", "message": "...", "where": [[function, line number, line], ...]}``:
  the exception it raised, with the frames of the student's own code (none of sbrlib's, the
  installed libraries' or this module's), innermost last.

The check in the notebook reads answers in the student's kernel; grading reads them back from
the kernel of the executed notebook and judges them in its own process. For that, this module
stands alone: it imports only the standard library (numpy and torch only to convert their
values), so that grading can run its source, and the exercises' ``call`` functions, from their
text in a namespace of their own (:func:`answers_to`), untouched by whatever a notebook's cells
replaced in sbrlib.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import traceback

#: how deep to_data follows nested lists and dicts
MAX_DEPTH = 12
#: the longest exception message an answer keeps, in characters
MAX_MESSAGE = 500


def to_data(value, depth: int = 0):
    """``value`` as JSON-able data: None, bools, ints, floats and strings as they are; tuples and
    lists as lists, dicts as dicts with string keys; numpy and torch arrays as nested lists of
    numbers and their scalars as Python numbers; anything else as the text ``"<TYPE object>"``.
    """
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if depth >= MAX_DEPTH:
        return "<nested too deep>"
    kind = type(value)
    if kind.__module__ == "torch" and kind.__name__ == "Tensor":
        value = value.detach().cpu().numpy()
        kind = type(value)
    if kind.__module__ == "numpy" and hasattr(value, "tolist"):
        return to_data(value.tolist(), depth + 1)
    if isinstance(value, list | tuple):
        return [to_data(item, depth + 1) for item in value]
    if isinstance(value, dict):
        return {str(key): to_data(item, depth + 1) for key, item in value.items()}
    return f"<{kind.__name__} object>"


def _library_paths() -> tuple[str, ...]:
    """Where code that is not the student's lives: sbrlib, the Python installation, this module."""
    paths = {sys.prefix, sys.base_prefix, sys.exec_prefix, __file__, "<frozen"}
    sbrlib = sys.modules.get("sbrlib")
    if getattr(sbrlib, "__file__", None):
        paths.add(os.path.dirname(sbrlib.__file__))
    return tuple(paths)


def raised(error: BaseException) -> dict:
    """The answer for an exception (see the module's docstring)."""
    libraries = _library_paths()
    where = [[frame.name, frame.lineno or 0, frame.line or ""]
             for frame in traceback.extract_tb(error.__traceback__)
             if not frame.filename.startswith(libraries)]
    try:
        message = str(error)[:MAX_MESSAGE]
    except Exception:  # noqa: BLE001 - an exception of the student's that cannot say itself
        message = "(its message could not be shown)"
    return {"raised": type(error).__name__, "message": message, "where": where[-3:]}


def answer(call, function, case) -> dict:
    """``call(function, case)``'s answer: its value as data, or the exception it raised (any
    exception, ``SystemExit`` included)."""
    try:
        return {"value": to_data(call(function, case))}
    except (Exception, SystemExit) as error:  # noqa: BLE001 - whatever the student's code raises
        return raised(error)


class _OutOfTime(BaseException):
    """An exercise's time ran out (a BaseException, so that the student's ``except Exception``
    does not swallow it)."""


def _stop(signum, frame):
    raise _OutOfTime


def answers_to(plan: dict, namespace: dict) -> dict:
    """Every exercise's answers to the cases of ``plan``, with the function of the exercise's name
    in ``namespace`` (the executed notebook's).

    Args:
        plan: ``{exercise name: {"call": the name of its call function in this module's
            namespace, "cases": [case, ...], "seconds": the time its calls may take, "file":
            the file name its call gets instead of a function, or None}}``.
        namespace: the notebook's global names.

    Returns:
        ``{exercise name: [answer, ...]}``, an answer a case. A function the notebook does not
        define is not written: NotImplementedError in each; calls that run out of time raise
        TimeoutError from the case they were on, and in every later case.
    """
    found = {}
    for name, task in plan.items():
        call, cases = globals()[task["call"]], task["cases"]
        given = task.get("file")
        if given is None and name not in namespace:
            missing = {"raised": "NotImplementedError", "where": [],
                       "message": f"the notebook defines no {name}"}
            found[name] = [missing] * len(cases)
            continue
        found[name] = []
        previous = signal.signal(signal.SIGALRM, _stop)
        signal.setitimer(signal.ITIMER_REAL, float(task["seconds"]))
        try:
            for case in cases:
                found[name].append(answer(call, namespace[name] if given is None else given,
                                          case))
        except _OutOfTime:
            late = {"raised": "TimeoutError", "where": [],
                    "message": f"the calls took longer than {task['seconds']:g} s in all"}
            found[name] += [late] * (len(cases) - len(found[name]))
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)
    return found


def answers_json(plan_json: str, namespace: dict) -> str:
    """:func:`answers_to` from and to JSON text."""
    return json.dumps(answers_to(json.loads(plan_json), namespace))
