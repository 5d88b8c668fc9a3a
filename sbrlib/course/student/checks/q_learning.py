"""Chapter 6's exercises: the omni robot's body velocity from its wheel speeds, and one step of
Q-learning on a table."""

from __future__ import annotations

import numpy as np

from sbrlib.course.student.checks.exercise import declare
from sbrlib.learners.qlearning import q_update as reference_q_update
from sbrlib.worlds.omni import ACTIONS, PARAMS
from sbrlib.worlds.omni import body_velocity as reference_body_velocity

CHAPTER = "06_q_learning"


# --- the body velocity -------------------------------------------------------------------------
def call_body_velocity(body_velocity, case):
    """``body_velocity(wheel_speeds)`` for a case ``{"wheels": [u0, u1, u2]}``."""
    import numpy as np

    return body_velocity(np.array(case["wheels"], dtype=float))


def expect_body_velocity(case) -> np.ndarray:
    return reference_body_velocity(np.array(case["wheels"], dtype=float))


def judge_body_velocity(got, expected, case) -> str | None:
    if got is None:
        return "body_velocity returned None: did you forget `return`?"
    got, want = np.asarray(got, dtype=float), np.asarray(expected)
    if got.shape != (3,):
        return f"return the three numbers (vx, vy, omega), got shape {got.shape}"
    if np.allclose(got, want, atol=1e-9):
        return None
    hint = ("Hint: solve s * u_i = -sin(a_i) vx + cos(a_i) vy + L omega for the three wheels, "
            f"with s = {PARAMS.wheel_speed_scale} m/s, L = {PARAMS.wheel_distance} m and a_i = 0, "
            "120, 240 degrees.")
    if np.allclose(got, -want, atol=1e-9):
        hint = "Every sign is flipped: positive wheel speeds turn the robot counter-clockwise."
    elif np.allclose(got * PARAMS.wheel_speed_scale, want, atol=1e-9):
        hint = (f"Off by the wheel-speed scale: speed 1 moves a rim at "
                f"{PARAMS.wheel_speed_scale} m/s.")
    elif np.allclose(got[[1, 0, 2]], want, atol=1e-9):
        hint = "vx and vy are swapped: vx is forward (along the heading), vy to the left."
    elif np.allclose(got[:2], want[:2], atol=1e-9):
        ratio = got[2] / want[2] if abs(want[2]) > 1e-9 else float("nan")
        hint = (f"vx and vy are right but omega is off by a factor {ratio:.3g}: omega = s (u0 + "
                f"u1 + u2) / (3 L), L = {PARAMS.wheel_distance} m.")
    return (f"wheel speeds {np.round(case['wheels'], 3).tolist()}: expected (vx, vy, omega) = "
            f"{np.round(want, 4).tolist()}, got {np.round(got, 4).tolist()}. {hint}")


def hidden_body_velocity(rng: np.random.Generator) -> list[dict]:
    """60 wheel speeds, each uniform in [-1, 1]."""
    return [{"wheels": np.round(wheels, 4).tolist()} for wheels in rng.uniform(-1, 1, (60, 3))]


_WHEELS = [list(action) for action in ACTIONS]
_WHEELS += np.random.default_rng(0).uniform(-1, 1, size=(200, 3)).tolist()

declare(
    name="body_velocity", chapter=CHAPTER,
    call=call_body_velocity, expect=expect_body_velocity, judge=judge_body_velocity,
    shown=[{"wheels": wheels} for wheels in _WHEELS], hidden=hidden_body_velocity,
    references=("body_velocity",),
    passed=("body_velocity agrees with sbrlib.worlds.omni.body_velocity on {cases} wheel "
            "speeds, all 27 actions included."))


# --- the Q-learning update -----------------------------------------------------------------------
_STEP = ("state", "action", "reward", "next_state", "terminated", "alpha", "gamma")


def call_q_update(q_update, case):
    """The table after ``q_update(q, state, action, reward, next_state, terminated, alpha,
    gamma)`` on a copy of the case's table, and whether the call returned a table."""
    import numpy as np

    q = np.array(case["q"], dtype=float)
    returned = q_update(q, *(case[key] for key in ("state", "action", "reward", "next_state",
                                                   "terminated", "alpha", "gamma")))
    return {"q": q, "returns_a_table": isinstance(returned, np.ndarray)}


