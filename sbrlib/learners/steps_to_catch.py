"""Steps to catch: how long a policy needs from a start state, learned by regression.

The report's Q4, redone: run a fixed policy from many seeded starts of ``sbrlib/BallChase-v0``,
record each start (the first observation) and the number of steps the policy took to catch the
ball (1000 if it never did), split the rows 80/20, fit a small MLP (the report's: 128 and 64 ReLU
units, mean squared error, Adam) and measure it on the held-out 20% by mean absolute error and
root mean squared error, in steps.

Why it is worth predicting: with +10 for the catch and -0.01 for every other step, a catch after T
steps returns ``10 - 0.01 (T - 1)`` undiscounted, or ``10 gamma^(T-1) - 0.01 (1 - gamma^(T-1)) /
(1 - gamma)`` discounted. So T pins down the return from the start state, and a network that
predicts T from the start is a value function V(s0) of that policy, fitted to Monte Carlo samples
of it (Chapter 1).

The inputs are the robot's x, y, the cosine and sine of its heading (the angle itself jumps from
pi to -pi) and the ball's x, y, each standardised with the training rows' mean and spread.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import gymnasium
import numpy as np
import torch
from torch import nn
from tqdm.auto import tqdm

from sbrlib.core import seeds
from sbrlib.core.episode import run_env_episode
from sbrlib.core.validation import require_count, require_flag, require_number
from sbrlib.policies.networks import seeded_weights
from sbrlib.registration import BALL_CHASE_ID as ENV_ID

SEED = seeds.VALIDATION.start  # start i is env.reset(seed=SEED + i)
ROWS = 5000
TEST_SHARE = 0.2
HIDDEN = (128, 64)  # the report's
LEARNING_RATE = 3e-3
EPOCHS = 150
BATCH = 256
FEATURES = ("robot x", "robot y", "cos heading", "sin heading", "ball x", "ball y")


@dataclass
class Dataset:
    """``starts`` float (N, 7): each episode's first observation; ``steps`` int (N,): steps to
    the catch (the step cap if never); ``caught`` bool (N,); ``seeds`` int (N,)."""

    starts: np.ndarray
    steps: np.ndarray
    caught: np.ndarray
    seeds: np.ndarray


def collect(policy, rows: int = ROWS, seed: int = SEED, moving_ball: bool = False,
            progress: bool = True) -> Dataset:
    """Run ``policy`` from ``rows`` seeded starts (seeds seed, seed+1, ...) and record them."""
    rows = require_count("rows", rows)
    env = gymnasium.make(ENV_ID, moving_ball=require_flag("moving_ball", moving_ball))
    starts, steps, caught = [], [], []
    for i in tqdm(range(rows), desc="episodes", disable=not progress):
        episode = run_env_episode(policy, env, seed + i)
        starts.append(episode.observations[0])
        steps.append(episode.steps)
        caught.append(episode.success)
    return Dataset(np.array(starts, dtype=float), np.array(steps), np.array(caught),
                   np.arange(seed, seed + rows))


def features(starts: np.ndarray) -> np.ndarray:
    """Start observations (N, 7) -> the regression's inputs (N, 6), see :data:`FEATURES`."""
    starts = np.asarray(starts, dtype=float)
    if starts.ndim != 2 or starts.shape[1] != 7:
        raise ValueError(f"expected start observations of shape (N, 7), got {starts.shape}")
    x, y, heading, bx, by = starts[:, :5].T
    return np.column_stack([x, y, np.cos(heading), np.sin(heading), bx, by])


