"""The shared input checks: what they accept, and messages that say what was given."""

import math

import numpy as np
import pytest

from sbrlib.core.validation import require_count, require_flag, require_index, require_number


def test_flags_are_real_bools():
    assert require_flag("harder", True) is True and require_flag("harder", np.bool_(False)) is False
    for bad in ("no", 1, None, "False"):
        with pytest.raises(ValueError, match=f"harder must be True or False, got {bad!r}"):
            require_flag("harder", bad)


def test_numbers_are_real_finite_and_in_range():
    assert require_number("gamma", 0.9, 0.0, 1.0) == 0.9
    assert type(require_number("x", np.float32(2))) is float and require_number("x", 3) == 3.0
    assert require_number("gamma", 1.0, 0.0, 1.0) == 1.0
    with pytest.raises(ValueError, match=r"gamma must be a finite number in \[0, 1\), got 1.0"):
        require_number("gamma", 1.0, 0.0, 1.0, include_high=False)
    given = r"got '0.9' \(str\)"
    with pytest.raises(ValueError, match=r"gamma must be a real number in \[0, 1\], " + given):
        require_number("gamma", "0.9", 0.0, 1.0)
    for bad in (True, None, [1.0], math.nan, math.inf):
        with pytest.raises(ValueError, match="must be a"):
            require_number("x", bad)
    with pytest.raises(ValueError, match="t must be a finite number > 0"):
        require_number("t", 0.0, 0.0, include_low=False)


def test_counts_are_integers_of_at_least_the_least():
    assert require_count("episodes", np.int64(3)) == 3
    for bad in (0, 2.5, True, "3"):
        with pytest.raises(ValueError, match="episodes must be an integer >= 1"):
            require_count("episodes", bad)


def test_indices_are_integers_below_the_size_or_one_element_integer_arrays():
    for good in (0, np.int64(4), np.uint8(4), np.array(4), np.array([4])):
        assert type(require_index("action", good, 5)) is int
    assert require_index("action", np.array([4]), 5) == 4
    for bad in (5, -1, 4.0, True, np.bool_(True), "4", None, np.array([1, 2]),
                np.array([4.0])):
        with pytest.raises(ValueError, match=r"action must be an integer in \[0, 4\]"):
            require_index("action", bad, 5)
    with pytest.raises(ValueError, match=r"\(an index into ACTIONS\), got 7 \(int\)"):
        require_index("action", 7, 5, "ACTIONS")
