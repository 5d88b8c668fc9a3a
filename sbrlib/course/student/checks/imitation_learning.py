"""Chapter 4's exercises: the imitation network's class, the expert's command turned into the
index of the nearest of the network's actions, the expert's labelled states collected, and the
trained network the chapter saves, scored on the normal robot
(:mod:`sbrlib.course.student.checks.handed_in`); and the optional challenge, a network with a
tenth of the chapter's parameters that balances as well.

sbrlib's torch-backed references are imported by the functions that use them, so that importing
the checks (every chapter does) loads no torch."""

from __future__ import annotations

import functools
import math

import numpy as np

from sbrlib.core import seeds
from sbrlib.course.student.checks.compare import expect_nothing
from sbrlib.course.student.checks.exercise import Raised, declare
from sbrlib.course.student.checks.handed_in import declare_saved_network
from sbrlib.course.student.concepts import declare_concept
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.actions import nearest_action as reference_nearest_action
from sbrlib.envs.sensing import Features
from sbrlib.policies.pid import Pid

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


# --- the expert's labelled states -------------------------------------------------------------
def call_collect_expert_data(collect_fn, case):
    """What ``collect_fn(expert, env, episodes, seed, learner)`` collects on the case's short
    robot episodes (gymnasium's time limit at ``case["steps"]``; stepping on after an episode
    ended raises): ``{"features": rows, "labels": indices}``. The expert is sbrlib's Pid; the
    learner, where the case names one, an untrained seeded network's greedy policy."""
    import gymnasium
    import numpy as np

    import sbrlib  # noqa: F401 - registers the robot's env
    from sbrlib.policies.network_policies import NetworkPolicy
    from sbrlib.policies.networks import Net
    from sbrlib.policies.pid import Pid

    class EndsEpisodes(gymnasium.Wrapper):
        def reset(self, **kwargs):
            self.ended = False
            return self.env.reset(**kwargs)

        def step(self, action):
            if self.ended:
                raise RuntimeError("env.step after the episode ended: an episode ends when "
                                   "terminated or truncated is True; reset before the next")
            result = self.env.step(action)
            self.ended = result[2] or result[3]
            return result

    env = EndsEpisodes(gymnasium.make("sbrlib/SelfBalancingRobot-v0", harder=case["harder"],
                                      max_episode_steps=case["steps"]))
    learner = (None if case["learner"] is None else
               NetworkPolicy(Net(4, 23, 8, 1, seed=case["learner"])))
    data = collect_fn(Pid(), env, case["episodes"], case["seed"], learner)
    return {"features": np.asarray(data.features, dtype=float).tolist(),
            "labels": np.asarray(data.labels).tolist()}


def expect_collect_expert_data(case) -> dict:
    from sbrlib.learners.imitation import collect

    return call_collect_expert_data(collect, case)


def _collect_with(expert, env, episodes, seed, learner=None, *, after_step=False,
                  learner_labels=False, expert_drives=False, no_reset=False, one_seed=False):
    """sbrlib's collect with one typical mistake switched on (none: collect's very states and
    labels), played through :func:`call_collect_expert_data` for the judge to name the mistake
    by."""
    from sbrlib.learners.imitation import LabelledStates

    features, rows, labels = Features(), [], []
    for i in range(episodes):
        observation, _ = env.reset(seed=seed + (0 if one_seed else i))
        if not no_reset:
            for policy in (expert, features, learner):
                if policy is not None:
                    policy.reset()
        done = False
        while not done:
            if not after_step:
                rows.append(features(observation))
            command = expert(observation)
            driven = command if learner is None or expert_drives else learner(observation)
            labels.append(reference_nearest_action(MOTOR_COMMANDS,
                                                   driven if learner_labels else command))
            observation, _, terminated, truncated, _ = env.step(driven)
            if after_step:
                rows.append(features(observation))
            done = terminated or truncated
    return LabelledStates(np.asarray(rows, dtype=np.float32), np.asarray(labels))


def _same_states(got: dict, want: dict) -> bool:
    """Whether two collections' answers hold the same labels and, to float32's precision, the
    same features."""
    return (got.get("labels") == want["labels"]
            and np.shape(got.get("features")) == np.shape(want["features"])
            and np.allclose(got["features"], want["features"], rtol=0, atol=1e-5))


