"""Chapter 7's exercises: the lecture's action values of a CartPole episode and its REINFORCE
loss; DQN's TD target, its minibatch from the replay memory and its loss; the two networks the
chapter trains with them, handed in and scored on CartPole-v1; and the optional challenge, DQN
settings that solve CartPole-v1 in fewer environment steps."""

from __future__ import annotations

import numpy as np

from sbrlib.core.episode import evaluate
from sbrlib.course.maintainer.held_out import CARTPOLE_HELD_OUT, CARTPOLE_V1
from sbrlib.course.student.checks.compare import (
    call_returns,
    expect_returns,
    hidden_returns,
    judge_returns,
    preview,
)
from sbrlib.course.student.checks.exercise import declare
from sbrlib.course.student.checks.handed_in import (
    declare_handed_in,
    declare_trained_settings,
    network_reader,
)
from sbrlib.course.student.concepts import declare_concept

CHAPTER = "07_deep_rl_cartpole"

declare(
    name="action_values", chapter=CHAPTER,
    call=call_returns, expect=expect_returns, judge=judge_returns("action_values", "V"),
    shown=[{"rewards": [1.0] * 12, "gamma": 0.9}, {"rewards": [1.0] * 500, "gamma": 0.99},
           {"rewards": [1.0, 0.0, 2.0], "gamma": 0.5}, {"rewards": [1.0], "gamma": 0.9},
           {"rewards": [3.0, -1.0, 1.0], "gamma": 1.0}, {"rewards": [1.0, 1.0], "gamma": 0.0}],
    hidden=lambda rng: hidden_returns(rng, longest=500, rewards=(1.0, 0.0, 2.0)),
    references=("discounted_returns",),
    passed=("action_values agrees with sbrlib.discounted_returns on {cases} episodes: the "
            "lecture's action values are Chapter 1's discounted returns."))


def call_td_target(td_target, case):
    """``td_target(rewards, next_q_values, terminated, gamma)`` on the case's batch, as float32
    torch tensors of shapes (B,), (B, actions), (B,)."""
    import torch

    return td_target(*(torch.tensor(case[key], dtype=torch.float32)
                       for key in ("rewards", "next_q", "terminated")), case["gamma"])


def expect_td_target(case):
    from sbrlib.learners.dqn import td_target

    return call_td_target(td_target, case)


def judge_td_target(got, expected, case) -> str | None:
    rewards, next_q, terminated, gamma = (np.asarray(case[key], dtype=np.float32)
                                          for key in ("rewards", "next_q", "terminated", "gamma"))
    if got is None:
        return "td_target returned None: did you forget `return`?"
    got, want = np.asarray(got, dtype=np.float32), np.asarray(expected, dtype=np.float32)
    if got.shape != want.shape:
        return (f"for a batch of {len(rewards)} expected one target per transition, shape "
                f"{want.shape}, got {got.shape}. Hint: max over the actions is "
                "next_q_values.max(dim=1).values")
    if np.allclose(got, want, atol=1e-5):
        return None
    best = next_q.max(axis=1)
    hint = "Hint: y = r + gamma * (1 - terminated) * max over a' of Q_target(s', a')."
    if np.allclose(got, rewards + gamma * best, atol=1e-5):
        hint = ("A terminal next state has no future: multiply the bootstrap term by "
                "(1 - terminated).")
    elif np.allclose(got, rewards + gamma * (1 - terminated) * next_q.mean(axis=1), atol=1e-5):
        hint = "Take the best next action (max over dim=1), not the average."
    elif np.allclose(got, rewards + (1 - terminated) * best, atol=1e-5):
        hint = "The future is discounted: multiply by gamma."
    return (f"on a batch of {len(rewards)} with gamma = {float(gamma):.4g}: expected "
            f"{preview(np.round(want, 4))}, got {preview(np.round(got, 4))}. {hint}")


def _batches(rng: np.random.Generator, shapes) -> list[dict]:
    return [{"rewards": rng.integers(0, 2, batch).astype(float).tolist(),
             "next_q": np.round(rng.normal(size=(batch, actions)) * 10, 4).tolist(),
             "terminated": (rng.random(batch) < 0.3).astype(float).tolist(), "gamma": gamma}
            for batch, actions, gamma in shapes]


