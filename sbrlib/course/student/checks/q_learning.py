"""Chapter 6's exercises: the omni robot's body velocity from its wheel speeds; the report's
Q-learning in steps (one update, an epsilon-greedy action, the loop around them) and the table it
trains, handed in; the training loop of the steps-to-catch regression; and the optional challenge,
a table of the same states that catches the moving ball faster than the chapter's."""

from __future__ import annotations

import io

import numpy as np

from sbrlib.core import seeds
from sbrlib.core.episode import evaluate
from sbrlib.course.student.checks.compare import preview
from sbrlib.course.student.checks.exercise import declare
from sbrlib.course.student.checks.handed_in import declare_handed_in
from sbrlib.course.student.concepts import declare_concept
from sbrlib.learners.qlearning import Config
from sbrlib.learners.qlearning import epsilon_greedy as reference_epsilon_greedy
from sbrlib.learners.qlearning import q_update as reference_q_update
from sbrlib.policies.tables import TablePolicy
from sbrlib.registration import BALL_CHASE_ID
from sbrlib.worlds.omni import ACTIONS, PARAMS
from sbrlib.worlds.omni import body_velocity as reference_body_velocity

CHAPTER = "06_q_learning"


# --- the body velocity -------------------------------------------------------------------------
def call_body_velocity(body_velocity, case):
    """``body_velocity(wheel_speeds)`` for a case ``{"wheels": [u0, u1, u2]}``."""
    import numpy as np

    return body_velocity(np.array(case["wheels"], dtype=float))


def expect_body_velocity(case) -> np.ndarray:
    return reference_body_velocity(np.array(case["wheels"], dtype=float))


def judge_body_velocity(got, expected, case) -> str | None:
    if got is None:
        return "body_velocity returned None: did you forget `return`?"
    got, want = np.asarray(got, dtype=float), np.asarray(expected)
    if got.shape != (3,):
        return f"return the three numbers (vx, vy, omega), got shape {got.shape}"
    if np.allclose(got, want, atol=1e-9):
        return None
    hint = ("Hint: solve s * u_i = -sin(a_i) vx + cos(a_i) vy + L omega for the three wheels, "
            f"with s = {PARAMS.wheel_speed_scale} m/s, L = {PARAMS.wheel_distance} m and a_i = 0, "
            "120, 240 degrees.")
    if np.allclose(got, -want, atol=1e-9):
        hint = "Every sign is flipped: positive wheel speeds turn the robot counter-clockwise."
    elif np.allclose(got * PARAMS.wheel_speed_scale, want, atol=1e-9):
        hint = (f"Off by the wheel-speed scale: speed 1 moves a rim at "
                f"{PARAMS.wheel_speed_scale} m/s.")
    elif np.allclose(got[[1, 0, 2]], want, atol=1e-9):
        hint = "vx and vy are swapped: vx is forward (along the heading), vy to the left."
    elif np.allclose(got[:2], want[:2], atol=1e-9):
        ratio = got[2] / want[2] if abs(want[2]) > 1e-9 else float("nan")
        hint = (f"vx and vy are right but omega is off by a factor {ratio:.3g}: omega = s (u0 + "
                f"u1 + u2) / (3 L), L = {PARAMS.wheel_distance} m.")
    return (f"wheel speeds {np.round(case['wheels'], 3).tolist()}: expected (vx, vy, omega) = "
            f"{np.round(want, 4).tolist()}, got {np.round(got, 4).tolist()}. {hint}")


def hidden_body_velocity(rng: np.random.Generator) -> list[dict]:
    """60 wheel speeds, each uniform in [-1, 1]."""
    return [{"wheels": np.round(wheels, 4).tolist()} for wheels in rng.uniform(-1, 1, (60, 3))]


_WHEELS = [list(action) for action in ACTIONS]
_WHEELS += np.random.default_rng(0).uniform(-1, 1, size=(200, 3)).tolist()

