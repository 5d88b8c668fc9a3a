"""discounted_returns against sums written out by hand and the geometric-series closed form."""

import numpy as np
import pytest
import torch

from sbrlib import discounted_returns


def test_three_rewards_by_hand():
    # g_2 = 3; g_1 = 2 + 0.5*3 = 3.5; g_0 = 1 + 0.5*3.5 = 2.75
    np.testing.assert_allclose(discounted_returns([1, 2, 3], 0.5), [2.75, 3.5, 3.0])


def test_homework_run_matches_geometric_series():
    # nine steps of -1 then 0 for reaching the goal: g_t = -(1 - 0.9**(9-t)) / (1 - 0.9)
    returns = discounted_returns([-1] * 9 + [0], 0.9)
    expected = [-(1 - 0.9 ** (9 - t)) / 0.1 for t in range(10)]
    np.testing.assert_allclose(returns, expected)
    assert returns[0] == pytest.approx(-6.12579511)


def test_gamma_zero_and_one():
    rewards = [4.0, -1.0, 2.0]
    np.testing.assert_allclose(discounted_returns(rewards, 0.0), rewards)
    np.testing.assert_allclose(discounted_returns(rewards, 1.0), [5.0, 1.0, 2.0])


@pytest.mark.parametrize("make", [list, np.array, torch.tensor])
def test_accepts_list_array_and_tensor(make):
    result = discounted_returns(make([1.0, 1.0]), 0.9)
    assert isinstance(result, np.ndarray) and result.dtype == float
    np.testing.assert_allclose(result, [1.9, 1.0])


def test_tensor_on_a_graph():
    rewards = torch.ones(2, requires_grad=True)
    np.testing.assert_allclose(discounted_returns(rewards, 1.0), [2.0, 1.0])


def test_empty_episode():
    assert discounted_returns([], 0.9).shape == (0,)


@pytest.mark.parametrize("gamma", [-0.1, 1.01, float("nan")])
def test_gamma_outside_unit_interval(gamma):
    with pytest.raises(ValueError, match=r"gamma must be a finite number in \[0, 1\]"):
        discounted_returns([1.0], gamma)


@pytest.mark.parametrize("gamma", ["0.9", None, True])
def test_gamma_must_be_a_number(gamma):
    with pytest.raises(ValueError, match=r"gamma must be a real number in \[0, 1\], got"):
        discounted_returns([1.0, 2.0], gamma)


@pytest.mark.parametrize(("bad", "message"), [
    ([1.0, float("nan")], "reward 1 is nan"), ([float("inf")], "reward 0 is inf"),
    ([None, 1.0], r"reward 0 is None \(NoneType\)"), (["1", 2], "reward 0 is '1'"),
    ([True, 1.0], "reward 0 is True")])
def test_rewards_must_be_finite_real_numbers(bad, message):
    with pytest.raises(ValueError, match=message):
        discounted_returns(bad, 0.9)


def test_not_one_dimensional():
    with pytest.raises(ValueError, match="1-D"):
        discounted_returns([[1.0, 2.0]], 0.9)
