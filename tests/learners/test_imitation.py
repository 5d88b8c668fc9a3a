"""Imitation learning: labels come from the expert, DAgger lets the learner drive, fit converges."""

import csv
import math

import gymnasium
import numpy as np
import pytest
import torch

from sbrlib.core.episode import run_env_episode
from sbrlib.envs.actions import MOTOR_COMMANDS, nearest_action
from sbrlib.envs.sensing import Features
from sbrlib.learners.imitation import (
    Config,
    LabelledStates,
    collect,
    dagger_round,
    fit,
    loss_floor,
    train,
)
from sbrlib.learners.imitation import TrainingLog as ImitationLog
from sbrlib.learners.log import TrainingLog
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.policies.networks import Net
from sbrlib.policies.pid import Pid


def robot(harder=False):
    return gymnasium.make("sbrlib/SelfBalancingRobot-v0", harder=harder)


def new_net(seed=0):
    return Net(Features.size, len(MOTOR_COMMANDS), 32, 2, seed=seed)


class Constant:
    """A policy that always commands the same speed."""

    def __init__(self, command):
        self.command = command

    def __call__(self, observation):
        return self.command


def test_expert_driven_labels_are_the_experts_nearest_commands():
    log = TrainingLog()
    data = collect(Pid(), robot(), episodes=1, seed=3, log=log)
    assert len(data) == 800 and data.features.shape == (800, Features.size)
    # replay by hand: the same seeded episode, labels recomputed from the expert's commands
    episode = run_env_episode(Pid(), robot(), seed=3)
    expected = [nearest_action(MOTOR_COMMANDS, a) for a in episode.actions]
    np.testing.assert_array_equal(data.labels, expected)
    assert log.lengths == [800] and log.successes == [True] and log.total_rewards == [800.0]


def test_dagger_lets_the_learner_drive():
    # a learner that never moves falls over: the episode is short, but still labelled by the PID
    data = collect(Pid(), robot(), episodes=1, seed=3, learner=Constant(0.0))
    assert 0 < len(data) < 800
    expert_only = collect(Pid(), robot(), episodes=1, seed=3)
    assert not np.array_equal(data.features[-5:], expert_only.features[len(data) - 5:len(data)])


def test_fit_reaches_the_threshold_on_a_learnable_rule(tmp_path):
    # labels decided by the sign of the first feature: separable, so the loss falls well below ln 23
    rng = np.random.default_rng(0)
    features = rng.normal(size=(512, Features.size)).astype(np.float32)
    labels = np.where(features[:, 0] > 0, 20, 2).astype(np.int64)
    net = new_net(seed=0)
    log = tmp_path / "loss.csv"
    losses = fit(net, LabelledStates(features, labels),
                 Config(lr=1e-2, loss_threshold=0.1, max_epochs=200, label_smoothing=0.0),
                 log_path=log)
    assert losses[0] > 1.0 and losses[-1] < 0.1
    with open(log) as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["epoch", "loss"] and len(rows) == len(losses) + 1
    predictions = net(torch.from_numpy(features)).argmax(dim=1).numpy()
    assert np.mean(predictions == labels) > 0.97


def test_label_smoothing_keeps_the_network_in_doubt():
    # With smoothing 0.05 over 23 commands the best target is q = 0.95 + 0.05/23 = 0.95217 on the
    # expert's command and 0.05/23 on each other one; the loss cannot fall below its entropy,
    # -(0.95217 ln 0.95217 + 22 (0.05/23) ln(0.05/23)) = 0.3399, and the network's top
    # probability tends to 0.952 instead of 1.
    rng = np.random.default_rng(0)
    features = rng.normal(size=(512, Features.size)).astype(np.float32)
    labels = np.where(features[:, 0] > 0, 20, 2).astype(np.int64)
    net = new_net(seed=0)
    losses = fit(net, LabelledStates(features, labels),
                 Config(lr=1e-2, loss_threshold=0.0, max_epochs=150, label_smoothing=0.05))
    assert 0.3399 <= min(losses) < 0.40
    with torch.no_grad():
        top = net(torch.from_numpy(features)).exp().max(dim=1).values
    assert 0.90 < float(top.median()) < 0.97


def test_labelled_states_aggregate():
    a = LabelledStates(np.zeros((2, 4), np.float32), np.array([1, 2]))
    b = LabelledStates(np.ones((3, 4), np.float32), np.array([3, 4, 5]))
    both = a + b
    assert len(both) == 5 and both.labels.tolist() == [1, 2, 3, 4, 5]