declare(
    name="body_velocity", chapter=CHAPTER,
    call=call_body_velocity, expect=expect_body_velocity, judge=judge_body_velocity,
    shown=[{"wheels": wheels} for wheels in _WHEELS], hidden=hidden_body_velocity,
    references=("body_velocity",),
    passed=("body_velocity agrees with sbrlib.worlds.omni.body_velocity on {cases} wheel "
            "speeds, all 27 actions included."))


# --- the Q-learning update -----------------------------------------------------------------------
_STEP = ("state", "action", "reward", "next_state", "terminated", "alpha", "gamma")


def call_q_update(q_update, case):
    """The table after ``q_update(q, state, action, reward, next_state, terminated, alpha,
    gamma)`` on a copy of the case's table, and whether the call returned a table."""
    import numpy as np

    q = np.array(case["q"], dtype=float)
    returned = q_update(q, *(case[key] for key in ("state", "action", "reward", "next_state",
                                                   "terminated", "alpha", "gamma")))
    return {"q": q, "returns_a_table": isinstance(returned, np.ndarray)}


def expect_q_update(case) -> dict:
    q = np.array(case["q"], dtype=float)
    reference_q_update(q, *(case[key] for key in _STEP))
    return {"q": q, "returns_a_table": False}


def judge_q_update(got, expected, case) -> str | None:
    q, after, want = (np.array(table, dtype=float)
                      for table in (case["q"], got["q"], expected["q"]))
    s, a, r, s2, terminated, alpha, gamma = (case[key] for key in _STEP)
    if after.shape == want.shape and np.allclose(after, want, atol=1e-9):
        return None
    where = (f"Q = {np.round(q, 3).tolist()}, s = {s}, a = {a}, r = {r:.3g}, s' = {s2}, "
             f"terminated = {terminated}, alpha = {alpha:.3g}, gamma = {gamma:.3g}")
    if after.shape != q.shape:
        return f"with {where}: the table changed its shape to {after.shape}"
    if np.array_equal(after, q):
        hint = ("the table did not change: update q[state, action] in place (q[s, a] += ...)"
                + (", do not return a new table" if got["returns_a_table"] else ""))
    else:
        changed = np.argwhere(~np.isclose(after, q))
        bootstrap = r + gamma * q[s2].max()
        if len(changed) > 1 or (len(changed) == 1 and tuple(changed[0]) != (s, a)):
            hint = "only Q[state, action] may change"
        elif terminated and np.isclose(after[s, a], q[s, a] + alpha * (bootstrap - q[s, a])):
            hint = ("after a terminal step nothing follows: the target is just r, without "
                    "gamma * max Q[s']")
        elif np.isclose(after[s, a], q[s, a] + alpha * (r + gamma * q[s2, a] - q[s, a])):
            hint = ("the target uses the best next action, max over a' of Q[s', a'], not "
                    "Q[s', a] of the action just taken")
        elif np.isclose(after[s, a], r + (0 if terminated else gamma * q[s2].max())):
            hint = ("you set Q[s, a] to the target; move it only a step alpha of the way: "
                    "Q[s, a] += alpha * (target - Q[s, a])")
        else:
            hint = ("Q[s, a] += alpha * (target - Q[s, a]) with target = r + gamma * max(Q[s']) "
                    "(just r if terminated)")
    return (f"with {where}: expected Q[{s}, {a}] = {want[s, a]:.6g}, got {after[s, a]:.6g}. "
            f"Hint: {hint}.")


def _random_updates(rng: np.random.Generator, count: int) -> list[dict]:
    return [{"q": np.round(rng.normal(size=(6, 4)), 4).tolist(), "state": int(rng.integers(6)),
             "action": int(rng.integers(4)), "reward": round(float(rng.normal()), 4),
             "next_state": int(rng.integers(6)), "terminated": bool(rng.random() < 0.3),
             "alpha": round(float(rng.uniform(0.05, 1)), 4),
             "gamma": round(float(rng.uniform(0, 1)), 4)} for _ in range(count)]


