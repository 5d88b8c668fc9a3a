"""Imitation learning of the PID expert: behaviour cloning and DAgger.

Both learn a classifier: for each visited state, the features of
:class:`~sbrlib.envs.sensing.Features` and the index of the discrete motor command nearest the
expert's (:func:`~sbrlib.envs.actions.nearest_action`). The network is fitted with a cross-entropy
loss and Adam until the epoch's mean loss falls below a threshold. The loss uses **label
smoothing**: the target puts ``1 - label_smoothing`` (a field of :class:`Config`) on the expert's
command and spreads ``label_smoothing`` evenly over all 23, so the network never becomes certain of
a command. That matters for Chapter 5: the REINFORCE gradient of log pi(a | s) with respect to the
chosen command's score is 1 - pi(a | s), and a command of probability ~0 is never tried. The
smoothed loss cannot fall below the target's entropy (0.34 for 0.05 over 23 commands).

- **Behaviour cloning** collects states from episodes the *expert* drives.
- **DAgger** (Ross, Gordon & Bagnell, 2011) then lets the *learner* drive, asks the expert what it
  would have done in the states the learner visits, adds those pairs to the data and refits. It
  covers the states the learner really meets, so small mistakes do not compound.

``train(make_env, config)`` is the learner: behaviour cloning on the expert's episodes, then
DAgger's rounds (:func:`dagger_round`), none with ``dagger_iterations=0``. Every hyperparameter is
a field of :class:`Config`, whose defaults are the shipped network's (its recipe is in
:mod:`sbrlib.course.maintainer.registry`). The episodes are played on envs from ``make_env()``, the
robot's gymnasium env with its sensor readings observed (``sbrlib/SelfBalancingRobot-v0``), so
the expert and the learner see what they see when they are evaluated.
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

from sbrlib.core import seeds
from sbrlib.core.episode import reset_policy, success
from sbrlib.core.progress import finish_early
from sbrlib.core.validation import require_count, require_flag, require_instance, require_number
from sbrlib.envs.actions import MOTOR_COMMANDS, nearest_action
from sbrlib.envs.sensing import Features
from sbrlib.learners.log import TrainingLog as BaseLog
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.policies.networks import Net
from sbrlib.policies.pid import Pid


@dataclass(frozen=True)
class Config:
    """Every hyperparameter of one imitation run (defaults: the shipped network's).

    Raises:
        ValueError: a setting outside its range (the message names it).
    """

    seed: int = seeds.IMITATION.start  # cloning episode i: seed + i; round k's: seed + 1000 k + i
    init_seed: int = 0  # a new network's first weights
    hidden_size: int = 32  # a new network's width ...
    hidden_layers: int = 2  # ... and hidden layers
    lr: float = 3e-3  # Adam
    batch_size: int = 256
    label_smoothing: float = 0.05  # share of the target spread evenly over all commands
    loss_threshold: float = 0.6  # stop fitting once an epoch's mean loss is below this
    max_epochs: int = 300
    expert_episodes: int = 8  # behaviour-cloning episodes driven by the expert
    dagger_iterations: int = 3  # rounds of learner-driven episodes labelled by the expert
    dagger_episodes: int = 4  # learner-driven episodes per round

    def __post_init__(self):
        for name in ("seed", "init_seed", "dagger_iterations"):
            require_count(name, getattr(self, name), least=0)
        for name in ("hidden_size", "hidden_layers", "batch_size", "max_epochs",
                     "expert_episodes", "dagger_episodes"):
            require_count(name, getattr(self, name))
        require_number("lr", self.lr, 0.0, include_low=False)
        require_number("label_smoothing", self.label_smoothing, 0.0, 1.0, include_high=False)
        require_number("loss_threshold", self.loss_threshold, 0.0)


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


@dataclass
class TrainingLog(BaseLog):
    """What :func:`train` did: every episode it played (the expert's, then the learner's; see
    :class:`sbrlib.learners.log.TrainingLog`), the mean loss of every epoch of every fit, and the
    aggregated data set."""

    losses: list[float] | None = None
    data: LabelledStates | None = None


def collect(expert, env, episodes: int, seed: int = 0, learner=None, actions=MOTOR_COMMANDS,
            log: BaseLog | None = None) -> LabelledStates:
    """Run seeded episodes on ``env`` and label every visited state with the expert's action
    index.

    ``env`` is the robot's gymnasium env with the sensor readings observed
    (``sbrlib/SelfBalancingRobot-v0``); both policies map its observation to a motor command.
    The expert drives, unless a ``learner`` policy is given (DAgger): then the learner drives and
    the expert only labels. Episode ``i`` uses seed ``seed + i``; each is recorded in ``log`` if
    one is given.
    """
    features = Features()
    rows, labels = [], []
    for i in range(require_count("episodes", episodes)):
        observation, _ = env.reset(seed=seed + i)
        for policy in (expert, learner, features):
            reset_policy(policy)
        total, steps, terminated, truncated, info = 0.0, 0, False, False, {}
        while not (terminated or truncated):
            rows.append(features(observation))
            expert_command = expert(observation)
            labels.append(nearest_action(actions, expert_command))
            command = expert_command if learner is None else learner(observation)
            observation, reward, terminated, truncated, info = env.step(command)
            total += float(reward)
            steps += 1
        if log is not None:
            log.record(total, steps, success(terminated, truncated, info))
    return LabelledStates(np.array(rows, dtype=np.float32), np.array(labels, dtype=np.int64))


def loss_floor(label_smoothing: float, actions: int = len(MOTOR_COMMANDS)) -> float:
    """The least value the label-smoothed loss can take over ``actions`` commands: the entropy
    of the smoothed target (0 without smoothing)."""
    target = np.full(actions, label_smoothing / actions)
    target[0] += 1 - label_smoothing
    target = target[target > 0]
    return float(-np.sum(target * np.log(target)))


def fit(net: torch.nn.Module, data: LabelledStates, config: Config = Config(), *, seed: int = 0,
        log_path=None, progress: bool = False) -> list[float]:
    """Fit ``net`` to ``data`` with a label-smoothed cross-entropy and Adam (``config``'s
    ``lr``, ``batch_size``, ``label_smoothing``); returns the mean loss of every epoch (with
    ``label_smoothing=0`` it is the plain NLL of the expert's commands).

    Stops after the first epoch whose mean loss is below ``config.loss_threshold`` (or after
    ``config.max_epochs``). ``seed`` orders the minibatches. With ``log_path`` the losses are
    also written as CSV (epoch, loss), the homework's log.

    Raises:
        TypeError: a config that is not a :class:`Config`, or data that are not
            :class:`LabelledStates`.
        ValueError: a seed that is not an integer >= 0, or no data.
    """
    require_instance("config", config, Config)
    require_instance("data", data, LabelledStates)
    if len(data) == 0:
        raise ValueError("no labelled states to fit")
    generator = torch.Generator().manual_seed(require_count("seed", seed, least=0))
    x, y = torch.from_numpy(data.features), torch.from_numpy(data.labels)
    optimizer = torch.optim.Adam(net.parameters(), lr=config.lr)
    # The net outputs log-probabilities; log_softmax leaves them unchanged, so this is their NLL.
    loss_fn = torch.nn.CrossEntropyLoss(label_smoothing=config.label_smoothing)
    losses: list[float] = []
    bar = tqdm(total=config.max_epochs, desc="fitting", disable=not progress)
    for _ in range(config.max_epochs):
        order = torch.randperm(len(y), generator=generator)
        total = 0.0
        for start in range(0, len(y), config.batch_size):
            batch = order[start:start + config.batch_size]
            loss = loss_fn(net(x[batch]), y[batch])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(batch)
        losses.append(total / len(y))
        bar.update()
        bar.set_postfix(loss=f"{losses[-1]:.3f}")
        if losses[-1] < config.loss_threshold:
            break
    finish_early(bar)
    if log_path is not None:
        _write_loss_log(log_path, losses)
    return losses


def train(make_env, config: Config = Config(), *, expert=None, net: torch.nn.Module | None = None,
          progress: bool = False) -> tuple[NetworkPolicy, TrainingLog]:
    """Behaviour cloning of ``expert`` (default the course's :class:`~sbrlib.policies.pid.Pid`),
    then ``config.dagger_iterations`` rounds of DAgger, on an env from ``make_env()``; returns
    (the network's greedy :class:`~sbrlib.policies.network_policies.NetworkPolicy`, log).

    ``net`` is the network to train (in place): any torch module from the 4 features to
    log-probabilities over the 23 commands; without one a new ``Net(4, 23, config.hidden_size,
    config.hidden_layers, seed=config.init_seed)``. Round ``k`` (from 1) runs
    ``dagger_episodes`` learner-driven episodes from seed ``seed + 1000 k``, labels them with
    the expert, aggregates everything and refits the same network (minibatch order seeded the
    same way).

    Raises:
        TypeError: a config that is not a :class:`Config`.
        ValueError: a network that does not take the 4 features to one score per command
            (before any training).
    """
    require_instance("config", config, Config)
    progress = require_flag("progress", progress)
    if net is not None:
        NetworkPolicy(net)  # refuses a network of the wrong sizes, with its reason
    start = time.perf_counter()
    expert = Pid() if expert is None else expert
    env = make_env()
    if net is None:
        net = Net(Features.size, len(MOTOR_COMMANDS), config.hidden_size, config.hidden_layers,
                  seed=config.init_seed)
    log = TrainingLog(losses=[])
    data = collect(expert, env, config.expert_episodes, config.seed, log=log)
    log.losses += fit(net, data, config, seed=config.seed, progress=progress)
    for k in tqdm(range(1, config.dagger_iterations + 1), desc="DAgger rounds",
                  disable=not progress):
        data = dagger_round(net, data, env, config, k, expert=expert, log=log)
    env.close()
    log.data = data
    log.seconds = time.perf_counter() - start
    return NetworkPolicy(net), log


def dagger_round(net: torch.nn.Module, data: LabelledStates, env, config: Config, k: int, *,
                 expert=None, log: TrainingLog | None = None) -> LabelledStates:
    """DAgger's round ``k`` (from 1): ``net``'s greedy policy drives ``config.dagger_episodes``
    episodes on ``env`` from seed ``config.seed + 1000 k``, the ``expert`` (default the course's
    Pid) labels every state, the new states join ``data``, and ``net`` is refitted on all of
    them (minibatch order seeded the same way); returns the aggregated data. With a ``log``,
    its episodes are recorded and the fit's losses appended to ``log.losses``.

    Raises:
        ValueError: ``k`` is not an integer >= 1.
    """
    round_seed = config.seed + 1000 * require_count("k", k)
    expert = Pid() if expert is None else expert
    data = data + collect(expert, env, config.dagger_episodes, round_seed,
                          learner=NetworkPolicy(net), log=log)
    losses = fit(net, data, config, seed=round_seed)
    if log is not None:
        log.losses = (log.losses or []) + losses
    return data


def _write_loss_log(path, losses) -> None:
    """Write the losses as CSV (epoch, loss), the homework's log; parent folders are created."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["epoch", "loss"])
        writer.writerows((epoch, f"{loss:.6f}") for epoch, loss in enumerate(losses, 1))
