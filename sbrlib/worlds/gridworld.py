"""A grid world: the maze of Chapter 1 and the fire map of Chapter 2.

The world is drawn as ASCII, one character a cell:

    'R' the robot's start    'G' the goal    'O' an obstacle    'F' fire    '.' free floor

States are numbered row-major from 0 (state = row * n_cols + col), as in the homework's Table 2.
Actions are 1 Up, 2 Right, 3 Down, 4 Left.

Dynamics: the robot moves one cell in the chosen direction; a move into the outer wall or into an
obstacle leaves it where it is. With ``slip`` > 0 the robot slides sideways instead: with
probability ``slip / 2`` to each side of the intended direction (a sideways move is blocked by walls
and obstacles like any other).

Rewards are paid for the cell a step ends in: ``goal_reward`` for reaching the goal,
``fire_reward`` for ending in fire, ``step_reward`` for any other step (bumping a wall included).
The defaults are the homework's: -1 a step, 0 for the step that reaches the goal, and fire no worse
than floor until you design it to be.

Episode end: reaching the goal (terminal; its value is 0). With gamma = 1 the step and fire rewards
must not be positive: a robot could collect a positive one forever, so no value would be finite.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sbrlib.core.episode import Episode
from sbrlib.core.validation import require_discount, require_index, require_number

ACTION_NAMES = {1: "Up", 2: "Right", 3: "Down", 4: "Left"}
ACTION_ARROWS = {1: "↑", 2: "→", 3: "↓", 4: "←"}
_MOVES = {1: (-1, 0), 2: (0, 1), 3: (1, 0), 4: (0, -1)}
_SIDEWAYS = {1: (4, 2), 2: (1, 3), 3: (2, 4), 4: (3, 1)}
CELL_TYPES = {"R": "start", "G": "goal", "O": "obstacle", "F": "fire", ".": "free"}
_VALID_ACTIONS = "1 (Up), 2 (Right), 3 (Down), 4 (Left)"


@dataclass(frozen=True, kw_only=True, eq=False)
class GridEpisode(Episode):
    """A grid :class:`~sbrlib.core.episode.Episode`: observations are the states s_0..s_T (int array
    (T+1,)), actions a_0..a_{T-1} (1-4, int array (T,)), rewards r_0..r_{T-1} (float (T,));
    terminated means the goal was reached."""

    @property
    def states(self) -> list[int]:
        """The visited states s_0..s_T as a list of ints, as the homework's Table 3 lists them."""
        return [int(s) for s in self.observations]

    @property
    def reached_goal(self) -> bool:
        return self.terminated


