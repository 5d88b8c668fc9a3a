"""Running policies on the robot: one recorded episode, or a success count over seeded episodes.

A policy is any callable ``policy(observation) -> motor command`` (observation: float array (3,),
``(left_sensor cm, right_sensor cm, motor_encoder deg)``); if it has a ``reset()`` method, that is
called at the start of every episode. Episode ``i`` of a run with ``seed`` uses seed ``seed + i``,
the same start as ``CartPole().reset(seed=seed + i)`` or ``env.reset(seed=seed + i)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sbrlib.rendering import draw_frame, records_frame
from sbrlib.robot import PARAMS, Robot


@dataclass(frozen=True)
class Episode:
    """One recorded episode of T steps.

    observations: (T+1, 3) what the policy saw; actions: (T,) the commands it gave (before the
    motor's clamp); tilts: (T+1,) degrees, positive leaning right; positions: (T+1,) axle x in m;
    frames: every second step's picture if recorded; balanced: True if it lasted all 800 steps.
    """

    observations: np.ndarray
    actions: np.ndarray
    tilts: np.ndarray
    positions: np.ndarray
    balanced: bool
    frames: list[np.ndarray] = field(default_factory=list, repr=False)

    @property
    def steps(self) -> int:
        """T, the number of control steps taken."""
        return len(self.actions)

    @property
    def times(self) -> np.ndarray:
        """(T+1,) seconds since the start."""
        return np.arange(self.steps + 1) * PARAMS.control_dt


def run_episode(policy, harder: bool = False, seed: int = 0, render: bool = False) -> Episode:
    """Run ``policy`` for one seeded episode (until it falls or 800 steps) and record it."""
    reset_policy(policy)
    robot = Robot(harder)
    observation = robot.reset(np.random.default_rng(seed))
    observations, actions, tilts, positions = [observation], [], [robot.tilt], [robot.x]
    frames = [draw_frame(robot)] if render else []
    while not robot.done:
        action = float(policy(observation))
        observation, _ = robot.step(action)
        observations.append(observation)
        actions.append(action)
        tilts.append(robot.tilt)
        positions.append(robot.x)
        if render and records_frame(robot):
            frames.append(draw_frame(robot))
    return Episode(np.array(observations), np.array(actions), np.degrees(tilts),
                   np.array(positions), balanced=not robot.fallen, frames=frames)


def evaluate(policy, episodes: int = 100, harder: bool = False, seed: int = 0) -> int:
    """How many of ``episodes`` seeded episodes (seeds seed, seed+1, ...) the policy balances
    for all 800 steps."""
    count = check_episode_count(episodes)
    return sum(run_episode(policy, harder, seed + i).balanced for i in range(count))


def check_episode_count(episodes) -> int:
    """``episodes`` as an int; ValueError unless it is a positive integer."""
    if isinstance(episodes, bool) or not isinstance(episodes, int | np.integer) or episodes < 1:
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    return int(episodes)


def reset_policy(policy) -> None:
    """Call ``policy.reset()`` if the policy has one (start of an episode)."""
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()
