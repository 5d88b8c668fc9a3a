"""Discretisers by hand (the report's two, the bearing-distance grid, a box grid) and the Q-table
policy: greedy choice, save and load, the shipped tables."""

import math

import numpy as np
import pytest

from sbrlib.policies.discretisers import (
    BallQuadrant,
    BallSideAndVelocity,
    BearingDistance,
    Grid,
    from_spec,
)


def obs(robot=(0.0, 0.0, 0.0), ball=(1.0, 0.0), velocity=(0.0, 0.0)):
    return np.array([*robot, *ball, *velocity], dtype=np.float32)


@pytest.mark.parametrize("ball, heading, state", [
    ((1.0, 0.0), 0.0, 0), ((-1.0, 0.0), 0.0, 1), ((0.0, 1.0), 0.0, 2), ((0.0, -1.0), 0.0, 3),
    ((1.0, 0.9), 0.0, 0), ((1.0, 1.1), 0.0, 2),  # 42 and 48 degrees
    ((0.0, 1.0), math.pi / 2, 0), ((1.0, 0.0), math.pi / 2, 3), ((-1.0, 0.1), -3.0, 0),
])
def test_report_four_states_by_hand(ball, heading, state):
    assert BallQuadrant()(obs((0.0, 0.0, heading), ball)) == state


def test_report_four_states_as_printed_subtracts_radians_from_degrees():
    # facing the ball straight ahead at (0, 1): the bearing is 0, but 90 deg - 1.57 "deg" = 88.4
    # reads "left"; facing away (heading -pi/2), 90 + 1.57 = 91.6 still reads "left"
    printed = BallQuadrant(as_printed=True)
    assert printed(obs((0.0, 0.0, math.pi / 2), (0.0, 1.0))) == 2
    assert printed(obs((0.0, 0.0, -math.pi / 2), (0.0, 1.0))) == 2
    assert BallQuadrant()(obs((0.0, 0.0, -math.pi / 2), (0.0, 1.0))) == 1
    with pytest.raises(ValueError, match="as_printed must be True or False"):
        BallQuadrant(as_printed="no")


@pytest.mark.parametrize("ball, velocity, state", [
    ((0.1, 1.0), (0.6, -0.6), 0 * 9 + 0 * 3 + 2),  # the strip at the robot's left
    ((-1.0, 1.0), (0.0, 0.0), 1 * 9 + 1 * 3 + 1),
    ((1.0, 1.0), (0.5, -0.5), 2 * 9 + 0 * 3 + 1),  # 0.5 is in the upper bin, -0.5 the middle
    ((-1.0, -1.0), (-0.7, 0.2), 3 * 9 + 2 * 3 + 1),
    ((1.0, 0.0), (0.0, 0.6), 4 * 9 + 1 * 3 + 0),  # straight ahead is "y_rel <= 0, x_rel >= 0"
])
def test_report_forty_five_by_hand(ball, velocity, state):
    assert BallSideAndVelocity()(obs((0.0, 0.0, 0.0), ball, velocity)) == state


def test_report_forty_five_positions_turn_with_the_robot_velocities_do_not():
    # facing +y, a ball 1 m ahead lies at x_rel = 1, y_rel = 0: position 4 as above
    turned = BallSideAndVelocity()(obs((0.0, 0.0, math.pi / 2), (0.0, 1.0), (0.0, 0.6)))
    assert turned == 4 * 9 + 1 * 3 + 0


def test_bearing_distance_sectors_and_bins_by_hand():
    d = BearingDistance(bearings=12, distance_edges=(0.5, 1.0))
    assert d.n_states == 36

    def at(angle_deg, distance):
        a = math.radians(angle_deg)
        return d(obs((0.0, 0.0, 0.0), (distance * math.cos(a), distance * math.sin(a))))

    assert at(14, 0.3) == 0 * 3 + 0 and at(16, 0.3) == 1 * 3 + 0 and at(-16, 0.3) == 11 * 3
    assert at(0, 0.7) == 1 and at(0, 1.5) == 2 and at(180, 1.5) == 6 * 3 + 2
    # the robot's heading turns the sectors: facing +y, a ball at +y is straight ahead
    assert d(obs((0.0, 0.0, math.pi / 2), (0.0, 1.5))) == 2


def test_bearing_distance_crossing_velocity():
    d = BearingDistance(bearings=4, distance_edges=(1.0,), crossing_edges=(-0.2, 0.2))
    assert d.n_states == 4 * 2 * 3
    ahead = ((0.0, 0.0, 0.0), (1.5, 0.0))
    assert d(obs(*ahead, velocity=(0.0, 0.5))) == (0 * 2 + 1) * 3 + 2  # slips past to the left
    assert d(obs(*ahead, velocity=(0.0, -0.5))) == (0 * 2 + 1) * 3 + 0
    assert d(obs(*ahead, velocity=(0.5, 0.1))) == (0 * 2 + 1) * 3 + 1  # running away


def test_every_state_index_is_in_range():
    rng = np.random.default_rng(0)
    for d in (BallQuadrant(), BallQuadrant(True), BallSideAndVelocity(), BearingDistance(),
              BearingDistance(crossing_edges=(0.0,))):
        states = {d(np.concatenate([rng.uniform(-2, 2, 2), rng.uniform(-math.pi, math.pi, 1),
                                    rng.uniform(-2, 2, 2), rng.uniform(-0.7, 0.7, 2)]))
                  for _ in range(3000)}
        assert states <= set(range(d.n_states))
        assert len(states) > d.n_states // 2


def test_grid_for_cartpole_by_hand():
    grid = Grid(low=(-2.4, -3, -0.21, -3.5), high=(2.4, 3, 0.21, 3.5), bins=(3, 3, 6, 3))
    assert grid.n_states == 162
    # cells (1, 1, 3, 1) in C order: 1 * 54 + 1 * 18 + 3 * 3 + 1
    assert grid([0.0, 0.0, 0.0, 0.0]) == 82
    assert grid([2.3, -2.9, -0.01, 1.2]) == 2 * 54 + 0 * 18 + 2 * 3 + 2
    assert grid([-9.0, -9.0, -9.0, -9.0]) == 0  # clipped into the first cell
    assert grid([9.0, 9.0, 9.0, 9.0]) == 161
    with pytest.raises(ValueError, match="shape"):
        grid([0.0, 0.0])
    with pytest.raises(ValueError, match="low < high"):
        Grid((0, 0), (1, 0), (2, 2))


def test_specs_round_trip():
    for d in (BallQuadrant(True), BallSideAndVelocity(), BearingDistance(6, (0.5,), (-0.1, 0.1)),
              Grid((0, 0), (1, 2), (2, 3))):
        again = from_spec(d.spec())
        assert type(again) is type(d) and again.spec() == d.spec()
    with pytest.raises(ValueError, match="unknown discretiser"):
        from_spec({"kind": "Tiles"})


def test_bad_discretiser_settings_and_observations():
    with pytest.raises(ValueError, match="bearings must be an integer"):
        BearingDistance(bearings=0)
    with pytest.raises(ValueError, match="increasing"):
        BearingDistance(distance_edges=(1.0, 0.5))
    with pytest.raises(ValueError, match="7 finite numbers"):
        BallQuadrant()([0.0, 0.0, 0.0])
