"""reinforce_step against updates worked out by hand, its baselines, and its input checks; the
side-by-side training episodes against single ones; train's stopping rule; the homework's form
(sampling, an episode's steps, train_policy's stopping rule)."""

import dataclasses

import gymnasium
import numpy as np
import pytest
import torch

from sbrlib import MOTOR_COMMANDS, Net, discounted_returns, run_episode
from sbrlib.core.episode import Episode, run_env_episode, run_episodes
from sbrlib.course.maintainer.registry import MODELS
from sbrlib.learners.reinforce import (
    Config,
    balanced,
    batch_mean_returns,
    greedy_action,
    greedy_actions,
    play_episode,
    policy_loss,
    reinforce_step,
    sample_action,
    sampled_actions,
    train,
    train_policy,
)
from sbrlib.policies.network_policies import GreedyPolicy, NetworkPolicy

STATES = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]], dtype=np.float32)


def episode_of(inputs, actions, rewards, fell):
    """An episode whose inputs before each step are ``inputs`` (the last one repeated after)."""
    inputs = np.asarray(inputs, dtype=np.float32)
    observations = np.concatenate([inputs, inputs[-1:]]) if len(inputs) else np.zeros((1, 4))
    return Episode(observations=observations, actions=np.asarray(actions),
                   rewards=np.asarray(rewards, dtype=float), terminated=fell)


def make_net(seed: int = 0) -> Net:
    torch.manual_seed(seed)
    return Net(4, 3, hidden_size=8, hidden_layers=1)


def log_pi(net, state, action) -> float:
    with torch.no_grad():
        return float(net.log_probabilities(torch.from_numpy(state[None]))[0, action])


def assert_same_as_hand_step(net, reference, hand_loss, lr=0.01):
    """One SGD step on ``reference`` with the loss worked out by hand must give ``net``'s
    weights."""
    reference.zero_grad()
    hand_loss.backward()
    with torch.no_grad():
        for p in reference.parameters():
            p -= lr * p.grad
    for mine, hand in zip(net.parameters(), reference.parameters(), strict=True):
        torch.testing.assert_close(mine.detach(), hand.detach())


def sgd_step(net, episode, gamma=0.5, lr=0.01):
    optimizer = torch.optim.SGD(net.parameters(), lr=lr)
    return reinforce_step(net, optimizer, episode, gamma, max_grad_norm=None)


def test_batch_mean_baseline_by_hand():
    # gamma 0.5: rewards (1, 1) give G = (1 + 0.5, 1) = (1.5, 1); (3,) gives G = (3,). Step 0 has
    # both episodes, (1.5 + 3) / 2 = 2.25; step 1 only the first, which is still running: 1
    episodes = [episode_of(STATES, np.array([0, 0]), np.array([1.0, 1.0]), fell=False),
                episode_of(STATES[:1], np.array([0]), np.array([3.0]), fell=False)]
    np.testing.assert_allclose(batch_mean_returns(episodes, 0.5), [2.25, 1.0])


def test_better_than_the_batch_raises_log_prob_and_worse_lowers_it():
    # one-step episodes with the same state and action. Rewards 3 and 1 against a baseline of 0:
    # advantages (3, 1), std 1, both positive: the action becomes more likely. A fall (reward 0)
    # against a baseline of 1: advantage -1 (a single value has std 0 and is left unscaled).
    net = make_net()
    before = log_pi(net, STATES[0], 2)
    up = episode_of(STATES[:1], np.array([2]), np.array([3.0]), fell=False)
    also_up = episode_of(STATES[:1], np.array([2]), np.array([1.0]), fell=False)
    optimizer = torch.optim.SGD(net.parameters(), lr=0.01)
    reinforce_step(net, optimizer, [up, also_up], 0.5, max_grad_norm=None, baseline=[0.0])
    assert log_pi(net, STATES[0], 2) > before
    net = make_net()
    down = episode_of(STATES[:1], np.array([2]), np.array([0.0]), fell=True)
    reinforce_step(net, torch.optim.SGD(net.parameters(), lr=0.01), [down], 0.5,
                   max_grad_norm=None, baseline=[1.0])
    assert log_pi(net, STATES[0], 2) < before


