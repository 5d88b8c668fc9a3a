"""The registry: every recipe's file becomes a policy of its env's sizes, and no recipe is scored
on a seed the course trains, validates or imitates on."""

from __future__ import annotations

import pytest

from sbrlib.core import seeds
from sbrlib.course.maintainer.registry import RECIPES, RegisteredEnv
from sbrlib.learners import dqn, imitation, qlearning, reinforce, steps_to_catch


def _ranges_used(config) -> list[range]:
    """The seed ranges a recipe's learner plays its training and selection episodes from."""
    if isinstance(config, imitation.Config):
        return [seeds.IMITATION]
    return [seeds.TRAINING] + ([seeds.VALIDATION] if isinstance(config, dqn.Config) else [])


def test_no_recipe_is_scored_on_a_seed_of_its_env_the_course_trains_or_selects_on():
    ordered = sorted((seeds.TRAINING, seeds.VALIDATION, seeds.IMITATION, seeds.TUNING,
                      seeds.GRADING), key=lambda r: r.start)
    assert all(a.stop <= b.start for a, b in zip(ordered, ordered[1:], strict=False))  # apart
    for name, recipe in RECIPES.items():
        assert not any(seed in seeds.TUNING for seed in recipe.held_out), name
        env = recipe.scored_on.env_id
        for other in RECIPES.values():  # any recipe that plays the same env (its id)
            if other.trained_on.env_id.replace("Discrete", "") != env.replace("Discrete", ""):
                continue
            for used in _ranges_used(other.config):
                clash = [seed for seed in recipe.held_out if seed in used]
                assert clash == [], f"{name} is scored on seeds {other.name} uses: {clash[:3]}"


@pytest.mark.parametrize("name", sorted(RECIPES))
def test_every_recipe_draws_its_seeds_from_their_home(name):
    config = RECIPES[name].config
    if isinstance(config, imitation.Config):  # the expert's episodes, then every DAgger round's
        last = config.seed + 1000 * config.dagger_iterations + max(config.expert_episodes,
                                                                    config.dagger_episodes)
        assert config.seed in seeds.IMITATION and last in seeds.IMITATION
        return
    episodes = {reinforce.Config: "max_episodes", qlearning.Config: "episodes"}
    budget = getattr(config, episodes[type(config)]) if type(config) in episodes else 0
    assert config.seed in seeds.TRAINING and config.seed + budget in seeds.TRAINING
    if isinstance(config, dqn.Config):
        assert config.validation_seed + config.eval_episodes in seeds.VALIDATION


def test_the_steps_to_catch_data_comes_from_the_validation_seeds():
    assert steps_to_catch.SEED in seeds.VALIDATION
    assert steps_to_catch.SEED + steps_to_catch.ROWS in seeds.VALIDATION


def test_an_env_knows_the_sizes_a_network_for_it_maps():
    assert RegisteredEnv("CartPole-v1").sizes() == (4, 2)
    assert RECIPES["ballchase-network"].trained_on.sizes() == (4, 27)
    assert RECIPES["robot-dqn"].trained_on.sizes() == (4, 23)


def test_a_registered_env_is_made_with_overrides_over_its_kwargs():
    from sbrlib.course.maintainer.registry import HARDER_FEATURES

    env = HARDER_FEATURES.make(max_episode_steps=3)
    observation, _ = env.reset(seed=0)
    assert observation.shape == (4,)  # still the features, still the harder robot's
    assert env.unwrapped.harder
    truncated = [env.step(11)[3] for _ in range(3)]
    assert truncated == [False, False, True]