class GridWorld:
    """A grid world from an ASCII layout; see the module docstring for the specification.

    Args:
        layout: rows of equal length, as one string with newlines or a list of strings.
        step_reward: reward for a step that ends on floor (or the start), default -1.
        goal_reward: reward for the step that reaches the goal, default 0.
        fire_reward: reward for a step that ends in fire; default ``step_reward``.
        slip: probability in [0, 1] that a move goes sideways instead (half to each side).
        seed: seeds the generator that samples slips in :meth:`step`.
    """

    def __init__(
        self,
        layout: str | list[str],
        *,
        step_reward: float = -1.0,
        goal_reward: float = 0.0,
        fire_reward: float | None = None,
        slip: float = 0.0,
        seed: int | None = None,
    ):
        rows = _parse_layout(layout)
        fire_reward = step_reward if fire_reward is None else fire_reward
        step_reward, goal_reward, fire_reward = (
            require_number(name, value) for name, value in (
                ("step_reward", step_reward), ("goal_reward", goal_reward),
                ("fire_reward", fire_reward)))
        slip = require_number("slip", slip, 0.0, 1.0)

        self.rows = rows
        self.n_rows, self.n_cols = len(rows), len(rows[0])
        self.n_states = self.n_rows * self.n_cols
        self.cells = "".join(rows)
        self.start = self.cells.index("R")
        self.goal = self.cells.index("G")
        self.step_reward = float(step_reward)
        self.goal_reward = float(goal_reward)
        self.fire_reward = float(fire_reward)
        self.slip = float(slip)
        self.rng = np.random.default_rng(seed)

    @classmethod
    def homework_maze(cls, **kwargs) -> GridWorld:
        """The 4x4 maze of the homework: goal 3, start 4, obstacles 5, 8, 9 and 11."""
        return cls(["...G", "RO..", "OO.O", "...."], **kwargs)

    def __repr__(self) -> str:
        return f"GridWorld({self.rows!r}, slip={self.slip})"

    # --- geometry -------------------------------------------------------------------------
    def position(self, state: int) -> tuple[int, int]:
        """(row, col) of a state."""
        return divmod(self._valid_state(state), self.n_cols)

    def cell(self, state: int) -> str:
        """The layout character of a state: one of 'R', 'G', 'O', 'F', '.'."""
        return self.cells[self._valid_state(state)]

    def is_open(self, state: int) -> bool:
        """True for every state the robot can stand on (not an obstacle)."""
        return self.cell(state) != "O"

    def as_grid(self, per_state) -> np.ndarray:
        """Reshape a per-state array of shape (n_states,) to the map's shape (n_rows, n_cols)."""
        return np.asarray(per_state).reshape(self.n_rows, self.n_cols)

    # --- dynamics -------------------------------------------------------------------------
    def move(self, state: int, action: int) -> int:
        """Where the intended move leads, without slipping."""
        row, col = self.position(state)
        d_row, d_col = _MOVES[self._valid_action(action)]
        row, col = row + d_row, col + d_col
        if not (0 <= row < self.n_rows and 0 <= col < self.n_cols):
            return state
        target = row * self.n_cols + col
        return target if self.cells[target] != "O" else state

    def reward(self, next_state: int) -> float:
        """The reward for a step that ends in ``next_state``."""
        kind = self.cell(next_state)
        if kind == "G":
            return self.goal_reward
        if kind == "F":
            return self.fire_reward
        return self.step_reward

    def transitions(self, state: int, action: int) -> list[tuple[float, int]]:
        """The outcomes of one step as (probability, next_state) pairs summing to 1."""
        self._require_can_act(state)
        outcomes: dict[int, float] = {}
        intended = self.move(state, action)
        outcomes[intended] = 1.0 - self.slip
        if self.slip > 0:
            for side in _SIDEWAYS[action]:
                landed = self.move(state, side)
                outcomes[landed] = outcomes.get(landed, 0.0) + self.slip / 2
        return [(p, s) for s, p in outcomes.items() if p > 0]

    def step(self, state: int, action: int, rng: np.random.Generator | None = None):
        """One step from ``state``: returns (next_state, reward, done).

        Slips, if any, are sampled from ``rng`` (default: the world's own seeded generator).
        """
        outcomes = self.transitions(state, action)
        if len(outcomes) == 1:
            next_state = outcomes[0][1]
        else:
            rng = self.rng if rng is None else rng
            probs = [p for p, _ in outcomes]
            next_state = outcomes[rng.choice(len(outcomes), p=probs)][1]
        return next_state, self.reward(next_state), next_state == self.goal

    def rollout(self, actions, start: int | None = None) -> GridEpisode:
        """Replay a list of actions from ``start`` (default the 'R' cell), stopping at the goal."""
        actions = list(actions)
        replay = iter(actions)
        return self._episode(lambda state: next(replay), len(actions), self.rng, start)

    def random_walk(self, max_steps: int = 100, seed: int | None = None,
                    start: int | None = None) -> GridEpisode:
        """A walk of uniformly random actions from ``start`` until the goal or ``max_steps``."""
        rng = np.random.default_rng(seed)
        return self._episode(lambda state: int(rng.integers(1, 5)), max_steps, rng, start)

    def run_policy(self, policy, max_steps: int = 100, seed: int | None = None,
                   start: int | None = None) -> GridEpisode:
        """An episode of ``policy`` (actions, shape (n_states,)) until the goal or ``max_steps``.

        Slips are sampled from a generator seeded with ``seed``.
        """
        policy = np.asarray(policy)
        if policy.shape != (self.n_states,):
            raise ValueError(f"policy must have shape ({self.n_states},), got {policy.shape}")
        return self._episode(lambda state: int(policy[state]), max_steps,
                             np.random.default_rng(seed), start)

    def _episode(self, choose, max_steps: int, rng: np.random.Generator,
                 start: int | None) -> GridEpisode:
        state = self.start if start is None else start
        states, actions, rewards = [state], [], []
        while state != self.goal and len(actions) < max_steps:
            action = choose(state)
            state, reward, _ = self.step(state, action, rng)
            states.append(state)
            actions.append(int(action))
            rewards.append(reward)
        return GridEpisode(observations=np.array(states, dtype=int),
                           actions=np.array(actions, dtype=int),
                           rewards=np.array(rewards, dtype=float), terminated=state == self.goal)

    # --- planning -------------------------------------------------------------------------
    def value_iteration(self, gamma: float, tol: float = 1e-10, max_sweeps: int = 100_000):
        """Optimal state values and a greedy policy for discount ``gamma``.

        Returns:
            values: float array (n_states,); 0 at the goal, NaN at obstacles.
            policy: int array (n_states,) of the best action (1-4); 0 at the goal and obstacles.
                Ties go to the lowest action number.

        Raises:
            ValueError: gamma outside [0, 1]; gamma = 1 with a positive step or fire reward; or
                no convergence (with gamma = 1 every open state must be able to reach the goal).
        """
        gamma = require_discount(gamma)
        loop_rewards = {"step_reward": self.step_reward}
        if "F" in self.cells:
            loop_rewards["fire_reward"] = self.fire_reward
        positive = [f"{name} = {value}" for name, value in loop_rewards.items() if value > 0]
        if gamma == 1.0 and positive:
            raise ValueError(
                f"with gamma = 1 the robot could collect {' and '.join(positive)} forever without "
                "reaching the goal, so no value is finite: use gamma < 1 or rewards <= 0")
        acting = [s for s in range(self.n_states) if self.is_open(s) and s != self.goal]
        stranded = self._cannot_reach_goal(acting)
        if gamma == 1.0 and stranded:
            raise ValueError(f"with gamma = 1 every open state must be able to reach the goal; "
                             f"states {stranded} cannot, so their values are not finite")
        # model[s][a]: the outcomes as (probability, next_state, reward, episode_continues)
        model = {s: {a: [(p, n, self.reward(n), n != self.goal) for p, n in self.transitions(s, a)]
                     for a in _MOVES} for s in acting}
        values = np.zeros(self.n_states)
        for _ in range(max_sweeps):
            q = self._q_values(model, values, gamma)
            new_values = values.copy()
            for s in acting:
                new_values[s] = q[s].max()
            change = np.max(np.abs(new_values - values))
            values = new_values
            if change < tol:
                break
            if not np.isfinite(change) or np.max(np.abs(values)) > 1e12:
                break
        else:
            change = np.inf
        if not change < tol:
            raise ValueError(
                f"value iteration did not converge for gamma = {gamma}; with gamma = 1 every open "
                "state must be able to reach the goal")
        q = self._q_values(model, values, gamma)
        policy = np.zeros(self.n_states, dtype=int)
        for s in acting:
            policy[s] = 1 + int(np.argmax(np.round(q[s], 9)))
        values[[s for s in range(self.n_states) if not self.is_open(s)]] = np.nan
        return values, policy

    def follow(self, policy, max_steps: int | None = None) -> list[int]:
        """The states visited when the robot follows ``policy`` from the start without slipping.

        Stops at the goal, on revisiting a state (the policy loops), or after ``max_steps``
        (default n_states) steps.
        """
        max_steps = self.n_states if max_steps is None else max_steps
        path = [self.start]
        while path[-1] != self.goal and len(path) <= max_steps:
            nxt = self.move(path[-1], int(policy[path[-1]]))
            if nxt in path:
                break
            path.append(nxt)
        return path

    def _cannot_reach_goal(self, acting: list[int]) -> list[int]:
        """The open states from which no sequence of moves (or slips) leads to the goal."""
        reaches = {self.goal}
        grew = True
        while grew:
            grew = False
            for s in acting:
                if s not in reaches and any(n in reaches for a in _MOVES
                                            for _, n in self.transitions(s, a)):
                    reaches.add(s)
                    grew = True
        return [s for s in acting if s not in reaches]

    @staticmethod
    def _q_values(model, values, gamma):
        return {s: np.array([sum(p * (r + gamma * values[n] * c) for p, n, r, c in outcomes)
                             for outcomes in by_action.values()])
                for s, by_action in model.items()}

    # --- validation -----------------------------------------------------------------------
    def _valid_state(self, state) -> int:
        return require_index("state", state, self.n_states)

    @staticmethod
    def _valid_action(action) -> int:
        if isinstance(action, bool) or not isinstance(action, int | np.integer) \
                or int(action) not in _MOVES:
            raise ValueError(f"action must be one of {_VALID_ACTIONS}; got {action!r}")
        return int(action)

    def _require_can_act(self, state: int) -> None:
        kind = self.cell(state)
        if kind == "O":
            raise ValueError(f"state {state} is an obstacle; the robot cannot stand there")
        if kind == "G":
            raise ValueError(f"state {state} is the goal: the episode is over, start a new one")


def _parse_layout(layout) -> list[str]:
    rows = layout.strip().splitlines() if isinstance(layout, str) else list(layout)
    rows = [row.strip() for row in rows]
    if not rows or not rows[0]:
        raise ValueError("layout is empty")
    if len({len(row) for row in rows}) != 1:
        raise ValueError(f"layout rows must all have the same length, got {[len(r) for r in rows]}")
    cells = "".join(rows)
    unknown = sorted(set(cells) - set(CELL_TYPES))
    if unknown:
        raise ValueError(f"unknown layout characters {unknown}; valid are "
                         + ", ".join(f"'{c}' ({name})" for c, name in CELL_TYPES.items()))
    for char, name in (("R", "start"), ("G", "goal")):
        if cells.count(char) != 1:
            raise ValueError(
                f"layout needs exactly one '{char}' ({name}), found {cells.count(char)}")
    return rows