def test_equal_episodes_get_no_update():
    # two identical balanced episodes: G_t = B_t at every step, the gradient is zero
    net = make_net()
    before = [p.detach().clone() for p in net.parameters()]
    states = np.repeat(STATES[:1], 800, axis=0)
    balanced = episode_of(states, np.zeros(800, dtype=np.int64), np.ones(800), fell=False)
    sgd_step(net, [balanced, balanced])
    for old, new in zip(before, net.parameters(), strict=True):
        torch.testing.assert_close(old, new.detach())


def test_two_episode_batch_matches_hand_update():
    # gamma 0.5. Episode 1: rewards (3, 0) -> G = (3, 0). Episode 2: reward (1,) -> G = (1,).
    # B = ((3 + 1) / 2, 0 / 1) = (2, 0) (only the first reaches step 1); advantages (+1, 0) and
    # (-1,); their std is sqrt(2/3), so A = (+1, 0, -1) * sqrt(3/2).
    # loss = -(A_0 log pi(2|s0) + A_1 log pi(0|s1) + A_2 log pi(1|s0)) / 3
    gamma, lr = 0.5, 0.01
    first = episode_of(STATES, np.array([2, 0]), np.array([3.0, 0.0]), fell=True)
    second = episode_of(STATES[:1], np.array([1]), np.array([1.0]), fell=False)
    np.testing.assert_allclose(discounted_returns(first.rewards, gamma), [3.0, 0.0])
    np.testing.assert_allclose(batch_mean_returns([first, second], gamma), [2.0, 0.0])

    net, reference = make_net(), make_net()
    up_before, down_before = log_pi(net, STATES[0], 2), log_pi(net, STATES[0], 1)
    sgd_step(net, [first, second], gamma, lr)

    scale = np.sqrt(1.5)
    log_probs = reference.log_probabilities(torch.from_numpy(STATES))
    hand_loss = -(scale * log_probs[0, 2] + 0.0 * log_probs[1, 0] - scale * log_probs[0, 1]) / 3
    assert_same_as_hand_step(net, reference, hand_loss, lr)
    assert log_pi(net, STATES[0], 2) > up_before
    assert log_pi(net, STATES[0], 1) < down_before


@pytest.mark.parametrize("gamma", [-0.1, 1.5, float("nan")])
def test_gamma_out_of_range_raises(gamma):
    net = make_net()
    episode = episode_of(STATES[:1], np.array([0]), np.array([1.0]), fell=False)
    with pytest.raises(ValueError, match=r"gamma must be a finite number in \[0, 1\]"):
        sgd_step(net, episode, gamma)


def test_bad_episodes_raise_and_change_nothing():
    net = make_net()
    before = [p.detach().clone() for p in net.parameters()]
    empty = episode_of(np.zeros((0, 4), np.float32), np.zeros(0, np.int64), np.zeros(0), fell=True)
    with pytest.raises(ValueError, match="empty"):
        sgd_step(net, empty)
    with pytest.raises(ValueError, match="empty"):
        sgd_step(net, [])
    with pytest.raises(ValueError, match="needs T\\+1 observations, T actions and T rewards"):
        sgd_step(net, episode_of(STATES, np.array([0]), np.array([1.0, 1.0]), fell=False))
    with pytest.raises(ValueError, match="baseline must be"):
        reinforce_step(net, torch.optim.SGD(net.parameters(), lr=0.01),
                       episode_of(STATES[:1], [0], [1.0], fell=False), 0.5, baseline="median")
    with pytest.raises(ValueError, match=r"\[0, 2\]"):
        sgd_step(net, episode_of(STATES[:1], np.array([3]), np.array([1.0]), fell=False))
    for old, new in zip(before, net.parameters(), strict=True):
        torch.testing.assert_close(old, new.detach())


