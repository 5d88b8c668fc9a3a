"""Deep Q-learning (DQN; Mnih et al., 2015) with a replay buffer and a target network: the course's
one DQN, for any gymnasium env with ``Discrete`` actions and a flat ``Box`` observation.

The module reads top to bottom like CleanRL's ``dqn.py``: the hyperparameters, the epsilon
schedule, the replay buffer and its minibatches, the TD target and its loss, the training loop.

A Q-network Q(s, .) (:class:`~sbrlib.policies.networks.QNet`) estimates, for every action a, the
discounted return of taking a in state s and acting greedily afterwards. Bellman's equation Q(s, a)
= r + gamma max_a' Q(s', a') turns that into a regression: after every environment step the
transition (s_t, a_t, r_t, s_t+1, terminated_t) goes into a **replay buffer**, and each gradient
step fits Q(s_t, a_t) on a minibatch drawn uniformly from it to the **TD target**

    y_t = r_t + gamma * (1 - terminated_t) * max_a' Q_target(s_t+1, a')

with the Huber loss (quadratic within 1 of the target, linear beyond, so one surprising target
does not blow up the step). Sampling old transitions breaks the correlation of successive steps
and re-uses each step many times; the **target network** Q_target is a copy of the Q-network
refreshed every ``target_network_frequency`` steps, so the target does not move with every
gradient step (``target_network=False``, an ablation, takes the targets from the Q-network
itself). A time limit (``truncated``) is not a terminal state: there the target still
bootstraps from s_t+1, which the env returns before any reset.

Actions are epsilon-greedy: a uniformly random action with probability epsilon, which falls
linearly from ``start_e`` to ``end_e`` over the first ``exploration_fraction`` of the steps
(:func:`linear_schedule`), otherwise argmax_a Q(s, a).

Checkpoint selection: every ``eval_frequency`` steps (once learning has started) the greedy policy
plays ``eval_episodes`` validation episodes with the seeds ``validation_seed + k``, used neither
for training nor for the held-out tests (:mod:`sbrlib.course.maintainer.registry`); they run side by
side (:func:`sbrlib.core.episode.run_episodes`, one forward pass a step). The network with the best
validation mean so far is the result, and training stops early once that mean reaches
``stop_total_reward``. The validations are part of the training's time.

Why these hyperparameters (:class:`Config`'s defaults, the shipped ``cartpole-dqn``): they are RL
Zoo's tuned values for DQN on CartPole-v1 (rl-zoo3's hyperparams/dqn.yml), with three changes, each
said where its field is: a narrower Q-network, whose fewer weights make each gradient step
cheaper; the target network refreshed once per training round, which is what the zoo's refresh
every 10 environment steps amounts to when the gradient steps come in rounds; and a replay buffer
that holds the whole run. Training in rounds, against a target that stays put for a round's
gradient steps, is close to fitting Q by regression round by round, which is steadier than one
gradient step per environment step (CleanRL's cadence). ``benchmarks/dqn_cartpole.py`` measures
the result on three training seeds.

Seeding: ``seed`` seeds the generator behind exploration and minibatches and the training env's
first reset (later resets continue the env's own generator); ``init_seed`` the Q-network's first
weights. Same seeds, same machine: the same network, bit for bit.

The recipes of the shipped ``cartpole-dqn`` and ``robot-dqn`` are in
:mod:`sbrlib.course.maintainer.registry`; ``benchmarks/dqn_cartpole.py`` and
``benchmarks/dqn_robot.py`` measure them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import torch
import torch.nn.functional as F
from tqdm.auto import tqdm

from sbrlib.core import seeds
from sbrlib.core.episode import run_episodes, success
from sbrlib.core.progress import finish_early
from sbrlib.core.validation import (
    require_count,
    require_discount,
    require_flag,
    require_instance,
    require_number,
)
from sbrlib.learners.log import TrainingLog as BaseLog
from sbrlib.learners.spaces import checked_env
from sbrlib.policies.network_policies import GreedyPolicy
from sbrlib.policies.networks import QNet


# --- hyperparameters ------------------------------------------------------------------------
@dataclass(frozen=True)
class Config:
    """Every hyperparameter of one DQN run (defaults: the shipped CartPole-v1 network).

    Raises:
        ValueError: a setting outside its range (the message names it).
    """

    seed: int = seeds.TRAINING.start  # the training env's first reset and the learner's draws
    init_seed: int = seeds.TRAINING.start  # the Q-network's first weights
    total_timesteps: int = 50_000  # environment steps at most (RL Zoo's budget for CartPole-v1)
    lr: float = 2.3e-3  # Adam
    buffer_size: int = 50_000  # transitions the replay buffer holds (the oldest go first): the
    # whole run (RL Zoo's 100,000)
    gamma: float = 0.99  # discount factor
    target_network_frequency: int = 256  # steps between copies of the Q-network to the target:
    # once a training round (RL Zoo's 10 steps)
    batch_size: int = 64  # transitions per gradient step
    start_e: float = 1.0  # exploration: epsilon at step 0 ...
    end_e: float = 0.04  # ... falling linearly to this ...
    exploration_fraction: float = 0.16  # ... over this fraction of total_timesteps
    learning_starts: int = 1_000  # random steps before the first gradient step
    train_frequency: int = 256  # environment steps between training rounds ...
    gradient_steps: int = 128  # ... of this many gradient steps each
    hidden_size: int = 64  # QNet: width of each hidden layer (RL Zoo's 256)
    hidden_layers: int = 2  # QNet: number of hidden layers
    max_grad_norm: float = 10.0  # gradient clipping
    eval_frequency: int = 2_500  # steps between validations of the greedy policy
    eval_episodes: int = 10  # validation episodes each time
    validation_seed: int = seeds.VALIDATION.start  # validation episode k: validation_seed + k
    stop_total_reward: float | None = 500.0  # stop at this validation mean (None: never)
    target_network: bool = True  # False (an ablation): the targets come from the Q-network itself

    def __post_init__(self):
        for name in ("total_timesteps", "buffer_size", "target_network_frequency", "batch_size",
                     "train_frequency", "gradient_steps", "hidden_size", "hidden_layers",
                     "eval_frequency", "eval_episodes"):
            require_count(name, getattr(self, name))
        for name in ("seed", "init_seed", "learning_starts", "validation_seed"):
            require_count(name, getattr(self, name), least=0)
        require_number("lr", self.lr, 0.0, include_low=False)
        require_discount(self.gamma)
        require_number("start_e", self.start_e, 0.0, 1.0)
        require_number("end_e", self.end_e, 0.0, self.start_e)
        require_number("exploration_fraction", self.exploration_fraction, 0.0, 1.0,
                       include_low=False)
        require_number("max_grad_norm", self.max_grad_norm, 0.0, include_low=False)
        if self.stop_total_reward is not None:
            require_number("stop_total_reward", self.stop_total_reward)
        require_flag("target_network", self.target_network)
        if self.learning_starts >= self.total_timesteps:
            raise ValueError(f"learning_starts ({self.learning_starts}) must be below "
                             f"total_timesteps ({self.total_timesteps}): no gradient step would "
                             "be taken")
        if self.buffer_size < self.batch_size:
            raise ValueError(f"buffer_size ({self.buffer_size}) must hold at least one batch "
                             f"({self.batch_size})")


# --- epsilon schedule -----------------------------------------------------------------------
def linear_schedule(start_e: float, end_e: float, duration: float, t: int) -> float:
    """Epsilon at step ``t``: from ``start_e`` at t = 0 linearly down to ``end_e`` (<= start_e)
    at t = duration, then constant."""
    if duration <= 0:
        return end_e
    slope = (end_e - start_e) / duration
    return max(slope * t + start_e, end_e)


# --- replay buffer --------------------------------------------------------------------------
@dataclass
class Batch:
    """A minibatch of transitions as tensors: observations (B, d), actions (B,) int64, rewards
    (B,), next_observations (B, d), terminated (B,) float (1.0 where s' is terminal)."""

    observations: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_observations: torch.Tensor
    terminated: torch.Tensor


class ReplayBuffer:
    """The last ``capacity`` transitions in a ring of numpy arrays, ``len(buffer)`` of them
    stored so far; :func:`sample_batch` draws a minibatch from them.

    Args:
        capacity: transitions kept; when full, each new one overwrites the oldest.
        observation_size: length of a (flat) observation.
    """

    def __init__(self, capacity: int, observation_size: int):
        self.capacity = require_count("capacity", capacity)
        observation_size = require_count("observation_size", observation_size)
        self.observations = np.zeros((capacity, observation_size), dtype=np.float32)
        self.next_observations = np.zeros((capacity, observation_size), dtype=np.float32)
        self.actions = np.zeros(capacity, dtype=np.int64)
        self.rewards = np.zeros(capacity, dtype=np.float32)
        self.terminated = np.zeros(capacity, dtype=np.float32)
        self.position = 0  # where the next transition goes
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(self, observation, action: int, reward: float, next_observation,
            terminated: bool) -> None:
        i = self.position
        self.observations[i] = observation
        self.actions[i] = action
        self.rewards[i] = reward
        self.next_observations[i] = next_observation
        self.terminated[i] = float(terminated)
        self.position = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)


