"""What a class hands in: the course's chapters, the submitted files found in a folder, and what
each file holds."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import nbformat

from sbrlib.course.contract import CHAPTER_KEY, sbrlib_metadata
from sbrlib.course.instructor.student_edition import is_question
from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student.checks import challenge_of, exercises_of
from sbrlib.course.student.concepts import concepts_of


@dataclass(frozen=True)
class Chapter:
    """What grading expects of a chapter: its file stem, title, exercises (its optional
    challenge apart), free-text questions, concept questions and the challenge's name ("" for
    none)."""

    stem: str
    title: str
    exercises: tuple[str, ...]
    questions: int
    concepts: tuple[str, ...] = ()
    challenge: str = ""

    @classmethod
    def of(cls, path: Path) -> Chapter:
        """The chapter of the course notebook at ``path``; its exercises and challenge are those
        declared for its stem."""
        nb = nbformat.read(path, as_version=4)
        challenge = challenge_of(path.stem)
        return cls(path.stem, title(nb),
                   tuple(e.name for e in exercises_of(path.stem) if not e.challenge),
                   sum(map(is_question, nb.cells)), tuple(c.name for c in concepts_of(path.stem)),
                   "" if challenge is None else challenge.name)


def course_chapters() -> dict[str, Chapter]:
    """Every chapter of the course (the solution edition, in the repository), by its stem."""
    return {path.stem: Chapter.of(path) for path in chapter_notebooks()}


def title(nb) -> str:
    """The notebook's first level-1 heading, or ""."""
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            found = re.search(r"^# (.+)$", cell.source, re.MULTILINE)
            if found:
                return found.group(1).strip()
    return ""


@dataclass(frozen=True)
class Submissions:
    """What a submissions folder holds.

    Attributes:
        by_chapter: (student, chapter stem) -> the notebook files naming that chapter, the one
            graded first: the student's own before a "(updated)" copy, then by name.
        unnamed: (student, file) for each notebook whose name holds no chapter's stem.
    """

    by_chapter: dict[tuple[str, str], list[Path]]
    unnamed: list[tuple[str, Path]]


def find_submissions(folder: Path, chapters: dict[str, Chapter]) -> Submissions:
    """The ``*.ipynb`` files under ``folder``: in a folder per student (the student is the
    first folder under ``folder``) or named by student (the student is what comes before the
    chapter's stem). A chapter is found by its stem anywhere in the file's name, in any case
    (``2024_01_Discounted_Rewards (1).ipynb``). Hidden files and folders (``.name``, and
    ``__MACOSX`` of a zip made on a Mac) are skipped."""
    by_chapter: dict[tuple[str, str], list[Path]] = {}
    unnamed: list[tuple[str, Path]] = []
    for path in sorted(folder.rglob("*.ipynb"), key=lambda p: ("(updated" in p.name, p)):
        relative = path.relative_to(folder)
        if any(part.startswith(".") or part == "__MACOSX" for part in relative.parts):
            continue
        if not path.is_file():
            continue
        name = path.stem.lower()
        stem = max((stem for stem in chapters if stem in name), key=len, default=None)
        if len(relative.parts) > 1:
            student = relative.parts[0]
        elif stem is not None:
            student = path.stem[:name.index(stem)].rstrip(" _-") or "(unnamed)"
        else:
            student = path.stem
        if stem is None:
            unnamed.append((student, path))
        else:
            by_chapter.setdefault((student, stem), []).append(path)
    return Submissions(by_chapter, unnamed)


def read_notebook(path: Path) -> tuple[nbformat.NotebookNode | None, str]:
    """The notebook at ``path``, or None and why it is no notebook."""
    data = path.read_bytes()
    if not data.strip():
        return None, "not a notebook: empty file"
    try:
        content = json.loads(data)
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        where = f", line {error.lineno}" if isinstance(error, json.JSONDecodeError) else ""
        return None, f"not a notebook: broken JSON ({getattr(error, 'msg', error)}{where})"
    try:
        nb = nbformat.reads(json.dumps(content), as_version=4)
        nbformat.validate(nb)
    except Exception as error:  # noqa: BLE001 - nbformat raises several kinds for a bad file
        return None, f"not a notebook: {type(error).__name__}: {str(error).splitlines()[0]}"
    return nb, ""


def chapter_of(nb, chapters: dict[str, Chapter]) -> str | None:
    """The chapter a notebook holds: the stem the student edition recorded, else the chapter
    whose title it has; None for neither."""
    recorded = sbrlib_metadata(nb).get(CHAPTER_KEY)
    if isinstance(recorded, str) and recorded in chapters:
        return recorded
    found = title(nb)
    return next((stem for stem, chapter in chapters.items() if chapter.title == found), None)
