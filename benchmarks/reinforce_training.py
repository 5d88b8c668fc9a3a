"""REINFORCE on the harder robot, from the shipped imitation network, under two stopping rules:
the homework's (stop after sbrlib.learners.reinforce.SUCCESS_STREAK balanced episodes in a row) and
the shipped network's fixed budget (sbrlib.course.shipped.IMPROVED_EPISODES episodes). For each
training seed it prints the seconds and episodes each rule takes and the success of the result on
the 250 held-out harder and normal episodes (sbrlib.course.shipped.HELD_OUT_SEEDS, greedy; never
used for training), next to the imitation network, the shipped improved network and the PID expert.

    .venv/bin/python benchmarks/reinforce_training.py [SEED ...]   (default: three seeds)
"""

import sys

import torch

from sbrlib.course.shipped import (
    HELD_OUT_EPISODES,
    HELD_OUT_SEEDS,
    IMPROVED_EPISODES,
    MODELS,
    held_out_successes,
)
from sbrlib.learners.reinforce import SEED, train
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.policies.networks import Net
from sbrlib.policies.pid import Pid

HELD_OUT = HELD_OUT_EPISODES * len(HELD_OUT_SEEDS)


RULES = {"streak": {}, "fixed budget": {"success_streak": None,
                                          "max_episodes": IMPROVED_EPISODES}}


def train_once(seed: int, rule: str) -> NetworkPolicy:
    """REINFORCE from the shipped imitation network with training seed ``seed`` and the stopping
    ``rule`` of RULES; prints its time and episodes and returns the improved policy."""
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    log = train(net, seed=seed, progress=False, **RULES[rule])
    print(f"seed {seed}, {rule}: {log.seconds:.1f} s, {log.episodes} episodes"
          + ("" if rule != "streak" or log.solved else " (streak NOT reached)"))
    return NetworkPolicy(net)


def main() -> None:
    torch.set_num_threads(1)
    seeds = [int(s) for s in sys.argv[1:]] or [SEED, 2 * SEED, 3 * SEED]
    rows = [("PID expert", Pid()),
            ("imitation (shipped)", NetworkPolicy(Net.from_checkpoint(MODELS / "imitation.pt"))),
            ("improved (shipped)", NetworkPolicy(Net.from_checkpoint(MODELS / "improved.pt")))]
    rows += [(f"{rule}, seed {seed}", train_once(seed, rule)) for seed in seeds for rule in RULES]
    for name, policy in rows:
        harder = held_out_successes(policy, harder=True)
        normal = held_out_successes(policy, harder=False)
        print(f"{name:>26}: {harder}/{HELD_OUT} held-out harder ({harder / HELD_OUT:.0%}), "
              f"{normal}/{HELD_OUT} normal")
    print("aims: the fixed budget >= 95% harder for every training seed (the shipped promise)")


if __name__ == "__main__":
    main()