def sample_batch(buffer: ReplayBuffer, batch_size: int, rng: np.random.Generator) -> Batch:
    """``batch_size`` transitions drawn uniformly, with replacement, among those ``buffer``
    stores: the rows ``rng.integers(0, len(buffer), size=batch_size)`` of its arrays, as a
    :class:`Batch` of tensors.

    Raises:
        ValueError: the buffer is empty.
    """
    if len(buffer) == 0:
        raise ValueError("the replay buffer is empty: add transitions before sampling")
    rows = rng.integers(0, len(buffer), size=batch_size)
    return Batch(*(torch.from_numpy(a[rows]) for a in (
        buffer.observations, buffer.actions, buffer.rewards, buffer.next_observations,
        buffer.terminated)))


# --- TD target ------------------------------------------------------------------------------
def td_target(rewards: torch.Tensor, next_q_values: torch.Tensor, terminated: torch.Tensor,
              gamma: float) -> torch.Tensor:
    """y = r + gamma * (1 - terminated) * max_a' Q_target(s', a'), shape (B,).

    Args:
        rewards: (B,) rewards r_t.
        next_q_values: (B, actions) the target network's Q-values of the next states.
        terminated: (B,) 1.0 where s' is terminal (no future), 0.0 otherwise (also on truncation).
        gamma: the discount factor.
    """
    return rewards + gamma * (1.0 - terminated) * next_q_values.max(dim=1).values


