"""Pictures of the balancing robot: a side view drawn offscreen with Pillow.

A frame is ``(FRAME_HEIGHT, FRAME_WIDTH, 3)`` uint8 RGB: the floor with a tick every 5 cm (a long
one every 50 cm; the camera follows the robot, so travel shows as moving ticks), the wheel with
spokes (so rotation shows), the chassis, the two sensor rays down to the floor and the step
number. Frames use a handful of colours, so :func:`sbrlib.drawing.gif.gif_bytes` encodes them
losslessly. Nothing here changes the robot: drawing reads its state.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

if TYPE_CHECKING:
    from sbrlib.worlds.robot import Robot

FRAME_WIDTH, FRAME_HEIGHT = 400, 200  # pixels
PIXELS_PER_METRE = 750
FLOOR_Y = 175  # pixel row of the floor
FRAME_SKIP = 2  # control steps per recorded frame: 25 frames per second of robot time

_SKY, _FLOOR, _TICK = (246, 246, 240), (150, 150, 150), (70, 70, 70)
_TYRE, _SPOKE, _CHASSIS, _RAY, _TEXT = (40, 40, 40), (210, 210, 210), (45, 95, 170), \
    (220, 40, 40), (0, 0, 0)


def is_recorded_step(steps: int, done: bool) -> bool:
    """True if an episode's GIF shows the state after ``steps`` steps: every FRAME_SKIP-th step,
    and the last (``done``)."""
    return steps % FRAME_SKIP == 0 or done


def chassis_to_pixels(robot: Robot, u: float, v: float) -> tuple[float, float]:
    """Frame pixel (column, row) of the chassis point ``u`` metres right of and ``v`` metres
    above the axle, in the chassis' own frame (it tilts with the robot; leaning right is
    clockwise). The camera centres the axle horizontally."""
    cos, sin = math.cos(robot.tilt), math.sin(robot.tilt)
    x = u * cos + v * sin
    y = robot.params.wheel_radius - u * sin + v * cos
    return FRAME_WIDTH / 2 + x * PIXELS_PER_METRE, FLOOR_Y - y * PIXELS_PER_METRE


def draw_robot(robot: Robot, caption: str | None = None) -> np.ndarray:
    """The robot's current state as an RGB image, uint8 array (FRAME_HEIGHT, FRAME_WIDTH, 3).

    ``caption`` replaces the default top-left text ``step N``.
    """
    p = robot.params
    image = Image.new("RGB", (FRAME_WIDTH, FRAME_HEIGHT), _SKY)
    draw = ImageDraw.Draw(image)
    draw.fontmode = "1"  # no anti-aliasing: every pixel is one of a few colours (small GIFs)
    s = PIXELS_PER_METRE

    # floor and ticks every 5 cm, fixed to the world so they slide as the robot travels
    draw.rectangle((0, FLOOR_Y, FRAME_WIDTH, FRAME_HEIGHT), fill=_FLOOR)
    tick = 0.05
    first = math.floor((robot.x - FRAME_WIDTH / 2 / s) / tick)
    for k in range(first, first + int(FRAME_WIDTH / (tick * s)) + 2):
        px = FRAME_WIDTH / 2 + (k * tick - robot.x) * s
        long = k % 10 == 0
        draw.line((px, FLOOR_Y, px, FLOOR_Y + (10 if long else 4)), fill=_TICK, width=2 if long
                  else 1)

    # chassis: a rotated rectangle whose centre sits chassis_lift above the axle
    half_w, half_h, lift = p.chassis_width / 2, p.chassis_height / 2, p.chassis_lift
    corners = [chassis_to_pixels(robot, u, lift + v) for u, v in
               ((-half_w, -half_h), (half_w, -half_h), (half_w, half_h), (-half_w, half_h))]
    draw.line((chassis_to_pixels(robot, 0, 0), chassis_to_pixels(robot, 0, lift - half_h)),
              fill=_CHASSIS, width=4)
    draw.polygon(corners, fill=_CHASSIS)

    # sensor rays: from each bottom corner along the chassis' "down" to the floor
    cos, sin = math.cos(robot.tilt), math.sin(robot.tilt)
    for reading, corner in zip(robot.sensor_readings(), corners[:2], strict=True):
        length = reading / 100.0 * s
        end = (corner[0] - length * sin, corner[1] + length * cos)
        draw.line((corner, end), fill=_RAY, width=1)
        draw.rectangle((corner[0] - 3, corner[1] - 2, corner[0] + 3, corner[1] + 2), fill=_RAY)

    # wheel with four spokes
    cx, cy = chassis_to_pixels(robot, 0.0, 0.0)
    radius = p.wheel_radius * s
    draw.ellipse((cx - radius, cy - radius, cx + radius, cy + radius), fill=_TYRE)
    turn = robot.wheel_angle
    for k in range(4):
        a = turn + k * math.pi / 4
        dx, dy = 0.8 * radius * math.cos(a), -0.8 * radius * math.sin(a)
        draw.line((cx - dx, cy + dy, cx + dx, cy - dy), fill=_SPOKE, width=2)

    draw.text((6, 4), f"step {robot.steps}" if caption is None else caption, fill=_TEXT)
    return np.asarray(image)
