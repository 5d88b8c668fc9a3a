"""Exercise checkers: each prints a short success line or raises AssertionError with a hint."""

from __future__ import annotations

import numpy as np

from sbrlib.gridworld import GridWorld
from sbrlib.returns import discounted_returns
from sbrlib.reward_design import fire_map, preferred_path


def _close(actual, expected, tol: float = 1e-6) -> bool:
    actual = np.asarray(actual, dtype=float)
    return actual.shape == np.shape(expected) and np.allclose(actual, expected, atol=tol)


# --- Chapter 1: discounted rewards -----------------------------------------------------------
def check_run_rewards(run_rewards) -> None:
    """Check ``run_rewards(states, maze)`` on the homework run and on a second, unseen run."""
    maze = GridWorld.homework_maze()
    for actions in ([1, 1, 2, 3, 3, 2, 3, 2, 2, 1], [2, 1, 2, 2, 3, 4, 1, 2, 1, 2]):
        run = maze.rollout(actions)
        got = run_rewards(run.states, maze)
        assert got is not None, "run_rewards returned None: did you forget `return`?"
        assert len(got) == len(run.states) - 1, (
            f"there is one reward per step: {len(run.states)} states give "
            f"{len(run.states) - 1} rewards, you returned {len(got)}")
        assert _close(got, run.rewards), (
            f"for states {run.states} expected rewards {run.rewards}, got {list(got)}. "
            "Hint: r_t is paid for the step from s_t to s_(t+1): -1, or 0 when s_(t+1) "
            "is the goal.")
    print("✓ run_rewards: one reward per step, 0 only for the step that reaches the goal.")


def check_run_returns(run_returns) -> None:
    """Check ``run_returns(rewards, gamma)`` against sbrlib.discounted_returns."""
    cases = [([-1.0] * 9 + [0.0], 0.9), ([1.0, 2.0, 3.0], 0.5), ([-1.0, 0.0, 5.0, -2.0], 1.0),
             ([4.0, -1.0], 0.0)]
    for rewards, gamma in cases:
        got = run_returns(rewards, gamma)
        assert got is not None, "run_returns returned None: did you forget `return`?"
        expected = discounted_returns(rewards, gamma)
        assert _close(got, expected), (
            f"rewards {rewards} with gamma = {gamma}: expected {np.round(expected, 4).tolist()}, "
            f"got {np.round(np.asarray(got, dtype=float), 4).tolist()}. "
            "Hint: work backwards, g_(T-1) = r_(T-1) and g_t = r_t + gamma * g_(t+1).")
    print("✓ run_returns agrees with sbrlib.discounted_returns on 4 episodes.")


# --- Chapter 2: reward design ----------------------------------------------------------------
REWARD_KEYS = ("step_reward", "fire_reward", "goal_reward")
_DESIGN_GAMMAS, _DESIGN_SLIPS = (0.9, 0.95, 0.99), (0.0, 0.2)


def check_fire_free_rewards(my_rewards) -> None:
    """Check ``my_rewards()``, a dict of step/fire/goal rewards for the fire map.

    For every gamma in 0.9, 0.95, 0.99 and slip 0 or 0.2 the greedy robot must reach the goal
    without planning a path through fire; the hint names the path the rewards produce.
    """
    rewards = my_rewards()
    assert rewards is not None, "my_rewards returned None: did you forget `return`?"
    assert isinstance(rewards, dict), (
        f"my_rewards should return a dict like {{'step_reward': -1, ...}}, "
        f"got {type(rewards).__name__}")
    unknown = sorted(set(rewards) - set(REWARD_KEYS))
    assert not unknown, f"unknown keys {unknown}: the rewards are {', '.join(REWARD_KEYS)}"
    paths = {slip: set() for slip in _DESIGN_SLIPS}
    for gamma in _DESIGN_GAMMAS:
        for slip in _DESIGN_SLIPS:
            try:
                world = fire_map(**rewards, slip=slip)
            except ValueError as error:
                raise AssertionError(f"GridWorld rejects these rewards: {error}") from None
            _, policy = world.value_iteration(gamma)
            path = preferred_path(world, policy)
            where = f"with gamma = {gamma} and slip = {slip}"
            if path is None:
                forever = world.step_reward / (1 - gamma)
                hint = ("make every step cost something (step_reward < 0)"
                        if world.step_reward >= 0 else
                        f"raise goal_reward well above {forever:.3g}: finishing must beat that")
                raise AssertionError(
                    f"{where} the robot never reaches the goal: it avoids the fire by never "
                    f"finishing. That is reward hacking: wandering forever earns "
                    f"step_reward / (1 - gamma) = {forever:.3g}, which finishing does not beat. "
                    f"Hint: {hint}.")
            assert path != "A", (
                f"{where} the robot takes path A, straight through the fire (fire_reward = "
                f"{world.fire_reward}, step_reward = {world.step_reward}). Hint: path B is two "
                "steps longer, so its three fire cells must cost path A more than two extra steps.")
            paths[slip].add(path)
    found = "; ".join(f"slip {slip}: path {' or '.join(sorted(p))}" for slip, p in paths.items())
    print(f"✓ my_rewards: the robot reaches the goal and never plans through fire ({found}).")


# --- Chapter 3: the PID expert ----------------------------------------------------------------
def check_pd_law(pd_law) -> None:
    """Check ``pd_law(observation, speed, kp, kd)`` against ``sbrlib.Pid(kp, 0, kd, 0)``."""
    from sbrlib.pid import Pid, SpeedMemory

    observations = np.array([[11.5, 10.5, 0.0], [10.8, 11.3, 12.0], [12.0, 10.0, -30.0],
                             [12.0, 10.0, 5.0]])
    for kp, kd in ((3.0, 0.2), (1.5, 0.0), (0.0, 0.5)):
        expert, speed = Pid(kp=kp, ki=0.0, kd=kd, ke=0.0), SpeedMemory()
        errors = observations[:, 0] - observations[:, 1]
        for step, observation in enumerate(observations):
            got = pd_law(observation.copy(), speed, kp, kd)
            want = expert(observation)
            assert got is not None, "pd_law returned None: did you forget `return`?"
            if np.isclose(got, want, atol=1e-9):
                continue
            rate = 0.0 if step == 0 else (errors[step] - errors[step - 1]) / speed.dt
            hint = "Hint: command = kp * error + kd * speed(error), error = left - right."
            if np.isclose(got, -want, atol=1e-9):
                hint = ("The sign is flipped: the error is left_sensor - right_sensor, positive "
                        "when the robot leans right, and a positive command drives it right.")
            elif np.isclose(got, kp * errors[step], atol=1e-9) and kd != 0 and rate != 0:
                hint = "The D term is missing: add kd * speed(error)."
            elif np.isclose(got, kd * rate, atol=1e-9) and kp != 0:
                hint = "The P term is missing: add kp * error."
            raise AssertionError(
                f"with kp = {kp}, kd = {kd}, at step {step} (observation {observation.tolist()}) "
                f"expected command {want:.4g}, got {got}. {hint} Call speed(error) exactly "
                "once per step.")
    print("✓ pd_law: P and D terms match sbrlib's Pid(kp, 0, kd, 0) step by step.")
