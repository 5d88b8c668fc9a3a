"""CartPole-v1 drawn offscreen: frame size and colours, where the cart and the pole are drawn, the
frames of a recorded episode."""

import gymnasium
import numpy as np
import pytest

from sbrlib.core.episode import run_env_episode
from sbrlib.drawing.cartpole_v1 import (
    _CART,
    _POLE,
    CARTPOLE_HEIGHT,
    CARTPOLE_WIDTH,
    cartpole_v1_frames,
    draw_cartpole_v1,
)
from sbrlib.drawing.gif import gif_bytes


def _columns_of(frame, colour):
    return np.nonzero(np.all(frame == colour, axis=-1).any(axis=0))[0]


def test_frame_size_and_a_handful_of_colours():
    frame = draw_cartpole_v1([0.0, 0.0, 0.0, 0.0], caption="step 0")
    assert frame.shape == (CARTPOLE_HEIGHT, CARTPOLE_WIDTH, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) <= 10  # encoded losslessly
    assert gif_bytes([frame, frame])[:6] == b"GIF89a"


def test_cart_follows_x_and_the_pole_leans_with_the_angle():
    centre = _columns_of(draw_cartpole_v1([0.0, 0, 0.0, 0]), _CART).mean()
    right = _columns_of(draw_cartpole_v1([1.0, 0, 0.0, 0]), _CART).mean()
    # 1 m to the right: 400 px over 5.2 m of track and margin, about 77 px
    assert right - centre == pytest.approx(400 / 5.2, abs=2)
    upright = _columns_of(draw_cartpole_v1([0.0, 0, 0.0, 0]), _POLE)
    leaning = _columns_of(draw_cartpole_v1([0.0, 0, 0.2, 0]), _POLE)  # positive: falling right
    assert upright.max() - upright.min() <= 8 and leaning.max() > upright.max() + 10


@pytest.mark.parametrize("bad", [[0.0, np.nan, 0.0, 0.0], [0.0, 0.0, 0.0], "abcd", None])
def test_bad_state_raises(bad):
    with pytest.raises(ValueError, match="4 finite numbers"):
        draw_cartpole_v1(bad)


def test_an_episode_is_drawn_every_second_step_and_at_its_end():
    env = gymnasium.make("CartPole-v1")
    episode = run_env_episode(lambda observation: 1, env, seed=0)  # always right: falls soon
    frames = cartpole_v1_frames(episode)
    steps = episode.steps
    assert 5 < steps < 60 and episode.terminated
    assert len(frames) == 1 + steps // 2 + steps % 2
    np.testing.assert_array_equal(frames[0], draw_cartpole_v1(episode.observations[0], "step 0"))
    np.testing.assert_array_equal(frames[-1], draw_cartpole_v1(episode.observations[-1],
                                                            f"step {steps}"))
