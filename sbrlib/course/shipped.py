"""The models the course ships: where each lives, how it is retrained, what it must reach.

``load_policy(name)`` builds a callable policy from a file in ``sbrlib/models/``:

- ``"imitation"``: Chapter 4's DAgger network, a
  :class:`~sbrlib.policies.network_policies.NetworkPolicy`;
- ``"improved"``: Chapter 5's network, the imitation network improved by REINFORCE on the harder
  robot;
- ``"ballchase-fixed"``, ``"ballchase-moving"``: Chapter 6's Q tables for ``sbrlib/BallChase-v0``
  with ``moving_ball`` False / True, each a :class:`~sbrlib.policies.discretisers.TablePolicy`,
  ``policy(observation) -> action index`` on the env's default ("absolute") observation;
- ``"ballchase-network"``: Chapter 6's policy network for the moving ball, trained by REINFORCE
  on ``observation="relative"`` (the ball seen from the robot), a
  :class:`~sbrlib.policies.network_policies.GreedyPolicy` that takes the default observation too;
- ``"cartpole-reinforce"`` and ``"cartpole-dqn"``: Chapter 7's CartPole-v1 networks (REINFORCE,
  DQN), and ``"robot-dqn"``: Chapter 7's DQN on ``sbrlib/SelfBalancingRobotDiscrete-v0`` made with
  ``observation="features"``; each a :class:`~sbrlib.policies.network_policies.GreedyPolicy`, a
  callable on its env's observation returning an action index (0 or 1 on CartPole-v1).

``python -m sbrlib.course.shipped [NAME ...] [--out DIR]`` (``make models``) retrains the named
models (all by default) with their seeded recipes, writes them (to ``sbrlib/models/`` or ``DIR``)
and then scores the retrained and the previously shipped files on held-out seeds. Training is
reproducible on one machine; across processors torch's kernels round differently, so a retrained
file is not the shipped file bit for bit, and what is promised is the figure each must reach
(``Model.minimum``), printed at the end.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import gymnasium
import numpy as np
import torch

from sbrlib.core.episode import run_env_episode
from sbrlib.envs.ballchase import ENV_ID as BALLCHASE_ID
from sbrlib.envs.ballchase import TEST_SEEDS, catches, caught
from sbrlib.envs.robot import DISCRETE_ENV_ID
from sbrlib.envs.robot_episode import evaluate
from sbrlib.policies.network_policies import GreedyPolicy, NetworkPolicy
from sbrlib.policies.networks import Net, QNet
from sbrlib.worlds.omni import ACTIONS, relative_view

MODELS = Path(__file__).parents[1] / "models"
#: Seeds of the held-out episodes every shipped robot model is scored on: five ranges of 50,
#: disjoint from every seed a recipe trains or selects on.
HELD_OUT_SEEDS = (10_000, 20_000, 30_000, 40_000, 50_000)
HELD_OUT_EPISODES = 50


#: Seeds of the 100 held-out CartPole-v1 episodes the CartPole models are scored on (training
#: and validation use seeds from 100_000 on).
CARTPOLE_HELD_OUT_SEEDS = range(10_000, 10_100)


def held_out_successes(policy, harder: bool) -> int:
    """Balanced episodes of ``policy`` over the 250 held-out seeds (5 ranges of 50)."""
    return sum(evaluate(policy, HELD_OUT_EPISODES, harder=harder, seed=seed)
               for seed in HELD_OUT_SEEDS)


def cartpole_held_out_mean(policy) -> float:
    """The mean return of ``policy`` (CartPole-v1 observation -> 0 or 1) over the 100 held-out
    CartPole-v1 episodes; CartPole-v1 counts as solved at 475."""
    env = gymnasium.make("CartPole-v1")
    return float(np.mean([run_env_episode(policy, env, seed).total_reward
                          for seed in CARTPOLE_HELD_OUT_SEEDS]))


def discrete_robot_held_out_successes(policy) -> int:
    """Balanced episodes of ``policy`` (the discrete robot env's features observation -> action
    index) over the 250 held-out normal seeds, the same starts as :func:`held_out_successes`."""
    env = gymnasium.make(DISCRETE_ENV_ID, observation="features")
    return sum(not run_env_episode(policy, env, seed + i).terminated
               for seed in HELD_OUT_SEEDS for i in range(HELD_OUT_EPISODES))


@dataclass(frozen=True)
class Model:
    """One shipped model: its file, how to load and retrain it, and the figure it promises.

    ``train(path)`` writes a retrained model to ``path``; ``load(path)`` makes the policy;
    ``figure(policy)`` is the number it is judged by (a success count, or CartPole-v1's mean
    return), out of ``out_of``; a retrained model must reach ``minimum``.
    """

    name: str
    file: str
    load: Callable[[Path], Callable]
    train: Callable[[Path], None]
    figure: Callable[[Callable], float]
    out_of: float
    minimum: float
    what: str

    @property
    def path(self) -> Path:
        return MODELS / self.file


def _network_policy(path: Path) -> NetworkPolicy:
    return NetworkPolicy(Net.from_checkpoint(path))


def _train_imitation(path: Path) -> None:
    from sbrlib.learners.imitation import dagger

    net, _, _ = dagger(seed=0, progress=True)
    net.save(path)


#: The shipped ``improved`` network is Chapter 5's REINFORCE (sbrlib.learners.reinforce's
#: defaults) run for this fixed budget instead of to the homework's streak: ten successes in a row
#: end a run at a lucky batch as often as at a good policy, while by this budget the training
#: length has levelled off (benchmarks/reinforce_training.py scores both rules on the held-out
#: seeds).
IMPROVED_EPISODES = 6000


def _train_improved(path: Path) -> None:
    from sbrlib.learners.reinforce import train

    torch.set_num_threads(1)
    start = path.with_name("imitation.pt")  # retrained alongside, or else the shipped one
    net = Net.from_checkpoint(start if start.is_file() else MODELS / "imitation.pt")
    train(net, success_streak=None, max_episodes=IMPROVED_EPISODES)
    net.save(path)


# --- Chapter 6: the ball chase -----------------------------------------------------------------
def _table_policy(path: Path):
    from sbrlib.policies.discretisers import TablePolicy

    return TablePolicy.load(path)


def _train_table(name: str):
    def train(path: Path) -> None:
        from sbrlib.learners import qlearning

        policy, log = qlearning.train_shipped(name)
        policy.save(path, env_kwargs=qlearning.SHIPPED[name][0], episodes=log.episodes,
                    seed=qlearning.SEED, learning_rate=qlearning.LEARNING_RATE,
                    discount_factor=qlearning.DISCOUNT_FACTOR)
    return train


def _catches(**env_kwargs):
    def figure(policy) -> int:
        return catches(policy, **env_kwargs)  # on the ball chase's TEST_SEEDS
    return figure


CHASER_EPISODES = 2400  # training episodes of the shipped network (seeds 100_000 and up)


def _chaser_policy(path: Path):
    return GreedyPolicy(Net.from_checkpoint(path, in_size=4), view=relative_view)


def _train_chaser(path: Path) -> None:
    from sbrlib.learners.reinforce import CHASER_REINFORCE, CHASER_SIZES, train

    torch.set_num_threads(1)
    torch.manual_seed(0)  # the network's first weights
    net = Net(4, len(ACTIONS), **CHASER_SIZES)
    train(net, lambda: gymnasium.make(BALLCHASE_ID, moving_ball=True, observation="relative"),
          **CHASER_REINFORCE, success=caught, success_streak=None,
          max_episodes=CHASER_EPISODES)
    net.save(path)


def _greedy_policy(path: Path) -> GreedyPolicy:
    return GreedyPolicy(Net.from_checkpoint(path))


def _greedy_q_policy(path: Path) -> GreedyPolicy:
    return GreedyPolicy(QNet.from_checkpoint(path))


def _train_cartpole_reinforce(path: Path) -> None:
    from sbrlib.learners.reinforce import CARTPOLE, CARTPOLE_NET, cartpole, train

    torch.set_num_threads(1)
    torch.manual_seed(0)
    net = Net(**CARTPOLE_NET)
    log = train(net, cartpole, **CARTPOLE)
    if not log.solved:
        print(f"cartpole-reinforce: REINFORCE did not reach its streak in {log.episodes} "
              "episodes")
    net.save(path)


def _train_dqn(preset: str) -> Callable[[Path], None]:
    def retrain(path: Path) -> None:
        from sbrlib.learners import dqn

        torch.set_num_threads(1)
        q_net, log = dqn.train(getattr(dqn, preset))
        print(f"{log.steps} steps in {log.seconds:.0f} s, best validation mean "
              f"{log.best_validation:g} at step {log.best_step}")
        q_net.save(path)
    return retrain


MODELS_SHIPPED = {model.name: model for model in (
    Model("imitation", "imitation.pt", _network_policy, _train_imitation,
          lambda policy: held_out_successes(policy, harder=False), 250, 245,
          "held-out normal episodes balanced"),
    Model("improved", "improved.pt", _network_policy, _train_improved,
          lambda policy: held_out_successes(policy, harder=True), 250, 238,
          "held-out harder episodes balanced"),
    Model("ballchase-fixed", "ballchase_fixed.npz", _table_policy,
          _train_table("ballchase-fixed"), _catches(moving_ball=False), len(TEST_SEEDS), 48,
          "test fixed balls caught"),
    Model("ballchase-moving", "ballchase_moving.npz", _table_policy,
          _train_table("ballchase-moving"), _catches(moving_ball=True), len(TEST_SEEDS), 45,
          "test moving balls caught"),
    Model("ballchase-network", "ballchase_network.pt", _chaser_policy, _train_chaser,
          _catches(moving_ball=True), len(TEST_SEEDS), 45, "test moving balls caught"),
    Model("cartpole-reinforce", "cartpole-reinforce.pt", _greedy_policy,
          _train_cartpole_reinforce, cartpole_held_out_mean, 500, 475,
          "mean return, 100 held-out CartPole-v1 episodes"),
    Model("cartpole-dqn", "cartpole-dqn.pt", _greedy_q_policy, _train_dqn("CARTPOLE"),
          cartpole_held_out_mean, 500, 475, "mean return, 100 held-out CartPole-v1 episodes"),
    Model("robot-dqn", "robot-dqn.pt", _greedy_q_policy, _train_dqn("ROBOT"),
          discrete_robot_held_out_successes, 250, 225,
          "held-out normal episodes balanced (discrete env, features)"),
)}


def load_policy(name: str):
    """The shipped policy called ``name`` (see the module docstring).

    Raises:
        ValueError: an unknown name (the message lists the known ones).
    """
    if name not in MODELS_SHIPPED:
        raise ValueError(f"unknown policy {name!r}; choose one of {sorted(MODELS_SHIPPED)}")
    model = MODELS_SHIPPED[name]
    return model.load(model.path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Retrain the shipped models and check them.")
    parser.add_argument("names", nargs="*", default=list(MODELS_SHIPPED),
                        help=f"models to retrain (default all: {', '.join(MODELS_SHIPPED)})")
    parser.add_argument("--out", type=Path, default=None,
                        help="write the retrained files here instead of sbrlib/models/")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.names) - set(MODELS_SHIPPED))
    if unknown:
        parser.error(f"unknown models {unknown}; known: {sorted(MODELS_SHIPPED)}")
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for name in args.names:
            model = MODELS_SHIPPED[name]
            shipped = model.figure(model.load(model.path)) if model.path.is_file() else None
            fresh = Path(scratch) / model.file
            print(f"== retraining {name}")
            model.train(fresh)
            retrained = model.figure(model.load(fresh))
            target = (args.out or MODELS) / model.file
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(fresh, target)
            rows.append((model, shipped, retrained))
    print("\nmodel                shipped   retrained  promised   what")
    ok = True
    for model, shipped, retrained in rows:
        passed = retrained >= model.minimum
        ok &= passed
        before = "-" if shipped is None else f"{shipped:g}/{model.out_of:g}"
        print(f"{model.name:<18} {before:>11} {retrained:>7g}/{model.out_of:<5g} "
              f">= {model.minimum:<5g} {model.what}: {'within tolerance' if passed else 'BELOW'}")
    print("Retrained files differ from the shipped ones bit for bit on another processor; "
          "what is promised is the figure above." if ok else
          "A retrained model is below its promised figure.")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
