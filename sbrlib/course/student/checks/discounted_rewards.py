"""Chapter 1's exercises: the rewards of a run through the maze, and their discounted returns;
its optional challenge, the state values by value iteration of the student's own."""

from __future__ import annotations

import numpy as np

from sbrlib.course.student.checks.compare import (
    call_returns,
    close,
    expect_returns,
    hidden_returns,
    judge_returns,
)
from sbrlib.course.student.checks.exercise import declare
from sbrlib.course.student.concepts import declare_concept
from sbrlib.worlds.gridworld import GridWorld

CHAPTER = "01_discounted_rewards"


def call_run_rewards(run_rewards, case):
    """``run_rewards(states, maze)`` for a case ``{"states": [...]}`` of the homework's maze."""
    from sbrlib.worlds.gridworld import GridWorld

    return run_rewards(list(case["states"]), GridWorld.homework_maze())


def expect_run_rewards(case) -> list[float]:
    maze = GridWorld.homework_maze()
    return [maze.reward(state) for state in case["states"][1:]]


def judge_run_rewards(got, expected, case) -> str | None:
    states = case["states"]
    if got is None:
        return "run_rewards returned None: did you forget `return`?"
    if len(got) != len(states) - 1:
        return (f"there is one reward per step: {len(states)} states give {len(states) - 1} "
                f"rewards, you returned {len(got)}")
    if not close(got, expected):
        return (f"for states {states} expected rewards {expected}, got {list(got)}. Hint: r_t "
                "is paid for the step from s_t to s_(t+1): -1, or 0 when s_(t+1) is the goal.")
    return None


def _run(actions, start=None) -> dict:
    return {"states": GridWorld.homework_maze().rollout(actions, start=start).states}


def hidden_run_rewards(rng: np.random.Generator) -> list[dict]:
    """Eight random runs of 1 to 20 steps, from the start or from any open cell but the goal."""
    maze = GridWorld.homework_maze()
    starts = [s for s in range(maze.n_states) if maze.is_open(s) and s != maze.goal]
    return [_run(rng.integers(1, 5, int(rng.integers(1, 21))).tolist(),
                 None if index % 2 else int(rng.choice(starts))) for index in range(8)]


declare(
    name="run_rewards", chapter=CHAPTER,
    call=call_run_rewards, expect=expect_run_rewards, judge=judge_run_rewards,
    shown=[_run([1, 1, 2, 3, 3, 2, 3, 2, 2, 1]), _run([2, 1, 2, 2, 3, 4, 1, 2, 1, 2])],
    hidden=hidden_run_rewards, references=("reward", "rollout"),
    passed="run_rewards: one reward per step, 0 only for the step that reaches the goal.")

declare(
    name="run_returns", chapter=CHAPTER,
    call=call_returns, expect=expect_returns, judge=judge_returns("run_returns", "g"),
    shown=[{"rewards": [-1.0] * 9 + [0.0], "gamma": 0.9},
           {"rewards": [1.0, 2.0, 3.0], "gamma": 0.5},
           {"rewards": [-1.0, 0.0, 5.0, -2.0], "gamma": 1.0},
           {"rewards": [4.0, -1.0], "gamma": 0.0}],
    hidden=hidden_returns, references=("discounted_returns",),
    passed="run_returns agrees with sbrlib.discounted_returns on {cases} episodes.")


# --- the optional challenge ----------------------------------------------------------------------
#: the largest error in a state value that meets the challenge
VALUE_TOLERANCE = 1e-6
WALLED_OFF = ["..OG", "RO.O", "OO.O", "...."]


def call_state_values(state_values, case):
    """``state_values(maze, gamma)`` on a case ``{"rows", "gamma", "open"}``: its values at the
    maze's open states (the goal among them), in order."""
    from sbrlib.worlds.gridworld import GridWorld

    values = state_values(GridWorld(case["rows"]), case["gamma"])
    return [float(values[state]) for state in case["open"]]


def expect_state_values(case) -> list[float]:
    values, _ = GridWorld(case["rows"]).value_iteration(case["gamma"])
    return [float(values[state]) for state in case["open"]]


def _worst(got, expected) -> tuple[float, int]:
    """The largest error of ``got`` and where: its index among the open states."""
    errors = np.abs(np.asarray(got, dtype=float) - np.asarray(expected, dtype=float))
    errors[np.isnan(errors)] = np.inf
    return float(errors.max()), int(errors.argmax())


