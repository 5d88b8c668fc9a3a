"""The omni robot and the ball: kinematics by hand and by a second method, motion, walls, bounces,
catches, seeded starts, bad input."""

import copy
import dataclasses
import itertools
import math
import pickle

import numpy as np
import pytest

from sbrlib.worlds.omni import (
    ACTIONS,
    PARAMS,
    OmniArena,
    arc_step,
    body_velocity,
    wheel_speeds_for,
    wrap_angle,
)

FORWARD = (0.0, -0.5, 0.5)  # drives straight ahead
SPIN = (0.5, 0.5, 0.5)  # turns on the spot, counter-clockwise


def arena_at(pose=(0.0, 0.0, 0.0), ball=(1.5, 1.5), velocity=None, moving=False, params=PARAMS):
    arena = OmniArena(moving, params)
    arena.reset(np.random.default_rng(0), robot_pose=pose, ball_position=ball,
                ball_velocity=velocity)
    return arena


def test_actions_are_the_reports_product_order():
    assert ACTIONS == tuple(itertools.product((-0.5, 0.0, 0.5), repeat=3))
    assert len(ACTIONS) == 27 and ACTIONS[0] == (-0.5,) * 3 and ACTIONS[13] == (0.0,) * 3
    assert ACTIONS[11] == FORWARD and ACTIONS[26] == SPIN


def test_kinematics_by_hand():
    # s = 2 m/s, L = 0.12 m: vx = s (u2 - u1) / sqrt 3, vy = s (2 u0 - u1 - u2) / 3,
    # omega = s (u0 + u1 + u2) / (3 L)
    np.testing.assert_allclose(body_velocity(FORWARD), [2 / math.sqrt(3), 0, 0], atol=1e-12)
    np.testing.assert_allclose(body_velocity(SPIN), [0, 0, 3 / 0.36], atol=1e-12)
    np.testing.assert_allclose(body_velocity((0.5, 0, 0)), [0, 2 / 3, 1 / 0.36], atol=1e-12)
    np.testing.assert_allclose(body_velocity((0.3, -0.2, 0.9)),
                               [2 * 1.1 / math.sqrt(3), 2 * (0.6 + 0.2 - 0.9) / 3,
                                2 * 1.0 / 0.36], atol=1e-12)


def test_kinematics_against_the_rigid_body_velocity_at_each_wheel():
    # second method: the body's velocity at wheel i, v + omega x r_i, along the wheel's rolling
    # direction, is that wheel's rim speed s * u_i
    rng = np.random.default_rng(0)
    for u in rng.uniform(-1, 1, size=(50, 3)):
        vx, vy, omega = body_velocity(u)
        for ui, angle in zip(u, np.radians(PARAMS.wheel_angles_deg), strict=True):
            r = PARAMS.wheel_distance * np.array([math.cos(angle), math.sin(angle)])
            at_wheel = np.array([vx - omega * r[1], vy + omega * r[0]])
            rolling = np.array([-math.sin(angle), math.cos(angle)])
            assert at_wheel @ rolling == pytest.approx(PARAMS.wheel_speed_scale * ui, abs=1e-12)
        np.testing.assert_allclose(wheel_speeds_for(vx, vy, omega), u, atol=1e-12)


def test_six_actions_drive_without_turning_at_1_15_m_per_s():
    moves = [body_velocity(a) for a in ACTIONS]
    straight = [m for m in moves if abs(m[2]) < 1e-12 and math.hypot(m[0], m[1]) > 0]
    assert len(straight) == 6
    np.testing.assert_allclose([math.hypot(m[0], m[1]) for m in straight], 2 / math.sqrt(3))
    directions = sorted(round(math.degrees(math.atan2(m[1], m[0]))) % 360 for m in straight)
    assert directions == [0, 60, 120, 180, 240, 300]


def test_arc_step_against_fine_integration():
    vx, vy, omega, dt = 0.7, -0.3, 2.5, 0.1
    n = 100_000
    h = dt / n
    angles = omega * h * (np.arange(n) + 0.5)  # midpoint rule
    x = np.sum(np.cos(angles) * vx - np.sin(angles) * vy) * h
    y = np.sum(np.sin(angles) * vx + np.cos(angles) * vy) * h
    np.testing.assert_allclose(arc_step(vx, vy, omega, dt), (x, y, omega * dt), atol=1e-10)
    assert arc_step(0.5, 0.2, 0.0, 0.1) == pytest.approx((0.05, 0.02, 0.0))


def test_driving_straight_and_on_an_arc():
    arena = arena_at(pose=(-1.0, -0.5, 0.3))
    for _ in range(10):
        arena.step(FORWARD)
    x, y, heading = arena.robot_pose
    speed = 2 / math.sqrt(3)
    assert (x, y) == pytest.approx((-1.0 + speed * math.cos(0.3), -0.5 + speed * math.sin(0.3)),
                                   abs=1e-9)
    assert heading == pytest.approx(0.3, abs=1e-12)
    # forward and turning: a circle of radius v / omega through the start, tangent to the heading
    wheels = (0.5, -0.5, 0.5)
    vx, vy, omega = body_velocity(wheels)
    arena = arena_at(pose=(0.0, 0.0, 0.0))
    for _ in range(7):
        arena.step(wheels)
    t = 0.7
    expected = ((math.sin(omega * t) * vx - (1 - math.cos(omega * t)) * vy) / omega,
                ((1 - math.cos(omega * t)) * vx + math.sin(omega * t) * vy) / omega)
    assert arena.robot_pose[:2] == pytest.approx(expected, abs=1e-9)
    assert arena.robot_pose[2] == pytest.approx(wrap_angle(omega * t), abs=1e-9)


