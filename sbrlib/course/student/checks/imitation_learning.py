"""Chapter 4's exercises: the imitation network's class, the expert's command turned into the
index of the nearest of the network's actions, and the trained network the chapter saves, scored
on the normal robot (:mod:`sbrlib.course.student.checks.saved_networks`)."""

from __future__ import annotations

import functools

import numpy as np

from sbrlib.core import seeds
from sbrlib.core.episode import evaluate
from sbrlib.course.student.checks.compare import expect_nothing
from sbrlib.course.student.checks.exercise import Raised, declare
from sbrlib.course.student.checks.saved_networks import (
    MOST_BYTES,
    call_saved_network,
    read_saved_network,
)
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.actions import nearest_action as reference_nearest_action
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.registration import ROBOT_ID

CHAPTER = "04_imitation_learning"


# --- the network ---------------------------------------------------------------------------------
def call_student_net(net_class, case):
    """What a network class ``net_class(in_size, out_size, hidden_size)`` is, as data: whether it
    is a class and a working torch module, its Linear layers' (in, out) sizes, any Tanh or
    Sigmoid in it, its outputs for batches of 6 and 1 and the shape for one unbatched state (or
    the error that raised), how far it is from linear, and whether a gradient reaches its first
    layer. Built and fed from the case's seed."""
    import torch
    from torch import nn

    if not isinstance(net_class, type):
        return {"class": type(net_class).__name__}
    sizes = case["in_size"], case["out_size"], case["hidden_size"]
    torch.manual_seed(case["seed"])
    net = net_class(*sizes)
    found = {"class": "type", "module": isinstance(net, nn.Module) and "_modules" in vars(net)}
    if not found["module"]:
        return found
    linears = [m for m in net.modules() if isinstance(m, nn.Linear)]
    found["linears"] = [[m.in_features, m.out_features] for m in linears]
    found["squashing"] = sorted({type(m).__name__ for m in net.modules()
                                 if isinstance(m, nn.Tanh | nn.Sigmoid)})
    if len(linears) < 2:
        return found
    inputs = torch.Generator().manual_seed(case["seed"])
    found["outputs"] = {}
    for batch in (6, 1):
        out = net(torch.randn(batch, sizes[0], generator=inputs))
        found["outputs"][str(batch)] = out.detach() if isinstance(out, torch.Tensor) else (
            f"<{type(out).__name__} object>")
        if not isinstance(out, torch.Tensor) or tuple(out.shape) != (batch, sizes[1]):
            return found
    try:
        found["unbatched"] = list(net(torch.randn(sizes[0], generator=inputs)).shape)
    except (IndexError, RuntimeError) as error:
        found["unbatched"] = f"{type(error).__name__}: {error}"
        return found
    # A network without a nonlinearity has log-probability differences affine in its input.
    a, b = (torch.randn(64, sizes[0], generator=inputs) * 3 for _ in range(2))
    with torch.no_grad():
        centred = [out - out[:, :1] for out in (net((a + b) / 2), net(a), net(b))]
    found["nonlinearity"] = (centred[0] - (centred[1] + centred[2]) / 2).abs().max().item()
    net.zero_grad()
    net(torch.randn(8, sizes[0], generator=inputs)).sum().backward()
    grad = linears[0].weight.grad
    found["gradient"] = grad is not None and grad.abs().sum().item() > 0
    return found


def _outputs_hint(out, batch: int, out_size: int) -> str | None:
    """What is wrong with a network's output of shape (batch, out_size), or None."""
    out = np.asarray(out, dtype=float)
    if not np.all(np.isfinite(out)):
        return "the output holds NaN or inf values"
    row_sums, column_sums = np.exp(out).sum(axis=-1), np.exp(out).sum(axis=0)
    if np.allclose(row_sums, 1, atol=1e-4):
        return None
    if np.all(out >= 0) and np.allclose(out.sum(axis=-1), 1, atol=1e-4):
        return ("your outputs are probabilities (softmax); NLLLoss wants log-probabilities: "
                "end with torch.log_softmax(x, dim=-1) or nn.LogSoftmax(dim=-1)")
    if batch > 1 and np.allclose(column_sums, 1, atol=1e-4):
        return ("the log-softmax normalises over the batch (dim=0); normalise over the actions: "
                "dim=-1")
    return (f"exp(output) should sum to 1 over the actions, it sums to {row_sums[0]:.3g}: end "
            "with a log-softmax (nn.LogSoftmax(dim=-1)) after the last Linear layer")


