"""Frames and GIFs: shapes, what is drawn where, lossless looping GIFs, side by side."""

import imageio.v3 as iio
import numpy as np
import pytest
from IPython.display import Image as IPythonImage

from sbrlib.rendering import (
    FLOOR_Y,
    FRAME_HEIGHT,
    FRAME_WIDTH,
    PIXELS_PER_METRE,
    draw_frame,
    gif_bytes,
    show_gif,
    side_by_side,
)
from sbrlib.robot import Robot

RAY = (220, 40, 40)


def robot_at(tilt):
    robot = Robot()
    robot.reset(np.random.default_rng(0), tilt=tilt)
    return robot


def test_frame_shape_and_level_robot_geometry():
    frame = draw_frame(robot_at(0.0))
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
    frame = draw_frame(robot_at(0.3))
    blue = np.all(frame == (45, 95, 170), axis=2)
    rows, cols = np.nonzero(blue)
    right = rows[cols > FRAME_WIDTH / 2 + 80].mean()
    left = rows[cols < FRAME_WIDTH / 2 - 80].mean()
    assert right > left + 20  # pixel rows grow downward


def test_gif_is_lossless_looping_and_timed():
    robot = robot_at(0.1)
    frames = [draw_frame(robot)]
    for _ in range(3):
        robot.step(0.0)
        frames.append(draw_frame(robot))
    data = gif_bytes(frames, fps=25)
    assert data[:6] == b"GIF89a"
    back = iio.imread(data, index=None)
    np.testing.assert_array_equal(back[..., :3], np.stack(frames))
    meta = iio.immeta(data)
    assert meta["loop"] == 0 and meta["duration"] == 40
    shown = show_gif(frames)
    assert isinstance(shown, IPythonImage) and shown.format == "gif"
    with pytest.raises(ValueError, match="at least one frame"):
        gif_bytes([])
    with pytest.raises(ValueError, match="fps"):
        gif_bytes(frames, fps=0)


def test_side_by_side_holds_the_shorter_episode_at_its_end():
    a = [np.zeros((FRAME_HEIGHT, FRAME_WIDTH, 3), np.uint8) + i for i in range(3)]
    b = [np.full((FRAME_HEIGHT, FRAME_WIDTH, 3), 200, np.uint8)]
    both = side_by_side(a, b, labels=("normal", "harder"), gap=4)
    assert len(both) == 3 and both[0].shape == (FRAME_HEIGHT, 2 * FRAME_WIDTH + 4, 3)
    assert np.array_equal(both[2][-1, -1], [200, 200, 200])
    assert not np.array_equal(both[0][:20, -60:], b[0][:20, -60:])  # the label is drawn
    with pytest.raises(ValueError, match="heights"):
        side_by_side(a, [np.zeros((10, 10, 3), np.uint8)])


def test_gif_keeps_colours_outside_the_robot_palette():
    # an orange square on white, as the Chapter 2 grid frames have: not one of the robot's colours
    frame = np.full((20, 20, 3), 255, dtype=np.uint8)
    frame[5:15, 5:15] = (242, 140, 40)
    decoded = iio.imread(gif_bytes([frame, frame]), index=0)[..., :3]
    assert np.abs(decoded.astype(int) - frame.astype(int)).max() <= 8
