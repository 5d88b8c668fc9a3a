"""Headless environment throughput: steps/s of sbrlib/SelfBalancingRobot-v0 next to gymnasium's
CartPole-v1, both made with gymnasium.make (same wrappers) and driven by random actions in the
same run. The three are measured in turn, ROUNDS times, and the best round of each is kept, since
this shared machine's speed drifts by tens of percent within a minute. Prints the rates and their
ratio (aim: at least 0.8x CartPole-v1, for both robots).
"""

import time

import gymnasium

import sbrlib  # noqa: F401  (registers the env)

STEPS = 20_000
ROUNDS = 5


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
    runs = {"cartpole": ("CartPole-v1", {}), "robot": ("sbrlib/SelfBalancingRobot-v0", {}),
            "harder": ("sbrlib/SelfBalancingRobot-v0", {"harder": True})}
    best = dict.fromkeys(runs, 0.0)
    for _ in range(ROUNDS):
        for name, (env_id, kwargs) in runs.items():
            best[name] = max(best[name], steps_per_second(env_id, **kwargs))
    cartpole, robot, harder = best["cartpole"], best["robot"], best["harder"]
    print(f"CartPole-v1:                  {cartpole:10,.0f} steps/s")
    print(f"SelfBalancingRobot-v0:        {robot:10,.0f} steps/s  ratio {robot / cartpole:.2f}x")
    print(f"SelfBalancingRobot-v0 harder: {harder:10,.0f} steps/s  ratio {harder / cartpole:.2f}x")


if __name__ == "__main__":
    main()
