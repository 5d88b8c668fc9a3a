"""Input validation shared by the whole package: real numbers, real flags, counts, indices,
seeds, discount factors, choices, finite arrays, instances of a type and alt text.

Each function returns the value in its plain Python type or raises ``ValueError`` naming the
parameter, what it accepts and what it was given (``TypeError`` only from
:func:`require_instance`: an object of the wrong kind); callers validate before they change any
state. A bool is not accepted as a number (``True`` is not a motor command) and a string is not
accepted as a flag (``"no"`` is truthy).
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
    try:
        number = float(value)
    except OverflowError:  # an integer beyond any float
        number = math.inf if value > 0 else -math.inf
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


def require_seed(name: str, value) -> int | None:
    """``value`` as a seed: None (fresh entropy) or an int >= 0 (what numpy and gymnasium take)."""
    return None if value is None else require_count(name, value, least=0)


def require_discount(value, name: str = "gamma") -> float:
    """``value`` as a discount factor: a finite real number in [0, 1] (1: no discount, for
    episodes that end)."""
    return require_number(name, value, 0.0, 1.0)


def require_choice(name: str, value, choices: tuple):
    """``value`` itself if it is one of ``choices`` (equal, and of the choice's type)."""
    if not any(isinstance(value, type(choice)) and value == choice for choice in choices):
        raise ValueError(f"{name} must be one of {choices}, got {_given(value)}")
    return value


def require_instance(name: str, value, kind: type):
    """``value`` itself if it is an instance of ``kind``; otherwise ``TypeError``."""
    if not isinstance(value, kind):
        raise TypeError(f"{name} must be a {kind.__module__}.{kind.__qualname__}, got "
                        f"{_given(value)}")
    return value


def require_finite(name: str, values, shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    """``values`` as a float64 array of finite real numbers, of ``shape`` if given (None in it:
    any length on that axis). Bools, strings, None and objects are refused."""
    try:
        array = None if isinstance(values, str | bytes) else np.asarray(values)
    except (ValueError, TypeError):  # ragged nesting
        array = None
    if array is None or array.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be real numbers, got {_given(values)}")
    if shape is not None and (array.ndim != len(shape) or any(
            size is not None and size != found for size, found in zip(shape, array.shape,
                                                                      strict=True))):
        wanted = "(" + ", ".join("any" if n is None else str(n) for n in shape) + ")"
        raise ValueError(f"{name} must have shape {wanted}, got shape {array.shape}")
    array = array.astype(float)
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got NaN or infinity in {values!r}"[:300])
    return array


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


def require_alt_text(value, what: str = "an image") -> str:
    """``value`` as the alt text of ``what``: a string that is not blank, read by a screen reader
    in place of the picture."""
    if isinstance(value, str) and value.strip():
        return value
    raise ValueError(f"{what} needs alt text that says what it shows: pass alt='...', "
                     f"got {_given(value)}")


def _range(low: float, high: float, include_low: bool, include_high: bool) -> str:
    if low == -math.inf and high == math.inf:
        return ""
    if high == math.inf:
        return f" {'>=' if include_low else '>'} {low:g}"
    if low == -math.inf:
        return f" {'<=' if include_high else '<'} {high:g}"
    return f" in {'[' if include_low else '('}{low:g}, {high:g}{']' if include_high else ')'}"
