"""The shipped models: the registry, loading, and the retraining command's report."""

import gymnasium
import numpy as np
import pytest

import sbrlib
from sbrlib.core.episode import run_env_episode
from sbrlib.course import shipped
from sbrlib.course.shipped import MODELS_SHIPPED, load_policy
from sbrlib.envs.ballchase import catches
from sbrlib.envs.robot import DISCRETE_ENV_ID
from sbrlib.envs.robot_episode import evaluate
from sbrlib.policies.discretisers import TablePolicy
from sbrlib.policies.network_policies import GreedyPolicy


def test_every_registered_model_has_its_file_and_loads():
    for name, model in MODELS_SHIPPED.items():
        assert model.path.is_file(), f"{name}: {model.path} is missing; run make models"
        assert callable(load_policy(name))
        assert 0 < model.minimum <= model.out_of


def test_the_shipped_imitation_policy_balances():
    assert evaluate(load_policy("imitation"), episodes=3) == 3
    assert sbrlib.load_policy is load_policy


def test_unknown_policy_name():
    with pytest.raises(ValueError, match="unknown policy 'expert'; choose one of"):
        load_policy("expert")


def test_the_ball_chase_tables_are_registered():
    env = gymnasium.make("sbrlib/BallChase-v0")
    observation, _ = env.reset(seed=0)
    for name in ("ballchase-fixed", "ballchase-moving"):
        policy = sbrlib.load_policy(name)
        assert isinstance(policy, TablePolicy) and policy.q.shape == (24, 27)
        assert env.action_space.contains(policy(observation))
        assert MODELS_SHIPPED[name].out_of == 50
        assert catches(policy, episodes=3, moving_ball=name == "ballchase-moving") == 3


def test_the_ball_chase_network_takes_the_default_observation():
    policy = sbrlib.load_policy("ballchase-network")
    assert isinstance(policy, GreedyPolicy) and policy.net.in_size == 4
    assert catches(policy, episodes=3, moving_ball=True) == 3


@pytest.mark.parametrize("name", ["cartpole-reinforce", "cartpole-dqn"])
def test_the_shipped_cartpole_policies_return_an_action_and_balance(name):
    policy = load_policy(name)
    assert policy(np.zeros(4, dtype=np.float32)) in (0, 1)
    env = gymnasium.make("CartPole-v1")  # three of the held-out seeds the figure is taken on
    assert all(run_env_episode(policy, env, seed).total_reward >= 400
               for seed in shipped.CARTPOLE_HELD_OUT_SEEDS[:3])


def test_the_shipped_robot_dqn_balances_the_discrete_robot():
    env = gymnasium.make(DISCRETE_ENV_ID, observation="features")
    policy = load_policy("robot-dqn")
    assert all(not run_env_episode(policy, env, shipped.HELD_OUT_SEEDS[0] + i).terminated
               for i in range(2))
    with pytest.raises(ValueError, match="observations of 4 numbers"):
        policy(np.zeros(3))  # the sensors observation is not what it reads


@pytest.mark.parametrize("name, figures, printed", [
    ("imitation", (250, 244), ("250/250", "244/250", ">= 245")),  # a count one below its promise
    ("cartpole-dqn", (496.42, 474.5), ("496.42/500", "474.5/500", ">= 475")),  # a mean return
])
def test_retraining_reports_each_figure_against_its_promise(tmp_path, monkeypatch, capsys, name,
                                                            figures, printed):
    # a stand-in recipe: "training" copies the shipped file, and the figures are fixed: the
    # shipped file's, then the retrained one's, below the promise
    model = MODELS_SHIPPED[name]
    figures = iter(figures)
    fake = shipped.Model(model.name, model.file, model.load,
                         lambda path: path.write_bytes(model.path.read_bytes()),
                         lambda policy: next(figures), model.out_of, model.minimum, model.what)
    monkeypatch.setitem(MODELS_SHIPPED, name, fake)
    assert shipped.main([name, "--out", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert all(text in out for text in printed) and "BELOW" in out
