"""Tabular Q-learning: the update by hand, epsilon's schedule, convergence on a toy env to the
values worked out by value iteration, reproducibility, CartPole through a Grid, bad input."""

import gymnasium
import numpy as np
import pytest

from sbrlib.learners.qlearning import Config, epsilon_greedy, epsilon_schedule, q_update, train
from sbrlib.policies.discretisers import BallQuadrant, Grid
from sbrlib.policies.tables import TablePolicy


class Corridor(gymnasium.Env):
    """Two states. In state 0, action 1 moves to state 1, action 0 stays. In state 1, action 1
    ends the episode with reward 1, action 0 goes back to state 0. All other rewards are 0."""

    observation_space = gymnasium.spaces.Discrete(2)
    action_space = gymnasium.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state, self.steps = 0, 0
        return 0, {}

    def step(self, action):
        self.steps += 1
        if self.state == 1 and action == 1:
            return 1, 1.0, True, False, {}
        self.state = 1 if (self.state == 0 and action == 1) else 0
        return self.state, 0.0, False, self.steps >= 20, {}


class Identity:
    n_states = 2

    def __call__(self, observation):
        return int(observation)


def test_q_update_on_a_two_state_toy_by_hand():
    q = np.array([[0.0, 0.0], [1.0, 3.0]])
    # target = -1 + 0.9 * max(1, 3) = 1.7; error 1.7; Q[0, 1] = 0 + 0.5 * 1.7
    assert q_update(q, 0, 1, -1.0, 1, False, 0.5, 0.9) == pytest.approx(1.7)
    np.testing.assert_allclose(q, [[0.0, 0.85], [1.0, 3.0]])
    # terminal: target = r = 10; error 10 - 0.85; Q[0, 1] = 0.85 + 0.5 * 9.15 = 5.425
    assert q_update(q, 0, 1, 10.0, 1, True, 0.5, 0.9) == pytest.approx(9.15)
    np.testing.assert_allclose(q, [[0.0, 5.425], [1.0, 3.0]])


def test_epsilon_schedule_is_the_reports():
    e = epsilon_schedule(Config(episodes=300))
    np.testing.assert_allclose(e[:3], [1.0, 0.98, 0.9604])
    # 0.98**227 = 0.0102 > 0.01 >= 0.98**228
    assert e[227] == pytest.approx(0.98**227) and e[227] > 0.01
    assert e[228] == 0.01 and np.all(e[228:] == 0.01)


def test_epsilon_greedy():
    rng = np.random.default_rng(0)
    row = np.array([0.0, 2.0, 2.0, -1.0])
    assert {epsilon_greedy(row, 0.0, rng) for _ in range(50)} == {1}  # first of the ties
    picks = [epsilon_greedy(row, 1.0, rng) for _ in range(4000)]
    np.testing.assert_allclose(np.bincount(picks, minlength=4) / 4000, 0.25, atol=0.03)


def test_q_learning_finds_the_corridors_values():
    # optimal values, by value iteration: Q(1,1) = 1, Q(0,1) = g, Q(0,0) = Q(1,0) = g^2
    gamma = 0.9
    q_star = np.zeros((2, 2))
    for _ in range(200):
        v = q_star.max(axis=1)
        q_star = np.array([[gamma * v[0], gamma * v[1]], [gamma * v[0], 1.0]])
    np.testing.assert_allclose(q_star, [[0.81, 0.9], [0.81, 1.0]])
    config = Config(Identity(), episodes=400, lr=0.5, gamma=gamma, epsilon_decay=0.99,
                    epsilon_min=0.3)
    policy, log = train(Corridor, config, progress=False)
    assert isinstance(policy, TablePolicy) and policy.discretiser is config.discretiser
    np.testing.assert_allclose(policy.q, q_star, atol=1e-3)
    assert log.visits.sum() == log.steps == sum(log.lengths)
    # the corridor reports no success, so one is an episode cut off by its step limit: one that
    # never reached the goal (total reward 0); the last one, acting greedily, reached it
    assert log.episodes == 400 and log.total_rewards[-1] == 1.0
    assert log.successes == [total == 0.0 for total in log.total_rewards]


def test_training_is_reproducible_bit_for_bit():
    def chase():
        return gymnasium.make("sbrlib/BallChase-v0")

    first, first_log = train(chase, Config(BallQuadrant(), episodes=8, seed=5),
                             progress=False)
    second, second_log = train(chase, Config(BallQuadrant(), episodes=8, seed=5),
                               progress=False)
    np.testing.assert_array_equal(first.q, second.q)
    assert first_log.lengths == second_log.lengths
    third, _ = train(chase, Config(BallQuadrant(), episodes=8, seed=6), progress=False)
    assert not np.array_equal(first.q, third.q)


def test_the_same_learner_runs_on_cartpole_through_a_grid():
    grid = Grid(low=(-2.4, -3, -0.21, -3.5), high=(2.4, 3, 0.21, 3.5), bins=(3, 3, 6, 3))
    policy, log = train(lambda: gymnasium.make("CartPole-v1"), Config(grid, episodes=20),
                        progress=False)
    assert policy.q.shape == (162, 2) and np.any(policy.q != 0)
    assert log.total_rewards == [float(n) for n in log.lengths]  # CartPole pays 1 per step


@pytest.mark.parametrize("setting, message", [
    ({"lr": 0.0}, "alpha"), ({"gamma": 1.5}, "gamma"), ({"episodes": -1}, "integer >= 1"),
    ({"epsilon_min": 2.0}, "epsilon_min must be"), ({"epsilon_decay": "0.98"}, "real number"),
    ({"discretiser": object()}, "discretiser must be a callable"),
])
def test_a_config_outside_its_ranges_is_refused(setting, message):
    with pytest.raises(ValueError, match=message):
        Config(**setting)


def test_envs_it_cannot_learn_are_refused():
    with pytest.raises(ValueError, match="Discrete actions"):
        train(lambda: gymnasium.make("Pendulum-v1"),
              Config(Grid((-1, -1, -8), (1, 1, 8), (2, 2, 2))), progress=False)
    with pytest.raises(ValueError, match="progress must be True or False"):
        train(Corridor, Config(Identity()), progress="no")
