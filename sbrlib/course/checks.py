"""Exercise checkers: each says whether an exercise is right, and never stops the chapter.

A checker, ``check_run_rewards(run_rewards)`` say, runs the student's function on cases it keeps
to itself and compares the answers with sbrlib's reference. It shows one line as the cell's
output and returns None:

- ``✓ ...`` when every case agrees;
- ``✗ ...`` and a hint naming the first case that differs (or, when the student's code raised,
  the error and the student's own lines of its traceback, none of sbrlib's);
- ``○ NAME is not written yet ...`` when the function still raises ``NotImplementedError``, the
  student edition's stub; the cells after it then use sbrlib's reference (see :func:`is_written`).

So a chapter runs top to bottom under JupyterLab's Run All whatever state its exercises are in.
The book build and nbval run the solution edition with the environment variable ``SBRLIB_CHECKS``
set to ``strict``: there a check that does not pass raises :class:`CheckFailed` instead, and the
build fails, so the reference solutions stay checked.

The shown line carries its result as output metadata, ``{"sbrlib": {"exercise": NAME, "result":
RESULT}}`` with RESULT one of :data:`RESULTS`, which grading (:mod:`sbrlib.course.grading`) reads.
"""

from __future__ import annotations

import functools
import os
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sbrlib.core.returns import discounted_returns
from sbrlib.worlds.gridworld import GridWorld
from sbrlib.worlds.reward_design import fire_map, preferred_path

PASSED, WRONG, NOT_WRITTEN = "passed", "wrong", "not written"
#: every result a check can have
RESULTS = (PASSED, WRONG, NOT_WRITTEN)
#: the environment variable, and its value, under which a check that does not pass raises
STRICT_VARIABLE, STRICT = "SBRLIB_CHECKS", "strict"
_SYMBOLS = {PASSED: "✓", WRONG: "✗", NOT_WRITTEN: "○"}
_SBRLIB = str(Path(__file__).resolve().parents[1])


class CheckFailed(AssertionError):
    """A check did not pass while ``SBRLIB_CHECKS=strict``; the message is the line it shows."""


@dataclass(frozen=True)
class CheckResult:
    """What one check found: the exercise's name, one of :data:`RESULTS`, the line shown."""

    exercise: str
    result: str
    message: str


def is_written(function, *example_args) -> bool:
    """True when ``function(*example_args)`` runs: later cells use the student's code where it
    is written, sbrlib's where not. False when it raises NotImplementedError, the student
    edition's stub, and also when it raises anything else, which one printed line names (the
    cells then go on with sbrlib's reference, and the exercise's check says what is wrong)."""
    try:
        function(*example_args)
    except NotImplementedError:
        return False
    except (Exception, SystemExit) as error:  # noqa: BLE001 - a student's error stops nothing
        name = getattr(function, "__name__", "it")
        print(f"{name} raised {type(error).__name__}: {error}; the cells below use sbrlib's "
              "reference instead")
        return False
    return True


def _checker(exercise: str):
    """Make a check of ``exercise`` from a function that returns what a pass says and raises
    AssertionError with a hint for a wrong answer (see the module's docstring)."""

    def decorate(body):
        @functools.wraps(body)
        def check(answer) -> None:
            found = _outcome(body, exercise, answer)
            if found.result != PASSED and os.environ.get(STRICT_VARIABLE) == STRICT:
                if found.result == NOT_WRITTEN:
                    raise CheckFailed(f"{exercise} raises NotImplementedError: under "
                                      f"{STRICT_VARIABLE}={STRICT} every exercise is written")
                raise CheckFailed(found.message)
            _show(found)

        check.exercise = exercise
        return check

    return decorate


def _outcome(body, exercise: str, answer) -> CheckResult:
    """Run ``body(answer)`` and say what it found, whatever the student's code does."""
    if not callable(answer):
        return CheckResult(exercise, WRONG, (
            f"{_SYMBOLS[WRONG]} {exercise}: the check takes your {exercise} itself (a function "
            f"or class, not its result), got {answer!r} ({type(answer).__name__})."[:400]))
    try:
        passed = body(answer)
    except NotImplementedError:
        return CheckResult(exercise, NOT_WRITTEN, (
            f"{_SYMBOLS[NOT_WRITTEN]} {exercise} is not written yet; the chapter goes on with "
            "sbrlib's reference. Write it in the cell above, run that cell, then this check."))
    except AssertionError as error:
        if _raised_in_sbrlib(error):
            return CheckResult(exercise, WRONG, f"{_SYMBOLS[WRONG]} {exercise}: {error}")
        return CheckResult(exercise, WRONG, _raised_by_student(exercise, error))
    except (Exception, SystemExit) as error:  # noqa: BLE001 - whatever the code raises, reported
        return CheckResult(exercise, WRONG, _raised_by_student(exercise, error))
    return CheckResult(exercise, PASSED, f"{_SYMBOLS[PASSED]} {passed}")