def expect_q_update(case) -> dict:
    q = np.array(case["q"], dtype=float)
    reference_q_update(q, *(case[key] for key in _STEP))
    return {"q": q, "returns_a_table": False}


def judge_q_update(got, expected, case) -> str | None:
    q, after, want = (np.array(table, dtype=float)
                      for table in (case["q"], got["q"], expected["q"]))
    s, a, r, s2, terminated, alpha, gamma = (case[key] for key in _STEP)
    if after.shape == want.shape and np.allclose(after, want, atol=1e-9):
        return None
    where = (f"Q = {np.round(q, 3).tolist()}, s = {s}, a = {a}, r = {r:.3g}, s' = {s2}, "
             f"terminated = {terminated}, alpha = {alpha:.3g}, gamma = {gamma:.3g}")
    if after.shape != q.shape:
        return f"with {where}: the table changed its shape to {after.shape}"
    if np.array_equal(after, q):
        hint = ("the table did not change: update q[state, action] in place (q[s, a] += ...)"
                + (", do not return a new table" if got["returns_a_table"] else ""))
    else:
        changed = np.argwhere(~np.isclose(after, q))
        bootstrap = r + gamma * q[s2].max()
        if len(changed) > 1 or (len(changed) == 1 and tuple(changed[0]) != (s, a)):
            hint = "only Q[state, action] may change"
        elif terminated and np.isclose(after[s, a], q[s, a] + alpha * (bootstrap - q[s, a])):
            hint = ("after a terminal step nothing follows: the target is just r, without "
                    "gamma * max Q[s']")
        elif np.isclose(after[s, a], q[s, a] + alpha * (r + gamma * q[s2, a] - q[s, a])):
            hint = ("the target uses the best next action, max over a' of Q[s', a'], not "
                    "Q[s', a] of the action just taken")
        elif np.isclose(after[s, a], r + (0 if terminated else gamma * q[s2].max())):
            hint = ("you set Q[s, a] to the target; move it only a step alpha of the way: "
                    "Q[s, a] += alpha * (target - Q[s, a])")
        else:
            hint = ("Q[s, a] += alpha * (target - Q[s, a]) with target = r + gamma * max(Q[s']) "
                    "(just r if terminated)")
    return (f"with {where}: expected Q[{s}, {a}] = {want[s, a]:.6g}, got {after[s, a]:.6g}. "
            f"Hint: {hint}.")


def _random_updates(rng: np.random.Generator, count: int) -> list[dict]:
    return [{"q": np.round(rng.normal(size=(6, 4)), 4).tolist(), "state": int(rng.integers(6)),
             "action": int(rng.integers(4)), "reward": round(float(rng.normal()), 4),
             "next_state": int(rng.integers(6)), "terminated": bool(rng.random() < 0.3),
             "alpha": round(float(rng.uniform(0.05, 1)), 4),
             "gamma": round(float(rng.uniform(0, 1)), 4)} for _ in range(count)]


def _update(q, *step) -> dict:
    return {"q": q, **dict(zip(_STEP, step, strict=True))}


declare(
    name="q_update", chapter=CHAPTER,
    call=call_q_update, expect=expect_q_update, judge=judge_q_update,
    shown=[_update([[0.0, 0.0], [1.0, 3.0]], 0, 1, -1.0, 1, False, 0.5, 0.9),
           _update([[0.0, 0.0], [1.0, 3.0]], 0, 1, 10.0, 1, True, 0.5, 0.9),
           _update([[2.0, -1.0], [-4.0, -2.0]], 1, 0, -0.01, 1, False, 0.1, 0.99),
           *_random_updates(np.random.default_rng(1), 30)],
    hidden=lambda rng: _random_updates(rng, 30), references=("q_update",),
    passed=("q_update agrees with sbrlib.learners.qlearning.q_update on {cases} updates, "
            "terminal steps included."))
