"""The shipped models as the chapters load them: every recipe's file, a policy of its env's sizes
that succeeds where it is scored, and a damaged or unknown one refused by name."""

import numpy as np
import pytest

import sbrlib
from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import MODELS, RECIPES
from sbrlib.course.student.models import load_policy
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
    from sbrlib.course.maintainer import registry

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
