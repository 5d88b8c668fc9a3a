"""Retraining the shipped models, and the retraining command's report."""

import numpy as np
import pytest

from sbrlib.course.maintainer import shipped
from sbrlib.course.maintainer.registry import MODELS, RECIPES
from sbrlib.course.student.models import load_policy
from sbrlib.policies.tables import TablePolicy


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
