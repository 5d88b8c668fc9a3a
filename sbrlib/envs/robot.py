"""The robot as gymnasium environments: ``sbrlib/SelfBalancingRobot-v0`` (the motor command as a
number) and ``sbrlib/SelfBalancingRobotDiscrete-v0`` (one of the course's 23 motor commands).

Same physics as :class:`sbrlib.CartPole` (both wrap :class:`sbrlib.worlds.robot.Robot`; the full
specification is the docstring of :mod:`sbrlib.worlds.robot`):

- action: ``SelfBalancingRobot-v0``: float32 array (1,), the desired motor speed in motor units
  (10 deg/s each), clamped to [-70, 70]; NaN or infinity raises ``ValueError``.
  ``SelfBalancingRobotDiscrete-v0``: ``Discrete(23)``, an index into
  :data:`sbrlib.envs.actions.MOTOR_COMMANDS`;
- observation, chosen with ``observation=``:

  - ``"sensors"`` (default): float64 array (3,), ``(left_sensor cm, right_sensor cm,
    motor_encoder deg)``, the very readings the homework's robot reports
    (:class:`sbrlib.envs.homework.HomeworkRobot`, :func:`sbrlib.envs.robot_episode.run_episode`),
    so a policy plays the same episode of a seed on any of them. They hold no velocities, so a
    memoryless learner cannot tell which way the robot is falling;
  - ``"features"``: float32 array (4,), :class:`sbrlib.envs.sensing.Features`: the tilt error, its
    integral, its rate and the encoder, each divided by its typical size (about +-1 while the
    robot recovers from a start tilt; unbounded in principle). The env keeps the memory the rate
    and the integral need, exactly as the course's network policies do;
- reward 1.0 per step the robot is still up and 0.0 on the step it falls
  (:func:`sbrlib.worlds.robot.reward`); ``terminated`` when it falls (|tilt| > 30 degrees),
  ``truncated`` by the time limit ``gymnasium.make`` adds, the registered 800 steps or its
  ``max_episode_steps=`` (as gymnasium's CartPole-v1, the env itself never truncates: made
  without ``gymnasium.make`` it runs until the robot falls); ``info["is_success"]`` (the key
  stable-baselines3 reads at an episode's end) is True on every step the robot is still up, so
  at the end exactly when it balanced to the time limit;
- start: a tilt drawn from [-5, 5] degrees, or ``reset(options={"tilt": radians})``, within
  +-30 degrees (positive leaning right);
- ``harder=True``: a slower gearbox, sensor noise and a varied payload;
- ``render_mode="rgb_array"``: ``render()`` returns a (200, 400, 3) uint8 frame; ``render()``
  or ``step()`` before the first ``reset()`` raises ``RuntimeError``.

Bad input: an action, a reset seed or option, or a constructor argument outside what is said here
raises ``ValueError`` and changes nothing, so the episode goes on as if the call had not been
made. The env pickles and
deep-copies, mid-episode too, into one whose next steps are this one's (the copy replays the
episode, :class:`sbrlib.worlds.chipmunk.CopiedByReplay`).

For a learner from outside the course: a learner for discrete actions (DQN) takes the Discrete
env; one that expects actions in [-1, 1] takes the other wrapped in
``gymnasium.wrappers.RescaleAction(env, -1.0, 1.0)``; either needs ``observation="features"``
(or memory of its own) to see the tilt rate. Another history of the raw readings is a wrapper
away (``gymnasium.wrappers.FrameStackObservation(env, 4)``), but the features are the better
input: a learner that normalises the drifting encoder reading hides its small step-to-step
differences, which are the wheel's speed.
``benchmarks/dqn_robot.py`` and ``benchmarks/sb3_ppo_robot.py`` measure two such learners. The
wrapper :class:`FeaturesObservation` gives the features to a tool that names wrappers but passes
no keyword arguments. RL Zoo's settings for both envs, with the wrappers named, are in
``hyperparams/ppo.yml`` and ``hyperparams/dqn.yml`` (``python -m rl_zoo3.train --algo ppo --env
sbrlib/SelfBalancingRobot-v0 --gym-packages sbrlib --conf-file hyperparams/ppo.yml``);
``benchmarks/rl_zoo.py`` trains and scores each.

    env = gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0", harder=True,
                         observation="features")
"""

from __future__ import annotations

import dataclasses
import sys

import gymnasium
import numpy as np
from gymnasium import spaces

from sbrlib.core.validation import require_choice, require_flag, require_index
from sbrlib.drawing.robot import draw_robot
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.boundary import checked_reset
from sbrlib.envs.sensing import Features
from sbrlib.worlds.robot import PARAMS, Robot, reward

OBSERVATIONS = ("sensors", "features")
_COMMANDS = tuple(MOTOR_COMMANDS.tolist())  # as Python floats, read at a fifth of the cost
#: The robot of the env: gymnasium's time limit ends its episodes, not the robot's own 800 steps
_NO_STEP_LIMIT = dataclasses.replace(PARAMS, episode_steps=sys.maxsize)


