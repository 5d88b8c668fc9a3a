"""The course's seed ranges: drawing a grading run's episodes from one."""

import numpy as np

from sbrlib.core import seeds


def test_drawn_seeds_are_distinct_in_order_within_their_range_and_follow_the_generator():
    found = seeds.drawn(np.random.default_rng(1), seeds.GRADING, 20)
    assert len(set(found)) == 20 and found == sorted(found)
    assert all(seed in seeds.GRADING for seed in found)
    assert found == seeds.drawn(np.random.default_rng(1), seeds.GRADING, 20)
    assert found != seeds.drawn(np.random.default_rng(2), seeds.GRADING, 20)
    assert seeds.drawn(np.random.default_rng(0), range(5, 8), 3) == [5, 6, 7]
