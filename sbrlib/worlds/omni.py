"""The three-wheeled omni robot chasing a ball: a top-view pymunk simulation of a walled arena.

Seen from above (SI units: metres, seconds, radians; x to the right, y up, the origin at the
arena's centre, angles counter-clockwise from +x): a square arena 4 m wide, walled on all four
sides; a round robot of radius 15 cm on three omni wheels; a ball of radius 5 cm that either lies
still or rolls at a constant speed and bounces off the walls. There is no gravity in the plane and
no friction: the wheels' grip is modelled by the kinematics below, not by forces. All numbers live
in :class:`OmniParams`.

Action: three wheel speeds ``u = (u0, u1, u2)``, each in [-1, 1] (a wheel speed outside that range,
or a non-finite one, raises ``ValueError``). Wheel i sits 12 cm from the robot's centre at angle
``alpha_i = (0, 120, 240)`` degrees from its heading and rolls along the tangent (``alpha_i`` +
90 degrees); speed ``u_i`` moves its rim at ``u_i * 2 m/s``. An omni wheel rolls freely sideways,
so the three rims fix the body's velocity (the "kiwi drive"): with (vx, vy) the robot's velocity in
its own frame (vx forward, vy to its left, m/s), omega its spin (rad/s, counter-clockwise) and
L = 0.12 m, every rim speed is ``s * u_i = -sin(alpha_i) vx + cos(alpha_i) vy + L omega``, which
:func:`body_velocity` solves:

    vx = s (u2 - u1) / sqrt(3),   vy = s (2 u0 - u1 - u2) / 3,   omega = s (u0 + u1 + u2) / (3 L).

The course's 27 discrete actions (the report's) set every wheel to -0.5, 0 or 0.5
(:data:`ACTIONS`, in ``itertools.product`` order). Six of them drive without turning, at
``2 / sqrt(3) = 1.15 m/s`` in six directions 60 degrees apart, forward (``(0, -0.5, 0.5)``)
among them; ``(0.5, 0.5, 0.5)`` spins on the spot at 8.3 rad/s, 48 degrees per control step.

Observation, :meth:`OmniArena.observation`, 7 floats:

    ====  ==============================  =====  ============================
    0, 1  robot x, y (its centre)         m      [-2, 2] (the walls keep it in)
    2     robot heading                   rad    [-pi, pi), 0 facing +x
    3, 4  ball x, y (its centre)          m      [-2, 2]
    5, 6  ball velocity vx, vy            m/s    [-0.7, 0.7] (0 for a fixed ball)
    ====  ==============================  =====  ============================

Rewards (what :mod:`sbrlib.envs.omni` pays; the numbers are here): +10 on the step that catches
the ball, -0.01 on every other step. The report's shaping, an option there, is documented there.

Start state: the robot's centre uniform in the square 25 cm or more inside the walls
([-1.75, 1.75] m in x and y), its heading uniform in [-pi, pi); the ball's centre uniform in the
same square, drawn again until it is at least 0.5 m from the robot's; a moving ball gets a speed
uniform in [0.3, 0.7] m/s (the robot is always faster) and a direction uniform in [-pi, pi).

Episode end: the robot catches the ball when their centres come within 20 cm (they touch; the
ball and the robot do not push each other, and the catch is checked after every physics sub-step
so that a fast pass cannot skip it): the episode terminates. Otherwise it is cut off after 1000
control steps (100 s at the 10 Hz control rate). One control step is 2 physics sub-steps of 50 ms.

Physics: the robot is a pymunk circle whose velocity is set at every control step to the one that
carries it along the chord of the exact arc of its constant body-frame velocity over the step (so
away from the walls the pose after each step is exact, whatever the spin). A wall stops the part of
the motion into it: the chord is cut off where the robot's edge meets the wall's face, so the
robot stops there (no bounce) and slides along the wall with the rest of its motion. The ball is a
pymunk circle that bounces off the walls elastically (pymunk's contact, elasticity 1, no friction)
and keeps its speed exactly (it is renormalised after every step). pymunk resolves a bounce at the
end of the 50 ms sub-step in which the ball reaches the wall, so after a bounce the ball may trail
the exact mirror path by up to 2 x 0.7 m/s x 50 ms = 7 cm. The space is rebuilt at every reset,
so a seeded reset gives a bit-identical episode.

Why these numbers: a robot of 30 cm across on wheels 12 cm out is a common small kiwi-drive
build. The control step is the report's ``dt = 0.1``, so its 1000-step cap is 100 s. With rims at
2 m/s per unit of wheel speed, the report's speeds of +-0.5 drive the robot at 1.15 m/s, faster
than the fastest ball (0.7 m/s), so every ball can be caught; the ball's speed range makes its
velocity components spread over [-0.7, 0.7] m/s, so that the report's velocity bins at +-0.5 m/s
(Q2) all occur. In a 4 m arena the robot crosses the floor in about 3.5 s (35 steps): a policy
that heads for the ball needs a few tens of steps, one that does not uses up the 1000. The catch
is the touch of the two bodies (15 + 5 cm), as the report's ``distance <= ROBOT_RADIUS`` test
roughly is.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pymunk

from sbrlib.core.validation import require_flag, require_instance, require_number
from sbrlib.registration import OMNI_STEPS
from sbrlib.worlds.chipmunk import CopiedByReplay, lib, pointer


@dataclass(frozen=True)
class OmniParams:
    """Every number of the ball chase (SI units unless the name says otherwise)."""

    # arena
    arena_size: float = 4.0  # m, the side of the square inside the walls
    wall_thickness: float = 0.2  # m (thick walls: a sub-step never carries anything through one)
    # robot
    robot_radius: float = 0.15  # m
    robot_mass: float = 2.0  # kg (only for contacts with the walls)
    wheel_distance: float = 0.12  # m, from the robot's centre to each wheel's contact point
    wheel_angles_deg: tuple[float, float, float] = (0.0, 120.0, 240.0)  # from the heading
    wheel_speed_scale: float = 2.0  # m/s of rim speed per unit of wheel speed
    max_wheel_speed: float = 1.0  # wheel speeds lie in [-1, 1]
    action_levels: tuple[float, float, float] = (-0.5, 0.0, 0.5)  # the report's discrete speeds
    # ball
    ball_radius: float = 0.05  # m
    ball_mass: float = 0.06  # kg
    ball_speed: tuple[float, float] = (0.3, 0.7)  # m/s, a moving ball's speed is drawn from this
    # task
    catch_distance: float = 0.20  # m between centres: robot_radius + ball_radius, they touch
    start_margin: float = 0.25  # m, start positions lie at least this far inside the walls
    min_start_distance: float = 0.5  # m between the robot's and the ball's start centres
    control_dt: float = 0.1  # s, one control step (10 Hz, the report's dt)
    substeps: int = 2  # physics steps per control step
    episode_steps: int = OMNI_STEPS  # control steps (the report's cap)
    catch_reward: float = 10.0
    step_reward: float = -0.01  # every step that does not catch the ball
    approach_reward: float = 0.1  # the report's shaping bonus (sbrlib.envs.omni, shaping=True)

    @property
    def half(self) -> float:
        """Half the arena's side: the walls' inner faces are at x, y = +-half."""
        return self.arena_size / 2


PARAMS = OmniParams()

#: The 27 discrete actions: every wheel at -0.5, 0 or 0.5, in ``itertools.product`` order (the
#: report's ``list(product((-0.5, 0.0, 0.5), repeat=3))``): index 0 is (-0.5, -0.5, -0.5),
#: index 13 is (0, 0, 0), index 26 is (0.5, 0.5, 0.5).
ACTIONS: tuple[tuple[float, float, float], ...] = tuple(
    itertools.product(PARAMS.action_levels, repeat=3))


def _kinematics_matrix(params: OmniParams) -> np.ndarray:
    """J with rim speeds (m/s) = J @ (vx, vy, omega): row i = (-sin a_i, cos a_i, L)."""
    a = np.radians(params.wheel_angles_deg)
    return np.column_stack([-np.sin(a), np.cos(a), np.full(3, params.wheel_distance)])


def check_wheel_speeds(wheel_speeds, limit: float = PARAMS.max_wheel_speed) -> np.ndarray:
    """``wheel_speeds`` as a float array (3,); ValueError unless 3 real, finite numbers in
    [-limit, limit] (:func:`sbrlib.core.validation.require_number`: not bools, strings or None)."""
    if isinstance(wheel_speeds, str | bytes) or np.ndim(wheel_speeds) != 1 \
            or len(wheel_speeds) != 3:
        raise ValueError(f"wheel speeds must be 3 numbers (one per wheel) in [-{limit:g}, "
                         f"{limit:g}], got {wheel_speeds!r}")
    return np.array([require_number(f"wheel speed {i}", u, -limit, limit)
                     for i, u in enumerate(wheel_speeds)])


def body_velocity(wheel_speeds, params: OmniParams = PARAMS) -> np.ndarray:
    """Kiwi-drive forward kinematics: wheel speeds (3,) in [-1, 1] -> (vx, vy, omega).

    (vx, vy) is the robot's velocity in its own frame (m/s, vx forward, vy to its left) and omega
    its spin (rad/s, counter-clockwise). Each wheel's rim speed ``scale * u_i`` must equal the
    body's speed at that wheel along its rolling direction, ``-sin(a_i) vx + cos(a_i) vy +
    L omega``; three wheels, three unknowns, one solution.

    Raises:
        ValueError: not 3 finite numbers in [-1, 1].
    """
    u = check_wheel_speeds(wheel_speeds, params.max_wheel_speed)
    return np.linalg.solve(_kinematics_matrix(params), params.wheel_speed_scale * u)


def wheel_speeds_for(vx: float, vy: float, omega: float, params: OmniParams = PARAMS) -> np.ndarray:
    """Inverse kinematics: the wheel speeds (3,) that drive the body at (vx, vy, omega).

    The result may lie outside [-1, 1] if the robot cannot go that fast.
    """
    return _kinematics_matrix(params) @ np.array([vx, vy, omega], dtype=float) / \
        params.wheel_speed_scale


def arc_step(vx: float, vy: float, omega: float, dt: float) -> tuple[float, float, float]:
    """Where a constant body-frame velocity carries the robot in ``dt`` seconds.

    Returns (forward m, left m, turn rad), the displacement in the robot's frame at the start of
    the step: integrating the world velocity R(omega t) (vx, vy) from 0 to dt gives
    ``((sin w vx - (1 - cos w) vy) / omega, ((1 - cos w) vx + sin w vy) / omega)`` with
    w = omega dt, and (vx dt, vy dt) in the limit omega -> 0.
    """
    w = omega * dt
    if abs(w) < 1e-9:
        return vx * dt, vy * dt, w
    sin, one_minus_cos = math.sin(w), 1.0 - math.cos(w)
    return ((sin * vx - one_minus_cos * vy) / omega, (one_minus_cos * vx + sin * vy) / omega, w)


def _numbers(name: str, values, form: str) -> tuple[float, ...]:
    """``values`` as a tuple of finite floats of the length of ``form``; ValueError otherwise."""
    size = form.count(",") + 1
    if isinstance(values, str | bytes) or np.ndim(values) != 1 or len(values) != size:
        raise ValueError(f"{name} must be {form}, got {values!r}")
    return tuple(require_number(f"{name}[{i}]", v) for i, v in enumerate(values))


def wrap_angle(angle: float) -> float:
    """The angle in [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class Move:
    """One control step of given wheel speeds, precomputed: the body-frame displacement
    (forward, left, m) and turn (rad) of :func:`arc_step`, and the spin omega (rad/s)."""

    wheel_speeds: tuple[float, float, float]
    forward: float
    left: float
    turn: float
    omega: float


class OmniArena(CopiedByReplay):
    """The arena, the robot and the ball: the physics behind ``sbrlib/BallChase-v0``.

    See the module docstring for the specification. ``reset(rng)`` must come before ``step``;
    the pymunk space is rebuilt at every reset. An arena pickles and copies, mid-episode too,
    into one whose next steps are this one's (:class:`~sbrlib.worlds.chipmunk.CopiedByReplay`).

    Args:
        moving_ball: the ball rolls (and bounces); otherwise it lies still.
        params: the numbers, default :data:`PARAMS`.
    """

    def __init__(self, moving_ball: bool = False, params: OmniParams = PARAMS):
        self.moving_ball = require_flag("moving_ball", moving_ball)
        self.params = require_instance("params", params, OmniParams)
        self.steps = 0
        self.caught = False
        self._space = None
        self._episode_steps = 0  # advance() refuses until a reset is done
        self._moves: dict[tuple[float, float, float], Move] = {}
        self._start_state = None  # (robot pose, ball position, ball velocity) of the last reset
        self._moves_taken: list[Move] = []  # ... and the steps since: what a copy replays

    _SPACE_STATE = ("_space", "_cp_space", "_cp_robot", "_cp_ball", "_robot_xy", "_ball_xy")

    # --- episode --------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator, robot_pose=None, ball_position=None,
              ball_velocity=None) -> np.ndarray:
        """Start an episode; returns the observation, float array (7,).

        Args:
            rng: draws whatever is not given (see the module docstring for the distributions).
            robot_pose: (x m, y m, heading rad) instead of a random one.
            ball_position: (x m, y m) instead of a random one.
            ball_velocity: (vx, vy) m/s instead of a random one (a moving ball only).

        Raises:
            ValueError: see :meth:`check_start` (before anything is drawn or changed).
        """
        robot_pose, ball_position, ball_velocity = self.check_start(robot_pose, ball_position,
                                                                    ball_velocity)
        p = self.params
        lo, hi = -p.half + p.start_margin, p.half - p.start_margin
        while robot_pose is None:
            robot_pose = (rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi))
            if ball_position is not None and math.dist(ball_position, robot_pose[:2]) < \
                    p.min_start_distance:
                robot_pose = None  # too near a ball placed by hand: drawn again
        while ball_position is None:
            ball_position = (rng.uniform(lo, hi), rng.uniform(lo, hi))
            if math.dist(ball_position, robot_pose[:2]) < p.min_start_distance:
                ball_position = None
        if not self.moving_ball:
            ball_velocity = (0.0, 0.0)
        elif ball_velocity is None:
            speed, direction = rng.uniform(*p.ball_speed), rng.uniform(-math.pi, math.pi)
            ball_velocity = (speed * math.cos(direction), speed * math.sin(direction))
        self._episode_steps = 0  # even if this reset is interrupted from here on
        self._start_state = None
        self._start(robot_pose, ball_position, ball_velocity)
        self._episode_steps = p.episode_steps
        return self.observation()

    def _start(self, robot_pose, ball_position, ball_velocity) -> None:
        """A new space with the robot and the ball at this start, before the first step."""
        self._build_space(robot_pose, ball_position, ball_velocity)
        self._ball_speed = math.hypot(*ball_velocity)
        self.steps = 0
        self.caught = False
        self._start_state, self._moves_taken = (robot_pose, ball_position, ball_velocity), []

    def _replay(self) -> None:
        """The space of a copy: started as the last reset started and driven by the moves
        since."""
        self._space = None
        if self._start_state is not None:
            moves, episode_steps = self._moves_taken, self._episode_steps
            self._episode_steps = self.params.episode_steps
            self._start(*self._start_state)
            for move in moves:
                self.advance(move)
            self._episode_steps = episode_steps

    @property
    def started(self) -> bool:
        """True once a reset has placed the robot and the ball (their state exists)."""
        return self._start_state is not None

    def check_start(self, robot_pose=None, ball_position=None, ball_velocity=None):
        """The given parts of a start (see :meth:`reset`) as tuples of floats, None where not
        given; draws nothing and changes nothing.

        Raises:
            ValueError: a part that is not that many finite numbers, a position outside the
                arena or overlapping the wall, a ball already caught by the robot, a velocity for
                a fixed ball or one faster than the ball's top speed.
        """
        p = self.params
        if robot_pose is not None:
            robot_pose = _numbers("robot_pose", robot_pose, "(x m, y m, heading rad)")
            self._check_inside("robot_pose", robot_pose[:2], p.robot_radius)
        if ball_position is not None:
            ball_position = _numbers("ball_position", ball_position, "(x m, y m)")
            self._check_inside("ball_position", ball_position, p.ball_radius)
        if robot_pose is not None and ball_position is not None and \
                math.dist(ball_position, robot_pose[:2]) <= p.catch_distance:
            raise ValueError(f"the ball starts caught: its centre must lie more than "
                             f"{p.catch_distance} m from the robot's")
        if ball_velocity is not None:
            if not self.moving_ball:
                raise ValueError("ball_velocity: a fixed ball does not move (make it with "
                                 f"moving_ball=True), got {ball_velocity!r}")
            ball_velocity = _numbers("ball_velocity", ball_velocity, "(vx m/s, vy m/s)")
            if not math.hypot(*ball_velocity) <= p.ball_speed[1] + 1e-12:
                raise ValueError(f"ball_velocity must be at most {p.ball_speed[1]} m/s fast, "
                                 f"got {ball_velocity}")
        return robot_pose, ball_position, ball_velocity

    def _check_inside(self, name: str, xy, radius: float) -> None:
        room = self.params.half - radius
        if len(xy) != 2 or not all(math.isfinite(v) and abs(v) <= room for v in xy):
            raise ValueError(f"{name}: the centre must lie within +-{room:g} m (inside the walls), "
                             f"got {tuple(xy)}")

    def move_for(self, wheel_speeds) -> Move:
        """The :class:`Move` of these wheel speeds (validated once, then cached)."""
        key = tuple(float(v) for v in check_wheel_speeds(wheel_speeds, self.params.max_wheel_speed))
        move = self._moves.get(key)
        if move is None:
            vx, vy, omega = body_velocity(key, self.params)
            move = Move(key, *arc_step(vx, vy, omega, self.params.control_dt), omega=omega)
            if len(self._moves) < 1024:
                self._moves[key] = move
        return move

    def step(self, wheel_speeds) -> tuple[np.ndarray, bool]:
        """Drive the wheels at ``wheel_speeds`` (3 numbers in [-1, 1]) for one 0.1 s control step;
        returns (observation, caught).

        Raises:
            ValueError: bad wheel speeds (nothing changes).
            RuntimeError: no reset yet, or the episode is over (caught or 1000 steps).
        """
        caught = self.advance(self.move_for(wheel_speeds))
        return self.observation(), caught

    def advance(self, move: Move) -> bool:
        """One control step of a precomputed :class:`Move` (what :meth:`step` does after
        validating the wheel speeds); returns True if it caught the ball. Fast: no array is
        made (``observation()`` makes one)."""
        if self.caught or self.steps >= self._episode_steps:
            raise RuntimeError("call reset() before step()" if not self._episode_steps else
                               f"the episode is over ({self._end_reason()}); call reset() to "
                               "start a new one")
        robot, ball = self._cp_robot, self._cp_ball
        cos, sin = math.cos(self._heading), math.sin(self._heading)
        # the chord of the arc, travelled at constant speed, ends exactly where the arc does;
        # the part of it that would carry the robot into a wall is cut off at the wall's face
        x, y, room = self._robot_xy.x, self._robot_xy.y, self._room
        to_x = min(max(x + cos * move.forward - sin * move.left, -room), room)
        to_y = min(max(y + sin * move.forward + cos * move.left, -room), room)
        lib.cpBodySetVelocity(robot, ((to_x - x) * self._rate, (to_y - y) * self._rate))
        if move.omega != self._omega:
            lib.cpBodySetAngularVelocity(robot, move.omega)
            self._omega = move.omega
        space, dt, reach = self._cp_space, self._dt, self._catch_squared
        for _ in range(self.params.substeps):
            lib.cpSpaceStep(space, dt)
            r, b = lib.cpBodyGetPosition(robot), lib.cpBodyGetPosition(ball)
            if (r.x - b.x) ** 2 + (r.y - b.y) ** 2 <= reach:
                self.caught = True
                break
        self._robot_xy, self._ball_xy = r, b
        self._heading = lib.cpBodyGetAngle(robot)
        if self._ball_speed > 0.0:
            v = lib.cpBodyGetVelocity(ball)
            scale = self._ball_speed / math.hypot(v.x, v.y)
            self._ball_v = (v.x * scale, v.y * scale)
            if scale != 1.0:  # after a bounce: keep the speed exactly
                lib.cpBodySetVelocity(ball, self._ball_v)
        self._moves_taken.append(move)
        self.steps += 1
        return self.caught

    def state(self) -> tuple[float, float, float, float, float, float, float]:
        """(robot x, y m, heading rad in [-pi, pi), ball x, y m, ball vx, vy m/s) as floats."""
        r, b, v = self._robot_xy, self._ball_xy, self._ball_v
        heading = wrap_angle(self._heading)
        return (r.x, r.y, heading, b.x, b.y, v[0], v[1])

    def observation(self) -> np.ndarray:
        """:meth:`state` as a float64 array (7,) (the module docstring's observation)."""
        return np.array(self.state())

    @property
    def done(self) -> bool:
        """True once the ball is caught or the episode has run its 1000 steps."""
        return self.caught or self.steps >= self.params.episode_steps

    @property
    def truncated(self) -> bool:
        """True if the episode ended by the step limit, not by a catch."""
        return not self.caught and self.steps >= self.params.episode_steps

    def _end_reason(self) -> str:
        return "the ball is caught" if self.caught else \
            f"{self.params.episode_steps} steps are done"

    # --- state ----------------------------------------------------------------------------
    @property
    def robot_pose(self) -> tuple[float, float, float]:
        """(x m, y m, heading rad in [-pi, pi))."""
        return self.state()[:3]

    @property
    def ball_position(self) -> tuple[float, float]:
        return self.state()[3:5]

    @property
    def ball_velocity(self) -> tuple[float, float]:
        return self.state()[5:7]

    @property
    def distance(self) -> float:
        """Between the robot's and the ball's centres, m."""
        r, b = self._robot_xy, self._ball_xy
        return math.hypot(r.x - b.x, r.y - b.y)

    # --- physics --------------------------------------------------------------------------
    def _build_space(self, robot_pose, ball_position, ball_velocity) -> None:
        p = self.params
        space = pymunk.Space()
        space.collision_slop = 1e-4  # the default 0.1 would let things sink 10 cm into a wall
        t, h = p.wall_thickness / 2, p.half
        # segments of radius t whose inner faces lie at +-half, long enough to close the corners
        for a, b in (((-h - t, -h - t), (h + t, -h - t)), ((h + t, -h - t), (h + t, h + t)),
                     ((h + t, h + t), (-h - t, h + t)), ((-h - t, h + t), (-h - t, -h - t))):
            wall = pymunk.Segment(space.static_body, a, b, t)
            wall.elasticity, wall.friction = 1.0, 0.0
            space.add(wall)

        robot = pymunk.Body(p.robot_mass, pymunk.moment_for_circle(p.robot_mass, 0.0,
                                                                    p.robot_radius))
        robot.position, robot.angle = robot_pose[:2], robot_pose[2]
        body_shape = pymunk.Circle(robot, p.robot_radius)
        body_shape.elasticity, body_shape.friction = 0.0, 0.0  # stops at a wall, slides along

        ball = pymunk.Body(p.ball_mass, pymunk.moment_for_circle(p.ball_mass, 0.0, p.ball_radius))
        ball.position, ball.velocity = ball_position, ball_velocity
        ball_shape = pymunk.Circle(ball, p.ball_radius)
        ball_shape.elasticity, ball_shape.friction = 1.0, 0.0
        # robot and ball only meet the walls, never each other (a touch is a catch)
        body_shape.filter = pymunk.ShapeFilter(categories=0b01, mask=0b100)
        ball_shape.filter = pymunk.ShapeFilter(categories=0b10, mask=0b100)
        space.add(robot, body_shape, ball, ball_shape)
        for wall in space.static_body.shapes:
            wall.filter = pymunk.ShapeFilter(categories=0b100)

        # The space holds (and pymunk frees) everything in it; the arena borrows C pointers. One
        # assignment stores the space and the pointers, so an interrupt never leaves them apart.
        pointers = tuple(map(pointer, (space, robot, ball)))
        self._space, (self._cp_space, self._cp_robot, self._cp_ball) = space, pointers
        self._dt, self._rate = p.control_dt / p.substeps, 1.0 / p.control_dt
        self._room = p.half - p.robot_radius  # the robot's centre stays within +-room
        self._catch_squared = p.catch_distance ** 2
        self._omega = 0.0
        self._robot_xy, self._ball_xy = robot.position, ball.position
        self._heading, self._ball_v = robot.angle, tuple(ball.velocity)


def relative_view(state) -> tuple[float, float, float, float]:
    """An observation (7,) (:meth:`OmniArena.observation`) -> the ball seen from the robot:
    (ball forward, left m, ball velocity forward, left m/s) in the robot's frame."""
    try:
        x, y, heading, bx, by, vx, vy = (float(v) for v in state)
    except OverflowError:  # an integer beyond any float
        raise ValueError(f"an observation's numbers must be finite, got {state!r}") from None
    cos, sin = math.cos(heading), math.sin(heading)
    dx, dy = bx - x, by - y
    return (cos * dx + sin * dy, -sin * dx + cos * dy, cos * vx + sin * vy, -sin * vx + cos * vy)
