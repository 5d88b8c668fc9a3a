"""The shipped models: loading, scoring on the registry's held-out seeds, retraining and the
retraining command's report."""

import numpy as np
import pytest

import sbrlib
from sbrlib.core.episode import evaluate
from sbrlib.course import shipped
from sbrlib.course.registry import MODELS, RECIPES
from sbrlib.course.shipped import load_policy
from sbrlib.policies.network_policies import GreedyPolicy
from sbrlib.policies.tables import TablePolicy


def test_every_recipe_has_its_file_a_loader_and_a_promise_it_can_keep():
    for name, recipe in RECIPES.items():
        assert (MODELS / recipe.file).is_file(), f"{name}: {recipe.file} is missing; make models"
        assert callable(load_policy(name))
        assert recipe.figure in ("success_count", "mean_total_reward"), name
        assert 0 < recipe.minimum <= recipe.best, name
    assert RECIPES["imitation"].best == 250 and RECIPES["cartpole-dqn"].best == 500
    assert sbrlib.load_policy is load_policy

def test_unknown_policy_name():
    with pytest.raises(ValueError, match="unknown policy 'expert'; choose one of"):
        load_policy("expert")
    with pytest.raises(ValueError, match=r"unknown policy \['imitation'\]"):
        load_policy(["imitation"])


def test_a_damaged_shipped_file_is_refused_and_named(tmp_path, monkeypatch):
    from sbrlib.course import registry

    for name in ("robot-dqn", "ballchase-fixed"):
        source = MODELS / RECIPES[name].file
        (tmp_path / source.name).write_bytes(source.read_bytes()[: source.stat().st_size // 3])
    monkeypatch.setattr(registry, "MODELS", tmp_path)
    for name in ("robot-dqn", "ballchase-fixed"):
        with pytest.raises(ValueError, match=f"{RECIPES[name].file}: cannot read this"):
            load_policy(name)


@pytest.mark.parametrize("name", sorted(RECIPES))
def test_each_shipped_policy_succeeds_on_the_first_three_seeds_it_is_scored_on(name):
    # the figure itself (all of the held-out seeds) is `make models`'s; three seeds are quick
    recipe = RECIPES[name]
    evaluation = evaluate(load_policy(name), recipe.scored_on.env_id, recipe.held_out[:3],
                          **recipe.scored_on.kwargs)
    if recipe.figure == "success_count":
        assert evaluation.success_count == 3
    else:  # CartPole-v1's 500 steps
        assert evaluation.mean_total_reward >= 400

def test_the_policies_take_the_observation_they_are_scored_on():
    for name in ("ballchase-fixed", "ballchase-moving"):
        policy = load_policy(name)
        assert isinstance(policy, TablePolicy) and policy.q.shape == (24, 27)
    chaser = load_policy("ballchase-network")  # trained on "relative", reads the default one
    assert isinstance(chaser, GreedyPolicy) and chaser.net.in_size == 4
    assert chaser(np.zeros(7, dtype=np.float32)) in range(27)
    assert load_policy("cartpole-dqn")(np.zeros(4, dtype=np.float32)) in (0, 1)
    with pytest.raises(ValueError, match="observations of 4 numbers"):
        load_policy("robot-dqn")(np.zeros(3))  # the sensors observation is not what it reads

def test_retraining_a_q_table_gives_the_shipped_table(tmp_path):
    # Q-learning is numpy alone, so its recipe reproduces the shipped file on any machine
    recipe = RECIPES["ballchase-fixed"]
    shipped.retrain(recipe, tmp_path / recipe.file)
    retrained = TablePolicy.load(tmp_path / recipe.file)
    np.testing.assert_array_equal(retrained.q, load_policy("ballchase-fixed").q)
    assert retrained.metadata["episodes"] == recipe.config.episodes

def test_a_recipe_that_starts_from_another_model_takes_its_network(tmp_path, monkeypatch):
    seen = {}

    def train(make_env, config, net=None, progress=True):
        seen["net"] = net
        raise RuntimeError("stop here")

    monkeypatch.setattr("sbrlib.learners.reinforce.train", train)
    with pytest.raises(RuntimeError, match="stop here"):
        shipped.retrain(RECIPES["improved"], tmp_path / "improved.pt")
    assert seen["net"].same_weights(load_policy("imitation").net)

@pytest.mark.parametrize("name, figures, printed", [
    ("imitation", (250, 244), ("250/250", "244/250", ">= 245")),  # a count one below its promise
    ("cartpole-dqn", (496.42, 474.5), ("496.42/500", "474.5/500", ">= 475")),  # a mean
])
def test_retraining_reports_each_figure_against_its_promise(tmp_path, monkeypatch, capsys, name,
                                                            figures, printed):
    # "training" copies the shipped file, and the figures are fixed: the shipped file's, then the
    # retrained one's, below the promise
    recipe = RECIPES[name]
    figures = iter(figures)
    monkeypatch.setattr(shipped, "retrain", lambda recipe, path, starts: path.write_bytes(
        (MODELS / recipe.file).read_bytes()))
    monkeypatch.setattr(shipped, "score", lambda recipe, policy: next(figures))
    assert shipped.main([name, "--out", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert all(text in out for text in printed) and "BELOW" in out
    assert (tmp_path / recipe.file).read_bytes() == (MODELS / recipe.file).read_bytes()

def test_every_recipe_is_scored_on_seeds_disjoint_from_its_training_seeds():
    for name, recipe in RECIPES.items():
        config = recipe.config
        first = config.seed
        if hasattr(config, "max_episodes"):
            trained = range(first, first + config.max_episodes)
        elif hasattr(config, "episodes"):
            trained = range(first, first + config.episodes)
        elif hasattr(config, "dagger_iterations"):
            trained = range(first, first + 1000 * config.dagger_iterations
                            + config.dagger_episodes)
        else:  # DQN: the first reset, and its validations
            trained = [first, *range(config.validation_seed,
                                     config.validation_seed + config.eval_episodes)]
        assert not set(trained) & set(recipe.held_out), name
