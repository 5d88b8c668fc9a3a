"""improve_policy against updates worked out by hand, its baseline, and its input checks."""

import numpy as np
import pytest
import torch

from sbrlib import Net, discounted_returns
from sbrlib.policies import CHECKPOINTS
from sbrlib.reinforce import (
    Rollout,
    RunningMeanBaseline,
    full_episode_returns,
    improve_policy,
    log_policy,
    train,
)

torch.set_num_threads(1)
STATES = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]], dtype=np.float32)


def make_net(seed: int = 0) -> Net:
    torch.manual_seed(seed)
    return Net(4, 3, hidden_size=8, hidden_layers=1)


def log_pi(net, state, action) -> float:
    with torch.no_grad():
        return float(log_policy(net, torch.from_numpy(state[None]))[0, action])


def sgd_step(net, rollout, gamma=0.5, lr=0.01):
    optimizer = torch.optim.SGD(net.parameters(), lr=lr)
    return improve_policy(net, optimizer, rollout, gamma, max_grad_norm=None)


def test_baseline_is_the_never_falling_return():
    # (1 - gamma**(800 - t)) / (1 - gamma): 800 rewards of 1 summed backwards
    baseline = full_episode_returns(0.9)
    assert baseline.shape == (800,)
    assert baseline[0] == pytest.approx((1 - 0.9 ** 800) / 0.1)
    assert baseline[-1] == pytest.approx(1.0)
    assert baseline[-2] == pytest.approx(1.9)


def test_positive_advantage_raises_log_prob():
    # one step, reward 3: G_0 = 3, B_0 = (1 - 0.5**800) / 0.5 = 2, advantage +1
    net = make_net()
    before = log_pi(net, STATES[0], 2)
    sgd_step(net, Rollout(STATES[:1], np.array([2]), np.array([3.0]), fell=False))
    assert log_pi(net, STATES[0], 2) > before


def test_negative_advantage_lowers_log_prob():
    # one step, reward 0 (it fell): G_0 = 0, B_0 = 2, advantage -2
    net = make_net()
    before = log_pi(net, STATES[0], 2)
    sgd_step(net, Rollout(STATES[:1], np.array([2]), np.array([0.0]), fell=True))
    assert log_pi(net, STATES[0], 2) < before


def test_balanced_steps_get_no_update():
    # rewards of 1 up to the end of an 800-step episode: G_t = B_t, the gradient is zero
    net = make_net()
    before = [p.detach().clone() for p in net.parameters()]
    states = np.repeat(STATES[:1], 800, axis=0)
    sgd_step(net, Rollout(states, np.zeros(800, dtype=np.int64), np.ones(800), fell=False))
    for old, new in zip(before, net.parameters(), strict=True):
        torch.testing.assert_close(old, new.detach())


def test_two_step_episode_matches_hand_update():
    # rewards (3, 0), gamma 0.5: G = (3 + 0.5*0, 0) = (3, 0); B = (2, 2) up to 0.5**799;
    # advantages (+1, -2); loss = -(1 * log pi(a0|s0) - 2 * log pi(a1|s1)) / 2
    gamma, lr = 0.5, 0.01
    rollout = Rollout(STATES, np.array([2, 0]), np.array([3.0, 0.0]), fell=True)
    np.testing.assert_allclose(discounted_returns(rollout.rewards, gamma), [3.0, 0.0])
    np.testing.assert_allclose(full_episode_returns(gamma)[:2], [2.0, 2.0])

    net, reference = make_net(), make_net()
    up_before, down_before = log_pi(net, STATES[0], 2), log_pi(net, STATES[1], 0)
    sgd_step(net, rollout, gamma, lr)

    log_probs = log_policy(reference, torch.from_numpy(STATES))
    hand_loss = -(1.0 * log_probs[0, 2] - 2.0 * log_probs[1, 0]) / 2
    reference.zero_grad()
    hand_loss.backward()
    with torch.no_grad():
        for p in reference.parameters():
            p -= lr * p.grad
    for mine, hand in zip(net.parameters(), reference.parameters(), strict=True):
        torch.testing.assert_close(mine.detach(), hand.detach())
    assert log_pi(net, STATES[0], 2) > up_before
    assert log_pi(net, STATES[1], 0) < down_before


@pytest.mark.parametrize("gamma", [-0.1, 1.0, 1.5, float("nan")])
def test_gamma_out_of_range_raises(gamma):
    net = make_net()
    rollout = Rollout(STATES[:1], np.array([0]), np.array([1.0]), fell=False)
    with pytest.raises(ValueError, match=r"\[0, 1\)"):
        sgd_step(net, rollout, gamma)


def test_bad_episodes_raise_and_change_nothing():
    net = make_net()
    before = [p.detach().clone() for p in net.parameters()]
    empty = Rollout(np.zeros((0, 4), np.float32), np.zeros(0, np.int64), np.zeros(0), fell=True)
    with pytest.raises(ValueError, match="empty"):
        sgd_step(net, empty)
    with pytest.raises(ValueError, match="empty"):
        sgd_step(net, [])
    with pytest.raises(ValueError, match="one row per step"):
        sgd_step(net, Rollout(STATES, np.array([0]), np.array([1.0, 1.0]), fell=False))
    with pytest.raises(ValueError, match=r"\[0, 2\]"):
        sgd_step(net, Rollout(STATES[:1], np.array([3]), np.array([1.0]), fell=False))
    for old, new in zip(before, net.parameters(), strict=True):
        torch.testing.assert_close(old, new.detach())


def test_running_mean_baseline_by_hand():
    # decay 0.5: first episode sets the mean, the second moves it half-way; unreached steps are 0
    baseline = RunningMeanBaseline(0.5, steps=3, decay=0.5)
    baseline.update([Rollout(STATES, np.array([0, 0]), np.array([1.0, 0.0]), fell=True)])
    np.testing.assert_allclose(baseline.values, [1.0, 0.0, 0.0])
    baseline.update([Rollout(STATES[:1], np.array([0]), np.array([3.0]), fell=False)])
    np.testing.assert_allclose(baseline.values, [2.0, 0.0, 0.0])


def test_explicit_baseline_is_subtracted():
    # baseline (3, -1) on rewards (3, 0): advantages (0, +1); only the second action moves
    net, reference = make_net(), make_net()
    rollout = Rollout(STATES, np.array([2, 0]), np.array([3.0, 0.0]), fell=True)
    optimizer = torch.optim.SGD(net.parameters(), lr=0.01)
    improve_policy(net, optimizer, rollout, 0.5, max_grad_norm=None, baseline=np.array([3.0, -1.0]))
    hand_loss = -(1.0 * log_policy(reference, torch.from_numpy(STATES))[1, 0]) / 2
    hand_loss.backward()
    with torch.no_grad():
        for p in reference.parameters():
            p -= 0.01 * p.grad
    for mine, hand in zip(net.parameters(), reference.parameters(), strict=True):
        torch.testing.assert_close(mine.detach(), hand.detach())
    with pytest.raises(ValueError, match="baseline"):
        improve_policy(net, optimizer, rollout, 0.5, baseline=np.array([1.0]))


def test_train_stops_after_the_streak():
    # the shipped imitation network balances the normal robot: one success ends a streak of 1
    agent = Net.from_checkpoint(CHECKPOINTS["imitation"])
    log = train(agent, harder=False, success_streak=1, max_episodes=3, progress=False)
    assert log.solved and log.episodes == 1 and log.lengths == [800]
    with pytest.raises(ValueError, match="baseline"):
        train(agent, baseline="average", max_episodes=1, progress=False)
