"""The envs' registration: ``import sbrlib`` registers every env with its time limit, and loads
gymnasium alone, so that importing a layer of sbrlib loads none above it."""

from __future__ import annotations

import json
import subprocess
import sys

import gymnasium
import pytest

import sbrlib  # noqa: F401  (registers the envs)
from sbrlib.registration import ENVS
from sbrlib.worlds.omni import PARAMS as OMNI
from sbrlib.worlds.robot import PARAMS as ROBOT

LAYERS = ["core", "worlds", "drawing", "envs", "policies", "learners", "course"]


def test_every_env_is_registered_with_its_world_s_episode_length():
    assert {env_id: gymnasium.spec(env_id).max_episode_steps for env_id in ENVS} == {
        "sbrlib/SelfBalancingRobot-v0": ROBOT.episode_steps,
        "sbrlib/SelfBalancingRobotDiscrete-v0": ROBOT.episode_steps,
        "sbrlib/BallChase-v0": OMNI.episode_steps}
    for env_id, (_, steps) in ENVS.items():
        assert gymnasium.make(env_id).spec.max_episode_steps == steps


def _loaded_by(layer: str) -> list[str]:
    """The modules of sbrlib and the heavy libraries that importing every module of a layer
    loads, in a fresh interpreter."""
    code = (f"import importlib, json, pkgutil, sys, sbrlib.{layer} as layer\n"
            "for m in pkgutil.walk_packages(layer.__path__, layer.__name__ + '.'):\n"
            "    importlib.import_module(m.name)\n"
            "print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('sbrlib', 'pymunk', 'PIL', 'torch', 'matplotlib'))))")
    return json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                     check=True).stdout)


@pytest.mark.parametrize("layer", LAYERS[:-1])
def test_importing_a_layer_loads_none_above_it(layer):
    above = {f"sbrlib.{name}" for name in LAYERS[LAYERS.index(layer) + 1:]}
    loaded = _loaded_by(layer)
    assert [m for m in loaded if ".".join(m.split(".")[:2]) in above] == []
    if layer == "core":  # and the lowest layer none of the simulators' libraries
        assert [m for m in loaded if not m.startswith("sbrlib")] == []