_COLLECTING = (  # (a collection with this mistake, what the hint says)
    ({"after_step": True}, "Record the features of the observation the expert labels, before "
                           "env.step, not of the one it returns."),
    ({"learner_labels": True}, "Label every state with the expert's command, also when the "
                               "learner drives: the expert says what it would have done."),
    ({"expert_drives": True}, "When a learner is given it drives: step the env with the "
                              "learner's command, and label with the expert's."),
    ({"no_reset": True}, "Reset the expert and the Features at the start of every episode: "
                         "both remember the previous error and its integral."),
    ({"one_seed": True}, "Episode i starts from env.reset(seed=seed + i), so that no two "
                         "episodes are the same."),
)


def judge_collect_expert_data(got, expected, case) -> str | None:
    if _same_states(got, expected):
        return None
    rows, labels = got.get("features"), got.get("labels")
    where = (f"on {case['episodes']} episodes of at most {case['steps']} steps from seed "
             f"{case['seed']}" + ("" if case["learner"] is None else ", a learner driving"))
    if np.shape(rows) != (len(labels), 4):
        return (f"{where}: expected features of shape (N, 4) and N labels, got "
                f"{np.shape(rows)} and {len(labels)} labels. Hint: one row and one label for "
                "every step, LabelledStates(features, labels).")
    for mistake, hint in _COLLECTING:
        if _same_states(got, call_collect_expert_data(
                functools.partial(_collect_with, **mistake), case)):
            return f"{where}: {hint}"
    return (f"{where}: expected {len(expected['labels'])} labelled states (labels starting "
            f"{expected['labels'][:5]}), got {len(labels)} (starting {labels[:5]}). Hint: for "
            "every step, features(observation) and nearest_action(MOTOR_COMMANDS, "
            "expert(observation)), then step with the driver's command.")


def hidden_collect_expert_data(rng: np.random.Generator) -> list[dict]:
    """Three cases: 2 or 3 episodes of 20 to 60 steps on either robot from a seed in
    :data:`sbrlib.core.seeds.GRADING`, the second and third with a learner driving."""
    return [{"episodes": int(rng.integers(2, 4)), "steps": int(rng.integers(20, 61)),
             "seed": int(rng.integers(seeds.GRADING.start, seeds.GRADING.stop - 10)),
             "harder": bool(rng.integers(2)),
             "learner": None if k == 0 else int(rng.integers(0, 1000))} for k in range(3)]


declare(
    name="collect_expert_data", chapter=CHAPTER,
    call=call_collect_expert_data, expect=expect_collect_expert_data,
    judge=judge_collect_expert_data,
    shown=[{"episodes": 2, "steps": 30, "seed": 0, "harder": False, "learner": None},
           {"episodes": 3, "steps": 40, "seed": 5, "harder": True, "learner": 1}],
    hidden=hidden_collect_expert_data, references=("collect",),
    passed="collect_expert_data: every state, feature and label matches sbrlib's collect, with "
           "the expert and with a learner driving.")


# --- the training loop -------------------------------------------------------------------------
def call_train_network(train_fn, case):
    """What ``train_fn(net, data, config, seed)`` does to a seeded ``Net(4, 23, 16, 1)`` on the
    case's synthetic labelled states (features drawn from its seed, each labelled by a fixed
    linear rule, so that a network can learn them): the losses it returns, and, measured after
    it, the network's label-smoothed and plain losses on all the data."""
    import numpy as np
    import torch

    from sbrlib.learners.imitation import Config, LabelledStates
    from sbrlib.policies.networks import Net

    rng = np.random.default_rng(case["seed"])
    features = rng.normal(size=(case["states"], 4)).astype(np.float32)
    labels = (features @ rng.normal(size=(4, 23))).argmax(axis=1)
    config = Config(lr=case["lr"], batch_size=case["batch_size"],
                    label_smoothing=case["label_smoothing"],
                    loss_threshold=case["loss_threshold"], max_epochs=case["max_epochs"])
    torch.manual_seed(case["seed"])
    net = Net(4, 23, 16, 1, seed=case["seed"])
    losses = train_fn(net, LabelledStates(features, labels), config, case["seed"])
    x, y = torch.from_numpy(features), torch.from_numpy(labels)
    with torch.no_grad():
        scores = net(x)
        smoothed = torch.nn.functional.cross_entropy(
            scores, y, label_smoothing=case["label_smoothing"])
        plain = torch.nn.functional.cross_entropy(scores, y)
    return {"losses": [float(loss) for loss in losses], "smoothed": float(smoothed),
            "plain": float(plain)}


