"""The episode record every part of the course shares: what a policy saw, did and was paid.

An episode of T steps holds T+1 observations (the one before each step and the one after the
last), T actions and T rewards, and whether it *terminated* (ended by the task itself: the robot
fell, the ball was caught, the goal was reached) rather than being cut off by a step limit.
Domain records add what their chapters plot: :class:`sbrlib.envs.robot_episode.RobotEpisode` (tilts
and positions) and :class:`sbrlib.worlds.gridworld.GridEpisode` (grid states); they are declared
with ``@dataclass(frozen=True, kw_only=True, eq=False)`` so that they keep this equality.

:func:`run_env_episode` records one seeded episode of any gymnasium env driven by a callable
policy (the ball chase of Chapter 6, for instance); it is the course's one such loop. (Batches of
network episodes for REINFORCE run in :func:`sbrlib.learners.reinforce.run_episodes`; the robot's
own loop, with tilts and positions, is :func:`sbrlib.envs.robot_episode.run_episode`.)
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from sbrlib.core.returns import discounted_returns
from sbrlib.core.validation import require_count, require_flag


@dataclass(frozen=True, kw_only=True, eq=False)
class Episode:
    """One recorded episode of T steps.

    observations: (T+1, ...) what the policy saw before each step, and after the last one;
    actions: (T, ...) what it did; rewards: (T,) float, the reward of each step;
    terminated: True if the task ended it (not a step limit);
    frames: pictures of it (uint8 (H, W, 3)) if it was recorded, else empty.
    """

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminated: bool
    frames: list[np.ndarray] = field(default_factory=list, repr=False)

    def __eq__(self, other) -> bool:
        """Episodes are equal when they are of one kind and every field holds equal values."""
        if type(other) is not type(self):
            return NotImplemented
        return all(np.array_equal(np.asarray(getattr(self, f.name)),
                                  np.asarray(getattr(other, f.name))) for f in fields(self))

    @property
    def steps(self) -> int:
        """T, the number of steps taken."""
        return len(self.actions)

    def __len__(self) -> int:
        return self.steps

    @property
    def total_reward(self) -> float:
        """The undiscounted return, sum of the rewards."""
        return float(np.sum(self.rewards))

    def returns(self, gamma: float) -> np.ndarray:
        """G_t for every step, float (T,): :func:`sbrlib.core.returns.discounted_returns`."""
        return discounted_returns(self.rewards, gamma)


def reset_policy(policy) -> None:
    """Call ``policy.reset()`` if the policy has one (start of an episode)."""
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()


def run_env_episode(policy, env, seed: int, render: bool = False) -> Episode:
    """Run ``policy(observation) -> action`` on the gymnasium ``env`` for one episode from
    ``env.reset(seed=seed)`` until it terminates or is truncated, and record it.

    The policy's ``reset()``, if it has one, is called first. ``render`` records ``env.render()``
    before the first step and after every step, and needs an env made with
    ``render_mode="rgb_array"``.

    Returns an :class:`Episode`: observations (T+1, ...), actions (T, ...), rewards float (T,),
    terminated (the task ended it: the robot fell, the pole fell, the ball was caught); on the
    robot's envs a balanced episode is one that did not terminate.

    Raises:
        ValueError: a seed that is not an integer >= 0, ``render`` not True or False, or True for
            an env that does not render to arrays (before the episode starts); (from the env) an
            action outside its action space.
    """
    seed = require_count("seed", seed, least=0)
    render = require_flag("render", render)
    if render and env.render_mode != "rgb_array":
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
