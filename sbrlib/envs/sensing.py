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

from sbrlib.core.validation import require_finite
from sbrlib.worlds.robot import PARAMS

#: Typical sizes of (error cm, integral cm s, rate cm/s, encoder deg) while the robot recovers from
#: a 5 degree start tilt; :class:`Features` divides by them so that the inputs stay within ~+-1.
FEATURE_SCALES = np.array([3.0, 0.5, 30.0, 1000.0])
FEATURE_NAMES = ("tilt error", "its integral", "its rate", "encoder")
_SCALES = tuple(FEATURE_SCALES.tolist())


def read_observation(observation) -> tuple[float, float, float]:
    """The observation as (left_sensor cm, right_sensor cm, motor_encoder deg) floats.

    Raises:
        ValueError: not 3 finite real numbers, a sensor reading outside the sensors' range
            [0, 50] cm or an encoder beyond +-1e30 degrees (no reading of the robot is; the
            features of a wild one would overflow).
    """
    if type(observation) is np.ndarray and observation.shape == (3,) and \
            observation.dtype.kind == "f":  # what the envs give, read at a tenth of the cost
        values = observation.tolist()
    else:
        try:
            values = require_finite("the observation", observation, (3,)).tolist()
        except ValueError:
            values = None
    if values is None or not _possible(*values):
        raise ValueError(f"the observation must be {_READINGS}, got {observation!r}")
    return tuple(values)


_MAX_ENCODER = 1e30  # degrees: far beyond any episode, and its feature still a float32
_READINGS = (f"3 finite numbers (left_sensor, right_sensor in [0, {PARAMS.sensor_range_cm:g}] "
             "cm, motor_encoder deg)")


def _possible(left, right, encoder):
    """Whether finite readings are ones the robot can give: each sensor within its range, the
    encoder within +-:data:`_MAX_ENCODER`. Floats give a bool, arrays one a reading."""
    top = PARAMS.sensor_range_cm
    return ((0.0 <= left) & (left <= top) & (0.0 <= right) & (right <= top)
            & (abs(encoder) < _MAX_ENCODER))


def _tilt(left, right, integral, dt: float):
    """One control step's tilt error (cm) and running integral (cm s, this step's error
    included), from the sensor readings and the integral so far: floats or arrays, the same
    float64 operations either way."""
    error = left - right
    return error, integral + error * dt


def _rate(value, previous, dt: float):
    """(value - previous) / dt: floats or arrays, the same float64 operations either way."""
    return (value - previous) / dt


def _readings(observations) -> np.ndarray | None:
    """Observations (k, 3) as floats, or None unless each row is what :func:`read_observation`
    accepts."""
    try:
        readings = require_finite("the observations", observations, (None, 3))
    except ValueError:
        return None
    return readings if _possible(*readings.T).all() else None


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
        rate = 0.0 if self.previous is None else _rate(value, self.previous, self.dt)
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
        return self.of_readings(*read_observation(observation))

    def of_readings(self, left: float, right: float, encoder: float
                    ) -> tuple[float, float, float, float]:
        """The four signals after an observation given as its three finite floats."""
        error, self.integral = _tilt(left, right, self.integral, self.rate.dt)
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
        return self.of_readings(*read_observation(observation))

    def of_readings(self, left: float, right: float, encoder: float) -> np.ndarray:
        """The features after an observation given as its three finite floats (what a robot's
        :meth:`~sbrlib.worlds.robot.Robot.step_readings` gives)."""
        error, integral, rate, encoder = self.signals.of_readings(left, right, encoder)
        # each a float64 division rounded to float32, as FEATURE_SCALES divides an array
        return np.array((error / _SCALES[0], integral / _SCALES[1], rate / _SCALES[2],
                         encoder / _SCALES[3]), dtype=np.float32)


class BatchFeatures:
    """:class:`Features` of many episodes played side by side, each known by an index (an int
    >= 0): each call takes the observations of some of them and returns, row for row, exactly
    what a :class:`Features` of that episode alone would (the same float64 operations,
    elementwise, in the same order). An index not seen before is a new episode, with no memory.

    Args:
        dt: the control step in seconds.
    """

    def __init__(self, dt: float = PARAMS.control_dt):
        self.dt = RateOfChange(dt).dt  # validated as the one-episode features validate it
        self.integral = np.zeros(0)  # by episode index
        self.previous = np.zeros(0)  # NaN: no previous error yet

    def __call__(self, observations, episodes) -> np.ndarray:
        """Observations (k, 3) of the episodes ``episodes`` (k distinct indices) -> features,
        float32 array (k, 4).

        Raises:
            ValueError: observations that are not (k, 3) finite numbers, or not one per index.
        """
        readings = _readings(observations)
        episodes = np.asarray(episodes)
        if readings is None or len(readings) != len(episodes):
            raise ValueError(f"the observations must be k rows of {_READINGS}, one per episode "
                             f"index, got {observations!r} for {len(episodes)} indices"[:400])
        if episodes.ndim != 1 or episodes.dtype.kind not in "iu" or not len(episodes) \
                or episodes.min() < 0 or len(np.unique(episodes)) != len(episodes):
            raise ValueError("the episodes must be one or more distinct integer indices >= 0, "
                             f"got {episodes!r}")
        known = len(self.integral)
        if episodes.max() >= known:  # new episodes: room for them, with no memory
            more = max(episodes.max() + 1, 2 * known) - known
            self.integral = np.concatenate([self.integral, np.zeros(more)])
            self.previous = np.concatenate([self.previous, np.full(more, np.nan)])
        error, integral = _tilt(readings[:, 0], readings[:, 1], self.integral[episodes], self.dt)
        previous = self.previous[episodes]
        rate = np.where(np.isnan(previous), 0.0, _rate(error, previous, self.dt))
        self.integral[episodes], self.previous[episodes] = integral, error
        signals = np.stack([error, integral, rate, readings[:, 2]], axis=1)
        return (signals / FEATURE_SCALES).astype(np.float32)
