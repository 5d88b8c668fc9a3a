"""DQN: the TD target and the Huber loss on hand-made batches, the epsilon schedule, the replay
buffer, bad settings, seeded training, and a two-step chain whose true Q-values are known."""

import dataclasses

import gymnasium
import numpy as np
import pytest
import torch
from gymnasium import spaces

from sbrlib.learners.dqn import (
    Batch,
    Config,
    ReplayBuffer,
    dqn_loss,
    linear_schedule,
    sample_batch,
    td_target,
    train,
)
from sbrlib.policies.network_policies import GreedyPolicy
from sbrlib.policies.networks import QNet


def test_td_target_on_a_hand_made_batch():
    rewards = torch.tensor([1.0, 1.0, 0.5])
    next_q = torch.tensor([[1.0, 3.0], [2.0, -1.0], [5.0, 4.0]])
    terminated = torch.tensor([0.0, 1.0, 0.0])
    # 1 + 0.9 * 3; terminal: just r; 0.5 + 0.9 * 5
    torch.testing.assert_close(td_target(rewards, next_q, terminated, 0.9),
                               torch.tensor([3.7, 1.0, 5.0]))


def _constant_net(values):
    """A QNet whose Q-values are ``values`` whatever the state (zero weights, set biases)."""
    net = QNet(1, len(values), hidden_size=2, hidden_layers=1)
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
        net.layers[-1].bias.copy_(torch.tensor(values))
    return net


def test_huber_loss_between_q_of_the_taken_action_and_the_target():
    q_net, target_net = _constant_net([2.0, 0.0]), _constant_net([1.0, 3.0])
    batch = Batch(observations=torch.zeros(2, 1), actions=torch.tensor([0, 1]),
                  rewards=torch.tensor([0.0, 1.0]), next_observations=torch.zeros(2, 1),
                  terminated=torch.tensor([0.0, 0.0]))
    # predicted Q(s, a) = [2, 0]; targets 0 + 0.5 * 3 = 1.5 and 1 + 0.5 * 3 = 2.5
    # Huber: |0.5| < 1 -> 0.5 * 0.5^2 = 0.125; |2.5| >= 1 -> 2.5 - 0.5 = 2.0; mean 1.0625
    loss = dqn_loss(q_net, target_net, batch, gamma=0.5)
    assert loss.item() == pytest.approx(1.0625)
    loss.backward()
    assert all(p.grad is None for p in target_net.parameters())


def test_epsilon_schedule_values():
    assert linear_schedule(1.0, 0.05, 1000, 0) == 1.0
    assert linear_schedule(1.0, 0.05, 1000, 500) == pytest.approx(0.525)
    assert linear_schedule(1.0, 0.05, 1000, 1000) == pytest.approx(0.05)
    assert linear_schedule(1.0, 0.05, 1000, 5000) == 0.05
    # the defaults: 1.0 -> 0.04 over 0.16 * 50_000 = 8000 steps; halfway 0.52
    CARTPOLE = Config()
    duration = CARTPOLE.exploration_fraction * CARTPOLE.total_timesteps
    assert linear_schedule(CARTPOLE.start_e, CARTPOLE.end_e, duration, 4000) == \
        pytest.approx(0.52)


def test_replay_buffer_keeps_the_last_transitions_and_minibatches_are_drawn_among_them():
    buffer = ReplayBuffer(capacity=3, observation_size=2)
    for i in range(5):
        buffer.add([i, -i], i % 2, float(i), [i + 1, -i - 1], terminated=i == 4)
    assert len(buffer) == 3
    np.testing.assert_array_equal(buffer.observations[:, 0], [3, 4, 2])  # 0 and 1 overwritten
    batch = sample_batch(buffer, 300, np.random.default_rng(0))
    seen = batch.observations[:, 0]
    assert set(seen.tolist()) == {2.0, 3.0, 4.0}
    # every sampled row is one whole transition
    torch.testing.assert_close(batch.next_observations[:, 0], seen + 1)
    torch.testing.assert_close(batch.rewards, seen)
    torch.testing.assert_close(batch.actions, (seen.long() % 2))
    torch.testing.assert_close(batch.terminated, (seen == 4).float())
    assert batch.actions.dtype == torch.int64 and batch.observations.dtype == torch.float32
    again = sample_batch(buffer, 300, np.random.default_rng(0))
    torch.testing.assert_close(again.observations, batch.observations)
    with pytest.raises(ValueError, match="empty"):
        sample_batch(ReplayBuffer(4, 2), 1, np.random.default_rng(0))
    with pytest.raises(ValueError, match="capacity must be an integer >= 1"):
        ReplayBuffer(0, 2)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"gamma": 1.5}, r"gamma must be a finite number in \[0, 1\]"),
    ({"gamma": "0.9"}, "gamma must be a real number"),
    ({"buffer_size": 10, "batch_size": 64}, "at least one batch"),
    ({"batch_size": 0}, "batch_size must be an integer >= 1"),
    ({"total_timesteps": 2.5}, "total_timesteps must be an integer"),
    ({"lr": 0.0}, "lr must be a finite number > 0"),
    ({"end_e": 0.5, "start_e": 0.2}, r"end_e must be a finite number in \[0, 0.2\]"),
    ({"exploration_fraction": 0.0}, "exploration_fraction"),
    ({"target_network": "no"}, "target_network must be True or False"),
    ({"stop_total_reward": float("nan")}, "stop_total_reward"),
    ({"init_seed": -1}, "init_seed must be an integer >= 0"),
])
def test_bad_hyperparameters_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Config(**kwargs)