def expect_train_network(case) -> dict:
    from sbrlib.learners.imitation import fit

    return call_train_network(lambda net, data, config, seed: fit(net, data, config, seed=seed),
                              case)


def judge_train_network(got, expected, case) -> str | None:
    losses, want = got["losses"], expected["losses"]
    threshold, most = case["loss_threshold"], case["max_epochs"]
    where = (f"on {case['states']} states, lr {case['lr']:g}, batches of {case['batch_size']}, "
             f"threshold {threshold:g}, at most {most} epochs")
    if not losses:
        return f"{where}: it returned no losses. Hint: return the mean loss of every epoch."
    if len(losses) > most:
        return f"{where}: it trained {len(losses)} epochs. Hint: at most config.max_epochs."
    if any(loss < threshold for loss in losses[:-1]):
        first = next(i for i, loss in enumerate(losses) if loss < threshold)
        return (f"{where}: epoch {first + 1}'s mean loss {losses[first]:.3f} was below the "
                "threshold, but training went on. Hint: stop after the first epoch whose mean "
                "loss is below config.loss_threshold.")
    if len(losses) < most and losses[-1] >= threshold:
        return (f"{where}: it stopped after {len(losses)} epochs at a loss of {losses[-1]:.3f}, "
                "above the threshold. Hint: go on until an epoch's mean loss is below "
                "config.loss_threshold, or config.max_epochs epochs.")
    from sbrlib.learners.imitation import loss_floor

    floor = loss_floor(case["label_smoothing"])
    if case["label_smoothing"] > 0 and min(losses) < floor - 1e-6:
        return (f"{where}: a loss of {min(losses):.3f}, below {floor:.3f}, the least a "
                "label-smoothed loss can be. Hint: torch.nn.CrossEntropyLoss("
                "label_smoothing=config.label_smoothing).")
    if not 0.5 < losses[0] / want[0] < 2:
        return (f"{where}: the first epoch's loss is {losses[0]:.3f}, sbrlib's fit gives "
                f"{want[0]:.3f}. Hint: an epoch's loss is the mean over its states, each batch's "
                "loss weighted by its size, not their sum.")
    if got["smoothed"] > expected["smoothed"] + 0.25 * (math.log(23) - expected["smoothed"]):
        return (f"{where}: after training the network's loss is {got['smoothed']:.3f}, sbrlib's "
                f"fit gets it to {expected['smoothed']:.3f}. Hint: for every batch, "
                "optimizer.zero_grad(), loss.backward(), optimizer.step(), with Adam at "
                "config.lr over batches of config.batch_size in a shuffled order.")
    return None


def hidden_train_network(rng: np.random.Generator) -> list[dict]:
    """Three cases of 200 to 600 synthetic states: Adam's lr in [3e-3, 2e-2], batches of 32 to
    128; first a strong label smoothing (0.3 to 0.6, whose floor a plain loss falls below) and
    no threshold, 12 epochs; then no smoothing and a little (0.02 to 0.1), each with a threshold
    that sbrlib's fit reaches within 60 epochs."""
    from sbrlib.learners.imitation import loss_floor

    cases = []
    for k in range(3):
        smoothing = (round(float(rng.uniform(0.3, 0.6)), 3), 0.0,
                     round(float(rng.uniform(0.02, 0.1)), 3))[k]
        cases.append({"seed": int(rng.integers(0, 2**31)), "states": int(rng.integers(200, 601)),
                      "lr": round(float(rng.uniform(3e-3, 2e-2)), 4),
                      "batch_size": int(rng.integers(32, 129)), "label_smoothing": smoothing,
                      "loss_threshold": (0.0 if k == 0 else
                                         round(loss_floor(smoothing) + float(rng.uniform(1.0, 1.5)),
                                               3)),
                      "max_epochs": 12 if k == 0 else 60})
    return cases


declare(
    name="train_network", chapter=CHAPTER,
    call=call_train_network, expect=expect_train_network, judge=judge_train_network,
    shown=[{"seed": 1, "states": 400, "lr": 0.01, "batch_size": 64, "label_smoothing": 0.05,
            "loss_threshold": 1.5, "max_epochs": 60},
           {"seed": 2, "states": 300, "lr": 0.01, "batch_size": 50, "label_smoothing": 0.5,
            "loss_threshold": 0.0, "max_epochs": 12}],
    hidden=hidden_train_network, references=("fit",),
    passed="train_network: it stops at the threshold or the epoch limit, its losses are "
           "epoch means of the label-smoothed loss, and it trains the network as far as "
           "sbrlib's fit.")


