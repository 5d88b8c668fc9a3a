"""Policy improvement with REINFORCE: from the imitation network to one that balances the harder
robot.

The policy is the network's softmax over the discrete motor commands at a sampling
``TEMPERATURE``: pi(a | s) = softmax(log p_net(a | s) / TEMPERATURE). Training runs
``BATCH_EPISODES`` episodes on ``harder=True`` side by side (one network call per step for all of
them), actions *sampled* from pi, records every step's (features, action index, reward) and then
takes one gradient step

    theta <- theta + alpha * mean_t (G_t - B_t) / sigma * grad log pi(a_t | s_t)

with G_t the discounted return from step t (:func:`~sbrlib.returns.discounted_returns`), B_t the
mean return at step t of the batch's episodes still running then (:func:`batch_mean_returns`) and
sigma the advantages' spread. It stops once the agent has balanced ``SUCCESS_STREAK`` episodes in a
row and saves the network.

Reproduce the shipped checkpoint: ``python -m sbrlib.reinforce`` (reads
sbrlib/models/imitation.pt, writes sbrlib/models/improved.pt).

Why the imitation network is trained with label smoothing (``sbrlib.imitation.LABEL_SMOOTHING``):
the gradient of log pi(a | s) with respect to the chosen command's score is 1 - pi(a | s). A
network imitated without it is all but certain (median pi 0.99998) in the steps before a harder
fall, and REINFORCE hardly moved it in a trial: 7/50 harder episodes before, 8/50 after 3000.
``benchmarks/reinforce_training.py`` measures the time, the episodes and the success.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

from sbrlib.actions import MOTOR_COMMANDS
from sbrlib.networks import Net
from sbrlib.policies import CHECKPOINTS, Features, log_policy
from sbrlib.returns import discounted_returns
from sbrlib.robot import Robot

# Hyperparameters of the shipped improved network, all in one place.
SEED = 100_000  # training episode i uses robot seed SEED + i (evaluation uses seeds 0..49)
DISCOUNT_FACTOR = 0.98  # horizon ~ 1 / (1 - gamma) = 50 steps = 1 s before a fall
LEARNING_RATE = 6e-4  # Adam (1e-3 was unstable, 1e-4 hardly moved)
TEMPERATURE = 1.0  # sampling temperature of the softmax policy
BATCH_EPISODES = 16  # episodes run side by side per gradient step
MAX_GRAD_NORM = 1.0  # gradient clipping (None: off)
SUCCESS_STREAK = 10  # stop after this many balanced episodes in a row
MAX_EPISODES = 4000  # give up after this many training episodes


@dataclass
class Rollout:
    """One recorded training episode of T steps: features float32 (T, 4) seen before each action,
    the action indices int64 (T,), the rewards float (T,) and whether the robot fell."""

    features: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    fell: bool

    def __len__(self) -> int:
        return len(self.actions)


def batch_mean_returns(episodes, discount_factor: float) -> np.ndarray:
    """B_t: the mean return G_t at step t of those ``episodes`` still running at step t; float
    array as long as the longest episode."""
    longest = max(len(e) for e in episodes)
    total, running = np.zeros(longest), np.zeros(longest)
    for episode in episodes:
        total[:len(episode)] += discounted_returns(episode.rewards, discount_factor)
        running[:len(episode)] += 1
    return total / running


def improve_policy(agent: Net, optimizer: torch.optim.Optimizer, episode, discount_factor: float,
                   temperature: float = TEMPERATURE, max_grad_norm: float | None = MAX_GRAD_NORM,
                   baseline=None) -> float:
    """One REINFORCE step with a baseline: theta += alpha * mean_t A_t grad log pi(a_t | s_t).

    The advantage is A_t = (G_t - B_t) / sigma, with G_t =
    ``discounted_returns(rewards, discount_factor)[t]`` and sigma the standard deviation of all
    G_t - B_t in the batch (1 if they are all equal). A baseline B_t may depend on the time step
    (not on the action) without biasing the gradient, since E_a[grad log pi(a|s)] = 0; it only
    removes noise. The default, :func:`batch_mean_returns`, is how well the episodes still running
    at step t did on average from there: the steps before a fall get negative advantages ("not
    that"), the same steps of the episodes that did not fall positive ones ("more of that"), and
    steps where every episode fares alike change nothing. Counting a fallen episode's return as 0
    instead would give every later step of the survivors a positive advantage, whatever they did,
    and on the harder robot that made training slower and less reliable (42/50 harder episodes
    after 3200 training episodes, and one training seed of three never reached the streak,
    against 45-49/50 within 2300-3700 episodes for four seeds). Dividing by sigma makes the step's
    size independent of the returns' scale (0 to 1 / (1 - gamma)), so one learning rate fits any
    gamma.

    Args:
        agent: the policy network (log-probabilities over the motor commands).
        optimizer: over ``agent``'s parameters; its learning rate is alpha.
        episode: a :class:`Rollout`, or a list of them (one step over the whole batch).
        discount_factor: gamma, in [0, 1).
        temperature: the sampling temperature the actions were drawn with (> 0).
        max_grad_norm: clip the gradient's norm to this (None: no clipping).
        baseline: per-step baseline B_t, a 1-D array at least as long as the longest episode;
            None for :func:`batch_mean_returns` of the batch.

    Returns:
        The loss minimised, -mean_t A_t log pi(a_t | s_t).

    Raises:
        ValueError: an empty episode, gamma outside [0, 1), mismatched lengths, an action index
            outside the network's range, a temperature <= 0 or a too short baseline (nothing is
            changed).
    """
    episodes = [episode] if isinstance(episode, Rollout) else list(episode)
    gamma = float(discount_factor)
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f"discount_factor must lie in [0, 1), got {discount_factor!r} (with "
                         "gamma = 1 every early step shares the blame for a late fall)")
    if not temperature > 0:
        raise ValueError(f"temperature must be > 0, got {temperature!r}")
    if not episodes or any(len(e) == 0 for e in episodes):
        raise ValueError("episode is empty: improve_policy needs at least one recorded step")
    n_actions = agent.layers[-2].out_features
    for e in episodes:
        if not len(e.features) == len(e.actions) == len(e.rewards):
            raise ValueError(f"features, actions and rewards must have one row per step, got "
                             f"{len(e.features)}, {len(e.actions)}, {len(e.rewards)}")
        if np.any(np.asarray(e.actions) < 0) or np.any(np.asarray(e.actions) >= n_actions):
            raise ValueError(f"action indices must lie in [0, {n_actions - 1}]")
    longest = max(len(e) for e in episodes)
    if baseline is None:
        baseline = batch_mean_returns(episodes, gamma)
    baseline = np.asarray(baseline, dtype=float)
    if baseline.ndim != 1 or len(baseline) < longest:
        raise ValueError(f"baseline must be 1-D with at least {longest} steps")
    advantages = np.concatenate([discounted_returns(e.rewards, gamma) - baseline[:len(e)]
                                 for e in episodes])
    spread = advantages.std()
    advantages = advantages / (spread if spread > 0 else 1.0)
    features = torch.from_numpy(np.concatenate([e.features for e in episodes]).astype(np.float32))
    actions = torch.from_numpy(np.concatenate([e.actions for e in episodes]).astype(np.int64))

    chosen = log_policy(agent, features, temperature).gather(1, actions[:, None])[:, 0]
    loss = -(torch.from_numpy(advantages).float() * chosen).mean()
    optimizer.zero_grad()
    loss.backward()
    if max_grad_norm is not None:
        torch.nn.utils.clip_grad_norm_(agent.parameters(), max_grad_norm)
    optimizer.step()
    return float(loss.detach())


def run_training_batch(agent: Net, robots: list[Robot], seeds, generator: torch.Generator,
                       temperature: float = TEMPERATURE, actions=MOTOR_COMMANDS) -> list[Rollout]:
    """One seeded episode on each robot, run side by side, every action sampled from the tempered
    policy with one network call per step for all robots still up; one Rollout per robot."""
    actions = np.asarray(actions, dtype=float)
    features = [Features() for _ in robots]
    observations = [robot.reset(np.random.default_rng(seed))
                    for robot, seed in zip(robots, seeds, strict=True)]
    rows = [[] for _ in robots]
    indices = [[] for _ in robots]
    running = list(range(len(robots)))
    while running:
        x = np.stack([features[i](observations[i]) for i in running])
        with torch.no_grad():
            probs = log_policy(agent, torch.from_numpy(x), temperature).exp()
        chosen = torch.multinomial(probs, 1, generator=generator)[:, 0].tolist()
        for i, row, index in zip(running, x, chosen, strict=True):
            observations[i], _ = robots[i].step(actions[index])
            rows[i].append(row)
            indices[i].append(index)
        running = [i for i in running if not robots[i].done]
    rollouts = []
    for robot, row, index in zip(robots, rows, indices, strict=True):
        rewards = np.ones(len(index))
        rewards[-1] = 0.0 if robot.fallen else 1.0
        rollouts.append(Rollout(np.array(row, dtype=np.float32), np.array(index, dtype=np.int64),
                                rewards, fell=robot.fallen))
    return rollouts


@dataclass
class TrainingLog:
    """What :func:`train` did: every episode's length, and the seconds it took."""

    lengths: list[int]
    seconds: float
    solved: bool

    @property
    def episodes(self) -> int:
        return len(self.lengths)