declare(
    name="td_target", chapter=CHAPTER,
    call=call_td_target, expect=expect_td_target, judge=judge_td_target,
    shown=[{"rewards": [1.0, 1.0, 0.5], "next_q": [[1.0, 3.0], [2.0, -1.0], [5.0, 4.0]],
            "terminated": [0.0, 1.0, 0.0], "gamma": 0.9},
           *_batches(np.random.default_rng(0), ((64, 2, 0.99), (5, 23, 0.5), (1, 3, 0.0)))],
    hidden=lambda rng: _batches(rng, [(int(rng.integers(1, 65)), int(rng.integers(2, 24)),
                                       round(float(rng.uniform(0, 1)), 4)) for _ in range(5)]),
    references=("td_target",),
    passed=("td_target agrees with sbrlib.learners.dqn.td_target on {cases} batches, terminal "
            "transitions included."))


# --- the lecture's REINFORCE loss -------------------------------------------------------------
def call_reinforce_loss(reinforce_loss, case):
    """``reinforce_loss(log_probabilities, actions, weights)`` on the case's steps, the
    log-probabilities the log-softmax of scores that require a gradient: the loss, and the
    gradient of the scores after ``loss.backward()``."""
    import torch

    scores = torch.tensor(case["scores"], dtype=torch.float32, requires_grad=True)
    loss = reinforce_loss(torch.log_softmax(scores, dim=1),
                          torch.tensor(case["actions"], dtype=torch.int64),
                          torch.tensor(case["weights"], dtype=torch.float32))
    if not isinstance(loss, torch.Tensor) or loss.numel() != 1 or not loss.requires_grad:
        return {"not_a_loss": repr(loss)[:120]}
    loss.backward()
    return {"loss": float(loss.detach()), "gradient": scores.grad}


def expect_reinforce_loss(case) -> dict:
    from sbrlib.learners.reinforce import policy_loss

    return call_reinforce_loss(policy_loss, case)


def judge_reinforce_loss(got, expected, case) -> str | None:
    steps = len(case["actions"])
    where = f"for {steps} steps of {len(case['scores'][0])} actions"
    if "not_a_loss" in got:
        return (f"{where}: it returned {got['not_a_loss']}. Hint: return the loss as one torch "
                "number computed from log_probabilities, so that loss.backward() reaches the "
                "network's weights (not a float, not a detached tensor).")
    loss, want = got["loss"], expected["loss"]
    if np.isclose(loss, want, rtol=1e-5, atol=1e-6) and np.allclose(
            got["gradient"], expected["gradient"], rtol=1e-4, atol=1e-6):
        return None
    log_probabilities = _log_softmax(np.asarray(case["scores"], dtype=float))
    chosen = log_probabilities[np.arange(steps), case["actions"]]
    weights = np.asarray(case["weights"], dtype=float)
    hint = ("Hint: -(weights * log_probabilities of the actions taken).mean(), the actions' "
            "log-probabilities picked with log_probabilities.gather(1, actions[:, None])[:, 0].")
    if np.isclose(loss, -want, rtol=1e-5):
        hint = ("The sign is flipped: the optimizer minimises the loss, so minus the weighted "
                "log-probabilities makes good actions more probable.")
    elif np.isclose(loss, steps * want, rtol=1e-5) and steps > 1:
        hint = "Take the mean over the steps, not the sum."
    elif np.isclose(loss, -(weights * np.exp(chosen)).mean(), rtol=1e-5):
        hint = "Weight the log-probabilities, not the probabilities (no exp)."
    elif np.isclose(loss, -(weights * log_probabilities.max(axis=1)).mean(), rtol=1e-5):
        hint = ("Take the log-probability of the action taken (the sampled label), not the "
                "largest one.")
    return f"{where}: expected the loss {want:.6g}, got {loss:.6g}. {hint}"


def _log_softmax(scores: np.ndarray) -> np.ndarray:
    shifted = scores - scores.max(axis=1, keepdims=True)
    return shifted - np.log(np.exp(shifted).sum(axis=1, keepdims=True))


def _steps(rng: np.random.Generator, count: int, actions: int) -> dict:
    """``count`` made-up steps: scores (count, actions), an action each and a normalised
    weight (mean 0, spread 1, as the lecture normalises the values of a batch)."""
    weights = rng.normal(size=count)
    weights = (weights - weights.mean()) / (weights.std() or 1.0)
    return {"scores": np.round(rng.normal(size=(count, actions)), 4).tolist(),
            "actions": rng.integers(0, actions, count).tolist(),
            "weights": np.round(weights, 4).tolist()}


