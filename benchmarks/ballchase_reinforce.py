"""What must a policy see? REINFORCE (sbrlib.learners.reinforce, the course's one) on the ball
chase with Chapter 6's recipe (sbrlib.course.maintainer.registry.CHASER_REINFORCE), greedy catches
on the 50 test seeds (registry.BALLCHASE_TEST), which no training used (training seeds are 100_000
and up).

- The notebook's comparison: the fixed ball, 480 training episodes cut off at 200 steps, the
  report's input (observation="position", the robot's x, y) against the ball seen from the robot
  (observation="relative"), both Net(in, 27, 64 x 2) from the same seeded weights.
- The shipped network's recipe: the moving ball, observation="relative", 2400 full episodes
  (registry.RECIPES["ballchase-network"]), next to the shipped file and the moving-ball Q table.

Prints seconds (wall and CPU) and catches of 50 (aim: the shipped network >= 45/50).

    .venv/bin/python benchmarks/ballchase_reinforce.py
"""

import dataclasses
import time

import gymnasium
import numpy as np
import torch

import sbrlib
from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import BALLCHASE, BALLCHASE_TEST, CHASER_REINFORCE
from sbrlib.learners.reinforce import train

NOTEBOOK_BUDGET, NOTEBOOK_CAP = 480, 200


def trained(observation: str, moving_ball: bool, episodes: int, cap: int | None):
    extra = {} if cap is None else {"max_episode_steps": cap}
    config = dataclasses.replace(CHASER_REINFORCE, max_episodes=episodes)
    start, cpu = time.perf_counter(), time.process_time()
    policy, log = train(lambda: gymnasium.make(BALLCHASE, moving_ball=moving_ball,
                                               observation=observation, **extra),
                        config, progress=False)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    sampled = np.mean(log.successes[-100:]) if cap else float("nan")
    return policy, seconds, cpu, log.steps, sampled


def catches(policy, **env_kwargs) -> int:
    return evaluate(policy, BALLCHASE, BALLCHASE_TEST, **env_kwargs).success_count


def main() -> None:
    torch.set_num_threads(1)
    print(f"{'':<58} {'wall s':>7} {'cpu s':>6} {'steps':>8} {'caught':>7}")
    for observation in ("position", "relative"):
        policy, seconds, cpu, steps, sampled = trained(observation, False, NOTEBOOK_BUDGET,
                                                       NOTEBOOK_CAP)
        test = catches(policy, observation=observation)
        label = (f"fixed ball, {observation} ({NOTEBOOK_BUDGET} episodes <= {NOTEBOOK_CAP} "
                 "steps)")
        print(f"{label:<58} {seconds:7.1f} {cpu:6.1f} {steps:8d} {test:>4}/50   (sampled, "
              f"last 100 training episodes: {sampled:.0%} caught)")
    episodes = CHASER_REINFORCE.max_episodes
    policy, seconds, cpu, steps, _ = trained("relative", True, episodes, None)
    test = catches(policy, moving_ball=True, observation="relative")
    label = f"moving ball, relative ({episodes} episodes, the shipped recipe)"
    print(f"{label:<58} {seconds:7.1f} {cpu:6.1f} {steps:8d} {test:>4}/50")
    for name in ("ballchase-network", "ballchase-moving"):
        shipped = catches(sbrlib.load_policy(name), moving_ball=True)
        print(f"{'moving ball, shipped ' + name:<58} {'':>7} {'':>6} {'':>8} {shipped:>4}/50")


if __name__ == "__main__":
    main()
