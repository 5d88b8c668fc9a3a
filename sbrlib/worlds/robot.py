"""The self-balancing robot: a pymunk simulation, the physics behind every robot chapter.

The robot, seen from the side (x to the right, y up, SI units, gravity 9.81 m/s^2): a wheel of
radius 4 cm rolls on a flat floor; a chassis (a plank 30 cm wide and 4 cm thick, its centre 9 cm
above the axle) sits on the axle on a free pivot, so it is an inverted pendulum that falls unless
the wheel keeps driving under it. A velocity-controlled motor between chassis and wheel, with a
torque limit, turns the wheel. All numbers live in :class:`RobotParams`.

Action: the desired motor speed, a float, clamped to [-70, 70] motor units. One motor unit is
10 degrees per second of wheel rotation relative to the chassis (70 units = 700 deg/s = 12.2 rad/s,
0.49 m/s on the floor). Positive drives the wheel clockwise, so the robot rolls to the right.
The motor holds that speed as long as its torque limit (0.25 N m) allows.

Observation: ``(left_sensor, right_sensor, motor_encoder)``, no velocities.

- ``left_sensor``, ``right_sensor``: cm, readings of two downward-facing distance sensors at the
  bottom corners of the chassis (15 cm left and right of its centre), each the distance to the
  floor along the chassis' own "down" direction. With the axle at height ``h`` = 4 cm, a sensor
  at signed distance ``s`` (right positive) reads ``h / cos(tilt) + 7 cm - s tan(tilt)``: 11 cm
  each when level, less at the end nearer the floor, and
  ``tan(tilt) = (left_sensor - right_sensor) / 30 cm``. Readings are clipped to [0, 50] cm.
- ``motor_encoder``: degrees, the wheel's angle relative to the chassis, clockwise positive, 0 at
  reset, as a real encoder counts it (unbounded; 360 per turn).

Tilt: the chassis angle from upright, radians, positive when the robot leans to the right (its
right end nearer the floor).

Reward: 1 for every step after which the robot has not fallen, 0 for the step on which it falls
(:func:`reward`, the one place this rule is written).

Start state: at rest, upright wheel at x = 0, tilt drawn uniformly from [-5, 5] degrees.

Episode end: the robot has fallen when ``|tilt| > 30 degrees`` (before the chassis can touch the
floor, which happens near 39 degrees): the episode terminates. Otherwise it is cut off after 800
control steps (16 s at the 50 Hz control rate). One control step is 4 physics sub-steps of 5 ms.

``harder = True`` makes a harder robot: a second build of it, drawn anew at every reset (everything
else as above):

- slower gearbox: one motor unit turns the wheel at 5 degrees per second instead of 10, so the
  same command moves the robot half as fast (70 units = 350 deg/s, 0.24 m/s on the floor);
- sensor noise: Gaussian, standard deviation 0.15 cm, independent for each sensor and step,
  drawn from the reset's generator as the episode reaches it (:data:`NOISE_CHUNK` steps at a
  time, left then right), after the start tilt and the payload;
- payload: the chassis mass is scaled by a factor drawn from [0.7, 1.6].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from sbrlib.core.validation import require_flag, require_instance, require_number
from sbrlib.registration import ROBOT_STEPS

# steps and resets call chipmunk directly, through borrowed pointers (sbrlib.worlds.chipmunk says
# why)
from sbrlib.worlds.chipmunk import CopiedByReplay, lib, pointer

# what every control step calls, looked up once
_space_step, _get_angle, _get_position, _set_rate = (
    lib.cpSpaceStep, lib.cpBodyGetAngle, lib.cpBodyGetPosition, lib.cpSimpleMotorSetRate)

#: The harder robot's sensor noise is drawn this many steps at a time, as the episode reaches
#: them, from the reset's generator: a seeded episode sees the numbers that drawing all 801
#: steps' at reset gives, without the cost of drawing them for a robot that falls after 20.
#: (A reset that is not seeded goes on from what the generator has drawn so far, so the
#: episodes after it are not those that drawing all 801 steps gave: they are re-promised.)
NOISE_CHUNK = 16


@dataclass(frozen=True)
class RobotParams:
    """Every number of the simulated robot (SI units unless the name says otherwise)."""

    gravity: float = 9.81  # m/s^2
    wheel_radius: float = 0.04  # m
    wheel_mass: float = 0.15  # kg (both wheels of the real robot, seen from the side as one)
    chassis_width: float = 0.30  # m, the distance between the two sensors
    chassis_height: float = 0.04  # m
    chassis_lift: float = 0.09  # m, from the axle up to the chassis centre (its centre of mass)
    chassis_mass: float = 0.6  # kg
    friction: float = 1.0  # wheel on floor
    motor_max_torque: float = 0.25  # N m
    motor_unit_deg_per_s: float = 10.0  # deg/s of wheel speed (relative to chassis) per motor unit
    max_motor_speed: float = 70.0  # motor units: actions are clamped to [-70, 70]
    control_dt: float = 0.02  # s, one control step (50 Hz)
    substeps: int = 4  # physics steps per control step
    episode_steps: int = ROBOT_STEPS  # control steps
    max_tilt_deg: float = 30.0  # beyond this the robot has fallen
    initial_tilt_deg: float = 5.0  # reset draws the tilt from [-5, 5] degrees
    sensor_range_cm: float = 50.0  # readings are clipped to [0, 50] cm
    # harder = True
    harder_motor_unit_deg_per_s: float = 5.0  # the slower gearbox's deg/s per motor unit
    sensor_noise_cm: float = 0.15  # standard deviation
    mass_scale: tuple[float, float] = (0.7, 1.6)  # chassis mass factor drawn from this range


PARAMS = RobotParams()


class Robot(CopiedByReplay):
    """One simulated robot: the shared physics behind :class:`CartPole` and the gymnasium env.

    See the module docstring for the specification. ``reset(rng)`` must come before ``step``;
    ``harder`` and ``params`` take effect there. A seeded reset gives a bit-identical episode
    whatever ran before: the robot keeps one pymunk space, and a reset returns it exactly to the
    state of a freshly built one. A robot pickles and copies, mid-episode too, into one whose
    next steps are this one's (:class:`~sbrlib.worlds.chipmunk.CopiedByReplay`).

    Args:
        harder: the harder robot of the module docstring.
        params: the robot's numbers, default :data:`PARAMS`.
    """

    def __init__(self, harder: bool = False, params: RobotParams = PARAMS):
        self.harder = require_flag("harder", harder)
        self.params = require_instance("params", params, RobotParams)
        self.steps = 0
        self.fallen = False
        self.truncated = False  # the episode ended by the step limit, not by a fall
        self._space = None
        self._built_from = None  # the params the space was built from
        self._episode_steps = 0  # step() refuses until a reset is done
        self._start_state = None  # (tilt rad, chassis mass kg) of the last reset's start ...
        self._commands: list[float] = []  # ... and the motor commands since: what a copy replays

    _SPACE_STATE = ("_space", "_wheel", "_chassis", "_motor", "_cp_space", "_cp_wheel",
                    "_cp_tyre", "_cp_chassis", "_cp_pivot", "_cp_motor", "_built_from")

    # --- episode --------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator, tilt: float | None = None) -> np.ndarray:
        """Start an episode at rest; returns the observation, float array (3,).

        Args:
            rng: draws the start tilt (and, if harder, the payload, and then, as the episode
                reaches it, the sensor noise).
            tilt: start tilt in radians instead of a random one (for tests and pictures).
        """
        p = self.params
        if tilt is None:
            tilt = math.radians(uniform(rng, -p.initial_tilt_deg, p.initial_tilt_deg))
        else:
            tilt = self.check_tilt(tilt)
        self._episode_steps = 0  # step() refuses until this reset is done (even if interrupted)
        self.steps = 0
        mass = p.chassis_mass
        self._noise = None
        if self.harder:
            mass *= uniform(rng, *p.mass_scale)
            self._noise_rng = rng
            self._noise, self._noise_ends = [], 0  # the first chunk is drawn by observation()
        if self._built_from is not p:
            self._build_space()
        self._start(tilt, mass)
        self._start_state, self._commands = (tilt, mass), []
        self._rad_per_s_per_unit = math.radians(
            p.harder_motor_unit_deg_per_s if self.harder else p.motor_unit_deg_per_s)
        self._episode_steps = p.episode_steps
        self.fallen = self.truncated = False
        self.last_action = 0.0
        return self.observation()

    def step(self, action) -> tuple[np.ndarray, bool]:
        """Apply a motor command for one control step; returns (observation, fallen).

        Args:
            action: the motor command (see :func:`motor_command`).

        Raises:
            ValueError: the action is not a finite number (nothing changes).
            RuntimeError: no reset yet, or the episode is over (fallen or 800 steps).
        """
        readings, fallen = self.step_readings(action)
        return np.array(readings), fallen

    def step_readings(self, action) -> tuple[tuple[float, float, float], bool]:
        """:meth:`step`, the observation as its three floats (for code that reads them
        one by one, such as the features)."""
        if self.fallen or self.steps >= self._episode_steps:
            raise RuntimeError("call reset() before step()" if not self._episode_steps else
                               f"the episode is over ({self._end_reason()}); call reset() to "
                               "start a new one")
        self.last_action = command = motor_command(action, self._max_command)
        self._advance(command)
        self._commands.append(command)
        self.steps += 1
        angle = _get_angle(self._cp_chassis)
        self.fallen = fallen = abs(angle) > self._max_tilt
        self.truncated = not fallen and self.steps >= self._episode_steps
        return self._observe(angle), fallen

    def _advance(self, command: float) -> None:
        """The physics of one control step at a motor command already checked."""
        _set_rate(self._cp_motor, command * self._rad_per_s_per_unit)
        # (what Space.step adds, deferred adds and removes and post-step callbacks, is unused here)
        space, dt = self._cp_space, self._dt
        for _ in self._substeps:
            _space_step(space, dt)

    def _replay(self) -> None:
        """The space of a copy: built, started as the last reset started and driven by the
        commands since (the readings, the noise and the counts came with the copy)."""
        self._space = self._built_from = None
        if self._start_state is not None:
            self._build_space()
            self._start(*self._start_state)
            self._commands = list(self._commands)  # its own, also for a shallow copy
            for command in self._commands:
                self._advance(command)

    def check_tilt(self, tilt) -> float:
        """A start tilt given by hand as a float: radians, positive leaning right, finite and
        within +-``max_tilt_deg``; checks only, changes nothing.

        Raises:
            ValueError: anything else.
        """
        top = math.radians(self.params.max_tilt_deg)
        return require_number("tilt (radians)", tilt, -top, top)

    @property
    def started(self) -> bool:
        """True once a reset has placed the robot (its state and drawing exist)."""
        return self._start_state is not None

    @property
    def reward(self) -> float:
        """The reward of the last step: :func:`reward` of :attr:`fallen`."""
        return reward(self.fallen)

    @property
    def done(self) -> bool:
        """True once the robot has fallen or the episode has run its 800 steps."""
        return self.fallen or self.steps >= self.params.episode_steps

    def _end_reason(self) -> str:
        return "the robot fell" if self.fallen else f"{self.params.episode_steps} steps are done"

    # --- state ----------------------------------------------------------------------------
    def observation(self) -> np.ndarray:
        """(left_sensor cm, right_sensor cm, motor_encoder deg): a float array of shape (3,)."""
        return np.array(self._observe(lib.cpBodyGetAngle(self._cp_chassis)))

    def _observe(self, angle: float) -> tuple[float, float, float]:
        """The observation's three numbers, given the chassis angle (read once per step)."""
        left, right = self._true_readings(angle)
        if self._noise is not None:
            if self.steps >= self._noise_ends:
                self._draw_noise()
            k = 2 * (self.steps + NOISE_CHUNK - self._noise_ends)
            left += self._noise[k]
            right += self._noise[k + 1]
        top = self._sensor_range_cm
        # min(max(reading, 0.0), top) without the cost of two calls
        return (0.0 if left < 0.0 else top if left > top else left,
                0.0 if right < 0.0 else top if right > top else right,
                math.degrees(angle - _get_angle(self._cp_wheel)))

    def _draw_noise(self) -> None:
        """The sensor noise of the next :data:`NOISE_CHUNK` steps: [2k], [2k + 1] are the left
        and right noise of the chunk's k-th step."""
        noise = self._noise_rng.normal(0.0, self.params.sensor_noise_cm, size=2 * NOISE_CHUNK)
        self._noise = noise.tolist()
        self._noise_ends += NOISE_CHUNK

    def sensor_readings(self) -> tuple[float, float]:
        """The true (noise-free) distances in cm from the two sensors to the floor."""
        return self._true_readings(lib.cpBodyGetAngle(self._cp_chassis))

    def _true_readings(self, angle: float) -> tuple[float, float]:
        """:meth:`sensor_readings`, given the chassis angle."""
        cos, sin = math.cos(angle), math.sin(angle)
        centre_y = _get_position(self._cp_chassis).y
        # sensor at chassis-local (-+half_w, -half_h); its height over cos = range along "down"
        across, down = self._half_width * sin, self._half_height * cos
        left = (centre_y - across - down) / cos
        right = (centre_y + across - down) / cos
        return 100.0 * left, 100.0 * right

    def encoder(self) -> float:
        """Wheel angle relative to the chassis, degrees, clockwise positive."""
        return math.degrees(self._chassis.angle - self._wheel.angle)

    @property
    def tilt(self) -> float:
        """Radians from upright, positive leaning right."""
        return -self._chassis.angle

    @property
    def x(self) -> float:
        """Axle position along the floor, m (0 at reset)."""
        return self._wheel.position.x

    @property
    def wheel_angle(self) -> float:
        """The wheel's absolute angle, radians, clockwise positive (for drawing its spokes)."""
        return -self._wheel.angle

    # --- physics --------------------------------------------------------------------------
    def _build_space(self) -> None:
        """The space, its bodies, shapes and joints; :meth:`_start` places them."""
        p = self.params
        space = pymunk.Space()
        space.gravity = (0.0, -p.gravity)
        space.collision_slop = 1e-4  # the default 0.1 would let the wheel sink 10 cm
        floor = pymunk.Segment(space.static_body, (-1e4, 0.0), (1e4, 0.0), 0.0)
        floor.friction = p.friction

        r = p.wheel_radius
        wheel = pymunk.Body(p.wheel_mass, pymunk.moment_for_circle(p.wheel_mass, 0.0, r))
        tyre = pymunk.Circle(wheel, r)
        tyre.friction = p.friction

        # The chassis never touches anything before it counts as fallen: it needs no shape.
        size = (p.chassis_width, p.chassis_height)
        chassis = pymunk.Body(p.chassis_mass, pymunk.moment_for_box(p.chassis_mass, size))

        pivot = pymunk.PivotJoint(chassis, wheel, (0.0, r))  # its anchors are set at reset
        motor = pymunk.SimpleMotor(chassis, wheel, 0.0)  # chassis.w - wheel.w = rate
        motor.max_force = p.motor_max_torque
        space.add(floor, wheel, tyre, chassis, pivot, motor)

        # The space holds (and pymunk frees) everything in it; the robot borrows C pointers. One
        # assignment stores the objects and the pointers, so an interrupt never leaves them apart.
        pointers = tuple(map(pointer, (space, wheel, tyre, chassis, pivot, motor)))
        (self._space, self._wheel, self._chassis, self._motor,
         (self._cp_space, self._cp_wheel, self._cp_tyre, self._cp_chassis, self._cp_pivot,
          self._cp_motor)) = space, wheel, chassis, motor, pointers
        self._dt = p.control_dt / p.substeps
        self._substeps = range(p.substeps)
        self._max_command = p.max_motor_speed
        self._max_tilt = math.radians(p.max_tilt_deg)
        self._half_width, self._half_height = p.chassis_width / 2, p.chassis_height / 2
        self._sensor_range_cm = p.sensor_range_cm
        self._built_from = p

    def _start(self, tilt: float, chassis_mass: float) -> None:
        """Put the robot at rest at ``tilt``, in a space left exactly as a new build would be.

        Every number chipmunk carries from one step to the next is reset: through its setter
        (positions, angles, velocities, the chassis' mass; the pivot's anchors, which a new joint
        computes from where the bodies are), or else by one step taken with the tyre out of the
        space and the joints at max_force 0. Taking the tyre out drops its cached contact, so the
        step adds no contact impulses; the step zeroes the forces and the contact bias velocities
        as it integrates; and max_force 0 clamps the joints' accumulated impulses to zero (the
        pivot's to a zero of either sign, which changes no later velocity). Rebuilding the space
        costs ~6x as much, and a robot falling under random actions resets every ~25 steps.
        """
        p = self.params
        space, wheel, chassis, pivot, motor = (
            self._cp_space, self._cp_wheel, self._cp_chassis, self._cp_pivot, self._cp_motor)
        lib.cpSpaceRemoveShape(space, self._cp_tyre)
        try:
            lib.cpConstraintSetMaxForce(pivot, 0.0)
            lib.cpConstraintSetMaxForce(motor, 0.0)
            lib.cpSpaceStep(space, self._dt)
            lib.cpConstraintSetMaxForce(pivot, math.inf)
            lib.cpConstraintSetMaxForce(motor, p.motor_max_torque)
            lib.cpSimpleMotorSetRate(motor, 0.0)

            # in the order a new build sets them, which can matter to the last bit
            r = p.wheel_radius
            lib.cpBodySetPosition(wheel, (0.0, r))
            lib.cpBodySetAngle(wheel, -tilt)  # the encoder reads 0 at reset
            lib.cpBodySetVelocity(wheel, (0.0, 0.0))
            lib.cpBodySetAngularVelocity(wheel, 0.0)
            lib.cpBodySetMass(chassis, chassis_mass)
            lib.cpBodySetMoment(chassis, lib.cpMomentForBox(chassis_mass, p.chassis_width,
                                                            p.chassis_height))
            lib.cpBodySetAngle(chassis, -tilt)
            lib.cpBodySetPosition(chassis, (p.chassis_lift * math.sin(tilt),
                                            r + p.chassis_lift * math.cos(tilt)))
            lib.cpBodySetVelocity(chassis, (0.0, 0.0))
            lib.cpBodySetAngularVelocity(chassis, 0.0)
            lib.cpPivotJointSetAnchorA(pivot, lib.cpBodyWorldToLocal(chassis, (0.0, r)))
            lib.cpPivotJointSetAnchorB(pivot, lib.cpBodyWorldToLocal(wheel, (0.0, r)))
        finally:  # pymunk never saw the tyre leave: it must be back whatever happens
            lib.cpSpaceAddShape(space, self._cp_tyre)


