"""The robot's recorded episode: what a policy saw and did, with the tilts and positions the
chapters plot (and the frames of its GIF), and how steadily a policy balances over seeded
episodes (:func:`steadiness`). Success counts over many episodes come from
:func:`sbrlib.core.episode.evaluate` on ``sbrlib/SelfBalancingRobot-v0``.

A policy is any callable ``policy(observation) -> motor command`` (observation: float array (3,),
``(left_sensor cm, right_sensor cm, motor_encoder deg)``); if it has a ``reset()`` method, that is
called at the start of every episode. The episode of ``seed`` is the one the policy plays on
``HomeworkRobot().reset(seed=seed)`` and on ``sbrlib/SelfBalancingRobot-v0`` from
``env.reset(seed=seed)``, reading for reading.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sbrlib.core.episode import Episode, reset_policy
from sbrlib.core.validation import require_count, require_flag
from sbrlib.drawing.robot import draw_robot, is_recorded_step
from sbrlib.worlds.robot import PARAMS, Robot


@dataclass(frozen=True, kw_only=True, eq=False)
class RobotEpisode(Episode):
    """A robot :class:`~sbrlib.core.episode.Episode` of T steps, with what the chapters plot.

    observations: (T+1, 3) what the policy saw; actions: (T,) the commands it gave (before the
    motor's clamp); rewards: (T,) 1 per step up, 0 for the falling step; terminated: it fell;
    tilts: (T+1,) degrees, positive leaning right; positions: (T+1,) axle x in m;
    frames: every second step's picture if recorded.
    """

    tilts: np.ndarray
    positions: np.ndarray

    @property
    def balanced(self) -> bool:
        """True if the robot did not fall: it lasted all 800 steps."""
        return not self.terminated

    @property
    def times(self) -> np.ndarray:
        """(T+1,) seconds since the start."""
        return np.arange(self.steps + 1) * PARAMS.control_dt


def run_episode(policy, harder: bool = False, seed: int = 0, render: bool = False) -> RobotEpisode:
    """Run ``policy`` for one seeded episode (until it falls or 800 steps) and record it.

    Raises:
        ValueError: ``harder`` or ``render`` is not True or False, or the policy returns an
            action that is not a finite number.
    """
    render = require_flag("render", render)
    reset_policy(policy)
    robot = Robot(harder)
    observation = robot.reset(np.random.default_rng(seed))
    observations, actions, rewards = [observation], [], []
    tilts, positions = [robot.tilt], [robot.x]
    frames = [draw_robot(robot)] if render else []
    while not robot.done:
        action = policy(observation)
        observation, _ = robot.step(action)  # validates the action first
        observations.append(observation)
        actions.append(float(np.asarray(action).reshape(-1)[0]))
        rewards.append(robot.reward)
        tilts.append(robot.tilt)
        positions.append(robot.x)
        if render and is_recorded_step(robot.steps, robot.done):
            frames.append(draw_robot(robot))
    return RobotEpisode(observations=np.array(observations), actions=np.array(actions),
                        rewards=np.array(rewards), terminated=robot.fallen,
                        success=not robot.fallen,
                        tilts=np.degrees(tilts), positions=np.array(positions), frames=frames)


@dataclass(frozen=True)
class Steadiness:
    """How well a policy held the robot up over seeded episodes: ``balanced`` of ``episodes``
    lasted all 800 steps; ``mean_abs_tilt`` is the mean over the episodes of each one's mean
    absolute tilt in degrees, and ``mean_command_change`` of each one's mean absolute change of
    the motor command from one step to the next, in motor units (how hard the motor is jerked;
    0 for an episode of one step). A fall's steps count up to the fall."""

    balanced: int
    episodes: int
    mean_abs_tilt: float
    mean_command_change: float


def steadiness(policy, seeds, harder: bool = False) -> Steadiness:
    """Play ``policy`` on one :func:`run_episode` per seed and score how steadily it balanced.

    Raises:
        ValueError: no seeds, a seed that is not an integer >= 0, or what :func:`run_episode`
            refuses.
    """
    seeds = [require_count("seed", seed, least=0) for seed in seeds]
    if not seeds:
        raise ValueError("steadiness needs at least one seed")
    episodes = [run_episode(policy, harder=harder, seed=seed) for seed in seeds]
    return Steadiness(sum(episode.balanced for episode in episodes), len(episodes),
                      float(np.mean([np.mean(np.abs(episode.tilts)) for episode in episodes])),
                      float(np.mean([np.mean(np.abs(np.diff(episode.actions)))
                                     if len(episode.actions) > 1 else 0.0
                                     for episode in episodes])))
