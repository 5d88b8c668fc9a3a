"""The gymnasium face of the robot: registration, check_env, types, termination, seeding."""

import dataclasses

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sbrlib  # noqa: F401  (registers the env)
from sbrlib.env import ENV_ID, SelfBalancingRobotEnv
from sbrlib.robot import PARAMS, Robot


# Two advisories are by design: the homework's action range is [-70, 70], and an encoder counts
# without bound.
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space:UserWarning")
@pytest.mark.filterwarnings("ignore:.*Box observation space m.*infinity:UserWarning")
@pytest.mark.parametrize("harder", [False, True])
def test_registered_env_passes_the_gymnasium_checker(harder):
    env = gymnasium.make(ENV_ID, harder=harder, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    assert env.spec.max_episode_steps == 800


def test_step_types_and_spaces():
    env = gymnasium.make(ENV_ID)
    observation, info = env.reset(seed=0)
    assert observation.dtype == np.float32 and observation.shape == (3,) and info == {}
    assert env.observation_space.contains(observation)
    observation, reward, terminated, truncated, _ = env.step(np.array([5.0], dtype=np.float32))
    assert type(terminated) is bool and type(truncated) is bool and type(reward) is float
    assert reward == 1.0 and not terminated and not truncated


def test_falling_terminates_with_zero_reward():
    env = gymnasium.make(ENV_ID)
    env.reset(seed=1)
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated):
        _, reward, terminated, truncated, _ = env.step(np.zeros(1, dtype=np.float32))
        steps += 1
    assert terminated and not truncated and reward == 0.0 and steps < 200


def test_step_limit_truncates_the_unwrapped_env_too():
    env = SelfBalancingRobotEnv()
    env.robot = Robot(params=dataclasses.replace(PARAMS, episode_steps=3))
    env.reset(seed=0)
    results = [env.step(np.zeros(1)) for _ in range(3)]
    assert [r[3] for r in results] == [False, False, True]
    assert not any(r[2] for r in results)


def test_same_seed_same_episode_and_matches_the_shared_robot():
    def rollout(env, seed):
        rng = np.random.default_rng(0)
        observations = [env.reset(seed=seed)[0]]
        for _ in range(50):
            observation, _, terminated, truncated, _ = env.step(
                rng.uniform(-70, 70, size=1).astype(np.float32))
            observations.append(observation)
            if terminated or truncated:
                break
        return np.array(observations)

    env = gymnasium.make(ENV_ID, harder=True)
    first = rollout(env, 3)
    np.testing.assert_array_equal(first, rollout(env, 3))
    np.testing.assert_array_equal(first, rollout(gymnasium.make(ENV_ID, harder=True), 3))
    assert not np.array_equal(first, rollout(env, 4))


def test_nan_action_raises_and_render_gives_a_frame():
    env = gymnasium.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    before = env.unwrapped.robot.observation()
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan], dtype=np.float32))
    np.testing.assert_array_equal(before, env.unwrapped.robot.observation())
    frame = env.render()
    assert frame.shape == (200, 400, 3) and frame.dtype == np.uint8
    with pytest.raises(ValueError, match="render_mode"):
        SelfBalancingRobotEnv(render_mode="human")