class SelfBalancingRobotEnv(gymnasium.Env):
    """The self-balancing robot with the motor command as a number; see the module docstring.

    Args:
        harder: the harder robot (True or False).
        render_mode: None or "rgb_array".
        observation: "sensors" or "features".

    Raises:
        ValueError: an argument outside the values above.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / PARAMS.control_dt)}

    def __init__(self, harder: bool = False, render_mode: str | None = None,
                 observation: str = "sensors"):
        self.render_mode = require_choice("render_mode", render_mode, (None, "rgb_array"))
        self.observation = str(require_choice("observation", observation, OBSERVATIONS))
        self.harder = require_flag("harder", harder)
        self.robot = Robot(self.harder, _NO_STEP_LIMIT)
        self.features = Features() if observation == "features" else None
        top = PARAMS.max_motor_speed
        self.action_space = spaces.Box(-top, top, shape=(1,), dtype=np.float32)
        if self.features is None:
            sensor_top = PARAMS.sensor_range_cm
            self.observation_space = spaces.Box(
                low=np.array([0.0, 0.0, -np.inf]), high=np.array([sensor_top, sensor_top, np.inf]),
                dtype=np.float64)
        else:
            self.observation_space = spaces.Box(-np.inf, np.inf, shape=(Features.size,),
                                                dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode from a random small tilt drawn from ``self.np_random``, or from
        ``options={"tilt": radians}`` (positive leaning right, within +-30 degrees).

        Raises:
            ValueError: a seed that is not None or an integer >= 0, another option, or a tilt
                out of range (nothing changes).
        """
        seed, options = checked_reset(seed, options, ("tilt",))
        tilt = options.get("tilt")
        if tilt is not None:
            tilt = self.robot.check_tilt(tilt)
        super().reset(seed=seed)
        if self.features is not None:
            self.features.reset()
        sensors = self.robot.reset(self.np_random, tilt)
        return (sensors if self.features is None else self.features(sensors)), {}

    def step(self, action):
        """One 20 ms control step: (observation, reward, terminated, truncated, info)."""
        robot = self.robot
        readings, fallen = robot.step_readings(action)  # (a motor command, checked there)
        # the features exactly as a NetworkPolicy computes them
        observation = (np.array(readings) if self.features is None
                       else self.features.of_readings(*readings))
        return observation, reward(fallen), fallen, False, {"is_success": not fallen}

    def render(self) -> np.ndarray | None:
        """The current frame, uint8 array (200, 400, 3), in render_mode "rgb_array"."""
        if self.render_mode != "rgb_array":
            return None
        if not self.robot.started:
            raise RuntimeError("call reset() before render()")
        return draw_robot(self.robot)


class SelfBalancingRobotDiscreteEnv(SelfBalancingRobotEnv):
    """The self-balancing robot with ``Discrete(23)`` actions, indices into
    :data:`sbrlib.envs.actions.MOTOR_COMMANDS`; otherwise as :class:`SelfBalancingRobotEnv`. An
    index may come as a Python or numpy integer or an integer array of shape (1,) (what some
    learners hand a single env).

    Raises:
        ValueError: (in ``step``) an action that is not an integer index in [0, 22].
    """

    def __init__(self, harder: bool = False, render_mode: str | None = None,
                 observation: str = "sensors"):
        super().__init__(harder, render_mode, observation)
        self.action_space = spaces.Discrete(len(MOTOR_COMMANDS))

    def step(self, action):
        """One 20 ms control step with the command of index ``action``."""
        return super().step(
            _COMMANDS[require_index("the action", action, len(_COMMANDS), "MOTOR_COMMANDS")])


class FeaturesObservation(gymnasium.ObservationWrapper):
    """A robot env of the ``"sensors"`` observation, seen through the features: the
    observation ``observation="features"`` gives, number for number, computed by a wrapper.

    For tools that name wrappers but pass no keyword arguments everywhere: RL Zoo 2.9.2 builds
    its evaluation env without the ``env_kwargs`` of its hyperparameter file, so
    ``hyperparams/*.yml`` name this wrapper instead of ``observation: features``.

    Raises:
        ValueError: an env whose observation is not the robot's 3 sensor readings.
    """

    def __init__(self, env: gymnasium.Env):
        super().__init__(env)
        if getattr(env.unwrapped, "observation", None) != "sensors":
            raise ValueError("FeaturesObservation wraps a robot env of the 'sensors' "
                             f"observation, got {env}")
        self.features = Features()
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(Features.size,),
                                            dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        observation, info = self.env.reset(seed=seed, options=options)
        self.features.reset()  # (after the env's reset: one it refuses changes nothing)
        return self.features(observation), info

    def observation(self, observation) -> np.ndarray:
        return self.features(observation)