declare(
    name="reinforce_loss", chapter=CHAPTER,
    call=call_reinforce_loss, expect=expect_reinforce_loss, judge=judge_reinforce_loss,
    shown=[{"scores": [[0.0, 0.0], [1.0, -1.0], [0.5, 2.0]], "actions": [0, 1, 1],
            "weights": [1.0, -1.0, 0.5]},
           _steps(np.random.default_rng(0), 50, 2), _steps(np.random.default_rng(1), 7, 5)],
    hidden=lambda rng: [_steps(rng, int(rng.integers(2, 200)), int(rng.integers(2, 6)))
                        for _ in range(4)],
    references=("policy_loss", "reinforce_step"),
    passed=("reinforce_loss: the same loss and gradient as sbrlib.learners.reinforce.policy_loss "
            "on {cases} batches of steps."))


# --- DQN's minibatch from the replay memory ---------------------------------------------------
def call_sample_batch(sample_batch, case):
    """``sample_batch(buffer, batch_size, rng)`` from a ``dqn.ReplayBuffer`` that the case's
    made-up transitions filled (``case["added"]`` of them, in a buffer of ``case["capacity"]``),
    with ``rng = numpy.random.default_rng(case["seed"])``: the batch's five tensors and their
    dtypes."""
    import numpy as np

    from sbrlib.learners.dqn import ReplayBuffer

    buffer = ReplayBuffer(case["capacity"], 3)
    for i in range(case["added"]):
        buffer.add([i, -i, 0.5 * i], i % 3, float(i % 2), [i + 1, -i - 1, 0.5 * i + 0.5],
                   terminated=i % 5 == 4)
    batch = sample_batch(buffer, case["batch_size"], np.random.default_rng(case["seed"]))
    fields = ("observations", "actions", "rewards", "next_observations", "terminated")
    return {field: getattr(batch, field) for field in fields} | {
        "dtypes": [str(getattr(batch, field).dtype) for field in fields]}


def expect_sample_batch(case) -> dict:
    from sbrlib.learners.dqn import sample_batch

    return call_sample_batch(sample_batch, case)


def judge_sample_batch(got, expected, case) -> str | None:
    held = min(case["added"], case["capacity"])
    where = (f"from a memory of capacity {case['capacity']} holding {held} transitions, a "
             f"batch of {case['batch_size']}")
    shape = np.shape(got["observations"])
    if shape != np.shape(expected["observations"]):
        return (f"{where}: the observations have shape {shape}, expected "
                f"{np.shape(expected['observations'])}. Hint: the same rows of every array.")
    if got["dtypes"] != expected["dtypes"]:
        return (f"{where}: the tensors' dtypes are {got['dtypes']}, expected "
                f"{expected['dtypes']}. Hint: torch.from_numpy of the buffer's own arrays keeps "
                "them (the actions int64, for gather).")
    if all(np.array_equal(got[key], expected[key]) for key in expected if key != "dtypes"):
        return None
    observed = np.asarray(got["observations"])[:, 0]
    following = np.asarray(got["next_observations"])[:, 0]
    hint = ("draw rows = rng.integers(0, len(buffer), size=batch_size), then take those rows "
            "of buffer.observations, actions, rewards, next_observations and terminated")
    if case["added"] < case["capacity"] and (following == 0).any():
        # a stored transition's next observation is at least 1: a row of zeros was never filled
        hint = ("only len(buffer) rows are filled: draw among those, not among all "
                f"{case['capacity']} (the rest are zeros); " + hint)
    elif not np.array_equal(following, observed + 1) or \
            not np.array_equal(np.asarray(got["rewards"]), observed % 2):
        hint = ("a transition's five parts must come from the same row: one draw of rows, "
                "used for every array")
    return f"{where}: the transitions drawn differ from sbrlib's. Hint: {hint}."


def _memories(rng: np.random.Generator, count: int) -> list[dict]:
    cases = []
    for _ in range(count):
        capacity = int(rng.integers(5, 200))
        cases.append({"capacity": capacity, "added": int(rng.integers(1, 2 * capacity)),
                      "batch_size": int(rng.integers(1, 65)),
                      "seed": int(rng.integers(0, 2**31))})
    return cases


