"""The course around the library, the top layer: nothing in sbrlib imports it but ``sbrlib``'s own
names. One subpackage a reader:

- :mod:`~sbrlib.course.student`: what a chapter's notebook calls: the exercises' checks, the
  sliders, the shipped models;
- :mod:`~sbrlib.course.instructor`: handing the course out and grading it: the student edition, a
  student's workspace, grading a class;
- :mod:`~sbrlib.course.maintainer`: keeping the course built: the shipped models' recipes and
  their retraining, executing notebooks.

:mod:`~sbrlib.course.contract` is the notebook contract all three read: the tags, metadata keys
and result names of a chapter.
"""
