"""Q-learning on the ball chase: training time and test catches of the shipped tables, and the
report's Q1 (4 states) and Q2 (45 states) runs side by side with the report's own figures.

Every test runs the greedy policy (epsilon 0) for 50 episodes on seeds 0..49, which no training
or tuning run used (training uses seeds 100_000 and up; the discretisers were chosen on seeds
50_000 and up). Test returns are the env's unshaped task reward (+10 for the catch, -0.01 a step,
1000 steps at most), whatever the training reward was, so that every row is scored alike. The
report's rows are its own printed figures, scored by its own test loop (see the chapter on why
they are not comparable one to one). Training times: wall and CPU seconds.
"""

import math
import time

import gymnasium
import numpy as np
import torch

import sbrlib
from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import BALLCHASE, BALLCHASE_TEST, RECIPES
from sbrlib.envs.omni import REPORT_TESTS, report_figures
from sbrlib.learners.qlearning import Config, train
from sbrlib.policies.discretisers import BallQuadrant, BallSideAndVelocity

REPORT_EPISODES = 300  # epsilon reaches 0.01 after 228 of them


def test(policy, moving_ball: bool) -> dict:
    return report_figures(evaluate(policy, BALLCHASE, BALLCHASE_TEST, moving_ball=moving_ball))


def row(name: str, figures: dict, seconds: tuple[float, float] | None = None) -> str:
    took = "" if seconds is None else f"{seconds[0]:7.1f} s {seconds[1]:6.1f} s"
    caught, steps = figures["caught of 50"], figures["mean steps"]
    return (f"{name:<44} {figures['mean']:9.2f} {figures['std']:8.2f} "
            f"{'?' if math.isnan(caught) else f'{caught:.0f}':>5}/50 {figures['max']:8.2f} "
            f"{figures['worst']:9.2f} {'' if math.isnan(steps) else f'{steps:7.1f}':>7} {took}")


HEADER = (f"{'':<44} {'mean':>9} {'std':>8} {'caught':>8} {'max':>8} {'worst':>9} "
          f"{'steps':>7} {'train wall':>10} {'cpu':>7}")


def main() -> None:
    torch.set_num_threads(1)
    print("== The shipped tables (python -m sbrlib.course.maintainer.shipped ballchase-fixed "
          "ballchase-moving), retrained and tested")
    print(HEADER)
    for name in ("ballchase-fixed", "ballchase-moving"):
        recipe = RECIPES[name]
        cpu = time.process_time()
        policy, log = train(recipe.trained_on.make, recipe.config, progress=False)
        cpu = time.process_time() - cpu
        same = np.array_equal(policy.q, sbrlib.load_policy(name).q)
        moving = recipe.trained_on.kwargs["moving_ball"]
        shipped = test(sbrlib.load_policy(name), moving)
        label = f"{name} ({log.episodes} episodes, {policy.discretiser.n_states} states)"
        print(row(label, shipped, (log.seconds, cpu)))
        print(f"    {log.steps} training steps; retrained table equals the shipped one bit for "
              f"bit: {same}")

    print(f"\n== The report's runs ({REPORT_EPISODES} training episodes, the report's epsilon "
          "decay, alpha 0.1, gamma 0.99)")
    print(HEADER)
    runs = {
        "Q1": [("Q1 as printed (deg - rad), shaped", BallQuadrant(as_printed=True), True),
               ("Q1 as printed (deg - rad), unshaped", BallQuadrant(as_printed=True), False),
               ("Q1 as described (bearing), shaped", BallQuadrant(), True),
               ("Q1 as described (bearing), unshaped", BallQuadrant(), False)],
        "Q2": [("Q2 45 states, shaped", BallSideAndVelocity(), True),
               ("Q2 45 states, unshaped", BallSideAndVelocity(), False),
               ("Q2 4 states (bearing), unshaped", BallQuadrant(), False)],
    }
    for question, variants in runs.items():
        print(row(f"the report, {question} (its own test loop)", REPORT_TESTS[question]))
        moving = question == "Q2"
        for name, discretiser, shaping in variants:
            def make_env(moving=moving, shaping=shaping):
                return gymnasium.make(BALLCHASE, moving_ball=moving, shaping=shaping)

            start, cpu = time.perf_counter(), time.process_time()
            policy, _ = train(make_env, Config(discretiser, episodes=REPORT_EPISODES),
                              progress=False)
            seconds = (time.perf_counter() - start, time.process_time() - cpu)
            print(row(name, test(policy, moving), seconds))


if __name__ == "__main__":
    main()
