"""The fire map: paths counted by hand, returns worked by hand, route policies solved exactly."""

import numpy as np
import pytest

from sbrlib import GridWorld, checks
from sbrlib.worlds.reward_design import FIRE_MAP, PATHS, fire_map, preferred_path, which_path

START, GOAL = 14, 20
ARROWS = {"^": 1, ">": 2, "v": 3, "<": 4}
# The two careful routes as complete policies, written by hand ('.' for obstacles and the goal).
ROUTE_B = ["> > > > > > v",
           "v . . . . . v",
           "v v v v v > .",
           "> > > > > > ^"]
ROUTE_C = ["> > > > > > v",
           "^ . . . . . v",
           "^ < < < > > .",
           "^ < < < > > ^"]


def _policy(rows):
    return [ARROWS.get(char, 0) for row in rows for char in row.split()]


def _start_value(world, policy, gamma):
    """V(start) of a fixed policy from the linear equations V = R + gamma P V (no iteration)."""
    acting = [s for s in range(world.n_states) if world.is_open(s) and s != world.goal]
    index = {s: i for i, s in enumerate(acting)}
    p_matrix, expected_reward = np.zeros((len(acting), len(acting))), np.zeros(len(acting))
    for s in acting:
        for p, n in world.transitions(s, policy[s]):
            expected_reward[index[s]] += p * world.reward(n)
            if n != world.goal:
                p_matrix[index[s], index[n]] += p
    values = np.linalg.solve(np.eye(len(acting)) - gamma * p_matrix, expected_reward)
    return values[index[world.start]]


def _plan(gamma, **kwargs):
    world = fire_map(**kwargs)
    values, policy = world.value_iteration(gamma)
    return values, preferred_path(world, policy)


def test_map_layout():
    world = fire_map()
    assert (world.n_rows, world.n_cols, world.start, world.goal) == (4, 7, START, GOAL)
    assert [s for s in range(28) if world.cell(s) == "F"] == [16, 17, 18]
    assert [s for s in range(28) if not world.is_open(s)] == [8, 9, 10, 11, 12]


@pytest.mark.parametrize("label, steps, fire_cells", [("A", 6, 3), ("B", 8, 0), ("C", 10, 0)])
def test_paths_are_walks_of_the_counted_lengths(label, steps, fire_cells):
    world, path = fire_map(), PATHS[label]
    assert (path[0], path[-1], len(path) - 1) == (START, GOAL, steps)
    for a, b in zip(path, path[1:], strict=False):
        (ra, ca), (rb, cb) = world.position(a), world.position(b)
        assert abs(ra - rb) + abs(ca - cb) == 1 and world.is_open(b), (a, b)
    assert sum(world.cell(s) == "F" for s in path) == fire_cells
    assert which_path(world, path) == label


def test_which_path_without_the_goal_and_mixed_routes():
    world = fire_map()
    assert which_path(world, [14, 7, 0]) is None
    assert which_path(world, [14, 15, 16, 23, 24, 25, 26, 27, 20]) == "A"   # enters fire: A


@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.95, 1.0])
def test_homework_defaults_take_the_shortest_path_A(gamma):
    # fire no worse than floor: 5 rewards of -1, then 0 for reaching the goal
    values, path = _plan(gamma)
    assert path == "A"
    assert values[START] == pytest.approx(-sum(gamma**k for k in range(5)))


@pytest.mark.parametrize("gamma", [0.9, 0.95, 1.0])
def test_fire_penalty_without_slip_takes_B_past_a_threshold_worked_by_hand(gamma):
    # A: -1, then fire f for steps 2-4, then -1, then 0.   B: 7 rewards of -1, then 0.
    # A = -1 + f (g + g^2 + g^3) - g^4 and B = -(1 + ... + g^6), so B wins below
    # f* = (1 + g^4 - (1 + ... + g^6)) / (g + g^2 + g^3); at gamma = 1, f* = -5/3.
    g = gamma
    path_b = -sum(g**k for k in range(7))
    threshold = (1 + g**4 + path_b) / (g + g**2 + g**3)
    if gamma == 1.0:
        assert threshold == pytest.approx(-5 / 3)
    values, path = _plan(gamma, fire_reward=threshold - 0.01)
    assert path == "B"
    assert values[START] == pytest.approx(path_b)
    assert _plan(gamma, fire_reward=threshold + 0.01)[1] == "A"
    assert _plan(gamma, fire_reward=-10.0)[1] == "B"