def _in_sbrlib_or_libraries(filename: str) -> bool:
    prefixes = {_SBRLIB, sys.prefix, sys.base_prefix, sys.exec_prefix}
    return filename.startswith(tuple(prefixes)) or filename.startswith("<frozen")


def _raised_in_sbrlib(error: BaseException) -> bool:
    """True when the innermost frame of the error's traceback is this module's own."""
    frames = traceback.extract_tb(error.__traceback__)
    return bool(frames) and frames[-1].filename == __file__


def _raised_by_student(exercise: str, error: BaseException) -> str:
    """The ✗ line for an error raised while the student's code was checked: its type and
    message, then where in the student's code it happened (the frames outside sbrlib and the
    installed libraries). With no such frame the student's code did not raise: the check could
    not use what it returned."""
    frames = [frame for frame in traceback.extract_tb(error.__traceback__)
              if not _in_sbrlib_or_libraries(frame.filename)]
    what = f"{type(error).__name__}: {error}"
    if not frames:
        return (f"{_SYMBOLS[WRONG]} {exercise}: the check could not use what it returned "
                f"({what}). Hint: return what its docstring says, of the type it says.")
    where = "".join(f"\n    in {frame.name}, line {frame.lineno}"
                    + (f": {frame.line}" if frame.line else "") for frame in frames[-3:])
    return (f"{_SYMBOLS[WRONG]} {exercise} raised {what}{where}\n"
            "Hint: run your function on a small example of your own to see where it fails.")


def _show(found: CheckResult) -> None:
    """Show the line as the cell's output, its result in the output's metadata (plain print
    outside IPython)."""
    try:
        from IPython import get_ipython
    except ImportError:
        get_ipython = None
    if get_ipython is None or get_ipython() is None:
        print(found.message)
        return
    from IPython.display import display

    display({"text/plain": found.message}, raw=True,
            metadata={"sbrlib": {"exercise": found.exercise, "result": found.result}})


def shown_result(output: dict) -> CheckResult | None:
    """The check result a notebook output shows (an output as nbformat stores it, a dict), or
    None for any other output, whatever its metadata holds."""
    metadata = output.get("metadata")
    shown = metadata.get("sbrlib") if isinstance(metadata, dict) else None
    if not isinstance(shown, dict) or shown.get("result") not in RESULTS:
        return None
    exercise, data = shown.get("exercise"), output.get("data")
    line = data.get("text/plain", "") if isinstance(data, dict) else ""
    return CheckResult(exercise if isinstance(exercise, str) else "", shown["result"], str(line))


def _close(actual, expected, tol: float = 1e-6) -> bool:
    actual = np.asarray(actual, dtype=float)
    return actual.shape == np.shape(expected) and np.allclose(actual, expected, atol=tol)


# --- Chapter 1: discounted rewards -----------------------------------------------------------
@_checker("run_rewards")
def check_run_rewards(run_rewards):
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
    return "run_rewards: one reward per step, 0 only for the step that reaches the goal."


@_checker("run_returns")
def check_run_returns(run_returns):
    """Check ``run_returns(rewards, gamma)`` against sbrlib.discounted_returns."""
    cases = [([-1.0] * 9 + [0.0], 0.9), ([1.0, 2.0, 3.0], 0.5), ([-1.0, 0.0, 5.0, -2.0], 1.0),
             ([4.0, -1.0], 0.0)]
    _check_returns_function(run_returns, "run_returns", cases, symbol="g")
    return "run_returns agrees with sbrlib.discounted_returns on 4 episodes."