def test_spinning_on_the_spot():
    arena = arena_at(pose=(0.2, -0.4, 3.0))
    for _ in range(3):
        arena.step(SPIN)
    x, y, heading = arena.robot_pose
    assert (x, y) == pytest.approx((0.2, -0.4), abs=1e-12)
    assert heading == pytest.approx(wrap_angle(3.0 + 3 * 0.1 * 3 / 0.36), abs=1e-12)
    assert -math.pi <= heading < math.pi


def test_a_wall_stops_the_robot_and_it_slides_along():
    room = PARAMS.half - PARAMS.robot_radius  # 1.85 m
    arena = arena_at(pose=(1.0, 0.0, 0.0), ball=(-1.0, -1.0))
    for _ in range(30):
        arena.step(FORWARD)
    assert arena.robot_pose[0] == pytest.approx(room, abs=1e-12)
    # at 30 degrees into the wall: x stops at the wall, y keeps its share of the motion
    arena = arena_at(pose=(1.0, -1.0, math.radians(30)), ball=(-1.0, -1.0))
    for _ in range(20):
        arena.step(FORWARD)
    x, y, _ = arena.robot_pose
    assert x == pytest.approx(room, abs=1e-12)
    assert y == pytest.approx(-1.0 + 20 * 0.1 * (2 / math.sqrt(3)) * 0.5, abs=1e-9)


def test_ball_bounces_off_a_wall_and_keeps_its_speed():
    # up at 0.7 m/s from y = 1.5: meets the wall (y = 2 - 0.05) after 0.45 m, comes back 0.25 m
    arena = arena_at(pose=(-1.5, -1.5, 0.0), ball=(0.0, 1.5), velocity=(0.0, 0.7), moving=True)
    for _ in range(10):
        arena.step((0.0, 0.0, 0.0))
    bx, by = arena.ball_position
    assert bx == pytest.approx(0.0, abs=1e-12)
    assert arena.ball_velocity == pytest.approx((0.0, -0.7), abs=1e-12)
    # pymunk resolves the bounce at the end of a 50 ms sub-step: up to 2 * 0.7 * 0.05 m late
    assert by == pytest.approx(1.95 - 0.25, abs=2 * 0.7 * 0.05)


def test_ball_keeps_its_speed_through_many_bounces():
    arena = arena_at(pose=(0.0, 0.0, 0.0), ball=(1.0, 1.0), velocity=(0.6, -0.3), moving=True)
    for _ in range(300):
        arena.step((0.0, 0.0, 0.0))
        if arena.caught:
            break
        assert math.hypot(*arena.ball_velocity) == pytest.approx(math.hypot(0.6, 0.3), rel=1e-12)
        assert max(abs(v) for v in arena.ball_position) <= PARAMS.half - PARAMS.ball_radius + 0.04


def test_a_fixed_ball_is_caught_on_the_step_the_robot_touches_it():
    # 0.5 m away, caught at 0.2 m: 0.3 m at 1.1547 m/s is 0.26 s, inside the third step's second
    # 50 ms sub-step (the first one past 0.3 m is 6 * 0.0577 = 0.346 m)
    arena = arena_at(pose=(0.0, 0.0, 0.0), ball=(0.5, 0.0))
    caught = [arena.step(FORWARD)[1] for _ in range(3)]
    assert caught == [False, False, True] and arena.done and not arena.truncated
    assert arena.distance <= PARAMS.catch_distance
    assert arena.robot_pose[0] == pytest.approx(6 * 0.05 * 2 / math.sqrt(3), abs=1e-9)
    with pytest.raises(RuntimeError, match="ball is caught"):
        arena.step(FORWARD)


def test_a_moving_ball_runs_into_a_resting_robot():
    # 0.4 m to close at 0.7 m/s: 0.571 s, caught in the 12th sub-step, on step 6
    arena = arena_at(pose=(0.0, 0.0, 0.0), ball=(0.6, 0.0), velocity=(-0.7, 0.0), moving=True)
    steps = 0
    while not arena.caught:
        arena.step((0.0, 0.0, 0.0))
        steps += 1
    assert steps == 6


def test_episode_is_cut_off_after_1000_steps():
    params = dataclasses.replace(PARAMS, episode_steps=5)
    arena = arena_at(params=params)
    for _ in range(5):
        arena.step((0.0, 0.0, 0.0))
    assert arena.done and arena.truncated and not arena.caught
    with pytest.raises(RuntimeError, match="5 steps are done"):
        arena.step((0.0, 0.0, 0.0))
    assert PARAMS.episode_steps == 1000 and PARAMS.control_dt == 0.1