def uniform(rng: np.random.Generator, low: float, high: float) -> float:
    """``rng.uniform(low, high)``: the same draw and the same number, at a third of the cost."""
    return low + (high - low) * rng.random()


def reward(fallen: bool) -> float:
    """The reward of one control step: 1.0 while the robot is up, 0.0 on the step it falls."""
    return 0.0 if fallen else 1.0


def motor_command(action, limit: float = PARAMS.max_motor_speed) -> float:
    """The action as a motor command: a float clamped to [-limit, limit].

    Accepts a Python or numpy number, or an array holding exactly one; an integer of any size is
    clamped like a float.

    Raises:
        ValueError: the action is not one finite real number (a bool, a string, None, NaN, an
            array of another size).
    """
    if type(action) is not float:
        # the common cases first, gymnasium's float32 array of shape (1,) and numpy floats:
        # .item() turns a numpy number into a Python one, a float exactly
        one_number = (type(action) is np.ndarray and action.size == 1
                      or isinstance(action, np.generic))
        item = action.item() if one_number else action
        if type(item) is float:
            action = item
        elif type(item) is int:  # of any size: Python compares it exactly, so 10**400 clamps
            return float(-limit if item < -limit else limit if item > limit else item)
        else:
            try:
                values = np.asarray(action) if not isinstance(action, str | bytes) else None
            except ValueError:  # ragged nesting
                values = None
            if values is None or values.dtype.kind not in "iuf":  # bools, strings, None, objects
                raise ValueError(f"the action must be a number in [-{limit:g}, {limit:g}], "
                                 f"got {action!r}")
            values = values.astype(float).reshape(-1)
            if values.size != 1:
                raise ValueError(f"the action must be one number, got shape {np.shape(action)}")
            action = float(values[0])
    if not math.isfinite(action):
        raise ValueError(f"the action must be a finite number in [-{limit:g}, {limit:g}], "
                         f"got {action!r}")
    return -limit if action < -limit else limit if action > limit else action
