"""Handing the course out and grading it: :mod:`~sbrlib.course.instructor.student_edition`,
:mod:`~sbrlib.course.instructor.workspace` (a student's copy, never overwritten) and
:mod:`~sbrlib.course.instructor.grading` (a class, in a sandbox).
"""
