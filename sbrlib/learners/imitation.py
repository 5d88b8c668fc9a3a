"""Imitation learning of the PID expert: behaviour cloning and DAgger.

Both learn a classifier: for each visited state, the features of
:class:`~sbrlib.envs.sensing.Features` and the index of the discrete motor command nearest the
expert's (:func:`~sbrlib.envs.actions.nearest_action`). The network is fitted with a cross-entropy
loss and Adam until the epoch's mean loss falls below a threshold. The loss uses **label
smoothing**: the target puts ``1 - LABEL_SMOOTHING`` on the expert's command and spreads
``LABEL_SMOOTHING`` evenly over all 23, so the network never becomes certain of a command. That
matters for Chapter 5: the REINFORCE gradient of log pi(a | s) with respect to the chosen command's
score is 1 - pi(a | s), and a command of probability ~0 is never tried. The smoothed loss cannot
fall below the target's entropy (0.34 for 0.05 over 23 commands).

- **Behaviour cloning** collects states from episodes the *expert* drives.
- **DAgger** (Ross, Gordon & Bagnell, 2011) then lets the *learner* drive, asks the expert what it
  would have done in the states the learner visits, adds those pairs to the data and refits. It
  covers the states the learner really meets, so small mistakes do not compound.

The shipped checkpoint is retrained by ``python -m sbrlib.course.shipped imitation``.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

from sbrlib.core.episode import reset_policy
from sbrlib.core.progress import finish_early
from sbrlib.core.validation import require_count
from sbrlib.envs.actions import MOTOR_COMMANDS, nearest_action
from sbrlib.envs.sensing import Features
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.policies.networks import Net
from sbrlib.policies.pid import Pid
from sbrlib.worlds.robot import Robot

# Hyperparameters of the shipped imitation network, all in one place.
HIDDEN_SIZE = 32
HIDDEN_LAYERS = 2
LEARNING_RATE = 3e-3
BATCH_SIZE = 256
LABEL_SMOOTHING = 0.05  # share of the target spread evenly over all commands
LOSS_THRESHOLD = 0.6  # stop fitting once an epoch's mean loss is below this (its floor is 0.34)
MAX_EPOCHS = 300
EXPERT_EPISODES = 8  # behaviour-cloning episodes driven by the expert
DAGGER_ITERATIONS = 3  # rounds of learner-driven episodes labelled by the expert
DAGGER_EPISODES = 4  # learner-driven episodes per round


@dataclass
class LabelledStates:
    """A data set for imitation: features float32 (N, 4) of visited states and the index int64
    (N,) of the expert's nearest command in each; ``a + b`` aggregates two sets."""

    features: np.ndarray
    labels: np.ndarray

    def __len__(self) -> int:
        return len(self.labels)

    def __add__(self, other: LabelledStates) -> LabelledStates:
        return LabelledStates(np.concatenate([self.features, other.features]),
                              np.concatenate([self.labels, other.labels]))


def collect(expert, episodes: int, harder: bool = False, seed: int = 0, learner=None,
            actions=MOTOR_COMMANDS) -> LabelledStates:
    """Run seeded episodes and label every visited state with the expert's action index.

    The expert drives, unless a ``learner`` policy is given (DAgger): then the learner drives and
    the expert only labels. Episode ``i`` uses seed ``seed + i``.
    """
    robot, features = Robot(harder), Features()
    rows, labels = [], []
    for i in range(require_count("episodes", episodes)):
        observation = robot.reset(np.random.default_rng(seed + i))
        for policy in (expert, learner, features):
            reset_policy(policy)
        while not robot.done:
            rows.append(features(observation))
            expert_command = expert(observation)
            labels.append(nearest_action(actions, expert_command))
            command = expert_command if learner is None else learner(observation)
            observation, _ = robot.step(command)
    return LabelledStates(np.array(rows, dtype=np.float32), np.array(labels, dtype=np.int64))


