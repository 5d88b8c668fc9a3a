"""sbrlib's envs as RL Zoo sees them: every (algo, env) entry of ``hyperparams/ppo.yml`` and
``hyperparams/dqn.yml`` trained by RL Zoo's own command line (rl_zoo3 2.9.2, a benchmark-only
dependency, with stable-baselines3), exactly as an SB3 user would run it:

    python -m rl_zoo3.train --algo ALGO --env ENV --gym-packages sbrlib \\
        --conf-file hyperparams/ALGO.yml --seed S -f LOGS --eval-freq -1

(one process at a time, one torch thread, ``--vec-env dummy``), then the model RL Zoo saved is
loaded and plays 50 held-out episodes with deterministic actions, scored by
``sbrlib.core.episode.evaluate``: the robot's first 50 held-out normal episodes
(``sbrlib.course.maintainer.registry.ROBOT_HELD_OUT[0]``), the ball chase's seeds 900_000 to 900_049
(RL Zoo's training envs start from seeds S, S + 1, ... and go on from there). The policy sees what
the trained model saw: the env is rebuilt with the entry's ``env_kwargs`` and its ``env_wrapper``
(through RL Zoo's own ``get_wrapper_class``), and the observation goes through the saved
``VecNormalize`` statistics if the entry uses ``normalize``.

Prints one row per (algo, env, training seed): the steps trained, the wall and CPU seconds of the
training process and the episodes balanced or caught of 50 (aim: at least 45/50 for every entry,
each trained within 10 minutes of one core).

    .venv/bin/python benchmarks/rl_zoo.py [--seeds S ...] [PAIR ...]   (default: seeds 1 2, all)

A PAIR is an algo (``ppo``), an env id (``sbrlib/BallChase-v0`` or ``BallChase-v0``) or both
(``dqn:BallChase-v0``). ``--conf-dir DIR`` reads ``DIR/ppo.yml`` and ``DIR/dqn.yml`` instead of
``hyperparams/``; ``--log-folder DIR`` keeps RL Zoo's logs and models there (default: a temporary
folder, deleted at the end).
"""

import argparse
import importlib.util
import os
import resource
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import gymnasium

import sbrlib  # noqa: F401  (registers the envs)
from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.registry import BALLCHASE, ROBOT_HELD_OUT

ROOT = Path(__file__).resolve().parent.parent
ALGOS = ("ppo", "dqn")
#: 50 held-out seeds per env id: never a training seed of RL Zoo's (those are the few from --seed).
BALLCHASE_HELD_OUT = range(900_000, 900_050)
HELD_OUT = {BALLCHASE: BALLCHASE_HELD_OUT}
WHAT = {BALLCHASE: "caught"}


def pairs(conf_dir: Path) -> list[tuple[str, str]]:
    """Every (algo, env id) entry of the yaml files, in their order."""
    import yaml

    found = []
    for algo in ALGOS:
        path = conf_dir / f"{algo}.yml"
        if path.exists():
            found += [(algo, env_id) for env_id in yaml.safe_load(path.read_text())]
    return found


def selected(pair: tuple[str, str], wanted: list[str]) -> bool:
    algo, env_id = pair
    short = env_id.split("/", 1)[-1]
    names = {algo, env_id, short, f"{algo}:{env_id}", f"{algo}:{short}"}
    return not wanted or any(w in names for w in wanted)


def train(algo: str, env_id: str, conf: Path, seed: int, logs: Path) -> tuple[Path, float, float]:
    """Run RL Zoo's training; (the run's folder, wall seconds, CPU seconds of the process)."""
    from huggingface_sb3 import EnvironmentName

    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", env_id,
               "--gym-packages", "sbrlib", "--conf-file", str(conf), "--seed", str(seed),
               "-f", str(logs), "--eval-freq", "-1", "--num-threads", "1", "--vec-env", "dummy"]
    name = EnvironmentName(env_id)
    before = set((logs / algo).glob(f"{name}_*"))
    log_file = logs / f"{algo}-{name}-seed{seed}.log"
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    with open(log_file, "w") as out:
        done = subprocess.run(command, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT,
                              env={**os.environ, "OMP_NUM_THREADS": "1"})
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_seconds = (after.ru_utime - cpu.ru_utime) + (after.ru_stime - cpu.ru_stime)
    runs = sorted(set((logs / algo).glob(f"{name}_*")) - before)
    if done.returncode != 0 or len(runs) != 1:
        raise RuntimeError(f"rl_zoo3.train failed (exit {done.returncode}); see {log_file}")
    return runs[0], seconds, cpu_seconds


