"""The homework's interface to the robot, :class:`HomeworkRobot`, as the homework sheet's
``pole.py`` has it; the sheet calls it ``CartPole``, and so may you (:data:`CartPole`).

    SBR = CartPole()
    SBR.rendering = True   # record the episode and show it as an inline GIF when it ends
    SBR.harder = True      # the harder robot (takes effect at the next reset)
    observation = SBR.reset()
    observation, done, reward = SBR.step(action)

The physics is :class:`sbrlib.worlds.robot.Robot` (its module docstring is the specification); this
module adds the homework's names and the inline display.
"""

from __future__ import annotations

import numpy as np

from sbrlib.core.validation import require_flag, require_seed
from sbrlib.drawing.gif import show_gif
from sbrlib.drawing.robot import draw_robot, is_recorded_step
from sbrlib.worlds.robot import Robot


class HomeworkRobot:
    """The homework's robot: ``reset() -> observation``, ``step(action) -> (observation, done,
    reward)``.

    Set ``harder`` before ``reset()`` (it takes effect there). With ``rendering = True`` every
    second step is drawn into ``frames`` and, when the episode ends, the GIF is shown inline if this
    runs in a notebook, with alt text that says how the episode ended (outside one, use
    ``sbrlib.show_gif(SBR.frames, alt=...)`` or ``gif_bytes``).

    Args:
        harder: the harder robot (see :mod:`sbrlib.worlds.robot`).
        rendering: record frames and show the episode's GIF when it ends.
        seed: seeds the start tilts (and harder variations) of all following episodes (None or
            an integer >= 0).

    Raises:
        ValueError: ``harder`` or ``rendering`` is not True or False (at construction or reset),
            or a seed that is not None or an integer >= 0.
    """

    def __init__(self, harder: bool = False, rendering: bool = False, seed: int | None = None):
        self.harder = require_flag("harder", harder)
        self.rendering = require_flag("rendering", rendering)
        self.frames: list[np.ndarray] = []
        self.robot = Robot(self.harder)
        self._rng = np.random.default_rng(require_seed("seed", seed))

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Start a new episode; returns (left_sensor cm, right_sensor cm, motor_encoder deg).

        ``seed`` restarts the random generator, so the same seed gives the same episode.

        Raises:
            ValueError: ``harder`` or ``rendering`` is not True or False, or a seed that is not
                None or an integer >= 0 (nothing changes).
        """
        harder = require_flag("harder", self.harder)
        rendering = require_flag("rendering", self.rendering)
        if require_seed("seed", seed) is not None:
            self._rng = np.random.default_rng(seed)
        self.robot.harder = harder
        observation = self.robot.reset(self._rng)
        self.frames = [draw_robot(self.robot)] if rendering else []
        return observation

    def step(self, action) -> tuple[np.ndarray, bool, float]:
        """Drive the motor at ``action`` (motor units, clamped to [-70, 70]) for one 20 ms step.

        Returns:
            observation: float array (3,), as from :meth:`reset`.
            done: True once the robot has fallen or 800 steps have passed.
            reward: 1.0 if the robot is still up after this step, else 0.0.

        Raises:
            ValueError: the action is not a finite real number, or ``rendering`` is not True or
                False (nothing changes).
            RuntimeError: the episode is over; call reset() first.
        """
        rendering = require_flag("rendering", self.rendering)
        observation, _ = self.robot.step(action)
        done = self.robot.done
        if rendering and is_recorded_step(self.robot.steps, done):
            self.frames.append(draw_robot(self.robot))
            if done:
                _display_inline(self.frames, self._ending())
        return observation, done, self.robot.reward

    def _ending(self) -> str:
        """The alt text of the episode just ended: how it ended, and after how many steps."""
        robot = "the harder robot" if self.robot.harder else "the robot"
        if self.robot.fallen:
            return f"An animation of {robot} falling over after {self.robot.steps} steps."
        return f"An animation of {robot} balancing for all {self.robot.steps} steps."


#: The homework sheet's name for the robot (its ``pole.py``); the same class.
CartPole = HomeworkRobot


def _display_inline(frames, alt: str) -> None:
    """Show the GIF in a running notebook or IPython; do nothing in a plain interpreter or where
    IPython is not installed (the frames stay in ``frames``)."""
    try:
        from IPython import get_ipython
        from IPython.display import display
    except ImportError:
        return
    if get_ipython() is not None:
        display(show_gif(frames, alt))
