"""Chipmunk, the C engine under pymunk, called directly: the one home of pymunk's private API.

Why: for simulations this small, pymunk's Python layer costs more than chipmunk's own work
(``Space.step`` adds about half a sub-step's cost to each sub-step, a property access 2-4 C calls),
so :mod:`sbrlib.worlds.robot` and :mod:`sbrlib.worlds.omni` step their spaces and read their bodies
through pymunk's cffi module, :data:`lib`. That module is private to pymunk: hence the exact pymunk
pin in ``requirements.txt``, and ``tests/test_robot_reference.py``, which replays episodes through
pymunk's public API and compares them bit for bit.

Ownership, the rule that keeps this safe under threads: a simulation holds pymunk's Python
objects, which own their C objects, and calls chipmunk only through :func:`pointer`, which borrows.

Why: pymunk frees a C object in the finaliser of the cffi handle that its Python object holds
(``Space._space``, ``Body._body``, ...). A space's finaliser takes its shapes, then its joints, then
its bodies out of it, iterating with the space locked and releasing the GIL at every call into C;
the finaliser of a shape, body or joint takes it out of its space if it is still in one. Shapes,
bodies and joints each refer to themselves through a cffi handle, so only the cyclic garbage
collector frees them; a Space does not, and goes as soon as nothing holds it. It frees its handle
before its dictionaries of shapes, bodies and joints (it assigns ``_space`` first, and CPython
releases an object's attributes in the order they were first assigned; pymunk's public API relies
on that order too, and ``tests/test_chipmunk.py`` checks it): the space is emptied while
everything in it is still held. A handle kept beside the Python objects breaks this: the space
then outlives its Space object, whose shapes and bodies become garbage, and a collection on
another thread during the space's finaliser (every Jupyter kernel has such threads) finalises
one of them, which takes it out of the locked space: Chipmunk aborts the process ("This operation
cannot be done safely during a call to cpSpaceStep()"), or memory is read after it was freed.
"""

from __future__ import annotations

import pymunk
from pymunk._chipmunk import ffi, lib

__all__ = ["lib", "pointer"]  # lib: chipmunk's C functions (cpSpaceStep, cpBodyGetAngle, ...)

#: pymunk's owning cffi handle of each kind of object (pymunk 7.4, pinned)
_HANDLES = {pymunk.Space: "_space", pymunk.Body: "_body", pymunk.Shape: "_shape",
            pymunk.Constraint: "_constraint"}


def pointer(obj: pymunk.Space | pymunk.Body | pymunk.Shape | pymunk.Constraint):
    """A borrowed pointer to the C object of a pymunk space, body, shape or joint, for :data:`lib`.

    Valid while ``obj`` lives; holding it keeps nothing alive and frees nothing (unlike pymunk's
    own handle, ``obj._space``, ``obj._body``, ...). Keep ``obj`` (or what holds it, such as its
    space) as long as the pointer is used.
    """
    owned = _handle(obj)
    return ffi.cast(ffi.typeof(owned), owned)


def _handle(obj):
    """pymunk's owning handle of the C object of ``obj``; TypeError if it has none."""
    for kind, handle in _HANDLES.items():
        if isinstance(obj, kind):
            return getattr(obj, handle)
    raise TypeError(f"only a pymunk Space, Body, Shape or Constraint has a C object, got {obj!r}")
