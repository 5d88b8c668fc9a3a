"""Steps to catch: the data, the features, the split, the regressor on a known function, the
error measures by hand."""

import math

import gymnasium
import numpy as np
import pytest
import torch

from sbrlib import load_policy
from sbrlib.core.episode import run_env_episode
from sbrlib.learners.steps_to_catch import (
    StepsRegressor,
    collect,
    errors,
    features,
    fit_network,
    split,
)


def test_collect_records_each_start_and_its_steps():
    policy = load_policy("ballchase-fixed")
    data = collect(policy, rows=3, seed=7, progress=False)
    env = gymnasium.make("sbrlib/BallChase-v0")
    for i in range(3):
        episode = run_env_episode(policy, env, 7 + i)
        np.testing.assert_array_equal(data.starts[i], episode.observations[0])
        assert data.steps[i] == episode.steps and data.caught[i] == episode.terminated
    assert data.seeds.tolist() == [7, 8, 9]
    with pytest.raises(ValueError, match="rows must be an integer >= 1"):
        collect(policy, rows=0)


def test_features_by_hand():
    starts = np.array([[0.5, -1.0, math.pi / 2, 1.0, 1.5, 0.0, 0.0]])
    np.testing.assert_allclose(features(starts), [[0.5, -1.0, 0.0, 1.0, 1.0, 1.5]], atol=1e-12)
    with pytest.raises(ValueError, match=r"\(N, 7\)"):
        features(np.zeros((2, 5)))


def test_split_is_80_20_disjoint_and_seeded():
    train, test = split(5000)
    assert len(train) == 4000 and len(test) == 1000
    assert not set(train) & set(test) and set(train) | set(test) == set(range(5000))
    np.testing.assert_array_equal(test, split(5000)[1])
    assert not np.array_equal(test, split(5000, seed=1)[1])


def test_errors_by_hand():
    mae, rmse = errors([1.0, 2.0, 6.0], [2.0, 2.0, 2.0])
    assert mae == pytest.approx(5 / 3) and rmse == pytest.approx(math.sqrt(17 / 3))


def test_regressor_learns_a_known_function():
    # steps = 8 * (distance from robot to ball) + 3, a smooth function of the features
    rng = np.random.default_rng(0)
    starts = np.column_stack([rng.uniform(-1.5, 1.5, (400, 2)), rng.uniform(-3, 3, 400),
                              rng.uniform(-1.5, 1.5, (400, 2)), np.zeros((400, 2))])
    steps = 8 * np.hypot(*(starts[:, 3:5] - starts[:, :2]).T) + 3
    x = features(starts)
    model = StepsRegressor(hidden=(32, 32)).fit(x[:300], steps[:300], epochs=40, batch=32,
                                                progress=False)
    mae, _ = errors(model.predict(x[300:]), steps[300:])
    spread, _ = errors(np.full(100, steps[:300].mean()), steps[300:])
    assert mae < 0.15 * spread
    with pytest.raises(ValueError, match="one target per row"):
        StepsRegressor().fit(x[:5], steps[:4], progress=False)


def test_the_regressor_seeds_its_weights_without_touching_torchs_generator():
    torch.manual_seed(5)
    expected = torch.rand(3)
    torch.manual_seed(5)
    first, second = StepsRegressor(seed=1), StepsRegressor(seed=1)
    assert torch.equal(torch.rand(3), expected)
    assert all(torch.equal(a, b) for a, b in zip(first.net.parameters(),
                                                 second.net.parameters(), strict=True))


def test_an_epoch_s_loss_is_the_mean_squared_error_over_its_rows():
    # at lr 0 nothing moves, so every epoch's loss is the plain mean over all 10 rows of the
    # squared errors, whatever the minibatches (4, 4 and 2 rows): worked out without the loop
    net = torch.nn.Linear(6, 1)
    inputs, targets = torch.randn(10, 6), torch.randn(10)
    losses = fit_network(net, inputs, targets, 2, 4, 0.0, torch.Generator().manual_seed(0),
                         progress=False)
    with torch.no_grad():
        by_hand = float(((net(inputs)[:, 0] - targets) ** 2).mean())
    assert losses == pytest.approx([by_hand, by_hand], rel=1e-6)


def test_a_loop_of_the_student_s_fits_the_regressor_in_place_of_sbrlib_s():
    seen = {}

    def loop(net, inputs, targets, epochs, batch, lr, generator):
        seen.update(shape=tuple(inputs.shape), epochs=epochs, batch=batch, lr=lr)
        return [1.5] * epochs

    x = np.random.default_rng(0).normal(size=(20, 6))
    regressor = StepsRegressor(seed=1).fit(x, np.arange(20.0), epochs=3, batch=8, lr=0.01,
                                           loop=loop)
    assert seen == {"shape": (20, 6), "epochs": 3, "batch": 8, "lr": 0.01}
    assert regressor.losses == [1.5, 1.5, 1.5]
