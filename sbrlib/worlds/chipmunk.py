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

# lib: chipmunk's C functions (cpSpaceStep, cpBodyGetAngle, ...)
__all__ = ["lib", "pointer", "CopiedByReplay"]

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


class CopiedByReplay:
    """Pickling and copying (``pickle``, ``copy.deepcopy``) of a simulation that holds a pymunk
    space, which neither can copy (its C objects, and the borrowed pointers, are not data).

    A copy holds everything else the simulation holds, and rebuilds its space by replaying the
    episode so far: it builds a space as a reset does, from the start the reset recorded, and
    takes the recorded control steps again. A reset leaves the space exactly as a new build
    would and the steps are deterministic, so the copy's space is the original's bit for bit,
    contact caches and joint impulses included, which no snapshot of positions and velocities
    would give; the copy's next steps are the original's. The cost is the episode's steps again.

    A subclass names in ``_SPACE_STATE`` the attributes its space's build sets (pymunk objects,
    pointers, chipmunk vectors) and implements :meth:`_replay`, which sets them again from the
    rest, without drawing from any generator.
    """

    _SPACE_STATE: tuple[str, ...] = ()

    def __getstate__(self) -> dict:
        return {name: value for name, value in self.__dict__.items()
                if name not in self._SPACE_STATE}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._replay()

    def _replay(self) -> None:
        raise NotImplementedError