declare(
    name="sample_batch", chapter=CHAPTER,
    call=call_sample_batch, expect=expect_sample_batch, judge=judge_sample_batch,
    shown=[{"capacity": 10, "added": 4, "batch_size": 6, "seed": 0},
           {"capacity": 8, "added": 20, "batch_size": 64, "seed": 1},
           *_memories(np.random.default_rng(2), 4)],
    hidden=lambda rng: _memories(rng, 5), references=("sample_batch", "sample"),
    passed=("sample_batch draws the same transitions as sbrlib.learners.dqn.sample_batch in "
            "{cases} memories, full and part-filled."))


# --- DQN's loss ---------------------------------------------------------------------------------
def call_dqn_loss(dqn_loss, case):
    """``dqn_loss(q_net, target_net, batch, gamma)`` on two seeded ``QNet(4, 2, 8, 1)`` and the
    case's batch: the loss, the gradient of the Q-network's weights after ``loss.backward()``,
    and whether any of the target network's weights got one."""
    import torch

    from sbrlib.learners.dqn import Batch
    from sbrlib.policies.networks import QNet

    q_net, target_net = (QNet(4, 2, 8, 1, seed=case[key]) for key in ("q_init", "target_init"))
    batch = Batch(*(torch.tensor(case[key], dtype=dtype) for key, dtype in (
        ("observations", torch.float32), ("actions", torch.int64), ("rewards", torch.float32),
        ("next_observations", torch.float32), ("terminated", torch.float32))))
    loss = dqn_loss(q_net, target_net, batch, case["gamma"])
    if not isinstance(loss, torch.Tensor) or loss.numel() != 1 or not loss.requires_grad:
        return {"not_a_loss": repr(loss)[:120]}
    loss.backward()
    return {"loss": float(loss.detach()),
            "gradient": torch.cat([p.grad.reshape(-1) if p.grad is not None else
                                   torch.zeros(p.numel()) for p in q_net.parameters()]),
            "target_trained": any(p.grad is not None for p in target_net.parameters())}


def expect_dqn_loss(case) -> dict:
    from sbrlib.learners.dqn import dqn_loss

    return call_dqn_loss(dqn_loss, case)


def _mistaken_dqn_loss(mistake: str):
    """``dqn_loss`` with one typical mistake: the squared error (``"mse"``), the targets from the
    Q-network (``"own_targets"``), the largest Q-value of each row in place of the action
    taken's (``"best_not_taken"``)."""
    import torch
    import torch.nn.functional as F

    from sbrlib.learners.dqn import td_target

    def dqn_loss(q_net, target_net, batch, gamma):
        with torch.no_grad():
            source = q_net if mistake == "own_targets" else target_net
            target = td_target(batch.rewards, source(batch.next_observations),
                               batch.terminated, gamma)
        q = q_net(batch.observations)
        taken = (q.max(dim=1).values if mistake == "best_not_taken" else
                 q.gather(1, batch.actions[:, None])[:, 0])
        return (F.mse_loss if mistake == "mse" else F.smooth_l1_loss)(taken, target)

    return dqn_loss


def judge_dqn_loss(got, expected, case) -> str | None:
    where = f"on a batch of {len(case['actions'])} transitions, gamma {case['gamma']}"
    if "not_a_loss" in got:
        return (f"{where}: it returned {got['not_a_loss']}. Hint: return the loss as one torch "
                "number computed from q_net's outputs, so that loss.backward() trains q_net.")
    if got["target_trained"]:
        return (f"{where}: the gradient reaches the target network. Hint: compute the targets "
                "under torch.no_grad() (the target network is only copied, never trained).")
    loss, want = got["loss"], expected["loss"]
    if np.isclose(loss, want, rtol=1e-5, atol=1e-7) and np.allclose(
            got["gradient"], expected["gradient"], rtol=1e-4, atol=1e-6):
        return None
    hint = ("Hint: F.smooth_l1_loss(Q(s_t, a_t), y_t), Q(s_t, a_t) = q_net(batch.observations)"
            ".gather(1, batch.actions[:, None])[:, 0] and y_t = target_of(batch.rewards, "
            "target_net(batch.next_observations), batch.terminated, gamma) under torch.no_grad().")
    named = {"mse": "The loss is the Huber loss (F.smooth_l1_loss), not the squared error: a "
                    "surprising target moves the network less.",
             "own_targets": "The targets come from target_net, not from q_net.",
             "best_not_taken": "Q(s_t, a_t) is the value of the action taken, batch.actions, "
                               "picked with gather, not the largest of the row."}
    for mistake, said in named.items():
        value = call_dqn_loss(_mistaken_dqn_loss(mistake), case)["loss"]
        if not np.isclose(value, want, rtol=1e-5) and np.isclose(loss, value, rtol=1e-5):
            hint = said
    return f"{where}: expected the loss {want:.6g}, got {loss:.6g}. {hint}"


