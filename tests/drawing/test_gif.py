"""GIFs: lossless animations that play once, exact palettes, two episodes side by side."""

import base64
import re

import imageio.v3 as iio
import IPython.core.formatters
import numpy as np
import pytest

from sbrlib.drawing.gif import InlineGif, gif_bytes, show_gif, side_by_side
from sbrlib.drawing.robot import FRAME_HEIGHT, FRAME_WIDTH, draw_robot
from sbrlib.worlds.robot import Robot


def robot_at(tilt):
    robot = Robot()
    robot.reset(np.random.default_rng(0), tilt=tilt)
    return robot


def test_gif_is_lossless_timed_and_plays_once():
    robot = robot_at(0.1)
    frames = [draw_robot(robot)]
    for _ in range(3):
        robot.step(0.0)
        frames.append(draw_robot(robot))
    data = gif_bytes(frames, fps=25)
    assert data[:6] == b"GIF89a"
    back = iio.imread(data, index=None)
    np.testing.assert_array_equal(back[..., :3], np.stack(frames))
    meta = iio.immeta(data)
    assert meta["duration"] == 40
    # no NETSCAPE2.0 application extension: the viewer plays the frames once and stops
    assert "loop" not in meta and b"NETSCAPE2.0" not in data
    with pytest.raises(ValueError, match="at least one frame"):
        gif_bytes([])
    with pytest.raises(ValueError, match="fps"):
        gif_bytes(frames, fps=0)


def test_a_shown_gif_is_html_that_carries_its_alt_text_and_the_gif_itself():
    frames = [np.full((8, 8, 3), value, np.uint8) for value in (0, 255)]
    shown = show_gif(frames, alt='The robot "falls" <fast> & far', fps=10)
    assert isinstance(shown, InlineGif) and shown.data == gif_bytes(frames, fps=10)
    page = shown._repr_html_()
    match = re.fullmatch(r'<img src="data:image/gif;base64,([A-Za-z0-9+/=]+)" '
                         r'alt="([^"]*)" style="max-width:100%;height:auto">', page)
    assert match, page
    assert base64.b64decode(match[1]) == shown.data
    assert match[2] == "The robot &quot;falls&quot; &lt;fast&gt; &amp; far"
    formatted, _ = IPython.core.formatters.DisplayFormatter().format(shown)
    assert set(formatted) == {"text/html", "text/plain"}  # no image/gif without its alt text
    for blank in ("", "   ", None, 3):
        with pytest.raises(ValueError, match="a GIF needs alt text"):
            show_gif(frames, alt=blank)
    with pytest.raises(TypeError, match="alt"):
        show_gif(frames)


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


def test_many_colours_get_an_adaptive_palette():
    # a smooth gradient has 4096 colours: the GIF keeps it within a small error
    ramp = np.linspace(0, 255, 64).astype(np.uint8)
    frame = np.stack([*np.meshgrid(ramp, ramp), np.full((64, 64), 100, np.uint8)], axis=2)
    decoded = iio.imread(gif_bytes([frame]), index=0)[..., :3]
    assert np.abs(decoded.astype(int) - frame.astype(int)).mean() < 4