def split(n: int, test_share: float = TEST_SHARE, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A seeded random split of ``range(n)``: (train indices, test indices)."""
    test_share = require_number("test_share", test_share, 0.0, 1.0, include_low=False,
                                include_high=False)
    order = np.random.default_rng(seed).permutation(n)
    cut = n - round(n * test_share)
    return np.sort(order[:cut]), np.sort(order[cut:])


#: The report's Q4 test errors in steps (MAE, RMSE), from its Q1 policy's data.
REPORT_ERRORS = (227.85, 286.1)


class StepsRegressor:
    """An MLP from :func:`features` to steps; ``fit`` standardises inputs and targets with the
    training rows' statistics, ``predict`` returns steps.

    Its hidden layers may differ in width (the report's 128-64) and it has one output, which
    :class:`sbrlib.policies.networks.MLP` (equal widths, at least two outputs) does not offer.
    ``seed`` gives its first weights and its minibatch order, without touching torch's global
    generator.
    """

    def __init__(self, hidden=HIDDEN, seed: int = 0):
        widths = [len(FEATURES), *hidden]
        layers: list[nn.Module] = []
        with seeded_weights(seed):
            for a, b in zip(widths[:-1], widths[1:], strict=True):
                layers += [nn.Linear(a, b), nn.ReLU()]
            self.net = nn.Sequential(*layers, nn.Linear(widths[-1], 1))
        self.seed = seed
        self.losses: list[float] = []

    def fit(self, x: np.ndarray, steps: np.ndarray, epochs: int = EPOCHS, batch: int = BATCH,
            lr: float = LEARNING_RATE, progress: bool = True, loop=None) -> StepsRegressor:
        """Standardise the inputs and the steps with these rows' mean and spread and fit the
        network to them by ``loop`` (default :func:`fit_network`, which shows ``progress``;
        Chapter 6's student writes one of their own with its arguments), seeded by ``seed``;
        ``losses`` records each epoch's mean."""
        epochs, batch = require_count("epochs", epochs), require_count("batch", batch)
        lr = require_number("lr", lr, 0.0, include_low=False)
        x, steps = np.asarray(x, dtype=float), np.asarray(steps, dtype=float)
        if len(x) != len(steps) or len(x) < 2:
            raise ValueError(f"need one target per row and at least 2 rows, got {len(x)} rows "
                             f"and {len(steps)} targets")
        self.x_mean, self.x_std = x.mean(axis=0), x.std(axis=0) + 1e-9
        self.y_mean, self.y_std = steps.mean(), steps.std() + 1e-9
        inputs = torch.from_numpy(((x - self.x_mean) / self.x_std).astype(np.float32))
        targets = torch.from_numpy(((steps - self.y_mean) / self.y_std).astype(np.float32))
        loop = loop or functools.partial(fit_network, progress=progress)
        self.losses = [float(loss) for loss in loop(
            self.net, inputs, targets, epochs, batch, lr, torch.Generator().manual_seed(self.seed))]
        return self

    def predict(self, x: np.ndarray) -> np.ndarray:
        inputs = torch.from_numpy(((np.asarray(x, dtype=float) - self.x_mean) / self.x_std)
                                  .astype(np.float32))
        with torch.no_grad():
            return self.net(inputs)[:, 0].numpy() * self.y_std + self.y_mean


def fit_network(net: nn.Module, inputs: torch.Tensor, targets: torch.Tensor, epochs: int,
                batch: int, lr: float, generator: torch.Generator, *,
                progress: bool = True) -> list[float]:
    """Fit ``net`` (inputs (N, d) -> (N, 1)) to ``targets`` (N,) by the mean squared error with
    one Adam optimizer at ``lr``: every epoch visits the rows in the order
    ``torch.randperm(N, generator=generator)``, in minibatches of ``batch`` rows (the last may be
    smaller), one gradient step each. Returns each epoch's loss, the mean over its rows of the
    squared errors before each step (a minibatch's loss weighted by its rows)."""
    optimizer = torch.optim.Adam(net.parameters(), lr=lr)
    losses = []
    for _ in tqdm(range(epochs), desc="fitting steps to the catch", disable=not progress):
        order = torch.randperm(len(inputs), generator=generator)
        total = 0.0
        for start in range(0, len(order), batch):
            rows = order[start:start + batch]
            loss = ((net(inputs[rows])[:, 0] - targets[rows]) ** 2).mean()
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(rows)
        losses.append(total / len(order))
    return losses


def errors(predicted, actual) -> tuple[float, float]:
    """(mean absolute error, root mean squared error), in the targets' units."""
    difference = np.asarray(predicted, dtype=float) - np.asarray(actual, dtype=float)
    return float(np.mean(np.abs(difference))), float(math.sqrt(np.mean(difference ** 2)))