def dqn_loss(q_net: QNet, target_net: QNet, batch: Batch, gamma: float) -> torch.Tensor:
    """The Huber loss between Q(s_t, a_t) and the TD target of the batch (no gradient through
    the target)."""
    with torch.no_grad():
        target = td_target(batch.rewards, target_net(batch.next_observations), batch.terminated,
                           gamma)
    predicted = q_net(batch.observations).gather(1, batch.actions[:, None])[:, 0]
    return F.smooth_l1_loss(predicted, target)


# --- training -------------------------------------------------------------------------------
@dataclass
class TrainingLog(BaseLog):
    """What :func:`train` did (see :class:`sbrlib.learners.log.TrainingLog`; a finished episode's
    success is its env's), and: the step at which each training episode ended, every validation
    (step, mean total reward), the environment steps taken in all (``timesteps``, the unfinished
    last episode's included) and the step and validation mean of the returned (best) network."""

    episode_end_steps: list[int] = field(default_factory=list)
    validations: list[tuple[int, float]] = field(default_factory=list)
    timesteps: int = 0
    best_step: int = 0
    best_validation: float = -np.inf

    def summary(self) -> str:
        return (f"{super().summary()}; best validation mean {self.best_validation:g} at step "
                f"{self.best_step} of {self.timesteps}")


