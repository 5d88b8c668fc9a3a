"""What a learner needs of an env and of a network: refused by name before any training."""

import gymnasium
import pytest

import sbrlib  # noqa: F401  (registers the envs)
from sbrlib.learners.spaces import check_network, checked_env
from sbrlib.policies.networks import Net


def test_an_env_a_learner_cannot_learn_is_refused_by_name():
    with pytest.raises(ValueError, match="DQN needs Discrete actions; sbrlib/SelfBalancing"):
        checked_env(gymnasium.make("sbrlib/SelfBalancingRobot-v0"), "DQN")
    with pytest.raises(ValueError, match="REINFORCE needs a flat Box observation"):
        checked_env(gymnasium.make("FrozenLake-v1"), "REINFORCE")
    assert checked_env(gymnasium.make("FrozenLake-v1"), "Q-learning", flat_observation=False)
    features = gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0", observation="features")
    assert checked_env(features, "DQN") is features


def test_a_network_must_have_the_envs_sizes():
    env = gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0")  # 3 readings, 23 commands
    check_network(Net(3, 23), env)
    with pytest.raises(ValueError, match="maps 3 inputs to 2 outputs; this env needs 3 inputs "
                                         r"\(its observation\) and 23 outputs"):
        check_network(Net(3, 2), env)
    with pytest.raises(ValueError, match="maps 4 inputs to 23 outputs"):
        check_network(Net(4, 23), env)
