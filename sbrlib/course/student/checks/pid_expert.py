"""Chapter 3's exercise: the PD law, step by step against sbrlib's Pid without its I and encoder
terms."""

from __future__ import annotations

import numpy as np

from sbrlib.course.student.checks.exercise import declare
from sbrlib.envs.sensing import SpeedMemory
from sbrlib.policies.pid import Pid
from sbrlib.worlds.robot import PARAMS

CHAPTER = "03_pid_expert"


def call_pd_law(pd_law, case):
    """The commands ``pd_law(observation, speed, kp, kd)`` gives for a case's observations in
    turn, one fresh SpeedMemory shared by the steps."""
    import numpy as np

    from sbrlib.envs.sensing import SpeedMemory

    speed = SpeedMemory()
    return [pd_law(np.array(observation, dtype=float), speed, case["kp"], case["kd"])
            for observation in case["observations"]]


def expect_pd_law(case) -> list[float]:
    expert = Pid(kp=case["kp"], ki=0.0, kd=case["kd"], ke=0.0)
    return [expert(np.array(observation, dtype=float)) for observation in case["observations"]]


def judge_pd_law(got, expected, case) -> str | None:
    kp, kd, observations = case["kp"], case["kd"], case["observations"]
    errors = [left - right for left, right, _ in observations]
    if not isinstance(got, list) or len(got) != len(expected):
        return f"the check could not read one command per step from {got!r}"
    for step, (command, want) in enumerate(zip(got, expected, strict=True)):
        if command is None:
            return "pd_law returned None: did you forget `return`?"
        if np.isclose(command, want, atol=1e-9):
            continue
        rate = 0.0 if step == 0 else (errors[step] - errors[step - 1]) / SpeedMemory().dt
        hint = "Hint: command = kp * error + kd * speed(error), error = left - right."
        if np.isclose(command, -want, atol=1e-9):
            hint = ("The sign is flipped: the error is left_sensor - right_sensor, positive "
                    "when the robot leans right, and a positive command drives it right.")
        elif np.isclose(command, kp * errors[step], atol=1e-9) and kd != 0 and rate != 0:
            hint = "The D term is missing: add kd * speed(error)."
        elif np.isclose(command, kd * rate, atol=1e-9) and kp != 0:
            hint = "The P term is missing: add kp * error."
        return (f"with kp = {kp:.4g}, kd = {kd:.4g}, at step {step} (observation "
                f"{observations[step]}) expected command {want:.4g}, got {command}. {hint} Call "
                "speed(error) exactly once per step.")
    return None


def hidden_pd_law(rng: np.random.Generator) -> list[dict]:
    """Six episodes of 5 to 8 steps: gains kp in [0.5, 5] and kd in [0, 0.5] (0 in one), the
    tilt error a random walk, no command reaching the motor's clamp."""
    cases = []
    while len(cases) < 6:
        steps = int(rng.integers(5, 9))
        error = np.cumsum(rng.normal(0, 0.15, steps)) + rng.uniform(-1.5, 1.5)
        right = rng.uniform(9.0, 12.0, steps)
        observations = np.column_stack([right + error, right, rng.uniform(-60, 60, steps)])
        case = {"kp": round(float(rng.uniform(0.5, 5)), 3),
                "kd": 0.0 if not cases else round(float(rng.uniform(0, 0.5)), 3),
                "observations": np.round(observations, 3).tolist()}
        if max(abs(c) for c in expect_pd_law(case)) < 0.9 * PARAMS.max_motor_speed:
            cases.append(case)
    return cases


_OBSERVATIONS = [[11.5, 10.5, 0.0], [10.8, 11.3, 12.0], [12.0, 10.0, -30.0], [12.0, 10.0, 5.0]]

declare(
    name="pd_law", chapter=CHAPTER,
    call=call_pd_law, expect=expect_pd_law, judge=judge_pd_law,
    shown=[{"kp": kp, "kd": kd, "observations": _OBSERVATIONS}
           for kp, kd in ((3.0, 0.2), (1.5, 0.0), (0.0, 0.5))],
    hidden=hidden_pd_law, references=("Pid",),
    passed="pd_law: P and D terms match sbrlib's Pid(kp, 0, kd, 0) step by step.")