def _update(q, *step) -> dict:
    return {"q": q, **dict(zip(_STEP, step, strict=True))}


declare(
    name="q_update", chapter=CHAPTER,
    call=call_q_update, expect=expect_q_update, judge=judge_q_update,
    shown=[_update([[0.0, 0.0], [1.0, 3.0]], 0, 1, -1.0, 1, False, 0.5, 0.9),
           _update([[0.0, 0.0], [1.0, 3.0]], 0, 1, 10.0, 1, True, 0.5, 0.9),
           _update([[2.0, -1.0], [-4.0, -2.0]], 1, 0, -0.01, 1, False, 0.1, 0.99),
           *_random_updates(np.random.default_rng(1), 30)],
    hidden=lambda rng: _random_updates(rng, 30), references=("q_update",),
    passed=("q_update agrees with sbrlib.learners.qlearning.q_update on {cases} updates, "
            "terminal steps included."))


# --- the epsilon-greedy action -------------------------------------------------------------------
def call_epsilon_greedy(epsilon_greedy, case):
    """``case["draws"]`` actions of ``epsilon_greedy(q_row, epsilon, rng)``, one generator
    ``numpy.random.default_rng(case["seed"])`` for all of them."""
    import numpy as np

    rng, q_row = np.random.default_rng(case["seed"]), np.array(case["q_row"], dtype=float)
    return [int(epsilon_greedy(q_row, case["epsilon"], rng)) for _ in range(case["draws"])]


def expect_epsilon_greedy(case) -> list[int]:
    return call_epsilon_greedy(reference_epsilon_greedy, case)


def judge_epsilon_greedy(got, expected, case) -> str | None:
    if got == expected:
        return None
    q_row, epsilon = np.array(case["q_row"]), case["epsilon"]
    where = (f"q_row = {np.round(q_row, 3).tolist()}, epsilon = {epsilon}, "
             f"{case['draws']} draws from rng = np.random.default_rng({case['seed']})")
    greedy = int(q_row.argmax())
    share = np.mean([action == greedy for action in got])
    if any(not 0 <= action < len(q_row) for action in got):
        hint = f"an action index must be in [0, {len(q_row) - 1}]"
    elif epsilon == 0 and len(set(got)) == 1 and q_row[got[0]] == q_row.max():
        hint = ("of the tied best actions take the first, as np.argmax does (the chapter's "
                "tables start at zeros, all tied)")
    elif epsilon == 0:
        hint = "with epsilon 0 every action is the greedy one, the largest Q: q_row.argmax()"
    elif epsilon < 0.5 and share < 0.5:
        hint = ("the random action comes with probability epsilon (rng.random() < epsilon), "
                "the greedy one with 1 - epsilon")
    else:
        hint = ("draw u = rng.random() first; if u < epsilon the action is "
                "rng.integers(len(q_row)), any of them, else q_row.argmax(): the draws in "
                "that order make your table the same as sbrlib's")
    return (f"with {where}: expected the actions {preview(expected)}, got {preview(got)}. "
            f"Hint: {hint}.")


def _exploration_cases(rng: np.random.Generator, count: int) -> list[dict]:
    """``count`` runs of 100 draws on rows of 2 to 27 values, epsilon 0, 1 or in (0, 0.5),
    every third row with its largest value tied (a fresh table is all ties)."""
    cases = []
    for k in range(count):
        q_row = np.round(rng.normal(size=int(rng.integers(2, 28))), 3)
        if k % 3 == 0:
            q_row[rng.choice(len(q_row), 2, replace=False)] = q_row.max() + 1
        cases.append({"q_row": q_row.tolist(), "seed": int(rng.integers(0, 2**31)),
                      "epsilon": round(float(rng.choice([0.0, rng.uniform(0.01, 0.5), 1.0])),
                                       3), "draws": 100})
    return cases


