"""Grading: a class's submitted notebooks run in a sandbox, their exercises judged on hidden cases
in grading's own process, one CSV row per student and chapter.

- :mod:`~sbrlib.course.instructor.grading.grade`: grading a class, and a student's preview
  (``python -m sbrlib.grade``);
- :mod:`~sbrlib.course.instructor.grading.submissions`: the chapters, and the files a class
  handed in;
- :mod:`~sbrlib.course.instructor.grading.scan`: flags for the instructor, read from a
  notebook's code;
- :mod:`~sbrlib.course.instructor.grading.probe`: the cell that calls the exercises on hidden
  cases;
- :mod:`~sbrlib.course.instructor.grading.runner`: running a notebook and its probe, inside the
  sandbox;
- :mod:`~sbrlib.course.instructor.grading.sandbox`: the sandbox and its limits.

What it holds against, and what it cannot: see ``book/instructors.md``.
"""
