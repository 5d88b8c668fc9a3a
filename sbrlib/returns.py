"""Discounted returns: the quantity every chapter of the course optimises."""

from __future__ import annotations

import numpy as np


def discounted_returns(rewards, gamma: float) -> np.ndarray:
    """Return g_t = sum_k gamma**k * r_{t+k} for every step t of one episode.

    Args:
        rewards: the rewards r_0 .. r_{T-1} of one episode, a 1-D list, numpy array or torch
            tensor, shape (T,).
        gamma: the discount factor, in [0, 1].

    Returns:
        A float numpy array of shape (T,), computed in one backward pass g_t = r_t + gamma g_{t+1}.

    Raises:
        ValueError: gamma outside [0, 1], rewards not 1-D, or a reward that is NaN or infinite.
    """
    gamma = float(gamma)
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must lie in [0, 1], got {gamma}")
    if hasattr(rewards, "detach"):  # a torch tensor, possibly on a graph
        rewards = rewards.detach().cpu().numpy()
    rewards = np.asarray(rewards, dtype=float)
    if rewards.ndim != 1:
        raise ValueError(f"rewards must be a 1-D sequence, got shape {rewards.shape}")
    if not np.all(np.isfinite(rewards)):
        raise ValueError("rewards must be finite; found NaN or infinity")

    returns = np.empty_like(rewards)
    future = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        future = rewards[t] + gamma * future
        returns[t] = future
    return returns
