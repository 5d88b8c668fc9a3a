"""What every learner records: the base of each learner's ``TrainingLog``.

A learner's ``train(make_env, config)`` returns ``(policy, log)``; every log holds, for each
training episode it finished, in the order they finished, the episode's total reward (the sum of
its rewards), its length in steps and whether it succeeded as its env defines it
(:func:`sbrlib.core.episode.success`), and the seconds training took. A learner's own log adds
what only it records (DQN's validations, Q-learning's epsilons, ...).
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class TrainingLog:
    """total_rewards, lengths, successes: one entry per finished training episode, in order;
    seconds: the wall-clock time of the whole training."""

    total_rewards: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    successes: list[bool] = field(default_factory=list)
    seconds: float = 0.0

    def record(self, total_reward: float, length: int, success: bool) -> None:
        """Add one finished episode."""
        self.total_rewards.append(float(total_reward))
        self.lengths.append(int(length))
        self.successes.append(bool(success))

    @property
    def episodes(self) -> int:
        """The number of finished training episodes."""
        return len(self.lengths)

    @property
    def steps(self) -> int:
        """The steps of all finished training episodes."""
        return int(sum(self.lengths))

    def summary(self) -> str:
        """One line on what training did; a learner's own log adds what only it records."""
        return f"{self.episodes} training episodes ({self.steps} steps) in {self.seconds:.0f} s"
