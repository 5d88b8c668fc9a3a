"""The simulated robot: physics against hand formulas, sensors, episodes, bad input."""

import copy
import dataclasses
import math
import pickle

import numpy as np
import pytest

from sbrlib.worlds.robot import NOISE_CHUNK, PARAMS, Robot, motor_command, reward, uniform


def fresh(tilt=None, harder=False, seed=0, params=PARAMS):
    robot = Robot(harder, params)
    robot.reset(np.random.default_rng(seed), tilt=tilt)
    return robot


def test_locked_motor_falls_like_a_rolling_rigid_pendulum():
    # Motor at speed 0 locks wheel to chassis: one rigid body rolling without slip. Small-angle
    # Lagrangian: tilt'' = lam^2 tilt with lam^2 = m_c g l / (m_w r^2 + I_w + m_c (r + l)^2 + I_c),
    # so from rest tilt(t) = tilt0 cosh(lam t).
    p = PARAMS
    r, lift, m_c, m_w = p.wheel_radius, p.chassis_lift, p.chassis_mass, p.wheel_mass
    inertia_wheel = m_w * r**2 / 2
    inertia_chassis = m_c * (p.chassis_width**2 + p.chassis_height**2) / 12
    lam = math.sqrt(m_c * p.gravity * lift
                    / (m_w * r**2 + inertia_wheel + m_c * (r + lift) ** 2 + inertia_chassis))
    tilt0 = 0.002
    robot = fresh(tilt=tilt0)
    for _ in range(25):
        robot.step(0.0)
    t = 25 * p.control_dt
    assert robot.tilt == pytest.approx(tilt0 * math.cosh(lam * t), rel=0.03)
    # it rolled the way it leans, by r * (the angle the locked wheel turned)
    assert robot.x == pytest.approx(r * (robot.tilt - tilt0), rel=0.03)


def test_sensor_geometry_by_hand():
    # sensor at s = -+15 cm: h / cos + (lift - thickness / 2) - s tan, with the axle at h = 4 cm
    tilt = math.radians(12.0)
    robot = fresh(tilt=tilt)
    left, right, encoder = robot.reset(np.random.default_rng(0), tilt=tilt)
    base = 4.0 / math.cos(tilt) + (9.0 - 2.0)
    assert left == pytest.approx(base + 15.0 * math.tan(tilt), abs=1e-9)
    assert right == pytest.approx(base - 15.0 * math.tan(tilt), abs=1e-9)
    assert math.atan((left - right) / 30.0) == pytest.approx(tilt, abs=1e-12)
    assert encoder == 0.0
    level = fresh(tilt=0.0).observation()
    np.testing.assert_allclose(level[:2], [11.0, 11.0], atol=1e-12)


def test_motor_speed_units_and_encoder_direction():
    # 1 motor unit = 10 deg/s relative wheel speed; positive rolls the robot to the right
    robot = fresh(tilt=0.0)
    for _ in range(5):
        robot.step(5.0)
    start = robot.encoder()
    for _ in range(5):
        robot.step(5.0)
    assert robot.encoder() - start == pytest.approx(5.0 * 10.0 * 5 * PARAMS.control_dt, rel=0.02)
    assert robot.x > 0


def test_uncontrolled_robot_falls_and_episode_ends():
    robot = fresh(seed=1)
    rewards = []
    while not robot.done:
        robot.step(0.0)
        rewards.append(robot.reward)
    assert abs(robot.tilt) > math.radians(30.0) and robot.fallen and not robot.truncated
    assert rewards[-1] == 0.0 and all(r == 1.0 for r in rewards[:-1])
    assert 10 < len(rewards) < 200
    with pytest.raises(RuntimeError, match=r"reset\(\)"):
        robot.step(0.0)


def test_a_reset_interrupted_mid_way_leaves_no_episode_to_step(monkeypatch):
    # a student's interrupt (KeyboardInterrupt) during reset, mid-episode: step refuses, as
    # before any reset, instead of stepping a half-built robot; the next reset starts afresh
    robot = fresh(seed=4, params=dataclasses.replace(PARAMS, substeps=2))  # rebuilt below
    robot.step(5.0)
    robot.params = PARAMS

    def interrupted(*_):
        raise KeyboardInterrupt

    monkeypatch.setattr(Robot, "_start", interrupted)
    with pytest.raises(KeyboardInterrupt):
        robot.reset(np.random.default_rng(5))
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        robot.step(0.0)
    monkeypatch.undo()
    again = robot.reset(np.random.default_rng(5))
    np.testing.assert_array_equal(again, Robot().reset(np.random.default_rng(5)))
    robot.step(0.0)


