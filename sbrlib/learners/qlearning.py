"""Tabular Q-learning on any gymnasium env with Discrete actions, through a discretiser.

Q(s, a) estimates the discounted return of taking action a in state s and acting greedily after.
Every step of experience (s, a, r, s') moves it towards the one-step target:

    Q[s, a] <- Q[s, a] + alpha * (r + gamma * max_a' Q[s', a'] - Q[s, a])

with the bootstrap term left out (0) when s' is terminal (the ball is caught: nothing follows), but
kept when the episode was only cut off by the time limit. Actions are epsilon-greedy: a uniformly
random action with probability epsilon, else the greedy one; epsilon starts at 1 and decays by
the report's rule, ``epsilon = max(0.98 * epsilon, 0.01)`` after every episode.

The states come from a discretiser (:mod:`sbrlib.policies.discretisers`): any callable ``observation
-> state index`` with an ``n_states``. So the same :func:`train` learns the ball chase with the
report's 4 states or a finer bearing-distance grid, and CartPole-v1 through a
:class:`~sbrlib.policies.discretisers.Grid`.

``train(make_env, config)`` is the learner; every hyperparameter, the discretiser included, is a
field of :class:`Config`, whose defaults are the shipped tables'. Their recipes are in
:mod:`sbrlib.course.maintainer.registry`; ``benchmarks/qlearning.py`` measures training time and
test catches.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from tqdm.auto import tqdm

from sbrlib.core import seeds
from sbrlib.core.episode import success
from sbrlib.core.validation import (
    require_count,
    require_discount,
    require_flag,
    require_instance,
    require_number,
)
from sbrlib.learners.log import TrainingLog as BaseLog
from sbrlib.learners.spaces import checked_env
from sbrlib.policies.discretisers import BearingDistance
from sbrlib.policies.tables import TablePolicy


@dataclass(frozen=True)
class Config:
    """Every hyperparameter of one Q-learning run (defaults: the shipped ball-chase tables').

    The default states: the ball's bearing in the robot's frame in 12 sectors of 30 degrees, near
    (< 0.5 m) or far: 24 states. The moving ball uses the same states: the robot is faster than
    the ball, so where the ball is matters more than where it goes, and bins of its velocity
    would multiply the states to learn (Chapter 6 measures the report's 45 states against these).

    Raises:
        ValueError: a setting outside its range, or a discretiser without ``n_states``.
    """

    discretiser: object = BearingDistance(bearings=12, distance_edges=(0.5,))  # obs -> state
    episodes: int = 600  # training episodes (epsilon is 0.01 from episode 228 on)
    seed: int = seeds.TRAINING.start  # episode i resets with seed + i; the exploration draws too
    lr: float = 0.1  # alpha, the step towards the target
    gamma: float = 0.99  # looks ~100 steps (10 s) ahead
    epsilon_start: float = 1.0
    epsilon_decay: float = 0.98  # per episode, the report's: epsilon = max(0.98 * epsilon, 0.01)
    epsilon_min: float = 0.01

    def __post_init__(self):
        if not callable(self.discretiser) or not isinstance(
                getattr(self.discretiser, "n_states", None), int):
            raise ValueError(f"discretiser must be a callable observation -> state index with an "
                             f"int n_states, got {self.discretiser!r}")
        require_count("episodes", self.episodes)
        require_count("seed", self.seed, least=0)
        require_number("lr (alpha)", self.lr, 0.0, 1.0, include_low=False)
        require_discount(self.gamma)
        for name in ("epsilon_start", "epsilon_decay", "epsilon_min"):
            require_number(name, getattr(self, name), 0.0, 1.0)


def epsilon_schedule(config: Config) -> np.ndarray:
    """Epsilon of every episode, float array (episodes,): ``epsilon_start``, then
    ``max(epsilon_decay * e, epsilon_min)`` after each episode. With the defaults it reaches
    0.01 after 228 episodes."""
    epsilons = np.empty(config.episodes)
    epsilon = config.epsilon_start
    for i in range(config.episodes):
        epsilons[i] = epsilon
        epsilon = max(config.epsilon_decay * epsilon, config.epsilon_min)
    return epsilons


def epsilon_greedy(q_row: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """A random action with probability ``epsilon``, else the greedy one (the first on ties)."""
    if rng.random() < epsilon:
        return int(rng.integers(len(q_row)))
    return int(q_row.argmax())


def q_update(q: np.ndarray, state: int, action: int, reward: float, next_state: int,
             terminated: bool, lr: float, gamma: float) -> float:
    """One Q-learning step of size ``lr`` (alpha) on the table ``q`` (n_states, n_actions), in
    place; returns the TD error ``target - Q[s, a]`` before the step, with ``target = r`` if
    ``terminated`` else ``r + gamma * max_a' Q[s', a']``."""
    target = reward if terminated else reward + gamma * float(q[next_state].max())
    error = target - q[state, action]
    q[state, action] += lr * error
    return float(error)


@dataclass
class TrainingLog(BaseLog):
    """What :func:`train` did (see :class:`sbrlib.learners.log.TrainingLog`), and each episode's
    epsilon and how often every (state, action) was tried."""

    epsilons: np.ndarray = field(default_factory=lambda: np.zeros(0))
    visits: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int64))


def train(make_env, config: Config = Config(), *,
          progress: bool = True) -> tuple[TablePolicy, TrainingLog]:
    """Q-learning from a zero table for ``config.episodes`` episodes on one env from
    ``make_env()``; returns (the greedy policy of the table, log).

    Episode i resets the env with seed ``config.seed + i``; the exploration draws come from
    ``numpy.random.default_rng(config.seed)``, so a run is reproducible bit for bit. The progress
    bar shows epsilon and the share of the last 100 episodes that succeeded.

    Raises:
        TypeError: a config that is not a :class:`Config`.
        ValueError: an env without Discrete actions.
    """
    require_instance("config", config, Config)
    progress = require_flag("progress", progress)
    start = time.perf_counter()
    env = checked_env(make_env(), "tabular Q-learning", flat_observation=False)
    discretiser = config.discretiser
    q = np.zeros((discretiser.n_states, int(env.action_space.n)))
    epsilons = epsilon_schedule(config)
    rng = np.random.default_rng(config.seed)
    log = TrainingLog(epsilons=epsilons, visits=np.zeros(q.shape, dtype=np.int64))
    bar = tqdm(range(config.episodes), desc="Q-learning", disable=not progress)
    for i in bar:
        observation, _ = env.reset(seed=config.seed + i)
        state = discretiser(observation)
        total, steps, terminated, truncated, info = 0.0, 0, False, False, {}
        while not (terminated or truncated):
            action = epsilon_greedy(q[state], epsilons[i], rng)
            observation, reward, terminated, truncated, info = env.step(action)
            next_state = discretiser(observation)
            q_update(q, state, action, reward, next_state, terminated, config.lr, config.gamma)
            log.visits[state, action] += 1
            state = next_state
            total += reward
            steps += 1
        log.record(total, steps, success(terminated, truncated, info))
        if i % 25 == 0 or i == config.episodes - 1:
            bar.set_postfix(epsilon=f"{epsilons[i]:.2f}",
                            succeeded=f"{np.mean(log.successes[-100:]):.0%}")
    env.close()
    log.seconds = time.perf_counter() - start
    return TablePolicy(q, discretiser), log
