"""The discrete action set: the motor commands a network policy chooses from.

A network cannot output "any float"; it scores a fixed list of motor commands and picks one. The
list must cover the range the expert uses and be fine where the expert spends most of its time:
the expert's commands span about three decades (Chapter 4 measures them), so the set is spaced
geometrically: 0, and 11 magnitudes from 0.1 to 70 motor units (each (70 / 0.1)^(1/10) = 1.93
times the last) with both signs, 23 commands in all, sorted.
"""

from __future__ import annotations

import numpy as np

from sbrlib.core.validation import require_number

#: 23 motor commands (motor units): 0 and +-geomspace(0.1, 70, 11), sorted.
_MAGNITUDES = np.geomspace(0.1, 70.0, 11)
MOTOR_COMMANDS = np.concatenate([-_MAGNITUDES[::-1], [0.0], _MAGNITUDES])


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
    desired = require_number("desired_action", desired_action)
    return int(np.argmin(np.abs(actions - desired)))
