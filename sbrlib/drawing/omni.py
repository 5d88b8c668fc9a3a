"""Pictures of the ball chase: a top view drawn offscreen with Pillow (never inside the physics).

A frame is ``(FRAME_SIZE, FRAME_SIZE, 3)`` uint8 RGB: the arena's floor with a grid line every
metre, the walls around it, the robot (its body, a line from its centre to its front wheel showing
the heading, its three wheels as small bars along their rolling directions), the ball and a caption
(``step N`` by default). It is drawn in a handful of flat colours without anti-aliasing, so
:func:`sbrlib.drawing.gif.gif_bytes` encodes episodes losslessly with a palette of exactly those
colours; show them with :func:`sbrlib.drawing.gif.show_gif`.
"""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw

from sbrlib.worlds.omni import OmniArena

PIXELS_PER_METRE = 70
FRAME_SIZE = 308  # pixels: the 4 m arena plus its 0.2 m walls on both sides

_FLOOR, _WALL, _GRID = (246, 246, 240), (150, 150, 150), (210, 210, 210)
_WHEEL, _BODY, _BALL, _TEXT = (40, 40, 40), (45, 95, 170), (220, 40, 40), (0, 0, 0)
_HEADING = (210, 210, 210)


def draw_arena(arena: OmniArena, caption: str | None = None) -> np.ndarray:
    """The arena's current state seen from above, uint8 array (FRAME_SIZE, FRAME_SIZE, 3).

    ``caption`` replaces the default top-left text ``step N``.
    """
    p = arena.params
    s = PIXELS_PER_METRE
    centre = FRAME_SIZE / 2

    def to_pixels(x: float, y: float) -> tuple[float, float]:
        """World metres (origin at the arena's centre, y up) to pixels (y down)."""
        return centre + x * s, centre - y * s

    image = Image.new("RGB", (FRAME_SIZE, FRAME_SIZE), _WALL)
    draw = ImageDraw.Draw(image)
    draw.fontmode = "1"  # no anti-aliasing: every pixel is one of the few colours above
    h = p.half
    draw.rectangle((*to_pixels(-h, h), *to_pixels(h, -h)), fill=_FLOOR)
    for k in range(-math.floor(h), math.floor(h) + 1):
        if abs(k) < h:
            draw.line((*to_pixels(k, -h), *to_pixels(k, h)), fill=_GRID)
            draw.line((*to_pixels(-h, k), *to_pixels(h, k)), fill=_GRID)

    x, y, heading, ball_x, ball_y = arena.state()[:5]
    r = p.robot_radius * s
    cx, cy = to_pixels(x, y)
    draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=_BODY)
    # the heading: a line from the centre to the front wheel, which is drawn over its end
    front = to_pixels(x + p.wheel_distance * math.cos(heading),
                      y + p.wheel_distance * math.sin(heading))
    draw.line((cx, cy, *front), fill=_HEADING, width=3)
    for angle in p.wheel_angles_deg:
        a = heading + math.radians(angle)
        wx, wy = to_pixels(x + p.wheel_distance * math.cos(a), y + p.wheel_distance * math.sin(a))
        # the wheel rolls along the tangent: a bar across the radius, 6 cm long
        tx, ty = -math.sin(a) * 0.03 * s, -math.cos(a) * 0.03 * s
        draw.line((wx - tx, wy - ty, wx + tx, wy + ty), fill=_WHEEL, width=4)

    br = p.ball_radius * s
    bx, by = to_pixels(ball_x, ball_y)
    draw.ellipse((bx - br, by - br, bx + br, by + br), fill=_BALL)
    draw.text((4, 0), f"step {arena.steps}" if caption is None else caption, fill=_TEXT)
    return np.asarray(image)
