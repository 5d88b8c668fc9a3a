"""Pictures of the robot: frames drawn offscreen with Pillow, episodes as looping GIFs.

A frame is a side view, ``(FRAME_HEIGHT, FRAME_WIDTH, 3)`` uint8 RGB: the floor with a tick every
5 cm (a long one every 50 cm; the camera follows the robot, so travel shows as moving ticks), the
wheel with spokes (so rotation shows), the chassis, the two sensor rays down to the floor and the
step number. Nothing opens a window: GIFs are shown inline with ``IPython.display.Image``.
"""

from __future__ import annotations

import io
import math
from typing import TYPE_CHECKING

import imageio.v3 as iio
import numpy as np
from PIL import Image, ImageDraw

if TYPE_CHECKING:
    from IPython.display import Image as IPythonImage

    from sbrlib.robot import Robot

FRAME_WIDTH, FRAME_HEIGHT = 400, 200  # pixels
PIXELS_PER_METRE = 750
FLOOR_Y = 175  # pixel row of the floor
FRAME_SKIP = 2  # control steps per recorded frame: 25 frames per second of robot time
GIF_FPS = 25  # plays the recorded episode in real time

_SKY, _FLOOR, _TICK = (246, 246, 240), (150, 150, 150), (70, 70, 70)
_TYRE, _SPOKE, _CHASSIS, _RAY, _TEXT = (40, 40, 40), (210, 210, 210), (45, 95, 170), \
    (220, 40, 40), (0, 0, 0)
_GAP = (255, 255, 255)  # between side-by-side episodes
# Frames use only these colours, so a GIF is a lossless 9-colour palette image.
_PALETTE = Image.new("P", (1, 1))
_PALETTE.putpalette([c for colour in (_SKY, _FLOOR, _TICK, _TYRE, _SPOKE, _CHASSIS, _RAY, _TEXT,
                                      _GAP) for c in colour])


def records_frame(robot: Robot) -> bool:
    """True after the steps an episode's GIF shows: every FRAME_SKIP-th step, and the last."""
    return robot.steps % FRAME_SKIP == 0 or robot.done


def draw_frame(robot: Robot, caption: str | None = None) -> np.ndarray:
    """The robot's current state as an RGB image, uint8 array (FRAME_HEIGHT, FRAME_WIDTH, 3).

    ``caption`` replaces the default top-left text ``step N``.
    """
    p = robot.params
    image = Image.new("RGB", (FRAME_WIDTH, FRAME_HEIGHT), _SKY)
    draw = ImageDraw.Draw(image)
    draw.fontmode = "1"  # no anti-aliasing: every pixel is one of a few colours (small GIFs)
    centre_x = FRAME_WIDTH / 2
    s = PIXELS_PER_METRE

    def to_pixels(x: float, y: float) -> tuple[float, float]:
        """World metres (relative to the axle's x) to pixel coordinates."""
        return centre_x + x * s, FLOOR_Y - y * s

    # floor and ticks every 5 cm, fixed to the world so they slide as the robot travels
    draw.rectangle((0, FLOOR_Y, FRAME_WIDTH, FRAME_HEIGHT), fill=_FLOOR)
    tick = 0.05
    first = math.floor((robot.x - centre_x / s) / tick)
    for k in range(first, first + int(FRAME_WIDTH / (tick * s)) + 2):
        px = centre_x + (k * tick - robot.x) * s
        long = k % 10 == 0
        draw.line((px, FLOOR_Y, px, FLOOR_Y + (10 if long else 4)), fill=_TICK, width=2 if long
                  else 1)

    # chassis: a rotated rectangle whose centre sits chassis_lift above the axle
    r = p.wheel_radius
    tilt = robot.tilt
    cos, sin = math.cos(tilt), math.sin(tilt)

    def chassis_point(u: float, v: float) -> tuple[float, float]:
        """Chassis-local (right u, up v, from the axle) to pixels; leaning right is clockwise."""
        return to_pixels(u * cos + v * sin, r - u * sin + v * cos)

    half_w, half_h, lift = p.chassis_width / 2, p.chassis_height / 2, p.chassis_lift
    corners = [chassis_point(u, lift + v) for u, v in
               ((-half_w, -half_h), (half_w, -half_h), (half_w, half_h), (-half_w, half_h))]
    draw.line((chassis_point(0, 0), chassis_point(0, lift - half_h)), fill=_CHASSIS, width=4)
    draw.polygon(corners, fill=_CHASSIS)

    # sensor rays: from each bottom corner along the chassis' "down" to the floor
    for reading, corner in zip(robot.sensor_readings(), corners[:2], strict=True):
        length = reading / 100.0 * s
        end = (corner[0] - length * sin, corner[1] + length * cos)
        draw.line((corner, end), fill=_RAY, width=1)
        draw.rectangle((corner[0] - 3, corner[1] - 2, corner[0] + 3, corner[1] + 2), fill=_RAY)

    # wheel with four spokes
    cx, cy = to_pixels(0.0, r)
    radius = r * s
    draw.ellipse((cx - radius, cy - radius, cx + radius, cy + radius), fill=_TYRE)
    turn = robot.wheel_angle
    for k in range(4):
        a = turn + k * math.pi / 4
        dx, dy = 0.8 * radius * math.cos(a), -0.8 * radius * math.sin(a)
        draw.line((cx - dx, cy + dy, cx + dx, cy - dy), fill=_SPOKE, width=2)

    draw.text((6, 4), f"step {robot.steps}" if caption is None else caption, fill=_TEXT)
    return np.asarray(image)