def train(agent: Net, seed: int = SEED, discount_factor: float = DISCOUNT_FACTOR,
          lr: float = LEARNING_RATE, temperature: float = TEMPERATURE,
          batch_episodes: int = BATCH_EPISODES, max_grad_norm: float | None = MAX_GRAD_NORM,
          success_streak: int = SUCCESS_STREAK, max_episodes: int = MAX_EPISODES,
          harder: bool = True, progress: bool = True) -> TrainingLog:
    """REINFORCE on the (harder) robot until ``success_streak`` balanced episodes in a row.

    Episodes run in batches of ``batch_episodes`` side by side, episode ``i`` on robot seed
    ``seed + i``; the action sampling is seeded too. The streak counts episodes in seed order, so
    it may span two batches; training stops at the end of the batch in which it is reached. The
    progress bar shows the running mean episode length (over the last 100 episodes) and the
    current streak.
    """
    if not (isinstance(batch_episodes, int) and batch_episodes >= 1):
        raise ValueError(f"batch_episodes must be an integer >= 1, got {batch_episodes!r}")
    torch.manual_seed(seed)
    generator = torch.Generator().manual_seed(seed)
    optimizer = torch.optim.Adam(agent.parameters(), lr=lr)
    robots = [Robot(harder) for _ in range(batch_episodes)]
    lengths: list[int] = []
    streak = 0
    start = time.perf_counter()
    bar = tqdm(total=max_episodes, desc="REINFORCE", disable=not progress)
    while len(lengths) < max_episodes and streak < success_streak:
        seeds = range(seed + len(lengths), seed + len(lengths) + batch_episodes)
        batch = run_training_batch(agent, robots, seeds, generator, temperature)
        for rollout in batch:
            lengths.append(len(rollout))
            streak = 0 if rollout.fell else streak + 1
        bar.update(len(batch))
        bar.set_postfix(length=f"{np.mean(lengths[-100:]):.0f}", streak=streak)
        if streak < success_streak:
            improve_policy(agent, optimizer, batch, discount_factor, temperature, max_grad_norm)
    bar.close()
    return TrainingLog(lengths, time.perf_counter() - start, solved=streak >= success_streak)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Improve the imitation network with REINFORCE "
                                     "on the harder robot.")
    parser.add_argument("--start", type=Path, default=CHECKPOINTS["imitation"])
    parser.add_argument("--out", type=Path, default=CHECKPOINTS["improved"])
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    agent = Net.from_checkpoint(args.start)
    log = train(agent, seed=args.seed)
    agent.save(args.out)
    status = "solved" if log.solved else "NOT solved"
    print(f"{status}: {log.episodes} episodes in {log.seconds:.1f} s; wrote {args.out}")


if __name__ == "__main__":
    main()
