"""REINFORCE with a baseline (Williams, 1992): the course's one policy-gradient learner.

It trains a policy network (:class:`~sbrlib.policies.networks.Net`, log-probabilities over the
actions) on any gymnasium env with ``Discrete`` actions whose observation is the network's input, a
float vector. The policy is the network's softmax at a sampling temperature, pi(a | s) = softmax(log
p_net(a | s) / temperature). Training runs a batch of episodes side by side (one network call per
step for all of them), every action *sampled* from pi, records each step's (observation, action,
reward) and then takes one gradient step

    theta <- theta + alpha * mean_t A_t grad log pi(a_t | s_t),    A_t = (G_t - B_t) / sigma

with G_t the discounted return from step t (:func:`~sbrlib.core.returns.discounted_returns`), B_t a
baseline that does not depend on the action, and sigma the spread of the batch's G_t - B_t (or 1
without normalisation). Baselines (``baseline=``):

- ``"batch_mean"``: :func:`batch_mean_returns`, the mean return at step t of the batch's episodes
  still running at step t;
- ``"mean"``: the mean of all the batch's returns; with normalisation this is the "normalised
  discounted returns" of Geron's REINFORCE (the sampled action as the label: its log pi);
- ``None``: no baseline; or, for one :func:`reinforce_step`, a 1-D array B_t of your own.

``train(make_env, config)`` is the learner, in one place from top to bottom; every
hyperparameter is a field of :class:`Config`, whose defaults are Chapter 5's (the imitation
network improved on the harder robot).

The homework's form of the same method, the one Chapter 5's student writes, keeps an episode as
the list of its steps' ``(g_t, s_t, a_t, r_t)`` and plays one episode at a time:
:func:`play_episode`, :func:`batch_baseline`, :func:`improve_policy` (the same step as
:func:`reinforce_step` with its defaults) and the loop :func:`train_policy`.

The recipes of the shipped networks and Chapter 7's lecture run are in
:mod:`sbrlib.course.maintainer.registry`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import torch
from tqdm.auto import tqdm

from sbrlib.core import seeds
from sbrlib.core.episode import Episode, run_env_episode, run_episodes
from sbrlib.core.progress import finish_early
from sbrlib.core.returns import discounted_returns
from sbrlib.core.validation import (
    require_count,
    require_discount,
    require_finite,
    require_flag,
    require_instance,
    require_number,
)
from sbrlib.learners.log import TrainingLog as BaseLog
from sbrlib.learners.spaces import check_network, checked_env
from sbrlib.policies.network_policies import GreedyPolicy
from sbrlib.policies.networks import Net
from sbrlib.worlds.robot import reward

BASELINES = ("batch_mean", "mean", None)


@dataclass(frozen=True)
class Config:
    """Every hyperparameter of one REINFORCE run (defaults: Chapter 5's, on the harder robot).

    Raises:
        ValueError: a setting outside its range (the message names it).
    """

    seed: int = seeds.TRAINING.start  # training episode i: seed + i; the action sampling too
    gamma: float = 0.98  # the return looks ~1 / (1 - gamma) = 50 steps (1 s) ahead
    lr: float = 6e-4  # Adam's step size, alpha
    temperature: float = 1.0  # sampling temperature of the softmax policy
    batch_episodes: int = 16  # episodes run side by side per gradient step
    baseline: str | None = "batch_mean"  # "batch_mean", "mean" or None (module docstring)
    normalise: bool = True  # divide the advantages by their standard deviation
    max_grad_norm: float | None = 1.0  # gradient clipping (None: off)
    greedy: bool = False  # act greedily instead of sampling (the homework's loop)
    success_streak: int | None = 10  # stop after this many successes in a row (None: never)
    max_episodes: int = 4000  # give up (or, without a streak, stop) after this many episodes
    hidden_size: int = 32  # a new network's width (when train is given no network) ...
    hidden_layers: int = 1  # ... and hidden layers ...
    init_seed: int = 0  # ... and the seed of its first weights

    def __post_init__(self):
        require_count("seed", self.seed, least=0)
        require_discount(self.gamma)
        require_number("lr", self.lr, 0.0, include_low=False)
        require_number("temperature", self.temperature, 0.0, include_low=False)
        for name in ("batch_episodes", "max_episodes", "hidden_size", "hidden_layers"):
            require_count(name, getattr(self, name))
        require_count("init_seed", self.init_seed, least=0)
        if self.baseline not in BASELINES:
            raise ValueError(f"baseline must be one of {BASELINES}, got {self.baseline!r}")
        require_flag("normalise", self.normalise)
        require_flag("greedy", self.greedy)
        if self.max_grad_norm is not None:
            require_number("max_grad_norm", self.max_grad_norm, 0.0, include_low=False)
        if self.success_streak is not None:
            require_count("success_streak", self.success_streak)


def batch_mean_returns(episodes, gamma: float) -> np.ndarray:
    """B_t: the mean return G_t at step t of those ``episodes`` still running at step t; float
    array as long as the longest episode."""
    return mean_by_step([discounted_returns(e.rewards, gamma) for e in episodes])


def mean_by_step(returns) -> np.ndarray:
    """The mean at step t of those 1-D ``returns`` (one array per episode) that are longer than
    t; float array as long as the longest."""
    longest = max(len(g) for g in returns)
    total, running = np.zeros(longest), np.zeros(longest)
    for g in returns:
        total[:len(g)] += g
        running[:len(g)] += 1
    return total / running


def policy_loss(log_probabilities: torch.Tensor, actions: torch.Tensor,
                advantages: torch.Tensor) -> torch.Tensor:
    """REINFORCE's loss, -mean_t A_t log pi(a_t | s_t): log-probabilities (N, actions) of the
    steps' states, the actions taken (N,) int64 and their advantages (N,) float; a scalar whose
    gradient is minus the policy gradient's estimate. (The lecture's form: the cross-entropy of
    the sampled action taken as the label, weighted by its normalised value.)"""
    chosen = log_probabilities.gather(1, actions[:, None])[:, 0]
    return -(advantages * chosen).mean()


def reinforce_step(net: Net, optimizer: torch.optim.Optimizer, episodes, gamma: float, *,
                   baseline="batch_mean", normalise: bool = True, temperature: float = 1.0,
                   max_grad_norm: float | None = 1.0, loss=policy_loss) -> float:
    """One REINFORCE step over a batch: theta += alpha * mean_t A_t grad log pi(a_t | s_t).

    A baseline B_t may depend on the step but not on the action without biasing the gradient,
    since E_a[grad log pi(a | s)] = 0; it only changes the noise. (A baseline computed from the
    batch, such as ``"batch_mean"``, includes each episode's own return, so it leaves a bias of
    order 1/m for m episodes; dividing by sigma rescales the step.)

    Args:
        net: the policy network; ``net(observations)`` gives log-probabilities.
        optimizer: over ``net``'s parameters; its learning rate is alpha.
        episodes: an :class:`~sbrlib.core.episode.Episode` or a list of them: observations
            (T+1, in_size) of which the first T are the inputs, action indices (T,), rewards (T,).
        gamma: the discount factor, in [0, 1].
        baseline: ``"batch_mean"``, ``"mean"``, None or a 1-D array at least as long as the
            longest episode (see the module docstring).
        normalise: divide the advantages by their standard deviation (if it is not 0).
        temperature: the sampling temperature the actions were drawn with (> 0).
        max_grad_norm: clip the gradient's norm to this (None: no clipping).
        loss: ``loss(log_probabilities (N, actions), actions (N,), advantages (N,))``, the
            scalar tensor minimised (default :func:`policy_loss`; Chapter 7's student writes
            one of their own with its arguments).

    Returns:
        The loss minimised, -mean_t A_t log pi(a_t | s_t).

    Raises:
        TypeError: a network that is not a :class:`~sbrlib.policies.networks.Net`, an optimizer
            that is not a torch optimizer, or an episode that is not an
            :class:`~sbrlib.core.episode.Episode`.
        ValueError: no steps, gamma outside [0, 1], a flag that is not True or False, a
            temperature or max_grad_norm that is not a positive number, mismatched lengths,
            observations of another size than the network's input, an action index outside the
            network's range, NaN or infinite observations or rewards, an unknown or too short
            baseline (nothing is changed).
    """
    require_instance("net", net, Net)
    require_instance("optimizer", optimizer, torch.optim.Optimizer)
    episodes = [episodes] if isinstance(episodes, Episode) else list(episodes)
    gamma = require_discount(gamma)
    normalise = require_flag("normalise", normalise)
    temperature = require_number("temperature", temperature, 0.0, include_low=False)
    if max_grad_norm is not None:
        require_number("max_grad_norm", max_grad_norm, 0.0, include_low=False)
    if not episodes:
        raise ValueError("no episodes (the batch is empty): reinforce_step needs at least one "
                         "recorded step")
    for e in episodes:
        require_instance("an episode", e, Episode)
        if len(e) == 0:
            raise ValueError("an episode is empty: reinforce_step needs at least one recorded "
                             "step")
        if not len(e.observations) == len(e.actions) + 1 == len(e.rewards) + 1:
            raise ValueError(f"an episode of T steps needs T+1 observations, T actions and T "
                             f"rewards, got {len(e.observations)}, {len(e.actions)}, "
                             f"{len(e.rewards)}")
        require_finite("an episode's observations", e.observations, (None, net.in_size))
        require_finite("an episode's rewards", e.rewards)
        actions = require_finite("an episode's actions", e.actions)
        if np.any(actions != np.round(actions)) or np.any(actions < 0) \
                or np.any(actions >= net.out_size):
            raise ValueError(f"action indices must be integers in [0, {net.out_size - 1}]")
    returns = [discounted_returns(e.rewards, gamma) for e in episodes]
    advantages = np.concatenate(returns) - _baseline_per_step(baseline, episodes, returns, gamma)
    if normalise:
        advantages = _normalised(advantages)
    if not np.isfinite(advantages).all():
        raise ValueError("the advantages overflow: the returns or the baseline are too large")
    inputs = np.concatenate([e.observations[:-1] for e in episodes])
    actions = np.concatenate([e.actions for e in episodes])
    return _gradient_step(net, optimizer, inputs, actions, advantages, temperature, max_grad_norm,
                          loss)


def _normalised(advantages: np.ndarray) -> np.ndarray:
    """The advantages divided by their standard deviation (numpy's, over N), unless it is 0 (all
    alike: a batch whose episodes all fared the same), when they are left as they are."""
    spread = advantages.std()
    return advantages / spread if spread > 0 else advantages


def _gradient_step(net: Net, optimizer: torch.optim.Optimizer, inputs, actions, advantages,
                   temperature: float, max_grad_norm: float | None, loss=policy_loss) -> float:
    """Minimise ``loss`` (see :func:`reinforce_step`) by one step of ``optimizer``: inputs (N,
    in_size), action indices (N,), advantages (N,); returns the loss."""
    inputs = torch.from_numpy(np.asarray(inputs, dtype=np.float32))
    actions = torch.from_numpy(np.asarray(actions).astype(np.int64))
    minimised = loss(net.log_probabilities(inputs, temperature), actions,
                     torch.from_numpy(np.asarray(advantages)).float())
    optimizer.zero_grad()
    minimised.backward()
    if max_grad_norm is not None:
        torch.nn.utils.clip_grad_norm_(net.parameters(), max_grad_norm)
    optimizer.step()
    return float(minimised.detach())


def _baseline_per_step(baseline, episodes, returns, gamma: float) -> np.ndarray:
    """B_t for every step of every episode, concatenated like the returns."""
    if baseline is None:
        return np.zeros(sum(len(g) for g in returns))
    if isinstance(baseline, str):
        if baseline == "mean":
            return np.full(sum(len(g) for g in returns), np.concatenate(returns).mean())
        if baseline != "batch_mean":
            raise ValueError(f"baseline must be 'batch_mean', 'mean', None or an array, got "
                             f"{baseline!r}")
        baseline = batch_mean_returns(episodes, gamma)
    baseline = np.asarray(baseline, dtype=float)
    longest = max(len(e) for e in episodes)
    if baseline.ndim != 1 or len(baseline) < longest:
        raise ValueError(f"a baseline array must be 1-D with at least {longest} steps, got "
                         f"shape {baseline.shape}")
    return np.concatenate([baseline[:len(e)] for e in episodes])


@dataclass
class TrainingLog(BaseLog):
    """What :func:`train` did (see :class:`sbrlib.learners.log.TrainingLog`), the success streak
    it was to stop at (None: a fixed budget) and whether it reached it."""

    success_streak: int | None = None
    solved: bool = False

    def summary(self) -> str:
        if self.success_streak is None:
            return super().summary()
        reached = "reached" if self.solved else "did not reach"
        return f"{super().summary()}; {reached} its streak of {self.success_streak} successes"


def greedy_actions(net: Net):
    """``act(observations (k, in_size), episodes) -> k action indices``, each the one ``net``
    scores highest, one forward pass for all k (the homework's loop; no memory, so
    ``episodes`` is not read)."""
    def act(observations: np.ndarray, episodes=None) -> list[int]:
        inputs = torch.from_numpy(observations.astype(np.float32, copy=False))
        # (not padded to a block, as GreedyPolicy is: a training run stays the one it was, and
        # where two actions tie to the last bit, the returned policy may choose the other)
        with torch.no_grad():
            return net(inputs).argmax(dim=1).tolist()
    return act


def sampled_actions(net: Net, temperature: float, generator: torch.Generator):
    """``act(observations (k, in_size), episodes) -> k action indices`` drawn from the tempered
    policy, one forward pass for all k (for :func:`sbrlib.core.episode.run_episodes`; the policy
    has no memory, so ``episodes`` is not read)."""
    def act(observations: np.ndarray, episodes=None) -> list[int]:
        inputs = torch.from_numpy(observations.astype(np.float32, copy=False))
        with torch.no_grad():
            probabilities = net.log_probabilities(inputs, temperature).exp()
            # argmax_a pi(a | s) / E_a with E_a ~ Exp(1) is a draw from pi (the Gumbel-max
            # trick): torch.multinomial(probabilities, 1)'s own draw, without its checks
            noise = torch.empty_like(probabilities).exponential_(generator=generator)
            return (probabilities / noise).argmax(dim=1).tolist()
    return act


def train(make_env, config: Config = Config(), *, net: Net | None = None, loss=policy_loss,
          progress: bool = True, label: str = "REINFORCE") -> tuple[GreedyPolicy, TrainingLog]:
    """REINFORCE on envs from ``make_env()`` until ``config.success_streak`` successes in a row,
    or for ``config.max_episodes`` episodes; returns (the greedy policy of the network, log).

    ``make_env()`` returns a gymnasium env with ``Discrete`` actions and a flat float
    observation. ``net`` is the network to improve (in place); without one a new
    ``Net(observation size, actions, config.hidden_size, config.hidden_layers,
    seed=config.init_seed)`` is trained.

    Episodes run in batches of ``batch_episodes`` side by side, episode ``i`` seeded
    ``seed + i``; the action sampling is seeded with ``seed`` too, so a run is reproducible on one
    machine. ``greedy`` takes the most probable action instead of sampling one (the homework's
    loop; its gradient is then not the policy gradient, see Chapter 5). An episode's success is
    its env's (:func:`sbrlib.core.episode.success`: the robot balanced, the ball was caught,
    CartPole-v1 ran its 500 steps). The streak counts episodes in seed order, so it may span two
    batches; training stops at the end of the batch in which it is reached, or after
    ``max_episodes`` (rounded up to whole batches). ``success_streak=None`` never stops early: a
    fixed budget of ``max_episodes``, and ``solved`` stays False. ``loss`` is the loss each step
    minimises (see :func:`reinforce_step`; default :func:`policy_loss`). The progress bar,
    labelled ``label`` (shown only when ``progress``), shows the mean length of the last 100
    episodes and the current streak.

    Raises:
        TypeError: a config that is not a :class:`Config`, a network that is not a
            :class:`~sbrlib.policies.networks.Net`, or a label that is not a str.
        ValueError: an env without Discrete actions or a flat Box observation, or a network
            whose sizes are not the env's (before any training).
    """
    start = time.perf_counter()
    require_instance("config", config, Config)
    progress = require_flag("progress", progress)
    require_instance("label", label, str)
    if net is not None:
        require_instance("net", net, Net)
    envs = [checked_env(make_env(), "REINFORCE") for _ in range(config.batch_episodes)]
    if net is None:
        net = Net(envs[0].observation_space.shape[0], int(envs[0].action_space.n),
                  config.hidden_size, config.hidden_layers, seed=config.init_seed)
    check_network(net, envs[0])
    policy = GreedyPolicy(net)
    generator = torch.Generator().manual_seed(config.seed)
    act = greedy_actions(net) if config.greedy else sampled_actions(net, config.temperature,
                                                                    generator)
    optimizer = torch.optim.Adam(net.parameters(), lr=config.lr)
    target = math.inf if config.success_streak is None else config.success_streak
    log = TrainingLog(success_streak=config.success_streak)
    streak = 0
    bar = tqdm(total=config.max_episodes, desc=label, disable=not progress)
    while log.episodes < config.max_episodes and streak < target:
        first = config.seed + log.episodes
        batch = run_episodes(act, envs, range(first, first + config.batch_episodes))
        for episode in batch:
            log.record(episode.total_reward, episode.steps, episode.success)
            streak = streak + 1 if episode.success else 0
        bar.update(len(batch))
        bar.set_postfix(length=f"{np.mean(log.lengths[-100:]):.0f}", streak=streak)
        if streak < target:
            reinforce_step(net, optimizer, batch, config.gamma, baseline=config.baseline,
                           normalise=config.normalise, temperature=config.temperature,
                           max_grad_norm=config.max_grad_norm, loss=loss)
    finish_early(bar)
    for env in envs:
        env.close()
    log.seconds = time.perf_counter() - start
    log.solved = streak >= target
    return policy, log


# --- the homework's loop: an episode as the list of its steps' (g_t, s_t, a_t, r_t) -------------
# Chapter 5's student writes these four; they are the references its checks compare with. One
# episode is played at a time, as the homework plays it, rather than a batch side by side.

def sample_action(rng: np.random.Generator):
    """``choose(log_probabilities) -> int``: an action index drawn from pi = exp of a network's
    1-D output over the actions (renormalised), with one ``rng.random()`` a call: the first index
    whose cumulative probability exceeds it (a third of ``torch.multinomial``'s time for one
    row)."""
    def choose(log_probabilities: torch.Tensor) -> int:
        cumulative = np.cumsum(np.exp(log_probabilities.detach().numpy().astype(float)))
        drawn = np.searchsorted(cumulative, rng.random() * cumulative[-1], side="right")
        return min(int(drawn), len(cumulative) - 1)
    return choose


def greedy_action(log_probabilities: torch.Tensor) -> int:
    """The homework's ``choose``: the index of the action of highest probability."""
    return int(log_probabilities.argmax())


