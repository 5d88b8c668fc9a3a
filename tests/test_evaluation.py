"""Running policies: recorded episodes, success counts, seeds shared with CartPole and the env;
recorded episodes of any gymnasium env."""

import gymnasium
import numpy as np
import pytest

import sbrlib  # noqa: F401  (registers the env)
from sbrlib.env import DISCRETE_ENV_ID
from sbrlib.evaluation import evaluate, run_env_episode, run_episode
from sbrlib.homework import CartPole
from sbrlib.pid import Pid


def still(observation):
    return 0.0


def test_run_episode_records_a_fall():
    episode = run_episode(still, seed=2, render=True)
    assert not episode.balanced and episode.steps < 200
    assert episode.observations.shape == (episode.steps + 1, 3)
    assert episode.tilts.shape == episode.positions.shape == episode.times.shape
    assert abs(episode.tilts[-1]) > 30.0 and np.all(episode.actions == 0.0)
    assert len(episode.frames) == 1 + (episode.steps + 1) // 2
    assert episode.terminated and episode.rewards.tolist() == [1.0] * (episode.steps - 1) + [0.0]


def test_seeds_match_cartpole_and_the_gym_env():
    first = run_episode(still, seed=11).observations[0]
    np.testing.assert_array_equal(first, CartPole().reset(seed=11))
    env_first, _ = gymnasium.make("sbrlib/SelfBalancingRobot-v0").reset(seed=11)
    np.testing.assert_array_equal(first.astype(np.float32), env_first)


def test_evaluate_counts_balanced_episodes_and_resets_the_policy():
    class CountingPid(Pid):
        resets = 0

        def reset(self):
            CountingPid.resets += 1
            super().reset()

    assert evaluate(CountingPid(), episodes=3, seed=0) == 3
    assert CountingPid.resets == 3
    assert evaluate(still, episodes=3) == 0
    full = run_episode(Pid(), seed=1)
    assert full.balanced and full.steps == 800


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_evaluate_needs_a_positive_episode_count(bad):
    with pytest.raises(ValueError, match="episodes must be an integer >= 1"):
        evaluate(still, episodes=bad)


def test_a_policy_that_answers_a_bool_is_refused():
    with pytest.raises(ValueError, match="action must be a number"):
        run_episode(lambda observation: True)


def test_run_env_episode_records_a_gymnasium_episode():
    class Counting:  # pushes right; counts its resets
        resets = 0

        def reset(self):
            self.resets += 1

        def __call__(self, observation):
            return 1

    policy, env = Counting(), gymnasium.make("CartPole-v1")
    episode = run_env_episode(policy, env, seed=3)
    assert policy.resets == 1 and episode.terminated and episode.frames == []
    assert episode.observations.shape == (episode.steps + 1, 4)
    assert episode.actions.tolist() == [1] * episode.steps
    assert episode.rewards.tolist() == [1.0] * episode.steps  # CartPole pays the last step too
    np.testing.assert_array_equal(episode.observations[0], env.reset(seed=3)[0])
    assert run_env_episode(policy, env, seed=3) == episode
    for kwargs, message in (({"seed": -1}, "seed must be an integer >= 0"),
                            ({"seed": 0, "render": True}, "render_mode='rgb_array'"),
                            ({"seed": 0, "render": "yes"}, "render must be True or False")):
        with pytest.raises(ValueError, match=message):
            run_env_episode(policy, env, **kwargs)


def test_run_env_episode_on_the_robot_env_is_run_episode():
    env = gymnasium.make(DISCRETE_ENV_ID, render_mode="rgb_array")
    episode = run_env_episode(lambda observation: 11, env, seed=4, render=True)  # motor off
    robot = run_episode(still, seed=4)
    assert episode.steps == robot.steps and episode.terminated == robot.terminated
    np.testing.assert_array_equal(episode.rewards, robot.rewards)
    np.testing.assert_array_equal(episode.observations, robot.observations.astype(np.float32))
    assert len(episode.frames) == episode.steps + 1 and episode.frames[0].shape == (200, 400, 3)
