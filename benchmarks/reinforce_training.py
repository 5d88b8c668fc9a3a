"""REINFORCE on the harder robot, from the shipped imitation network, under two stopping rules:
the homework's (stop after Config().success_streak balanced episodes in a row, Chapter 5's run)
and the shipped network's fixed budget (sbrlib.course.maintainer.registry.RECIPES["improved"]). For
each training seed it prints the seconds and episodes each rule takes and the success of the result
on the 250 held-out harder and normal episodes (registry.ROBOT_HELD_OUT, greedy; never used for
training), next to the imitation network, the shipped improved network and the PID expert.

    .venv/bin/python benchmarks/reinforce_training.py [SEED ...]   (default: three seeds)
"""

import dataclasses
import sys

import torch

from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import (
    HARDER_FEATURES,
    MODELS,
    RECIPES,
    ROBOT,
    ROBOT_HELD_OUT,
)
from sbrlib.course.student.models import load_policy
from sbrlib.learners.reinforce import Config, train
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.policies.networks import Net
from sbrlib.policies.pid import Pid

HELD_OUT = [seed for seeds in ROBOT_HELD_OUT for seed in seeds]
RULES = {"streak": Config(), "fixed budget": RECIPES["improved"].config}


def train_once(seed: int, rule: str) -> NetworkPolicy:
    """REINFORCE from the shipped imitation network with training seed ``seed`` and the stopping
    ``rule`` of RULES; prints its time and episodes and returns the improved policy."""
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    _, log = train(HARDER_FEATURES.make, dataclasses.replace(RULES[rule], seed=seed), net=net,
                   progress=False)
    print(f"seed {seed}, {rule}: {log.seconds:.1f} s, {log.episodes} episodes"
          + ("" if rule != "streak" or log.solved else " (streak NOT reached)"))
    return NetworkPolicy(net)


def main() -> None:
    torch.set_num_threads(1)
    first = Config().seed
    seeds = [int(s) for s in sys.argv[1:]] or [first, 2 * first, 3 * first]
    rows = [("PID expert", Pid()), ("imitation (shipped)", load_policy("imitation")),
            ("improved (shipped)", load_policy("improved"))]
    rows += [(f"{rule}, seed {seed}", train_once(seed, rule)) for seed in seeds for rule in RULES]
    for name, policy in rows:
        harder = evaluate(policy, ROBOT, HELD_OUT, harder=True).success_count
        normal = evaluate(policy, ROBOT, HELD_OUT).success_count
        print(f"{name:>26}: {harder}/{len(HELD_OUT)} held-out harder "
              f"({harder / len(HELD_OUT):.0%}), {normal}/{len(HELD_OUT)} normal")
    print("aims: the fixed budget >= 95% harder for every training seed (the shipped promise)")


if __name__ == "__main__":
    main()
