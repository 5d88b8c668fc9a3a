"""The course's gymnasium environments: their ids, how long their episodes last, and their
registration, which ``import sbrlib`` does once. Each env is registered by the text of its entry
point, so registering loads neither the env nor its simulator (this module imports gymnasium
alone); gymnasium's time limit (``max_episode_steps``) ends its episodes.
"""

from __future__ import annotations

import gymnasium

ROBOT_STEPS = 800  # control steps of a robot episode: 16 s at 50 Hz
OMNI_STEPS = 1000  # control steps of a ball chase: 100 s at 10 Hz (the report's cap)

ROBOT_ID = "sbrlib/SelfBalancingRobot-v0"
DISCRETE_ROBOT_ID = "sbrlib/SelfBalancingRobotDiscrete-v0"
BALL_CHASE_ID = "sbrlib/BallChase-v0"

#: id -> (entry point, episode steps)
ENVS = {ROBOT_ID: ("sbrlib.envs.robot:SelfBalancingRobotEnv", ROBOT_STEPS),
        DISCRETE_ROBOT_ID: ("sbrlib.envs.robot:SelfBalancingRobotDiscreteEnv", ROBOT_STEPS),
        BALL_CHASE_ID: ("sbrlib.envs.omni:BallChaseEnv", OMNI_STEPS)}


def register() -> None:
    """Register every env of :data:`ENVS` with gymnasium that is not registered yet."""
    for env_id, (entry_point, steps) in ENVS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, max_episode_steps=steps)
