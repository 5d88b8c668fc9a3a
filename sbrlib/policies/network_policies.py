"""Network policies for the robot: from its observation to one of the discrete motor commands.

The network sees :class:`sbrlib.envs.sensing.Features` of the observation (the memory of the rate
and the integral lives there), scores every command of ``actions`` and the policy takes the most
probable one (greedy) or samples one. On a gymnasium env whose observation (or a view of it) is what
the network reads (Chapter 6's ball chase, CartPole-v1, the discrete robot env's features),
:class:`GreedyPolicy` takes the index of the action the network scores highest. The shipped networks
are loaded by :func:`sbrlib.course.maintainer.shipped.load_policy`.

A policy chooses alike alone and side by side: torch's CPU matrix kernels round a batch of a few
rows differently from a larger one (on the course's machines, below 16 rows; a batch of one
differs most often), which can turn a near tie between two actions, so every forward pass a
policy acts on is computed on at least :data:`BLOCK_ROWS` rows (:func:`scores`).
"""

from __future__ import annotations

import numpy as np
import torch
from torch.nn import functional

from sbrlib.core.validation import require_finite, require_flag
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.sensing import BatchFeatures, Features

#: The fewest rows a policy's forward pass is computed on (:func:`scores`).
BLOCK_ROWS = 16


def scores(net: torch.nn.Module, inputs: torch.Tensor) -> torch.Tensor:
    """``net(inputs)`` for inputs (k, in_size), computed on at least :data:`BLOCK_ROWS` rows
    (padded with zeros), so that each row's outputs are the same numbers whatever k is; no
    gradient."""
    with torch.no_grad():
        k = len(inputs)
        if k >= BLOCK_ROWS:
            return net(inputs)
        return net(functional.pad(inputs, (0, 0, 0, BLOCK_ROWS - k)))[:k]


class NetworkPolicy:
    """A robot policy from a network over the discrete ``actions``.

    The network is a :class:`~sbrlib.policies.networks.Net` or any torch module with the same
    contract: features (batch, 4) or (4,) -> log-probabilities (batch, n) or (n,), one per action
    (the student's own network of Chapter 4 qualifies). ``policy(observation) -> motor command``;
    ``reset()`` before each episode. With ``greedy`` the most probable command is taken, otherwise
    one is sampled from the network's probabilities with ``generator``. ``policy.last_index`` holds
    the index it chose last. :meth:`batch` plays many episodes side by side.

    Raises:
        ValueError: the network does not take the 4 features or does not score one output per
            action (found by one call on a batch of zeros).
    """

    def __init__(self, net: torch.nn.Module, actions=MOTOR_COMMANDS, greedy: bool = True,
                 generator: torch.Generator | None = None):
        self.net = net
        self.actions = np.asarray(actions, dtype=float)
        in_size = getattr(net, "in_size", Features.size)
        if in_size != Features.size:
            raise ValueError(f"the network takes {in_size} inputs, the robot's policy gives "
                             f"it the {Features.size} features")
        with torch.no_grad():
            try:
                outputs = net(torch.zeros(1, Features.size))
            except RuntimeError as error:
                raise ValueError(f"the network cannot take the {Features.size} features: "
                                 f"{error}") from None
        if tuple(outputs.shape) != (1, len(self.actions)):
            raise ValueError(f"the network scores {outputs.shape[-1]} actions but "
                             f"{len(self.actions)} were given")
        self.greedy = require_flag("greedy", greedy)
        self.generator = generator
        self.features = Features()
        self.side_by_side: BatchFeatures | None = None  # the memory of batch()'s episodes
        self.last_index: int | None = None

    def reset(self) -> None:
        """Forget the episode so far (the features' memory), or, for :meth:`batch`, the
        episodes played side by side so far."""
        self.features.reset()
        self.side_by_side = None

    def save(self, path) -> None:
        """Write the network's checkpoint to ``path`` (``net.save``)."""
        self.net.save(path)

    def __call__(self, observation) -> float:
        log_probabilities = scores(self.net, torch.from_numpy(self.features(observation)[None]))
        self.last_index = index = self._choose(log_probabilities)[0]
        return float(self.actions[index])

    def batch(self, observations, episodes=None) -> list[float]:
        """The motor commands for episodes played side by side, one forward pass for all: the
        observations (k, 3) of the episodes running and their indices ``episodes`` (k distinct
        ints; default 0 .. k-1), as :func:`sbrlib.core.episode.run_episodes` gives them. Each
        episode has its own features' memory (:class:`~sbrlib.envs.sensing.BatchFeatures`, row
        for row what the one-episode features compute), from the first call with its index
        after :meth:`reset`. A sampling policy draws for the rows in order.
        """
        if episodes is None:
            episodes = np.arange(len(observations))
        if self.side_by_side is None:
            self.side_by_side = BatchFeatures()
        inputs = torch.from_numpy(self.side_by_side(observations, episodes))
        return self.actions[self._choose(scores(self.net, inputs))].tolist()

    def _choose(self, log_probabilities: torch.Tensor) -> list[int]:
        """The index of each row's command: the most probable, or one drawn."""
        if self.greedy:
            return log_probabilities.argmax(dim=1).tolist()
        return torch.multinomial(log_probabilities.exp(), 1,
                                 generator=self.generator)[:, 0].tolist()


