"""Discounted returns: the quantity every chapter of the course optimises."""

from __future__ import annotations

import numbers

import numpy as np

from sbrlib.core.validation import require_discount


def discounted_returns(rewards, gamma: float) -> np.ndarray:
    """Return g_t = sum_k gamma**k * r_{t+k} for every step t of one episode.

    Args:
        rewards: the rewards r_0 .. r_{T-1} of one episode, a 1-D list, numpy array or torch
            tensor of real numbers, shape (T,).
        gamma: the discount factor, a real number in [0, 1].

    Returns:
        A float numpy array of shape (T,), computed in one backward pass g_t = r_t + gamma g_{t+1}.

    Raises:
        ValueError: gamma is not a number in [0, 1]; rewards are not 1-D, hold something that is
            not a real number (None, a string, a bool) or a NaN or infinite reward.
    """
    gamma = require_discount(gamma)
    rewards = _reward_array(rewards)
    returns = np.empty_like(rewards)
    future = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        future = rewards[t] + gamma * future
        returns[t] = future
    return returns


def _reward_array(rewards) -> np.ndarray:
    """The rewards as a 1-D float array, refusing anything that is not a finite real number."""
    if hasattr(rewards, "detach"):  # a torch tensor, possibly on a graph
        rewards = rewards.detach().cpu().numpy()
    if not (isinstance(rewards, np.ndarray) and rewards.dtype.kind in "iuf"):
        items = np.asarray(rewards, dtype=object)
        for index, value in enumerate(items.ravel().tolist() if items.ndim else [items.item()]):
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"rewards must be real numbers; reward {index} is {value!r} "
                                 f"({type(value).__name__})")
    values = np.asarray(rewards, dtype=float)
    if values.ndim != 1:
        raise ValueError(f"rewards must be a 1-D sequence, got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ValueError(f"rewards must be finite; reward {bad} is {values[bad]}")
    return values
