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
- ``None``: no baseline; or a 1-D array B_t of your own.

The hyperparameters below are Chapter 5's: the imitation network improved on the harder robot
(``sbrlib/SelfBalancingRobotDiscrete-v0``, ``harder=True``, ``observation="features"``).
Chapter 7's, for gymnasium's CartPole-v1, follow them: :data:`CARTPOLE` (what solves it, the
shipped ``cartpole-reinforce``) and :data:`LECTURE` (the lecture's run, exactly as given).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import gymnasium
import numpy as np
import torch
from tqdm.auto import tqdm

from sbrlib.core.episode import Episode
from sbrlib.core.progress import finish_early
from sbrlib.core.returns import discounted_returns
from sbrlib.core.validation import require_count, require_number
from sbrlib.envs.robot import DISCRETE_ENV_ID
from sbrlib.policies.networks import Net

SEED = 100_000  # training episode i is seeded SEED + i; evaluations use other seeds
GAMMA = 0.98  # the return looks ~1 / (1 - gamma) = 50 steps (1 s) ahead
LEARNING_RATE = 6e-4  # Adam
TEMPERATURE = 1.0  # sampling temperature of the softmax policy
BATCH_EPISODES = 16  # episodes run side by side per gradient step
BASELINE = "batch_mean"
NORMALISE = True  # divide the advantages by their standard deviation
MAX_GRAD_NORM = 1.0  # gradient clipping (None: off)
SUCCESS_STREAK = 10  # the homework stops after this many successful episodes in a row
MAX_EPISODES = 4000  # give up after this many training episodes


def harder_robot() -> gymnasium.Env:
    """Chapter 5's training env: the harder robot, discrete motor commands, features observed."""
    return gymnasium.make(DISCRETE_ENV_ID, harder=True, observation="features")


def cartpole() -> gymnasium.Env:
    """Chapter 7's first env, gymnasium's CartPole-v1 (4 numbers observed, 2 actions, +1 a step,
    at most 500 steps)."""
    return gymnasium.make("CartPole-v1")


#: What solves CartPole-v1 (the shipped ``cartpole-reinforce``): ``Net(**CARTPOLE_NET)`` from
#: torch seed 0, then ``train(net, cartpole, **CARTPOLE)``. A wider network than the lecture's,
#: a larger step, a longer horizon (gamma 0.99: ~100 steps, 2 s, ahead) and Chapter 5's baseline;
#: it stops after 10 episodes in a row that run to the 500-step limit.
CARTPOLE_NET = {"in_size": 4, "out_size": 2, "hidden_size": 32, "hidden_layers": 1}
CARTPOLE = {"gamma": 0.99, "lr": 0.01, "batch_episodes": 10, "baseline": "batch_mean",
            "normalise": True, "max_grad_norm": None, "success_streak": 10,
            "max_episodes": 3000}
#: Chapter 6's recipe for the ball chase (``sbrlib/BallChase-v0``, ``observation="relative"``):
#: ``Net(4, 27, **CHASER_SIZES)`` and ``train(net, make_env, **CHASER_REINFORCE,
#: success=sbrlib.envs.ballchase.caught, ...)`` with a budget; the notebook and the shipped
#: ``ballchase-network`` train with it.
CHASER_SIZES = {"hidden_size": 64, "hidden_layers": 2}
CHASER_REINFORCE = {"gamma": 0.98, "lr": 3e-3, "temperature": 1.0, "batch_episodes": 16,
                    "baseline": "batch_mean", "normalise": True, "max_grad_norm": 1.0}
#: The lecture's run (Geron's variant of REINFORCE): 4 hidden units, 25 iterations of 5
#: episodes, Adam with lr 0.002, Geron's normalised returns (the mean baseline, normalised) with
#: gamma 0.95, no early stop.
LECTURE_NET = {"in_size": 4, "out_size": 2, "hidden_size": 4, "hidden_layers": 1}
LECTURE = {"gamma": 0.95, "lr": 0.002, "batch_episodes": 5, "baseline": "mean",
           "normalise": True, "max_grad_norm": None, "success_streak": None, "max_episodes": 125}


def survived(episode: Episode) -> bool:
    """Success for balancing tasks: the episode ran to its step limit without terminating (the
    robot's 800 steps, CartPole-v1's 500)."""
    return not episode.terminated


def run_episodes(net: Net, envs, seeds, generator: torch.Generator | None,
                 temperature: float = TEMPERATURE, greedy: bool = False) -> list[Episode]:
    """One seeded episode on each env, side by side, every action sampled from the tempered
    policy (or, with ``greedy``, its most probable action) with one network call per step for all
    envs still running.

    With ``greedy`` the action is the one the network scores highest, so any network scoring the
    actions will do: a :class:`~sbrlib.policies.networks.Net` (its most probable action, whatever
    the temperature) or a :class:`~sbrlib.policies.networks.QNet` (its largest Q-value; DQN's
    validation episodes run here); ``generator`` is then not used and may be None.

    Returns one :class:`~sbrlib.core.episode.Episode` per env: observations float32 (T+1, in_size),
    action indices int64 (T,), rewards float (T,).
    """
    seen = [[env.reset(seed=int(seed))[0]] for env, seed in zip(envs, seeds, strict=True)]
    actions: list[list[int]] = [[] for _ in envs]
    rewards: list[list[float]] = [[] for _ in envs]
    terminated = [False] * len(envs)
    running = list(range(len(envs)))
    while running:
        inputs = torch.from_numpy(np.stack([seen[i][-1] for i in running]).astype(np.float32))
        with torch.no_grad():
            if greedy:  # softmax and temperature keep the order of the scores
                chosen = net(inputs).argmax(dim=1).tolist()
            else:
                chosen = torch.multinomial(net.log_probabilities(inputs, temperature).exp(), 1,
                                           generator=generator)[:, 0].tolist()
        still = []
        for i, action in zip(running, chosen, strict=True):
            observation, reward, terminated[i], truncated, _ = envs[i].step(action)
            seen[i].append(observation)
            actions[i].append(action)
            rewards[i].append(float(reward))
            if not (terminated[i] or truncated):
                still.append(i)
        running = still
    return [Episode(observations=np.array(obs, dtype=np.float32),
                    actions=np.array(acts, dtype=np.int64), rewards=np.array(rews),
                    terminated=bool(ended))
            for obs, acts, rews, ended in zip(seen, actions, rewards, terminated, strict=True)]


def batch_mean_returns(episodes, gamma: float) -> np.ndarray:
    """B_t: the mean return G_t at step t of those ``episodes`` still running at step t; float
    array as long as the longest episode."""
    longest = max(len(e) for e in episodes)
    total, running = np.zeros(longest), np.zeros(longest)
    for episode in episodes:
        total[:len(episode)] += discounted_returns(episode.rewards, gamma)
        running[:len(episode)] += 1
    return total / running


def reinforce_step(net: Net, optimizer: torch.optim.Optimizer, episodes, gamma: float, *,
                   baseline=BASELINE, normalise: bool = NORMALISE,
                   temperature: float = TEMPERATURE,
                   max_grad_norm: float | None = MAX_GRAD_NORM) -> float:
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
        gamma: the discount factor, in [0, 1).
        baseline: ``"batch_mean"``, ``"mean"``, None or a 1-D array at least as long as the
            longest episode (see the module docstring).
        normalise: divide the advantages by their standard deviation (if it is not 0).
        temperature: the sampling temperature the actions were drawn with (> 0).
        max_grad_norm: clip the gradient's norm to this (None: no clipping).

    Returns:
        The loss minimised, -mean_t A_t log pi(a_t | s_t).

    Raises:
        ValueError: no steps, gamma outside [0, 1), mismatched lengths, an action index outside
            the network's range, an unknown or too short baseline (nothing is changed).
    """
    episodes = [episodes] if isinstance(episodes, Episode) else list(episodes)
    gamma = require_number("gamma", gamma, 0.0, 1.0, include_high=False)
    if not episodes or any(len(e) == 0 for e in episodes):
        raise ValueError("an episode is empty: reinforce_step needs at least one recorded step")
    for e in episodes:
        if not len(e.observations) == len(e.actions) + 1 == len(e.rewards) + 1:
            raise ValueError(f"an episode of T steps needs T+1 observations, T actions and T "
                             f"rewards, got {len(e.observations)}, {len(e.actions)}, "
                             f"{len(e.rewards)}")
        if np.any(np.asarray(e.actions) < 0) or np.any(np.asarray(e.actions) >= net.out_size):
            raise ValueError(f"action indices must lie in [0, {net.out_size - 1}]")
    returns = [discounted_returns(e.rewards, gamma) for e in episodes]
    advantages = np.concatenate(returns) - _baseline_per_step(baseline, episodes, returns, gamma)
    spread = advantages.std()
    if normalise and spread > 0:
        advantages = advantages / spread
    inputs = torch.from_numpy(np.concatenate([e.observations[:-1] for e in episodes])
                              .astype(np.float32))
    actions = torch.from_numpy(np.concatenate([e.actions for e in episodes]).astype(np.int64))

    chosen = net.log_probabilities(inputs, temperature).gather(1, actions[:, None])[:, 0]
    loss = -(torch.from_numpy(advantages).float() * chosen).mean()
    optimizer.zero_grad()
    loss.backward()
    if max_grad_norm is not None:
        torch.nn.utils.clip_grad_norm_(net.parameters(), max_grad_norm)
    optimizer.step()
    return float(loss.detach())


improve_policy = reinforce_step  # the homework's name for one step of policy improvement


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
class TrainingLog:
    """What :func:`train` did: every episode's length and undiscounted return (in seed order),
    the seconds it took, and whether it reached its success streak."""

    lengths: list[int]
    returns: list[float]
    seconds: float
    solved: bool

    @property
    def episodes(self) -> int:
        return len(self.lengths)


def train(net: Net, make_env=harder_robot, *, seed: int = SEED, gamma: float = GAMMA,
          lr: float = LEARNING_RATE, temperature: float = TEMPERATURE,
          batch_episodes: int = BATCH_EPISODES, baseline=BASELINE, normalise: bool = NORMALISE,
          max_grad_norm: float | None = MAX_GRAD_NORM, greedy: bool = False, success=survived,
          success_streak: int | None = SUCCESS_STREAK, max_episodes: int = MAX_EPISODES,
          progress: bool = True) -> TrainingLog:
    """REINFORCE on envs from ``make_env()`` until ``success_streak`` successes in a row, or
    for ``max_episodes`` episodes.

    Episodes run in batches of ``batch_episodes`` side by side, episode ``i`` seeded
    ``seed + i``; the action sampling is seeded with ``seed`` too, so a run is reproducible on one
    machine. ``greedy`` takes the most probable action instead of sampling one (the homework's
    loop; its gradient is then not the policy gradient, see Chapter 5). ``success(episode)``
    judges an episode (default :func:`survived`). The streak counts episodes in seed order, so
    it may span two batches; training stops at the end of the batch in which it is reached, or
    after ``max_episodes`` (rounded up to whole batches). ``success_streak=None`` never stops
    early: a fixed budget of ``max_episodes``, and ``solved`` stays False. The progress bar shows
    the mean length of the last 100 episodes and the current streak.
    """
    batch_episodes = require_count("batch_episodes", batch_episodes)
    if success_streak is not None:
        success_streak = require_count("success_streak", success_streak)
    target = math.inf if success_streak is None else success_streak
    max_episodes = require_count("max_episodes", max_episodes)
    generator = torch.Generator().manual_seed(seed)
    optimizer = torch.optim.Adam(net.parameters(), lr=lr)
    envs = [make_env() for _ in range(batch_episodes)]
    log = TrainingLog([], [], 0.0, solved=False)
    streak = 0
    start = time.perf_counter()
    bar = tqdm(total=max_episodes, desc="REINFORCE", disable=not progress)
    while log.episodes < max_episodes and streak < target:
        seeds = range(seed + log.episodes, seed + log.episodes + batch_episodes)
        batch = run_episodes(net, envs, seeds, generator, temperature, greedy)
        for episode in batch:
            log.lengths.append(episode.steps)
            log.returns.append(episode.total_reward)
            streak = streak + 1 if success(episode) else 0
        bar.update(len(batch))
        bar.set_postfix(length=f"{np.mean(log.lengths[-100:]):.0f}", streak=streak)
        if streak < target:
            reinforce_step(net, optimizer, batch, gamma, baseline=baseline, normalise=normalise,
                           temperature=temperature, max_grad_norm=max_grad_norm)
    finish_early(bar)
    log.seconds = time.perf_counter() - start
    log.solved = streak >= target
    return log