declare(
    name="epsilon_greedy", chapter=CHAPTER,
    call=call_epsilon_greedy, expect=expect_epsilon_greedy, judge=judge_epsilon_greedy,
    shown=[{"q_row": [0.0, 2.0, 1.0], "epsilon": 0.0, "seed": 0, "draws": 20},
           {"q_row": [0.0] * 27, "epsilon": 0.0, "seed": 0, "draws": 20},
           {"q_row": [0.5, -1.0, 3.0, 3.0], "epsilon": 0.1, "seed": 1, "draws": 200},
           {"q_row": [0.0] * 27, "epsilon": 1.0, "seed": 2, "draws": 200},
           *_exploration_cases(np.random.default_rng(3), 6)],
    hidden=lambda rng: _exploration_cases(rng, 8), references=("epsilon_greedy",),
    passed=("epsilon_greedy draws the same actions as sbrlib.learners.qlearning.epsilon_greedy "
            "in {cases} runs, epsilon 0 and 1 and ties included."))


# --- the Q-learning loop -------------------------------------------------------------------------
def call_train_table(train_table, case):
    """``train_table(env, config)`` on the fixed ball, episodes cut at ``case["steps"]`` steps
    (a bearing grid of ``case["bearings"]`` sectors, near or far): the table it returns and its
    episodes' lengths."""
    import gymnasium
    import numpy as np

    import sbrlib  # noqa: F401 - registers the ball chase
    from sbrlib.learners.qlearning import Config
    from sbrlib.policies.discretisers import BearingDistance

    env = gymnasium.make("sbrlib/BallChase-v0", max_episode_steps=case["steps"])
    config = Config(BearingDistance(bearings=case["bearings"], distance_edges=(0.5,)),
                    episodes=case["episodes"], seed=case["seed"], lr=case["lr"],
                    gamma=case["gamma"], epsilon_decay=case["decay"])
    q, lengths = train_table(env, config)
    return {"q": np.asarray(q, dtype=float), "lengths": [int(n) for n in lengths]}


def expect_train_table(case) -> dict:
    from sbrlib.learners.qlearning import train

    def reference(env, config):
        policy, log = train(lambda: env, config, progress=False)
        return policy.q, log.lengths

    return call_train_table(reference, case)


def judge_train_table(got, expected, case) -> str | None:
    q, want = np.array(got["q"], dtype=float), np.array(expected["q"])
    lengths, want_lengths = got["lengths"], expected["lengths"]
    where = (f"{case['episodes']} episodes of at most {case['steps']} steps from config.seed "
             f"{case['seed']}, alpha {case['lr']}, gamma {case['gamma']}, epsilon decay "
             f"{case['decay']}")
    if q.shape != want.shape:
        return (f"{where}: the table has shape {q.shape}, expected {want.shape} (states x "
                "actions). Hint: np.zeros((config.discretiser.n_states, env.action_space.n)).")
    if lengths == want_lengths and np.allclose(q, want, atol=1e-9):
        return None
    if len(lengths) != len(want_lengths):
        return (f"{where}: {len(lengths)} episode lengths, expected one per episode, "
                f"{len(want_lengths)}.")
    if not q.any():
        return f"{where}: the table is all zeros. Hint: call updater on every step."
    if lengths[0] != want_lengths[0]:
        return (f"{where}: the first episode lasts {lengths[0]} steps, expected "
                f"{want_lengths[0]}. Hint: episode i starts from env.reset(seed=config.seed + "
                "i); one rng = np.random.default_rng(config.seed), made before the loop, for "
                "every explorer(q[state], epsilon, rng); epsilon starts at "
                "config.epsilon_start.")
    if np.allclose(q, expect_train_table({**case, "decay": 1.0})["q"], atol=1e-9):
        return (f"{where}: your table is the one of an epsilon that never decays. Hint: after "
                "every episode epsilon = max(config.epsilon_decay * epsilon, "
                "config.epsilon_min).")
    return (f"{where}: the table differs from sbrlib's by up to {np.abs(q - want).max():.3g}"
            + ("" if lengths == want_lengths else
               f", the episodes last {preview(lengths)} steps, expected {preview(want_lengths)}")
            + ". Hint: updater(q, state, action, reward, next_state, terminated, config.lr, "
            "config.gamma) after every step, with terminated alone (an episode cut off at its "
            "time limit, truncated, is not terminal: the ball is still there), then state = "
            "next_state; after every episode epsilon = max(config.epsilon_decay * epsilon, "
            "config.epsilon_min).")


