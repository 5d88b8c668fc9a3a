"""Chapter 5's comparison of the two REINFORCE loops at two budgets: does a smaller budget of
training episodes give the chapter's conclusion, and by how much?

For each training seed and each budget, both loops of Chapter 5 (the homework's: greedy actions,
one episode per update, the mean baseline; the course's: sampled actions, Config()'s batch side
by side) improve the shipped imitation network; each result, and the imitation network itself,
is scored on held-out harder episodes never trained on: the chapter's 50
(registry.ROBOT_HELD_OUT[0]) and all 250. The chapter's conclusion, which it asserts, is that the
sampled loop balances more of its 50 held-out episodes than the imitation network and than the
greedy loop. Prints every count, each run's seconds, and whether the conclusion holds.

    .venv/bin/python benchmarks/chapter5_budget.py [BUDGET ...]   (default: 320 640)
"""

import dataclasses
import sys

import torch

from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import HARDER_FEATURES, MODELS, ROBOT, ROBOT_HELD_OUT
from sbrlib.course.student.models import load_policy
from sbrlib.learners.reinforce import Config, train
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.policies.networks import Net

CHAPTER = Config()  # Chapter 5's REINFORCE
LOOPS = {"greedy": {"greedy": True, "batch_episodes": 1, "baseline": "mean"}, "sampled": {}}
TRAINING_SEEDS = (CHAPTER.seed, 2 * CHAPTER.seed, 3 * CHAPTER.seed)
CHAPTER_SEEDS = ROBOT_HELD_OUT[0]
ALL_HELD_OUT = [seed for seeds in ROBOT_HELD_OUT for seed in seeds]


def balanced(policy) -> tuple[int, int]:
    """Held-out harder episodes balanced: (of the chapter's 50, of all 250)."""
    return (evaluate(policy, ROBOT, CHAPTER_SEEDS, harder=True).success_count,
            evaluate(policy, ROBOT, ALL_HELD_OUT, harder=True).success_count)


def main() -> None:
    torch.set_num_threads(1)
    budgets = [int(b) for b in sys.argv[1:]] or [320, 640]
    before = balanced(load_policy("imitation"))
    print(f"imitation network: {before[0]}/50 chapter held-out, {before[1]}/250 all held-out")
    for seed in TRAINING_SEEDS:
        for budget in budgets:
            scores = {}
            for loop, settings in LOOPS.items():
                net = Net.from_checkpoint(MODELS / "imitation.pt")
                config = dataclasses.replace(CHAPTER, seed=seed, max_episodes=budget,
                                             success_streak=None, **settings)
                _, log = train(HARDER_FEATURES.make, config, net=net, progress=False)
                scores[loop] = balanced(NetworkPolicy(net))
                print(f"seed {seed}, {budget} episodes, {loop:<7}: {scores[loop][0]:2}/50, "
                      f"{scores[loop][1]:3}/250 ({log.seconds:.0f} s)", flush=True)
            holds = scores["sampled"][0] > max(before[0], scores["greedy"][0])
            print(f"seed {seed}, {budget} episodes: the chapter's conclusion "
                  f"{'holds' if holds else 'FAILS'}")


if __name__ == "__main__":
    main()
