"""Running policies on the robot: one recorded episode, or a success count over seeded episodes;
and one recorded episode of any gymnasium env (:func:`run_env_episode`).

A policy is any callable ``policy(observation) -> motor command`` (observation: float array (3,),
``(left_sensor cm, right_sensor cm, motor_encoder deg)``); if it has a ``reset()`` method, that is
called at the start of every episode. Episode ``i`` of a run with ``seed`` uses seed ``seed + i``,
the same start as ``CartPole().reset(seed=seed + i)`` or ``env.reset(seed=seed + i)``.
On a gymnasium env the policy maps the env's observation to one of its actions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sbrlib.episode import Episode
from sbrlib.rendering import draw_frame, is_recorded_step
from sbrlib.robot import PARAMS, Robot
from sbrlib.validation import require_count, require_flag


@dataclass(frozen=True, kw_only=True, eq=False)
class RobotEpisode(Episode):
    """A robot :class:`~sbrlib.episode.Episode` of T steps, with what the chapters plot.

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
    frames = [draw_frame(robot)] if render else []
    while not robot.done:
        action = policy(observation)
        observation, _ = robot.step(action)  # validates the action first
        observations.append(observation)
        actions.append(float(np.asarray(action).reshape(-1)[0]))
        rewards.append(robot.reward)
        tilts.append(robot.tilt)
        positions.append(robot.x)
        if render and is_recorded_step(robot.steps, robot.done):
            frames.append(draw_frame(robot))
    return RobotEpisode(observations=np.array(observations), actions=np.array(actions),
                        rewards=np.array(rewards), terminated=robot.fallen,
                        tilts=np.degrees(tilts), positions=np.array(positions), frames=frames)


def evaluate(policy, episodes: int = 100, harder: bool = False, seed: int = 0) -> int:
    """How many of ``episodes`` seeded episodes (seeds seed, seed+1, ...) the policy balances
    for all 800 steps."""
    count = require_count("episodes", episodes)
    return sum(run_episode(policy, harder, seed + i).balanced for i in range(count))


def reset_policy(policy) -> None:
    """Call ``policy.reset()`` if the policy has one (start of an episode)."""
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()


def run_env_episode(policy, env, seed: int, render: bool = False) -> Episode:
    """Run ``policy(observation) -> action`` on the gymnasium ``env`` for one episode from
    ``env.reset(seed=seed)`` until it terminates or is truncated, and record it (``reset_policy``
    first). ``render`` records ``env.render()`` after the reset and after every step; it needs an
    env made with ``render_mode="rgb_array"``.

    Returns an :class:`~sbrlib.episode.Episode`: observations (T+1, ...), actions (T, ...),
    rewards float (T,), terminated (the task ended it: the robot fell, the pole fell); on the
    robot's envs a balanced episode is one that did not terminate.

    Raises:
        ValueError: a seed that is not an integer >= 0, ``render`` not True or False or without
            an rgb_array env, or (from the env) an action outside its action space.
    """
    seed = require_count("seed", seed, least=0)
    if require_flag("render", render) and env.render_mode != "rgb_array":
        raise ValueError("render=True needs an env made with render_mode='rgb_array'")
    reset_policy(policy)
    observation, _ = env.reset(seed=seed)
    observations, actions, rewards = [observation], [], []
    frames = [env.render()] if render else []
    terminated = truncated = False
    while not (terminated or truncated):
        action = policy(observation)
        observation, reward, terminated, truncated, _ = env.step(action)
        observations.append(observation)
        actions.append(action)
        rewards.append(float(reward))
        if render:
            frames.append(env.render())
    return Episode(observations=np.array(observations), actions=np.array(actions),
                   rewards=np.array(rewards), terminated=bool(terminated), frames=frames)