def test_the_reward_rule():
    assert reward(False) == 1.0 and reward(True) == 0.0


def test_step_limit_ends_the_episode_as_truncation():
    robot = fresh(tilt=0.0, params=dataclasses.replace(PARAMS, episode_steps=5))
    for _ in range(5):
        assert not robot.done
        robot.step(0.0)
    assert robot.done and robot.truncated and not robot.fallen
    with pytest.raises(RuntimeError, match=r"call reset\(\)"):
        robot.step(0.0)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -np.inf, "fast", None, [1.0, 2.0],
                                 np.array([np.nan]), True, np.bool_(False), np.array([True])])
def test_bad_action_raises_and_changes_nothing(bad):
    robot = fresh(seed=3)
    robot.step(10.0)
    before = robot.observation(), robot.steps, robot.x
    with pytest.raises(ValueError, match="action"):
        robot.step(bad)
    after = robot.observation(), robot.steps, robot.x
    np.testing.assert_array_equal(before[0], after[0])
    assert before[1:] == after[1:]


def test_actions_are_clamped_to_the_motor_range():
    assert motor_command(1e6) == 70.0 and motor_command(np.array([-99.0])) == -70.0
    assert motor_command(np.float32(3.5)) == 3.5 and motor_command(7) == 7.0
    a, b = fresh(seed=2), fresh(seed=2)
    for _ in range(5):
        a.step(70.0)
        b.step(1e6)
    np.testing.assert_array_equal(a.observation(), b.observation())


@pytest.mark.parametrize("harder", [False, True])
def test_seeded_episodes_are_bit_identical(harder):
    def episode(robot, seed):
        rng = np.random.default_rng(100)
        observations = [robot.reset(np.random.default_rng(seed))]
        while not robot.done:
            observations.append(robot.step(rng.uniform(-70, 70))[0])
        return np.array(observations)

    robot = Robot(harder)
    first = episode(robot, 7)
    episode(robot, 8)  # a different episode in between must leave no trace
    np.testing.assert_array_equal(first, episode(robot, 7))
    np.testing.assert_array_equal(first, episode(Robot(harder), 7))
    assert not np.array_equal(first[0], episode(robot, 8)[0])


@pytest.mark.parametrize("harder", [False, True])
def test_random_actions_keep_the_physics_finite(harder):
    robot, rng = Robot(harder), np.random.default_rng(5)
    for _ in range(10):
        observation = robot.reset(rng)
        while not robot.done:
            observation, _ = robot.step(rng.uniform(-70, 70))
            assert np.all(np.isfinite(observation))
        assert 0.0 <= observation[:2].min() and observation[:2].max() <= PARAMS.sensor_range_cm


@pytest.mark.parametrize(("harder", "deg_per_s"), [(False, 10.0), (True, 5.0)])
def test_harder_gearbox_turns_the_wheel_at_half_the_speed(harder, deg_per_s):
    # 25 steps of 20 ms at 4 motor units: the encoder turns 0.5 s * 4 * deg_per_s
    robot = fresh(tilt=0.0, harder=harder, seed=1)
    for _ in range(25):
        robot.step(4.0)
    assert robot.encoder() == pytest.approx(0.5 * 4 * deg_per_s, rel=0.03)


def test_harder_robot_has_noisy_sensors_and_varied_mass():
    robot = fresh(tilt=0.0, harder=True, seed=4)
    true_left, true_right = robot.sensor_readings()
    left, right, _ = robot.observation()
    assert (left, right) != (true_left, true_right)
    masses = {fresh(harder=True, seed=s)._chassis.mass for s in range(5)}
    assert len(masses) == 5
    low, high = PARAMS.mass_scale
    assert all(low * PARAMS.chassis_mass <= m <= high * PARAMS.chassis_mass for m in masses)
    assert fresh(seed=4)._chassis.mass == PARAMS.chassis_mass


