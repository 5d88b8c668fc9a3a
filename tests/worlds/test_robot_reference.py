"""The simulator against its plain reference: the same episodes, bit for bit.

``ReferenceRobot`` is the robot as first written: a fresh pymunk space built at every reset,
stepped and read through pymunk's public API (``Space.step``, properties), observations computed
with numpy. The fast :class:`sbrlib.worlds.robot.Robot`, which resets one space and calls chipmunk
through pymunk's private cffi module, must reproduce every seeded episode of any policy exactly
(observations, tilts, positions, fall step): on one robot reused from episode to episode as on a
new one, and through the gymnasium env.
"""

import math

import gymnasium
import numpy as np
import pymunk
import pytest

import sbrlib  # noqa: F401  (registers the env)
from sbrlib.envs.robot_episode import run_episode
from sbrlib.policies.pid import Pid
from sbrlib.registration import ROBOT_ID as ENV_ID
from sbrlib.worlds.robot import PARAMS, Robot, motor_command


class ReferenceRobot:
    """The original simulator: Robot's interface, the slow and plainly right way."""

    def __init__(self, harder: bool = False):
        self.harder = harder

    def reset(self, rng: np.random.Generator, tilt: float | None = None) -> np.ndarray:
        p = PARAMS
        if tilt is None:
            tilt = math.radians(rng.uniform(-p.initial_tilt_deg, p.initial_tilt_deg))
        mass = p.chassis_mass
        self.noise = None
        if self.harder:
            mass *= rng.uniform(*p.mass_scale)
            self.noise = rng.normal(0.0, p.sensor_noise_cm, size=(p.episode_steps + 1, 2))
        self.space = pymunk.Space()
        self.space.gravity = (0.0, -p.gravity)
        self.space.collision_slop = 1e-4
        floor = pymunk.Segment(self.space.static_body, (-1e4, 0.0), (1e4, 0.0), 0.0)
        floor.friction = p.friction
        r = p.wheel_radius
        self.wheel = pymunk.Body(p.wheel_mass, pymunk.moment_for_circle(p.wheel_mass, 0.0, r))
        self.wheel.position = (0.0, r)
        self.wheel.angle = -tilt
        tyre = pymunk.Circle(self.wheel, r)
        tyre.friction = p.friction
        self.chassis = pymunk.Body(mass, pymunk.moment_for_box(mass, (p.chassis_width,
                                                                        p.chassis_height)))
        self.chassis.angle = -tilt
        self.chassis.position = (p.chassis_lift * math.sin(tilt),
                                 r + p.chassis_lift * math.cos(tilt))
        pivot = pymunk.PivotJoint(self.chassis, self.wheel, (0.0, r))
        self.motor = pymunk.SimpleMotor(self.chassis, self.wheel, 0.0)
        self.motor.max_force = p.motor_max_torque
        self.space.add(floor, self.wheel, tyre, self.chassis, pivot, self.motor)
        deg_per_s = p.harder_motor_unit_deg_per_s if self.harder else p.motor_unit_deg_per_s
        self.rad_per_s_per_unit = math.radians(deg_per_s)
        self.steps, self.fallen = 0, False
        return self.observation()

    def step(self, action) -> tuple[np.ndarray, bool]:
        p = PARAMS
        command = float(np.asarray(action, dtype=float).reshape(-1)[0])
        top = p.max_motor_speed
        self.motor.rate = min(max(command, -top), top) * self.rad_per_s_per_unit
        for _ in range(p.substeps):
            self.space.step(p.control_dt / p.substeps)
        self.steps += 1
        self.fallen = abs(self.chassis.angle) > math.radians(p.max_tilt_deg)
        return self.observation(), self.fallen

    @property
    def done(self) -> bool:
        return self.fallen or self.steps >= PARAMS.episode_steps

    @property
    def tilt(self) -> float:
        return -self.chassis.angle

    @property
    def x(self) -> float:
        return self.wheel.position.x

    def observation(self) -> np.ndarray:
        p = PARAMS
        angle = self.chassis.angle
        cos, sin = math.cos(angle), math.sin(angle)
        centre_y = self.chassis.position.y
        half_w, half_h = p.chassis_width / 2, p.chassis_height / 2
        left = 100.0 * ((centre_y - half_w * sin - half_h * cos) / cos)
        right = 100.0 * ((centre_y + half_w * sin - half_h * cos) / cos)
        if self.noise is not None:
            left += self.noise[self.steps][0]
            right += self.noise[self.steps][1]
        top = p.sensor_range_cm
        encoder = math.degrees(self.chassis.angle - self.wheel.angle)
        return np.array([min(max(left, 0.0), top), min(max(right, 0.0), top), encoder])


