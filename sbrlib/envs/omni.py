"""The ball chase as a gymnasium environment, registered as ``sbrlib/BallChase-v0``.

The physics, its units and every number are specified in :mod:`sbrlib.worlds.omni` (a square arena 4
m wide, a three-wheeled omni robot, a ball of radius 5 cm, 10 Hz control); this is its gymnasium
face, in gymnasium's order:

Action space: ``Discrete(27)``; action ``a`` sets the three wheel speeds to
``sbrlib.worlds.omni.ACTIONS[a]``, every wheel at -0.5, 0 or 0.5 in ``itertools.product`` order (the
report's order): 0 = (-0.5, -0.5, -0.5), 13 = (0, 0, 0) stands still, 26 = (0.5, 0.5, 0.5) spins
on the spot, 11 = (0, -0.5, 0.5) drives straight ahead at 1.15 m/s. An action that is not an
integer in [0, 26] raises ``ValueError`` and changes nothing.

Observation space, a float32 ``Box``:

- ``observation="absolute"`` (default), shape (7,): robot x, y (m, in [-2, 2]), robot heading
  (rad, [-pi, pi), 0 facing +x), ball x, y (m, [-2, 2]), ball vx, vy (m/s, [-0.7, 0.7]; 0 for a
  fixed ball). The origin is the arena's centre, x to the right, y up.
- ``observation="relative"``, shape (4,): the ball as the robot sees it, in the robot's own frame
  (forward, to its left): the ball's position (m, [-5.66, 5.66], the arena's diagonal) and its
  velocity (m/s, [-0.7, 0.7]; the ball's own velocity turned into that frame, not the velocity
  relative to the robot).
- ``observation="position"``, shape (2,): the robot's x, y only (m, [-2, 2]), the input of the
  report's Q3 policy network, which cannot see the ball.

Same physics whatever the observation; only what the policy sees changes.

Rewards: +10 on the step that catches the ball, -0.01 on every other step (the report's). So a
catch after T steps returns ``10 - 0.01 (T - 1)`` and an episode cut off at 1000 steps returns
-10. ``shaping=True`` replaces them with the report's shaped rewards, which, as in its code, are
a chain: the first that applies is paid.

- fixed ball (the report's Q1): +10 for the catch; else -0.01 if the action differs from the
  previous step's (not on the first step); else +0.1 if the distance to the ball shrank; else
  -0.01. (The "turn penalty" is the step cost itself: changing the action only forgoes the bonus.)
- moving ball (Q2): +10 for the catch; else +0.1 if the robot's speed towards the ball rose (its
  displacement over the step divided by 0.1 s, along the line to the ball); else -0.01. The
  report's -10 for leaving the arena has no counterpart here: the walls keep the robot in.

Neither is potential-based shaping: +0.1 for coming closer and -0.01 for backing off pays +0.09
for every two steps of dithering, so shaping can change which policy is best.

Start state: robot and ball uniform in the arena, at least 0.5 m apart, random heading; a moving
ball rolls at 0.3 to 0.7 m/s (:mod:`sbrlib.worlds.omni` has the details). Drawn from
``self.np_random``.

Episode end: ``terminated`` on the step the robot catches the ball (their centres within 20 cm;
``info["is_success"]``, the key stable-baselines3 reads, is True on that step only),
``truncated`` by the time limit ``gymnasium.make`` adds, the registered 1000 steps or its
``max_episode_steps=`` (the env itself never truncates: made without ``gymnasium.make`` it runs
until the catch).

``render_mode="rgb_array"``: ``render()`` returns a (308, 308, 3) uint8 top view
(:mod:`sbrlib.drawing.omni`); show episodes with ``sbrlib.show_gif(frames)``
(:mod:`sbrlib.drawing.gif`). ``render()`` or ``step()`` before the first ``reset()`` raises
``RuntimeError``.

For a learner from outside the course: the sparse +10 / -0.01 reward is learnable as it is (even
a random policy catches most balls within the 1000 steps, so catches are not rare). What helps is
to see the ball from the robot, ``observation="relative"`` or the wrapper
:class:`RelativeObservation`: the action that drives towards the ball then depends on two numbers
instead of five. ``hyperparams/ppo.yml`` and ``hyperparams/dqn.yml`` hold RL Zoo's settings for
the moving ball (``python -m rl_zoo3.train --algo dqn --env sbrlib/BallChase-v0 --gym-packages
sbrlib --conf-file hyperparams/dqn.yml --eval-env-kwargs moving_ball:True``: rl_zoo3 2.9.2 gives
its evaluation env none of the file's ``env_kwargs``, so without the last option it evaluates on a
fixed ball); ``benchmarks/rl_zoo.py`` trains and scores each.

Bad input: an action, a reset seed or option, or a constructor argument outside what is said
here raises ``ValueError`` (``TypeError`` for params of the wrong type) and changes nothing, so
the episode goes on as if the call had not been made. The env pickles and deep-copies,
mid-episode too, into one whose next steps are this one's (the copy replays the episode,
:class:`sbrlib.worlds.chipmunk.CopiedByReplay`).

    env = gymnasium.make("sbrlib/BallChase-v0", moving_ball=True, render_mode="rgb_array")
"""

