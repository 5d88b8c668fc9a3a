"""The shared input checks: what they accept, and messages that say what was given."""

import math

import numpy as np
import pytest

from sbrlib.core.validation import (
    require_choice,
    require_count,
    require_discount,
    require_finite,
    require_flag,
    require_index,
    require_instance,
    require_number,
    require_seed,
)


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


def test_seeds_are_none_or_counts_from_zero():
    assert require_seed("seed", None) is None and require_seed("seed", np.int64(3)) == 3
    for bad in (-1, 1.0, "1", True):
        with pytest.raises(ValueError, match="seed must be an integer >= 0"):
            require_seed("seed", bad)


def test_a_discount_factor_is_a_real_number_from_0_to_1_both_included():
    assert [require_discount(g) for g in (0, 0.5, 1, np.float32(0.25))] == [0.0, 0.5, 1.0, 0.25]
    for bad in (-0.01, 1.0001, math.nan, math.inf, True, "0.9", None):
        with pytest.raises(ValueError, match=r"gamma must be .*\[0, 1\]"):
            require_discount(bad)
    with pytest.raises(ValueError, match="discount must"):
        require_discount(2.0, "discount")


def test_choices_are_matched_by_value_and_type():
    assert require_choice("observation", "features", ("sensors", "features")) == "features"
    assert require_choice("render_mode", None, (None, "rgb_array")) is None
    with pytest.raises(ValueError, match=r"render_mode must be one of \(None, 'rgb_array'\), got "
                                         r"'human' \(str\)"):
        require_choice("render_mode", "human", (None, "rgb_array"))
    with pytest.raises(ValueError, match="got 0 "):  # 0 == False, but it is not None
        require_choice("render_mode", 0, (None, "rgb_array"))


def test_instances_are_refused_with_a_type_error_naming_the_type():
    assert require_instance("x", 3, int) == 3
    with pytest.raises(TypeError, match=r"config must be a builtins.dict, got \[\] \(list\)"):
        require_instance("config", [], dict)


def test_finite_arrays_have_their_shape_and_no_nan():
    assert require_finite("q", [[1, 2]], (1, None)).dtype == np.float64
    for bad, message in (([[1.0], [math.nan]], "q must be finite"), ([[1], [2, 3]], "real numbers"),
                         ("12", "real numbers"), ([True], "real numbers"), (None, "real numbers"),
                         ([[1.0, 2.0]], r"must have shape \(2, any\), got shape \(1, 2\)")):
        with pytest.raises(ValueError, match=message):
            require_finite("q", bad, (2, None))
