"""GridWorld against the homework's tables and values worked out by breadth-first search."""

from collections import deque

import numpy as np
import pytest

from sbrlib import GridWorld

HOMEWORK_STATES = [4, 0, 0, 1, 1, 1, 2, 6, 7, 7, 3]
HOMEWORK_ACTIONS = [1, 1, 2, 3, 3, 2, 3, 2, 2, 1]


@pytest.fixture
def maze():
    return GridWorld.homework_maze()


def test_homework_maze_layout(maze):
    assert (maze.n_rows, maze.n_cols, maze.n_states) == (4, 4, 16)
    assert (maze.start, maze.goal) == (4, 3)
    assert [s for s in range(16) if not maze.is_open(s)] == [5, 8, 9, 11]
    assert maze.position(6) == (1, 2)


def test_homework_run_replays_table_3(maze):
    run = maze.rollout(HOMEWORK_ACTIONS)
    assert run.states == HOMEWORK_STATES
    assert run.rewards.tolist() == [-1.0] * 9 + [0.0]
    assert run.reached_goal


@pytest.mark.parametrize("state, action, expected", [
    (0, 1, 0),    # into the top wall
    (0, 4, 0),    # into the left wall
    (1, 3, 1),    # into obstacle 5
    (4, 2, 4),    # into obstacle 5 from the left
    (6, 3, 10),   # free move down
    (14, 2, 15),
])
def test_moves(maze, state, action, expected):
    assert maze.step(state, action)[0] == expected


def _bfs_distance(world, source):
    """Steps from each open state to ``source`` by breadth-first search over the 4-neighbourhood."""
    dist = {source: 0}
    queue = deque([source])
    while queue:
        s = queue.popleft()
        r, c = divmod(s, world.n_cols)
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            rr, cc = r + dr, c + dc
            n = rr * world.n_cols + cc
            if 0 <= rr < world.n_rows and 0 <= cc < world.n_cols and world.is_open(n) \
                    and n not in dist:
                dist[n] = dist[s] + 1
                queue.append(n)
    return dist


@pytest.mark.parametrize("gamma", [0.5, 0.9, 1.0])
def test_value_iteration_matches_shortest_paths(maze, gamma):
    # d steps to the goal: d-1 rewards of -1, then 0, so V = -(1 + gamma + ... + gamma^(d-2))
    values, policy = maze.value_iteration(gamma)
    for s, d in _bfs_distance(maze, maze.goal).items():
        expected = -sum(gamma**k for k in range(d - 1))
        assert values[s] == pytest.approx(expected), s
    assert np.isnan(values[[5, 8, 9, 11]]).all()
    assert maze.follow(policy) == [4, 0, 1, 2, 3]


def test_value_of_start_by_hand(maze):
    values, _ = maze.value_iteration(0.9)
    assert values[4] == pytest.approx(-(1 + 0.9 + 0.81))


def test_slip_transitions_sum_to_one_and_go_sideways():
    world = GridWorld(["R..", "...", "..G"], slip=0.2)
    outcomes = dict((s, p) for p, s in world.transitions(4, 2))   # centre, move Right
    assert outcomes == pytest.approx({5: 0.8, 1: 0.1, 7: 0.1})
    corner = dict((s, p) for p, s in world.transitions(0, 2))     # Up-slip blocked by the wall
    assert corner == pytest.approx({1: 0.8, 0: 0.1, 3: 0.1})


def test_slip_value_one_step_from_goal_by_hand():
    # From state 1, Right reaches G (reward 0) with 1 - p, else stays in the corridor (state 1).
    # V = (1-p)*0 + p*(-1 + gamma V)  =>  V = -p / (1 - p*gamma)
    world = GridWorld(["R.G"], slip=0.3)
    values, policy = world.value_iteration(0.9)
    assert values[1] == pytest.approx(-0.3 / (1 - 0.3 * 0.9))
    assert policy[1] == 2


