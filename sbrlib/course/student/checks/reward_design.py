"""Chapter 2's exercise: rewards for the fire map under which the planner never walks through
fire, for every discount factor and slip asked; its optional challenge, rewards under which a
robot on a slippery floor never lands in the fire at all, and still always finishes."""

from __future__ import annotations

import numpy as np

from sbrlib.course.student.checks.compare import each_case, expect_nothing, grading_episodes
from sbrlib.course.student.checks.exercise import declare
from sbrlib.course.student.concepts import declare_concept
from sbrlib.worlds.reward_design import fire_map, preferred_path

CHAPTER = "02_reward_design"
REWARD_KEYS = ("step_reward", "fire_reward", "goal_reward")


def call_my_rewards(my_rewards, case):
    """``my_rewards()``: the same dict for every case (a case is the discount and slip it is
    judged under)."""
    return my_rewards()


def _path(rewards: dict, case) -> str | None:
    """The path the planner takes on the fire map with ``rewards`` under a case's gamma and slip."""
    world = fire_map(**rewards, slip=case["slip"])
    return preferred_path(world, world.value_iteration(case["gamma"])[1])


def _refused(name: str, got) -> str | None:
    """What is wrong with a dict of rewards that ``name`` returned, or None for one the fire
    map takes."""
    if got is None:
        return f"{name} returned None: did you forget `return`?"
    if not isinstance(got, dict):
        return (f"{name} should return a dict like {{'step_reward': -1, ...}}, got "
                f"{type(got).__name__}")
    unknown = sorted(set(got) - set(REWARD_KEYS))
    if unknown:
        return f"unknown keys {unknown}: the rewards are {', '.join(REWARD_KEYS)}"
    try:
        fire_map(**got)
    except (TypeError, ValueError) as error:
        return f"GridWorld rejects these rewards: {error}"
    return None


def judge_my_rewards(got, expected, case) -> str | None:
    gamma, slip = case["gamma"], case["slip"]
    refused = _refused("my_rewards", got)
    if refused:
        return refused
    world = fire_map(**got, slip=slip)
    path = _path(got, case)
    where = f"with gamma = {gamma:.4g} and slip = {slip:.4g}"
    if path is None:
        forever = world.step_reward / (1 - gamma)
        hint = ("make every step cost something (step_reward < 0)" if world.step_reward >= 0
                else f"raise goal_reward well above {forever:.3g}: finishing must beat that")
        return (f"{where} the robot never reaches the goal: it avoids the fire by never "
                "finishing. That is reward hacking: wandering forever earns step_reward / "
                f"(1 - gamma) = {forever:.3g}, which finishing does not beat. Hint: {hint}.")
    if path == "A":
        return (f"{where} the robot takes path A, straight through the fire (fire_reward = "
                f"{world.fire_reward}, step_reward = {world.step_reward}). Hint: path B is two "
                "steps longer, so its three fire cells must cost path A more than two extra "
                "steps.")
    return None


def hidden_my_rewards(rng: np.random.Generator) -> list[dict]:
    """Six discount factors in [0.9, 0.99], each with a slip in [0, 0.2]."""
    return [{"gamma": round(float(gamma), 4), "slip": round(float(slip), 4)}
            for gamma, slip in zip(rng.uniform(0.9, 0.99, 6), rng.uniform(0, 0.2, 6),
                                   strict=True)]


def passed_my_rewards(cases, answers) -> str:
    """The ✓ line: the paths the rewards produce, for each slip."""
    paths = {}
    for case, rewards in zip(cases, answers, strict=True):
        paths.setdefault(case["slip"], set()).add(_path(rewards, case))
    found = "; ".join(f"slip {slip:g}: path {' or '.join(sorted(p))}"
                      for slip, p in sorted(paths.items()))
    return f"my_rewards: the robot reaches the goal and never plans through fire ({found})."


declare(
    name="my_rewards", chapter=CHAPTER,
    call=call_my_rewards, expect=expect_nothing,  # judged by the path it plans
    judge=judge_my_rewards,
    shown=[{"gamma": gamma, "slip": slip} for gamma in (0.9, 0.95, 0.99) for slip in (0.0, 0.2)],
    hidden=hidden_my_rewards, references=(),
    passed=passed_my_rewards)


# --- the optional challenge ----------------------------------------------------------------------
#: the challenge's floor, discount and runs: the chapter's slippery floor and discount
CHALLENGE_SLIP, CHALLENGE_GAMMA, CHALLENGE_RUNS = 0.2, 0.95, 1000