# --- a DAgger round ------------------------------------------------------------------------------
def call_dagger_round(round_fn, case):
    """What ``round_fn(net, data, env, config, k)`` does, on the case's short normal-robot
    episodes, to a seeded ``Net(4, 23, 8, 1)`` trained by nothing yet and to a data set of one
    expert episode: the labels of the data it returns, and the network's loss on that data after
    the round."""
    import gymnasium
    import torch

    import sbrlib  # noqa: F401 - registers the robot's env
    from sbrlib.learners.imitation import Config, collect
    from sbrlib.policies.networks import Net
    from sbrlib.policies.pid import Pid

    env = gymnasium.make("sbrlib/SelfBalancingRobot-v0", max_episode_steps=case["steps"])
    config = Config(seed=case["seed"], dagger_episodes=case["episodes"], batch_size=64,
                    max_epochs=case["max_epochs"], loss_threshold=0.0)
    net = Net(4, 23, 8, 1, seed=case["init"])
    start = collect(Pid(), env, 1, case["seed"])
    data = round_fn(net, start, env, config, case["round"])

    def loss(states):
        with torch.no_grad():
            return float(torch.nn.functional.cross_entropy(
                net(torch.as_tensor(states.features)), torch.as_tensor(states.labels)))

    return {"labels": [int(label) for label in data.labels], "loss": loss(data)}


def _dagger_by_hand(net, data, env, config, k, expert_drives=False, replaces=False,
                    round_seed=True, refits=True, fits_new_only=False):
    """DAgger's round ``k`` with one typical mistake switched on (none: what sbrlib's
    dagger_round does), for the judge to name the mistake by."""
    from sbrlib.learners.imitation import collect, fit
    from sbrlib.policies.network_policies import NetworkPolicy

    seed = config.seed + (1000 * k if round_seed else 0)
    learner = None if expert_drives else NetworkPolicy(net)
    new = collect(Pid(), env, config.dagger_episodes, seed, learner=learner)
    data = new if replaces else data + new
    if refits:
        fit(net, new if fits_new_only else data, config, seed=seed)
    return data


def expect_dagger_round(case) -> dict:
    from sbrlib.learners.imitation import dagger_round

    return call_dagger_round(dagger_round, case)


_ROUNDS = (  # (a round with this mistake, what the hint says)
    ({"expert_drives": True}, "In a DAgger round the learner drives: collect with "
                              "learner=NetworkPolicy(net), the expert only labels."),
    ({"replaces": True}, "Aggregate: the round returns the data so far with the new states "
                         "added (data + new), not the new states alone."),
    ({"round_seed": False}, "Round k plays its episodes from seed config.seed + 1000 * k, so that "
                            "no round repeats another's."),
)


def judge_dagger_round(got, expected, case) -> str | None:
    where = (f"round {case['round']}, {case['episodes']} episodes of at most {case['steps']} "
             f"steps from config.seed {case['seed']}")
    if got["labels"] != expected["labels"]:
        for mistake, hint in _ROUNDS:
            if got["labels"] == call_dagger_round(functools.partial(_dagger_by_hand, **mistake),
                                                  case)["labels"]:
                return f"{where}: {hint}"
        return (f"{where}: expected {len(expected['labels'])} labelled states, got "
                f"{len(got['labels'])}. Hint: collect the round's episodes with the learner "
                "driving, add them to the data, refit, return the data.")
    if math.isclose(got["loss"], expected["loss"], abs_tol=1e-6):
        return None  # refitted as sbrlib refits
    untrained, new_only = (call_dagger_round(functools.partial(_dagger_by_hand, **mistake),
                                             case)["loss"]
                           for mistake in ({"refits": False}, {"fits_new_only": True}))
    if math.isclose(got["loss"], new_only, abs_tol=1e-6):
        return (f"{where}: the data are right, but the network was refitted on the round's new "
                "states alone. Hint: refit it on all the data, the old and the new.")
    if got["loss"] > untrained - 0.5 * (untrained - expected["loss"]):
        return (f"{where}: the data are right, but the network's loss on them is "
                f"{got['loss']:.3f} after the round ({untrained:.3f} before; refitting gets it to "
                f"{expected['loss']:.3f}). Hint: refit the network on all the data, seed "
                "config.seed + 1000 * k.")
    return None


