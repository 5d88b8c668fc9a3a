"""sbrlib: the small library behind the course *Learning to Balance*.

Every chapter notebook imports it; it holds the reference implementation of what the chapters build.
"""

from sbrlib.gridworld import GridWorld, Trajectory
from sbrlib.returns import discounted_returns

__all__ = ["GridWorld", "Trajectory", "discounted_returns"]
