"""The RL Zoo files in hyperparams/: one entry per registered env that each algorithm can learn,
and every entry's env keyword arguments and wrappers build the env it names, with the spaces the
algorithm needs; an entry that restates a recipe of the registry agrees with it. (``benchmarks/
rl_zoo.py`` trains them; rl_zoo3 is not needed here: its ``env_wrapper`` format is read the way
``rl_zoo3.utils.get_wrapper_class`` reads it.)"""

import importlib
from pathlib import Path

import gymnasium
import numpy as np
import pytest
import yaml
from gymnasium import spaces

import sbrlib  # noqa: F401  (registers the envs)
from sbrlib.course.maintainer.registry import RECIPES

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


def test_the_robot_s_dqn_entry_is_the_robot_dqn_recipe_where_they_share_a_setting():
    entry = entries("dqn")["sbrlib/SelfBalancingRobotDiscrete-v0"]
    recipe = RECIPES["robot-dqn"]
    config = recipe.config
    shared = {"n_timesteps": config.total_timesteps, "learning_starts": config.learning_starts,
              "batch_size": config.batch_size, "gamma": config.gamma,
              "target_update_interval": config.target_network_frequency,
              "train_freq": config.train_frequency, "gradient_steps": config.gradient_steps,
              "exploration_fraction": config.exploration_fraction,
              "exploration_final_eps": config.end_e,
              "policy_kwargs": f"dict(net_arch={[config.hidden_size] * config.hidden_layers})"}
    assert {name: entry[name] for name in shared} == shared
    assert recipe.trained_on.kwargs == {"observation": "features"}
    assert entry["env_wrapper"] == "sbrlib.envs.robot.FeaturesObservation"
    # where the file says they differ: the step decays to 0, and the buffer holds the whole run
    assert entry["learning_rate"] == f"lin_{config.lr:.1e}".replace("e-0", "e-")
    assert entry["buffer_size"] == config.total_timesteps != config.buffer_size