def _slippery_runs(rewards: dict, case) -> dict:
    """The plan for ``rewards`` at the challenge's discount, run once per seed of the case on
    the floor with the challenge's slip (at most 100 steps a run): how many runs entered the
    fire, how many did not reach the goal, and the mean steps."""
    world = fire_map(**rewards, slip=CHALLENGE_SLIP)
    policy = world.value_iteration(CHALLENGE_GAMMA)[1]
    runs = [world.run_policy(policy, seed=seed) for seed in case["seeds"]]
    return {"fire": sum(any(world.cell(s) == "F" for s in run.states) for run in runs),
            "unfinished": sum(not run.reached_goal for run in runs),
            "mean_steps": float(np.mean([len(run.actions) for run in runs]))}


def _said(runs: dict, count: int) -> str:
    return (f"on a floor with slip {CHALLENGE_SLIP:g}, {runs['fire']} of {count} runs enter "
            f"the fire, {count - runs['unfinished']} reach the goal, in {runs['mean_steps']:.2f} "
            f"steps on average (the target: none in the fire, all at the goal)")


def judge_fireproof_rewards(got, expected, case) -> str | None:
    refused = _refused("fireproof_rewards", got)
    if refused:
        return refused
    runs = _slippery_runs(got, case)
    if runs["unfinished"]:
        return (f"{_said(runs, len(case['seeds']))}. Hint: a robot that does not finish stays "
                "out of the fire by not doing the job (reward hacking, above): every step must "
                "cost, and finishing must pay.")
    if runs["fire"]:
        return (f"{_said(runs, len(case['seeds']))}. Hint: the chapter's design plans path C "
                "and still lands in the fire now and then, where a slip throws the robot "
                "towards it: what makes the plan keep further from the fire?")
    return None


def passed_fireproof_rewards(cases, answers) -> str:
    return "fireproof_rewards: " + each_case(
        lambda case, got: _said(_slippery_runs(got, case), len(case["seeds"])),
        cases, answers) + "."


def hidden_fireproof_rewards(rng: np.random.Generator) -> list[dict]:
    """One case: the challenge's number of runs, seeded from :data:`sbrlib.core.seeds.GRADING`."""
    return grading_episodes(rng, CHALLENGE_RUNS)


declare(
    name="fireproof_rewards", chapter=CHAPTER, challenge=True,
    call=call_my_rewards, expect=expect_nothing,  # judged by the runs its plan makes
    judge=judge_fireproof_rewards,
    shown=[{"seeds": list(range(CHALLENGE_RUNS))}],
    hidden=hidden_fireproof_rewards, references=(), passed=passed_fireproof_rewards)


# --- concept questions ---------------------------------------------------------------------------
declare_concept(
    name="fire_no_worse_than_floor", chapter=CHAPTER,
    question=("With -1 a step, 0 for the goal and fire paying what floor pays, which path does "
              "the robot prefer?"),
    choices=[
        ("A, straight through the fire.", True,
         "Nothing in these rewards says fire is bad, so the shortest path wins: 6 steps against "
         "B's 8 and C's 10 (the cell checks it)."),
        ("B, the gap beside the fire.", False,
         "B is 2 steps longer than A and these rewards pay nothing for avoiding the fire."),
        ("C, the detour along the top.", False,
         "C is 4 steps longer than A, and each step costs -1."),
    ])

declare_concept(
    name="slip_makes_c_worth_it", chapter=CHAPTER,
    question=("With fire at -10 the robot takes B on a dry floor and C on a slippery one. "
              "Why?"),
    choices=[
        ("On a slippery floor each step beside the fire can slide into it, and the expected "
         "cost of that outweighs C's extra steps.", True,
         "Each of B's three steps beside the fire lands in it with probability slip / 2; C never "
         "passes the fire, so only its length counts."),
        ("Slip makes every path longer by the same amount.", False,
         "Slip matters where a slide leads somewhere costly: beside the fire, not along C."),
        ("C is shorter than B on a slippery floor.", False,
         "C is 10 steps and B 8 whatever the floor; what changes is B's risk."),
    ])

declare_concept(
    name="living_bonus", chapter=CHAPTER,
    question=("A colleague sets step_reward = +0.1 \"so that the robot is rewarded for driving "
              "safely\". What does the robot that plans with it do?"),
    choices=[
        ("It never reaches the goal.", True,
         "Parked against a wall it earns 0.1 a step forever, 0.1 / (1 - gamma) = 2 at gamma "
         "0.95, more than any run that ends at the goal, where the income stops (the cell "
         "checks it)."),
        ("It drives around the fire more carefully.", False,
         "The bonus pays every step the same, near the fire or not: it pays for staying out, "
         "not for care."),
        ("It reaches the goal sooner.", False,
         "Sooner means fewer paid steps: with a bonus a step, the longer it stays the more it "
         "earns."),
    ])
