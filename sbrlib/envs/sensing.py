"""What a controller can know from the robot's sensors, and the memory it needs to know it.

The observation ``(left_sensor cm, right_sensor cm, motor_encoder deg)`` holds no velocities. The
expert (:class:`sbrlib.policies.pid.Pid`) and the networks (:class:`Features`) both read it the same
way, through :class:`TiltSignals`: the tilt error ``e = left_sensor - right_sensor`` in cm (``30
tan(tilt)``: positive when the robot leans right), its running integral in cm s, its rate of change
in cm/s (the difference of two successive errors over the control step) and the encoder in degrees.
"""

from __future__ import annotations

import math

import numpy as np

from sbrlib.worlds.robot import PARAMS

#: Typical sizes of (error cm, integral cm s, rate cm/s, encoder deg) while the robot recovers from
#: a 5 degree start tilt; :class:`Features` divides by them so that the inputs stay within ~+-1.
FEATURE_SCALES = np.array([3.0, 0.5, 30.0, 1000.0])
FEATURE_NAMES = ("tilt error", "its integral", "its rate", "encoder")


def read_observation(observation) -> tuple[float, float, float]:
    """The observation as (left_sensor cm, right_sensor cm, motor_encoder deg) floats.

    Raises:
        ValueError: not 3 finite numbers.
    """
    try:
        values = np.asarray(observation, dtype=float)
        valid = values.shape == (3,) and bool(np.all(np.isfinite(values)))
    except (TypeError, ValueError):
        valid = False
    if not valid:
        raise ValueError("the observation must be 3 finite numbers (left_sensor, right_sensor, "
                         f"motor_encoder), got {observation!r}")
    return float(values[0]), float(values[1]), float(values[2])


class RateOfChange:
    """Turns successive values into their rate of change, in units per second.

    The homework calls it ``SpeedMemory``; it tracks the rate of any quantity.

    Args:
        dt: seconds between two calls (default the robot's 20 ms control step).

    Raises:
        ValueError: dt is not a positive number.
    """

    def __init__(self, dt: float = PARAMS.control_dt):
        if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        self.dt = float(dt)
        self.previous: float | None = None

    def __call__(self, value: float) -> float:
        """(value - previous value) / dt; 0.0 on the first call after a reset."""
        value = float(value)
        rate = 0.0 if self.previous is None else (value - self.previous) / self.dt
        self.previous = value
        return rate

    def reset(self) -> None:
        """Forget the previous value (call at the start of every episode)."""
        self.previous = None


SpeedMemory = RateOfChange  # the homework's name


class TiltSignals:
    """Observation -> (error cm, integral cm s, rate cm/s, encoder deg); ``reset()`` before each
    episode. The integral is the running sum of ``error * dt`` including this step's error.

    Args:
        dt: the control step in seconds.
    """

    def __init__(self, dt: float = PARAMS.control_dt):
        self.rate = RateOfChange(dt)
        self.integral = 0.0

    @property
    def dt(self) -> float:
        return self.rate.dt

    def reset(self) -> None:
        """Clear the integral and the rate's memory."""
        self.integral = 0.0
        self.rate.reset()

    def __call__(self, observation) -> tuple[float, float, float, float]:
        """The four signals after this observation (validated by :func:`read_observation`)."""
        left, right, encoder = read_observation(observation)
        error = left - right
        self.integral += error * self.rate.dt
        return error, self.integral, self.rate(error), encoder


class Features:
    """Observation -> network input, float32 array (4,): :class:`TiltSignals` divided by
    :data:`FEATURE_SCALES`; ``reset()`` before each episode.

    While the robot is balanced the features are small (a few hundredths).
    """

    size = len(FEATURE_SCALES)

    def __init__(self, dt: float = PARAMS.control_dt):
        self.signals = TiltSignals(dt)

    def reset(self) -> None:
        """Forget the episode so far."""
        self.signals.reset()

    def __call__(self, observation) -> np.ndarray:
        return (np.array(self.signals(observation)) / FEATURE_SCALES).astype(np.float32)
