"""Network policies: from the robot's observation to a motor command, and the shipped checkpoints.

The observation ``(left_sensor cm, right_sensor cm, motor_encoder deg)`` holds no velocities, so a
policy needs memory. :class:`Features` keeps it, the same way the PID expert does: the tilt error
``e = left_sensor - right_sensor`` (cm), its running integral (cm s), its rate (cm/s, from
:class:`~sbrlib.pid.SpeedMemory`) and the encoder (deg), each divided by its size while the robot
recovers from a 5 degree start tilt (:data:`FEATURE_SCALES`), so that they stay within about +-1.
Once the robot is balanced they are small (a few hundredths).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from sbrlib.actions import MOTOR_COMMANDS
from sbrlib.networks import Net
from sbrlib.pid import SpeedMemory, check_observation
from sbrlib.robot import PARAMS

MODELS = Path(__file__).parent / "models"
CHECKPOINTS = {"imitation": MODELS / "imitation.pt", "improved": MODELS / "improved.pt"}

#: Typical sizes of (error cm, integral cm s, rate cm/s, encoder deg); features are divided by them.
FEATURE_SCALES = np.array([3.0, 0.5, 30.0, 1000.0])
FEATURE_NAMES = ("tilt error", "its integral", "its rate", "encoder")


class Features:
    """Observation -> network input, float32 array (4,); ``reset()`` before each episode."""

    size = len(FEATURE_SCALES)

    def __init__(self, dt: float = PARAMS.control_dt):
        self.speed = SpeedMemory(dt)
        self.integral = 0.0

    def reset(self) -> None:
        self.speed.reset()
        self.integral = 0.0

    def __call__(self, observation) -> np.ndarray:
        left, right, encoder = check_observation(observation)
        error = left - right
        self.integral += error * self.speed.dt
        raw = np.array([error, self.integral, self.speed(error), encoder])
        return (raw / FEATURE_SCALES).astype(np.float32)


def log_policy(agent: Net, features: torch.Tensor, temperature: float = 1.0) -> torch.Tensor:
    """log pi(. | s): softmax(log p_net / temperature), shape (..., actions)."""
    return torch.log_softmax(agent(features) / temperature, dim=-1)


class NetworkPolicy:
    """A robot policy from a :class:`~sbrlib.networks.Net` over the discrete ``actions``.

    ``policy(observation) -> motor command``; ``reset()`` before each episode. With ``greedy`` the
    most probable command is taken, otherwise one is sampled from the network's probabilities.
    ``policy.last_index`` holds the index it chose last.
    """

    def __init__(self, net: Net, actions=MOTOR_COMMANDS, greedy: bool = True,
                 generator: torch.Generator | None = None):
        self.net = net
        self.actions = np.asarray(actions, dtype=float)
        if net.layers[-2].out_features != len(self.actions):
            raise ValueError(f"the network scores {net.layers[-2].out_features} actions but "
                             f"{len(self.actions)} were given")
        self.greedy = greedy
        self.generator = generator
        self.features = Features()
        self.last_index: int | None = None

    def reset(self) -> None:
        self.features.reset()

    def __call__(self, observation) -> float:
        x = torch.from_numpy(self.features(observation))
        with torch.no_grad():
            if self.greedy:
                index = int(torch.argmax(self.net(x)))
            else:
                probs = self.net(x).exp()
                index = int(torch.multinomial(probs, 1, generator=self.generator))
        self.last_index = index
        return float(self.actions[index])


def load_policy(name: str, greedy: bool = True) -> NetworkPolicy:
    """A policy from a shipped checkpoint: ``"imitation"`` (Chapter 4) or ``"improved"`` (5)."""
    if name not in CHECKPOINTS:
        raise ValueError(f"unknown policy {name!r}; choose one of {sorted(CHECKPOINTS)}")
    return NetworkPolicy(Net.from_checkpoint(CHECKPOINTS[name]), greedy=greedy)
