"""The registry: every shipped model's recipe and every held-out seed range, in one place.

A :class:`Recipe` says how a shipped model is made and how it is judged: the env it trains on
(an id and its keyword arguments), the learner (a module of :mod:`sbrlib.learners`) with its
``Config`` (every hyperparameter, the training seeds and the budget) and the shipped model it
starts from, if any; then the env and the held-out seeds it is scored on with
:func:`sbrlib.core.episode.evaluate`, the figure (how many episodes succeeded, or the mean total
reward) and the least value a retrained model must reach. :mod:`sbrlib.course.shipped` loads,
retrains and scores the models from here.

Seeds. Training starts at seed 100_000 (each learner's ``Config.seed``; imitation's cloning and
DAgger episodes use 0 to 3_003), DQN validates on 200_000 and up, and Chapter 6's steps-to-catch
data comes from ball-chase starts 200_000 and up. The held-out ranges below are disjoint from all
of them: no recipe trains, selects or tunes on them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import gymnasium

from sbrlib.envs.ballchase import ENV_ID as BALLCHASE
from sbrlib.envs.robot import DISCRETE_ENV_ID as DISCRETE_ROBOT
from sbrlib.envs.robot import ENV_ID as ROBOT
from sbrlib.learners import dqn, imitation, qlearning, reinforce

CARTPOLE = "CartPole-v1"

#: The robot's held-out episodes: five ranges of 50 seeds (250 in all).
ROBOT_HELD_OUT = tuple(range(start, start + 50)
                       for start in (10_000, 20_000, 30_000, 40_000, 50_000))
#: The 100 held-out CartPole-v1 episodes (CartPole-v1 counts as solved at a mean of 475).
CARTPOLE_HELD_OUT = range(10_000, 10_100)
#: The ball chase's 50 test episodes, the size of the student report's test.
BALLCHASE_TEST = range(50)


@dataclass(frozen=True)
class Env:
    """A gymnasium env by its registered id and keyword arguments; :meth:`make` builds one."""

    env_id: str
    kwargs: Mapping = field(default_factory=dict)

    def make(self) -> gymnasium.Env:
        return gymnasium.make(self.env_id, **self.kwargs)


@dataclass(frozen=True)
class Recipe:
    """One shipped model: how it is trained, and the figure a retrained one must reach.

    ``figure`` is ``"success_count"`` (episodes of ``held_out`` that succeeded, out of their
    number) or ``"mean_total_reward"`` (out of ``out_of``).
    """

    name: str
    file: str  # in sbrlib/models/
    learner: str  # a module of sbrlib.learners
    trained_on: Env
    config: object  # the learner's Config
    scored_on: Env
    held_out: tuple[int, ...]
    figure: str
    minimum: float
    what: str
    starts_from: str | None = None  # the shipped model whose network training improves
    out_of: float | None = None  # for "mean_total_reward" (for "success_count": the seeds)

    @property
    def best(self) -> float:
        """The best figure there is: every episode a success, or ``out_of``."""
        return len(self.held_out) if self.figure == "success_count" else self.out_of


def _seeds(ranges) -> tuple[int, ...]:
    return tuple(seed for seeds in ranges for seed in seeds)


#: Chapter 5's training env: the harder robot, its 23 motor commands, the 4 features observed.
HARDER_FEATURES = Env(DISCRETE_ROBOT, {"harder": True, "observation": "features"})
#: Chapter 7's lecture run of REINFORCE, exactly as given (Geron's variant): 4 hidden units, 25
#: iterations of 5 episodes, Adam with lr 0.002, Geron's normalised returns (the mean baseline,
#: normalised) with gamma 0.95, no early stop. It does not solve CartPole-v1.
LECTURE_REINFORCE = reinforce.Config(
    gamma=0.95, lr=0.002, batch_episodes=5, baseline="mean", max_grad_norm=None,
    success_streak=None, max_episodes=125, hidden_size=4, hidden_layers=1)
#: What solves CartPole-v1 (the shipped ``cartpole-reinforce``): a wider network than the
#: lecture's, a larger step, a longer horizon (gamma 0.99: ~100 steps, 2 s, ahead) and Chapter
#: 5's baseline; it stops after 10 episodes in a row that run to the 500-step limit.
CARTPOLE_REINFORCE = reinforce.Config(
    gamma=0.99, lr=0.01, batch_episodes=10, max_grad_norm=None, max_episodes=3000,
    hidden_size=32, hidden_layers=1)
#: Chapter 6's REINFORCE for the ball chase (``observation="relative"``): a 64 x 64 network and
#: a fixed budget (the shipped ``ballchase-network`` trains 2400 episodes).
CHASER_REINFORCE = reinforce.Config(
    lr=3e-3, success_streak=None, max_episodes=2400, hidden_size=64, hidden_layers=2)

RECIPES = {recipe.name: recipe for recipe in (
    Recipe("imitation", "imitation.pt", "imitation", Env(ROBOT), imitation.Config(),
           Env(ROBOT), _seeds(ROBOT_HELD_OUT), "success_count", 245,
           "held-out normal episodes balanced"),
    # Chapter 4's behaviour cloning (DAgger without its rounds), for Chapter 5's comparison of
    # every policy of the course. A clone drifts, and how far depends on the training seeds by
    # tens of episodes, so it promises less than it scores.
    Recipe("cloning", "cloning.pt", "imitation", Env(ROBOT),
           imitation.Config(dagger_iterations=0), Env(ROBOT), _seeds(ROBOT_HELD_OUT),
           "success_count", 150, "held-out normal episodes balanced"),
    # Chapter 5's REINFORCE run for a fixed budget instead of to the homework's streak: ten
    # successes in a row end a run at a lucky batch as often as at a good policy, while by this
    # budget the training length has levelled off (benchmarks/reinforce_training.py scores both).
    Recipe("improved", "improved.pt", "reinforce", HARDER_FEATURES,
           reinforce.Config(success_streak=None, max_episodes=6000),
           Env(ROBOT, {"harder": True}), _seeds(ROBOT_HELD_OUT), "success_count", 238,
           "held-out harder episodes balanced", starts_from="imitation"),
    Recipe("ballchase-fixed", "ballchase_fixed.npz", "qlearning",
           Env(BALLCHASE, {"moving_ball": False}), qlearning.Config(),
           Env(BALLCHASE, {"moving_ball": False}), tuple(BALLCHASE_TEST), "success_count", 48,
           "test fixed balls caught"),
    Recipe("ballchase-moving", "ballchase_moving.npz", "qlearning",
           Env(BALLCHASE, {"moving_ball": True}), qlearning.Config(),
           Env(BALLCHASE, {"moving_ball": True}), tuple(BALLCHASE_TEST), "success_count", 45,
           "test moving balls caught"),
    Recipe("ballchase-network", "ballchase_network.pt", "reinforce",
           Env(BALLCHASE, {"moving_ball": True, "observation": "relative"}), CHASER_REINFORCE,
           Env(BALLCHASE, {"moving_ball": True}), tuple(BALLCHASE_TEST), "success_count", 45,
           "test moving balls caught"),
    Recipe("cartpole-reinforce", "cartpole-reinforce.pt", "reinforce", Env(CARTPOLE),
           CARTPOLE_REINFORCE, Env(CARTPOLE), tuple(CARTPOLE_HELD_OUT), "mean_total_reward",
           475, "mean total reward, 100 held-out CartPole-v1 episodes", out_of=500),
    Recipe("cartpole-dqn", "cartpole-dqn.pt", "dqn", Env(CARTPOLE), dqn.Config(),
           Env(CARTPOLE), tuple(CARTPOLE_HELD_OUT), "mean_total_reward", 475,
           "mean total reward, 100 held-out CartPole-v1 episodes", out_of=500),
    # The discrete normal robot with the course's 4 features observed, the CartPole settings
    # otherwise: 800-step episodes and 23 actions get a budget of up to 150,000 steps, a shorter
    # exploration (10%) and validations every 10,000 steps; training stops once 10 validation
    # episodes all balance (a total reward of 800).
    Recipe("robot-dqn", "robot-dqn.pt", "dqn", Env(DISCRETE_ROBOT, {"observation": "features"}),
           dqn.Config(total_timesteps=150_000, buffer_size=100_000, learning_starts=2_000,
                      exploration_fraction=0.1, stop_total_reward=800.0, eval_frequency=10_000,
                      eval_episodes=10),
           Env(DISCRETE_ROBOT, {"observation": "features"}), _seeds(ROBOT_HELD_OUT),
           "success_count", 225, "held-out normal episodes balanced (discrete env, features)"),
)}
