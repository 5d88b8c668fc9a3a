"""The discrete action set: the motor commands a network policy chooses from.

A network cannot output "any float"; it scores a fixed list of motor commands and picks one. The
list must cover the range the expert uses and be fine where the expert spends most of its time.
Chapter 4 shows the histogram of the PID expert's commands that this set is chosen from: the expert
mostly makes small corrections near 0 and only now and then pushes hard, so the commands are spaced
finely around 0 and coarsely towards the limits of [-70, 70].
"""

from __future__ import annotations

import math

import numpy as np

#: 21 motor commands (motor units), symmetric, fine near 0 and coarse near the +-70 limits.
MOTOR_COMMANDS = np.array([-70.0, -50.0, -35.0, -25.0, -18.0, -12.0, -8.0, -5.0, -3.0, -1.5, 0.0,
                           1.5, 3.0, 5.0, 8.0, 12.0, 18.0, 25.0, 35.0, 50.0, 70.0])


def nearest_action(actions, desired_action: float) -> int:
    """The index of the command in ``actions`` closest to ``desired_action`` (first on ties).

    Args:
        actions: the discrete motor commands, a non-empty 1-D sequence of shape (n,).
        desired_action: the command wanted, e.g. the expert's, in motor units.

    Raises:
        ValueError: ``actions`` is empty, or ``desired_action`` is not a finite number.
    """
    actions = np.asarray(actions, dtype=float)
    if actions.ndim != 1 or actions.size == 0:
        raise ValueError(f"actions must be a non-empty 1-D list of commands, got shape "
                         f"{actions.shape}")
    desired = float(desired_action)
    if not math.isfinite(desired):
        raise ValueError(f"desired_action must be a finite number, got {desired_action!r}")
    return int(np.argmin(np.abs(actions - desired)))