def _check_returns_function(function, name: str, cases, symbol: str) -> None:
    """Compare ``function(rewards, gamma)`` with sbrlib.discounted_returns on every case; the
    hint writes the returns as ``symbol`` (the chapter's g_t or G_t)."""
    for rewards, gamma in cases:
        got = function(rewards, gamma)
        assert got is not None, f"{name} returned None: did you forget `return`?"
        expected = discounted_returns(rewards, gamma)
        assert np.shape(got) == expected.shape, (
            f"rewards {_preview(rewards)}: expected one return per step ({len(expected)}), got "
            f"shape {np.shape(got)}")
        assert _close(got, expected), (
            f"rewards {_preview(rewards)} with gamma = {gamma}: expected "
            f"{_preview(np.round(expected, 4))}, got "
            f"{_preview(np.round(np.asarray(got, dtype=float), 4))}. Hint: work backwards, "
            f"{symbol}_(T-1) = r_(T-1) and {symbol}_t = r_t + gamma * {symbol}_(t+1).")


def _preview(values) -> str:
    """A list as text, only its first three entries if it has more than ten."""
    values = [float(v) for v in values]
    return str(values) if len(values) <= 10 else f"{values[:3]} ... ({len(values)} in all)"


# --- Chapter 2: reward design ----------------------------------------------------------------
REWARD_KEYS = ("step_reward", "fire_reward", "goal_reward")
_DESIGN_GAMMAS, _DESIGN_SLIPS = (0.9, 0.95, 0.99), (0.0, 0.2)


@_checker("my_rewards")
def check_fire_free_rewards(my_rewards):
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
    return (f"my_rewards: the robot reaches the goal and never plans through fire ({found}).")


# --- Chapter 3: the PID expert ----------------------------------------------------------------
@_checker("pd_law")
def check_pd_law(pd_law):
    """Check ``pd_law(observation, speed, kp, kd)`` against ``sbrlib.Pid(kp, 0, kd, 0)``."""
    from sbrlib.envs.sensing import SpeedMemory
    from sbrlib.policies.pid import Pid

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
    return "pd_law: P and D terms match sbrlib's Pid(kp, 0, kd, 0) step by step."


# --- Chapter 4: imitation learning ------------------------------------------------------------
def _student_net_hint_for_outputs(out, batch: int, out_size: int) -> str | None:
    """What is wrong with a network's output of shape (batch, out_size), or None."""
    import torch

    if not torch.all(torch.isfinite(out)):
        return "the output holds NaN or inf values"
    row_sums, column_sums = out.exp().sum(dim=-1), out.exp().sum(dim=0)
    if torch.allclose(row_sums, torch.ones(batch), atol=1e-4):
        return None
    if torch.all(out >= 0) and torch.allclose(out.sum(dim=-1), torch.ones(batch), atol=1e-4):
        return ("your outputs are probabilities (softmax); NLLLoss wants log-probabilities: "
                "end with torch.log_softmax(x, dim=-1) or nn.LogSoftmax(dim=-1)")
    if batch > 1 and torch.allclose(column_sums, torch.ones(out_size), atol=1e-4):
        return ("the log-softmax normalises over the batch (dim=0); normalise over the actions: "
                "dim=-1")
    return ("exp(output) should sum to 1 over the actions, it sums to "
            f"{row_sums[0].item():.3g}: end with a log-softmax (nn.LogSoftmax(dim=-1)) after "
            "the last Linear layer")


