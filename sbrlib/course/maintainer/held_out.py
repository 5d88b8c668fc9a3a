"""The held-out episodes the shipped models are scored on, and CartPole-v1's id: plain seed
ranges, disjoint from the ranges of :mod:`sbrlib.core.seeds` (a test checks it), so that no recipe
trains, selects or tunes on them. The registry (:mod:`sbrlib.course.maintainer.registry`) scores
its recipes on them; this module imports nothing, so that the checks read them without the
learners (and torch)."""

CARTPOLE_V1 = "CartPole-v1"
#: The robot's held-out episodes: five ranges of 50 seeds (250 in all).
ROBOT_HELD_OUT = tuple(range(start, start + 50)
                       for start in (10_000, 20_000, 30_000, 40_000, 50_000))
#: The 100 held-out CartPole-v1 episodes (CartPole-v1 counts as solved at a mean of 475).
CARTPOLE_HELD_OUT = range(10_000, 10_100)
#: The ball chase's 50 test episodes, the size of the student report's test.
BALLCHASE_TEST = range(50)
