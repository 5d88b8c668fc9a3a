"""Keeping the course built: :mod:`~sbrlib.course.maintainer.registry` (every shipped model's
recipe, reading the held-out seed ranges of :mod:`~sbrlib.course.maintainer.held_out`),
:mod:`~sbrlib.course.maintainer.shipped` (retraining them,
``make models``) and :mod:`~sbrlib.course.maintainer.execution` (notebooks in fresh kernels, for
the book, grading and the benchmarks).
"""