def test_explicit_baseline_is_subtracted():
    # baseline (3, -1) on rewards (3, 0): advantages (0, +1), std 0.5, scaled to (0, 2); only the
    # second action moves
    net, reference = make_net(), make_net()
    episode = episode_of(STATES, np.array([2, 0]), np.array([3.0, 0.0]), fell=True)
    optimizer = torch.optim.SGD(net.parameters(), lr=0.01)
    reinforce_step(net, optimizer, episode, 0.5, max_grad_norm=None, baseline=np.array([3.0, -1.0]))
    hand_loss = -(2.0 * reference.log_probabilities(torch.from_numpy(STATES))[1, 0]) / 2
    assert_same_as_hand_step(net, reference, hand_loss, 0.01)
    with pytest.raises(ValueError, match="baseline"):
        reinforce_step(net, optimizer, episode, 0.5, baseline=np.array([1.0]))


def test_geron_mean_baseline_and_no_baseline_by_hand():
    # one-step episodes, rewards 3 and 1 (G = r): "mean" subtracts 2 -> (+1, -1), std 1;
    # None keeps (3, 1), std 1 -> (3, 1): the hand loss of each, as in the two-episode test
    for baseline, weights in (("mean", (1.0, -1.0)), (None, (3.0, 1.0))):
        net, reference = make_net(), make_net()
        first = episode_of(STATES[:1], [2], [3.0], fell=False)
        second = episode_of(STATES[1:], [1], [1.0], fell=False)
        reinforce_step(net, torch.optim.SGD(net.parameters(), lr=0.01), [first, second], 0.5,
                       baseline=baseline, max_grad_norm=None)
        log_probs = reference.log_probabilities(torch.from_numpy(STATES))
        hand_loss = -(weights[0] * log_probs[0, 2] + weights[1] * log_probs[1, 1]) / 2
        assert_same_as_hand_step(net, reference, hand_loss, 0.01)


# --- the homework's form: (g_t, s_t, a_t, r_t) per step ----------------------------------------
def test_sample_action_draws_each_action_as_often_as_its_probability():
    probabilities = torch.tensor([0.5, 0.3, 0.2, 0.0])
    choose = sample_action(np.random.default_rng(0))
    draws = np.bincount([choose(probabilities.log()) for _ in range(20_000)], minlength=4)
    # 20,000 draws: each share within 4 standard errors (at most 0.0035 * 4) of its probability
    np.testing.assert_allclose(draws / 20_000, probabilities.numpy(), atol=0.014)
    assert draws[3] == 0
    assert greedy_action(probabilities.log()) == 0


def test_play_episode_is_the_recorded_episode_with_its_returns():
    net = Net(4, 23, 8, 1, seed=0)
    steps = play_episode(net, harder_robot(), 7, 0.9, greedy_action)
    episode = run_env_episode(GreedyPolicy(net), harder_robot(), 7)
    assert [a for _, _, a, _ in steps] == episode.actions.tolist()
    np.testing.assert_array_equal(np.array([s for _, s, _, _ in steps]),
                                  episode.observations[:-1])
    rewards = [r for *_, r in steps]
    assert rewards == [1.0] * (len(steps) - 1) + [0.0] and not balanced(steps)  # it fell
    # a fall after T steps, gamma 0.9: g_t = 1 + 0.9 + ... + 0.9^(T-2-t) = (1 - 0.9^(T-1-t)) / 0.1
    T = len(steps)
    np.testing.assert_allclose([g for g, *_ in steps],
                               [(1 - 0.9 ** (T - 1 - t)) / 0.1 for t in range(T)])


