"""Chapter 3's exercises, from a small first step to the homework's PID implementation:

1. ``pd_law``: the PD law, step by step against sbrlib's Pid without its I and encoder terms;
2. ``StudentPid``: the PID controller as a class with state (P, I, D and encoder terms, the
   motor's clamp, ``reset()`` between episodes), step by step against sbrlib's Pid;
3. ``harder_gains``: the student's own gains for the harder robot, scored by playing sbrlib's Pid
   with them (the gains are data: grading plays them in its own process) on the chapter's
   tuning episodes, and in grading on episodes drawn from :data:`sbrlib.core.seeds.GRADING`;

and its optional challenge, ``gentle_gains``: gains as steady as the exercise asks that jerk the
motor far less, scored the same way.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from sbrlib.core import seeds
from sbrlib.course.student.checks.compare import each_case, expect_nothing, grading_episodes
from sbrlib.course.student.checks.exercise import declare
from sbrlib.course.student.concepts import declare_concept
from sbrlib.envs.robot_episode import Steadiness, steadiness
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


# --- StudentPid ---------------------------------------------------------------------------------
def call_student_pid(pid_class, case):
    """The commands of one ``pid_class(kp, ki, kd, ke)`` over a case's episodes in turn, its
    ``reset()`` called before each: a list of commands per episode."""
    import numpy as np

    pid = pid_class(case["kp"], case["ki"], case["kd"], case["ke"])
    commands = []
    for episode in case["episodes"]:
        pid.reset()
        commands.append([pid(np.array(observation, dtype=float)) for observation in episode])
    return commands


def expect_student_pid(case) -> list[list[float]]:
    return call_student_pid(Pid, case)


def _pid_by_hand(case, integral=True, times_dt=True, this_step=True, encoder=True, clamp=True,
                 reset=True) -> list[list[float]]:
    """The commands of a PID written out again here, with one typical mistake switched on: the
    judge's second method, against which it names the mistake."""
    dt, limit = PARAMS.control_dt, PARAMS.max_motor_speed
    total, previous, commands = 0.0, None, []
    for episode in case["episodes"]:
        if reset:
            total, previous = 0.0, None
        commands.append([])
        for left, right, angle in episode:
            error = left - right
            summed = total + error * (dt if times_dt else 1.0)
            rate = 0.0 if previous is None else (error - previous) / dt
            command = (case["kp"] * error + case["kd"] * rate
                       + (case["ki"] * (summed if this_step else total) if integral else 0.0)
                       + (case["ke"] * angle if encoder else 0.0))
            total, previous = summed, error
            commands[-1].append(min(max(command, -limit), limit) if clamp else command)
    return commands


_LIMIT = f"[-{PARAMS.max_motor_speed:g}, {PARAMS.max_motor_speed:g}]"
_MISTAKES = (  # (a PID with this mistake, what the hint says)
    ({"integral": False}, "The I term is missing: add ki times the running sum of error * dt."),
    ({"times_dt": False}, f"The integral adds error * dt each step (dt = {PARAMS.control_dt:g} "
                          "s), not the error alone."),
    ({"this_step": False}, "The integral must include this step's error: add error * dt to the "
                           "sum before the command uses it."),
    ({"encoder": False}, "The encoder term is missing: add ke * observation[2]."),
    ({"clamp": False}, f"The command is not clamped: the motor takes {_LIMIT} motor units, so "
                       f"return min(max(command, -{PARAMS.max_motor_speed:g}), "
                       f"{PARAMS.max_motor_speed:g})."),
    ({"reset": False}, "reset() must clear the integral and the previous error: the second "
                       "episode started from where the first ended."),
)


def judge_student_pid(got, expected, case) -> str | None:
    shape = [len(episode) for episode in expected]
    if not isinstance(got, list) or [len(e) if isinstance(e, list) else None
                                     for e in got] != shape:
        return (f"the check could not read one command per step of each episode (episodes of "
                f"{shape} steps) from {got!r}")
    for number, (commands, wanted) in enumerate(zip(got, expected, strict=True)):
        for step, (command, want) in enumerate(zip(commands, wanted, strict=True)):
            if command is None:
                return "StudentPid returned None: did you forget `return` in __call__?"
            if math.isclose(command, want, rel_tol=1e-9, abs_tol=1e-9):
                continue
            gains = ", ".join(f"{name} = {case[name]:g}" for name in ("kp", "ki", "kd", "ke"))
            return (f"with {gains}, in episode {number + 1} at step {step} (observation "
                    f"{case['episodes'][number][step]}) expected command {want:.6g}, got "
                    f"{command}. {_hint(got, expected, case)}")
    return None