def policy(name: str, seed: int):
    """A fresh policy: "random" commands (it falls within ~60 steps; some beyond the motor's range,
    to be clamped), the "pid" expert (balances all 800 steps) or the motor held "still"."""
    if name == "random":
        commands = iter(np.random.default_rng(100 + seed).uniform(-90.0, 90.0, 800))
        return lambda _: next(commands)
    return Pid() if name == "pid" else lambda _: 0.0


def record(robot, seed, name, tilt=None, steps=PARAMS.episode_steps):
    """(observations, tilts, positions, [steps, fallen]) of one seeded episode of a policy, cut
    off after ``steps`` control steps (possibly mid-fall, to leave the most behind)."""
    act = policy(name, seed)
    observations = [robot.reset(np.random.default_rng(seed), tilt=tilt)]
    tilts, positions = [robot.tilt], [robot.x]
    while not robot.done and robot.steps < steps:
        observations.append(robot.step(act(observations[-1]))[0])
        tilts.append(robot.tilt)
        positions.append(robot.x)
    return (np.array(observations), np.array(tilts), np.array(positions),
            np.array([robot.steps, robot.fallen]))


def assert_same(got, want):
    for a, b in zip(got, want, strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape
        assert a.tobytes() == b.tobytes()


# seed, policy, start tilt (None: drawn) and steps cut off after; tilt 0 held still is exactly
# symmetric (a test of signed zeros), the random ones fall, the expert's run to the step limit.
EPISODES = [(0, "random", None, 800), (1, "pid", None, 800), (2, "random", None, 7),
            (3, "pid", None, 150), (4, "still", 0.0, 60), (5, "random", None, 800),
            (6, "still", None, 800), (7, "pid", None, 800), (8, "random", None, 800)]


@pytest.mark.parametrize("harder", [False, True])
def test_a_reused_robot_replays_the_reference_bit_for_bit(harder):
    robot = Robot(harder)
    for seed, name, tilt, steps in EPISODES:
        want = record(ReferenceRobot(harder), seed, name, tilt, steps)
        assert_same(record(robot, seed, name, tilt, steps), want)
        assert_same(record(Robot(harder), seed, name, tilt, steps), want)


def test_switching_to_the_harder_robot_between_episodes_leaves_no_trace():
    robot = Robot()
    record(robot, 9, "random")
    robot.harder = True
    assert_same(record(robot, 10, "pid"), record(ReferenceRobot(True), 10, "pid"))
    robot.harder = False
    assert_same(record(robot, 11, "random"), record(ReferenceRobot(False), 11, "random"))


@pytest.mark.parametrize("harder", [False, True])
def test_run_episode_of_the_expert_matches_the_reference(harder):
    for seed in (12, 13):
        episode = run_episode(Pid(), harder=harder, seed=seed)
        observations, tilts, positions, end = record(ReferenceRobot(harder), seed, "pid")
        assert_same((episode.observations, episode.tilts, episode.positions),
                    (observations, np.degrees(tilts), positions))
        assert (episode.steps, not episode.balanced) == tuple(end)


@pytest.mark.parametrize("harder", [False, True])
def test_the_env_replays_the_reference(harder):
    env = gymnasium.make(ENV_ID, harder=harder)
    for seed in range(14, 18):
        actions = np.random.default_rng(seed).uniform(-70, 70, (800, 1)).astype(np.float32)
        observations, ends = [env.reset(seed=seed)[0]], []
        for action in actions:
            observation, reward, terminated, truncated, _ = env.step(action)
            observations.append(observation)
            ends.append((reward, terminated, truncated))
            if terminated or truncated:
                break
        reference = ReferenceRobot(harder)
        want = [reference.reset(np.random.default_rng(seed))]
        want += [reference.step(action)[0] for action in actions[:len(ends)]]
        assert_same([np.array(observations)], [np.array(want)])
        fell = reference.fallen
        assert ends == [(1.0, False, False)] * (len(ends) - 1) + [(float(not fell), fell, not fell)]


@pytest.mark.parametrize("action", [
    np.array([12.345678], dtype=np.float32), np.array([-99.5]), np.array(3.25), np.array([[7.5]]),
    np.float32(-0.1), np.float64(80.0), np.float16(1.5), np.array([5], dtype=np.int64), -0.0, 7,
    [4.0]])
def test_motor_command_fast_path_gives_what_the_general_conversion_gives(action):
    # the general conversion, as motor_command had it before its fast path for numpy floats
    want = min(max(float(np.asarray(action, dtype=float).reshape(-1)[0]), -70.0), 70.0)
    got = motor_command(action)
    assert type(got) is float and np.float64(got).tobytes() == np.float64(want).tobytes()


@pytest.mark.parametrize("action", [np.array([True]), np.bool_(True), True,
                                    np.array(["1.5"]), "1.5", None])
def test_motor_command_refuses_what_is_not_a_real_number(action):
    with pytest.raises(ValueError, match="action must be a number"):
        motor_command(action)
