"""The expert: a PID controller that balances the robot from its observation alone.

The error is the sensors' difference, ``e = left_sensor - right_sensor`` in cm (``30 tan(tilt)``:
positive when the robot leans right), and the motor command, in motor units, is

    command = kp * e  +  ki * (sum of e * dt)  +  kd * de/dt  +  ke * motor_encoder

clamped to the motor's [-70, 70]. ``de/dt`` comes from :class:`SpeedMemory` (the difference of two
successive errors over the 20 ms step); the encoder term keeps the robot from drifting away.

Why all three terms: the motor is speed-controlled, so the command sets how fast the wheel turns,
not how hard it pushes. Catching a fall needs the wheel to *accelerate* under the chassis while
the robot leans; the integral term does that (its command keeps growing while the tilt lasts).
The P and D terms shape how quickly and smoothly it does so; without the I term the robot falls.
"""

from __future__ import annotations

import math

import numpy as np

from sbrlib.robot import PARAMS


class SpeedMemory:
    """Turns successive values into their rate of change, in units per second.

    Args:
        dt: seconds between two calls (default the robot's 20 ms control step).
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


class Pid:
    """The expert policy: ``pid(observation) -> motor command``; ``reset()`` before each episode.

    Args:
        kp: motor units per cm of sensor difference.
        ki: motor units per cm s of accumulated difference.
        kd: motor units per cm/s of the difference's rate of change.
        ke: motor units per degree of the motor encoder.
        dt: the control step in seconds.
    """

    def __init__(self, kp: float = 20.0, ki: float = 100.0, kd: float = 1.0, ke: float = 0.05,
                 dt: float = PARAMS.control_dt):
        for name, gain in (("kp", kp), ("ki", ki), ("kd", kd), ("ke", ke)):
            if not isinstance(gain, int | float) or not math.isfinite(gain):
                raise ValueError(f"{name} must be a finite number, got {gain!r}")
        self.kp, self.ki, self.kd, self.ke = float(kp), float(ki), float(kd), float(ke)
        self.speed = SpeedMemory(dt)
        self.integral = 0.0

    def __repr__(self) -> str:
        return f"Pid(kp={self.kp:g}, ki={self.ki:g}, kd={self.kd:g}, ke={self.ke:g})"

    def reset(self) -> None:
        """Clear the integral and the speed memory."""
        self.integral = 0.0
        self.speed.reset()

    def __call__(self, observation) -> float:
        """The motor command for an observation (left_sensor cm, right_sensor cm, encoder deg)."""
        left, right, encoder = check_observation(observation)
        error = left - right
        self.integral += error * self.speed.dt
        command = (self.kp * error + self.ki * self.integral + self.kd * self.speed(error)
                   + self.ke * encoder)
        limit = PARAMS.max_motor_speed
        return min(max(command, -limit), limit)


def check_observation(observation) -> tuple[float, float, float]:
    """The observation as (left_sensor cm, right_sensor cm, motor_encoder deg) floats.

    Raises:
        ValueError: not 3 finite numbers.
    """
    values = np.asarray(observation, dtype=float)
    if values.shape != (3,) or not np.all(np.isfinite(values)):
        raise ValueError("the observation must be 3 finite numbers (left_sensor, right_sensor, "
                         f"motor_encoder), got {observation!r}")
    return float(values[0]), float(values[1]), float(values[2])
