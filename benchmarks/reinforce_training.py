"""REINFORCE on the harder robot, from the shipped imitation network: the seconds and episodes
each training seed takes to reach its stopping rule, and the success of the result on the 250
held-out harder episodes (sbrlib.shipped.HELD_OUT_SEEDS, greedy; never used for training), next
to the imitation network, the shipped improved network and the PID expert.

    .venv/bin/python benchmarks/reinforce_training.py [SEED ...]   (default: three seeds)
"""

import sys

import torch

from sbrlib.networks import Net
from sbrlib.pid import Pid
from sbrlib.policies import NetworkPolicy
from sbrlib.reinforce import SEED, train
from sbrlib.shipped import HELD_OUT_EPISODES, HELD_OUT_SEEDS, MODELS, held_out_successes

HELD_OUT = HELD_OUT_EPISODES * len(HELD_OUT_SEEDS)


def train_once(seed: int) -> NetworkPolicy:
    """REINFORCE from the shipped imitation network with training seed ``seed``; prints its time
    and episodes and returns the improved policy."""
    net = Net.from_checkpoint(MODELS / "imitation.pt")
    log = train(net, seed=seed, progress=False)
    status = "reached" if log.solved else "did NOT reach"
    print(f"seed {seed}: training {status} its stopping rule: {log.seconds:.1f} s, "
          f"{log.episodes} episodes")
    return NetworkPolicy(net)


def main() -> None:
    torch.set_num_threads(1)
    seeds = [int(s) for s in sys.argv[1:]] or [SEED, 2 * SEED, 3 * SEED]
    rows = [("PID expert", Pid()),
            ("imitation (shipped)", NetworkPolicy(Net.from_checkpoint(MODELS / "imitation.pt"))),
            ("improved (shipped)", NetworkPolicy(Net.from_checkpoint(MODELS / "improved.pt")))]
    rows += [(f"improved (seed {seed})", train_once(seed)) for seed in seeds]
    for name, policy in rows:
        harder = held_out_successes(policy, harder=True)
        normal = held_out_successes(policy, harder=False)
        print(f"{name:>24}: {harder}/{HELD_OUT} held-out harder ({harder / HELD_OUT:.0%}), "
              f"{normal}/{HELD_OUT} normal")
    print("aims: improved >= 95% harder (shipped), >= 90% for every training seed")


if __name__ == "__main__":
    main()
