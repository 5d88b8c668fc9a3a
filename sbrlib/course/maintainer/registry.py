"""The registry: every shipped model's recipe and every held-out seed range, in one place.

A :class:`Recipe` says how a shipped model is made, read and judged: the env it trains on (an id
and its keyword arguments), the learner (a module of :mod:`sbrlib.learners`) with its ``Config``
(every hyperparameter, the training seeds and the budget) and the shipped model it starts from,
if any; how its file becomes a policy (:meth:`Recipe.load`, the network's sizes those of the env
it trained on); then the env and the held-out seeds it is scored on with
:func:`sbrlib.core.episode.evaluate`, the figure (how many episodes succeeded, or the mean total
reward) and the least value a retrained model must reach. A chapter loads a model with
:func:`sbrlib.course.student.models.load_policy`; :mod:`sbrlib.course.maintainer.shipped` retrains
and scores them.

Seeds. Training, validation and imitation start where :mod:`sbrlib.core.seeds` says; the held-out
ranges (:mod:`sbrlib.course.maintainer.held_out`, read here) are disjoint from all of them (a test
checks it): no recipe trains, selects or tunes on them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium

from sbrlib.course.maintainer.held_out import (  # noqa: F401 - the chapters read them here too
    BALLCHASE_TEST,
    CARTPOLE_HELD_OUT,
    CARTPOLE_V1,
    ROBOT_HELD_OUT,
)
from sbrlib.learners import dqn, imitation, qlearning, reinforce
from sbrlib.policies.network_policies import GreedyPolicy, NetworkPolicy
from sbrlib.policies.networks import Net, QNet
from sbrlib.policies.tables import TablePolicy
from sbrlib.registration import BALL_CHASE_ID as BALLCHASE
from sbrlib.registration import DISCRETE_ROBOT_ID as DISCRETE_ROBOT
from sbrlib.registration import ROBOT_ID as ROBOT
from sbrlib.worlds.omni import relative_view

#: the shipped models' files
MODELS = Path(__file__).resolve().parents[2] / "models"


@dataclass(frozen=True)
class RegisteredEnv:
    """A gymnasium env by its registered id and keyword arguments; :meth:`make` builds one."""

    env_id: str
    kwargs: Mapping = field(default_factory=dict)

    def make(self, **overrides) -> gymnasium.Env:
        """The env, with ``overrides`` (``max_episode_steps=5``, say) over the kwargs."""
        return gymnasium.make(self.env_id, **{**self.kwargs, **overrides})

    def sizes(self) -> tuple[int, int]:
        """(observation size, number of actions) of the env: what a network for it maps."""
        env = self.make()
        return env.observation_space.shape[0], env.action_space.n


# --- how a shipped file becomes a policy, given the env the model trained on --------------------
def robot_network(path: Path, trained_on: RegisteredEnv) -> NetworkPolicy:
    """A robot policy over the sensor readings from a policy network's checkpoint (the network
    maps the course's features to the motor commands; NetworkPolicy checks both)."""
    return NetworkPolicy(Net.from_checkpoint(path))


def q_table(path: Path, trained_on: RegisteredEnv) -> TablePolicy:
    """A Q table's greedy policy."""
    return TablePolicy.load(path)


def greedy_network(path: Path, trained_on: RegisteredEnv) -> GreedyPolicy:
    """The most probable action of a policy network of the env's sizes."""
    return GreedyPolicy(Net.from_checkpoint(path, *trained_on.sizes()))


def greedy_relative_network(path: Path, trained_on: RegisteredEnv) -> GreedyPolicy:
    """:func:`greedy_network` of a ball-chase network that sees the ball from the robot, acting on
    the env's default observation."""
    return GreedyPolicy(Net.from_checkpoint(path, *trained_on.sizes()), view=relative_view)


def greedy_q_network(path: Path, trained_on: RegisteredEnv) -> GreedyPolicy:
    """The greedy policy of a Q-network of the env's sizes."""
    return GreedyPolicy(QNet.from_checkpoint(path, *trained_on.sizes()))


@dataclass(frozen=True)
class Recipe:
    """One shipped model: how it is trained, and the figure a retrained one must reach.

    ``figure`` is ``"success_count"`` (episodes of ``held_out`` that succeeded, out of their
    number) or ``"mean_total_reward"`` (out of ``out_of``).
    """

    name: str
    file: str  # in sbrlib/models/
    learner: str  # a module of sbrlib.learners
    trained_on: RegisteredEnv
    config: object  # the learner's Config
    scored_on: RegisteredEnv
    held_out: tuple[int, ...]
    figure: str
    minimum: float
    what: str
    starts_from: str | None = None  # the shipped model whose network training improves
    out_of: float | None = None  # for "mean_total_reward" (for "success_count": the seeds)
    #: how the file becomes a policy on the env it is scored on: one of the functions above
    loader: Callable[[Path, RegisteredEnv], object] = field(kw_only=True)

    def load(self, path: Path | None = None):
        """The policy of the file at ``path`` (default: the shipped one).

        Raises:
            ValueError: a damaged file, or a network of other sizes than the env's.
        """
        return self.loader(MODELS / self.file if path is None else path, self.trained_on)

    @property
    def best(self) -> float:
        """The best figure there is: every episode a success, or ``out_of``."""
        return len(self.held_out) if self.figure == "success_count" else self.out_of