def test_train_policy_stops_at_the_streak_and_skips_the_last_update():
    # scripted episodes: seed 0 falls, 1 to 3 balance (streak 3 after the second batch of 2)
    played, updates = [], []

    def play(net, env, seed, gamma, choose):
        played.append(seed)
        return [(1.0, None, 0, 1.0)] * 3 + [(0.0, None, 0, 1.0 if seed else 0.0)]

    config = Config(seed=0, batch_episodes=2, success_streak=3, max_episodes=10)
    lengths = train_policy(make_net(), None, config, None, play=play,
                           improve=lambda net, optimizer, batch: updates.append(len(batch)),
                           progress=False)
    assert played == [0, 1, 2, 3] and lengths == [4, 4, 4, 4] and updates == [2]
    # no streak at all: 10 episodes, rounded up to whole batches of 4: 12, an update after each
    played.clear(), updates.clear()
    config = Config(seed=5, batch_episodes=4, success_streak=None, max_episodes=10)
    train_policy(make_net(), None, config, None, play=play,
                 improve=lambda net, optimizer, batch: updates.append(len(batch)), progress=False)
    assert played == list(range(5, 17)) and updates == [4, 4, 4]


def harder_robot():
    return gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0", harder=True,
                          observation="features")


def normal_robot():
    return gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0", observation="features")


def test_greedy_and_cold_sampled_episodes_are_the_greedy_single_episodes():
    # greedy side-by-side episodes replay the greedy single episode of each seed (run_episode),
    # step for step; so does sampling at a temperature so low that it is greedy in effect
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    seeds = [3, 4, 5]
    generator = torch.Generator().manual_seed(0)
    batch = run_episodes(GreedyPolicy(net).batch, [harder_robot() for _ in seeds], seeds)
    cold = run_episodes(sampled_actions(net, 1e-6, generator), [harder_robot() for _ in seeds],
                        seeds)
    assert batch == cold
    for seed, episode in zip(seeds, batch, strict=True):
        single = run_episode(NetworkPolicy(net), harder=True, seed=seed)
        assert episode.steps == single.steps and episode.terminated == single.terminated
        np.testing.assert_array_equal(MOTOR_COMMANDS[episode.actions], single.actions)
        np.testing.assert_array_equal(episode.rewards, single.rewards)


def test_sampled_actions_follow_the_tempered_probabilities():
    # a network that scores action 1 at log 3 over action 0: p(1) = 3/4 at temperature 1 and
    # 3^2 / (1 + 3^2) = 0.9 at temperature 1/2
    net = Net(4, 2, hidden_size=2, hidden_layers=1)
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
        net.layers[-2].bias.copy_(torch.tensor([0.0, float(np.log(3.0))]))
    observations = np.zeros((20_000, 4), dtype=np.float32)
    for temperature, p_one in ((1.0, 0.75), (0.5, 0.9)):
        act = sampled_actions(net, temperature, torch.Generator().manual_seed(1))
        assert np.mean(act(observations)) == pytest.approx(p_one, abs=0.01)


def test_sampled_actions_are_torch_multinomials_draws():
    # the Gumbel-max draw takes from the generator what torch.multinomial(p, 1) takes, and
    # chooses what it chooses: the shipped recipes' training runs are those multinomial made
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    observations = np.random.default_rng(0).normal(0.0, 0.3, size=(500, 4)).astype(np.float32)
    for rows in (1, 7, 16):
        ours, theirs = torch.Generator().manual_seed(5), torch.Generator().manual_seed(5)
        act = sampled_actions(net, 1.0, ours)
        for first in range(0, 60, rows):
            batch = observations[first:first + rows]
            with torch.no_grad():
                p = net.log_probabilities(torch.from_numpy(batch)).exp()
            assert act(batch) == torch.multinomial(p, 1, generator=theirs)[:, 0].tolist()


def test_greedy_actions_take_each_rows_most_probable_action():
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    observations = np.random.default_rng(1).normal(0.0, 0.3, size=(40, 4)).astype(np.float32)
    with torch.no_grad():
        best = net.layers(torch.from_numpy(observations)).argmax(dim=1).tolist()
    assert greedy_actions(net)(observations) == best and len(set(best)) > 1


