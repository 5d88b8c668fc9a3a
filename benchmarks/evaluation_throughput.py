"""Scoring a network policy against scoring the PID expert: steps per second of sbrlib.evaluate on
the 250 held-out episodes (sbrlib.course.maintainer.registry.ROBOT_HELD_OUT) of the normal and the
harder robot, for the shipped imitation and improved networks played side by side (one forward pass
a step for 50 episodes, NetworkPolicy.batch) and one by one (the same policy without its batch
method), and for the PID expert, which plays one by one, all in the same run. Prints the rates, each
network's ratio to the PID expert (aim: at least 0.7x side by side) and how many seeds the two ways
of playing disagree on (aim: none).
"""

import time

import torch

from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import ROBOT, ROBOT_HELD_OUT
from sbrlib.course.student.models import load_policy
from sbrlib.policies.pid import Pid

SEEDS = [seed for seeds in ROBOT_HELD_OUT for seed in seeds]


class OneByOne:
    """A network policy without its batch method: evaluate plays it one episode at a time."""

    def __init__(self, policy):
        self.policy, self.reset = policy, policy.reset

    def __call__(self, observation):
        return self.policy(observation)


def rate(policy, harder: bool):
    """(steps per second, the evaluation) of ``policy`` on the held-out episodes."""
    start = time.perf_counter()
    evaluation = evaluate(policy, ROBOT, SEEDS, harder=harder)
    return evaluation.lengths.sum() / (time.perf_counter() - start), evaluation


def main() -> None:
    torch.set_num_threads(1)
    for harder in (False, True):
        robot = "harder robot" if harder else "normal robot"
        pid, _ = rate(Pid(), harder)
        print(f"{robot}: PID expert {pid:9,.0f} steps/s")
        for name in ("imitation", "improved"):
            policy = load_policy(name)
            together, side_by_side = rate(policy, harder)
            alone, one_by_one = rate(OneByOne(policy), harder)
            differ = int((side_by_side.lengths != one_by_one.lengths).sum())
            print(f"  {name:<9} side by side {together:9,.0f} steps/s ({together / pid:.2f}x "
                  f"PID), one by one {alone:9,.0f} ({alone / pid:.2f}x); "
                  f"{side_by_side.success_count}/{len(SEEDS)} balanced; seeds that differ: "
                  f"{differ}")
    print("aims: side by side >= 0.7x the PID expert; no seed differs")


if __name__ == "__main__":
    main()
