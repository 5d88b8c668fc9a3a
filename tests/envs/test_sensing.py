"""What can be known from the sensors: the observation, rates, the tilt signals and features."""

import numpy as np
import pytest

from sbrlib.envs.sensing import (
    FEATURE_SCALES,
    BatchFeatures,
    Features,
    RateOfChange,
    SpeedMemory,
    TiltSignals,
    read_observation,
)


def test_rate_of_change_per_second_forgets_on_reset():
    speed = SpeedMemory(dt=0.5)
    assert SpeedMemory is RateOfChange
    assert speed(2.0) == 0.0
    assert speed(3.0) == 2.0
    assert speed(2.0) == -2.0
    speed.reset()
    assert speed(10.0) == 0.0
    with pytest.raises(ValueError, match="positive"):
        SpeedMemory(dt=0.0)


def test_tilt_signals_by_hand():
    # errors 1 then 3 cm, dt 0.02: integral 0.02 then 0.08, rate 0 then 100 cm/s
    signals = TiltSignals(dt=0.02)
    assert signals([12.0, 11.0, 5.0]) == pytest.approx((1.0, 0.02, 0.0, 5.0))
    assert signals([12.0, 9.0, 6.0]) == pytest.approx((3.0, 0.08, 100.0, 6.0))
    signals.reset()
    assert signals([12.0, 11.0, 0.0]) == pytest.approx((1.0, 0.02, 0.0, 0.0))


def test_features_by_hand():
    features = Features(dt=0.02)
    first = features([12.0, 11.0, 90.0])        # error 1 cm, integral 0.02 cm s, rate 0
    np.testing.assert_allclose(first * FEATURE_SCALES, [1.0, 0.02, 0.0, 90.0], rtol=1e-6)
    second = features([11.0, 12.0, 180.0])      # error -1: integral 0, rate -2/0.02 = -100 cm/s
    np.testing.assert_allclose(second * FEATURE_SCALES, [-1.0, 0.0, -100.0, 180.0], atol=1e-5)
    assert second.dtype == np.float32 and second.shape == (Features.size,)
    features.reset()
    np.testing.assert_allclose(features([12.0, 11.0, 0.0]) * FEATURE_SCALES, [1, 0.02, 0, 0],
                               atol=1e-6)


@pytest.mark.parametrize("bad", [[1.0, float("nan"), 0.0], [1.0, 2.0], "abc",
                                 np.array([1.0, np.inf, 0.0]), np.zeros(4, np.float32)])
def test_bad_observations_are_refused(bad):
    with pytest.raises(ValueError, match="3 finite numbers"):
        read_observation(bad)
    with pytest.raises(ValueError, match="3 finite numbers"):
        Features()(bad)


def test_an_observation_array_reads_as_its_list_of_numbers():
    for observation in ([11.0, 12.5, -3.0], np.array([11.0, 12.5, -3.0]),
                        np.array([11.0, 12.5, -3.0], np.float32), (11, 12.5, -3)):
        assert read_observation(observation) == (11.0, 12.5, -3.0)
        assert all(type(value) is float for value in read_observation(observation))


def test_batch_features_are_each_episodes_features_bit_for_bit():
    """Five recorded harder episodes of different lengths, played side by side: each row is what
    a Features of its episode alone computes, as the shorter episodes leave the batch."""
    from sbrlib.envs.robot_episode import run_episode
    from sbrlib.policies.pid import Pid

    # one balanced episode; four with the motor off, which fall at steps set by the start tilt
    episodes = [run_episode(Pid(), harder=True, seed=0)]
    episodes += [run_episode(lambda observation: 0.0, harder=True, seed=seed)
                 for seed in range(1, 5)]
    assert len({e.steps for e in episodes}) > 1  # they leave at different steps
    alone = []
    for episode in episodes:
        features = Features()
        alone.append(np.array([features(o) for o in episode.observations]))
    together = [[] for _ in episodes]
    side_by_side = BatchFeatures()
    for t in range(max(e.steps for e in episodes) + 1):
        running = np.array([i for i, e in enumerate(episodes) if t <= e.steps])
        rows = side_by_side(np.array([episodes[i].observations[t] for i in running]), running)
        assert rows.dtype == np.float32 and rows.shape == (len(running), Features.size)
        for i, row in zip(running, rows, strict=True):
            together[i].append(row)
    for mine, theirs in zip(alone, together, strict=True):
        np.testing.assert_array_equal(mine, np.array(theirs))


@pytest.mark.parametrize("bad", [np.zeros((2, 2)), np.array([[1.0, np.nan, 0.0]] * 2),
                                 np.zeros((3, 3))])
def test_batch_features_refuse_what_is_not_one_observation_per_episode(bad):
    with pytest.raises(ValueError, match="k rows of 3 finite numbers"):
        BatchFeatures()(bad, np.array([0, 1]))


def test_a_new_episode_index_starts_with_no_memory():
    first, second = [11.0, 12.0, 5.0], [12.5, 11.0, 7.0]
    side_by_side = BatchFeatures()
    side_by_side(np.array([first]), np.array([0]))
    rows = side_by_side(np.array([second, first]), np.array([0, 7]))  # 7 starts here
    alone = Features()
    alone(first)
    np.testing.assert_array_equal(rows[0], alone(second))  # episode 0 goes on
    np.testing.assert_array_equal(rows[1], Features()(first))  # episode 7 is new


@pytest.mark.parametrize("episodes", [[0, 0], [-1, 1], [0.0, 1.0]])
def test_batch_features_refuse_indices_that_are_not_distinct_episodes(episodes):
    with pytest.raises(ValueError, match="distinct integer indices"):
        BatchFeatures()(np.full((2, 3), 11.0), np.array(episodes))