def _transitions(rng: np.random.Generator, size: int, gamma: float) -> dict:
    return {"observations": np.round(rng.normal(size=(size, 4)), 4).tolist(),
            "actions": rng.integers(0, 2, size).tolist(),
            "rewards": rng.integers(0, 2, size).astype(float).tolist(),
            "next_observations": np.round(rng.normal(size=(size, 4)), 4).tolist(),
            "terminated": (rng.random(size) < 0.3).astype(float).tolist(), "gamma": gamma,
            "q_init": int(rng.integers(0, 1000)), "target_init": int(rng.integers(0, 1000))}


declare(
    name="dqn_loss", chapter=CHAPTER,
    call=call_dqn_loss, expect=expect_dqn_loss, judge=judge_dqn_loss,
    shown=[_transitions(np.random.default_rng(0), 64, 0.99),
           _transitions(np.random.default_rng(1), 5, 0.5),
           _transitions(np.random.default_rng(2), 1, 0.0)],
    hidden=lambda rng: [_transitions(rng, int(rng.integers(1, 129)),
                                     round(float(rng.uniform(0, 1)), 4)) for _ in range(4)],
    references=("dqn_loss",),
    passed=("dqn_loss: the same loss and gradient as sbrlib.learners.dqn.dqn_loss on {cases} "
            "batches, and none for the target network."))


# --- the networks, handed in ------------------------------------------------------------------
#: the files Chapter 7 saves its REINFORCE and its DQN network to, beside the notebook
REINFORCE_FILE, DQN_FILE = "cartpole_reinforce.pt", "cartpole_dqn.pt"
#: the mean return over 20 CartPole-v1 episodes a handed-in network must reach
REINFORCE_MEAN, DQN_MEAN = 475.0, 400.0


def _mean_return(net, episodes) -> float:
    from sbrlib.policies.network_policies import GreedyPolicy

    return evaluate(GreedyPolicy(net), CARTPOLE_V1, episodes).mean_total_reward


def _kept_up(mean: float, episodes: int) -> str:
    return f"keeps the pole up for a mean of {mean:.1f} steps over {episodes} episodes"


for _name, _file, _kind, _mean, _hint in (
        ("cartpole_reinforce", REINFORCE_FILE, "Net", REINFORCE_MEAN,
         "train it with CARTPOLE_REINFORCE and your reinforce_loss until it is solved, and "
         "save it."),
        ("cartpole_dqn", DQN_FILE, "QNet", DQN_MEAN,
         "train the full DQN with your sample_batch and dqn_loss, and save the network it "
         "kept.")):
    declare_handed_in(
        name=_name, chapter=CHAPTER, file=_file, read=network_reader(_kind, 4, 2),
        score=_mean_return, at_least=_mean, measured=_kept_up,
        needed=f"a mean of {_mean:g} steps", shown_seeds=CARTPOLE_HELD_OUT[:20],
        thing="network", hint=_hint)


# --- the optional challenge --------------------------------------------------------------------
#: the most environment steps the challenge's DQN may train for (its validations not counted),
#: and the most it may ask for (its ``total_timesteps``)
FEWER_STEPS = 5000
#: the mean return over 20 CartPole-v1 episodes its network must reach: solved
SOLVED_MEAN = 475.0
#: what grading affords a run: gradient steps, validation episodes, the Q-network's size
MOST_GRADIENT_STEPS, MOST_VALIDATION_EPISODES, MOST_HIDDEN = 20_000, 1_000, (256, 4)


