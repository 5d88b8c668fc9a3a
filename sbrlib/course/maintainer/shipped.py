"""The models the course ships: retraining them, and the figures they must reach (a chapter
loads them with :func:`sbrlib.course.student.models.load_policy`).

How each is trained and judged is its recipe in :mod:`sbrlib.course.maintainer.registry`.
``python -m sbrlib.course.maintainer.shipped [NAME ...] [--out DIR]`` (``make models``) retrains
the named models (all by default) with their seeded recipes, writes them (to ``sbrlib/models/``
or ``DIR``) and then scores the retrained and the previously shipped files on the held-out seeds.
Training is reproducible on one machine; across processors torch's kernels round differently, so a
retrained file is not the shipped file bit for bit, and what is promised is the figure each must
reach (``Recipe.minimum``), printed at the end.
"""

from __future__ import annotations

import argparse
import importlib
import shutil
import sys
import tempfile
from pathlib import Path

import torch

from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import MODELS, RECIPES, Recipe
from sbrlib.policies.networks import Net
from sbrlib.policies.tables import TablePolicy


def score(recipe: Recipe, policy) -> float:
    """The figure ``recipe`` promises, measured for ``policy`` on its held-out seeds."""
    evaluation = evaluate(policy, recipe.scored_on.env_id, recipe.held_out,
                          **recipe.scored_on.kwargs)
    if recipe.figure == "success_count":
        return evaluation.success_count
    return evaluation.mean_total_reward


def retrain(recipe: Recipe, path: Path, starts: Path = MODELS) -> None:
    """Train the model of ``recipe`` and write it to ``path``; a model that starts from another
    takes that one's file from the folder ``starts`` if it is there, else the shipped one."""
    learner = importlib.import_module(f"sbrlib.learners.{recipe.learner}")
    extra = {}
    if recipe.starts_from is not None:
        start = starts / RECIPES[recipe.starts_from].file
        extra["net"] = Net.from_checkpoint(start if start.is_file()
                                           else MODELS / RECIPES[recipe.starts_from].file)
    torch.set_num_threads(1)
    policy, log = learner.train(recipe.trained_on.make, recipe.config, **extra, progress=True)
    print(f"{recipe.name}: {log.summary()}")
    if isinstance(policy, TablePolicy):
        policy.save(path, env_kwargs=dict(recipe.trained_on.kwargs), episodes=log.episodes,
                    seed=recipe.config.seed, lr=recipe.config.lr, gamma=recipe.config.gamma)
    else:
        policy.save(path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Retrain the shipped models and check them.")
    parser.add_argument("names", nargs="*", default=list(RECIPES),
                        help=f"models to retrain (default all: {', '.join(RECIPES)})")
    parser.add_argument("--out", type=Path, default=None,
                        help="write the retrained files here instead of sbrlib/models/")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.names) - set(RECIPES))
    if unknown:
        parser.error(f"unknown models {unknown}; known: {sorted(RECIPES)}")
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for name in args.names:
            recipe = RECIPES[name]
            path = MODELS / recipe.file
            shipped = score(recipe, recipe.load(path)) if path.is_file() else None
            fresh = Path(scratch) / recipe.file
            print(f"== retraining {name}")
            retrain(recipe, fresh, starts=Path(scratch))
            retrained = score(recipe, recipe.load(fresh))
            target = (args.out or MODELS) / recipe.file
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(fresh, target)
            rows.append((recipe, shipped, retrained))
    print("\nmodel                shipped   retrained  promised   what")
    ok = True
    for recipe, shipped, retrained in rows:
        passed = retrained >= recipe.minimum
        ok &= passed
        before = "-" if shipped is None else f"{shipped:g}/{recipe.best:g}"
        print(f"{recipe.name:<18} {before:>11} {retrained:>7g}/{recipe.best:<5g} "
              f">= {recipe.minimum:<5g} {recipe.what}: "
              f"{'within tolerance' if passed else 'BELOW'}")
    print("Retrained files differ from the shipped ones bit for bit on another processor; "
          "what is promised is the figure above." if ok else
          "A retrained model is below its promised figure.")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
