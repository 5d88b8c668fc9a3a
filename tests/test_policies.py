"""Features and NetworkPolicy: the memory a network needs, and the shipped checkpoint."""

import numpy as np
import pytest
import torch

from sbrlib.actions import MOTOR_COMMANDS
from sbrlib.networks import Net
from sbrlib.policies import FEATURE_SCALES, Features, NetworkPolicy, load_policy


def test_features_by_hand():
    features = Features(dt=0.02)
    first = features([12.0, 11.0, 90.0])        # error 1 cm, integral 0.02 cm s, rate 0
    np.testing.assert_allclose(first * FEATURE_SCALES, [1.0, 0.02, 0.0, 90.0], rtol=1e-6)
    second = features([11.0, 12.0, 180.0])      # error -1: integral 0, rate -2/0.02 = -100 cm/s
    np.testing.assert_allclose(second * FEATURE_SCALES, [-1.0, 0.0, -100.0, 180.0], atol=1e-5)
    features.reset()
    np.testing.assert_allclose(features([12.0, 11.0, 0.0]) * FEATURE_SCALES, [1, 0.02, 0, 0],
                               atol=1e-6)


def test_features_reject_bad_observations():
    with pytest.raises(ValueError, match="3 finite numbers"):
        Features()([1.0, float("nan"), 0.0])


def _net_preferring(index):
    net = Net(Features.size, len(MOTOR_COMMANDS), hidden_size=4, hidden_layers=1)
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
        net.layers[-2].bias[index] = 5.0
    return net


def test_greedy_policy_takes_the_most_probable_command():
    policy = NetworkPolicy(_net_preferring(3))
    assert policy([11.0, 11.0, 0.0]) == MOTOR_COMMANDS[3]
    assert policy.last_index == 3


def test_sampling_policy_follows_the_probabilities():
    # logits: 5 for index 3, 0 for the 22 others -> p(3) = e^5 / (e^5 + 22)
    policy = NetworkPolicy(_net_preferring(3), greedy=False,
                           generator=torch.Generator().manual_seed(0))
    picks = [policy([11.0, 11.0, 0.0]) == MOTOR_COMMANDS[3] for _ in range(2000)]
    assert np.mean(picks) == pytest.approx(np.e**5 / (np.e**5 + 22), abs=0.03)


def test_action_count_must_match_the_network():
    with pytest.raises(ValueError, match="scores 23 actions but 3 were given"):
        NetworkPolicy(_net_preferring(0), actions=[-1.0, 0.0, 1.0])


def test_shipped_imitation_policy_balances():
    from sbrlib import evaluate
    assert evaluate(load_policy("imitation"), episodes=3) == 3


def test_unknown_policy_name():
    with pytest.raises(ValueError, match="unknown policy 'expert'"):
        load_policy("expert")
