"""Headless environment throughput: steps/s of the course's envs next to gymnasium's CartPole-v1,
all made with gymnasium.make (same wrappers) and driven by pre-sampled random actions in the same
run. Each is measured in turn, ROUNDS times, and the best round of each is kept, since this shared
machine's speed drifts by tens of percent within a minute. Prints the rates and their ratios to
CartPole-v1 (aims: at least 1.0x for both robots, 0.5x for the ball chase), then the cost of one
reset of each robot, unseeded (as above, after a fall) and seeded (as an evaluation's episodes
start), harder next to normal (aim: the harder robot's no slower).
"""

import time

import gymnasium

import sbrlib  # noqa: F401  (registers the envs)

STEPS = 20_000
ROUNDS = 5
RESETS = 5_000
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


def microseconds_per_reset(seeded: bool, **kwargs) -> float:
    env = gymnasium.make("sbrlib/SelfBalancingRobot-v0", **kwargs)
    env.reset(seed=0)
    start = time.perf_counter()
    for seed in range(RESETS):
        env.reset(seed=seed) if seeded else env.reset()
    return (time.perf_counter() - start) / RESETS * 1e6


def main() -> None:
    best = dict.fromkeys(RUNS, 0.0)
    for _ in range(ROUNDS):
        for name, (env_id, kwargs) in RUNS.items():
            best[name] = max(best[name], steps_per_second(env_id, **kwargs))
    cartpole = best["CartPole-v1"]
    for name, rate in best.items():
        ratio = "" if name == "CartPole-v1" else f"  ratio {rate / cartpole:.2f}x"
        print(f"{name:<31} {rate:10,.0f} steps/s{ratio}")
    for seeded in (False, True):
        normal, harder = (min(microseconds_per_reset(seeded, harder=harder) for _ in range(ROUNDS))
                          for harder in (False, True))
        print(f"reset, {'seeded' if seeded else 'unseeded':<8}: normal {normal:5.1f} us, harder "
              f"{harder:5.1f} us  ratio {harder / normal:.2f}x")


if __name__ == "__main__":
    main()
