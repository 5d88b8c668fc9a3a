"""sbrlib: the small library behind the course *Learning to Balance*.

Every chapter notebook imports it; it holds the reference implementation of what the chapters build.
"""

from sbrlib.actions import MOTOR_COMMANDS, nearest_action
from sbrlib.env import SelfBalancingRobotEnv
from sbrlib.env import register as _register_env
from sbrlib.evaluation import Episode, evaluate, run_episode
from sbrlib.gridworld import GridWorld, Trajectory
from sbrlib.networks import Net
from sbrlib.pid import Pid, SpeedMemory
from sbrlib.policies import NetworkPolicy, load_policy
from sbrlib.reinforce import Rollout, batch_mean_returns, improve_policy
from sbrlib.rendering import draw_frame, gif_bytes, show_gif, side_by_side
from sbrlib.returns import discounted_returns
from sbrlib.reward_design import fire_map, preferred_path
from sbrlib.robot import CartPole

__all__ = [
    "CartPole", "SelfBalancingRobotEnv", "draw_frame", "gif_bytes", "show_gif", "side_by_side",
    "Episode", "evaluate", "run_episode", "Pid", "SpeedMemory",
    "GridWorld", "Trajectory", "discounted_returns", "fire_map", "preferred_path",
    "MOTOR_COMMANDS", "nearest_action", "Net", "NetworkPolicy", "load_policy",
    "improve_policy", "Rollout", "batch_mean_returns"]

_register_env()  # gymnasium.make("sbrlib/SelfBalancingRobot-v0") works after import sbrlib
