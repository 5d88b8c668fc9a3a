"""The ball chase's top view: size, a few flat colours (lossless GIFs), where things are drawn."""

import math

import numpy as np

from sbrlib.drawing.gif import gif_bytes
from sbrlib.drawing.omni import FRAME_SIZE, PIXELS_PER_METRE, draw_arena
from sbrlib.worlds.omni import OmniArena

BODY, BALL, HEADING, FLOOR, WALL = (45, 95, 170), (220, 40, 40), (210, 210, 210), \
    (246, 246, 240), (150, 150, 150)


def arena_at(pose, ball):
    arena = OmniArena()
    arena.reset(np.random.default_rng(0), robot_pose=pose, ball_position=ball)
    return arena


def pixel(frame, x, y):
    """The colour at world (x, y) metres."""
    column = round(FRAME_SIZE / 2 + x * PIXELS_PER_METRE)
    row = round(FRAME_SIZE / 2 - y * PIXELS_PER_METRE)
    return tuple(int(c) for c in frame[row, column])


def test_frame_size_and_colours():
    frame = draw_arena(arena_at((0.5, -0.5, 1.0), (-1.0, 1.2)))
    assert frame.shape == (FRAME_SIZE, FRAME_SIZE, 3) and frame.dtype == np.uint8
    colours = {tuple(c) for c in frame.reshape(-1, 3).tolist()}
    assert colours <= {BODY, BALL, HEADING, FLOOR, WALL, (40, 40, 40), (0, 0, 0)}


def test_robot_ball_walls_and_heading_are_where_the_state_says():
    frame = draw_arena(arena_at((1.0, -0.5, math.pi / 2), (-1.0, 1.2)))
    assert pixel(frame, -1.0, 1.2) == BALL
    assert pixel(frame, 1.0 + 0.13, -0.5) == BODY  # right of the centre: body
    assert pixel(frame, 1.0, -0.5 + 0.06) == HEADING  # the heading line points up (+y)
    assert pixel(frame, 1.0, -0.5 + 0.12) == (40, 40, 40)  # to the front wheel
    assert pixel(frame, 1.0, -0.5 - 0.05) == BODY  # and not down
    assert pixel(frame, 0.5, 2.1) == WALL and pixel(frame, 0.5, 1.9) == FLOOR


def test_an_episode_encodes_as_a_lossless_gif():
    import imageio.v3 as iio

    arena = arena_at((0.0, 0.0, 0.0), (1.5, 0.0))
    frames = [draw_arena(arena)]
    for _ in range(5):
        arena.step((0.0, -0.5, 0.5))
        frames.append(draw_arena(arena))
    decoded = iio.imread(gif_bytes(frames, fps=10), index=None)
    np.testing.assert_array_equal(decoded[..., :3], np.stack(frames))
