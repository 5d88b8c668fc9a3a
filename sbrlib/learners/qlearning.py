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

The shipped tables are trained by :func:`train_shipped` from :data:`SHIPPED`; they are registered
in :mod:`sbrlib.course.shipped` (``sbrlib.load_policy("ballchase-fixed")``, retrained and checked by
``python -m sbrlib.course.shipped ballchase-fixed ballchase-moving``). ``benchmarks/qlearning.py``
measures training time and test catches.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import gymnasium
import numpy as np
from tqdm.auto import tqdm

from sbrlib.core.validation import require_count, require_flag, require_number
from sbrlib.envs.ballchase import ENV_ID
from sbrlib.policies.discretisers import BearingDistance, TablePolicy

# Hyperparameters, all in one place (the shipped tables use these).
SEED = 100_000  # training episode i resets the env with seed SEED + i (tests use seeds 0..49)
EPISODES = 600  # training episodes (epsilon is 0.01 from episode 228 on)
LEARNING_RATE = 0.1  # alpha
DISCOUNT_FACTOR = 0.99  # gamma: looks ~100 steps (10 s) ahead
EPSILON_START = 1.0
EPSILON_DECAY = 0.98  # per episode, the report's: epsilon = max(0.98 * epsilon, 0.01)
EPSILON_MIN = 0.01

#: The shipped tables: the env's keyword arguments and the discretiser of each. The ball's bearing
#: in the robot's frame in 12 sectors of 30 degrees, near (< 0.5 m) or far: 24 states. The moving
#: ball uses the same states: the robot is faster than the ball, so where the ball is matters
#: more than where it goes, and bins of its velocity would multiply the states to learn
#: (Chapter 6 measures the report's 45 states against these 24).
SHIPPED = {
    "ballchase-fixed": ({"moving_ball": False},
                        BearingDistance(bearings=12, distance_edges=(0.5,))),
    "ballchase-moving": ({"moving_ball": True},
                         BearingDistance(bearings=12, distance_edges=(0.5,))),
}


def epsilon_schedule(episodes: int, start: float = EPSILON_START, decay: float = EPSILON_DECAY,
                     minimum: float = EPSILON_MIN) -> np.ndarray:
    """Epsilon of every episode, float array (episodes,): ``start``, then ``max(decay * e,
    minimum)`` after each episode. With the defaults it reaches 0.01 after 228 episodes."""
    episodes = require_count("episodes", episodes)
    start, decay, minimum = (require_number(name, value, 0.0, 1.0) for name, value in
                             (("start", start), ("decay", decay), ("minimum", minimum)))
    epsilons = np.empty(episodes)
    epsilon = start
    for i in range(episodes):
        epsilons[i] = epsilon
        epsilon = max(decay * epsilon, minimum)
    return epsilons


