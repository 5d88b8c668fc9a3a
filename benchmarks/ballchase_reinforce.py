"""What must a policy see? REINFORCE (sbrlib.learners.reinforce.train, the course's one) on the ball
chase with Chapter 6's recipe (sbrlib.learners.reinforce.CHASER_REINFORCE), greedy catches on the 50
test seeds 0..49, which no training used (training seeds are 100_000 and up).

- The notebook's comparison: the fixed ball, 480 training episodes cut off at 200 steps, the
  report's input (observation="position", the robot's x, y) against the ball seen from the robot
  (observation="relative"), both Net(in, 27, 64 x 2) from the same seeded weights.
- The shipped network's recipe: the moving ball, observation="relative", 2400 full episodes
  (sbrlib.course.shipped's _train_chaser), next to the shipped file and the moving-ball Q table.

Prints seconds (wall and CPU) and catches of 50 (aim: the shipped network >= 45/50).

    .venv/bin/python benchmarks/ballchase_reinforce.py
"""

import time

import gymnasium
import numpy as np
import torch

import sbrlib
from sbrlib.course.shipped import CHASER_EPISODES
from sbrlib.envs.ballchase import ENV_ID, catches, caught
from sbrlib.learners.reinforce import CHASER_REINFORCE, CHASER_SIZES, train
from sbrlib.policies.network_policies import GreedyPolicy
from sbrlib.policies.networks import Net

NOTEBOOK_BUDGET, NOTEBOOK_CAP = 480, 200
SIZES = {"position": 2, "relative": 4}


def trained(observation: str, moving_ball: bool, episodes: int, cap: int | None):
    torch.manual_seed(0)
    net = Net(SIZES[observation], 27, **CHASER_SIZES)
    extra = {} if cap is None else {"max_episode_steps": cap}
    start, cpu = time.perf_counter(), time.process_time()
    log = train(net, lambda: gymnasium.make(ENV_ID, moving_ball=moving_ball,
                                            observation=observation, **extra),
                **CHASER_REINFORCE, success=caught, success_streak=None,
                max_episodes=episodes, progress=False)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    sampled = np.mean(np.array(log.returns[-100:]) > 0) if cap else float("nan")
    return net, seconds, cpu, sum(log.lengths), sampled


def main() -> None:
    torch.set_num_threads(1)
    print(f"{'':<58} {'wall s':>7} {'cpu s':>6} {'steps':>8} {'caught':>7}")
    for observation in ("position", "relative"):
        net, seconds, cpu, steps, sampled = trained(observation, False, NOTEBOOK_BUDGET,
                                                    NOTEBOOK_CAP)
        test = catches(GreedyPolicy(net), observation=observation)
        label = (f"fixed ball, {observation} ({NOTEBOOK_BUDGET} episodes <= {NOTEBOOK_CAP} "
                 "steps)")
        print(f"{label:<58} {seconds:7.1f} {cpu:6.1f} {steps:8d} {test:>4}/50   (sampled, "
              f"last 100 training episodes: {sampled:.0%} caught)")
    net, seconds, cpu, steps, _ = trained("relative", True, CHASER_EPISODES, None)
    test = catches(GreedyPolicy(net), moving_ball=True, observation="relative")
    label = f"moving ball, relative ({CHASER_EPISODES} episodes, the shipped recipe)"
    print(f"{label:<58} {seconds:7.1f} {cpu:6.1f} {steps:8d} {test:>4}/50")
    for name in ("ballchase-network", "ballchase-moving"):
        shipped = catches(sbrlib.load_policy(name), moving_ball=True)
        print(f"{'moving ball, shipped ' + name:<58} {'':>7} {'':>6} {'':>8} {shipped:>4}/50")


if __name__ == "__main__":
    main()