def chosen_probabilities(net: torch.nn.Module, episodes, last: int | None = None) -> np.ndarray:
    """pi(chosen command | s) of a greedy policy of ``net`` at every step of recorded robot
    ``episodes`` (or only at each episode's ``last`` steps): float array (N,).

    The features are recomputed from each episode's observations, so they are exactly what the
    policy saw; a greedy policy chooses the most probable command.
    """
    rows = []
    for episode in episodes:
        features = Features()
        seen = [features(observation) for observation in episode.observations[:-1]]
        rows += seen[-last:] if last else seen
    with torch.no_grad():
        probabilities = net(torch.from_numpy(np.array(rows))).exp()
    return probabilities.max(dim=1).values.numpy()


class GreedyPolicy:
    """``policy(observation) -> action index``: the action a network scores highest, on a
    gymnasium env with ``Discrete`` actions. For a :class:`~sbrlib.policies.networks.QNet` that is
    argmax_a Q(s, a), for a :class:`~sbrlib.policies.networks.Net` its most probable action. It
    has no memory; :meth:`batch` chooses for many observations at once, with one forward pass
    (:func:`sbrlib.core.episode.run_episodes` plays episodes side by side with it).

    The network scores ``view(observation)``, a float vector of ``net.in_size`` numbers;
    ``view`` (default: the observation itself) lets a network trained on one observation drive an
    env that reports another, e.g. :func:`sbrlib.worlds.omni.relative_view` from the ball chase's
    default observation.

    Raises:
        ValueError: (when called) a viewed observation that is not ``net.in_size`` finite
            numbers (a NaN has no greatest score).
    """

    def __init__(self, net: torch.nn.Module, view=None):
        self.net = net
        self.view = view
        self.in_size = net.in_size

    def __call__(self, observation) -> int:
        seen = observation if self.view is None else self.view(observation)
        inputs = _inputs(seen)
        if inputs.shape != (self.in_size,):
            raise ValueError(f"this policy reads observations of {self.in_size} numbers, got "
                             f"shape {tuple(inputs.shape)}")
        return int(scores(self.net, inputs[None]).argmax())

    def batch(self, observations, episodes=None) -> list[int]:
        """The action indices for observations stacked into an array (k, ...), one forward pass
        for all k; the same choices as k calls. ``episodes`` (which episodes they come from, as
        :func:`sbrlib.core.episode.run_episodes` passes them) is not needed: no memory."""
        seen = observations if self.view is None else [self.view(o) for o in observations]
        inputs = _inputs(seen)
        if inputs.ndim != 2 or inputs.shape[1] != self.in_size:
            raise ValueError(f"this policy reads observations of {self.in_size} numbers, got a "
                             f"batch of shape {tuple(inputs.shape)}")
        return scores(self.net, inputs).argmax(dim=1).tolist()

    def save(self, path) -> None:
        """Write the network's checkpoint to ``path`` (``net.save``)."""
        self.net.save(path)


def _inputs(observations) -> torch.Tensor:
    """Observations as a float32 tensor of finite numbers, for a network to score.

    Raises:
        ValueError: something that is not real numbers, a NaN or infinite one, or one too large
            for float32.
    """
    if type(observations) is not np.ndarray or observations.dtype.kind != "f":
        observations = require_finite("the observation", observations)  # (an env's are floats)
    with np.errstate(over="ignore"):  # (an overflow is refused below)
        inputs = torch.from_numpy(observations.astype(np.float32, copy=False))
    if not bool(torch.isfinite(inputs).all()):
        raise ValueError("the observation is too large for the network's float32 inputs")
    return inputs
