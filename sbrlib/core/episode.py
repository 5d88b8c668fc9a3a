"""Episodes: the record every part of the course shares, the loops that play them, and the one
way a policy is scored.

An episode of T steps holds T+1 observations (the one before each step and the one after the
last), T actions and T rewards, whether it *terminated* (ended by the task itself: the robot
fell, the ball was caught, the goal was reached) rather than being cut off by a step limit, and
whether it was a *success* as its env defines it (:func:`success`). Domain records add what their
chapters plot: :class:`sbrlib.envs.robot_episode.RobotEpisode` (tilts and positions) and
:class:`sbrlib.worlds.gridworld.GridEpisode` (grid states); they are declared with
``@dataclass(frozen=True, kw_only=True, eq=False)`` so that they keep this equality.

Words: an episode's *total reward* is the plain sum of its rewards; its *returns* G_t are the
discounted sums from each step on (:meth:`Episode.returns`).

The loops, for any gymnasium env:

- :func:`run_env_episode`: one seeded episode of a policy ``policy(observation) -> action``,
  recorded (and rendered if asked); the policy's ``reset()``, if it has one, is called first;
- :func:`run_episodes`: one episode per env and seed, side by side, the actions of all the
  episodes still running chosen by one call ``act(observations, episodes)`` on their stacked
  observations (how the learners and :func:`evaluate` play a batch of network episodes with one
  forward pass a step); ``episodes`` says which episodes the rows are, for an ``act`` that
  remembers each episode (:meth:`sbrlib.policies.network_policies.NetworkPolicy.batch`). The
  batch is a list of ordinary envs rather than a gymnasium ``VectorEnv``: a vector env resets a
  finished episode's row itself, while here each seed plays exactly its own episode, as it would
  alone, and the finished ones leave the batch. What a step costs is the policy's forward pass,
  shared by the batch, and each env's own step (the envs' Python, vectorised across a batch of
  the robot in numpy, measured slower than this for the 1 to 16 rows a training batch runs);
- :func:`evaluate`: a policy scored on seeded episodes of a registered env, the course's one way
  to score a policy (success count and mean total reward).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from sbrlib.core.returns import discounted_returns
from sbrlib.core.validation import require_count, require_flag


@dataclass(frozen=True, kw_only=True, eq=False)
class Episode:
    """One recorded episode of T steps.

    observations: (T+1, ...) what the policy saw before each step, and after the last one;
    actions: (T, ...) what it did; rewards: (T,) float, the reward of each step;
    terminated: True if the task ended it (not a step limit);
    success: True if it succeeded as its env defines it (:func:`success`; False where no env
    judged it);
    frames: pictures of it (uint8 (H, W, 3)) if it was recorded, else empty.
    """

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminated: bool
    success: bool = False
    frames: list[np.ndarray] = field(default_factory=list, repr=False)

    def __eq__(self, other) -> bool:
        """Episodes are equal when they are of one kind and every field holds equal values."""
        if type(other) is not type(self):
            return NotImplemented
        return all(np.array_equal(np.asarray(getattr(self, f.name)),
                                  np.asarray(getattr(other, f.name))) for f in fields(self))

    @property
    def steps(self) -> int:
        """T, the number of steps taken."""
        return len(self.actions)

    def __len__(self) -> int:
        return self.steps

    @property
    def total_reward(self) -> float:
        """The undiscounted return, sum of the rewards."""
        return float(np.sum(self.rewards))

    def returns(self, gamma: float) -> np.ndarray:
        """G_t for every step, float (T,): :func:`sbrlib.core.returns.discounted_returns`."""
        return discounted_returns(self.rewards, gamma)


def success(terminated: bool, truncated: bool, info: dict) -> bool:
    """Whether an episode that ended with this step succeeded, as its env defines it: the env's
    ``info["is_success"]`` if it reports one (sbrlib's envs do: the robot balanced all its steps,
    the ball was caught), else the episode ran to its step limit without terminating (CartPole-v1
    kept its pole up for 500 steps)."""
    if "is_success" in info:
        return bool(info["is_success"])
    return bool(truncated and not terminated)


def reset_policy(policy) -> None:
    """Call ``policy.reset()`` if the policy has one (start of an episode)."""
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()


def run_env_episode(policy, env, seed: int, render: bool = False) -> Episode:
    """Run ``policy(observation) -> action`` on the gymnasium ``env`` for one episode from
    ``env.reset(seed=seed)`` until it terminates or is truncated, and record it.

    The policy's ``reset()``, if it has one, is called first. ``render`` records ``env.render()``
    before the first step and after every step, and needs an env made with
    ``render_mode="rgb_array"``.

    Returns an :class:`Episode`: observations (T+1, ...), actions (T, ...), rewards float (T,),
    terminated (the task ended it: the robot fell, the pole fell, the ball was caught); on the
    robot's envs a balanced episode is one that did not terminate.

    Raises:
        ValueError: a seed that is not an integer >= 0, ``render`` not True or False, or True for
            an env that does not render to arrays (before the episode starts); (from the env) an
            action outside its action space.
    """
    seed = require_count("seed", seed, least=0)
    render = require_flag("render", render)
    if render and env.render_mode != "rgb_array":
        raise ValueError("render=True needs an env made with render_mode='rgb_array'")
    reset_policy(policy)
    observation, _ = env.reset(seed=seed)
    observations, actions, rewards = [observation], [], []
    frames = [env.render()] if render else []
    terminated = truncated = False
    info: dict = {}
    while not (terminated or truncated):
        action = policy(observation)
        observation, reward, terminated, truncated, info = env.step(action)
        observations.append(observation)
        actions.append(action)
        rewards.append(float(reward))
        if render:
            frames.append(env.render())
    return Episode(observations=np.array(observations), actions=np.array(actions),
                   rewards=np.array(rewards), terminated=bool(terminated),
                   success=success(terminated, truncated, info), frames=frames)


def run_episodes(act: Callable[[np.ndarray, np.ndarray], Sequence], envs: Sequence,
                 seeds: Iterable[int]) -> list[Episode]:
    """One episode per seed, from ``env.reset(seed=seed)``, played side by side on ``envs``: the
    first ``len(envs)`` seeds start at once, and whenever an episode ends its env starts the
    next seed's, until every seed has been played (one seed per env: one batch of episodes).

    At every step ``act(observations, episodes)`` gets the observations of the k episodes
    running, stacked into an array (k, ...), and their indices into ``seeds`` (an int array
    (k,), increasing), and returns their k actions; an episode leaves the batch when it
    terminates or is truncated. An index appears first at its episode's first step, so an
    ``act`` with a memory of each episode starts one there, from a memory emptied before the run
    (a policy's ``reset()``, as :func:`evaluate` calls it); one without ignores ``episodes``.
    An ``act`` that draws random numbers draws them in row order, so a seeded run is
    reproducible.

    Returns one :class:`Episode` per seed, in order: observations (T+1, ...) and actions (T, ...)
    as numpy arrays of what the envs and ``act`` gave, rewards float (T,).

    Raises:
        ValueError: no env or no seed, or ``act`` returned the wrong number of actions.
    """
    seeds = [int(seed) for seed in seeds]
    if not envs or not seeds:
        raise ValueError(f"run_episodes needs at least one env and one seed, got {len(envs)} "
                         f"envs and {len(seeds)} seeds")
    seen: list[list] = [[] for _ in seeds]  # each episode's observations
    actions: list[list] = [[] for _ in seeds]
    rewards: list[list[float]] = [[] for _ in seeds]
    ended = [(False, False, {})] * len(seeds)
    env_of = [0] * len(seeds)  # the env that plays each episode

    def start(episode: int, env: int) -> int:
        env_of[episode] = env
        seen[episode].append(envs[env].reset(seed=seeds[episode])[0])
        return episode

    running = [start(episode, episode) for episode in range(min(len(envs), len(seeds)))]
    waiting = len(running)  # the next seed to start
    indices = np.array(running)
    while running:
        chosen = act(np.array([seen[i][-1] for i in running]), indices)
        if len(chosen) != len(running):
            raise ValueError(f"act returned {len(chosen)} actions for {len(running)} "
                             "observations")
        still, freed = [], []
        for i, action in zip(running, chosen, strict=True):
            observation, reward, terminated, truncated, info = envs[env_of[i]].step(action)
            seen[i].append(observation)
            actions[i].append(action)
            rewards[i].append(float(reward))
            if terminated or truncated:
                ended[i] = (terminated, truncated, info)
                freed.append(env_of[i])
            else:
                still.append(i)
        for env in freed:
            if waiting < len(seeds):
                still.append(start(waiting, env))
                waiting += 1
        if still != running:
            indices = np.array(still, dtype=int)
        running = still
    return [Episode(observations=np.array(obs), actions=np.array(acts), rewards=np.array(rews),
                    terminated=bool(end[0]), success=success(*end))
            for obs, acts, rews, end in zip(seen, actions, rewards, ended, strict=True)]


@dataclass(frozen=True)
class Evaluation:
    """A policy's score on seeded episodes: one entry per seed, in the order played.

    seeds: int (N,); total_rewards: float (N,), each episode's sum of rewards; lengths: int (N,),
    steps; successes: bool (N,), :func:`success` of each episode.
    """

    seeds: np.ndarray
    total_rewards: np.ndarray
    lengths: np.ndarray
    successes: np.ndarray

    @property
    def episodes(self) -> int:
        return len(self.seeds)

    @property
    def success_count(self) -> int:
        """How many of the episodes succeeded."""
        return int(self.successes.sum())

    @property
    def success_rate(self) -> float:
        """The share of the episodes that succeeded, in [0, 1]."""
        return self.success_count / self.episodes

    @property
    def mean_total_reward(self) -> float:
        """The mean over the episodes of their total rewards (the undiscounted return)."""
        return float(self.total_rewards.mean())

    def first_seed(self, success: bool = True) -> int | None:
        """The first seed whose episode succeeded (``success=False``: did not), or None."""
        match = np.flatnonzero(self.successes == require_flag("success", success))
        return int(self.seeds[match[0]]) if len(match) else None


#: How many episodes :func:`evaluate` plays side by side for a policy that chooses in batches.
SIDE_BY_SIDE = 50


def evaluate(policy, env_id: str, seeds: Iterable[int], **env_kwargs) -> Evaluation:
    """Score ``policy(observation) -> action`` on one episode per seed of
    ``gymnasium.make(env_id, **env_kwargs)``, from ``env.reset(seed=seed)``; success as the env
    defines it (:func:`success`).

    A policy with a ``batch(observations, episodes) -> actions`` method that makes the choices of
    as many calls (the course's network policies:
    :class:`~sbrlib.policies.network_policies.GreedyPolicy`,
    :class:`~sbrlib.policies.network_policies.NetworkPolicy`) plays :data:`SIDE_BY_SIDE`
    episodes at a time side by side through :func:`run_episodes` (the next seed's starting as
    each ends), one call a step for all of them, its ``reset()``, if it has one, called first;
    any other policy (the PID expert, a student's function, a network policy that samples,
    whose draws would come in another order side by side) plays them one after another, its
    ``reset()`` called before each. Both ways give a greedy network policy the same episodes: it
    computes its forward passes alike for one observation and for many
    (:func:`sbrlib.policies.network_policies.scores`; ``tests/core/test_episode.py`` compares the
    two ways on held-out seeds).

    Raises:
        ValueError: no seeds, or a seed that is not an integer >= 0 (before any episode);
            (from gymnasium) an unknown env id or keyword; (from the env) an action outside its
            action space.
    """
    import gymnasium

    seeds = [require_count("seed", seed, least=0) for seed in seeds]
    if not seeds:
        raise ValueError("evaluate needs at least one seed")
    batch = getattr(policy, "batch", None)
    if callable(batch) and getattr(policy, "greedy", True):
        envs = [gymnasium.make(env_id, **env_kwargs) for _ in seeds[:SIDE_BY_SIDE]]
        reset_policy(policy)
        episodes = run_episodes(batch, envs, seeds)
    else:
        envs = [gymnasium.make(env_id, **env_kwargs)]
        episodes = [run_env_episode(policy, envs[0], seed) for seed in seeds]
    for env in envs:
        env.close()
    return Evaluation(np.array(seeds), np.array([e.total_reward for e in episodes]),
                      np.array([e.steps for e in episodes]),
                      np.array([e.success for e in episodes], dtype=bool))
