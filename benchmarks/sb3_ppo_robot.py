"""An outside learner on our robot: stable-baselines3's PPO (benchmark-only dependency,
benchmarks/requirements.txt) on ``sbrlib/SelfBalancingRobot-v0`` with ``observation="features"``
(the course's 4 features) and the action rescaled to [-1, 1] by gymnasium's ``RescaleAction``.
Trains for 299,008 steps (73 rollouts of 8 x 512) per training seed, then counts the balanced
episodes out of the first 50 held-out normal episodes (``sbrlib.course.shipped.HELD_OUT_SEEDS[0]``
on, deterministic actions; training used other seeds) and prints the steps, the wall and CPU seconds
and the count (aim: at least 45/50 within 300k steps).

    .venv/bin/python benchmarks/sb3_ppo_robot.py [TRAINING SEED ...]   (default: 1 2 3)
"""

import sys
import time

import gymnasium
import numpy as np
import torch

import sbrlib  # noqa: F401  (registers the env)
from sbrlib.core.episode import run_env_episode
from sbrlib.course.shipped import HELD_OUT_EPISODES, HELD_OUT_SEEDS
from sbrlib.envs.robot import ENV_ID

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
    return gymnasium.wrappers.RescaleAction(gymnasium.make(ENV_ID, **ENV_KWARGS), -1.0, 1.0)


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

        def policy(observation, model=model):
            return model.predict(observation, deterministic=True)[0]

        env = make_env()
        episodes = [run_env_episode(policy, env, HELD_OUT_SEEDS[0] + i)
                    for i in range(HELD_OUT_EPISODES)]
        balanced = sum(not e.terminated for e in episodes)
        print(f"PPO seed {seed}: {model.num_timesteps} steps in {seconds:.0f} s wall ({cpu:.0f} s "
              f"CPU); balanced {balanced}/{HELD_OUT_EPISODES} held-out normal episodes (mean "
              f"length {np.mean([e.steps for e in episodes]):.0f})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
