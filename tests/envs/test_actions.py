"""The discrete action set and nearest_action."""

import math

import numpy as np
import pytest

from sbrlib.envs.actions import MOTOR_COMMANDS, nearest_action


def test_action_set_is_odd_symmetric_sorted_and_spans_the_motor_range():
    assert len(MOTOR_COMMANDS) == 23
    np.testing.assert_allclose(MOTOR_COMMANDS[12:], [0.1 * 700 ** (k / 10) for k in range(11)])
    assert np.all(np.diff(MOTOR_COMMANDS) > 0)
    np.testing.assert_array_equal(MOTOR_COMMANDS, -MOTOR_COMMANDS[::-1])
    assert MOTOR_COMMANDS[0] == pytest.approx(-70) and MOTOR_COMMANDS[-1] == pytest.approx(70)
    assert MOTOR_COMMANDS[len(MOTOR_COMMANDS) // 2] == 0


@pytest.mark.parametrize("desired, expected", [
    (0.4, 1),      # nearer 0 than 1
    (0.6, 2),      # nearer 1 than 0
    (0.5, 1),      # a tie goes to the first
    (-99.0, 0),    # beyond the range: the end
    (99.0, 3),
])
def test_nearest_action_by_hand(desired, expected):
    assert nearest_action([-70.0, 0.0, 1.0, 70.0], desired) == expected


def test_nearest_action_on_the_course_set():
    for index, command in enumerate(MOTOR_COMMANDS):
        assert nearest_action(MOTOR_COMMANDS, command + 0.01) == index


@pytest.mark.parametrize("actions", [[], [[1.0, 2.0]]])
def test_empty_or_not_one_dimensional(actions):
    with pytest.raises(ValueError, match="non-empty 1-D"):
        nearest_action(actions, 0.0)


@pytest.mark.parametrize("desired", [math.nan, math.inf])
def test_desired_action_not_finite(desired):
    with pytest.raises(ValueError, match="finite"):
        nearest_action([0.0, 1.0], desired)