def score(algo: str, env_id: str, entry: dict, run: Path):
    """Load the model RL Zoo saved in ``run`` and play the held-out episodes: (steps trained,
    :class:`~sbrlib.core.episode.Evaluation`)."""
    from rl_zoo3.utils import ALGOS as ZOO_ALGOS
    from rl_zoo3.utils import get_wrapper_class
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    # gymnasium's RescaleAction builds its float32 Box from float64 bounds and warns about it
    warnings.filterwarnings("ignore", message=".*precision lowered by casting to float32")
    if entry.get("frame_stack"):
        raise NotImplementedError("frame_stack: the policy would need the stacked history")
    env_kwargs = dict(entry.get("env_kwargs") or {})
    wrap = get_wrapper_class(dict(entry)) or (lambda env: env)
    name = run.name.rsplit("_", 1)[0]
    model = ZOO_ALGOS[algo].load(run / f"{name}.zip", device="cpu")
    normalize = None
    statistics = run / name / "vecnormalize.pkl"
    if statistics.exists():  # the observation as the model saw it: frozen running statistics
        normalize = VecNormalize.load(
            str(statistics), DummyVecEnv([lambda: wrap(gymnasium.make(env_id, **env_kwargs))]))
        normalize.training = False

    def policy(observation):
        if normalize is not None:
            observation = normalize.normalize_obs(observation)
        return model.predict(observation, deterministic=True)[0]

    # the entry's wrappers around the env, under an id of their own, so that evaluate plays
    # each held-out seed from env.reset(seed=seed) of the wrapped env
    eval_id = f"rl_zoo_eval/{algo}_{name}-v0"
    if eval_id in gymnasium.registry:
        del gymnasium.registry[eval_id]
    gymnasium.register(eval_id, entry_point=lambda **kwargs: wrap(gymnasium.make(env_id, **kwargs)))
    seeds = HELD_OUT.get(env_id, ROBOT_HELD_OUT[0])
    return model.num_timesteps, evaluate(policy, eval_id, seeds, **env_kwargs)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("pairs", nargs="*", metavar="PAIR")
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--conf-dir", type=Path, default=ROOT / "hyperparams")
    parser.add_argument("--log-folder", type=Path, default=None)
    args = parser.parse_args()
    if importlib.util.find_spec("rl_zoo3") is None:
        print("rl_zoo3 is not installed: .venv/bin/python -m pip install -r "
              "benchmarks/requirements.txt")
        return 0
    import yaml

    conf_dir = args.conf_dir.resolve()
    chosen = [pair for pair in pairs(conf_dir) if selected(pair, args.pairs)]
    if not chosen:
        print(f"no (algo, env) entry of {conf_dir} matches {args.pairs}")
        return 1
    temporary = None
    if args.log_folder is None:
        temporary = tempfile.TemporaryDirectory(prefix="rl_zoo_")
        logs = Path(temporary.name)
    else:
        logs = args.log_folder.resolve()
        logs.mkdir(parents=True, exist_ok=True)
    print(f"{'algo':4}  {'env':36} {'seed':>4} {'steps':>8} {'wall s':>7} {'CPU s':>7}  held-out")
    try:
        for algo, env_id in chosen:
            conf = conf_dir / f"{algo}.yml"
            entry = yaml.safe_load(conf.read_text())[env_id]
            for seed in args.seeds:
                run, seconds, cpu = train(algo, env_id, conf, seed, logs)
                steps, scores = score(algo, env_id, entry, run)
                what = WHAT.get(env_id, "balanced")
                print(f"{algo:4}  {env_id:36} {seed:>4} {steps:>8} {seconds:>7.0f} {cpu:>7.0f}  "
                      f"{what} {scores.success_count}/{scores.episodes} (mean length "
                      f"{scores.lengths.mean():.0f})", flush=True)
    finally:
        if temporary is not None:
            temporary.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
