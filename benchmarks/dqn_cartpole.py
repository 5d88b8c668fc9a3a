"""DQN on CartPole-v1: the course's ``sbrlib.learners.dqn`` next to stable-baselines3's DQN with RL
Zoo's CartPole-v1 hyperparameters (rl-zoo3 2.9.2, hyperparams/dqn.yml), measured side by side in one
run, one training seed after the other (benchmark-only dependency: benchmarks/requirements.txt).

For each training seed it trains, in turn:

- ``sbrlib``: ``sbrlib.learners.dqn.Config()``, the shipped ``cartpole-dqn``'s recipe: at most
  50,000 steps, validating the greedy policy on 10 episodes (seeds 200_000..200_009) every 2,500
  steps, keeping the best network, stopping once the validation mean is 500;
- ``SB3 zoo``: SB3's DQN with the zoo's settings for the zoo's 50,000 steps, its final network;
- ``SB3 zoo + eval``: the same given sbrlib's treatment: an ``EvalCallback`` every 2,500 steps on
  10 episodes (a 10-env validation VecEnv seeded 200_000), keeping the best model and stopping
  once its mean is 500.

Wall times and this process's CPU times (telling on a machine shared with other jobs) include the
validations (and, for SB3, saving and loading the best model). Then each network plays the 100
held-out CartPole-v1 episodes of ``sbrlib.course.maintainer.registry.CARTPOLE_HELD_OUT``, never used
in training or selection (aim: a mean of at least 475 within 50,000 steps, in no more wall time than
SB3).

    .venv/bin/python benchmarks/dqn_cartpole.py [SEED INDEX ...]   (default: 0 1 2)

Seed index k trains sbrlib with seed and init_seed 100_000 + k and SB3 with seed k.
"""

import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from sbrlib.course.maintainer.registry import CARTPOLE_HELD_OUT, RECIPES
from sbrlib.course.maintainer.shipped import score
from sbrlib.learners.dqn import train

RECIPE = RECIPES["cartpole-dqn"]  # its env, Config and the figure it is judged by

#: rl-zoo3 2.9.2 hyperparams/dqn.yml, CartPole-v1 (n_timesteps 5e4, policy MlpPolicy)
ZOO = dict(learning_rate=2.3e-3, batch_size=64, buffer_size=100_000, learning_starts=1000,
           gamma=0.99, target_update_interval=10, train_freq=256, gradient_steps=128,
           exploration_fraction=0.16, exploration_final_eps=0.04,
           policy_kwargs=dict(net_arch=[256, 256]))
ZOO_TIMESTEPS = 50_000


def run_sbrlib(k: int):
    start, cpu = time.perf_counter(), time.process_time()
    config = dataclasses.replace(RECIPE.config, seed=RECIPE.config.seed + k,
                                 init_seed=RECIPE.config.init_seed + k)
    policy, log = train(RECIPE.trained_on.make, config, progress=False)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    return seconds, cpu, log.timesteps, score(RECIPE, policy)


def run_sb3(k: int, with_eval: bool):
    from stable_baselines3 import DQN
    from stable_baselines3.common.callbacks import EvalCallback, StopTrainingOnRewardThreshold
    from stable_baselines3.common.env_util import make_vec_env

    start, cpu = time.perf_counter(), time.process_time()
    env = make_vec_env("CartPole-v1", n_envs=1, seed=k)
    model = DQN("MlpPolicy", env, seed=k, device="cpu", verbose=0, **ZOO)
    with tempfile.TemporaryDirectory() as folder:
        callback = None
        if with_eval:
            validation = make_vec_env("CartPole-v1", n_envs=RECIPE.config.eval_episodes,
                                      seed=RECIPE.config.validation_seed)
            callback = EvalCallback(
                validation, n_eval_episodes=RECIPE.config.eval_episodes,
                eval_freq=RECIPE.config.eval_frequency, deterministic=True,
                best_model_save_path=folder, verbose=0,
                callback_on_new_best=StopTrainingOnRewardThreshold(500.0, verbose=0))
        model.learn(ZOO_TIMESTEPS, callback=callback)
        steps = model.num_timesteps
        if with_eval and (Path(folder) / "best_model.zip").is_file():
            model = DQN.load(Path(folder) / "best_model.zip", device="cpu")
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu

    def policy(observation):
        return int(model.predict(observation, deterministic=True)[0])

    return seconds, cpu, steps, score(RECIPE, policy)


def main() -> int:
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        print("stable-baselines3 is not installed, so there is no peer to measure against: "
              ".venv/bin/python -m pip install -r benchmarks/requirements.txt")
        return 0
    torch.set_num_threads(1)
    torch.optim.Adam(torch.nn.Linear(1, 1).parameters())  # torch's one-off start-up, untimed
    indices = [int(s) for s in sys.argv[1:]] or [0, 1, 2]
    rows = []
    for k in indices:
        for name, run, extra in (("sbrlib", run_sbrlib, {}),
                                 ("SB3 zoo", run_sb3, {"with_eval": False}),
                                 ("SB3 zoo + eval", run_sb3, {"with_eval": True})):
            seconds, cpu, steps, mean = run(k, **extra)
            rows.append((name, k, seconds, cpu, steps, mean))
            print(f"seed index {k} {name:>15}: {seconds:6.1f} s wall ({cpu:6.1f} s CPU), "
                  f"{steps:6d} steps, test mean {mean:6.1f} over "
                  f"{len(CARTPOLE_HELD_OUT)} held-out episodes", flush=True)
    for k in indices:
        ours = next(r for r in rows if r[0] == "sbrlib" and r[1] == k)
        for name in ("SB3 zoo", "SB3 zoo + eval"):
            theirs = next(r for r in rows if r[0] == name and r[1] == k)
            print(f"seed index {k}: sbrlib / {name:<14} wall {ours[2] / theirs[2]:.2f}, "
                  f"CPU {ours[3] / theirs[3]:.2f}")
    names = ("sbrlib", "SB3 zoo", "SB3 zoo + eval")
    wall = {name: np.mean([r[2] for r in rows if r[0] == name]) for name in names}
    cpu = {name: np.mean([r[3] for r in rows if r[0] == name]) for name in names}
    print(f"sbrlib test means: {[round(r[5], 1) for r in rows if r[0] == 'sbrlib']} (aim >= 475 "
          f"each), steps {[r[4] for r in rows if r[0] == 'sbrlib']} (aim <= 50,000)")
    for name in names[1:]:
        print(f"mean over seeds, sbrlib / {name}: wall {wall['sbrlib'] / wall[name]:.2f}, "
              f"CPU {cpu['sbrlib'] / cpu[name]:.2f} (aim <= 1)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