@_checker("StudentNet")
def check_student_net(net_class):
    """Check a network class ``net_class(in_size, out_size, hidden_size)`` for Chapter 4.

    Tests: it is an ``nn.Module``; inputs (batch, in_size) give outputs (batch, out_size), also for
    a batch of one; ``exp`` of every output row sums to 1 (log-softmax over the actions); its
    Linear layers start at in_size, are hidden_size wide and end at out_size; it is not linear
    (ReLU between the layers); gradients reach the first layer.
    """
    import torch
    from torch import nn

    assert isinstance(net_class, type), (
        f"pass the class itself (e.g. StudentNet), not {type(net_class).__name__}")
    for in_size, out_size, hidden_size in ((4, 23, 32), (3, 5, 7)):
        torch.manual_seed(0)
        sizes = f"{net_class.__name__}(in_size={in_size}, out_size={out_size}, " \
                f"hidden_size={hidden_size})"
        net = net_class(in_size, out_size, hidden_size)
        assert isinstance(net, nn.Module) and "_modules" in vars(net), (
            f"{sizes} is not a working torch module; subclass torch.nn.Module and call "
            "super().__init__() first in __init__")
        linears = [m for m in net.modules() if isinstance(m, nn.Linear)]
        assert len(linears) >= 2, (
            f"{sizes} has {len(linears)} nn.Linear layer(s); it needs at least two (input -> "
            "hidden, hidden -> output). Hint: create them in __init__ as attributes, e.g. in an "
            "nn.Sequential, so that PyTorch finds their parameters")
        assert linears[0].in_features == in_size, (
            f"{sizes}: the first Linear layer takes {linears[0].in_features} inputs, it should "
            f"take in_size = {in_size}")
        assert linears[-1].out_features == out_size, (
            f"{sizes}: the last Linear layer gives {linears[-1].out_features} outputs, it should "
            f"give out_size = {out_size} (one score per action)")
        widths = sorted({m.out_features for m in linears[:-1]} | {m.in_features for m in
                                                                  linears[1:]})
        assert widths == [hidden_size], (
            f"{sizes}: the hidden layers have widths {widths}, they should all be "
            f"hidden_size = {hidden_size}")
        for batch in (6, 1):
            x = torch.randn(batch, in_size)
            out = net(x)
            assert isinstance(out, torch.Tensor), (
                f"forward returned {type(out).__name__}; return the output tensor")
            assert tuple(out.shape) == (batch, out_size), (
                f"{sizes}: input of shape ({batch}, {in_size}) gave output of shape "
                f"{tuple(out.shape)}, expected ({batch}, {out_size})")
            hint = _student_net_hint_for_outputs(out.detach(), batch, out_size)
            assert hint is None, f"{sizes}, batch of {batch}: {hint}"
        try:
            single = net(torch.randn(in_size))
        except (IndexError, RuntimeError) as error:
            raise AssertionError(
                f"{sizes} fails on one unbatched state of shape ({in_size},): {error}. Hint: "
                "normalise with dim=-1, not dim=1; a policy calls the network on one state"
            ) from None
        assert tuple(single.shape) == (out_size,), (
            f"{sizes}: one state of shape ({in_size},) gave output of shape "
            f"{tuple(single.shape)}, expected ({out_size},)")
        # A network without a nonlinearity has log-probability differences affine in the input.
        a, b = torch.randn(64, in_size) * 3, torch.randn(64, in_size) * 3
        with torch.no_grad():
            centred = [out - out[:, :1] for out in (net((a + b) / 2), net(a), net(b))]
            gap = (centred[0] - (centred[1] + centred[2]) / 2).abs().max().item()
        assert gap > 1e-4, (
            f"{sizes} is a linear function of its input: there is no ReLU between the Linear "
            "layers, so they collapse into one. Hint: apply torch.relu (or nn.ReLU) after every "
            "hidden Linear layer, not after the last one")
        net.zero_grad()
        net(torch.randn(8, in_size)).sum().backward()
        grad = linears[0].weight.grad
        assert grad is not None and grad.abs().sum() > 0, (
            f"{sizes}: no gradient reaches the first Linear layer; is it used in forward, and "
            "no .detach() or torch.no_grad() inside forward?")
        if any(isinstance(m, nn.Tanh | nn.Sigmoid) for m in net.modules()):
            raise AssertionError("use ReLU for the hidden layers, as the homework does (found "
                                 "Tanh or Sigmoid)")
    return (f"{net_class.__name__}: shapes right, exp(output) sums to 1 over the actions, "
          f"{len(linears)} Linear layers with ReLU in between.")


