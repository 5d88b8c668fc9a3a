"""What can be known from the sensors: the observation, rates, the tilt signals and features."""

import numpy as np
import pytest

from sbrlib.envs.sensing import (
    FEATURE_SCALES,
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


@pytest.mark.parametrize("bad", [[1.0, float("nan"), 0.0], [1.0, 2.0], "abc"])
def test_bad_observations_are_refused(bad):
    with pytest.raises(ValueError, match="3 finite numbers"):
        read_observation(bad)
    with pytest.raises(ValueError, match="3 finite numbers"):
        Features()(bad)