def hidden_train_table(rng: np.random.Generator) -> list[dict]:
    """Three runs of 4 to 8 episodes cut at 40 to 150 steps, on 4 to 12 bearing sectors, from
    seeds of their own, epsilon decaying by 0.3 to 0.9 a episode."""
    return [{"steps": int(rng.integers(40, 151)), "bearings": int(rng.choice([4, 8, 12])),
             "episodes": int(rng.integers(4, 9)), "seed": int(rng.integers(0, 2**31)),
             "lr": round(float(rng.uniform(0.05, 0.9)), 3),
             "gamma": round(float(rng.uniform(0.8, 0.999)), 3),
             "decay": round(float(rng.uniform(0.3, 0.9)), 3)} for _ in range(3)]


declare(
    name="train_table", chapter=CHAPTER,
    call=call_train_table, expect=expect_train_table, judge=judge_train_table,
    shown=[{"steps": 60, "bearings": 4, "episodes": 5, "seed": 7, "lr": 0.5, "gamma": 0.9,
            "decay": 0.5},
           {"steps": 150, "bearings": 12, "episodes": 8, "seed": 7, "lr": 0.5,
            "gamma": 0.9, "decay": 0.5},
           {"steps": 300, "bearings": 12, "episodes": 4, "seed": 11, "lr": 0.1,
            "gamma": 0.99, "decay": 0.7}],
    hidden=hidden_train_table, references=("train",), seconds=60.0,
    passed=("train_table: the same episodes and the same table as "
            "sbrlib.learners.qlearning.train in {cases} short runs."))


# --- the table, handed in ------------------------------------------------------------------------
#: the file Chapter 6 saves the table of its fixed ball to, beside the notebook
TABLE_FILE = "ball_table.npy"
#: the chapter's test episodes of the fixed ball (never trained on) that its check shows
TABLE_SEEDS = range(20)
#: of 20 fixed-ball episodes, how many the handed-in table must catch
TABLE_CATCHES = 18


