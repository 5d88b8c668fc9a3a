"""The shared episode record: lengths, totals and discounted returns."""

import numpy as np
import pytest

from sbrlib.episode import Episode


def test_an_episode_of_three_steps():
    episode = Episode(observations=np.zeros((4, 2)), actions=np.array([0, 1, 0]),
                      rewards=np.array([1.0, 1.0, 0.0]), terminated=True)
    assert episode.steps == len(episode) == 3 and episode.total_reward == 2.0
    # gamma 0.5: G = (1 + 0.5 * 1, 1, 0) = (1.5, 1, 0)
    np.testing.assert_allclose(episode.returns(0.5), [1.5, 1.0, 0.0])
    assert episode.frames == []
    with pytest.raises(TypeError):
        Episode(np.zeros((1, 2)), np.zeros(0), np.zeros(0), False)  # fields by keyword only
