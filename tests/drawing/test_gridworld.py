"""Grid-world drawings: matplotlib figures and the Pillow frames of an episode."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from sbrlib.drawing.gridworld import CELL_COLOURS, draw_gridworld, episode_frames
from sbrlib.worlds.reward_design import PATHS, fire_map

ROBOT = (0x21, 0x71, 0xB5)


def _rgb(hex_colour):
    return tuple(int(hex_colour[i:i + 2], 16) for i in (1, 3, 5))


def test_episode_frames_show_the_robot_where_it_is():
    world = fire_map()
    frames = episode_frames(world, PATHS["A"], cell_px=40)
    assert len(frames) == 7
    assert all(f.shape == (4 * 40 + 20, 7 * 40, 3) and f.dtype == np.uint8 for f in frames)
    # frame 3: the robot stands in fire at (2, 3); the fire cell (2, 2) it left is fire-coloured
    assert tuple(frames[3][2 * 40 + 19, 3 * 40 + 19]) == ROBOT
    assert tuple(frames[3][2 * 40 + 35, 2 * 40 + 35]) == _rgb(CELL_COLOURS["F"])
    assert tuple(frames[0][2 * 40 + 19, 3 * 40 + 19]) == _rgb(CELL_COLOURS["F"])


def test_episode_frames_reject_tiny_cells():
    with pytest.raises(ValueError, match=r"cell_px must lie in \[16, 200\]"):
        episode_frames(fire_map(), [14], cell_px=4)


def test_draw_gridworld_with_values_policy_and_paths():
    world = fire_map(fire_reward=-10)
    values, policy = world.value_iteration(0.95)
    ax = draw_gridworld(world, values=values, policy=policy, paths=PATHS, title="t")
    assert ax.get_title() == "t"
    assert len(ax.get_legend().get_texts()) == 3
    plt.close(ax.figure)