def judge_student_net(got, expected, case) -> str | None:
    in_size, out_size, hidden_size = case["in_size"], case["out_size"], case["hidden_size"]
    sizes = f"StudentNet(in_size={in_size}, out_size={out_size}, hidden_size={hidden_size})"
    if got["class"] != "type":
        return f"pass the class itself (e.g. StudentNet), not {got['class']}"
    if not got["module"]:
        return (f"{sizes} is not a working torch module; subclass torch.nn.Module and call "
                "super().__init__() first in __init__")
    linears = got["linears"]
    if len(linears) < 2:
        return (f"{sizes} has {len(linears)} nn.Linear layer(s); it needs at least two (input "
                "-> hidden, hidden -> output). Hint: create them in __init__ as attributes, "
                "e.g. in an nn.Sequential, so that PyTorch finds their parameters")
    if linears[0][0] != in_size:
        return (f"{sizes}: the first Linear layer takes {linears[0][0]} inputs, it should take "
                f"in_size = {in_size}")
    if linears[-1][1] != out_size:
        return (f"{sizes}: the last Linear layer gives {linears[-1][1]} outputs, it should give "
                f"out_size = {out_size} (one score per action)")
    widths = sorted({out for _, out in linears[:-1]} | {inp for inp, _ in linears[1:]})
    if widths != [hidden_size]:
        return (f"{sizes}: the hidden layers have widths {widths}, they should all be "
                f"hidden_size = {hidden_size}")
    for batch in (6, 1):
        out = got["outputs"][str(batch)]
        if isinstance(out, str):
            return f"forward returned {out.strip('<>')}; return the output tensor"
        if np.shape(out) != (batch, out_size):
            return (f"{sizes}: input of shape ({batch}, {in_size}) gave output of shape "
                    f"{np.shape(out)}, expected ({batch}, {out_size})")
        hint = _outputs_hint(out, batch, out_size)
        if hint:
            return f"{sizes}, batch of {batch}: {hint}"
    if isinstance(got["unbatched"], str):
        return (f"{sizes} fails on one unbatched state of shape ({in_size},): "
                f"{got['unbatched']}. Hint: normalise with dim=-1, not dim=1; a policy calls the "
                "network on one state")
    if got["unbatched"] != [out_size]:
        return (f"{sizes}: one state of shape ({in_size},) gave output of shape "
                f"{tuple(got['unbatched'])}, expected ({out_size},)")
    if not got["nonlinearity"] > 1e-4:
        return (f"{sizes} is a linear function of its input: there is no ReLU between the "
                "Linear layers, so they collapse into one. Hint: apply torch.relu (or nn.ReLU) "
                "after every hidden Linear layer, not after the last one")
    if not got["gradient"]:
        return (f"{sizes}: no gradient reaches the first Linear layer; is it used in forward, "
                "and no .detach() or torch.no_grad() inside forward?")
    if got["squashing"]:
        return ("use ReLU for the hidden layers, as the homework does (found "
                f"{' and '.join(got['squashing'])})")
    return None


def hidden_student_net(rng: np.random.Generator) -> list[dict]:
    """Four networks of 2 to 8 inputs, 2 to 25 actions, 4 to 40 hidden units, seeded."""
    return [{"in_size": int(rng.integers(2, 9)), "out_size": int(rng.integers(2, 26)),
             "hidden_size": int(rng.integers(4, 41)), "seed": int(rng.integers(2**31))}
            for _ in range(4)]


