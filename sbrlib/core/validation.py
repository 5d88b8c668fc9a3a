"""Input validation shared by the whole package: real numbers, real flags, counts and indices.

Each function returns the value in its plain Python type or raises ``ValueError`` naming the
parameter, what it accepts and what it was given; callers validate before they change any state.
A bool is not accepted as a number (``True`` is not a motor command) and a string is not accepted
as a flag (``"no"`` is truthy).
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def _given(value) -> str:
    return f"{value!r} ({type(value).__name__})"


def require_flag(name: str, value) -> bool:
    """``value`` as a bool; it must be ``True`` or ``False`` (a numpy bool too)."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {_given(value)}")


def require_number(name: str, value, low: float = -math.inf, high: float = math.inf, *,
                   include_low: bool = True, include_high: bool = True) -> float:
    """``value`` as a finite float within the given bounds (inclusive unless said otherwise).

    Accepts Python and numpy integers and floats, not bools, strings or None.
    """
    bounds = _range(low, high, include_low, include_high)
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number{bounds}, got {_given(value)}")
    number = float(value)
    inside = (math.isfinite(number)
              and (number >= low if include_low else number > low)
              and (number <= high if include_high else number < high))
    if not inside:
        raise ValueError(f"{name} must be a finite number{bounds}, got {value!r}")
    return number


def require_count(name: str, value, least: int = 1) -> int:
    """``value`` as an int of at least ``least`` (Python or numpy integer, not a bool)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral) \
            or value < least:
        raise ValueError(f"{name} must be an integer >= {least}, got {_given(value)}")
    return int(value)


def require_index(name: str, value, size: int, what: str = "") -> int:
    """``value`` as an int in [0, ``size``): a Python or numpy integer (not a bool), or an integer
    array of shape () or (1,) (what gymnasium's ``Discrete.sample`` and outside learners hand an
    env). ``what`` says what it indexes, for the message."""
    if type(value) is int and 0 <= value < size:  # the common case, at a tenth of the cost
        return value
    index = value
    if isinstance(value, np.ndarray) and value.shape in ((), (1,)) and value.dtype.kind in "iu":
        index = value.reshape(-1)[0]
    if isinstance(index, bool | np.bool_) or not isinstance(index, numbers.Integral) \
            or not 0 <= index < size:
        into = f" (an index into {what})" if what else ""
        raise ValueError(f"{name} must be an integer in [0, {size - 1}]{into}, got "
                         f"{_given(value)}")
    return int(index)


def _range(low: float, high: float, include_low: bool, include_high: bool) -> str:
    if low == -math.inf and high == math.inf:
        return ""
    if high == math.inf:
        return f" {'>=' if include_low else '>'} {low:g}"
    if low == -math.inf:
        return f" {'<=' if include_high else '<'} {high:g}"
    return f" in {'[' if include_low else '('}{low:g}, {high:g}{']' if include_high else ')'}"