def train(make_env, config: Config = Config(), *, sample=sample_batch, loss=dqn_loss,
          progress: bool = True) -> tuple[GreedyPolicy, TrainingLog]:
    """Train a Q-network with DQN on envs from ``make_env()`` as the module docstring says;
    returns (the greedy policy of the best network, log).

    Each gradient step minimises ``loss(q_net, target_net, sample(buffer, batch_size, rng),
    gamma)`` (:func:`dqn_loss` on a minibatch of :func:`sample_batch`, or Chapter 7's
    student's own of the same arguments).

    The progress bar counts environment steps and shows the mean total reward of the last 20
    training episodes and epsilon; it ends finished when training stops early.

    Raises:
        TypeError: a config that is not a :class:`Config`.
        ValueError: an env without Discrete actions or a flat Box observation.
    """
    require_instance("config", config, Config)
    progress = require_flag("progress", progress)
    start = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    env = checked_env(make_env(), "DQN")
    validation_envs = [checked_env(make_env(), "DQN") for _ in range(config.eval_episodes)]
    validation_seeds = [config.validation_seed + k for k in range(config.eval_episodes)]
    n_actions = int(env.action_space.n)
    observation_size = env.observation_space.shape[0]

    q_net = QNet(observation_size, n_actions, config.hidden_size, config.hidden_layers,
                 seed=config.init_seed)
    target_net = QNet(observation_size, n_actions, config.hidden_size, config.hidden_layers)
    target_net.load_state_dict(q_net.state_dict())  # a copy
    greedy = GreedyPolicy(q_net)
    optimizer = torch.optim.Adam(q_net.parameters(), lr=config.lr)
    buffer = ReplayBuffer(config.buffer_size, observation_size)
    log = TrainingLog()
    best_state = {k: v.clone() for k, v in q_net.state_dict().items()}
    exploration_steps = config.exploration_fraction * config.total_timesteps

    observation, _ = env.reset(seed=config.seed)
    episode_total, episode_steps = 0.0, 0
    bar = tqdm(total=config.total_timesteps, desc="DQN", disable=not progress, mininterval=0.5)
    for global_step in range(config.total_timesteps):
        # act: epsilon-greedy
        epsilon = linear_schedule(config.start_e, config.end_e, exploration_steps, global_step)
        if rng.random() < epsilon:
            action = int(rng.integers(n_actions))
        else:
            with torch.no_grad():
                action = int(q_net(torch.as_tensor(observation)).argmax())
        next_observation, reward, terminated, truncated, info = env.step(action)
        buffer.add(observation, action, reward, next_observation, terminated)
        episode_total += float(reward)
        episode_steps += 1
        observation = next_observation
        if terminated or truncated:
            log.record(episode_total, episode_steps, success(terminated, truncated, info))
            log.episode_end_steps.append(global_step + 1)
            observation, _ = env.reset()
            episode_total, episode_steps = 0.0, 0

        # learn: gradient steps on minibatches from the replay buffer
        if global_step >= config.learning_starts:
            if global_step % config.train_frequency == 0:
                for _ in range(config.gradient_steps):
                    minimised = loss(q_net, target_net if config.target_network else q_net,
                                     sample(buffer, config.batch_size, rng), config.gamma)
                    optimizer.zero_grad()
                    minimised.backward()
                    torch.nn.utils.clip_grad_norm_(q_net.parameters(), config.max_grad_norm)
                    optimizer.step()
            if global_step % config.target_network_frequency == 0:
                target_net.load_state_dict(q_net.state_dict())

        # validate the greedy policy; keep the best network
        log.timesteps = global_step + 1
        if global_step >= config.learning_starts and log.timesteps % config.eval_frequency == 0:
            mean = float(np.mean([episode.total_reward for episode in
                                  run_episodes(greedy.batch, validation_envs, validation_seeds)]))
            log.validations.append((log.timesteps, mean))
            if mean > log.best_validation:
                log.best_validation, log.best_step = mean, log.timesteps
                best_state = {k: v.clone() for k, v in q_net.state_dict().items()}
            if config.stop_total_reward is not None and mean >= config.stop_total_reward:
                break
        if log.timesteps % 500 == 0:
            bar.update(log.timesteps - bar.n)
            if log.total_rewards:
                bar.set_postfix(total=f"{np.mean(log.total_rewards[-20:]):.0f}",
                                eps=f"{epsilon:.2f}")
    bar.update(log.timesteps - bar.n)
    finish_early(bar)
    for e in [env, *validation_envs]:
        e.close()
    if log.validations:
        q_net.load_state_dict(best_state)
    log.seconds = time.perf_counter() - start
    return greedy, log
