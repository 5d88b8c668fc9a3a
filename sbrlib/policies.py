"""Network policies for the robot: from its observation to one of the discrete motor commands.

The network sees :class:`sbrlib.sensing.Features` of the observation (the memory of the rate and
the integral lives there), scores every command of ``actions`` and the policy takes the most
probable one (greedy) or samples one. The shipped networks are loaded by
:func:`sbrlib.shipped.load_policy`.
"""

from __future__ import annotations

import numpy as np
import torch

from sbrlib.actions import MOTOR_COMMANDS
from sbrlib.networks import Net
from sbrlib.sensing import Features
from sbrlib.validation import require_flag


class NetworkPolicy:
    """A robot policy from a :class:`~sbrlib.networks.Net` over the discrete ``actions``.

    ``policy(observation) -> motor command``; ``reset()`` before each episode. With ``greedy`` the
    most probable command is taken, otherwise one is sampled from the network's probabilities
    with ``generator``. ``policy.last_index`` holds the index it chose last.

    Raises:
        ValueError: the network does not take the 4 features or does not score one output per
            action.
    """

    def __init__(self, net: Net, actions=MOTOR_COMMANDS, greedy: bool = True,
                 generator: torch.Generator | None = None):
        self.net = net
        self.actions = np.asarray(actions, dtype=float)
        if net.in_size != Features.size:
            raise ValueError(f"the network takes {net.in_size} inputs, the robot's policy gives "
                             f"it the {Features.size} features")
        if net.out_size != len(self.actions):
            raise ValueError(f"the network scores {net.out_size} actions but "
                             f"{len(self.actions)} were given")
        self.greedy = require_flag("greedy", greedy)
        self.generator = generator
        self.features = Features()
        self.last_index: int | None = None

    def reset(self) -> None:
        """Forget the episode so far (the features' memory)."""
        self.features.reset()

    def __call__(self, observation) -> float:
        inputs = torch.from_numpy(self.features(observation))
        with torch.no_grad():
            log_probabilities = self.net(inputs)
            if self.greedy:
                index = int(torch.argmax(log_probabilities))
            else:
                index = int(torch.multinomial(log_probabilities.exp(), 1,
                                              generator=self.generator))
        self.last_index = index
        return float(self.actions[index])


def chosen_probabilities(net: Net, episodes, last: int | None = None) -> np.ndarray:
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