def read_table(data: bytes, file: str) -> TablePolicy:
    """The greedy policy of the Q table a ``numpy.save`` file's bytes hold, over the chapter's 24
    states (``qlearning.Config()``'s discretiser); a ValueError for anything else."""
    states = Config().discretiser
    try:
        q = np.load(io.BytesIO(data), allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:
        raise ValueError(f"not a table saved by np.save ({error})"[:300]) from None
    if not isinstance(q, np.ndarray) or q.shape != (states.n_states, len(ACTIONS)):
        raise ValueError(f"a table of {states.n_states} states x {len(ACTIONS)} actions is "
                         f"needed, it holds shape {getattr(q, 'shape', None)}")
    return TablePolicy(q, states)


declare_handed_in(
    name="ball_table", chapter=CHAPTER, file=TABLE_FILE, read=read_table,
    score=lambda policy, episodes: evaluate(policy, BALL_CHASE_ID, episodes).success_count,
    at_least=TABLE_CATCHES, measured=lambda count, episodes: (
        f"catches the fixed ball in {count} of {episodes} episodes"),
    needed=f"{TABLE_CATCHES} catches", shown_seeds=TABLE_SEEDS, thing="Q table",
    hint="train it with your train_table on the chapter's 24 states and save it.")


# --- the regression's training loop -------------------------------------------------------------
def call_train_regressor(train_regressor, case):
    """``train_regressor(net, inputs, targets, epochs, batch, lr, generator)`` on made-up rows
    of 6 inputs and a seeded network of ``case["hidden"]`` units: the losses it returns and the
    weights after it, flat."""
    import numpy as np
    import torch

    from sbrlib.learners.steps_to_catch import StepsRegressor

    data = np.random.default_rng(case["data"])
    inputs = data.normal(size=(case["rows"], 6))
    targets = inputs @ data.normal(size=6) + 0.3 * data.normal(size=case["rows"])
    net = StepsRegressor(hidden=(case["hidden"],), seed=case["init"]).net
    losses = train_regressor(net, torch.tensor(inputs, dtype=torch.float32),
                             torch.tensor(targets, dtype=torch.float32), case["epochs"],
                             case["batch"], case["lr"],
                             torch.Generator().manual_seed(case["order"]))
    return {"losses": [float(loss) for loss in losses],
            "weights": torch.cat([p.detach().reshape(-1) for p in net.parameters()]).tolist()}


def expect_train_regressor(case) -> dict:
    import functools

    from sbrlib.learners.steps_to_catch import fit_network

    return call_train_regressor(functools.partial(fit_network, progress=False), case)


def judge_train_regressor(got, expected, case) -> str | None:
    losses, want = np.array(got["losses"], dtype=float), np.array(expected["losses"])
    where = (f"{case['rows']} rows in batches of {case['batch']}, {case['epochs']} epochs, "
             f"lr {case['lr']}")
    if losses.shape != want.shape:
        return (f"{where}: {losses.size} losses, expected one per epoch, {want.size}. Hint: "
                "return the list of every epoch's mean loss.")
    if np.allclose(losses, want, rtol=1e-4, atol=1e-6):
        if np.allclose(got["weights"], expected["weights"], rtol=1e-3, atol=1e-5):
            return None
        return (f"{where}: the losses are right but the weights after training are not. Hint: "
                "the last minibatch's step counts too.")
    hint = ("the rows of each epoch in the order torch.randperm(len(inputs), "
            "generator=generator), in minibatches of batch rows (the last one smaller); each "
            "minibatch's loss ((net(inputs[rows])[:, 0] - targets[rows]) ** 2).mean(), one Adam "
            "step (made once, before the loop, at lr; zero_grad before every backward); an "
            "epoch's loss the mean over its rows, each minibatch's loss weighted by its rows")
    if not np.isclose(losses[0], want[0], rtol=1e-4):
        ratio = losses[0] / want[0] if want[0] else 0.0
        if case["batch"] >= 8 and case["batch"] / 3 < ratio < case["batch"] * 3:
            hint = "a minibatch's loss is the mean of its squared errors, not their sum; " + hint
        hint += (". net(x) has shape (B, 1): take [:, 0] before subtracting the targets (B,), "
                 "or broadcasting compares every prediction with every target")
    return (f"{where}: the epochs' losses are {preview(np.round(losses, 4))}, expected "
            f"{preview(np.round(want, 4))}. Hint: {hint}.")


def hidden_train_regressor(rng: np.random.Generator) -> list[dict]:
    """Two fits of 40 to 120 rows in batches of 8 to 32 (the last smaller), 2 to 4 epochs."""
    return [{"data": int(rng.integers(0, 2**31)), "rows": int(rng.integers(40, 121)),
             "hidden": int(rng.integers(4, 17)), "init": int(rng.integers(0, 1000)),
             "epochs": int(rng.integers(2, 5)), "batch": int(rng.choice([8, 13, 32])),
             "lr": round(float(rng.uniform(1e-3, 2e-2)), 4),
             "order": int(rng.integers(0, 2**31))} for _ in range(2)]


declare(
    name="train_regressor", chapter=CHAPTER,
    call=call_train_regressor, expect=expect_train_regressor, judge=judge_train_regressor,
    shown=[{"data": 0, "rows": 50, "hidden": 8, "init": 0, "epochs": 3, "batch": 16,
            "lr": 0.01, "order": 1},
           {"data": 1, "rows": 37, "hidden": 5, "init": 2, "epochs": 2, "batch": 37,
            "lr": 0.005, "order": 2}],
    hidden=hidden_train_regressor, references=("fit_network", "fit"),
    passed=("train_regressor: the same epoch losses and weights as "
            "sbrlib.learners.steps_to_catch.fit_network in {cases} fits."))


# --- the optional challenge --------------------------------------------------------------------
#: the file of the challenge's table, beside the notebook
MOVING_TABLE_FILE = "moving_table.npy"
#: the moving ball's episodes the challenge is measured on, and grading's count of them
MOVING_EPISODES = 500
MOVING_SEEDS = range(seeds.TUNING.start, seeds.TUNING.start + MOVING_EPISODES)
#: the most steps an episode of the moving ball may take on average (a miss counts all its steps)
MOVING_MEAN_STEPS = 22.0


def moving_ball_steps(policy, episodes) -> float:
    """The mean length, in steps, of ``policy``'s seeded moving-ball ``episodes`` (a miss
    counts all its steps): the challenge's measure."""
    return float(np.mean(evaluate(policy, BALL_CHASE_ID, episodes, moving_ball=True).lengths))


declare_handed_in(
    name="moving_table", chapter=CHAPTER, file=MOVING_TABLE_FILE, read=read_table,
    score=moving_ball_steps, at_most=MOVING_MEAN_STEPS, measured=lambda steps, episodes: (
        f"catches the moving ball in {steps:.1f} steps on average over {episodes} episodes"),
    needed=f"{MOVING_MEAN_STEPS:g} steps", shown_seeds=MOVING_SEEDS, thing="Q table",
    episodes=MOVING_EPISODES, made_by="moving_ball_config", challenge=True,
    hint="the states are the chapter's; what in the training decides how far ahead the robot "
         "plans, and how eagerly it goes for the ball?")


# --- concept questions ---------------------------------------------------------------------------
declare_concept(
    name="truncation_is_not_the_end", chapter=CHAPTER,
    question=("An episode is cut off at its time limit (truncated) with the ball not caught. "
              "What target does the update use for its last step?"),
    choices=[
        ("r + gamma max Q[s', a']: the ball is still there, and so is the robot's future.",
         True,
         "Only the catch ends what the robot can earn (terminated); the cut-off is the test's "
         "clock. Treating it as the end would teach the table that the states near the limit "
         "are worth their last reward alone."),
        ("r alone, as at the catch.", False,
         "Nothing in the arena ended: the same state one episode later has a future, and the "
         "check of train_table shows the table that treats it as the end differ."),
        ("None: the last step is skipped.", False,
         "Its reward and next state are experience like any other step's."),
    ])

declare_concept(
    name="shaping_pays_for_not_catching", chapter=CHAPTER,
    question=("Trained with the report's shaping, every Q value of the printed table is "
              "positive, though it hardly ever catches. Why?"),
    choices=[
        ("The bonus pays for not catching: +0.1 a step closer and -0.01 a step back, up to "
         "about 45 in 1000 steps, far more than the +10 of a catch.", True,
         "Dithering near the ball earns more than catching it, which ends the income; shaping "
         "that cannot change the best policy must be a difference of potentials."),
        ("Q-learning overestimates every value.", False,
         "The max in the target can overestimate, but not into values the rewards cannot pay: "
         "these rewards pay that much."),
        ("The table was trained too briefly.", False,
         "Every state was visited more than 10,000 times; longer training would fit the same "
         "shaped rewards better."),
    ])

declare_concept(
    name="a_policy_must_see_the_ball", chapter=CHAPTER,
    question=("A table over the robot's (x, y) alone catches fewer balls than random actions. "
              "Why?"),
    choices=[
        ("It cannot see the ball: it learns one action per place, one path through the arena "
         "for every ball.", True,
         "A fixed path passes near the ball only for some starts, while random actions at least "
         "wander; the network that sees only (x, y) does as badly."),
        ("64 states are too many to learn in 150 episodes.", False,
         "The network over the same input, with no states to fill, does worse than random too: "
         "the input lacks the ball."),
        ("Its grid is too coarse.", False,
         "No grid over the robot's position says where the ball is."),
    ])
