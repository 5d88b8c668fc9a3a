"""Where the course's seeds come from: one range a use, so that no model trains, selects or tunes
on an episode it is scored on.

- :data:`TRAINING`: a learner's training episodes (the ``Config.seed`` of REINFORCE, Q-learning
  and DQN is its start): episode ``i`` is seeded ``start + i``.
- :data:`VALIDATION`: what a learner selects or fits on besides its training: DQN's validation
  episodes and the starts of Chapter 6's steps-to-catch data.
- :data:`IMITATION`: imitation learning's expert and DAgger episodes, ``start + 1000 k + i`` in
  round ``k``.
- :data:`TUNING`: the episodes a chapter names for the student to tune on (Chapter 3's gains
  for the harder robot play its first 20).
- :data:`GRADING`: where grading draws the episodes it scores a student's work on, from the
  grading run's own seed.

The shipped models' held-out ranges are the registry's (:mod:`sbrlib.course.maintainer.registry`);
a test keeps them out of these ranges, and keeps these apart.
"""

TRAINING = range(100_000, 200_000)
VALIDATION = range(200_000, 300_000)
IMITATION = range(0, 10_000)
TUNING = range(300_000, 400_000)
GRADING = range(1_000_000, 2**31)


def drawn(rng, within: range, count: int) -> list[int]:
    """``count`` distinct seeds of ``within``, drawn with ``rng`` (a ``numpy.random.Generator``),
    in increasing order: the episodes a grading run scores on, from its own seed."""
    return [within[int(index)] for index in sorted(rng.choice(len(within), size=count,
                                                                replace=False))]
