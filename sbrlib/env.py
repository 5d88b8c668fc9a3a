"""The robot as a gymnasium environment, registered as ``sbrlib/SelfBalancingRobot-v0``.

Same physics as :class:`sbrlib.CartPole` (both wrap :class:`sbrlib.robot.Robot`; the full
specification is the docstring of :mod:`sbrlib.robot`):

- action: float32 array (1,), the desired motor speed in motor units (10 deg/s each), clamped to
  [-70, 70]; NaN or infinity raises ``ValueError``;
- observation: float32 array (3,), ``(left_sensor cm, right_sensor cm, motor_encoder deg)``;
- reward 1.0 per step the robot is still up; ``terminated`` when it falls (|tilt| > 30 degrees),
  ``truncated`` after 800 steps;
- ``harder=True``: a slower gearbox, sensor noise and a varied payload;
- ``render_mode="rgb_array"``: ``render()`` returns a (200, 400, 3) uint8 frame.

    env = gymnasium.make("sbrlib/SelfBalancingRobot-v0", harder=True, render_mode="rgb_array")
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from sbrlib.rendering import draw_frame
from sbrlib.robot import PARAMS, Robot

ENV_ID = "sbrlib/SelfBalancingRobot-v0"


class SelfBalancingRobotEnv(gymnasium.Env):
    """The self-balancing robot; see the module docstring.

    Args:
        harder: the harder robot.
        render_mode: None or "rgb_array".
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / PARAMS.control_dt)}

    def __init__(self, harder: bool = False, render_mode: str | None = None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.harder = bool(harder)
        self.render_mode = render_mode
        self.robot = Robot(self.harder)
        top = PARAMS.max_motor_speed
        self.action_space = spaces.Box(-top, top, shape=(1,), dtype=np.float32)
        sensor_top = PARAMS.sensor_range_cm
        self.observation_space = spaces.Box(
            low=np.array([0.0, 0.0, -np.inf], dtype=np.float32),
            high=np.array([sensor_top, sensor_top, np.inf], dtype=np.float32), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode from a random small tilt drawn from ``self.np_random``."""
        super().reset(seed=seed)
        observation = self.robot.reset(self.np_random)
        return observation.astype(np.float32), {}

    def step(self, action):
        """One 20 ms control step: (observation, reward, terminated, truncated, info)."""
        observation, fallen = self.robot.step(action)
        return (observation.astype(np.float32), 0.0 if fallen else 1.0, bool(fallen),
                self.robot.truncated, {})

    def render(self) -> np.ndarray | None:
        """The current frame, uint8 array (200, 400, 3), in render_mode "rgb_array"."""
        if self.render_mode != "rgb_array":
            return None
        return draw_frame(self.robot)


def register() -> None:
    """Register ``ENV_ID`` with gymnasium (done once by ``import sbrlib``)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="sbrlib.env:SelfBalancingRobotEnv",
                           max_episode_steps=PARAMS.episode_steps)
