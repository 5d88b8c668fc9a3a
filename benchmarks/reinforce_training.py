"""REINFORCE on the harder robot, from the shipped imitation checkpoint: seconds and episodes used
to reach 10 consecutive balanced harder episodes (aim: at most 120 s), and the success over 50
seeded harder episodes (seeds 0..49, greedy) of the imitation policy, the freshly improved one, the
shipped improved checkpoint and, for reference, the PID expert (aim: improved at least 45/50).
Training seeds other than the shipped one are measured too, since REINFORCE's outcome varies with
them: ``python benchmarks/reinforce_training.py 200000 300000``.
"""

import sys

import torch

from sbrlib import Pid, evaluate, load_policy
from sbrlib.networks import Net
from sbrlib.policies import CHECKPOINTS, NetworkPolicy
from sbrlib.reinforce import SEED, train

EPISODES = 50


def train_once(seed: int) -> NetworkPolicy:
    """REINFORCE from the shipped imitation checkpoint with training seed ``seed``; prints its time
    and episodes and returns the improved policy."""
    agent = Net.from_checkpoint(CHECKPOINTS["imitation"])
    log = train(agent, seed=seed, progress=False)
    status = "reached" if log.solved else "did NOT reach"
    print(f"seed {seed}: training {status} 10 consecutive harder successes: "
          f"{log.seconds:.1f} s, {log.episodes} episodes")
    return NetworkPolicy(agent)


def main() -> None:
    torch.set_num_threads(1)
    rows = [("PID expert", Pid()), ("imitation", load_policy("imitation"))]
    seeds = [SEED, *map(int, sys.argv[1:])]
    rows += [(f"improved (seed {seed})", train_once(seed)) for seed in seeds]
    if CHECKPOINTS["improved"].is_file():
        rows.append(("improved (shipped)", load_policy("improved")))
    for name, policy in rows:
        print(f"{name:>22}: {evaluate(policy, EPISODES, harder=True)}/{EPISODES} harder, "
              f"{evaluate(policy, EPISODES)}/{EPISODES} normal")

if __name__ == "__main__":
    main()