def _hint(got, expected, case) -> str:
    def same(commands):
        return np.allclose(np.concatenate(got), np.concatenate(commands), rtol=1e-9, atol=1e-9)

    if same([[-c for c in episode] for episode in expected]):
        return ("The sign is flipped: the error is left_sensor - right_sensor, positive when the "
                "robot leans right, and a positive command drives it right.")
    for mistake, hint in _MISTAKES:
        if same(_pid_by_hand(case, **mistake)):
            return hint
    return (f"Hint: command = kp * e + ki * (sum of e * dt) + kd * de/dt + ke * encoder, clamped "
            f"to {_LIMIT}, with e = left - right; reset() clears the sum and the previous error.")


def hidden_student_pid(rng: np.random.Generator) -> list[dict]:
    """Four cases of 2 or 3 episodes of 4 to 8 steps: gains kp in [5, 40], ki in [20, 200], kd
    in [0, 2], ke in [0, 0.2]; the tilt error a random walk of a few cm, some commands beyond the
    motor's clamp."""
    cases = []
    for _ in range(4):
        episodes = []
        for _ in range(int(rng.integers(2, 4))):
            steps = int(rng.integers(4, 9))
            error = np.cumsum(rng.normal(0, 0.5, steps)) + rng.uniform(-2.0, 2.0)
            right = rng.uniform(8.0, 13.0, steps)
            episodes.append(np.round(np.column_stack(
                [right + error, right, rng.uniform(-200, 200, steps)]), 3).tolist())
        cases.append({"kp": round(float(rng.uniform(5, 40)), 3),
                      "ki": round(float(rng.uniform(20, 200)), 3),
                      "kd": round(float(rng.uniform(0, 2)), 3),
                      "ke": round(float(rng.uniform(0, 0.2)), 3), "episodes": episodes})
    return cases


# two episodes: a lean that builds up the integral, the second after reset(); a tilt large enough
# to reach the clamp, an encoder far from home
_EPISODES = [[[11.5, 10.5, 0.0], [11.8, 10.4, 30.0], [12.5, 10.1, 80.0], [11.0, 10.9, 150.0]],
             [[10.2, 11.0, -40.0], [10.0, 11.2, -60.0], [14.0, 9.0, -90.0]]]

declare(
    name="StudentPid", chapter=CHAPTER,
    call=call_student_pid, expect=expect_student_pid, judge=judge_student_pid,
    shown=[{"kp": 20.0, "ki": 100.0, "kd": 1.0, "ke": 0.05, "episodes": _EPISODES},
           {"kp": 8.0, "ki": 40.0, "kd": 0.0, "ke": 0.2, "episodes": _EPISODES}],
    hidden=hidden_student_pid, references=("Pid", "TiltSignals"),
    passed="StudentPid: P, I, D and encoder terms, the clamp and reset() match sbrlib's Pid "
           "step by step.")


# --- harder_gains -------------------------------------------------------------------------------
#: the episodes Chapter 3 names for tuning the harder robot's gains
TUNING_SEEDS = range(seeds.TUNING.start, seeds.TUNING.start + 20)
#: the harder robot's mean absolute tilt, in degrees, that the student's gains must stay within
TARGET_TILT = 0.23
#: the gains' names, in Pid's order
GAINS = ("kp", "ki", "kd", "ke")


def call_harder_gains(harder_gains, case):
    """What ``harder_gains()`` returns (the case names only the episodes it is scored on)."""
    return harder_gains()


@functools.lru_cache(maxsize=32)
def harder_score(gains: tuple[float, ...], episodes: tuple[int, ...]) -> Steadiness:
    """sbrlib's Pid with ``gains`` (kp, ki, kd, ke) on the harder robot's seeded ``episodes``."""
    return steadiness(Pid(*gains), episodes, harder=True)


def expect_harder_gains(case) -> dict:
    """The expert's score on the case's episodes: what the student's gains are set beside."""
    expert = Pid()
    expert = harder_score(tuple(getattr(expert, name) for name in GAINS), tuple(case["seeds"]))
    return {"balanced": expert.balanced, "mean_abs_tilt": expert.mean_abs_tilt}


def _gains(got, name: str = "harder_gains") -> tuple[float, ...] | str:
    """The gains (kp, ki, kd, ke) a dict that ``name()`` returned holds, or what is wrong with
    it."""
    if not isinstance(got, dict) or set(got) != set(GAINS):
        return (f"{name}() must return a dict with the keys {', '.join(GAINS)}, got "
                f"{got!r}")
    values = [got[gain] for gain in GAINS]
    if not all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
               for v in values):
        return f"each gain must be a finite number, got {got!r}"
    return tuple(float(v) for v in values)