def test_training_is_reproducible_in_one_process():
    # same seed, same machine, same process: the same episodes and the same weights
    def run():
        net = Net.from_checkpoint(MODELS / "imitation.pt")
        _, log = train(harder_robot, Config(seed=7, batch_episodes=4, max_episodes=8), net=net,
                       progress=False)
        return net, log

    (a, log_a), (b, log_b) = run(), run()
    assert log_a.lengths == log_b.lengths and a.same_weights(b)
    assert not a.same_weights(Net.from_checkpoint(MODELS / "imitation.pt"))


def test_train_stops_after_the_streak():
    # the shipped imitation network balances the normal robot: a batch of 2 successes ends a
    # streak of 1, and nothing else is run
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    policy, log = train(normal_robot, Config(success_streak=1, batch_episodes=2, max_episodes=4),
                        net=net, progress=False)
    assert isinstance(policy, GreedyPolicy) and policy.net is net
    assert log.solved and log.episodes == 2 and log.lengths == [800, 800]
    assert log.total_rewards == [800.0, 800.0] and log.successes == [True, True]
    assert log.seconds > 0
    assert log.summary().startswith("2 training episodes (1600 steps) in ")
    assert log.summary().endswith("; reached its streak of 1 successes")


def test_train_without_a_streak_runs_the_whole_budget():
    # the same all-balanced batches: without a streak rule all 3 batches of 2 run (6 >= 5 episodes,
    # whole batches) and the log is not marked solved
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    _, log = train(normal_robot, Config(success_streak=None, batch_episodes=2, max_episodes=5),
                   net=net, progress=False)
    assert not log.solved and log.episodes == 6


@pytest.mark.parametrize("setting, message", [
    ({"batch_episodes": 0}, "batch_episodes"), ({"success_streak": 0}, "success_streak"),
    ({"gamma": 1.01}, "gamma"), ({"lr": 0.0}, "lr"), ({"baseline": "median"}, "baseline"),
    ({"temperature": 0.0}, "temperature"), ({"greedy": 1}, "greedy"),
    ({"max_grad_norm": -1.0}, "max_grad_norm"), ({"seed": -1}, "seed"),
])
def test_a_config_outside_its_ranges_is_refused(setting, message):
    with pytest.raises(ValueError, match=message):
        Config(**setting)
    with pytest.raises(dataclasses.FrozenInstanceError):
        Config().gamma = 0.5


def test_without_a_network_train_builds_one_of_the_configs_size_and_seed(monkeypatch):
    from sbrlib.learners import reinforce

    steps = []
    monkeypatch.setattr(reinforce, "reinforce_step", lambda *args, **kwargs: steps.append(1))
    config = Config(success_streak=None, batch_episodes=2, max_episodes=2, hidden_size=6,
                    hidden_layers=2, init_seed=3)
    policy, _ = train(lambda: gymnasium.make("CartPole-v1"), config, progress=False)
    assert steps == [1]  # one batch, its gradient step left out: the first weights remain
    assert (policy.net.in_size, policy.net.out_size, policy.net.hidden_size,
            policy.net.hidden_layers) == (4, 2, 6, 2)
    assert policy.net.same_weights(Net(4, 2, 6, 2, seed=3))
    assert not policy.net.same_weights(Net(4, 2, 6, 2, seed=4))



def test_the_progress_bar_bears_the_label_it_is_given(capsys):
    config = Config(success_streak=None, batch_episodes=2, max_episodes=2)
    cartpole = lambda: gymnasium.make("CartPole-v1")  # noqa: E731
    for given, shown in (({"label": "REINFORCE, the homework's loop"},
                          "REINFORCE, the homework's loop: 100%"), ({}, "REINFORCE: 100%")):
        train(cartpole, config, **given)
        assert capsys.readouterr().err.split("\r")[-1].startswith(shown)  # its last state
    with pytest.raises(TypeError, match="label must be a builtins.str"):
        train(cartpole, config, label=None)


