"""Robot frames: shapes, what is drawn where, the chassis transform and which steps are drawn."""

import math

import numpy as np
import pytest

from sbrlib.drawing.robot import (
    FLOOR_Y,
    FRAME_HEIGHT,
    FRAME_WIDTH,
    PIXELS_PER_METRE,
    chassis_to_pixels,
    draw_robot,
    is_recorded_step,
)
from sbrlib.worlds.robot import Robot

RAY = (220, 40, 40)


def robot_at(tilt):
    robot = Robot()
    robot.reset(np.random.default_rng(0), tilt=tilt)
    return robot


def test_frame_shape_and_level_robot_geometry():
    frame = draw_robot(robot_at(0.0))
    assert frame.shape == (FRAME_HEIGHT, FRAME_WIDTH, 3) and frame.dtype == np.uint8
    # level: rays hang straight down at +-15 cm from the centre, from 7 + 4 = 11 cm to the floor
    red = np.all(frame == RAY, axis=2)
    columns = np.flatnonzero(red[FLOOR_Y - 2])
    for x_metres in (-0.15, 0.15):
        expected = FRAME_WIDTH / 2 + x_metres * PIXELS_PER_METRE
        ray = columns[np.abs(columns - expected) <= 1.5]
        assert len(ray) >= 1
        top = np.flatnonzero(red[:, ray[0]]).min()
        assert top == pytest.approx(FLOOR_Y - 0.11 * PIXELS_PER_METRE, abs=3)


def test_leaning_right_lowers_the_right_end():
    frame = draw_robot(robot_at(0.3))
    blue = np.all(frame == (45, 95, 170), axis=2)
    rows, cols = np.nonzero(blue)
    right = rows[cols > FRAME_WIDTH / 2 + 80].mean()
    left = rows[cols < FRAME_WIDTH / 2 - 80].mean()
    assert right > left + 20  # pixel rows grow downward


def test_chassis_transform_by_hand():
    # tilted 90 degrees right, a point 0.1 m "up" the chassis lies 0.1 m right of the axle, at
    # the axle's height (wheel radius 4 cm): pixel (200 + 75, 175 - 30)
    robot = robot_at(0.0)
    assert chassis_to_pixels(robot, 0.0, 0.0) == pytest.approx((200.0, 175 - 30.0))
    assert chassis_to_pixels(robot, 0.1, 0.1) == pytest.approx((275.0, 175 - 105.0))
    robot._chassis.angle = -math.pi / 2  # leaning right by 90 degrees (pictures only)
    assert chassis_to_pixels(robot, 0.0, 0.1) == pytest.approx((275.0, 145.0))


def test_recorded_steps_are_every_second_and_the_last():
    assert [s for s in range(8) if is_recorded_step(s, done=False)] == [0, 2, 4, 6]
    assert is_recorded_step(7, done=True)
