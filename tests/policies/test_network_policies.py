"""NetworkPolicy: greedy and sampled commands, the sizes it needs, and chosen probabilities."""

import numpy as np
import pytest
import torch

from sbrlib.course.maintainer.registry import MODELS
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.robot_episode import run_episode
from sbrlib.envs.sensing import Features
from sbrlib.policies.network_policies import (
    BLOCK_ROWS,
    GreedyPolicy,
    NetworkPolicy,
    chosen_probabilities,
    scores,
)
from sbrlib.policies.networks import Net, QNet
from sbrlib.policies.pid import Pid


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


def test_the_network_must_take_the_four_features():
    with pytest.raises(ValueError, match="takes 3 inputs"):
        NetworkPolicy(Net(3, len(MOTOR_COMMANDS)))


def test_chosen_probabilities_replay_the_features():
    # the network prefers command 3 with logit 5: a greedy policy's chosen probability is
    # e^5 / (e^5 + 22) at every step, whatever the state
    episode = run_episode(Pid(), seed=0)
    probabilities = chosen_probabilities(_net_preferring(3), [episode, episode], last=25)
    assert probabilities.shape == (50,)
    np.testing.assert_allclose(probabilities, np.e**5 / (np.e**5 + 22), rtol=1e-5)
    assert chosen_probabilities(_net_preferring(3), [episode]).shape == (800,)


def test_greedy_policy_takes_the_most_probable_action_of_a_net_through_its_view():
    net = Net(2, 27, hidden_size=4, hidden_layers=1)
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
        net.layers[0].weight[0, 0] = 1.0  # hidden unit 0: the first input if positive
        net.layers[0].weight[1, 0] = -1.0  # hidden unit 1: minus it if negative
        net.layers[-2].weight[11, 0] = 1.0  # action 11 when the first input is positive
        net.layers[-2].weight[15, 1] = 1.0  # action 15 when it is negative
    policy = GreedyPolicy(net)
    assert policy(np.array([2.0, 0.0])) == 11 and policy(np.array([-2.0, 0.0])) == 15
    seen = []
    flipped = GreedyPolicy(net, view=lambda o: seen.append(o) or -np.asarray(o[:2]))
    assert flipped(np.array([2.0, 0.0, 9.0])) == 15 and len(seen) == 1


def test_greedy_policy_takes_the_highest_q_value_and_checks_the_input_size():
    net = QNet(4, 3, hidden_size=2, hidden_layers=1)
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
        net.layers[-1].bias.copy_(torch.tensor([0.5, -2.0, 0.7]))
    policy = GreedyPolicy(net)
    assert policy(np.zeros(4)) == 2 and type(policy(np.zeros(4))) is int
    with pytest.raises(ValueError, match="observations of 4 numbers"):
        policy(np.zeros(3))


def test_a_greedy_batch_chooses_what_one_call_at_a_time_chooses(tmp_path):
    net = QNet(4, 3, hidden_size=8, hidden_layers=1, seed=2)
    observations = np.random.default_rng(0).normal(size=(50, 4)).astype(np.float32)
    policy = GreedyPolicy(net)
    assert policy.batch(observations) == [policy(o) for o in observations]
    assert len(set(policy.batch(observations))) > 1  # the check would be empty otherwise
    viewed = GreedyPolicy(net, view=lambda observation: np.roll(observation, 1))
    assert viewed.batch(observations) == [policy(np.roll(o, 1)) for o in observations]
    with pytest.raises(ValueError, match="observations of 4 numbers, got a batch of shape"):
        policy.batch(observations[:, :3])
    policy.save(tmp_path / "q.pt")
    assert QNet.from_checkpoint(tmp_path / "q.pt").same_weights(net)


def test_a_rows_scores_do_not_depend_on_the_batch_it_is_in():
    """torch rounds small batches differently; scores() computes every batch of up to
    BLOCK_ROWS rows as one block, so a row scores the same alone, in any batch, at any place."""
    for net in (Net.from_checkpoint(MODELS / "imitation.pt"),
                QNet.from_checkpoint(MODELS / "cartpole-dqn.pt")):
        generator = torch.Generator().manual_seed(0)
        inputs = torch.randn(2 * BLOCK_ROWS, net.in_size, generator=generator)
        every = scores(net, inputs)
        for rows in range(1, 2 * BLOCK_ROWS + 1):
            assert torch.equal(scores(net, inputs[:rows]), every[:rows])
        assert torch.equal(scores(net, inputs[5:6]), every[5:6])


def test_a_network_policy_plays_episodes_side_by_side_as_it_plays_them_alone():
    policy = NetworkPolicy(Net.from_checkpoint(MODELS / "imitation.pt"))
    episodes = [run_episode(policy, harder=True, seed=seed) for seed in range(3)]
    policy.reset()  # the batch's episodes start here, each with its own memory
    for t in range(max(e.steps for e in episodes)):
        running = np.array([i for i, e in enumerate(episodes) if t < e.steps])
        chosen = policy.batch(np.array([episodes[i].observations[t] for i in running]), running)
        assert chosen == [episodes[i].actions[t] for i in running]