def fit(net: torch.nn.Module, data: LabelledStates, lr: float = LEARNING_RATE,
        batch_size: int = BATCH_SIZE, loss_threshold: float = LOSS_THRESHOLD,
        max_epochs: int = MAX_EPOCHS, seed: int = 0, label_smoothing: float = LABEL_SMOOTHING,
        log_path=None, progress: bool = False) -> list[float]:
    """Fit ``net`` to ``data`` with a label-smoothed cross-entropy and Adam; returns the mean loss
    of every epoch (with ``label_smoothing=0`` it is the plain NLL of the expert's commands).

    Stops after the first epoch whose mean loss is below ``loss_threshold`` (or ``max_epochs``).
    With ``log_path`` the losses are also written as CSV (epoch, loss), the homework's log.
    """
    generator = torch.Generator().manual_seed(seed)
    x, y = torch.from_numpy(data.features), torch.from_numpy(data.labels)
    optimizer = torch.optim.Adam(net.parameters(), lr=lr)
    # The net outputs log-probabilities; log_softmax leaves them unchanged, so this is their NLL.
    loss_fn = torch.nn.CrossEntropyLoss(label_smoothing=label_smoothing)
    losses: list[float] = []
    bar = tqdm(total=max_epochs, desc="fitting", disable=not progress)
    for _ in range(max_epochs):
        order = torch.randperm(len(y), generator=generator)
        total = 0.0
        for start in range(0, len(y), batch_size):
            batch = order[start:start + batch_size]
            loss = loss_fn(net(x[batch]), y[batch])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(batch)
        losses.append(total / len(y))
        bar.update()
        bar.set_postfix(loss=f"{losses[-1]:.3f}")
        if losses[-1] < loss_threshold:
            break
    finish_early(bar)
    if log_path is not None:
        _write_loss_log(log_path, losses)
    return losses


def new_net(seed: int = 0) -> Net:
    """An untrained network of the shipped size, seeded."""
    torch.manual_seed(seed)
    return Net(Features.size, len(MOTOR_COMMANDS), HIDDEN_SIZE, HIDDEN_LAYERS)


def behaviour_cloning(expert=None, episodes: int = EXPERT_EPISODES, harder: bool = False,
                      seed: int = 0, progress: bool = False, net=None, **fit_kwargs):
    """Clone ``expert`` (default the course's Pid) from expert-driven episodes.

    ``net`` is the network to train (default :func:`new_net` of ``seed``): any torch module from
    the 4 features to log-probabilities over the 23 commands. Returns (net, data, losses).
    """
    expert = Pid() if expert is None else expert
    data = collect(expert, episodes, harder, seed)
    net = new_net(seed) if net is None else net
    losses = fit(net, data, seed=seed, progress=progress, **fit_kwargs)
    return net, data, losses


def dagger(expert=None, iterations: int = DAGGER_ITERATIONS, episodes: int = DAGGER_EPISODES,
           expert_episodes: int = EXPERT_EPISODES, harder: bool = False, seed: int = 0,
           progress: bool = False, net=None, **fit_kwargs):
    """Behaviour cloning, then ``iterations`` rounds of DAgger; returns (net, data, losses).

    Round ``k`` runs ``episodes`` learner-driven episodes (seeds distinct from the cloning ones),
    labels them with the expert, aggregates everything and refits the same network (``net``, as
    for :func:`behaviour_cloning`).
    """
    expert = Pid() if expert is None else expert
    net, data, losses = behaviour_cloning(expert, expert_episodes, harder, seed, progress, net,
                                          **fit_kwargs)
    for k in tqdm(range(iterations), desc="DAgger rounds", disable=not progress):
        learner = NetworkPolicy(net)
        round_seed = seed + 1000 * (k + 1)
        data = data + collect(expert, episodes, harder, round_seed, learner=learner)
        losses += fit(net, data, seed=round_seed, **fit_kwargs)
    return net, data, losses


def _write_loss_log(path, losses) -> None:
    """Write the losses as CSV (epoch, loss), the homework's log; parent folders are created."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["epoch", "loss"])
        writer.writerows((epoch, f"{loss:.6f}") for epoch, loss in enumerate(losses, 1))
