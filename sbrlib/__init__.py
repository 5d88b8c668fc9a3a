"""sbrlib: the small library behind the course *Learning to Balance*.

Every chapter notebook imports it; it holds the reference implementation of what the chapters
build, in one subpackage per layer, each importing only those before it: ``core``, ``worlds``
(the physics), ``drawing``, ``envs``, ``policies``, ``learners``, ``course``. The names below are
the ones the chapters meet, the homework's among them (``CartPole``, ``Pid``, ``Net``,
``SpeedMemory``, ``nearest_action``, ``improve_policy``, ``load_policy``, ``checks``). Names are
imported on first use (``sbrlib.Net`` imports torch, ``sbrlib.GridWorld`` does
not), so the grid-world chapters start without loading torch. Importing sbrlib registers its
gymnasium environments (``gymnasium.make("sbrlib/SelfBalancingRobot-v0")``,
``gymnasium.make("sbrlib/BallChase-v0")``; :mod:`sbrlib.registration`), which loads gymnasium and
nothing of the layers: importing a layer loads none above it.
"""

from __future__ import annotations

import importlib

#: Where each public name lives; ``from sbrlib import X`` imports that module on first use.
_HOMES = {
    "checks": "sbrlib.course.student.checks",
    "CartPole": "sbrlib.envs.homework",  # the homework's name for HomeworkRobot
    "HomeworkRobot": "sbrlib.envs.homework",
    "Episode": "sbrlib.core.episode",
    "discounted_returns": "sbrlib.core.returns",
    "GridWorld": "sbrlib.worlds.gridworld",
    "GridEpisode": "sbrlib.worlds.gridworld",
    "fire_map": "sbrlib.worlds.reward_design",
    "preferred_path": "sbrlib.worlds.reward_design",
    "SelfBalancingRobotEnv": "sbrlib.envs.robot",
    "SelfBalancingRobotDiscreteEnv": "sbrlib.envs.robot",
    "draw_robot": "sbrlib.drawing.robot",
    "gif_bytes": "sbrlib.drawing.gif",
    "show_gif": "sbrlib.drawing.gif",
    "side_by_side": "sbrlib.drawing.gif",
    "RobotEpisode": "sbrlib.envs.robot_episode",
    "evaluate": "sbrlib.core.episode",
    "Evaluation": "sbrlib.core.episode",
    "run_episode": "sbrlib.envs.robot_episode",
    "steadiness": "sbrlib.envs.robot_episode",
    "MOTOR_COMMANDS": "sbrlib.envs.actions",
    "nearest_action": "sbrlib.envs.actions",
    "SpeedMemory": "sbrlib.envs.sensing",
    "Features": "sbrlib.envs.sensing",
    "Pid": "sbrlib.policies.pid",
    "Net": "sbrlib.policies.networks",
    "NetworkPolicy": "sbrlib.policies.network_policies",
    "improve_policy": "sbrlib.learners.reinforce",
    "reinforce_step": "sbrlib.learners.reinforce",
    "batch_mean_returns": "sbrlib.learners.reinforce",
    "load_policy": "sbrlib.course.student.models",
    # Chapter 6: the omni robot chases a ball
    "BallChaseEnv": "sbrlib.envs.omni",
    "OmniArena": "sbrlib.worlds.omni",
    "body_velocity": "sbrlib.worlds.omni",
    "run_env_episode": "sbrlib.core.episode",
    "TablePolicy": "sbrlib.policies.tables",
    "GreedyPolicy": "sbrlib.policies.network_policies",
    "q_update": "sbrlib.learners.qlearning",
    "steps_to_catch": "sbrlib.learners.steps_to_catch",
    # Chapter 7
    "QNet": "sbrlib.policies.networks",
    "draw_cartpole_v1": "sbrlib.drawing.cartpole_v1",
    "cartpole_v1_frames": "sbrlib.drawing.cartpole_v1",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'sbrlib' has no attribute {name!r}")
    module = importlib.import_module(_HOMES[name])
    value = module if _HOMES[name].rsplit(".", 1)[1] == name else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))


from sbrlib.registration import register as _register_envs  # noqa: E402 - loads gymnasium alone

_register_envs()  # gymnasium.make("sbrlib/...") works after import sbrlib