def test_the_sensor_noise_is_drawn_as_the_episode_reaches_it_and_read_once_a_step():
    # the noise of 801 steps drawn at reset, as the robot's specification has it: the harder
    # robot draws it NOISE_CHUNK steps at a time, the same numbers
    rng = np.random.default_rng(9)
    uniform(rng, *PARAMS.mass_scale)  # what a reset to a given tilt draws first
    noise = rng.normal(0.0, PARAMS.sensor_noise_cm, size=(PARAMS.episode_steps + 1, 2))
    robot = Robot(harder=True)
    robot.reset(np.random.default_rng(9), tilt=0.0)  # upright: it stands while the motor rests
    for step in range(3 * NOISE_CHUNK + 1):
        observation = robot.observation()
        np.testing.assert_array_equal(robot.observation(), observation)  # read again: the same
        np.testing.assert_allclose(observation[:2] - robot.sensor_readings(), noise[step],
                                   atol=1e-12)
        robot.step(0.0)


def test_uniform_is_numpys_uniform_draw():
    ours, numpys = np.random.default_rng(3), np.random.default_rng(3)
    for low, high in ((-5.0, 5.0), PARAMS.mass_scale, (0.0, 1e-3)):
        assert [uniform(ours, low, high) for _ in range(100)] == \
            [numpys.uniform(low, high) for _ in range(100)]
    assert ours.random() == numpys.random()  # and leaves the generator where numpy does


def test_start_tilt_is_small_and_seeded():
    tilts = [fresh(seed=s).tilt for s in range(50)]
    assert max(abs(t) for t in tilts) <= math.radians(PARAMS.initial_tilt_deg)
    assert len(set(tilts)) == 50
    with pytest.raises(ValueError, match="tilt"):
        fresh(tilt=1.0)


@pytest.mark.parametrize("bad", ["no", 0, None])
def test_harder_must_be_a_real_flag(bad):
    with pytest.raises(ValueError, match="harder must be True or False"):
        Robot(harder=bad)


def test_step_readings_are_the_observation_as_floats():
    arrays, floats = fresh(harder=True, seed=6), fresh(harder=True, seed=6)
    for command in (10.0, -30.0, 0.0, 70.0):
        observation, fallen = arrays.step(command)
        readings, fell = floats.step_readings(command)
        assert all(type(value) is float for value in readings) and fell == fallen
        np.testing.assert_array_equal(observation, readings)


def test_a_harder_reset_interrupted_after_its_draws_leaves_a_robot_that_can_be_read():
    robot = fresh(harder=True, seed=1)
    for _ in range(300):
        robot.step(0.0) if not robot.done else None
    rng = np.random.default_rng(2)

    def interrupted(*args):
        raise KeyboardInterrupt

    robot._start, start = interrupted, robot._start
    with pytest.raises(KeyboardInterrupt):
        robot.reset(rng)
    robot.observation()  # readable, though no episode can be stepped
    with pytest.raises(RuntimeError, match="reset"):
        robot.step(0.0)
    robot._start = start
    robot.reset(np.random.default_rng(2))
    assert robot.step(0.0)[0].shape == (3,)


def test_an_integer_of_any_size_is_clamped_like_a_float():
    assert motor_command(10**20) == 70.0 == motor_command(1e30)
    assert motor_command(-(10**400)) == -70.0 and motor_command(np.int64(-3)) == -3.0
    assert type(motor_command(5)) is float


@pytest.mark.parametrize("copy_of", [copy.deepcopy, lambda r: pickle.loads(pickle.dumps(r))])
def test_a_copy_mid_episode_steps_on_exactly_as_the_original(copy_of):
    robot = fresh(harder=True, seed=4)
    commands = np.random.default_rng(1).uniform(-70, 70, size=60)
    for command in commands[:20]:
        robot.step(command)
    twin = copy_of(robot)
    assert twin.steps == 20 and twin.tilt == robot.tilt and twin.x == robot.x
    for command in commands[20:]:
        ours, theirs = robot.step(command), twin.step(command)
        assert np.array_equal(ours[0], theirs[0]) and ours[1] == theirs[1]
        if ours[1]:
            break
    unstarted = copy_of(Robot())
    assert not unstarted.started
    with pytest.raises(RuntimeError, match=r"reset\(\)"):
        unstarted.step(0.0)
