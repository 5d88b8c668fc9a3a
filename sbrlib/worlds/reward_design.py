"""The fire map of Chapter 2: three ways to the goal, and which one a reward design picks.

The map (``FIRE_MAP``; states are numbered row-major, 7 to a row)::

    col    0123456
    row 0  .......    C  up, along the top row behind the wall, down: 10 steps, never next to fire
    row 1  .OOOOO.
    row 2  R.FFF.G    A  straight ahead through three fire cells: 6 steps
    row 3  .......    B  down, through the gap between the fire and the outer wall, up: 8 steps

Path B is the narrow gap: moving right along row 3, a slip up lands in fire (columns 2-4) and a
slip down bumps into the outer wall. Along the top row of path C a slip only bumps into a wall.

The robot's preferred path is its greedy policy followed from the start without slipping
(:meth:`GridWorld.follow`): "A" if that path enters fire, else "B" if it passes through the gap
below the fire, else "C" (it then crosses column 3 on the top row, the only way left), and None if
it never reaches the goal. Every way from R to G crosses column 3 in row 0, 2 or 3, so these four
answers cover every greedy policy.

Above slip 1/2 a sideways slide is likelier than the intended move and the robot may aim sideways on
purpose, so its plan is no longer the path it means to take: :func:`preferred_path` refuses it.
"""

from __future__ import annotations

from sbrlib.worlds.gridworld import GridWorld

FIRE_MAP = (".......", ".OOOOO.", "R.FFF.G", ".......")
_COLS = len(FIRE_MAP[0])
PATHS = {
    "A": [14, 15, 16, 17, 18, 19, 20],
    "B": [14, 21, 22, 23, 24, 25, 26, 27, 20],
    "C": [14, 7, 0, 1, 2, 3, 4, 5, 6, 13, 20],
}
PATH_NAMES = {
    "A": "A: shortest, through the fire",
    "B": "B: the gap beside the fire",
    "C": "C: the long way round",
    None: "none: never reaches the goal",
}
GAP = frozenset({3 * _COLS + 2, 3 * _COLS + 3, 3 * _COLS + 4})  # row 3 below the fire
MAX_PLANNING_SLIP = 0.5


def fire_map(**kwargs) -> GridWorld:
    """The Chapter 2 map as a GridWorld; ``kwargs`` (rewards, slip, seed) go to GridWorld."""
    return GridWorld(list(FIRE_MAP), **kwargs)


def which_path(world: GridWorld, states: list[int]) -> str | None:
    """Name the route of ``states`` on the fire map: "A", "B", "C", or None if it misses the goal.

    Raises:
        ValueError: ``world`` is not the fire map.
    """
    if tuple(world.rows) != FIRE_MAP:
        raise ValueError("which_path names the paths of the Chapter 2 fire map only "
                         "(sbrlib.worlds.reward_design.fire_map)")
    if not states or states[-1] != world.goal:
        return None
    if any(world.cell(s) == "F" for s in states):
        return "A"
    if GAP.intersection(states):
        return "B"
    return "C"


def preferred_path(world: GridWorld, policy) -> str | None:
    """Which path ``policy`` (actions, shape (n_states,)) takes from the start: "A"|"B"|"C"|None.

    Raises:
        ValueError: ``world`` is not the fire map, or its slip is above 1/2 (see the module
            docstring).
    """
    if world.slip > MAX_PLANNING_SLIP:
        raise ValueError(f"preferred_path needs slip in [0, {MAX_PLANNING_SLIP}], got "
                         f"{world.slip}: above it the robot may aim sideways on purpose")
    return which_path(world, world.follow(policy))
