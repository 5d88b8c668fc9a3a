"""An outside learner on our robot: stable-baselines3's PPO (benchmark-only dependency,
benchmarks/requirements.txt) on ``sbrlib/SelfBalancingRobot-v0`` with ``observation="features"``
(the course's 4 features) and the action rescaled to [-1, 1] by gymnasium's ``RescaleAction``.
Trains for 299,008 steps (73 rollouts of 8 x 512) per training seed, then counts the balanced
episodes out of the first 50 held-out normal episodes
(``sbrlib.course.maintainer.registry.ROBOT_HELD_OUT[0]``, deterministic actions, scored by
``sbrlib.core.episode.evaluate``; training used other seeds) and prints the steps, the wall and CPU
seconds and the count (aim: at least 45/50 within 300k steps).

    .venv/bin/python benchmarks/sb3_ppo_robot.py [TRAINING SEED ...]   (default: 1 2 3)
"""

import sys
import time

import gymnasium
import torch

from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import ROBOT, ROBOT_HELD_OUT
from sbrlib.worlds.robot import PARAMS

TOTAL_TIMESTEPS = 73 * 8 * 512  # 299,008: whole rollouts of 8 x 512 steps, within 300k
ENV_KWARGS = {"observation": "features"}
N_ENVS = 8
# PPO's hyperparameters (the rest are SB3's defaults: gae_lambda 0.95, clip 0.2, 10 epochs).
HYPERPARAMETERS = dict(
    n_steps=512,  # per env: 8 x 512 = 4096 steps per update
    batch_size=256,
    learning_rate=lambda progress: 3e-4 * progress,  # linear to 0
    gamma=0.99,
    ent_coef=0.0,
    policy_kwargs=dict(net_arch=[64, 64], log_std_init=-1.0),
)


def make_env() -> gymnasium.Env:
    return gymnasium.wrappers.RescaleAction(gymnasium.make(ROBOT, **ENV_KWARGS), -1.0, 1.0)


def main() -> int:
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.env_util import make_vec_env
    except ImportError:
        print("stable-baselines3 is not installed: "
              ".venv/bin/python -m pip install -r benchmarks/requirements.txt")
        return 0
    torch.set_num_threads(1)
    for seed in [int(s) for s in sys.argv[1:]] or [1, 2, 3]:
        start, cpu = time.perf_counter(), time.process_time()
        envs = make_vec_env(make_env, n_envs=N_ENVS, seed=1000 * seed + 100_000)
        model = PPO("MlpPolicy", envs, seed=seed, verbose=0, device="cpu", **HYPERPARAMETERS)
        model.learn(TOTAL_TIMESTEPS)
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu

        def policy(observation, model=model):  # RescaleAction's map from [-1, 1], done here
            return PARAMS.max_motor_speed * model.predict(observation, deterministic=True)[0]

        scores = evaluate(policy, ROBOT, ROBOT_HELD_OUT[0], **ENV_KWARGS)
        print(f"PPO seed {seed}: {model.num_timesteps} steps in {seconds:.0f} s wall ({cpu:.0f} s "
              f"CPU); balanced {scores.success_count}/{scores.episodes} held-out normal episodes "
              f"(mean length {scores.lengths.mean():.0f})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
