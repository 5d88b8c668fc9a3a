"""The RL Zoo files in hyperparams/: one entry per registered env that each algorithm can learn,
and every entry's env keyword arguments and wrappers build the env it names, with the spaces the
algorithm needs. (``benchmarks/rl_zoo.py`` trains them; rl_zoo3 is not needed here: its
``env_wrapper`` format is read the way ``rl_zoo3.utils.get_wrapper_class`` reads it.)"""

import importlib
from pathlib import Path

import gymnasium
import numpy as np
import pytest
import yaml
from gymnasium import spaces

import sbrlib  # noqa: F401  (registers the envs)

HYPERPARAMS = Path(__file__).resolve().parents[1] / "hyperparams"
SBRLIB_ENVS = sorted(env_id for env_id in gymnasium.registry if env_id.startswith("sbrlib/"))


def entries(algo: str) -> dict:
    return yaml.safe_load((HYPERPARAMS / f"{algo}.yml").read_text())


def wrapped(env_id: str, entry: dict) -> gymnasium.Env:
    """The env as RL Zoo builds it: gymnasium.make with env_kwargs, then each env_wrapper."""
    env = gymnasium.make(env_id, **(entry.get("env_kwargs") or {}))
    wrappers = entry.get("env_wrapper") or []
    for wrapper in wrappers if isinstance(wrappers, list) else [wrappers]:
        name, kwargs = next(iter(wrapper.items())) if isinstance(wrapper, dict) else (wrapper, {})
        module, _, attribute = name.rpartition(".")
        env = getattr(importlib.import_module(module), attribute)(env, **(kwargs or {}))
    return env


def test_every_registered_env_has_a_ppo_entry_and_dqn_where_its_actions_are_discrete():
    assert sorted(entries("ppo")) == SBRLIB_ENVS
    discrete = [env_id for env_id in SBRLIB_ENVS
                if isinstance(gymnasium.make(env_id).action_space, spaces.Discrete)]
    assert sorted(entries("dqn")) == discrete == ["sbrlib/BallChase-v0",
                                                  "sbrlib/SelfBalancingRobotDiscrete-v0"]


# (gymnasium's RescaleAction builds its float32 Box from float64 bounds and says so)
@pytest.mark.filterwarnings("ignore:.*precision lowered by casting to float32")
@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_every_entry_builds_its_env_with_the_spaces_its_algorithm_needs(algo):
    for env_id, entry in entries(algo).items():
        assert entry["policy"] == "MlpPolicy" and entry["n_timesteps"] > 0, env_id
        env = wrapped(env_id, entry)
        observation, _ = env.reset(seed=0)
        assert env.observation_space.shape == observation.shape and observation.ndim == 1
        if isinstance(env.action_space, spaces.Box):  # PPO's Gaussian policy: [-1, 1]
            assert algo == "ppo"
            np.testing.assert_array_equal(env.action_space.low, -1.0)
            np.testing.assert_array_equal(env.action_space.high, 1.0)
        else:
            assert isinstance(env.action_space, spaces.Discrete)
        for _ in range(5):
            env.step(env.action_space.sample())