# --- Chapter 7: CartPole-v1 ---------------------------------------------------------------------
def test_the_cartpole_recipes_train_with_train():
    from sbrlib.course.maintainer.registry import CARTPOLE_REINFORCE, LECTURE_REINFORCE

    cartpole = lambda: gymnasium.make("CartPole-v1")  # noqa: E731
    # the lecture's run, exactly: 25 gradient steps on batches of 5, no early stop
    _, log = train(cartpole, LECTURE_REINFORCE, progress=False)
    assert log.episodes == 125 and not log.solved
    # the solving recipe, cut short: CartPole-v1's full episodes are successes (truncated at 500)
    _, short = train(cartpole, dataclasses.replace(CARTPOLE_REINFORCE, max_episodes=20),
                     progress=False)
    assert short.episodes == 20 and short.total_rewards == [float(n) for n in short.lengths]
    assert short.successes == [n == 500 for n in short.lengths]


@pytest.mark.parametrize("setting, message", [
    ({"max_grad_norm": 0.0}, "max_grad_norm must be a finite number > 0"),
    ({"max_grad_norm": -1.0}, "max_grad_norm must be a finite number > 0"),  # would flip the step
    ({"normalise": "yes"}, "normalise must be True or False"),
    ({"temperature": 0.0}, "temperature must be a finite number > 0"),
])
def test_a_step_with_bad_settings_is_refused_and_changes_nothing(setting, message):
    net = make_net()
    before = [p.detach().clone() for p in net.parameters()]
    episode = episode_of(STATES[:2], np.array([0, 1]), np.array([1.0, 0.0]), fell=True)
    with pytest.raises(ValueError, match=message):
        reinforce_step(net, torch.optim.SGD(net.parameters(), lr=0.01), episode, 0.9, **setting)
    for old, new in zip(before, net.parameters(), strict=True):
        torch.testing.assert_close(old, new.detach())


def test_train_refuses_a_network_of_other_sizes_and_a_config_of_another_kind():
    make = lambda: gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0")  # noqa: E731
    config = Config(max_episodes=16, success_streak=None)
    with pytest.raises(ValueError, match="maps 3 inputs to 2 outputs; this env needs 3 inputs"):
        train(make, config, net=Net(3, 2, 8, 1), progress=False)
    with pytest.raises(TypeError, match="config must be a sbrlib.learners.reinforce.Config"):
        train(make, {"lr": 0.01}, progress=False)


def test_the_policy_loss_worked_out_by_hand():
    # log pi(a_t | s_t) of the actions taken: log 0.5 and log 0.25; weights 2 and -1:
    # -(2 log 0.5 - log 0.25) / 2 = -(-2 log 2 + 2 log 2) / 2 = 0
    log_probabilities = torch.log(torch.tensor([[0.5, 0.5], [0.25, 0.75]]))
    loss = policy_loss(log_probabilities, torch.tensor([1, 0]), torch.tensor([2.0, -1.0]))
    assert float(loss) == pytest.approx(0.0, abs=1e-7)
    loss = policy_loss(log_probabilities, torch.tensor([0, 0]), torch.tensor([1.0, 1.0]))
    assert float(loss) == pytest.approx((np.log(2) + np.log(4)) / 2)


def test_train_minimises_the_loss_it_is_given():
    # a loss of zero moves no weight: the network comes out as it went in
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    before = {key: value.clone() for key, value in net.state_dict().items()}
    _, log = train(normal_robot, Config(success_streak=None, batch_episodes=2, max_episodes=2),
                   net=net, loss=lambda log_probabilities, actions, advantages:
                   0.0 * log_probabilities.sum(), progress=False)
    assert log.episodes == 2
    assert all(torch.equal(before[key], value) for key, value in net.state_dict().items())