def play_episode(net: Net, env, seed: int, gamma: float, choose) -> list[tuple]:
    """One episode of ``env`` from ``env.reset(seed=seed)``, each action ``choose(net(s_t))`` of
    the network's log-probabilities (1-D) for the state s_t it is taken in, until the env
    terminates or truncates; returns one ``(g_t, s_t, a_t, r_t)`` per step: the discounted
    return from step t (float), the observation (float32 array), the action index (int) and the
    reward of ``env.step(a_t)`` (float)."""
    def policy(observation):
        with torch.no_grad():
            return choose(net(torch.as_tensor(observation, dtype=torch.float32)[None])[0])
    episode = run_env_episode(policy, env, seed)
    return list(zip(episode.returns(gamma).tolist(), episode.observations[:-1],
                    [int(a) for a in episode.actions], episode.rewards.tolist(), strict=True))


def batch_baseline(batch) -> np.ndarray:
    """B_t of a batch of :func:`play_episode` episodes: the mean g_t at step t of the episodes
    still running at step t (float array as long as the longest episode)."""
    return mean_by_step([np.array([g for g, *_ in episode], dtype=float) for episode in batch])


def improve_policy(net: Net, optimizer: torch.optim.Optimizer, batch) -> float:
    """The homework's ``improve_policy``: one step of REINFORCE on a batch of
    :func:`play_episode` episodes, the advantages g_t - B_t (:func:`batch_baseline`) divided by
    their standard deviation (numpy's, over N; not if it is 0), the loss -mean_t A_t log pi(a_t |
    s_t) over every step of the batch minimised by ``optimizer``, the gradient's norm clipped to
    1. Returns the loss. The same step as :func:`reinforce_step` with its defaults, from the
    returns the episodes carry.

    Raises:
        ValueError: an empty batch or an empty episode.
    """
    if not batch or any(len(episode) == 0 for episode in batch):
        raise ValueError("improve_policy needs a batch of episodes of at least one step each")
    steps = [step for episode in batch for step in episode]
    return _gradient_step(net, optimizer, np.array([s for _, s, _, _ in steps]),
                          [a for _, _, a, _ in steps], _normalised(batch_advantages(batch)),
                          1.0, 1.0)