def judge_harder_gains(got, expected, case) -> str | None:
    gains = _gains(got)
    if isinstance(gains, str):
        return gains
    found = harder_score(gains, tuple(case["seeds"]))
    named = ", ".join(f"{name}={value:g}" for name, value in zip(GAINS, gains, strict=True))
    if found.balanced < found.episodes:
        return (f"Pid({named}) balances {found.balanced} of {found.episodes} harder episodes; "
                "every one must stay up. Hint: start from the expert's gains, which balance "
                "them all, and change one gain at a time.")
    if found.mean_abs_tilt > TARGET_TILT:
        return (f"Pid({named}) balances all {found.episodes} harder episodes, with a mean "
                f"|tilt| of {found.mean_abs_tilt:.3f} degrees; the target is at most "
                f"{TARGET_TILT:g} (the expert's: {expected['mean_abs_tilt']:.3f}). Hint: which "
                "term passes the sensors' noise on most strongly?")
    return None


def passed_harder_gains(cases, answers) -> str:
    results = [harder_score(_gains(got), tuple(case["seeds"])) for case, got in
               zip(cases, answers, strict=True)]
    tilt = max(result.mean_abs_tilt for result in results)
    episodes = sum(result.episodes for result in results)
    return (f"harder_gains: balances all {episodes} harder episodes with a mean |tilt| of "
            f"{tilt:.3f} degrees (target at most {TARGET_TILT:g}).")


declare(
    name="harder_gains", chapter=CHAPTER,
    call=call_harder_gains, expect=expect_harder_gains, judge=judge_harder_gains,
    shown=[{"seeds": list(TUNING_SEEDS)}],
    hidden=grading_episodes, references=(), passed=passed_harder_gains)


# --- the optional challenge ----------------------------------------------------------------------
#: the most the motor command may change from one step to the next, on average, in motor units
#: (the expert's gains change it by some 33 on the harder robot)
GENTLE_CHANGE = 5.0


def _gentle(found: Steadiness) -> str:
    return (f"balances {found.balanced} of {found.episodes} harder episodes, mean |tilt| "
            f"{found.mean_abs_tilt:.3f} degrees, the command changing by "
            f"{found.mean_command_change:.1f} motor units a step on average (the target: all "
            f"balanced, at most {TARGET_TILT:g} degrees, at most {GENTLE_CHANGE:g} a step)")


def judge_gentle_gains(got, expected, case) -> str | None:
    gains = _gains(got, "gentle_gains")
    if isinstance(gains, str):
        return gains
    found = harder_score(gains, tuple(case["seeds"]))
    if (found.balanced < found.episodes or found.mean_abs_tilt > TARGET_TILT
            or found.mean_command_change > GENTLE_CHANGE):
        return (f"Pid with them {_gentle(found)}. Hint: the sensors' noise reaches the command "
                "through every gain, and most strongly through the one that takes its rate of "
                "change; a smaller kp passes less of it too, but lets the robot lean further.")
    return None


def passed_gentle_gains(cases, answers) -> str:
    return "gentle_gains: Pid with them " + each_case(
        lambda case, got: _gentle(harder_score(_gains(got), tuple(case["seeds"]))),
        cases, answers) + "."


declare(
    name="gentle_gains", chapter=CHAPTER, challenge=True,
    call=call_harder_gains, expect=expect_nothing, judge=judge_gentle_gains,
    shown=[{"seeds": list(TUNING_SEEDS)}],
    hidden=grading_episodes, references=(), passed=passed_gentle_gains)


# --- concept questions ---------------------------------------------------------------------------
declare_concept(
    name="p_only_slows_the_fall", chapter=CHAPTER,
    question=("The P controller (command = k_p e) only slows the fall. Why would a larger k_p "
              "not make it balance?"),
    choices=[
        ("The motor is speed-controlled: a command proportional to the tilt holds a speed for a "
         "lean, and stopping a fall needs the wheel to accelerate under the chassis.", True,
         "For a steady lean the wheel rolls at a steady speed and never catches up; what is "
         "missing is a push that grows while the lean lasts."),
        ("The sensors are too noisy for a P term.", False,
         "The normal robot's sensors have no noise; the P controller falls there too."),
        ("k_p is too small: any k_p large enough balances.", False,
         "A larger k_p gives a larger speed for the same lean, still a speed: the fall is slower, "
         "not stopped."),
    ])

declare_concept(
    name="integral_catches_the_fall", chapter=CHAPTER,
    question="Which term turns the falling PD controller into one that balances?",
    choices=[
        ("The I term.", True,
         "It adds up the error for as long as the robot leans, so the wheel speeds up until it "
         "is under the chassis: the PID run balances, the PD run before it falls."),
        ("A larger D term.", False,
         "D reacts to how fast the lean changes; a robot that leans steadily gets no push from "
         "it, which is why the PD run falls."),
        ("The encoder term.", False,
         "The encoder term keeps the robot near home; the chapter's run without it balances too, "
         "it only wanders further."),
    ])