@_checker("nearest_action")
def check_nearest_action(nearest_action):
    """Check ``nearest_action(actions, desired_action) -> index`` against sbrlib's.

    On the course's MOTOR_COMMANDS (every command, 2000 spread values, far outside the range),
    exact ties (the first index wins), unsorted lists with repeats, a one-command list, numpy and
    list inputs; an empty list and a NaN desired action must raise ValueError.
    """
    from sbrlib.envs.actions import MOTOR_COMMANDS
    from sbrlib.envs.actions import nearest_action as reference

    rng = np.random.default_rng(0)
    spread = np.sign(rng.standard_normal(2000)) * 10 ** rng.uniform(-3, 2.2, 2000)
    cases = [(MOTOR_COMMANDS, float(v)) for v in
             list(MOTOR_COMMANDS) + list(spread) + [0.0, -1e6, 1e6, 70.0, -70.0]]
    cases += [(list(MOTOR_COMMANDS), 0.05), (list(MOTOR_COMMANDS), -3.3)]
    cases += [([-2.0, -1.0, 0.0, 1.0, 2.0], d) for d in (0.5, -1.5, 1.5, -0.5, 3.0)]
    cases += [([3.0, 1.0, 1.0, 3.0], d) for d in (1.0, 2.0, 5.0, -4.0)]
    cases += [([7.5], 0.0), (np.array([0.0, 10.0, -10.0]), -5.0)]
    for actions, desired in cases:
        got = nearest_action(actions, desired)
        want = reference(actions, desired)
        shown = np.round(np.asarray(actions, dtype=float), 4).tolist()
        where = f"nearest_action({shown if len(shown) <= 6 else 'MOTOR_COMMANDS'}, {desired:.6g})"
        assert got is not None, "nearest_action returned None: did you forget `return`?"
        assert isinstance(got, int | np.integer) and not isinstance(got, bool), (
            f"{where} returned {got!r} ({type(got).__name__}); return the index, an int "
            "(e.g. int(np.argmin(...)))")
        if got == want:
            continue
        actions_array = np.asarray(actions, dtype=float)
        distances = np.abs(actions_array - desired)
        hint = "Hint: the index of the smallest |actions[i] - desired_action|."
        if 0 <= got < len(actions_array) and np.isclose(distances[got], distances[want]):
            hint = ("That is a tie, and on a tie the first index wins (np.argmin does that); "
                    "the label must not depend on how the tie is broken by chance.")
        elif np.isclose(got, actions_array[want]):
            hint = "You returned the command itself; return its index in the list."
        raise AssertionError(f"{where}: expected index {want}, got {got}. {hint}")
    for actions, desired, what in (([], 1.0, "an empty list of actions"),
                                   (MOTOR_COMMANDS, float("nan"), "a NaN desired action")):
        try:
            got = nearest_action(actions, desired)
        except ValueError:
            continue
        except Exception as error:  # noqa: BLE001 - any other error is the wrong kind
            raise AssertionError(
                f"{what} raised {type(error).__name__}: {error}; raise ValueError with a message "
                "that says what is wrong") from None
        hint = ("np.argmin of NaN distances silently returns 0: check np.isnan(desired_action) "
                "(or math.isfinite) first" if desired != desired else
                "check len(actions) == 0 first")
        raise AssertionError(f"{what} should raise ValueError, but nearest_action returned "
                             f"{got!r}. Hint: {hint}.")
    return (f"nearest_action agrees with sbrlib.nearest_action on {len(cases)} cases, ties and "
          "bad input included.")


# --- Chapter 5: policy improvement ------------------------------------------------------------
@_checker("episode_returns")
def check_episode_returns(episode_returns):
    """Check ``episode_returns(rewards, gamma)`` on robot episodes against
    sbrlib.discounted_returns: a fall after 5 steps, a short fall, a balanced 800-step episode."""
    cases = [([1.0, 1.0, 1.0, 1.0, 0.0], 0.9), ([1.0, 0.0], 0.5), ([0.0], 0.99),
             ([1.0] * 800, 0.99), ([1.0] * 57 + [0.0], 1.0)]
    _check_returns_function(episode_returns, "episode_returns", cases, symbol="G")
    return (f"episode_returns agrees with sbrlib.discounted_returns on {len(cases)} robot "
          "episodes, a balanced 800-step one included.")


