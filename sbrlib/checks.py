"""Exercise checkers: each prints a short success line or raises AssertionError with a hint."""

from __future__ import annotations

import numpy as np

from sbrlib.gridworld import GridWorld
from sbrlib.returns import discounted_returns


def _close(actual, expected, tol: float = 1e-6) -> bool:
    actual = np.asarray(actual, dtype=float)
    return actual.shape == np.shape(expected) and np.allclose(actual, expected, atol=tol)


# --- Chapter 1: discounted rewards -----------------------------------------------------------
def check_run_rewards(run_rewards) -> None:
    """Check ``run_rewards(states, maze)`` on the homework run and on a second, unseen run."""
    maze = GridWorld.homework_maze()
    for actions in ([1, 1, 2, 3, 3, 2, 3, 2, 2, 1], [2, 1, 2, 2, 3, 4, 1, 2, 1, 2]):
        run = maze.rollout(actions)
        got = run_rewards(run.states, maze)
        assert got is not None, "run_rewards returned None: did you forget `return`?"
        assert len(got) == len(run.states) - 1, (
            f"there is one reward per step: {len(run.states)} states give "
            f"{len(run.states) - 1} rewards, you returned {len(got)}")
        assert _close(got, run.rewards), (
            f"for states {run.states} expected rewards {run.rewards}, got {list(got)}. "
            "Hint: r_t is paid for the step from s_t to s_(t+1): -1, or 0 when s_(t+1) "
            "is the goal.")
    print("✓ run_rewards: one reward per step, 0 only for the step that reaches the goal.")


def check_run_returns(run_returns) -> None:
    """Check ``run_returns(rewards, gamma)`` against sbrlib.discounted_returns."""
    cases = [([-1.0] * 9 + [0.0], 0.9), ([1.0, 2.0, 3.0], 0.5), ([-1.0, 0.0, 5.0, -2.0], 1.0),
             ([4.0, -1.0], 0.0)]
    for rewards, gamma in cases:
        got = run_returns(rewards, gamma)
        assert got is not None, "run_returns returned None: did you forget `return`?"
        expected = discounted_returns(rewards, gamma)
        assert _close(got, expected), (
            f"rewards {rewards} with gamma = {gamma}: expected {np.round(expected, 4).tolist()}, "
            f"got {np.round(np.asarray(got, dtype=float), 4).tolist()}. "
            "Hint: work backwards, g_(T-1) = r_(T-1) and g_t = r_t + gamma * g_(t+1).")
    print("✓ run_returns agrees with sbrlib.discounted_returns on 4 episodes.")