declare(
    name="StudentNet", chapter=CHAPTER,
    call=call_student_net, expect=expect_nothing, judge=judge_student_net,
    shown=[{"in_size": 4, "out_size": 23, "hidden_size": 32, "seed": 0},
           {"in_size": 3, "out_size": 5, "hidden_size": 7, "seed": 0}],
    hidden=hidden_student_net, references=("Net",),
    passed=("StudentNet: shapes right, exp(output) sums to 1 over the actions, Linear layers "
            "with ReLU in between, on {cases} sizes."))


# --- the nearest action ----------------------------------------------------------------------
def call_nearest_action(nearest_action, case):
    """``nearest_action(actions, desired)`` for a case ``{"actions": [...], "desired": x,
    "array": whether actions come as a numpy array}``."""
    import numpy as np

    actions = list(case["actions"])
    return nearest_action(np.array(actions, dtype=float) if case["array"] else actions,
                          case["desired"])


def expect_nearest_action(case) -> int:
    return reference_nearest_action(case["actions"], case["desired"])


def judge_nearest_action(got, expected, case) -> str | None:
    actions, desired = case["actions"], case["desired"]
    if isinstance(expected, Raised):  # input a right function refuses
        what = "an empty list of actions" if not actions else "a NaN desired action"
        if isinstance(got, Raised):
            return None if got.kind == "ValueError" else (
                f"{what} raised {got.kind}: {got.message}; raise ValueError with a message that "
                "says what is wrong")
        hint = ("np.argmin of NaN distances silently returns 0: check np.isnan(desired_action) "
                "(or math.isfinite) first" if actions else "check len(actions) == 0 first")
        return (f"{what} should raise ValueError, but nearest_action returned {got!r}. "
                f"Hint: {hint}.")
    shown = np.round(np.asarray(actions, dtype=float), 4).tolist()
    where = f"nearest_action({shown if len(shown) <= 6 else 'MOTOR_COMMANDS'}, {desired:.6g})"
    if got is None:
        return "nearest_action returned None: did you forget `return`?"
    if not isinstance(got, int) or isinstance(got, bool):
        return (f"{where} returned {got!r} ({type(got).__name__}); return the index, an int "
                "(e.g. int(np.argmin(...)))")
    if got == expected:
        return None
    distances = np.abs(np.asarray(actions, dtype=float) - desired)
    hint = "Hint: the index of the smallest |actions[i] - desired_action|."
    if 0 <= got < len(actions) and np.isclose(distances[got], distances[expected]):
        hint = ("That is a tie, and on a tie the first index wins (np.argmin does that); the "
                "label must not depend on how the tie is broken by chance.")
    elif np.isclose(got, actions[expected]):
        hint = "You returned the command itself; return its index in the list."
    return f"{where}: expected index {expected}, got {got}. {hint}"


def _shown_nearest_action() -> list[dict]:
    rng = np.random.default_rng(0)
    spread = np.sign(rng.standard_normal(2000)) * 10 ** rng.uniform(-3, 2.2, 2000)
    commands = [float(c) for c in MOTOR_COMMANDS]
    desired = commands + spread.tolist() + [0.0, -1e6, 1e6, 70.0, -70.0]
    cases = [(commands, d, True) for d in desired]
    cases += [(commands, 0.05, False), (commands, -3.3, False)]
    cases += [([-2.0, -1.0, 0.0, 1.0, 2.0], d, False) for d in (0.5, -1.5, 1.5, -0.5, 3.0)]
    cases += [([3.0, 1.0, 1.0, 3.0], d, False) for d in (1.0, 2.0, 5.0, -4.0)]
    cases += [([7.5], 0.0, False), ([0.0, 10.0, -10.0], -5.0, True)]
    cases += [([], 1.0, False), (commands, float("nan"), True)]
    return [{"actions": a, "desired": float(d), "array": array} for a, d, array in cases]