# --- Chapter 6: Q-learning, the omni robot chases a ball ---------------------------------------
@_checker("body_velocity")
def check_body_velocity(body_velocity):
    """Check ``body_velocity(wheel_speeds) -> (vx, vy, omega)`` against
    sbrlib.worlds.omni.body_velocity on all 27 actions and 200 random wheel speeds in [-1, 1]."""
    from sbrlib.worlds.omni import ACTIONS, PARAMS
    from sbrlib.worlds.omni import body_velocity as reference

    rng = np.random.default_rng(0)
    cases = [np.array(a) for a in ACTIONS] + list(rng.uniform(-1, 1, size=(200, 3)))
    for wheels in cases:
        got = body_velocity(wheels.copy())
        assert got is not None, "body_velocity returned None: did you forget `return`?"
        got = np.asarray(got, dtype=float)
        assert got.shape == (3,), (
            f"return the three numbers (vx, vy, omega), got shape {got.shape}")
        want = reference(wheels)
        if np.allclose(got, want, atol=1e-9):
            continue
        shown = np.round(wheels, 3).tolist()
        hint = ("Hint: solve s * u_i = -sin(a_i) vx + cos(a_i) vy + L omega for the three "
                f"wheels, with s = {PARAMS.wheel_speed_scale} m/s, L = {PARAMS.wheel_distance} m "
                "and a_i = 0, 120, 240 degrees.")
        if np.allclose(got, -want, atol=1e-9):
            hint = ("Every sign is flipped: positive wheel speeds turn the robot "
                    "counter-clockwise.")
        elif np.allclose(got * PARAMS.wheel_speed_scale, want, atol=1e-9):
            hint = (f"Off by the wheel-speed scale: speed 1 moves a rim at "
                    f"{PARAMS.wheel_speed_scale} m/s.")
        elif np.allclose(got[[1, 0, 2]], want, atol=1e-9):
            hint = "vx and vy are swapped: vx is forward (along the heading), vy to the left."
        elif np.allclose(got[:2], want[:2], atol=1e-9):
            ratio = got[2] / want[2] if abs(want[2]) > 1e-9 else float("nan")
            hint = (f"vx and vy are right but omega is off by a factor {ratio:.3g}: omega = "
                    f"s (u0 + u1 + u2) / (3 L), L = {PARAMS.wheel_distance} m.")
        raise AssertionError(f"wheel speeds {shown}: expected (vx, vy, omega) = "
                             f"{np.round(want, 4).tolist()}, got {np.round(got, 4).tolist()}. "
                             f"{hint}")
    return (f"body_velocity agrees with sbrlib.worlds.omni.body_velocity on {len(cases)} wheel "
          "speeds, all 27 actions included.")


@_checker("q_update")
def check_q_update(q_update):
    """Check ``q_update(q, state, action, reward, next_state, terminated, alpha, gamma)``, which
    changes the table ``q`` in place, against sbrlib.learners.qlearning.q_update."""
    from sbrlib.learners.qlearning import q_update as reference

    rng = np.random.default_rng(1)
    cases = [(np.array([[0.0, 0.0], [1.0, 3.0]]), 0, 1, -1.0, 1, False, 0.5, 0.9),
             (np.array([[0.0, 0.0], [1.0, 3.0]]), 0, 1, 10.0, 1, True, 0.5, 0.9),
             (np.array([[2.0, -1.0], [-4.0, -2.0]]), 1, 0, -0.01, 1, False, 0.1, 0.99)]
    cases += [(rng.normal(size=(6, 4)), int(rng.integers(6)), int(rng.integers(4)),
               float(rng.normal()), int(rng.integers(6)), bool(rng.random() < 0.3),
               float(rng.uniform(0.05, 1)), float(rng.uniform(0, 1))) for _ in range(30)]
    for q, s, a, r, s2, terminated, alpha, gamma in cases:
        got, want = q.copy(), q.copy()
        returned = q_update(got, s, a, r, s2, terminated, alpha, gamma)
        reference(want, s, a, r, s2, terminated, alpha, gamma)
        if np.allclose(got, want, atol=1e-9):
            continue
        where = (f"Q = {np.round(q, 3).tolist()}, s = {s}, a = {a}, r = {r:.3g}, s' = {s2}, "
                 f"terminated = {terminated}, alpha = {alpha:.3g}, gamma = {gamma:.3g}")
        if np.array_equal(got, q):
            hint = ("the table did not change: update q[state, action] in place (q[s, a] += ...)"
                    + (", do not return a new table" if returned is not None else ""))
        else:
            changed = np.argwhere(~np.isclose(got, q))
            bootstrap = r + gamma * q[s2].max()
            wrong_terminal = q[s, a] + alpha * (bootstrap - q[s, a])
            sarsa_like = q[s, a] + alpha * (r + gamma * q[s2, a] - q[s, a])
            if len(changed) > 1 or (len(changed) == 1 and tuple(changed[0]) != (s, a)):
                hint = "only Q[state, action] may change"
            elif terminated and np.isclose(got[s, a], wrong_terminal):
                hint = ("after a terminal step nothing follows: the target is just r, without "
                        "gamma * max Q[s']")
            elif np.isclose(got[s, a], sarsa_like):
                hint = ("the target uses the best next action, max over a' of Q[s', a'], not "
                        "Q[s', a] of the action just taken")
            elif np.isclose(got[s, a], r + (0 if terminated else gamma * q[s2].max())):
                hint = ("you set Q[s, a] to the target; move it only a step alpha of the way: "
                        "Q[s, a] += alpha * (target - Q[s, a])")
            else:
                hint = ("Q[s, a] += alpha * (target - Q[s, a]) with target = r + gamma * "
                        "max(Q[s']) (just r if terminated)")
        raise AssertionError(f"with {where}: expected Q[{s}, {a}] = {want[s, a]:.6g}, got "
                             f"{got[s, a]:.6g}. Hint: {hint}.")
    return (f"q_update agrees with sbrlib.learners.qlearning.q_update on {len(cases)} updates, "
          "terminal steps included.")


