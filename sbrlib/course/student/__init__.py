"""What a chapter's notebook calls: :mod:`~sbrlib.course.student.checks` (every exercise,
declared once, and its check), :mod:`~sbrlib.course.student.widgets` (sliders that work without a
kernel) and :mod:`~sbrlib.course.student.models` (the shipped models).
"""