def hidden_nearest_action(rng: np.random.Generator) -> list[dict]:
    """200 desired commands on the course's commands; 40 short lists with repeats and ties
    (integer commands, desired halfway between two of them half the time); the two inputs a
    right function refuses."""
    commands = [float(c) for c in MOTOR_COMMANDS]
    cases = [{"actions": commands, "desired": round(float(d), 4), "array": bool(rng.random() < .5)}
             for d in rng.uniform(-90, 90, 200)]
    for _ in range(40):
        actions = rng.integers(-5, 6, int(rng.integers(1, 8))).astype(float).tolist()
        desired = float(rng.integers(-6, 7)) + (0.5 if rng.random() < 0.5 else 0.0)
        cases.append({"actions": actions, "desired": desired, "array": bool(rng.random() < .5)})
    cases += [{"actions": [], "desired": 2.0, "array": False},
              {"actions": commands, "desired": float("nan"), "array": False}]
    return [cases[i] for i in rng.permutation(len(cases))]


declare(
    name="nearest_action", chapter=CHAPTER,
    call=call_nearest_action, expect=expect_nearest_action, judge=judge_nearest_action,
    shown=_shown_nearest_action(), hidden=hidden_nearest_action,
    references=("nearest_action",),
    passed=("nearest_action agrees with sbrlib.nearest_action on {cases} cases, ties and bad "
            "input included."))


# --- the trained network, handed in ------------------------------------------------------------
#: the file Chapter 4 saves its DAgger network to, beside the notebook
IMITATION_FILE = "imitation_net.pt"
#: the chapter's evaluation episodes of the normal robot (none of them trained on)
EVAL_SEEDS = range(100, 120)
#: of a case's 20 normal episodes, how many the handed-in network must balance
AT_LEAST = 16


@functools.lru_cache(maxsize=16)
def _balanced(saved: str, seeds: tuple[int, ...]) -> int | str:
    """How many of the normal robot's ``seeds`` the saved network balances, or what is wrong
    with its file."""
    net = read_saved_network({"bytes": saved}, IMITATION_FILE)
    if isinstance(net, str):
        return net
    return evaluate(NetworkPolicy(net), ROBOT_ID, seeds).success_count


def expect_imitation_net(case) -> dict:
    return {"at_least": AT_LEAST}


def judge_imitation_net(got, expected, case) -> str | None:
    if not isinstance(got, dict) or "bytes" not in got:
        return read_saved_network(got, IMITATION_FILE)
    balanced = _balanced(got["bytes"], tuple(case["seeds"]))
    if isinstance(balanced, str):
        return balanced
    if balanced < expected["at_least"]:
        return (f"the network in {IMITATION_FILE} balances {balanced} of {len(case['seeds'])} "
                f"normal episodes; at least {expected['at_least']} must stay up for all 800 "
                "steps. Hint: train it with DAgger's rounds, and save the trained network.")
    return None


def passed_imitation_net(cases, answers) -> str:
    counts = [(_balanced(got["bytes"], tuple(case["seeds"])), len(case["seeds"]))
              for case, got in zip(cases, answers, strict=True)]
    shown = ", ".join(f"{balanced} of {episodes}" for balanced, episodes in counts)
    return (f"imitation_net: the network in {IMITATION_FILE} balances {shown} normal episodes "
            f"(at least {AT_LEAST} of 20 must).")


def hidden_imitation_net(rng: np.random.Generator) -> list[dict]:
    """One case: 20 normal episodes drawn from :data:`sbrlib.core.seeds.GRADING`."""
    drawn = rng.choice(len(seeds.GRADING), size=20, replace=False)
    return [{"seeds": [seeds.GRADING[int(i)] for i in sorted(drawn)], "most": MOST_BYTES}]


declare(
    name="imitation_net", chapter=CHAPTER, file=IMITATION_FILE,
    call=call_saved_network, expect=expect_imitation_net, judge=judge_imitation_net,
    shown=[{"seeds": list(EVAL_SEEDS), "most": MOST_BYTES}],
    hidden=hidden_imitation_net, references=(), passed=passed_imitation_net, seconds=10.0)
