"""Where the course's seeds come from: one range a use, so that no model trains, selects or tunes
on an episode it is scored on.

- :data:`TRAINING`: a learner's training episodes (the ``Config.seed`` of REINFORCE, Q-learning
  and DQN is its start): episode ``i`` is seeded ``start + i``.
- :data:`VALIDATION`: what a learner selects or fits on besides its training: DQN's validation
  episodes and the starts of Chapter 6's steps-to-catch data.
- :data:`IMITATION`: imitation learning's expert and DAgger episodes, ``start + 1000 k + i`` in
  round ``k``.

The held-out ranges are the registry's (:mod:`sbrlib.course.maintainer.registry`); a test keeps them
out of these three.
"""

TRAINING = range(100_000, 200_000)
VALIDATION = range(200_000, 300_000)
IMITATION = range(0, 10_000)