def limit_fewer_steps(config) -> str | None:
    """Why grading does not train these settings (see :func:`train_fewer_steps`), or None."""
    if config.total_timesteps > FEWER_STEPS:
        return (f"set total_timesteps to at most {FEWER_STEPS}: the challenge is to solve "
                f"CartPole-v1 within them (got {config.total_timesteps})")
    rounds = -(-max(config.total_timesteps - config.learning_starts, 0) // config.train_frequency)
    validations = config.total_timesteps // config.eval_frequency * config.eval_episodes
    afforded = [(rounds * config.gradient_steps, MOST_GRADIENT_STEPS, "gradient steps"),
                (validations, MOST_VALIDATION_EPISODES, "validation episodes"),
                (config.hidden_size, MOST_HIDDEN[0], "hidden units a layer"),
                (config.hidden_layers, MOST_HIDDEN[1], "hidden layers")]
    for asked, most, what in afforded:
        if asked > most:
            return f"these settings ask for {asked} {what}; grading trains at most {most}"
    return None


def train_fewer_steps(config):
    """sbrlib's DQN with ``config`` on CartPole-v1: (the network the run keeps, the environment
    steps it trained for, True: a DQN run has no stopping rule to miss)."""
    import gymnasium

    from sbrlib.learners import dqn

    policy, log = dqn.train(lambda: gymnasium.make(CARTPOLE_V1), config)
    return policy.net, log.timesteps, True


def _fewer_steps(used: int, reached: bool, mean: float, episodes: int) -> str:
    return (f"the DQN trained for {used} environment steps, and its network "
            f"{_kept_up(mean, episodes)} (the target: at most {FEWER_STEPS} steps, a mean of at "
            f"least {SOLVED_MEAN:g})")


declare_trained_settings(
    name="fewer_steps_config", chapter=CHAPTER, kind="sbrlib.learners.dqn.Config",
    limits=limit_fewer_steps, train=train_fewer_steps, score=_mean_return,
    at_least=SOLVED_MEAN, most_used=FEWER_STEPS, measured=_fewer_steps,
    shown_seeds=CARTPOLE_HELD_OUT[:20],
    hint="which settings decide how much the network learns from each environment step, and "
         "when the run stops and keeps its network?")


# --- concept questions ---------------------------------------------------------------------------
declare_concept(
    name="negative_weight", chapter=CHAPTER,
    question=("Minimising the lecture's loss -w log pi(a | s) for a step whose normalised value "
              "w is negative does what to that action?"),
    choices=[
        ("Makes it less probable in that state.", True,
         "With w < 0 the loss falls as log pi(a | s) falls: the step pushes the probability "
         "of an action worse than the batch's usual down."),
        ("Makes it more probable, since it was taken.", False,
         "Being taken is the label; the sign of w decides the direction."),
        ("Nothing: negative steps are left out.", False,
         "Every step counts, with its weight; normalised values are negative for about half."),
    ])

declare_concept(
    name="truncated_target", chapter=CHAPTER,
    question=("CartPole-v1 truncates at 500 steps with the pole still up. What TD target does "
              "DQN use for that last transition?"),
    choices=[
        ("r + gamma max over a' of Q_target(s', a').", True,
         "The pole was up: its future still counts. Only a terminated transition (the pole fell "
         "or the cart left the track) drops the bootstrap term."),
        ("r alone.", False,
         "That is the target of a fall. Treating the limit as one would teach the network that "
         "the states of long episodes are worth 1."),
        ("0.", False,
         "The step's own reward of +1 is paid whatever follows."),
    ])

declare_concept(
    name="order_not_size", chapter=CHAPTER,
    question=("The full DQN's largest Q-value at the start states is far below the discounted "
              "return of its held-out episodes, yet it balances them. How?"),
    choices=[
        ("The greedy policy needs only which action's value is larger, not how large.", True,
         "Few training rounds had passed when its network was kept, so its values had climbed "
         "only part of the way; their order at each state was already right."),
        ("The Q-values are returns of a single step.", False,
         "They estimate discounted returns, which for a long episode come close to "
         "1 / (1 - gamma); the network's are simply still low."),
        ("The target network makes the values small on purpose.", False,
         "A target network holds the targets still for a round; it slows the values' climb, and "
         "without it they run away, but it does not pin them low."),
    ])
