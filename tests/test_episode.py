"""The shared episode record: lengths, totals and discounted returns."""

import numpy as np
import pytest

from sbrlib.episode import Episode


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
    import gymnasium

    import sbrlib  # noqa: F401  (registers the env)
    from sbrlib.episode import run_env_episode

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