def _seeds(ranges) -> tuple[int, ...]:
    return tuple(seed for seeds in ranges for seed in seeds)


#: Chapter 5's training env: the harder robot, its 23 motor commands, the 4 features observed.
HARDER_FEATURES = RegisteredEnv(DISCRETE_ROBOT, {"harder": True, "observation": "features"})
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

NORMAL, HARDER = RegisteredEnv(ROBOT), RegisteredEnv(ROBOT, {"harder": True})
#: the discrete normal robot with the course's 4 features observed
NORMAL_FEATURES = RegisteredEnv(DISCRETE_ROBOT, {"observation": "features"})
FIXED_BALL = RegisteredEnv(BALLCHASE, {"moving_ball": False})
MOVING_BALL = RegisteredEnv(BALLCHASE, {"moving_ball": True})
#: the moving ball seen from the robot
MOVING_BALL_RELATIVE = RegisteredEnv(BALLCHASE, {"moving_ball": True, "observation": "relative"})
GYM_CARTPOLE = RegisteredEnv(CARTPOLE_V1)

RECIPES = {recipe.name: recipe for recipe in (
    Recipe("imitation", "imitation.pt", "imitation", NORMAL, imitation.Config(), NORMAL,
           _seeds(ROBOT_HELD_OUT), "success_count", 245, "held-out normal episodes balanced",
           loader=robot_network),
    # Chapter 4's behaviour cloning (DAgger without its rounds), for Chapter 5's comparison of
    # every policy of the course. A clone drifts, and how far depends on the training seeds by
    # tens of episodes, so it promises less than it scores.
    Recipe("cloning", "cloning.pt", "imitation", NORMAL, imitation.Config(dagger_iterations=0),
           NORMAL, _seeds(ROBOT_HELD_OUT), "success_count", 150,
           "held-out normal episodes balanced", loader=robot_network),
    # Chapter 5's REINFORCE run for a fixed budget instead of to the homework's streak: ten
    # successes in a row end a run at a lucky batch as often as at a good policy, while by this
    # budget the training length has levelled off (benchmarks/reinforce_training.py scores both).
    Recipe("improved", "improved.pt", "reinforce", HARDER_FEATURES,
           reinforce.Config(success_streak=None, max_episodes=6000), HARDER,
           _seeds(ROBOT_HELD_OUT), "success_count", 238, "held-out harder episodes balanced",
           starts_from="imitation", loader=robot_network),
    Recipe("ballchase-fixed", "ballchase_fixed.npz", "qlearning", FIXED_BALL, qlearning.Config(),
           FIXED_BALL, tuple(BALLCHASE_TEST), "success_count", 48, "test fixed balls caught",
           loader=q_table),
    Recipe("ballchase-moving", "ballchase_moving.npz", "qlearning", MOVING_BALL,
           qlearning.Config(), MOVING_BALL, tuple(BALLCHASE_TEST), "success_count", 45,
           "test moving balls caught", loader=q_table),
    Recipe("ballchase-network", "ballchase_network.pt", "reinforce", MOVING_BALL_RELATIVE,
           CHASER_REINFORCE, MOVING_BALL, tuple(BALLCHASE_TEST), "success_count", 45,
           "test moving balls caught", loader=greedy_relative_network),
    Recipe("cartpole-reinforce", "cartpole-reinforce.pt", "reinforce", GYM_CARTPOLE,
           CARTPOLE_REINFORCE, GYM_CARTPOLE, tuple(CARTPOLE_HELD_OUT), "mean_total_reward", 475,
           "mean total reward, 100 held-out CartPole-v1 episodes", out_of=500,
           loader=greedy_network),
    Recipe("cartpole-dqn", "cartpole-dqn.pt", "dqn", GYM_CARTPOLE, dqn.Config(), GYM_CARTPOLE,
           tuple(CARTPOLE_HELD_OUT), "mean_total_reward", 475,
           "mean total reward, 100 held-out CartPole-v1 episodes", out_of=500,
           loader=greedy_q_network),
    # The discrete normal robot with the course's 4 features observed, the CartPole settings
    # otherwise: 800-step episodes and 23 actions get a budget of up to 150,000 steps, a shorter
    # exploration (10%) and validations every 10,000 steps; training stops once 10 validation
    # episodes all balance (a total reward of 800).
    Recipe("robot-dqn", "robot-dqn.pt", "dqn", NORMAL_FEATURES,
           dqn.Config(total_timesteps=150_000, buffer_size=100_000, learning_starts=2_000,
                      exploration_fraction=0.1, stop_total_reward=800.0, eval_frequency=10_000,
                      eval_episodes=10),
           NORMAL_FEATURES, _seeds(ROBOT_HELD_OUT), "success_count", 225,
           "held-out normal episodes balanced (discrete env, features)",
           loader=greedy_q_network),
)}
