"""sbrlib: the small library behind the course *Learning to Balance*.

Every chapter notebook imports it; it holds the reference implementation of what the chapters
build. Names are imported on first use (``sbrlib.Net`` imports torch, ``sbrlib.GridWorld`` does
not), so the grid-world chapters start without loading torch. Importing sbrlib registers its
gymnasium environments (``gymnasium.make("sbrlib/SelfBalancingRobot-v0")``,
``gymnasium.make("sbrlib/BallChase-v0")``).
"""

from __future__ import annotations

import importlib

#: Where each public name lives; ``from sbrlib import X`` imports that module on first use.
_HOMES = {
    "checks": "sbrlib.checks",
    "CartPole": "sbrlib.homework",
    "Episode": "sbrlib.episode",
    "discounted_returns": "sbrlib.returns",
    "GridWorld": "sbrlib.gridworld",
    "GridEpisode": "sbrlib.gridworld",
    "fire_map": "sbrlib.reward_design",
    "preferred_path": "sbrlib.reward_design",
    "SelfBalancingRobotEnv": "sbrlib.env",
    "SelfBalancingRobotDiscreteEnv": "sbrlib.env",
    "draw_frame": "sbrlib.rendering",
    "gif_bytes": "sbrlib.gif",
    "show_gif": "sbrlib.gif",
    "side_by_side": "sbrlib.gif",
    "RobotEpisode": "sbrlib.evaluation",
    "evaluate": "sbrlib.evaluation",
    "run_episode": "sbrlib.evaluation",
    "MOTOR_COMMANDS": "sbrlib.actions",
    "nearest_action": "sbrlib.actions",
    "SpeedMemory": "sbrlib.sensing",
    "Features": "sbrlib.sensing",
    "Pid": "sbrlib.pid",
    "Net": "sbrlib.networks",
    "NetworkPolicy": "sbrlib.policies",
    "improve_policy": "sbrlib.reinforce",
    "reinforce_step": "sbrlib.reinforce",
    "batch_mean_returns": "sbrlib.reinforce",
    "load_policy": "sbrlib.shipped",
    # Chapter 6: the omni robot chases a ball
    "BallChaseEnv": "sbrlib.ballchase",
    "OmniArena": "sbrlib.omni",
    "body_velocity": "sbrlib.omni",
    "run_env_episode": "sbrlib.episode",
    "TablePolicy": "sbrlib.discretisers",
    "GreedyPolicy": "sbrlib.policies",
    "q_update": "sbrlib.qlearning",
    "steps_to_catch": "sbrlib.steps_to_catch",
    # Chapter 7
    "QNet": "sbrlib.networks",
    "draw_cartpole": "sbrlib.cartpole_drawing",
    "cartpole_frames": "sbrlib.cartpole_drawing",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'sbrlib' has no attribute {name!r}")
    module = importlib.import_module(_HOMES[name])
    value = module if _HOMES[name] == f"sbrlib.{name}" else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))


def _register_envs() -> None:
    from sbrlib.ballchase import register as register_ballchase
    from sbrlib.env import register

    register()
    register_ballchase()


_register_envs()  # gymnasium.make("sbrlib/...") works after import sbrlib