def batch_advantages(batch) -> np.ndarray:
    """g_t - B_t (:func:`batch_baseline`) for every step of a batch of :func:`play_episode`
    episodes, concatenated episode after episode, before any normalising: float (N,)."""
    baseline = batch_baseline(batch)
    return np.concatenate([[g - baseline[t] for t, (g, *_) in enumerate(episode)]
                           for episode in batch])


def balanced(episode) -> bool:
    """Whether a :func:`play_episode` episode of the robot stayed up to its last step: its last
    reward is that of a step the robot is still up (a fall's step pays 0)."""
    return episode[-1][3] == reward(fallen=False)


def train_policy(net: Net, env, config: Config, choose, *, play=play_episode,
                 improve=improve_policy, progress: bool = True) -> list[int]:
    """The homework's loop on the robot: batches of ``config.batch_episodes`` episodes played one
    after another by ``play`` (episode i from seed ``config.seed + i``), then one ``improve``
    step with Adam at ``config.lr``, until ``config.success_streak`` :func:`balanced` episodes in
    a row (no step after the batch that completes it; None: never) or ``config.max_episodes``
    episodes (rounded up to whole batches). Returns every episode's length, in steps."""
    optimizer = torch.optim.Adam(net.parameters(), lr=config.lr)
    target = math.inf if config.success_streak is None else config.success_streak
    lengths, streak = [], 0
    bar = tqdm(total=config.max_episodes, desc="REINFORCE, the homework's loop",
               disable=not progress)
    while len(lengths) < config.max_episodes and streak < target:
        first = config.seed + len(lengths)
        batch = [play(net, env, first + i, config.gamma, choose)
                 for i in range(config.batch_episodes)]
        for episode in batch:
            lengths.append(len(episode))
            streak = streak + 1 if balanced(episode) else 0
        bar.update(len(batch))
        bar.set_postfix(length=f"{np.mean(lengths[-100:]):.0f}", streak=streak, refresh=False)
        if streak < target:
            improve(net, optimizer, batch)
    finish_early(bar)
    return lengths