from __future__ import annotations

import dataclasses
import math
import sys

import gymnasium
import numpy as np
from gymnasium import spaces

from sbrlib.core.validation import require_choice, require_flag, require_index, require_instance
from sbrlib.drawing.omni import draw_arena
from sbrlib.envs.boundary import checked_reset
from sbrlib.worlds.omni import ACTIONS, PARAMS, OmniArena, OmniParams, relative_view

OBSERVATIONS = ("absolute", "relative", "position")
RESET_OPTIONS = ("robot_pose", "ball_position", "ball_velocity")


class BallChaseEnv(gymnasium.Env):
    """The omni robot chases a ball; see the module docstring.

    Args:
        moving_ball: the ball rolls and bounces off the walls (False: it lies still).
        shaping: the report's shaped rewards instead of +10 / -0.01.
        observation: "absolute" (7 numbers), "relative" (4, in the robot's frame) or
            "position" (2, the robot's x, y).
        render_mode: None or "rgb_array".
        params: the simulation's numbers (default :data:`sbrlib.worlds.omni.PARAMS`; its
            ``episode_steps`` is not the env's: gymnasium's time limit ends the episodes).

    Raises:
        ValueError: a flag that is not a real bool, an unknown observation or render mode.
        TypeError: params that are not an :class:`~sbrlib.worlds.omni.OmniParams`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / PARAMS.control_dt)}

    def __init__(self, moving_ball: bool = False, shaping: bool = False,
                 observation: str = "absolute", render_mode: str | None = None,
                 params: OmniParams = PARAMS):
        moving_ball = require_flag("moving_ball", moving_ball)
        shaping = require_flag("shaping", shaping)
        observation = str(require_choice("observation", observation, OBSERVATIONS))
        self.render_mode = require_choice("render_mode", render_mode, (None, "rgb_array"))
        self.moving_ball, self.shaping, self.observation = moving_ball, shaping, observation
        self.params = params
        # gymnasium's time limit ends the episodes, not the arena's own 1000 steps
        self.arena = OmniArena(moving_ball, dataclasses.replace(
            require_instance("params", params, OmniParams), episode_steps=sys.maxsize))
        self._moves = [self.arena.move_for(wheels) for wheels in ACTIONS]
        self.action_space = spaces.Discrete(len(ACTIONS))
        speed = params.ball_speed[1]
        h = params.half
        if observation == "absolute":
            high = np.array([h, h, math.pi, h, h, speed, speed], dtype=np.float32)
        elif observation == "position":
            high = np.array([h, h], dtype=np.float32)
        else:
            far = params.arena_size * math.sqrt(2)
            high = np.array([far, far, speed, speed], dtype=np.float32)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self._previous_action: int | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode from a random start drawn from ``self.np_random``.

        ``options`` may fix the start: ``{"robot_pose": (x, y, heading), "ball_position": (x, y),
        "ball_velocity": (vx, vy)}`` (any of them; see :meth:`sbrlib.worlds.omni.OmniArena.reset`;
        a fixed ball takes no velocity).

        Raises:
            ValueError: a seed that is not None or an integer >= 0, another option, a start
                :meth:`~sbrlib.worlds.omni.OmniArena.reset` refuses (nothing changes).
        """
        seed, options = checked_reset(seed, options, RESET_OPTIONS)
        self.arena.check_start(**options)
        super().reset(seed=seed)
        self.arena.reset(self.np_random, **options)
        self._previous_action = None
        self._toward = 0.0
        return self._observe(self.arena.state()), {}

    def step(self, action):
        """One 0.1 s control step: (observation, reward, terminated, truncated, info)."""
        # an int in [0, 26]; a ValueError before anything changes
        index = require_index("the action", action, len(ACTIONS), "sbrlib.worlds.omni.ACTIONS")
        arena = self.arena
        if self.shaping:
            before = arena.state()
        caught = arena.advance(self._moves[index])
        state = arena.state()
        if caught:
            reward = self.params.catch_reward
        elif self.shaping:
            reward = self._shaped_reward(before, state, index)
        else:
            reward = self.params.step_reward
        self._previous_action = index
        return (self._observe(state), reward, caught, False, {"is_success": caught})

    def _shaped_reward(self, before, after, index: int) -> float:
        """The report's chain for a step that did not catch the ball (module docstring)."""
        step, bonus = self.params.step_reward, self.params.approach_reward
        rx, ry, _, bx, by = after[:5]
        distance = math.hypot(bx - rx, by - ry)
        if not self.moving_ball:
            if self._previous_action is not None and index != self._previous_action:
                return step
            was = math.hypot(before[3] - before[0], before[4] - before[1])
            return bonus if distance < was else step
        toward = ((rx - before[0]) * (bx - rx) + (ry - before[1]) * (by - ry)) / (
            distance * self.params.control_dt)
        rose, self._toward = toward > self._toward, toward
        return bonus if rose else step

    def _observe(self, state) -> np.ndarray:
        if self.observation == "absolute":
            return np.array(state, dtype=np.float32)
        if self.observation == "position":
            return np.array(state[:2], dtype=np.float32)
        return np.array(relative_view(state), dtype=np.float32)

    def render(self) -> np.ndarray | None:
        """The current top view, uint8 array (308, 308, 3), in render_mode "rgb_array"."""
        if self.render_mode != "rgb_array":
            return None
        if not self.arena.started:
            raise RuntimeError("call reset() before render()")
        return draw_arena(self.arena)


