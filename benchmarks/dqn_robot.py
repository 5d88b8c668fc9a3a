"""The course's DQN with the recipe of the shipped ``robot-dqn``
(``sbrlib.course.maintainer.registry``) on ``sbrlib/SelfBalancingRobotDiscrete-v0`` with
``observation="features"``: for each training seed, the steps and the wall and CPU seconds to train
(validations included), and how many of the 250 held-out normal episodes
(``registry.ROBOT_HELD_OUT``, never used in training or selection) the greedy network balances, next
to the shipped ``robot-dqn`` (aim: at least 90%, 225/250).

    .venv/bin/python benchmarks/dqn_robot.py [SEED INDEX ...]   (default: 0 1 2)

Seed index k trains with seed and init_seed 100_000 + k.
"""

import dataclasses
import sys
import time

import torch

from sbrlib.course.maintainer.registry import RECIPES
from sbrlib.course.maintainer.shipped import score
from sbrlib.course.student.models import load_policy
from sbrlib.learners.dqn import train

RECIPE = RECIPES["robot-dqn"]
HELD_OUT = len(RECIPE.held_out)


def main() -> None:
    torch.set_num_threads(1)
    for k in [int(s) for s in sys.argv[1:]] or [0, 1, 2]:
        config = dataclasses.replace(RECIPE.config, seed=RECIPE.config.seed + k,
                                     init_seed=RECIPE.config.init_seed + k)
        cpu = time.process_time()
        policy, log = train(RECIPE.trained_on.make, config, progress=False)
        cpu = time.process_time() - cpu
        balanced = score(RECIPE, policy)
        print(f"training seed {config.seed}: {log.timesteps} steps in {log.seconds:.0f} s wall "
              f"({cpu:.0f} s CPU); balanced {balanced}/{HELD_OUT} held-out normal episodes "
              f"({balanced / HELD_OUT:.0%})", flush=True)
    shipped = score(RECIPE, load_policy("robot-dqn"))
    print(f"shipped robot-dqn: balanced {shipped}/{HELD_OUT} held-out normal episodes "
          f"({shipped / HELD_OUT:.0%})")


if __name__ == "__main__":
    main()