def epsilon_greedy(q_row: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """A random action with probability ``epsilon``, else the greedy one (the first on ties)."""
    if rng.random() < epsilon:
        return int(rng.integers(len(q_row)))
    return int(q_row.argmax())


def q_update(q: np.ndarray, state: int, action: int, reward: float, next_state: int,
             terminated: bool, learning_rate: float = LEARNING_RATE,
             discount_factor: float = DISCOUNT_FACTOR) -> float:
    """One Q-learning step on the table ``q`` (n_states, n_actions), in place; returns the TD error
    ``target - Q[s, a]`` before the step, with ``target = r`` if ``terminated`` else
    ``r + gamma * max_a' Q[s', a']``."""
    target = reward if terminated else reward + discount_factor * float(q[next_state].max())
    error = target - q[state, action]
    q[state, action] += learning_rate * error
    return float(error)


@dataclass
class TrainingLog:
    """What :func:`train` did: the table, each episode's return, length, whether it terminated
    (for the ball chase: caught the ball) and its epsilon, how often every (state, action) was
    tried, and the seconds it took."""

    q: np.ndarray
    returns: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    terminated: list[bool] = field(default_factory=list)
    epsilons: np.ndarray | None = None
    visits: np.ndarray | None = None
    seconds: float = 0.0

    @property
    def episodes(self) -> int:
        return len(self.returns)

    @property
    def steps(self) -> int:
        return int(sum(self.lengths))


def train(env: gymnasium.Env, discretiser, episodes: int = EPISODES, seed: int = SEED,
          learning_rate: float = LEARNING_RATE, discount_factor: float = DISCOUNT_FACTOR,
          epsilon_start: float = EPSILON_START, epsilon_decay: float = EPSILON_DECAY,
          epsilon_min: float = EPSILON_MIN, q: np.ndarray | None = None,
          progress: bool = True) -> TrainingLog:
    """Q-learning from a zero table (or ``q``, updated in place) for ``episodes`` episodes.

    Episode i resets ``env`` with seed ``seed + i``; the exploration draws come from
    ``numpy.random.default_rng(seed)``, so a run is reproducible bit for bit. The progress bar
    shows epsilon and the share of the last 100 episodes that terminated.

    Raises:
        ValueError: an env without Discrete actions, a table of the wrong shape, alpha outside
            (0, 1], gamma outside [0, 1], bad epsilons or episode count (nothing is changed).
    """
    if not isinstance(env.action_space, gymnasium.spaces.Discrete):
        raise ValueError(f"tabular Q-learning needs Discrete actions, got {env.action_space}")
    n_states, n_actions = discretiser.n_states, int(env.action_space.n)
    if q is None:
        q = np.zeros((n_states, n_actions))
    elif np.shape(q) != (n_states, n_actions):
        raise ValueError(f"q must have shape (n_states, n_actions) = {(n_states, n_actions)}, "
                         f"got {np.shape(q)}")
    learning_rate = require_number("learning_rate (alpha)", learning_rate, 0.0, 1.0,
                                   include_low=False)
    discount_factor = require_number("discount_factor (gamma)", discount_factor, 0.0, 1.0)
    progress = require_flag("progress", progress)
    epsilons = epsilon_schedule(episodes, epsilon_start, epsilon_decay, epsilon_min)
    rng = np.random.default_rng(seed)
    log = TrainingLog(q, epsilons=epsilons, visits=np.zeros((n_states, n_actions), dtype=np.int64))
    start = time.perf_counter()
    bar = tqdm(range(episodes), desc="Q-learning", disable=not progress)
    for i in bar:
        observation, _ = env.reset(seed=seed + i)
        state = discretiser(observation)
        total, steps, terminated, truncated = 0.0, 0, False, False
        while not (terminated or truncated):
            action = epsilon_greedy(q[state], epsilons[i], rng)
            observation, reward, terminated, truncated, _ = env.step(action)
            next_state = discretiser(observation)
            q_update(q, state, action, reward, next_state, terminated, learning_rate,
                     discount_factor)
            log.visits[state, action] += 1
            state = next_state
            total += reward
            steps += 1
        log.returns.append(total)
        log.lengths.append(steps)
        log.terminated.append(bool(terminated))
        if i % 25 == 0 or i == episodes - 1:
            bar.set_postfix(epsilon=f"{epsilons[i]:.2f}",
                            terminated=f"{np.mean(log.terminated[-100:]):.0%}")
    log.seconds = time.perf_counter() - start
    return log


def train_shipped(name: str, progress: bool = True) -> tuple[TablePolicy, TrainingLog]:
    """Train the shipped table ``name`` (a key of :data:`SHIPPED`) with this module's
    hyperparameters; returns the greedy policy and the log."""
    if name not in SHIPPED:
        raise ValueError(f"unknown table {name!r}; choose one of {sorted(SHIPPED)}")
    env_kwargs, discretiser = SHIPPED[name]
    env = gymnasium.make(ENV_ID, **env_kwargs)
    log = train(env, discretiser, progress=progress)
    return TablePolicy(log.q, discretiser), log
