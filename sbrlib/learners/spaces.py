"""What a learner needs of the envs it trains on and of the network it is given, checked before
it trains: ``Discrete`` actions, a flat ``Box`` observation for a network, and a network whose
sizes are the env's.
"""

from __future__ import annotations

import gymnasium
from gymnasium import spaces


def checked_env(env: gymnasium.Env, learner: str, flat_observation: bool = True) -> gymnasium.Env:
    """``env``, checked for Discrete actions and (if ``flat_observation``) a flat Box
    observation, which a network reads.

    Raises:
        ValueError: an env ``learner`` cannot learn (its spaces are named).
    """
    name = env.spec.id if env.spec is not None else type(env).__name__
    if not isinstance(env.action_space, spaces.Discrete):
        raise ValueError(f"{learner} needs Discrete actions; {name} has {env.action_space}")
    if flat_observation and not (isinstance(env.observation_space, spaces.Box)
                                 and len(env.observation_space.shape) == 1):
        raise ValueError(f"{learner} needs a flat Box observation; {name} has "
                         f"{env.observation_space}")
    return env


def check_network(net, env: gymnasium.Env) -> None:
    """Refuse a network whose inputs are not the env's observation or whose outputs are not one
    per action (``net.in_size``, ``net.out_size``).

    Raises:
        ValueError: the sizes that differ, named.
    """
    inputs, actions = env.observation_space.shape[0], int(env.action_space.n)
    if (net.in_size, net.out_size) != (inputs, actions):
        raise ValueError(f"the network maps {net.in_size} inputs to {net.out_size} outputs; this "
                         f"env needs {inputs} inputs (its observation) and {actions} outputs "
                         "(one per action)")
