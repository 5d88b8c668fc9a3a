"""The course's DQN (``sbrlib.learners.dqn.ROBOT``) on ``sbrlib/SelfBalancingRobotDiscrete-v0`` with
``observation="features"``: for each training seed, the steps and the wall and CPU seconds to
train (validations included), and how many of the 250 held-out normal episodes
(``sbrlib.course.shipped.HELD_OUT_SEEDS``, never used in training or selection) the greedy network
balances, next to the shipped ``robot-dqn`` (aim: at least 90%, 45/50).

    .venv/bin/python benchmarks/dqn_robot.py [SEED INDEX ...]   (default: 0 1 2)

Seed index k trains with seed 100_000 + k.
"""

import dataclasses
import sys
import time

import torch

from sbrlib.course.shipped import (
    HELD_OUT_EPISODES,
    HELD_OUT_SEEDS,
    discrete_robot_held_out_successes,
    load_policy,
)
from sbrlib.learners.dqn import ROBOT, train
from sbrlib.policies.network_policies import GreedyPolicy

HELD_OUT = HELD_OUT_EPISODES * len(HELD_OUT_SEEDS)


def main() -> None:
    torch.set_num_threads(1)
    for k in [int(s) for s in sys.argv[1:]] or [0, 1, 2]:
        config = dataclasses.replace(ROBOT, seed=ROBOT.seed + k)
        cpu = time.process_time()
        q_net, log = train(config, progress=False)
        cpu = time.process_time() - cpu
        balanced = discrete_robot_held_out_successes(GreedyPolicy(q_net))
        print(f"training seed {config.seed}: {log.steps} steps in {log.seconds:.0f} s wall "
              f"({cpu:.0f} s CPU); balanced {balanced}/{HELD_OUT} held-out normal episodes "
              f"({balanced / HELD_OUT:.0%})", flush=True)
    shipped = discrete_robot_held_out_successes(load_policy("robot-dqn"))
    print(f"shipped robot-dqn: balanced {shipped}/{HELD_OUT} held-out normal episodes "
          f"({shipped / HELD_OUT:.0%})")


if __name__ == "__main__":
    main()