def test_random_starts_follow_the_specification():
    arena = OmniArena(moving_ball=True)
    rng = np.random.default_rng(1)
    limit = PARAMS.half - PARAMS.start_margin
    for _ in range(300):
        x, y, heading, bx, by, vx, vy = arena.reset(rng)
        assert max(abs(x), abs(y), abs(bx), abs(by)) <= limit
        assert -math.pi <= heading < math.pi
        assert math.hypot(bx - x, by - y) >= PARAMS.min_start_distance
        assert 0.3 <= math.hypot(vx, vy) <= 0.7
    fixed = OmniArena()
    assert fixed.reset(rng)[5:].tolist() == [0.0, 0.0]


def test_same_seed_same_episode_bit_for_bit():
    def episode(seed):
        arena = OmniArena(moving_ball=True)
        observations = [arena.reset(np.random.default_rng(seed))]
        rng = np.random.default_rng(7)
        for _ in range(200):
            if arena.done:
                break
            observations.append(arena.step(ACTIONS[rng.integers(27)])[0])
        return np.array(observations)

    first = episode(3)
    np.testing.assert_array_equal(first, episode(3))
    assert not np.array_equal(first[0], episode(4)[0])


@pytest.mark.parametrize("wheels", [(0.0, 0.0), (0.0, 1.5, 0.0), (float("nan"), 0, 0), "abc",
                                    None, (0.0, 0.0, float("inf")),
                                    (True, 0.0, 0.0)])
def test_bad_wheel_speeds_raise_and_change_nothing(wheels):
    arena = arena_at()
    before = arena.observation()
    with pytest.raises(ValueError, match=r"wheel speed"):
        arena.step(wheels)
    np.testing.assert_array_equal(arena.observation(), before)
    assert arena.steps == 0


def test_a_reset_interrupted_mid_way_leaves_no_episode_to_step(monkeypatch):
    # a student's interrupt (KeyboardInterrupt) while the space is rebuilt, mid-episode: step
    # refuses, as before any reset; the next reset starts afresh
    arena = arena_at()
    arena.step(FORWARD)

    def interrupted(*_):
        raise KeyboardInterrupt

    monkeypatch.setattr(OmniArena, "_build_space", interrupted)
    with pytest.raises(KeyboardInterrupt):
        arena.reset(np.random.default_rng(1))
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        arena.step(FORWARD)
    monkeypatch.undo()
    np.testing.assert_array_equal(arena.reset(np.random.default_rng(1)),
                                  OmniArena().reset(np.random.default_rng(1)))
    arena.step(FORWARD)


def test_bad_construction_and_reset_arguments():
    with pytest.raises(ValueError, match="moving_ball must be True or False"):
        OmniArena(moving_ball="yes")
    with pytest.raises(RuntimeError, match="reset"):
        OmniArena().step(FORWARD)
    arena = OmniArena()
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="robot_pose"):
        arena.reset(rng, robot_pose=(1.9, 0.0, 0.0))
    with pytest.raises(ValueError, match="heading rad"):
        arena.reset(rng, robot_pose=(0.0, 0.0))
    with pytest.raises(ValueError, match="starts caught"):
        arena.reset(rng, robot_pose=(0.0, 0.0, 0.0), ball_position=(0.1, 0.0))
    with pytest.raises(ValueError, match="at most 0.7 m/s"):
        OmniArena(True).reset(rng, ball_velocity=(1.0, 0.0))


@pytest.mark.parametrize("copy_of", [copy.deepcopy, lambda a: pickle.loads(pickle.dumps(a))])
def test_a_copy_mid_episode_steps_on_exactly_as_the_original(copy_of):
    arena = OmniArena(moving_ball=True)
    arena.reset(np.random.default_rng(3))
    moves = [ACTIONS[i] for i in np.random.default_rng(0).integers(len(ACTIONS), size=200)]
    for wheels in moves[:50]:  # (long enough for the ball to bounce off a wall)
        arena.step(wheels)
    twin = copy_of(arena)
    assert twin.state() == arena.state() and twin.steps == 50
    for wheels in moves[50:]:
        ours, theirs = arena.step(wheels), twin.step(wheels)
        assert np.array_equal(ours[0], theirs[0]) and ours[1] == theirs[1]
        if ours[1]:
            break


def test_a_start_is_checked_before_anything_is_drawn():
    fixed = OmniArena()
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    for bad in ({"ball_velocity": (0.1, 0.0)}, {"robot_pose": (0.0, 0.0, math.nan)},
                {"robot_pose": (0.0, 0.0, 0.0), "ball_position": (0.1, 0.0)}):
        with pytest.raises(ValueError):
            fixed.reset(rng, **bad)
        assert rng.bit_generator.state == state and not fixed.started
    # a ball placed by hand: the robot is drawn until it starts 0.5 m away or more
    for seed in range(20):
        fixed.reset(np.random.default_rng(seed), ball_position=(0.0, 0.0))
        assert fixed.distance >= PARAMS.min_start_distance