# --- Chapter 7: deep RL on CartPole -----------------------------------------------------------
@_checker("action_values")
def check_action_values(action_values):
    """Check ``action_values(rewards, gamma)``, the lecture's V(A_i) = r_i + gamma V(A_(i+1)), on
    CartPole-v1 episodes (every step pays 1) and on other rewards, against
    sbrlib.discounted_returns (Chapter 1's returns)."""
    cases = [([1.0] * 12, 0.9), ([1.0] * 500, 0.99), ([1.0, 0.0, 2.0], 0.5), ([1.0], 0.9),
             ([3.0, -1.0, 1.0], 1.0), ([1.0, 1.0], 0.0)]
    _check_returns_function(action_values, "action_values", cases, symbol="V")
    return (f"action_values agrees with sbrlib.discounted_returns on {len(cases)} episodes: the "
          "lecture's action values are Chapter 1's discounted returns.")


@_checker("td_target")
def check_td_target(td_target):
    """Check ``td_target(rewards, next_q_values, terminated, gamma)`` (torch tensors of shapes
    (B,), (B, actions), (B,)) against sbrlib.learners.dqn.td_target on hand-made and random
    batches."""
    import torch

    from sbrlib.learners.dqn import td_target as reference

    generator = torch.Generator().manual_seed(0)
    cases = [(torch.tensor([1.0, 1.0, 0.5]), torch.tensor([[1.0, 3.0], [2.0, -1.0], [5.0, 4.0]]),
              torch.tensor([0.0, 1.0, 0.0]), 0.9)]
    for batch, actions, gamma in ((64, 2, 0.99), (5, 23, 0.5), (1, 3, 0.0)):
        cases.append((torch.randint(0, 2, (batch,), generator=generator).float(),
                      torch.randn(batch, actions, generator=generator) * 10,
                      (torch.rand(batch, generator=generator) < 0.3).float(), gamma))
    for rewards, next_q, terminated, gamma in cases:
        got = td_target(rewards.clone(), next_q.clone(), terminated.clone(), gamma)
        assert got is not None, "td_target returned None: did you forget `return`?"
        want = reference(rewards, next_q, terminated, gamma)
        got = torch.as_tensor(got, dtype=torch.float32)
        assert tuple(got.shape) == tuple(want.shape), (
            f"for a batch of {len(rewards)} expected one target per transition, shape "
            f"{tuple(want.shape)}, got {tuple(got.shape)}. Hint: max over the actions is "
            "next_q_values.max(dim=1).values")
        if torch.allclose(got, want, atol=1e-5):
            continue
        best = next_q.max(dim=1).values
        hint = "Hint: y = r + gamma * (1 - terminated) * max over a' of Q_target(s', a')."
        if torch.allclose(got, rewards + gamma * best, atol=1e-5):
            hint = ("A terminal next state has no future: multiply the bootstrap term by "
                    "(1 - terminated).")
        elif torch.allclose(got, rewards + gamma * (1 - terminated) * next_q.mean(dim=1),
                            atol=1e-5):
            hint = "Take the best next action (max over dim=1), not the average."
        elif torch.allclose(got, rewards + (1 - terminated) * best, atol=1e-5):
            hint = "The future is discounted: multiply by gamma."
        raise AssertionError(f"on a batch of {len(rewards)} with gamma = {gamma}: expected "
                             f"{_preview(np.round(want.numpy(), 4))}, got "
                             f"{_preview(np.round(got.detach().numpy(), 4))}. {hint}")
    return (f"td_target agrees with sbrlib.learners.dqn.td_target on {len(cases)} batches, "
          "terminal transitions included.")
