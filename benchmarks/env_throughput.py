"""Headless environment throughput: steps/s of sbrlib/SelfBalancingRobot-v0 next to gymnasium's
CartPole-v1, both made with gymnasium.make (same wrappers) and driven by random actions in the
same run. Prints both rates and their ratio (aim: at least 0.5x CartPole-v1).
"""

import time

import gymnasium

import sbrlib  # noqa: F401  (registers the env)

STEPS = 40_000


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
    cartpole = steps_per_second("CartPole-v1")
    robot = steps_per_second("sbrlib/SelfBalancingRobot-v0")
    harder = steps_per_second("sbrlib/SelfBalancingRobot-v0", harder=True)
    print(f"CartPole-v1:                  {cartpole:10,.0f} steps/s")
    print(f"SelfBalancingRobot-v0:        {robot:10,.0f} steps/s  ratio {robot / cartpole:.2f}x")
    print(f"SelfBalancingRobot-v0 harder: {harder:10,.0f} steps/s  ratio {harder / cartpole:.2f}x")


if __name__ == "__main__":
    main()