class RelativeObservation(gymnasium.ObservationWrapper):
    """A ball chase of the ``"absolute"`` observation seen from the robot: the observation
    ``observation="relative"`` gives, number for number, computed by a wrapper.

    For tools that name wrappers but pass no keyword arguments everywhere: RL Zoo 2.9.2 builds
    its evaluation env without the ``env_kwargs`` of its hyperparameter file, so
    ``hyperparams/*.yml`` name this wrapper instead of ``observation: relative``.

    Raises:
        ValueError: an env whose observation is not the ball chase's absolute one.
    """

    def __init__(self, env: gymnasium.Env):
        super().__init__(env)
        if getattr(env.unwrapped, "observation", None) != "absolute":
            raise ValueError("RelativeObservation wraps a ball chase of the 'absolute' "
                             f"observation, got {env}")
        self.observation_space = BallChaseEnv(observation="relative",
                                              params=env.unwrapped.params).observation_space

    def observation(self, observation) -> np.ndarray:
        # from the arena's own float64 state, as the env computes it, not from the rounded
        # float32 observation
        return np.array(relative_view(self.env.unwrapped.arena.state()), dtype=np.float32)


#: The student report's printed test figures (50 greedy episodes each) under the keys of
#: :func:`report_figures`: Q1 the fixed ball with its 4 states, Q2 the moving ball with its 45
#: (NaN: not printed). The report prints no catches: Q1's "caught of 50" is the number of its 50
#: printed test returns above 45, more than dithering for its bonus pays in 1000 steps.
REPORT_TESTS = {
    "Q1": {"mean": 51.29, "std": 221.73, "max": 1000.0, "worst": -11.81, "caught of 50": 3,
           "mean steps": math.nan},
    "Q2": {"mean": -514.68, "std": 1969.40, "max": 34.77, "worst": -10000.0,
           "caught of 50": math.nan, "mean steps": math.nan},
}


def report_figures(evaluation) -> dict[str, float]:
    """What the report printed of its test episodes, and more, from an
    :class:`~sbrlib.core.episode.Evaluation`: the mean, spread (population std), best and worst
    of the total rewards, how many of the episodes caught the ball (the key says "of 50", the
    test's size) and their mean length in steps."""
    totals = evaluation.total_rewards
    return {"mean": totals.mean(), "std": totals.std(), "max": totals.max(),
            "worst": totals.min(), "caught of 50": evaluation.success_count,
            "mean steps": float(evaluation.lengths.mean())}