@pytest.mark.parametrize("episodes", [0, -1])
def test_collect_needs_episodes(episodes):
    with pytest.raises(ValueError, match="episodes must be an integer >= 1"):
        collect(Pid(), robot(), episodes=episodes)


def test_behaviour_cloning_is_dagger_without_rounds():
    # 2 expert episodes of 800 steps, a few epochs: the data are the expert's, the loss falls
    config = Config(expert_episodes=2, dagger_iterations=0, max_epochs=5, loss_threshold=0.0)
    policy, log = train(robot, config)
    assert isinstance(policy, NetworkPolicy)
    assert len(log.data) == 1600 and len(log.losses) == 5 and log.losses[-1] < log.losses[0]
    np.testing.assert_array_equal(log.data.labels,
                                  collect(Pid(), robot(), episodes=2, seed=0).labels)
    assert log.episodes == 2 and log.successes == [True, True]  # the expert balances


def test_dagger_adds_learner_driven_states_labelled_by_the_expert():
    # one cloning episode (seed 0), then one round: a learner-driven episode on seed 1000 whose
    # first state is the seeded start, labelled with the expert's nearest command
    config = Config(dagger_iterations=1, dagger_episodes=1, expert_episodes=1, max_epochs=3,
                    loss_threshold=0.0)
    net = new_net(seed=0)
    policy, log = train(robot, config, net=net)
    assert policy.net is net and log.episodes == 2
    data = log.data
    cloned = collect(Pid(), robot(), episodes=1, seed=0)
    assert len(data) > len(cloned) and len(log.losses) == 6
    np.testing.assert_array_equal(data.labels[:len(cloned)], cloned.labels)
    start, _ = robot().reset(seed=1000)
    np.testing.assert_array_equal(data.features[len(cloned)], Features()(start))
    assert data.labels[len(cloned)] == nearest_action(MOTOR_COMMANDS, Pid()(start))


def test_without_a_network_train_builds_the_configs(monkeypatch):
    from sbrlib.learners import imitation

    monkeypatch.setattr(imitation, "fit", lambda *args, **kwargs: [])  # keep the first weights
    config = Config(hidden_size=5, hidden_layers=1, init_seed=4, expert_episodes=1,
                    dagger_iterations=0)
    policy, _ = train(robot, config)
    assert (policy.net.in_size, policy.net.out_size, policy.net.hidden_size,
            policy.net.hidden_layers) == (4, 23, 5, 1)
    assert policy.net.same_weights(Net(4, 23, 5, 1, seed=4))
    assert not policy.net.same_weights(Net(4, 23, 5, 1, seed=0))


@pytest.mark.parametrize("setting, message", [
    ({"lr": 0.0}, "lr"), ({"label_smoothing": 1.0}, "label_smoothing"),
    ({"dagger_iterations": -1}, "dagger_iterations"), ({"expert_episodes": 0}, "expert_episodes"),
])
def test_a_config_outside_its_ranges_is_refused(setting, message):
    with pytest.raises(ValueError, match=message):
        Config(**setting)


def test_the_smoothed_loss_floor_is_the_target_s_entropy_worked_out_by_hand():
    # 0.05 over 23 commands: 0.95 + 0.05/23 on one, 0.05/23 on each of the 22 others; 0.34,
    # the floor the module's docstring gives
    top, rest = 0.95 + 0.05 / 23, 0.05 / 23
    floor = -(top * math.log(top) + 22 * rest * math.log(rest))
    assert loss_floor(0.05) == pytest.approx(floor) and round(floor, 2) == 0.34
    assert loss_floor(0.0) == 0.0


def test_a_dagger_round_adds_the_learner_s_states_labelled_by_the_expert_and_refits():
    env = gymnasium.make("sbrlib/SelfBalancingRobot-v0", max_episode_steps=30)
    config = Config(seed=5, dagger_episodes=2, max_epochs=3, loss_threshold=0.0)
    net, start = Net(4, 23, 8, 1, seed=1), collect(Pid(), env, 1, 5)
    learner_net = Net(4, 23, 8, 1, seed=1)  # the same network, to collect by hand
    by_hand = collect(Pid(), env, 2, 5 + 2000, learner=NetworkPolicy(learner_net))
    log = ImitationLog(losses=[])
    grown = dagger_round(net, start, env, config, 2, log=log)
    assert len(grown) == len(start) + len(by_hand) and len(log.lengths) == 2
    assert np.array_equal(grown.labels[len(start):], by_hand.labels)
    assert len(log.losses) == 3 and not net.same_weights(learner_net)
    with pytest.raises(ValueError, match="k must be an integer >= 1"):
        dagger_round(net, start, env, config, 0)
