"""Chapter 5's exercise: the discounted returns of a robot episode, each step's G_t."""

from __future__ import annotations

import numpy as np

from sbrlib.course.student.checks.compare import call_returns, expect_returns, judge_returns
from sbrlib.course.student.checks.exercise import declare

CHAPTER = "05_policy_improvement"


def hidden_episode_returns(rng: np.random.Generator) -> list[dict]:
    """Six robot episodes: a reward of 1 a step, then 0 for a fall in all but one (which
    balanced), of 1 to 800 steps, gamma in [0.9, 1]."""
    cases = []
    for index in range(6):
        steps = int(rng.integers(1, 801))
        rewards = [1.0] * steps + ([] if index == 0 else [0.0])
        cases.append({"rewards": rewards, "gamma": round(float(rng.uniform(0.9, 1.0)), 4)})
    return cases


declare(
    name="episode_returns", chapter=CHAPTER,
    call=call_returns, expect=expect_returns, judge=judge_returns("episode_returns", "G"),
    shown=[{"rewards": [1.0, 1.0, 1.0, 1.0, 0.0], "gamma": 0.9},
           {"rewards": [1.0, 0.0], "gamma": 0.5}, {"rewards": [0.0], "gamma": 0.99},
           {"rewards": [1.0] * 800, "gamma": 0.99}, {"rewards": [1.0] * 57 + [0.0], "gamma": 1.0}],
    hidden=hidden_episode_returns, references=("discounted_returns",),
    passed=("episode_returns agrees with sbrlib.discounted_returns on {cases} robot episodes, a "
            "balanced 800-step one included."))
