"""Pictures of gymnasium's CartPole-v1 drawn offscreen with Pillow, for inline GIFs.

gymnasium draws CartPole with pygame (``render_mode="rgb_array"`` needs it installed); the state
alone says everything a picture shows, so :func:`draw_cartpole_v1` draws it from the 4 numbers
``(cart x m, cart velocity, pole angle rad, pole angular velocity)``, which are also CartPole's
observation. A frame is ``(CARTPOLE_HEIGHT, CARTPOLE_WIDTH, 3)`` uint8 RGB in a handful of
colours (:func:`sbrlib.drawing.gif.gif_bytes` encodes it losslessly): the track from -2.4 to 2.4 m
with its ends marked, the cart, the pole (1 m long, red), its angle limit (12 degrees) as two faint
lines, and a caption. :func:`cartpole_v1_frames` draws a recorded episode
(:func:`sbrlib.core.episode.run_env_episode`) at the steps the course's GIFs show
(:func:`sbrlib.drawing.robot.is_recorded_step`: every second step, 25 frames per second of
CartPole's 50 steps per second).

    episode = run_env_episode(policy, gymnasium.make("CartPole-v1"), seed=0)
    sbrlib.show_gif(cartpole_v1_frames(episode))
"""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw

from sbrlib.drawing.robot import is_recorded_step

CARTPOLE_WIDTH, CARTPOLE_HEIGHT = 400, 200  # pixels
X_LIMIT = 2.4  # m: CartPole-v1 terminates when |x| > 2.4
ANGLE_LIMIT = math.radians(12.0)  # CartPole-v1 terminates when |angle| > 12 degrees
POLE_LENGTH = 1.0  # m (gymnasium's pole half-length is 0.5)
_SCALE = CARTPOLE_WIDTH / (2 * X_LIMIT + 0.4)  # pixels per metre, a little margin each side
_TRACK_Y = 160  # pixel row of the track
_CART_W, _CART_H = 0.5 * _SCALE, 0.3 * _SCALE

_SKY, _TRACK, _MARK = (246, 246, 240), (150, 150, 150), (70, 70, 70)
_CART, _WHEEL, _POLE, _LIMIT, _TEXT = (45, 95, 170), (40, 40, 40), (220, 40, 40), \
    (210, 210, 210), (0, 0, 0)


def draw_cartpole_v1(state, caption: str | None = None) -> np.ndarray:
    """CartPole's state ``(x, x_dot, theta, theta_dot)`` as an RGB frame, uint8 array
    (CARTPOLE_HEIGHT, CARTPOLE_WIDTH, 3); ``caption`` is written at the top left.

    Raises:
        ValueError: not 4 finite numbers.
    """
    try:
        values = np.asarray(state, dtype=float).reshape(-1)
        valid = values.shape == (4,) and bool(np.all(np.isfinite(values)))
    except (TypeError, ValueError):
        valid = False
    if not valid:
        raise ValueError(f"state must be CartPole's 4 finite numbers (x, x_dot, theta, "
                         f"theta_dot), got {state!r}")
    x, _, theta, _ = values
    image = Image.new("RGB", (CARTPOLE_WIDTH, CARTPOLE_HEIGHT), _SKY)
    draw = ImageDraw.Draw(image)
    draw.fontmode = "1"  # no anti-aliasing: every pixel is one of a few colours (small GIFs)

    def px(metres: float) -> float:
        return CARTPOLE_WIDTH / 2 + metres * _SCALE

    draw.rectangle((0, _TRACK_Y, CARTPOLE_WIDTH, CARTPOLE_HEIGHT), fill=_TRACK)
    for limit in (-X_LIMIT, X_LIMIT):
        draw.line((px(limit), _TRACK_Y - 12, px(limit), _TRACK_Y + 12), fill=_MARK, width=3)
    draw.line((px(0), _TRACK_Y, px(0), _TRACK_Y + 6), fill=_MARK, width=1)

    cx = px(x)
    top = _TRACK_Y - _CART_H
    pivot = (cx, top + 4)
    length = POLE_LENGTH * _SCALE
    for limit in (-ANGLE_LIMIT, ANGLE_LIMIT):  # the angle limit, faint
        end = (pivot[0] + length * math.sin(limit), pivot[1] - length * math.cos(limit))
        draw.line((pivot, end), fill=_LIMIT, width=1)
    draw.rectangle((cx - _CART_W / 2, top, cx + _CART_W / 2, _TRACK_Y - 3), fill=_CART)
    for wheel_x in (cx - _CART_W / 3, cx + _CART_W / 3):
        draw.ellipse((wheel_x - 4, _TRACK_Y - 7, wheel_x + 4, _TRACK_Y + 1), fill=_WHEEL)
    end = (pivot[0] + length * math.sin(theta), pivot[1] - length * math.cos(theta))
    draw.line((pivot, end), fill=_POLE, width=6)
    draw.ellipse((pivot[0] - 3, pivot[1] - 3, pivot[0] + 3, pivot[1] + 3), fill=_LIMIT)
    if caption:
        draw.text((6, 4), caption, fill=_TEXT)
    return np.asarray(image)


def cartpole_v1_frames(episode) -> list[np.ndarray]:
    """The frames of a recorded CartPole-v1 episode (an :class:`~sbrlib.core.episode.Episode` whose
    observations are CartPole's states): its start, every second step and its last, each
    captioned with its step number."""
    steps = len(episode.observations) - 1
    return [draw_cartpole_v1(observation, f"step {t}")
            for t, observation in enumerate(episode.observations)
            if is_recorded_step(t, t == steps)]