@pytest.mark.parametrize("slip, safer", [(0.0, "B"), (0.1, "B"), (0.2, "C"), (0.3, "C")])
def test_slip_makes_the_gap_too_risky(slip, safer):
    world = fire_map(fire_reward=-10.0, slip=slip)
    route_b = _start_value(world, _policy(ROUTE_B), 0.95)
    route_c = _start_value(world, _policy(ROUTE_C), 0.95)
    assert (route_b > route_c) == (safer == "B")
    values, path = _plan(0.95, fire_reward=-10.0, slip=slip)
    assert path == safer
    assert values[START] >= max(route_b, route_c) - 1e-9


def test_slip_values_on_route_C_by_hand():
    # (1,6) -> G: Down reaches G (0) with 1-p, else bumps (-1) and stays: V = -p / (1 - g p).
    # Top row, columns 1-4, moving Right: a slip bumps the wall or the obstacles and stays:
    # V(s) = (-1 + g (1-p) V(s+1)) / (1 - g p).
    p, g = 0.2, 0.95
    world = fire_map(fire_reward=-10.0, slip=p)
    values, policy = world.value_iteration(g)
    assert values[13] == pytest.approx(-p / (1 - g * p))
    for s in (1, 2, 3, 4):
        assert policy[s] == 2
        assert values[s] == pytest.approx((-1 + g * (1 - p) * values[s + 1]) / (1 - g * p))


def test_living_bonus_never_reaches_the_goal():
    # +0.1 a step, bumping a wall forever: 0.1 / (1 - 0.95) = 2, more than any finishing run.
    values, path = _plan(0.95, step_reward=0.1, fire_reward=-10.0)
    assert path is None
    assert values[START] == pytest.approx(2.0)


def test_goal_worse_than_wandering_never_reaches_the_goal():
    # wandering forever: -1 / (1 - 0.95) = -20; finishing takes >= 5 steps of -1 and then -30.
    finishing = -sum(0.95**k for k in range(5)) - 30 * 0.95**5
    assert finishing < -20
    values, path = _plan(0.95, fire_reward=-10.0, goal_reward=-30.0)
    assert path is None
    assert values[START] == pytest.approx(-20.0)


def test_living_bonus_with_gamma_one_has_no_values():
    with pytest.raises(ValueError, match="forever"):
        fire_map(step_reward=0.1).value_iteration(1.0)


@pytest.mark.parametrize("kwargs, message", [
    ({"fire_reward": float("nan")}, "fire_reward must be a finite number"),
    ({"goal_reward": float("-inf")}, "goal_reward must be a finite number"),
    ({"step_reward": float("inf")}, "step_reward must be a finite number"),
    ({"slip": 1.2}, r"slip must be a finite number in \[0, 1\]"),
    ({"slip": -0.01}, r"slip must be a finite number in \[0, 1\]"),
])
def test_invalid_rewards_and_slip(kwargs, message):
    with pytest.raises(ValueError, match=message):
        fire_map(**kwargs)


def test_preferred_path_refuses_slip_above_one_half_and_other_maps():
    world = fire_map(slip=0.6)
    _, policy = world.value_iteration(0.9)
    with pytest.raises(ValueError, match=r"slip in \[0, 0.5\]"):
        preferred_path(world, policy)
    maze = GridWorld.homework_maze()
    with pytest.raises(ValueError, match="fire map"):
        which_path(maze, [4, 0, 1, 2, 3])
    assert tuple(fire_map().rows) == FIRE_MAP


def test_checker_accepts_a_fire_penalty(capsys):
    checks.check("my_rewards", lambda: {"step_reward": -1, "fire_reward": -10})
    assert "slip 0: path B; slip 0.2: path C" in " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize("rewards, message", [
    ({}, "path A, straight through the fire"),
    ({"fire_reward": -10, "step_reward": 0.1}, "reward hacking.*step_reward < 0"),
    ({"fire_reward": -10, "goal_reward": -30}, "reward hacking.*raise goal_reward"),
    ({"fire_reward": float("nan")}, "rejects these rewards: fire_reward must be a finite"),
    ({"fire": -10}, r"unknown keys \['fire'\]"),
])
def test_checker_names_what_the_rewards_do(rewards, message):
    with pytest.raises(AssertionError, match=message):
        checks.check("my_rewards", lambda: rewards)
    with pytest.raises(AssertionError, match="forget `return`"):
        checks.check("my_rewards", lambda: None)
