"""The expert: a PID controller that balances the robot from its observation alone.

With the signals of :class:`sbrlib.envs.sensing.TiltSignals` (tilt error ``e`` in cm, its integral,
its rate, the encoder), the motor command in motor units is

    command = kp * e  +  ki * (sum of e * dt)  +  kd * de/dt  +  ke * motor_encoder

clamped to the motor's [-70, 70]. The encoder term keeps the robot from drifting away.

Why all three terms: the motor is speed-controlled, so the command sets how fast the wheel turns,
not how hard it pushes. Catching a fall needs the wheel to *accelerate* under the chassis while
the robot leans; the integral term does that (its command keeps growing while the tilt lasts).
The P and D terms shape how quickly and smoothly it does so; without the I term the robot falls.
"""

from __future__ import annotations

from sbrlib.core.validation import require_number
from sbrlib.envs.sensing import TiltSignals
from sbrlib.worlds.robot import PARAMS


class Pid:
    """The expert policy: ``pid(observation) -> motor command``; ``reset()`` before each episode.

    Args:
        kp: motor units per cm of sensor difference.
        ki: motor units per cm s of accumulated difference.
        kd: motor units per cm/s of the difference's rate of change.
        ke: motor units per degree of the motor encoder.
        dt: the control step in seconds.

    Raises:
        ValueError: a gain that is not a finite real number.
    """

    def __init__(self, kp: float = 20.0, ki: float = 100.0, kd: float = 1.0, ke: float = 0.05,
                 dt: float = PARAMS.control_dt):
        self.kp, self.ki, self.kd, self.ke = (require_number(name, gain) for name, gain in
                                              (("kp", kp), ("ki", ki), ("kd", kd), ("ke", ke)))
        self.signals = TiltSignals(dt)

    def __repr__(self) -> str:
        return f"Pid(kp={self.kp:g}, ki={self.ki:g}, kd={self.kd:g}, ke={self.ke:g})"

    def reset(self) -> None:
        """Clear the integral and the rate's memory."""
        self.signals.reset()

    def __call__(self, observation) -> float:
        """The motor command for an observation (left_sensor cm, right_sensor cm, encoder deg).

        Raises:
            ValueError: the observation is not 3 finite numbers.
        """
        error, integral, rate, encoder = self.signals(observation)
        command = self.kp * error + self.ki * integral + self.kd * rate + self.ke * encoder
        limit = PARAMS.max_motor_speed
        return min(max(command, -limit), limit)
