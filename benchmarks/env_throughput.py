"""Headless environment throughput: steps/s of the course's envs next to gymnasium's CartPole-v1,
all made with gymnasium.make (same wrappers) and driven by pre-sampled random actions in the same
run. Each is measured in turn, ROUNDS times, and the best round of each is kept, since this shared
machine's speed drifts by tens of percent within a minute. Prints the rates and their ratios to
CartPole-v1 (aims: at least 0.8x for both robots, 0.5x for the ball chase).
"""

import time

import gymnasium

import sbrlib  # noqa: F401  (registers the envs)

STEPS = 20_000
ROUNDS = 5
RUNS = {"CartPole-v1": ("CartPole-v1", {}),
        "SelfBalancingRobot-v0": ("sbrlib/SelfBalancingRobot-v0", {}),
        "SelfBalancingRobot-v0 harder": ("sbrlib/SelfBalancingRobot-v0", {"harder": True}),
        "BallChase-v0 fixed ball": ("sbrlib/BallChase-v0", {}),
        "BallChase-v0 moving ball": ("sbrlib/BallChase-v0", {"moving_ball": True}),
        "BallChase-v0 moving, relative": ("sbrlib/BallChase-v0",
                                          {"moving_ball": True, "observation": "relative"})}


def steps_per_second(env_id: str, **kwargs) -> float:
    env = gymnasium.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(STEPS)]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return STEPS / (time.perf_counter() - start)


def main() -> None:
    best = dict.fromkeys(RUNS, 0.0)
    for _ in range(ROUNDS):
        for name, (env_id, kwargs) in RUNS.items():
            best[name] = max(best[name], steps_per_second(env_id, **kwargs))
    cartpole = best["CartPole-v1"]
    for name, rate in best.items():
        ratio = "" if name == "CartPole-v1" else f"  ratio {rate / cartpole:.2f}x"
        print(f"{name:<31} {rate:10,.0f} steps/s{ratio}")


if __name__ == "__main__":
    main()