def judge_state_values(got, expected, case) -> str | None:
    if len(got) != len(expected):
        return (f"the answer holds {len(got)} values for the maze's {len(expected)} open states: "
                "state_values returns one value for every state, maze.n_states of them")
    error, at = _worst(got, expected)
    if error <= VALUE_TOLERANCE:
        return None
    state = case["open"][at]
    return (f"in the maze {case['rows']} with gamma = {case['gamma']:g}, V({state}) should be "
            f"{expected[at]:.6f}, yours is {got[at]:.6f}: an error of {error:.1e}, the target "
            f"at most {VALUE_TOLERANCE:g}. Hint: V(goal) = 0 and nothing follows it; a "
            "move into a wall or an obstacle leaves the robot where it is, and still costs the "
            "step; sweep until no value changes by more than 1e-10 (at gamma = 0.99 that takes "
            "thousands of sweeps).")


def passed_state_values(cases, answers) -> str:
    worst = max(_worst(got, expect_state_values(case))[0]
                for case, got in zip(cases, answers, strict=True))
    return (f"state_values: the largest error over {len(cases)} mazes and discounts is "
            f"{worst:.1e} (the target: at most {VALUE_TOLERANCE:g}).")


def _maze_case(rows, gamma: float) -> dict:
    maze = GridWorld(rows)
    return {"rows": list(rows), "gamma": float(gamma),
            "open": [s for s in range(maze.n_states) if maze.is_open(s)]}


def hidden_state_values(rng: np.random.Generator) -> list[dict]:
    """Six random 4x4 mazes (start, goal and up to five obstacles anywhere, so that some cells
    may not reach the goal), each with a discount drawn from [0, 0.99]."""
    cases = []
    for _ in range(6):
        cells = np.full(16, ".")
        start, goal, *obstacles = rng.choice(16, size=2 + int(rng.integers(0, 6)), replace=False)
        cells[start], cells[goal], cells[obstacles] = "R", "G", "O"
        rows = ["".join(cells[row * 4:row * 4 + 4]) for row in range(4)]
        cases.append(_maze_case(rows, round(float(rng.uniform(0.0, 0.99)), 2)))
    return cases


declare(
    name="state_values", chapter=CHAPTER, challenge=True,
    call=call_state_values, expect=expect_state_values, judge=judge_state_values,
    shown=[_maze_case(GridWorld.homework_maze().rows, 0.9),
           _maze_case(GridWorld.homework_maze().rows, 0.99),
           _maze_case(WALLED_OFF, 0.9), _maze_case(WALLED_OFF, 0.99)],
    hidden=hidden_state_values, references=("value_iteration",), passed=passed_state_values)


# --- concept questions ---------------------------------------------------------------------------
declare_concept(
    name="recorded_run_below_value", chapter=CHAPTER,
    question="The recorded run's return g_0 is lower than V(4), the value of its start. Why?",
    choices=[
        ("It took more steps than the shortest way to the goal.", True,
         "V(4) is the return of the best way from the start; every step beyond it costs another "
         "discounted -1 (the cell above counts both and checks that g_0 < V(4))."),
        ("V ignores the discount factor.", False,
         "Value iteration discounts V(s') by the same gamma: V(4) and g_0 are both discounted "
         "returns."),
        ("Bumping into a wall is punished more than an ordinary step.", False,
         "A bump pays -1, like every step that does not reach the goal; the bumps cost because "
         "they are steps that bring the robot no closer."),
    ])

declare_concept(
    name="returns_against_gamma", chapter=CHAPTER,
    question="In the plot, what do g_0 and V(4) do as gamma grows from 0 to 1?",
    choices=[
        ("Both fall.", True,
         "Every reward until the goal is -1, so a larger gamma counts more of the costs ahead; "
         "the cell under the plot checks that both curves fall."),
        ("Both rise, because a larger gamma values the future more.", False,
         "Valuing the future more pays only where the future pays; here every step of it costs "
         "-1."),
        ("Neither changes: the run's rewards are the same for every gamma.", False,
         "The rewards are the same, but g_0 weighs the reward k steps ahead by gamma^k."),
    ])

declare_concept(
    name="walled_off_goal", chapter=CHAPTER,
    question=("With the goal walled off, the robot walks at random for 2000 steps. What does the "
              "return g_0 do for gamma < 1, and for gamma = 1?"),
    choices=[
        ("For gamma < 1 it levels off at -1 / (1 - gamma); for gamma = 1 it falls without "
         "limit.", True,
         "The costs k steps ahead weigh gamma^k, a geometric series that sums to at most "
         "1 / (1 - gamma); undiscounted, every step adds -1 (the plot's dotted bounds)."),
        ("It falls without limit for every gamma.", False,
         "Discounted costs shrink geometrically: their sum stays above -1 / (1 - gamma) however "
         "long the walk."),
        ("It stays at 0, since the goal is never reached.", False,
         "Every step that does not reach the goal pays -1, so g_0 only falls."),
    ])
