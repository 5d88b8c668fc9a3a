"""The shared episode record (lengths, totals, discounted returns) and the one recorded episode of
any gymnasium env."""

import gymnasium
import numpy as np
import pytest

import sbrlib  # noqa: F401  (registers the envs)
from sbrlib.core.episode import Episode, run_env_episode
from sbrlib.envs.robot import DISCRETE_ENV_ID
from sbrlib.envs.robot_episode import run_episode


def test_an_episode_of_three_steps():
    episode = Episode(observations=np.zeros((4, 2)), actions=np.array([0, 1, 0]),
                      rewards=np.array([1.0, 1.0, 0.0]), terminated=True)
    assert episode.steps == len(episode) == 3 and episode.total_reward == 2.0
    # gamma 0.5: G = (1 + 0.5 * 1, 1, 0) = (1.5, 1, 0)
    np.testing.assert_allclose(episode.returns(0.5), [1.5, 1.0, 0.0])
    assert episode.frames == []
    with pytest.raises(TypeError):
        Episode(np.zeros((1, 2)), np.zeros(0), np.zeros(0), False)  # fields by keyword only


def test_run_env_episode_records_a_ball_chase_catch():
    env = gymnasium.make("sbrlib/BallChase-v0", render_mode="rgb_array")
    forward = 11  # 0.5 m ahead is caught on the third step (see test_omni)
    env_reset = env.reset

    def reset(seed=None, options=None):
        return env_reset(seed=seed, options={"robot_pose": (0.0, 0.0, 0.0),
                                             "ball_position": (0.5, 0.0)})

    class Forward:
        resets = 0

        def reset(self):
            self.resets += 1

        def __call__(self, observation):
            return forward

    env.reset = reset
    policy = Forward()
    episode = run_env_episode(policy, env, seed=0, render=True)
    assert type(episode) is Episode and policy.resets == 1
    assert episode.steps == 3 and episode.terminated
    assert episode.total_reward == pytest.approx(10 - 0.02)
    assert episode.observations.shape == (4, 7) and len(episode.frames) == 4
    with pytest.raises(ValueError, match="render_mode"):
        run_env_episode(policy, gymnasium.make("sbrlib/BallChase-v0"), 0, render=True)
    with pytest.raises(ValueError, match="render must be True or False"):
        run_env_episode(policy, env, 0, render="yes")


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
    robot = run_episode(lambda observation: 0.0, seed=4)
    assert episode.steps == robot.steps and episode.terminated == robot.terminated
    np.testing.assert_array_equal(episode.rewards, robot.rewards)
    np.testing.assert_array_equal(episode.observations, robot.observations.astype(np.float32))
    assert len(episode.frames) == episode.steps + 1 and episode.frames[0].shape == (200, 400, 3)
