"""From nothing to an imitation network that balances the normal robot: seconds, samples, successes.

Runs the shipped recipe (sbrlib.learners.imitation.train with the default Config) from an
untrained network and evaluates on 10 seeded normal episodes (seeds 10_000 to 10_009, none of them
used for training); behaviour cloning from the same expert episodes (dagger_iterations=0) is timed
alongside for comparison. The course aims at 10 of 10 within 30 s; the homework expected 10 to 15
minutes.

    .venv/bin/python benchmarks/imitation_training.py
"""

import torch

from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import ROBOT, RegisteredEnv
from sbrlib.learners.imitation import Config, train

EVAL_SEEDS = range(10_000, 10_010)  # far from the training seeds (0-7, and 1000+ for DAgger)


def main() -> None:
    torch.set_num_threads(1)
    for name, config in (("behaviour cloning", Config(dagger_iterations=0)),
                         ("DAgger", Config())):
        policy, log = train(RegisteredEnv(ROBOT).make, config)
        normal = evaluate(policy, ROBOT, EVAL_SEEDS).success_count
        harder = evaluate(policy, ROBOT, EVAL_SEEDS, harder=True).success_count
        print(f"{name:>17}: {log.seconds:5.1f} s training, {len(log.data):6d} expert-labelled "
              f"samples, {len(log.losses)} epochs, final loss {log.losses[-1]:.3f}; balanced "
              f"{normal}/10 normal, {harder}/10 harder")
    print("target: DAgger balances 10/10 normal within 30 s")


if __name__ == "__main__":
    main()