def test_envs_dqn_cannot_learn_are_refused():
    with pytest.raises(ValueError, match="DQN needs Discrete actions"):
        train(lambda: gymnasium.make("Pendulum-v1"), progress=False)


def test_a_run_that_would_take_no_gradient_step_is_refused():
    with pytest.raises(ValueError, match=r"learning_starts \(5000\) must be below total_timesteps"):
        Config(learning_starts=5000, total_timesteps=5000)
    with pytest.raises(TypeError, match="config must be a sbrlib.learners.dqn.Config"):
        train(lambda: gymnasium.make("CartPole-v1"), {"lr": 0.1}, progress=False)


class _Chain(gymnasium.Env):
    """Two steps: state [0], then [1]. Only the second step pays: 1 for action 1, else 0.
    True Q-values with gamma: Q([1], 1) = 1, Q([1], 0) = 0, Q([0], a) = gamma for both a."""

    observation_space = spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float32)
    action_space = spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action):
        self.t += 1
        reward = float(self.t == 2 and action == 1)
        return np.full(1, self.t, dtype=np.float32), reward, self.t == 2, False, {}


gymnasium.register("sbrlib-test/Chain-v0", entry_point=_Chain)
CHAIN = Config(seed=7, init_seed=7, total_timesteps=700, lr=1e-2,
               buffer_size=1000, learning_starts=100, train_frequency=2, gradient_steps=1,
               target_network_frequency=20, batch_size=32, exploration_fraction=0.5,
               end_e=0.2, hidden_size=16, hidden_layers=1, eval_frequency=350, eval_episodes=2,
               stop_total_reward=None)


def chain():
    return gymnasium.make("sbrlib-test/Chain-v0")


def test_dqn_learns_the_chains_true_q_values():
    policy, log = train(chain, CHAIN, progress=False)
    assert isinstance(policy, GreedyPolicy) and policy(np.ones(1, dtype=np.float32)) == 1
    with torch.no_grad():
        q = policy.net(torch.tensor([[0.0], [1.0]]))
    torch.testing.assert_close(q, torch.tensor([[0.9, 0.9], [0.0, 1.0]]), atol=0.1, rtol=0)
    assert log.timesteps == 700 and [s for s, _ in log.validations] == [350, 700]
    assert log.episode_end_steps[:3] == [2, 4, 6] and log.best_validation == 1.0
    assert log.episodes == 350 and log.lengths[:3] == [2, 2, 2] and log.steps == 700
    assert log.successes == [False] * 350  # the chain defines no success, and never runs long
    assert log.summary().endswith("; best validation mean 1 at step 350 of 700")


def test_training_stops_once_the_validation_mean_reaches_stop_total_reward():
    _, log = train(chain, dataclasses.replace(CHAIN, stop_total_reward=1.0, eval_frequency=100,
                                              total_timesteps=5000), progress=False)
    assert log.validations[-1][1] == 1.0 and log.timesteps == log.validations[-1][0] < 5000
    assert log.best_step == log.timesteps and log.best_validation == 1.0


def test_training_is_reproducible_with_its_seed():
    short = dataclasses.replace(CHAIN, total_timesteps=150)
    first, _ = train(chain, short, progress=False)
    second, _ = train(chain, short, progress=False)
    other, _ = train(chain, dataclasses.replace(short, seed=8), progress=False)
    other_start, _ = train(chain, dataclasses.replace(short, init_seed=8), progress=False)
    assert first.net.same_weights(second.net) and not first.net.same_weights(other.net)
    assert not first.net.same_weights(other_start.net)


def test_the_ablation_without_a_target_network_takes_targets_from_the_q_network():
    short = dataclasses.replace(CHAIN, total_timesteps=300)
    with_target, _ = train(chain, short, progress=False)
    without, _ = train(chain, dataclasses.replace(short, target_network=False), progress=False)
    assert not with_target.net.same_weights(without.net)


def test_each_gradient_step_minimises_the_loss_given_on_the_minibatch_given():
    # steps 100, 102, ..., 698 train (learning_starts 100, train_frequency 2): 300 rounds of one
    # gradient step, each on one minibatch of 32 drawn by the sample given
    short = dataclasses.replace(CHAIN, stop_total_reward=None)
    drawn, minimised = [], []

    def sample(buffer, batch_size, rng):
        drawn.append(batch_size)
        return sample_batch(buffer, batch_size, rng)

    def loss(q_net, target_net, batch, gamma):
        minimised.append(len(batch.actions))
        return dqn_loss(q_net, target_net, batch, gamma)

    mine, _ = train(chain, short, sample=sample, loss=loss, progress=False)
    theirs, _ = train(chain, short, progress=False)
    assert drawn == [32] * 300 and minimised == [32] * 300
    assert mine.net.same_weights(theirs.net)  # the same steps as the defaults'