def test_slip_sampling_is_seeded():
    walk = [GridWorld.homework_maze(slip=0.5).random_walk(50, seed=3).states for _ in range(2)]
    assert walk[0] == walk[1]


def test_fire_reward_paid_on_entering():
    world = GridWorld(["RFG"], fire_reward=-10)
    assert world.step(0, 2) == (1, -10.0, False)
    assert world.step(1, 2) == (2, 0.0, True)


def test_random_walk_is_seeded_and_consistent(maze):
    a, b = maze.random_walk(200, seed=7), maze.random_walk(200, seed=7)
    assert a == b
    assert len(a.states) == len(a.actions) + 1 == len(a.rewards) + 1
    assert a.states == maze.rollout(a.actions).states


@pytest.mark.parametrize("layout, message", [
    (["...G", "...."], "exactly one 'R'"),
    (["R.G", "..G"], "exactly one 'G'"),
    (["R..", ".G"], "same length"),
    (["R.X", "..G"], "unknown layout characters"),
    ([], "empty"),
])
def test_invalid_layouts(layout, message):
    with pytest.raises(ValueError, match=message):
        GridWorld(layout)


@pytest.mark.parametrize("action", [0, 5, 2.0, "Up", True])
def test_invalid_actions_name_the_choices(maze, action):
    with pytest.raises(ValueError, match=r"1 \(Up\), 2 \(Right\), 3 \(Down\), 4 \(Left\)"):
        maze.step(4, action)


def test_stepping_from_goal_or_obstacle(maze):
    with pytest.raises(ValueError, match="goal"):
        maze.step(3, 1)
    with pytest.raises(ValueError, match="obstacle"):
        maze.step(5, 1)
    with pytest.raises(ValueError, match=r"\[0, 15\]"):
        maze.step(16, 1)


@pytest.mark.parametrize("kwargs, message", [
    ({"slip": 1.5}, r"slip must be a finite number in \[0, 1\]"),
    ({"slip": -0.1}, "slip"),
    ({"fire_reward": float("nan")}, "fire_reward must be a finite number"),
    ({"step_reward": float("inf")}, "step_reward"),
])
def test_invalid_rewards_and_slip(kwargs, message):
    with pytest.raises(ValueError, match=message):
        GridWorld.homework_maze(**kwargs)


def test_gamma_one_without_a_way_to_the_goal():
    world = GridWorld(["R.O.G"])
    with pytest.raises(ValueError, match=r"states \[0, 1\] cannot"):
        world.value_iteration(1.0)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        world.value_iteration(1.5)


def test_gamma_one_with_a_positive_step_reward_is_refused_at_once():
    with pytest.raises(ValueError, match=r"collect step_reward = 0.5 forever"):
        GridWorld.homework_maze(step_reward=0.5).value_iteration(1.0)
    # a positive fire reward only matters where there is fire
    GridWorld.homework_maze(fire_reward=3.0).value_iteration(1.0)
    with pytest.raises(ValueError, match="fire_reward = 3.0"):
        GridWorld(["RFG"], fire_reward=3.0).value_iteration(1.0)


def test_run_policy_follows_the_plan_without_slip_and_is_seeded(maze):
    _, policy = maze.value_iteration(0.9)
    run = maze.run_policy(policy)
    assert run.states == maze.follow(policy) == [4, 0, 1, 2, 3]
    assert run.rewards.tolist() == [-1.0, -1.0, -1.0, 0.0] and run.reached_goal
    slippery = GridWorld.homework_maze(slip=0.4)
    runs = [slippery.run_policy(policy, max_steps=30, seed=5) for _ in range(2)]
    assert runs[0] == runs[1]
    assert len(runs[0].actions) <= 30
    assert all(a == policy[s] for s, a in zip(runs[0].states, runs[0].actions, strict=False))
    with pytest.raises(ValueError, match=r"shape \(16,\)"):
        maze.run_policy(policy[:4])