def hidden_dagger_round(rng: np.random.Generator) -> list[dict]:
    """Two cases: round 1 to 3 of 2 or 3 learner episodes of 30 to 60 steps from a seed in
    :data:`sbrlib.core.seeds.GRADING`, a network drawn from its own seed, 40 epochs."""
    return [{"seed": int(rng.integers(seeds.GRADING.start, seeds.GRADING.stop - 10_000)),
             "round": int(rng.integers(1, 4)), "episodes": int(rng.integers(2, 4)),
             "steps": int(rng.integers(30, 61)), "init": int(rng.integers(0, 1000)),
             "max_epochs": 40} for _ in range(2)]


declare(
    name="dagger_round", chapter=CHAPTER,
    call=call_dagger_round, expect=expect_dagger_round, judge=judge_dagger_round,
    shown=[{"seed": 0, "round": 1, "episodes": 2, "steps": 40, "init": 3, "max_epochs": 40},
           {"seed": 7, "round": 2, "episodes": 3, "steps": 50, "init": 4, "max_epochs": 40}],
    hidden=hidden_dagger_round, references=("train", "dagger_round"),
    passed="dagger_round: the learner drives, the expert labels, the data grow by the round's "
           "states and the network is refitted on all of them.")


# --- the trained network, handed in ------------------------------------------------------------
#: the file Chapter 4 saves its DAgger network to, beside the notebook
IMITATION_FILE = "imitation_net.pt"
#: the chapter's evaluation episodes of the normal robot (none of them trained on)
EVAL_SEEDS = range(100, 120)
#: of a case's 20 normal episodes, how many the handed-in network must balance
AT_LEAST = 16


declare_saved_network(
    name="imitation_net", chapter=CHAPTER, file=IMITATION_FILE, harder=False, at_least=AT_LEAST,
    shown_seeds=EVAL_SEEDS, hint="train it with DAgger's rounds, and save the trained network.")


# --- the optional challenge --------------------------------------------------------------------
#: the file of the challenge's network, beside the notebook
SMALL_FILE = "small_imitation_net.pt"
#: the most parameters (weights and biases) it may have: a tenth of the chapter's network's 1975
MOST_PARAMETERS = 200
#: of a case's 20 normal episodes, how many it must balance
SMALL_AT_LEAST = 18

declare_saved_network(
    name="small_imitation_net", chapter=CHAPTER, file=SMALL_FILE, harder=False,
    at_least=SMALL_AT_LEAST, shown_seeds=EVAL_SEEDS, most_parameters=MOST_PARAMETERS,
    made_by="small_network", challenge=True,
    hint="the parameters are mostly the last layer's, one row per command: how narrow can the "
         "hidden layers be, and what else does a small network need to fit the expert?")


# --- concept questions ---------------------------------------------------------------------------
declare_concept(
    name="geometric_commands", chapter=CHAPTER,
    question=("Why are the 23 motor commands spaced geometrically, not evenly over "
              "[-70, 70]?"),
    choices=[
        ("The expert's commands span several decades: mostly tiny corrections, and commands "
         "more than a hundred times larger while it catches the first lean.", True,
         "Evenly spaced commands would label nearly every state 0 (the table's middle column), "
         "and the labels would not say what the expert does; geometric steps are fine near 0 and "
         "still reach 70."),
        ("The motor accepts only those speeds.", False,
         "The motor takes any speed in [-70, 70]; the list is the classifier's choice."),
        ("Fewer commands make the network smaller.", False,
         "Both lists have 23 commands: the spacing, not the count, is the difference."),
    ])

declare_concept(
    name="judged_by_balancing", chapter=CHAPTER,
    question="A network's training loss is low. How does the chapter judge whether it is good?",
    choices=[
        ("By how many episodes it balances on seeds no training used.", True,
         "The loss is measured on the expert's states; the network drives into states of its "
         "own, and balancing for 800 steps there is the goal (evaluate's success_count on "
         "EVAL_SEEDS)."),
        ("By its loss on the training data: below 0.3 it balances.", False,
         "A loss is not a balance: the network with the lower loss need not balance more "
         "episodes, and the chapter scores every network by its episodes."),
        ("By how close its weights are to the expert's gains.", False,
         "The network's weights and the PID's gains are different things; only what the robot "
         "does can compare them."),
    ])
