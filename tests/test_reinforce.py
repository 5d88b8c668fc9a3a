"""improve_policy against updates worked out by hand, its baseline, and its input checks; the
side-by-side training episodes against single ones."""

import numpy as np
import pytest
import torch

from sbrlib import MOTOR_COMMANDS, Net, discounted_returns, run_episode
from sbrlib.policies import CHECKPOINTS, NetworkPolicy
from sbrlib.reinforce import (
    Rollout,
    batch_mean_returns,
    improve_policy,
    log_policy,
    run_training_batch,
    train,
)
from sbrlib.robot import Robot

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


def test_batch_mean_baseline_by_hand():
    # gamma 0.5: rewards (1, 1) give G = (1 + 0.5, 1) = (1.5, 1); (3,) gives G = (3,). Step 0 has
    # both episodes, (1.5 + 3) / 2 = 2.25; step 1 only the first, which is still running: 1
    episodes = [Rollout(STATES, np.array([0, 0]), np.array([1.0, 1.0]), fell=False),
                Rollout(STATES[:1], np.array([0]), np.array([3.0]), fell=False)]
    np.testing.assert_allclose(batch_mean_returns(episodes, 0.5), [2.25, 1.0])


def test_better_than_the_batch_raises_log_prob_and_worse_lowers_it():
    # one-step episodes with the same state and action. Rewards 3 and 1 against a baseline of 0:
    # advantages (3, 1), std 1, both positive: the action becomes more likely. A fall (reward 0)
    # against a baseline of 1: advantage -1 (a single value has std 0 and is left unscaled).
    net = make_net()
    before = log_pi(net, STATES[0], 2)
    up = Rollout(STATES[:1], np.array([2]), np.array([3.0]), fell=False)
    also_up = Rollout(STATES[:1], np.array([2]), np.array([1.0]), fell=False)
    optimizer = torch.optim.SGD(net.parameters(), lr=0.01)
    improve_policy(net, optimizer, [up, also_up], 0.5, max_grad_norm=None, baseline=[0.0])
    assert log_pi(net, STATES[0], 2) > before
    net = make_net()
    down = Rollout(STATES[:1], np.array([2]), np.array([0.0]), fell=True)
    improve_policy(net, torch.optim.SGD(net.parameters(), lr=0.01), [down], 0.5,
                   max_grad_norm=None, baseline=[1.0])
    assert log_pi(net, STATES[0], 2) < before


def test_equal_episodes_get_no_update():
    # two identical balanced episodes: G_t = B_t at every step, the gradient is zero
    net = make_net()
    before = [p.detach().clone() for p in net.parameters()]
    states = np.repeat(STATES[:1], 800, axis=0)
    balanced = Rollout(states, np.zeros(800, dtype=np.int64), np.ones(800), fell=False)
    sgd_step(net, [balanced, balanced])
    for old, new in zip(before, net.parameters(), strict=True):
        torch.testing.assert_close(old, new.detach())


def test_two_episode_batch_matches_hand_update():
    # gamma 0.5. Episode 1: rewards (3, 0) -> G = (3, 0). Episode 2: reward (1,) -> G = (1,).
    # B = ((3 + 1) / 2, 0 / 1) = (2, 0) (only the first reaches step 1); advantages (+1, 0) and
    # (-1,); their std is sqrt(2/3), so A = (+1, 0, -1) * sqrt(3/2).
    # loss = -(A_0 log pi(2|s0) + A_1 log pi(0|s1) + A_2 log pi(1|s0)) / 3
    gamma, lr = 0.5, 0.01
    first = Rollout(STATES, np.array([2, 0]), np.array([3.0, 0.0]), fell=True)
    second = Rollout(STATES[:1], np.array([1]), np.array([1.0]), fell=False)
    np.testing.assert_allclose(discounted_returns(first.rewards, gamma), [3.0, 0.0])
    np.testing.assert_allclose(batch_mean_returns([first, second], gamma), [2.0, 0.0])

    net, reference = make_net(), make_net()
    up_before, down_before = log_pi(net, STATES[0], 2), log_pi(net, STATES[0], 1)
    sgd_step(net, [first, second], gamma, lr)

    scale = np.sqrt(1.5)
    log_probs = log_policy(reference, torch.from_numpy(STATES))
    hand_loss = -(scale * log_probs[0, 2] + 0.0 * log_probs[1, 0] - scale * log_probs[0, 1]) / 3
    reference.zero_grad()
    hand_loss.backward()
    with torch.no_grad():
        for p in reference.parameters():
            p -= lr * p.grad
    for mine, hand in zip(net.parameters(), reference.parameters(), strict=True):
        torch.testing.assert_close(mine.detach(), hand.detach())
    assert log_pi(net, STATES[0], 2) > up_before
    assert log_pi(net, STATES[0], 1) < down_before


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


def test_explicit_baseline_is_subtracted():
    # baseline (3, -1) on rewards (3, 0): advantages (0, +1), std 0.5, scaled to (0, 2); only the
    # second action moves
    net, reference = make_net(), make_net()
    rollout = Rollout(STATES, np.array([2, 0]), np.array([3.0, 0.0]), fell=True)
    optimizer = torch.optim.SGD(net.parameters(), lr=0.01)
    improve_policy(net, optimizer, rollout, 0.5, max_grad_norm=None, baseline=np.array([3.0, -1.0]))
    hand_loss = -(2.0 * log_policy(reference, torch.from_numpy(STATES))[1, 0]) / 2
    hand_loss.backward()
    with torch.no_grad():
        for p in reference.parameters():
            p -= 0.01 * p.grad
    for mine, hand in zip(net.parameters(), reference.parameters(), strict=True):
        torch.testing.assert_close(mine.detach(), hand.detach())
    with pytest.raises(ValueError, match="baseline"):
        improve_policy(net, optimizer, rollout, 0.5, baseline=np.array([1.0]))


def test_side_by_side_episodes_are_the_single_episodes():
    # a temperature this low makes sampling greedy: each robot of the batch must then replay the
    # greedy single episode of its seed (run_episode), step for step
    agent = Net.from_checkpoint(CHECKPOINTS["imitation"])
    seeds = [3, 4, 5]
    batch = run_training_batch(agent, [Robot(True) for _ in seeds], seeds,
                               torch.Generator().manual_seed(0), temperature=1e-6)
    for seed, rollout in zip(seeds, batch, strict=True):
        single = run_episode(NetworkPolicy(agent), harder=True, seed=seed)
        assert len(rollout) == single.steps and rollout.fell == (not single.balanced)
        np.testing.assert_array_equal(MOTOR_COMMANDS[rollout.actions], single.actions)
        assert rollout.rewards.sum() == len(rollout) - rollout.fell


def test_train_stops_after_the_streak():
    # the shipped imitation network balances the normal robot: a batch of 2 successes ends a
    # streak of 1, and nothing else is run
    agent = Net.from_checkpoint(CHECKPOINTS["imitation"])
    log = train(agent, harder=False, success_streak=1, batch_episodes=2, max_episodes=4,
                progress=False)
    assert log.solved and log.episodes == 2 and log.lengths == [800, 800]
    with pytest.raises(ValueError, match="batch_episodes"):
        train(agent, batch_episodes=0, max_episodes=1, progress=False)
