"""What several chapters' exercises share: comparing numbers, writing them and a case short in a
hint, the one case of grading's own episodes, a line that says each case's figure, and the
discounted-return exercises (Chapter 1's returns, Chapter 7's action values), which are one
computation under two names."""

from __future__ import annotations

import numpy as np

from sbrlib.core import seeds
from sbrlib.core.returns import discounted_returns

#: how many episodes grading scores a trained policy on, by default
GRADING_EPISODES = 20


def close(actual, expected, tol: float = 1e-6) -> bool:
    """True when ``actual`` has the shape of ``expected`` and every number is within ``tol``."""
    actual = np.asarray(actual, dtype=float)
    return actual.shape == np.shape(expected) and bool(np.allclose(actual, expected, atol=tol))


def short(value, most: int = 10) -> str:
    """Plain data (a case's, an answer's) as text for a message: a list or tuple of more than
    ``most`` entries as its first three and its length, at every depth; a dict as
    ``key = value, ...``; numbers as Python writes them."""
    if isinstance(value, list | tuple):
        items = ", ".join(short(item, most) for item in value[:3 if len(value) > most else most])
        return f"[{items}]" if len(value) <= most else f"[{items}] ... ({len(value)} in all)"
    if isinstance(value, dict):
        return ", ".join(f"{key} = {short(item, most)}" for key, item in value.items())
    return repr(value)


def preview(values) -> str:
    """A list of numbers as text, only its first three entries if it has more than ten."""
    return short([float(v) for v in values])


def grading_episodes(rng: np.random.Generator, count: int = GRADING_EPISODES) -> list[dict]:
    """Grading's one case of a policy: ``count`` episodes drawn with ``rng`` from
    :data:`sbrlib.core.seeds.GRADING`, as ``[{"seeds": [...]}]``."""
    return [{"seeds": seeds.drawn(rng, seeds.GRADING, count)}]


def each_case(said, cases, answers) -> str:
    """``said(case, answer)`` of every case and its answer, in order, joined by "; ": a ✓
    line's figures."""
    return "; ".join(said(case, got) for case, got in zip(cases, answers, strict=True))


def expect_nothing(case) -> None:
    """The expected answer of an exercise judged by what its answer does, not against an answer
    of sbrlib's: none."""
    return None


def call_returns(function, case):
    """A returns exercise's call: ``function(rewards, gamma)`` on a case ``{"rewards": [...],
    "gamma": g}``."""
    return function(list(case["rewards"]), case["gamma"])


def expect_returns(case) -> np.ndarray:
    """sbrlib's discounted returns of a case of :func:`call_returns`."""
    return discounted_returns(case["rewards"], case["gamma"])


def judge_returns(name: str, symbol: str):
    """The judge of a returns exercise called ``name``, its hint writing the returns as
    ``symbol`` (the chapter's g_t, G_t or V)."""

    def judge(got, expected, case) -> str | None:
        rewards, gamma = case["rewards"], case["gamma"]
        if got is None:
            return (f"{name} returned None: did you forget `return`? (A list's reverse() "
                    "reverses it in place and returns None; a_list[::-1] is the reversed list.)")
        if isinstance(got, str):  # what to_data makes of what is not data: "<TYPE object>"
            hint = ("reversed() gives an iterator, not a list: return list(reversed(...)), or "
                    "the list's [::-1]." if "reverse" in got else
                    "return a list of numbers, one return per step.")
            return f"{name} returned a {got.strip('<>')}. Hint: {hint}"
        if np.shape(got) != np.shape(expected):
            return (f"rewards {preview(rewards)}: expected one return per step "
                    f"({len(expected)}), got shape {np.shape(got)}")
        if close(got, expected):
            return None
        compared = (f"rewards {preview(rewards)} with gamma = {gamma:.6g}: expected "
                    f"{preview(np.round(expected, 4))}, got "
                    f"{preview(np.round(np.asarray(got, dtype=float), 4))}.")
        if close(got[::-1], expected):
            return (f"{compared} These are the right returns in reverse order, "
                    f"{symbol}_(T-1) first, as a backward loop finds them. Hint: reverse the "
                    "list before you return it (a_list[::-1]), or insert each return at the "
                    "front.")
        return (f"{compared} Hint: work backwards, {symbol}_(T-1) = r_(T-1) and {symbol}_t = "
                f"r_t + gamma * {symbol}_(t+1).")

    return judge


def hidden_returns(rng: np.random.Generator, episodes: int = 8, longest: int = 40,
                   rewards=(-1.0, 0.0, 1.0, 2.0)) -> list[dict]:
    """Cases of :func:`call_returns`: ``episodes`` episodes of 1 to ``longest`` steps, each
    reward one of ``rewards``, gamma uniform in [0, 1] (0 and 1 themselves among them)."""
    gammas = [0.0, 1.0] + [round(float(g), 4) for g in rng.uniform(0, 1, episodes - 2)]
    return [{"rewards": [float(r) for r in rng.choice(rewards, int(rng.integers(1, longest + 1)))],
             "gamma": gamma} for gamma in rng.permutation(gammas).tolist()]
