"""The notebook contract: the tags, metadata keys and result names by which the course's tools
read a chapter notebook.

- A code cell tagged :data:`SOLUTION_TAG` holds an exercise's reference solution (the student
  edition stubs it; the site hides it behind a toggle).
- A markdown cell tagged :data:`ANSWER_TAG` holds a model answer (the student edition drops it).
- A markdown cell tagged :data:`YOUR_ANSWER_TAG` is where the student answers a question; its
  ``metadata[METADATA_KEY][QUESTION_KEY]`` is the question's number in the chapter, from 1.
- A notebook of the student edition records its chapter, the file stem of the chapter's
  notebook, as ``metadata[METADATA_KEY][CHAPTER_KEY]``.
- A check's output carries ``metadata[METADATA_KEY] = {EXERCISE_KEY: name, RESULT_KEY: result}``,
  the result one of :data:`RESULTS`: what the notebook showed, read by the benchmarks that count
  unwritten exercises. Grading never reads it (it computes its own verdicts).
- A concept question's radio buttons carry the CSS classes :data:`CONCEPT_CLASS` and
  ``CONCEPT_CLASS-NAME``, ``NAME`` the question's: grading finds the answer saved in the notebook's
  widget state by them (:mod:`sbrlib.course.student.concepts`).
"""

SOLUTION_TAG = "solution"
ANSWER_TAG = "answer"
YOUR_ANSWER_TAG = "your-answer"

METADATA_KEY = "sbrlib"
CHAPTER_KEY = "chapter"
QUESTION_KEY = "question"
EXERCISE_KEY = "exercise"
RESULT_KEY = "result"
CONCEPT_CLASS = "sbrlib-concept"

PASSED, WRONG, NOT_WRITTEN = "passed", "wrong", "not written"
#: every result an exercise can have where its function was called
RESULTS = (PASSED, WRONG, NOT_WRITTEN)


def sbrlib_metadata(node) -> dict:
    """``node``'s ``metadata[METADATA_KEY]`` (a notebook's, a cell's or an output's) if it is a
    dict, else an empty one: in a submitted notebook both are whatever its author wrote."""
    metadata = node.get("metadata") if isinstance(node, dict) else None
    found = metadata.get(METADATA_KEY) if isinstance(metadata, dict) else None
    return found if isinstance(found, dict) else {}


def tags(cell) -> list[str]:
    """A cell's tags: the strings of ``metadata["tags"]``, none if it is not a list."""
    metadata = cell.get("metadata") if isinstance(cell, dict) else None
    found = metadata.get("tags") if isinstance(metadata, dict) else None
    return [tag for tag in found if isinstance(tag, str)] if isinstance(found, list) else []