def gif_bytes(frames, fps: float = GIF_FPS) -> bytes:
    """Encode frames (a list of uint8 arrays (H, W, 3), all one size) as a looping GIF.

    Frames drawn in the robot's colours (:func:`draw_frame`) use its fixed 9-colour palette,
    which is exact and fast; frames with other colours get a palette made from the frames.
    """
    frames = list(frames)
    if not frames:
        raise ValueError("need at least one frame to make a GIF")
    if not 0 < fps <= 100:
        raise ValueError(f"fps must lie in (0, 100], got {fps}")
    palette = _PALETTE if _in_palette(frames) else _adaptive_palette(frames)
    indices = np.stack([np.asarray(Image.fromarray(frame).quantize(
        palette=palette, dither=Image.Dither.NONE)) for frame in frames])
    buffer = io.BytesIO()
    iio.imwrite(buffer, indices, extension=".gif", mode="P", is_batch=True,
                palette=bytes(palette.getpalette()), duration=1000.0 / fps, loop=0)
    return buffer.getvalue()


def _colours(frame: np.ndarray) -> set[int]:
    rgb = frame.reshape(-1, 3).astype(np.uint32)
    return set(np.unique((rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2]).tolist())


_PALETTE_COLOURS = _colours(np.array(_PALETTE.getpalette()[:27], dtype=np.uint8))


def _in_palette(frames) -> bool:
    """True if the first, middle and last frames use only the robot palette's colours."""
    samples = {0, len(frames) // 2, len(frames) - 1}
    return all(_colours(frames[i]) <= _PALETTE_COLOURS for i in samples)


def _adaptive_palette(frames) -> Image.Image:
    """A palette of at most 256 colours for up to 32 evenly spaced frames stacked together."""
    picks = np.linspace(0, len(frames) - 1, min(len(frames), 32)).round().astype(int)
    stack = np.concatenate([frames[i] for i in picks], axis=0)
    return Image.fromarray(stack).quantize(colors=256, method=Image.Quantize.MEDIANCUT)


def show_gif(frames, fps: float = GIF_FPS) -> IPythonImage:
    """An inline-displayable looping GIF of the frames (the last expression of a notebook cell)."""
    from IPython.display import Image as IPythonImage

    return IPythonImage(data=gif_bytes(frames, fps), format="gif")


def side_by_side(left_frames, right_frames, labels: tuple[str, str] | None = None,
                 gap: int = 4) -> list[np.ndarray]:
    """Two episodes' frames next to each other; the shorter one holds its last frame.

    ``labels`` are written at the top right of each half. Returns frames of shape
    (H, W_left + gap + W_right, 3), as many as the longer episode.
    """
    left_frames, right_frames = list(left_frames), list(right_frames)
    if not left_frames or not right_frames:
        raise ValueError("both episodes need at least one frame")
    height = left_frames[0].shape[0]
    if right_frames[0].shape[0] != height:
        raise ValueError(f"frame heights differ: {height} and {right_frames[0].shape[0]}")
    spacer = np.full((height, gap, 3), _GAP, dtype=np.uint8)
    if labels is not None:
        left_frames = [_labelled(frame, labels[0]) for frame in left_frames]
        right_frames = [_labelled(frame, labels[1]) for frame in right_frames]
    count = max(len(left_frames), len(right_frames))
    return [np.concatenate([left_frames[min(i, len(left_frames) - 1)], spacer,
                            right_frames[min(i, len(right_frames) - 1)]], axis=1)
            for i in range(count)]


def _labelled(frame: np.ndarray, label: str) -> np.ndarray:
    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    draw.fontmode = "1"
    width = draw.textlength(label)
    draw.text((image.width - width - 6, 4), label, fill=_TEXT)
    return np.asarray(image)
