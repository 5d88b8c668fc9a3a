"""Drawing a GridWorld: matplotlib figures (cells, state numbers, values as colours, arrows, paths)
and Pillow frames of an episode (uint8 RGB arrays, drawn offscreen, for GIFs).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import Normalize
from PIL import Image, ImageDraw

from sbrlib.worlds.gridworld import ACTION_ARROWS, GridWorld

CELL_COLOURS = {"O": "#4a4a4a", "G": "#7ccf7c", "F": "#f28c28", "R": "#9ecae1", ".": "#f7f7f7"}
PATH_COLOURS = ("#08519c", "#7b3294", "#01665e", "#000000")  # none of them a cell colour


def draw_gridworld(world: GridWorld, ax=None, *, values=None, policy=None, numbers: bool = False,
                   paths: dict[str, list[int]] | None = None, title: str | None = None,
                   cmap: str = "viridis", value_labels: bool = True):
    """Draw ``world`` on ``ax`` (a new figure if None) and return the axes.

    Args:
        values: optional per-state values, shape (n_states,), shown as cell colours and numbers.
        policy: optional per-state actions 1-4 (0 for none), shown as arrows.
        numbers: label each cell with its state number (the homework's Table 2).
        paths: optional {label: [states...]} drawn as lines through the cell centres.
        value_labels: write each value in its cell (off for small panels, where the colours
            carry the values).
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(0.9 * world.n_cols + 0.6, 0.9 * world.n_rows + 0.4))
    norm = None
    if values is not None:
        values = np.asarray(values, dtype=float)
        finite = values[np.isfinite(values)]
        low, high = finite.min(), finite.max()
        norm = Normalize(low, high if high > low else low + 1)
        colour_of = plt.get_cmap(cmap)
    for state in range(world.n_states):
        row, col = world.position(state)
        kind = world.cell(state)
        colour = CELL_COLOURS[kind]
        if values is not None and np.isfinite(values[state]) and kind != "O":
            colour = colour_of(norm(values[state]))
        ax.add_patch(plt.Rectangle((col, row), 1, 1, facecolor=colour, edgecolor="white", lw=2))
        if kind == "F" and values is not None:  # the value hides the fire colour: frame it
            ax.add_patch(plt.Rectangle((col + 0.06, row + 0.06), 0.88, 0.88, fill=False,
                                       edgecolor=CELL_COLOURS["F"], lw=3))
        if kind in "GRF":
            ax.text(col + 0.12, row + 0.2, kind, ha="left", va="center",
                    fontsize=11, fontweight="bold", color="black")
        if numbers and kind != "O":
            ax.text(col + 0.5, row + 0.5, str(state), ha="center", va="center", fontsize=13)
        if value_labels and values is not None and np.isfinite(values[state]):
            dark = norm(values[state]) < 0.55
            ax.text(col + 0.5, row + 0.78, f"{values[state]:.2f}", ha="center", va="center",
                    fontsize=9, color="white" if dark else "black")
        if policy is not None and policy[state] in ACTION_ARROWS:
            ax.text(col + 0.5, row + 0.42, ACTION_ARROWS[int(policy[state])], ha="center",
                    va="center", fontsize=16, color="crimson")
    paths = paths or {}
    for i, (label, states) in enumerate(paths.items()):
        offset = 0.5 + 0.08 * (i - (len(paths) - 1) / 2)  # overlapping paths side by side
        points = np.array([world.position(s) for s in states], dtype=float) + offset
        colour = PATH_COLOURS[i % len(PATH_COLOURS)]
        ax.plot(points[:, 1], points[:, 0], lw=3, alpha=0.85, color=colour, label=label)
        ax.plot(points[-1, 1], points[-1, 0], "o", color=colour)
    if paths:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=min(len(paths), 3),
                  frameon=False)
    ax.set_xlim(0, world.n_cols)
    ax.set_ylim(world.n_rows, 0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title)
    return ax


def episode_frames(world: GridWorld, states: list[int], cell_px: int = 40,
                   label: str = "") -> list[np.ndarray]:
    """One frame per visited state: the map, the trail so far and the robot as a blue disc.

    Returns a list of len(states) uint8 arrays (n_rows * cell_px + 20, n_cols * cell_px, 3); the
    caption strip below the map starts with ``label``, gives the step number and says when the
    robot is in fire.
    """
    if not 16 <= cell_px <= 200:
        raise ValueError(f"cell_px must lie in [16, 200], got {cell_px}")
    width, height = world.n_cols * cell_px, world.n_rows * cell_px
    background = Image.new("RGB", (width, height + 20), "white")
    draw = ImageDraw.Draw(background)
    for state in range(world.n_states):
        row, col = world.position(state)
        kind = world.cell(state)
        box = (col * cell_px, row * cell_px, (col + 1) * cell_px - 2, (row + 1) * cell_px - 2)
        draw.rectangle(box, fill=CELL_COLOURS[kind])
        if kind in "GRF":
            draw.text((box[0] + 4, box[1] + 3), kind, fill="black")

    def centre(state: int) -> tuple[float, float]:
        row, col = world.position(state)
        return (col + 0.5) * cell_px - 1, (row + 0.5) * cell_px - 1

    frames = []
    for t, state in enumerate(states):
        image = background.copy()
        draw = ImageDraw.Draw(image)
        if t > 0:
            draw.line([centre(s) for s in states[:t + 1]], fill="#6a51a3", width=3)
        x, y = centre(state)
        radius = 0.3 * cell_px
        draw.ellipse((x - radius, y - radius, x + radius, y + radius), fill="#2171b5",
                     outline="black")
        caption = f"{label}  step {t}".strip()
        if world.cell(state) == "F":
            caption += "  in fire!"
        if state == world.goal:
            caption += "  goal reached"
        draw.text((4, height + 4), caption, fill="black")
        frames.append(np.asarray(image))
    return frames
