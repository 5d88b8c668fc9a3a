"""Policy improvement with REINFORCE: from the imitation network to one that balances the harder
robot.

The policy is the network's softmax over the discrete motor commands, sharpened or flattened by a
sampling ``TEMPERATURE``: pi(a | s) = softmax(log p_net(a | s) / TEMPERATURE). Training runs
episodes on ``harder=True`` in which actions are *sampled* from pi, records every step's
(features, action index, reward) and, after ``BATCH_EPISODES`` episodes, takes one gradient step

    theta <- theta + alpha * sum_t (G_t - B_t) * grad log pi(a_t | s_t)

with G_t the discounted return from step t (:func:`~sbrlib.returns.discounted_returns`) and B_t
the baseline of :func:`improve_policy`. It stops once the agent has balanced 10 episodes in a row
and saves the network.

Reproduce the shipped checkpoint: ``python -m sbrlib.reinforce`` (reads
sbrlib/models/imitation.pt, writes sbrlib/models/improved.pt).

Measured (2-core machine, greedy success over harder seeds 0..49): the shipped run does not reach
10 balanced episodes in a row within its 2000 episodes (50-80 s). The improved network balances
0/50 harder episodes, as does the imitation network, but stays up longer (mean 199 steps against
143); both balance the normal robot. Neither baseline, gamma 0.95-0.99, learning rate 1e-3 to
1e-2, batches of 1-8 episodes, temperature 0.5-2 nor clipping on/off did better; learning rates
of 3e-3 and more climbed faster at first and then collapsed. Starting from DAgger on the harder
robot (the PID as expert, 21/50) did not help either (2-26/50 after 1200 episodes). The harder
robot is solvable by a re-tuned PID, ``Pid(50, 100, 0.6, 0.2)`` balances 45/50, and DAgger from it
on the harder robot gives a network with 45/50 from which REINFORCE stops after 10 episodes.
Why REINFORCE stalls: in the last 25 steps before a harder fall the imitation network gives the
command it chooses a median probability of 0.99999 (0.81 over normal-robot steps), and the
gradient of log pi(a | s) with respect to that command's score is 1 - pi(a | s), so the updates
hardly move it where it matters (Chapter 5 measures this).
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
from sbrlib.policies import CHECKPOINTS, NetworkPolicy, log_policy
from sbrlib.returns import discounted_returns
from sbrlib.robot import PARAMS, Robot

# Hyperparameters of the shipped improved network, all in one place.
SEED = 100_000  # training episode i uses robot seed SEED + i (evaluation uses seeds 0..49)
DISCOUNT_FACTOR = 0.99  # horizon ~ 1 / (1 - gamma) = 100 steps = 2 s before a fall
BASELINE = "running_mean"  # or "never_falling" (see improve_policy)
BASELINE_DECAY = 0.9  # running mean: weight of the old mean at each new episode
LEARNING_RATE = 1e-3  # Adam (3e-3 and more climbed faster at first, then collapsed)
TEMPERATURE = 1.0  # sampling temperature of the softmax policy
BATCH_EPISODES = 4  # episodes per gradient step
MAX_GRAD_NORM = 1.0  # gradient clipping (None: off)
ENTROPY_COEF = 0.0  # bonus for the policy's entropy (0: off)
SUCCESS_STREAK = 10  # stop after this many balanced episodes in a row
MAX_EPISODES = 2000  # give up after this many training episodes
EPISODE_STEPS = PARAMS.episode_steps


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


def full_episode_returns(discount_factor: float, steps: int = EPISODE_STEPS) -> np.ndarray:
    """B_t: the discounted return from step t of an episode that never falls (reward 1 at each of
    its ``steps`` steps), ``(1 - gamma**(steps - t)) / (1 - gamma)``; float array (steps,)."""
    return discounted_returns(np.ones(steps), discount_factor)


def improve_policy(agent: Net, optimizer: torch.optim.Optimizer, episode, discount_factor: float,
                   temperature: float = TEMPERATURE, entropy_coef: float = ENTROPY_COEF,
                   max_grad_norm: float | None = MAX_GRAD_NORM, baseline=None) -> float:
    """One REINFORCE step with a baseline: theta += alpha * mean_t (G_t - B_t) grad log pi(a_t|s_t).

    G_t = ``discounted_returns(rewards, discount_factor)[t]``. A baseline B_t may depend on the time
    step (not on the action) without biasing the gradient, since E_a[grad log pi(a|s)] = 0; it
    only removes noise. Two are offered:

    - ``baseline=None``: the return from step t of an episode that **never falls**, the best
      possible, (1 - gamma**(800 - t)) / (1 - gamma) (:func:`full_episode_returns`). Every step of
      a balanced episode then has advantage 0 and changes nothing; a falling episode has negative
      advantages, most negative in the last 1 / (1 - gamma) steps before the fall, and those actions
      become less likely. It needs no learning and never drifts, but only ever says "not that".
    - ``baseline=RunningMeanBaseline(...).values`` (what :func:`train` uses by default): for each
      t, a running mean over recent episodes of the return G_t they earned (0 where they had
      already fallen). An episode that lasts longer than usual gets positive advantages, one that
      falls sooner negative ones, so the policy also learns "more of that". On the harder robot
      it learned faster than the never-falling baseline (see the module docstring).

    Args:
        agent: the policy network (log-probabilities over the motor commands).
        optimizer: over ``agent``'s parameters; its learning rate is alpha.
        episode: a :class:`Rollout`, or a list of them (one step over the whole batch).
        discount_factor: gamma, in [0, 1).
        temperature: the sampling temperature the actions were drawn with (> 0).
        entropy_coef: weight of an entropy bonus (0 for plain REINFORCE).
        max_grad_norm: clip the gradient's norm to this (None: no clipping).
        baseline: per-step baseline B_t, a 1-D array at least as long as the longest episode;
            None for the never-falling return.

    Returns:
        The loss minimised, -mean_t (G_t - B_t) log pi(a_t | s_t) (minus the entropy bonus).

    Raises:
        ValueError: an empty episode, gamma outside [0, 1), mismatched lengths, an action index
            outside the network's range, a temperature <= 0 or a too short baseline (nothing is
            changed).
    """
    episodes = [episode] if isinstance(episode, Rollout) else list(episode)
    gamma = float(discount_factor)
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f"discount_factor must lie in [0, 1), got {discount_factor!r} (with "
                         "gamma = 1 the never-falling baseline is 800 - t and still works, but "
                         "every early step then shares the blame for a late fall)")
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
        full = full_episode_returns(gamma, max(EPISODE_STEPS, longest))
    else:
        full = np.asarray(baseline, dtype=float)
        if full.ndim != 1 or len(full) < longest:
            raise ValueError(f"baseline must be 1-D with at least {longest} steps")
    advantages = np.concatenate([discounted_returns(e.rewards, gamma) - full[:len(e)]
                                 for e in episodes])
    features = torch.from_numpy(np.concatenate([e.features for e in episodes]).astype(np.float32))
    actions = torch.from_numpy(np.concatenate([e.actions for e in episodes]).astype(np.int64))

    log_probs = log_policy(agent, features, temperature)
    chosen = log_probs.gather(1, actions[:, None])[:, 0]
    loss = -(torch.from_numpy(advantages).float() * chosen).mean()
    if entropy_coef:
        loss = loss + entropy_coef * (log_probs.exp() * log_probs).sum(-1).mean()
    optimizer.zero_grad()
    loss.backward()
    if max_grad_norm is not None:
        torch.nn.utils.clip_grad_norm_(agent.parameters(), max_grad_norm)
    optimizer.step()
    return float(loss.detach())


class RunningMeanBaseline:
    """B_t: an exponential running mean, for each time step t, of the returns G_t seen so far
    (steps an episode did not reach count as return 0). ``update(rollouts)`` after each step."""

    def __init__(self, discount_factor: float, steps: int = EPISODE_STEPS,
                 decay: float = BASELINE_DECAY):
        self.gamma, self.decay = discount_factor, decay
        self.values: np.ndarray | None = None
        self.steps = steps

    def update(self, rollouts) -> None:
        for r in rollouts:
            g = np.zeros(self.steps)
            g[:len(r)] = discounted_returns(r.rewards, self.gamma)
            self.values = g if self.values is None else (
                self.decay * self.values + (1 - self.decay) * g)


def run_training_episode(agent: Net, robot: Robot, seed: int, generator: torch.Generator,
                         temperature: float = TEMPERATURE, actions=MOTOR_COMMANDS) -> Rollout:
    """One seeded episode on ``robot``, actions sampled from the tempered policy; recorded."""
    policy = NetworkPolicy(agent, actions, greedy=False, generator=generator,
                           temperature=temperature)
    observation = robot.reset(np.random.default_rng(seed))
    rows, indices, rewards = [], [], []
    fallen = False
    while not robot.done:
        command = policy(observation)
        observation, fallen = robot.step(command)
        rows.append(policy.last_features)
        indices.append(policy.last_index)
        rewards.append(0.0 if fallen else 1.0)
    return Rollout(np.array(rows, dtype=np.float32), np.array(indices, dtype=np.int64),
                   np.array(rewards), fell=fallen)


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
          entropy_coef: float = ENTROPY_COEF, success_streak: int = SUCCESS_STREAK,
          max_episodes: int = MAX_EPISODES, harder: bool = True,
          baseline: str = BASELINE, progress: bool = True) -> TrainingLog:
    """REINFORCE on the (harder) robot until ``success_streak`` balanced episodes in a row.

    Episode ``i`` uses robot seed ``seed + i``; the action sampling is seeded too. The progress bar
    shows the running mean episode length (over the last 20 episodes) and the current streak.
    """
    torch.manual_seed(seed)
    generator = torch.Generator().manual_seed(seed)
    optimizer = torch.optim.Adam(agent.parameters(), lr=lr)
    robot = Robot(harder)
    lengths: list[int] = []
    batch: list[Rollout] = []
    streak = 0
    if baseline not in ("running_mean", "never_falling"):
        raise ValueError(f"baseline must be 'running_mean' or 'never_falling', got {baseline!r}")
    running = RunningMeanBaseline(discount_factor) if baseline == "running_mean" else None
    start = time.perf_counter()
    bar = tqdm(range(max_episodes), desc="REINFORCE", disable=not progress)
    for i in bar:
        rollout = run_training_episode(agent, robot, seed + i, generator, temperature)
        lengths.append(len(rollout))
        streak = 0 if rollout.fell else streak + 1
        bar.set_postfix(length=f"{np.mean(lengths[-20:]):.0f}", streak=streak)
        if streak >= success_streak:
            break
        batch.append(rollout)
        if len(batch) == batch_episodes:
            if running is not None and running.values is None:
                running.update(batch)
            improve_policy(agent, optimizer, batch, discount_factor, temperature, entropy_coef,
                           max_grad_norm, None if running is None else running.values)
            if running is not None:
                running.update(batch)
            batch = []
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
