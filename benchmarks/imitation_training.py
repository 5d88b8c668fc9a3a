"""From nothing to an imitation network that balances the normal robot: seconds, samples, successes.

Runs the shipped recipe (sbrlib.learners.imitation.dagger with its default hyperparameters) from an
untrained network and evaluates on 10 seeded normal episodes (seeds 0-9, none of them used for
training); behaviour cloning from the same expert episodes is timed alongside for comparison.
The course aims at 10 of 10 within 30 s; the homework expected 10 to 15 minutes.

    .venv/bin/python benchmarks/imitation_training.py
"""

import time

import torch

from sbrlib import NetworkPolicy, evaluate
from sbrlib.learners.imitation import behaviour_cloning, dagger

EVAL_SEED = 10_000  # far from the training seeds (0-7 for cloning, 1000+ for DAgger rounds)


def main() -> None:
    torch.set_num_threads(1)
    for name, train in (("behaviour cloning", behaviour_cloning), ("DAgger", dagger)):
        start = time.perf_counter()
        net, data, losses = train(seed=0)
        seconds = time.perf_counter() - start
        policy = NetworkPolicy(net)
        normal = evaluate(policy, episodes=10, seed=EVAL_SEED)
        harder = evaluate(policy, episodes=10, harder=True, seed=EVAL_SEED)
        print(f"{name:>17}: {seconds:5.1f} s training, {len(data):6d} expert-labelled samples, "
              f"{len(losses)} epochs, final loss {losses[-1]:.3f}; balanced {normal}/10 normal, "
              f"{harder}/10 harder")
    print("target: DAgger balances 10/10 normal within 30 s")


if __name__ == "__main__":
    main()
