"""Chapter 7's exercises: the lecture's action values of a CartPole episode, and DQN's TD
target."""

from __future__ import annotations

import numpy as np

from sbrlib.course.student.checks.compare import (
    call_returns,
    expect_returns,
    hidden_returns,
    judge_returns,
    preview,
)
from sbrlib.course.student.checks.exercise import declare

CHAPTER = "07_deep_rl_cartpole"

declare(
    name="action_values", chapter=CHAPTER,
    call=call_returns, expect=expect_returns, judge=judge_returns("action_values", "V"),
    shown=[{"rewards": [1.0] * 12, "gamma": 0.9}, {"rewards": [1.0] * 500, "gamma": 0.99},
           {"rewards": [1.0, 0.0, 2.0], "gamma": 0.5}, {"rewards": [1.0], "gamma": 0.9},
           {"rewards": [3.0, -1.0, 1.0], "gamma": 1.0}, {"rewards": [1.0, 1.0], "gamma": 0.0}],
    hidden=lambda rng: hidden_returns(rng, longest=500, rewards=(1.0, 0.0, 2.0)),
    references=("discounted_returns",),
    passed=("action_values agrees with sbrlib.discounted_returns on {cases} episodes: the "
            "lecture's action values are Chapter 1's discounted returns."))


def call_td_target(td_target, case):
    """``td_target(rewards, next_q_values, terminated, gamma)`` on the case's batch, as float32
    torch tensors of shapes (B,), (B, actions), (B,)."""
    import torch

    return td_target(*(torch.tensor(case[key], dtype=torch.float32)
                       for key in ("rewards", "next_q", "terminated")), case["gamma"])


def expect_td_target(case):
    from sbrlib.learners.dqn import td_target

    return call_td_target(td_target, case)


def judge_td_target(got, expected, case) -> str | None:
    rewards, next_q, terminated, gamma = (np.asarray(case[key], dtype=np.float32)
                                          for key in ("rewards", "next_q", "terminated", "gamma"))
    if got is None:
        return "td_target returned None: did you forget `return`?"
    got, want = np.asarray(got, dtype=np.float32), np.asarray(expected, dtype=np.float32)
    if got.shape != want.shape:
        return (f"for a batch of {len(rewards)} expected one target per transition, shape "
                f"{want.shape}, got {got.shape}. Hint: max over the actions is "
                "next_q_values.max(dim=1).values")
    if np.allclose(got, want, atol=1e-5):
        return None
    best = next_q.max(axis=1)
    hint = "Hint: y = r + gamma * (1 - terminated) * max over a' of Q_target(s', a')."
    if np.allclose(got, rewards + gamma * best, atol=1e-5):
        hint = ("A terminal next state has no future: multiply the bootstrap term by "
                "(1 - terminated).")
    elif np.allclose(got, rewards + gamma * (1 - terminated) * next_q.mean(axis=1), atol=1e-5):
        hint = "Take the best next action (max over dim=1), not the average."
    elif np.allclose(got, rewards + (1 - terminated) * best, atol=1e-5):
        hint = "The future is discounted: multiply by gamma."
    return (f"on a batch of {len(rewards)} with gamma = {float(gamma):.4g}: expected "
            f"{preview(np.round(want, 4))}, got {preview(np.round(got, 4))}. {hint}")


def _batches(rng: np.random.Generator, shapes) -> list[dict]:
    return [{"rewards": rng.integers(0, 2, batch).astype(float).tolist(),
             "next_q": np.round(rng.normal(size=(batch, actions)) * 10, 4).tolist(),
             "terminated": (rng.random(batch) < 0.3).astype(float).tolist(), "gamma": gamma}
            for batch, actions, gamma in shapes]


declare(
    name="td_target", chapter=CHAPTER,
    call=call_td_target, expect=expect_td_target, judge=judge_td_target,
    shown=[{"rewards": [1.0, 1.0, 0.5], "next_q": [[1.0, 3.0], [2.0, -1.0], [5.0, 4.0]],
            "terminated": [0.0, 1.0, 0.0], "gamma": 0.9},
           *_batches(np.random.default_rng(0), ((64, 2, 0.99), (5, 23, 0.5), (1, 3, 0.0)))],
    hidden=lambda rng: _batches(rng, [(int(rng.integers(1, 65)), int(rng.integers(2, 24)),
                                       round(float(rng.uniform(0, 1)), 4)) for _ in range(5)]),
    references=("td_target",),
    passed=("td_target agrees with sbrlib.learners.dqn.td_target on {cases} batches, terminal "
            "transitions included."))
