"""Chapter 5's exercises: the homework's REINFORCE loop in its four steps (an episode played and
scored as its steps' (g_t, s_t, a_t, r_t), the batch's baseline, the update, the loop), and the
improved network the chapter saves, scored on the harder robot
(:mod:`sbrlib.course.student.checks.handed_in`); and the optional challenge, settings of sbrlib's
REINFORCE that reach the chapter's stopping rule in fewer episodes.

The discounted returns themselves are Chapter 1's exercise (``run_returns``); here they come from
``sbrlib.discounted_returns``, the same sums. The references, in ``sbrlib.learners.reinforce``
(torch), are imported by the functions that use them, so that importing the checks loads no torch.
"""

from __future__ import annotations

import functools

import numpy as np

from sbrlib.core import seeds
from sbrlib.core.episode import Episode
from sbrlib.core.returns import discounted_returns
from sbrlib.course.student.checks.compare import close
from sbrlib.course.student.checks.exercise import declare
from sbrlib.course.student.checks.handed_in import (
    balanced_episodes,
    declare_saved_network,
    declare_trained_settings,
)
from sbrlib.course.student.concepts import declare_concept

CHAPTER = "05_policy_improvement"


# --- one episode, played and scored --------------------------------------------------------------
def call_play_episode(play_fn, case):
    """What ``play_fn(net, env, seed, gamma, choose)`` returns, as data, for a seeded
    ``Net(4, 23, 8, 1)`` on the harder robot's features env cut at ``case["steps"]`` steps, with
    a ``choose`` that samples from a seeded generator and notes what it is given."""
    import gymnasium
    import numpy as np

    import sbrlib  # noqa: F401 - registers the robot's env
    from sbrlib.learners.reinforce import sample_action
    from sbrlib.policies.networks import Net

    env = gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0", harder=True,
                         observation="features", max_episode_steps=case["steps"])
    net = Net(4, 23, 8, 1, seed=case["init"])
    draw, given = sample_action(np.random.default_rng(case["draws"])), []

    def choose(log_probabilities):
        given.append(float(log_probabilities.detach().exp().sum()))
        return draw(log_probabilities)

    steps = play_fn(net, env, case["seed"], case["gamma"], choose)
    return {"steps": [[float(g), [float(x) for x in np.asarray(s, dtype=float).reshape(-1)],
                       int(a), float(r)] for g, s, a, r in steps],
            "chosen": len(given),
            "log_probabilities": all(abs(total - 1) < 1e-3 for total in given)}


def expect_play_episode(case) -> dict:
    from sbrlib.learners.reinforce import play_episode

    return call_play_episode(play_episode, case)


def _sums_up_to(rewards, gamma: float) -> list[float]:
    """The mistaken returns that sum each step's rewards from the start: r_t + gamma * (the sum
    up to t - 1)."""
    sums, total = [], 0.0
    for r in rewards:
        total = r + gamma * total
        sums.append(total)
    return sums


def judge_play_episode(got, expected, case) -> str | None:
    where = (f"from seed {case['seed']}, at most {case['steps']} steps, gamma {case['gamma']}")
    steps, want = got["steps"], expected["steps"]
    if got["chosen"] == 0:
        return (f"{where}: choose was never called. Hint: every action is "
                "choose(log_probabilities), the network's output for the current state.")
    if not got["log_probabilities"]:
        return (f"{where}: choose was given numbers that are not log-probabilities. Hint: pass "
                "it the network's output as it comes, net(state)[0], not exp of it.")
    if not steps:
        return f"{where}: it returned no steps. Hint: one (g, s, a, r) per step of the episode."
    states, wanted_states = [s for _, s, _, _ in steps], [s for _, s, _, _ in want]
    if 1 < len(steps) <= len(want) and close(states[:-1], wanted_states[1:len(steps)]):
        return (f"{where}: s_t is the state after step t. Hint: s_t is the state the action "
                "was chosen in; keep it before env.step returns the next one.")
    if not close(states[0], wanted_states[0]):
        return (f"{where}: the first state is {states[0]}, expected {wanted_states[0]}. Hint: "
                "start from state, _ = env.reset(seed=seed).")
    if len(steps) != len(want):
        if len(steps) == len(want) - 1:
            return (f"{where}: {len(steps)} steps, one short of the episode's {len(want)}. Hint: "
                    "record the last step too, the one after which the env says terminated or "
                    "truncated.")
        return (f"{where}: {len(steps)} steps, the episode has {len(want)}. Hint: play until "
                "the env says terminated or truncated, one (g, s, a, r) per step.")
    if not close(states, wanted_states):
        return (f"{where}: the states differ from the episode's. Hint: s_t is the observation "
                "the action a_t was chosen for, as reset and step return it.")
    if [a for _, _, a, _ in steps] != [a for _, _, a, _ in want]:
        return (f"{where}: the actions are not the ones choose returned. Hint: a_t = "
                "choose(log_probabilities) for s_t, once a step, and that action goes to "
                "env.step.")
    rewards = [r for _, _, _, r in steps]
    if not close(rewards, [r for _, _, _, r in want]):
        return (f"{where}: the rewards are not the env's. Hint: r_t is the reward env.step(a_t) "
                "returned.")
    returns, wanted = [g for g, *_ in steps], [g for g, *_ in want]
    if close(returns, wanted):
        return None
    if close(returns, discounted_returns(rewards, 1.0)) and case["gamma"] < 1:
        return (f"{where}: g_t is the plain sum of the rewards from step t. Hint: discount "
                "them: g_t = r_t + gamma * g_(t+1).")
    if close(returns, _sums_up_to(rewards, case["gamma"])):
        return (f"{where}: g_t sums the rewards up to step t. Hint: it sums those from step t to "
                "the end, g_t = r_t + gamma * g_(t+1), computed from the last step back.")
    first = next(t for t, (g, w) in enumerate(zip(returns, wanted, strict=True))
                 if not close(g, w))
    return (f"{where}: g_{first} is {returns[first]:.4f}, expected {wanted[first]:.4f}. Hint: "
            "g_t = r_t + gamma * g_(t+1), and the last step's g is its reward "
            "(sbrlib.discounted_returns computes them all).")


def hidden_play_episode(rng: np.random.Generator) -> list[dict]:
    """Three episodes of the harder robot from seeds in :data:`sbrlib.core.seeds.GRADING`, cut at
    20 to 150 steps, gamma in [0.8, 1), a network and a sampler of their own seeds."""
    return [{"seed": int(rng.integers(seeds.GRADING.start, seeds.GRADING.stop)),
             "steps": int(rng.integers(20, 151)), "gamma": round(float(rng.uniform(0.8, 1.0)), 4),
             "init": int(rng.integers(0, 1000)), "draws": int(rng.integers(0, 2**31))}
            for _ in range(3)]


declare(
    name="play_episode", chapter=CHAPTER,
    call=call_play_episode, expect=expect_play_episode, judge=judge_play_episode,
    shown=[{"seed": 3, "steps": 40, "gamma": 0.9, "init": 0, "draws": 1},
           {"seed": 11, "steps": 400, "gamma": 0.98, "init": 5, "draws": 2}],
    hidden=hidden_play_episode, references=("play_episode",),
    passed="play_episode: one (g_t, s_t, a_t, r_t) per step, each action chosen for the state it "
           "is taken in, the returns discounted from each step to the end.")


# --- the batch's baseline ------------------------------------------------------------------------
def call_batch_baseline(baseline_fn, case):
    """``baseline_fn(batch)`` as a list of floats, for a batch of episodes whose returns are
    ``case["returns"]`` (states and actions left at 0, rewards at 1)."""
    import numpy as np

    batch = [[(g, np.zeros(4, np.float32), 0, 1.0) for g in returns]
             for returns in case["returns"]]
    return [float(b) for b in np.asarray(baseline_fn(batch), dtype=float).reshape(-1)]


def expect_batch_baseline(case) -> list[float]:
    from sbrlib.learners.reinforce import batch_baseline

    return call_batch_baseline(batch_baseline, case)


def judge_batch_baseline(got, expected, case) -> str | None:
    returns = case["returns"]
    where = f"for episodes of {[len(g) for g in returns]} steps"
    if close(got, expected):
        return None
    longest = max(len(g) for g in returns)
    if len(got) == 1:
        return (f"{where}: one number, {got[0]:.4f}. Hint: B_t is one number per step t, as "
                f"long as the longest episode ({longest}).")
    if len(got) != longest:
        return (f"{where}: {len(got)} numbers. Hint: one per step of the longest episode, "
                f"{longest}.")
    padded = [sum(g[t] for g in returns if t < len(g)) / len(returns) for t in range(longest)]
    if close(got, padded):
        return (f"{where}: B_t divides by all {len(returns)} episodes. Hint: it is the mean over "
                "the episodes still running at step t, those longer than t.")
    first = next(t for t in range(longest) if not close(got[t], expected[t]))
    return (f"{where}: B_{first} is {got[first]:.4f}, expected {expected[first]:.4f}, the mean "
            f"g_{first} of the episodes longer than {first}.")


def _returns_case(rng: np.random.Generator, episodes: int) -> dict:
    """Episodes of 1 to 60 steps, their returns those of falls and balances at gamma 0.9."""
    returns = []
    for _ in range(episodes):
        steps = int(rng.integers(1, 61))
        rewards = [1.0] * (steps - 1) + [float(rng.integers(0, 2))]
        returns.append([round(g, 6) for g in discounted_returns(rewards, 0.9).tolist()])
    return {"returns": returns}


def hidden_batch_baseline(rng: np.random.Generator) -> list[dict]:
    """Three batches of 2 to 6 episodes of 1 to 60 steps."""
    return [_returns_case(rng, int(rng.integers(2, 7))) for _ in range(3)]


declare(
    name="batch_baseline", chapter=CHAPTER,
    call=call_batch_baseline, expect=expect_batch_baseline, judge=judge_batch_baseline,
    shown=[{"returns": [[2.71, 1.9, 1.0], [1.0], [1.9, 1.0]]},
           {"returns": [[5.0, 4.0, 3.0, 2.0], [4.0, 0.0], [1.0, 1.0, 1.0]]},
           _returns_case(np.random.default_rng(5), 4)],
    hidden=hidden_batch_baseline, references=("batch_baseline", "batch_mean_returns"),
    passed="batch_baseline: B_t is the mean g_t at step t of the episodes still running there.")


# --- the update ----------------------------------------------------------------------------------
def call_improve_policy(improve_fn, case):
    """Two calls ``improve_fn(net, optimizer, batch)`` on a seeded ``Net(4, 23, 8, 1)`` with SGD,
    on two batches of made-up episodes (the case's lengths, states of spread ``case["scale"]``,
    random actions, a fall or not, or no fall with ``case["balanced"]``; states of spread 10 make
    a gradient that is clipped): the losses returned and the weights after each call, flat."""
    import numpy as np
    import torch

    from sbrlib.core.returns import discounted_returns
    from sbrlib.policies.networks import Net

    rng = np.random.default_rng(case["seed"])
    net = Net(4, 23, 8, 1, seed=case["init"])
    optimizer = torch.optim.SGD(net.parameters(), lr=case["lr"])
    losses, weights = [], []
    for lengths in case["batches"]:
        batch = []
        for steps in lengths:
            last = float(rng.integers(0, 2))  # a fall, or not
            rewards = [1.0] * (steps - 1) + [1.0 if case.get("balanced") else last]
            states = rng.normal(0, case["scale"], (steps, 4)).astype(np.float32)
            actions = rng.integers(0, 23, steps)
            batch.append(list(zip(discounted_returns(rewards, case["gamma"]).tolist(), states,
                                  actions.tolist(), rewards, strict=True)))
        loss = improve_fn(net, optimizer, batch)
        losses.append(float(loss))
        weights.append(torch.cat([p.detach().reshape(-1) for p in net.parameters()]).tolist())
    return {"losses": losses, "weights": weights}


def expect_improve_policy(case) -> dict:
    from sbrlib.learners.reinforce import improve_policy

    return call_improve_policy(improve_policy, case)


def _step_with(gamma: float, **options):
    """An update as :func:`~sbrlib.learners.reinforce.reinforce_step` makes it with ``options``
    changed (a typical mistake), on the homework's batches."""
    from sbrlib.learners.reinforce import reinforce_step

    def improve(net, optimizer, batch):
        episodes = [Episode(observations=np.array([s for _, s, _, _ in e] + [e[-1][1]]),
                            actions=np.array([a for _, _, a, _ in e]),
                            rewards=np.array([r for *_, r in e]), terminated=True)
                    for e in batch]
        return reinforce_step(net, optimizer, episodes, gamma, **options)
    return improve


def _spread_over_n_minus_1(gamma: float):
    """The update with the advantages divided by their sample standard deviation (over N - 1,
    torch's ``.std()``) instead of numpy's: as :func:`~sbrlib.learners.reinforce.reinforce_step`
    makes it unnormalised from returns and a baseline scaled by 1 / that spread."""
    from sbrlib.learners.reinforce import batch_advantages, batch_baseline

    def improve(net, optimizer, batch):
        advantages = batch_advantages(batch)
        spread = advantages.std(ddof=1) if len(advantages) > 1 else 0.0
        scale = 1.0 / spread if spread > 0 else 1.0
        scaled = [[(g, s, a, r * scale) for g, s, a, r in e] for e in batch]
        return _step_with(gamma, normalise=False, baseline=batch_baseline(batch) * scale)(
            net, optimizer, scaled)
    return improve


_UPDATES = (  # (reinforce_step's options that make the mistake, what the hint says)
    ({"baseline": None}, "it leaves the baseline out. Hint: the advantage is g_t - B_t, with "
                         "B_t from your batch_baseline."),
    ({"baseline": "mean"}, "its baseline is the mean of all the batch's returns. Hint: B_t is "
                           "the mean at step t, your batch_baseline."),
    ({"normalise": False}, "the advantages are not divided by their standard deviation. Hint: "
                           "advantages / advantages.std()."),
    ({"max_grad_norm": None}, "the gradient is not clipped. Hint: after loss.backward(), "
                              "torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)."),
)


def judge_improve_policy(got, expected, case) -> str | None:
    where = f"on batches of {case['batches']} steps, SGD at lr {case['lr']}"
    first, want = np.array(got["weights"][0]), np.array(expected["weights"][0])
    start = np.array(call_improve_policy(lambda net, optimizer, batch: 0.0, case)["weights"][0])
    moved = not np.allclose(want, start)  # a first batch whose advantages are all 0 moves nothing
    if np.allclose(first, start) and moved:
        return (f"{where}: the weights did not change. Hint: loss.backward() then "
                "optimizer.step().")
    if moved and np.allclose(first - start, -(want - start), rtol=1e-3, atol=1e-7):
        return (f"{where}: each step goes the wrong way, making the worse actions likelier. "
                "Hint: minimise minus the mean of A_t log pi(a_t | s_t).")
    if _same_weights(got, expected):
        if not close(got["losses"], expected["losses"], tol=1e-4):
            return (f"{where}: it returned losses {got['losses']}, expected "
                    f"{expected['losses']}. Hint: return loss.item(), the mean over every step "
                    "of the batch.")
        return None
    if not np.isfinite(first).all():
        if case.get("balanced"):
            return (f"{where}: the weights became NaN. Hint: when every episode of a batch fares "
                    "alike the advantages are all 0 and so is their standard deviation: divide "
                    "by it only if it is not 0.")
        return f"{where}: the weights became NaN or infinite after one step."
    for options, hint in _UPDATES:
        if _same_weights(got, call_improve_policy(_step_with(case["gamma"], **options), case)):
            return f"{where}: {hint}"
    if _same_weights(got, call_improve_policy(_spread_over_n_minus_1(case["gamma"]), case)):
        return (f"{where}: the advantages are divided by their standard deviation over N - 1 "
                "(torch's .std()). Hint: numpy's advantages.std(), over N, or "
                ".std(unbiased=False) on a tensor.")
    if np.allclose(first, want, rtol=1e-3, atol=1e-7):
        return (f"{where}: the first step is right, the second is not. Hint: "
                "optimizer.zero_grad() before loss.backward(), or the gradients add up.")
    return (f"{where}: the weights after one step differ from sbrlib's improve_policy's. Hint: "
            "the loss is -mean_t A_t log pi(a_t | s_t) over every step of the batch, with "
            "log pi of the action taken, net(states).gather(1, actions[:, None]).")


def _same_weights(got: dict, expected: dict) -> bool:
    """Whether two answers of :func:`call_improve_policy` hold the same weights after each step."""
    return all(np.allclose(mine, theirs, rtol=1e-3, atol=1e-7)
               for mine, theirs in zip(got["weights"], expected["weights"], strict=True))


def hidden_improve_policy(rng: np.random.Generator) -> list[dict]:
    """Three cases: two batches of 2 to 5 episodes of 1 to 40 steps (no two of a batch alike),
    gamma in [0.8, 1), SGD at lr 0.05 to 0.5, a network and made-up steps of their own seeds;
    the states' spread 1, 3 and 10, the last with a gradient to clip; in the second, a first
    batch of two episodes alike that both balance, whose advantages are all 0."""
    cases = []
    for scale in (1.0, 3.0, 10.0):
        batches = [sorted(rng.choice(np.arange(1, 41), int(rng.integers(2, 6)),
                                     replace=False).tolist()) for _ in range(2)]
        if scale == 3.0:
            batches[0] = [int(rng.integers(2, 41))] * 2
        cases.append({"seed": int(rng.integers(0, 2**31)), "init": int(rng.integers(0, 1000)),
                      "scale": scale, "lr": round(float(rng.uniform(0.05, 0.5)), 3),
                      "gamma": round(float(rng.uniform(0.8, 1.0)), 4), "batches": batches,
                      "balanced": scale == 3.0})
    return cases


declare(
    name="improve_policy", chapter=CHAPTER,
    call=call_improve_policy, expect=expect_improve_policy, judge=judge_improve_policy,
    shown=[{"seed": 1, "init": 0, "scale": 1.0, "lr": 0.2, "gamma": 0.9,
            "batches": [[30, 12, 25], [8, 40]]},
           {"seed": 2, "init": 3, "scale": 10.0, "lr": 0.1, "gamma": 0.98,
            "batches": [[1, 20], [15, 15, 3]]},
           {"seed": 3, "init": 1, "scale": 1.0, "lr": 0.1, "gamma": 0.9,
            "batches": [[10, 10], [7, 12]], "balanced": True}],
    hidden=hidden_improve_policy, references=("improve_policy", "reinforce_step"),
    passed="improve_policy: one step down -mean A_t log pi(a_t | s_t), A_t = (g_t - B_t) / std, "
           "the gradient clipped to norm 1, as sbrlib's improve_policy takes it.")


# --- the loop ------------------------------------------------------------------------------------
def call_train_policy(train_fn, case):
    """``train_fn(net, env, config, choose)`` on the harder robot cut at ``case["steps"]`` steps,
    from a seeded ``Net(4, 23, 8, 1)``, with a seeded sampler: the episode lengths it returns and
    the network's weights after it, flat."""
    import gymnasium
    import numpy as np
    import torch

    import sbrlib  # noqa: F401 - registers the robot's env
    from sbrlib.learners.reinforce import Config, sample_action
    from sbrlib.policies.networks import Net

    env = gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0", harder=True,
                         observation="features", max_episode_steps=case["steps"])
    net = Net(4, 23, 8, 1, seed=case["init"])
    config = Config(seed=case["seed"], gamma=case["gamma"], lr=case["lr"],
                    batch_episodes=case["batch_episodes"], max_episodes=case["max_episodes"],
                    success_streak=case["success_streak"])
    lengths = train_fn(net, env, config, sample_action(np.random.default_rng(case["draws"])))
    return {"lengths": [int(n) for n in lengths],
            "weights": torch.cat([p.detach().reshape(-1) for p in net.parameters()]).tolist()}


def expect_train_policy(case) -> dict:
    from sbrlib.learners.reinforce import train_policy

    return call_train_policy(functools.partial(train_policy, progress=False), case)


def judge_train_policy(got, expected, case) -> str | None:
    where = (f"batches of {case['batch_episodes']} episodes of at most {case['steps']} steps "
             f"from config.seed {case['seed']}, a streak of {case['success_streak']}, at most "
             f"{case['max_episodes']} episodes")
    lengths, want = got["lengths"], expected["lengths"]
    batch = case["batch_episodes"]
    if lengths[:batch] != want[:batch]:
        return (f"{where}: the first batch's episodes last {lengths[:batch]} steps, expected "
                f"{want[:batch]}. Hint: episode i plays from seed config.seed + i, i counting "
                "every episode so far, with the choose the loop is given.")
    if len(lengths) > len(want) and lengths[:len(want)] == want:
        return (f"{where}: {len(lengths)} episodes; the streak was reached after {len(want)}. "
                "Hint: stop after the batch in which config.success_streak balanced episodes "
                "in a row are reached.")
    if len(lengths) < len(want) and want[:len(lengths)] == lengths:
        return (f"{where}: it stopped after {len(lengths)} episodes, before a streak of "
                f"{case['success_streak']}. Hint: go on until the streak or "
                "config.max_episodes; a fall resets the streak to 0.")
    if lengths != want:
        return (f"{where}: the episodes last {lengths} steps, expected {want}. Hint: one "
                "improve_policy step after each batch, with one Adam optimizer at config.lr "
                "made before the loop.")
    if not np.allclose(got["weights"], expected["weights"], rtol=1e-3, atol=1e-6):
        return (f"{where}: the episodes are right, the network's weights are not. Hint: one "
                "Adam optimizer at config.lr, made before the loop; one improve_policy step "
                "after every batch but the one that completes the streak.")
    return None


def hidden_train_policy(rng: np.random.Generator) -> list[dict]:
    """Two short runs of batches of 2 or 3 episodes of the harder robot of at most 25 to 32 steps
    (a new network falls after some 20 to 40), from seeds in :data:`sbrlib.core.seeds.GRADING`,
    at most 12 episodes: the first with a streak of 2 to 4, the second with a streak of 13,
    which 12 episodes cannot reach, so that it makes every update."""
    return [{"seed": int(rng.integers(seeds.GRADING.start, seeds.GRADING.stop - 100)),
             "steps": int(rng.integers(25, 33)), "init": int(rng.integers(0, 1000)),
             "draws": int(rng.integers(0, 2**31)), "gamma": 0.95,
             "lr": round(float(rng.uniform(0.005, 0.05)), 4),
             "batch_episodes": int(rng.integers(2, 4)), "max_episodes": 12,
             "success_streak": streak} for streak in (int(rng.integers(2, 5)), 13)]


declare(
    name="train_policy", chapter=CHAPTER,
    call=call_train_policy, expect=expect_train_policy, judge=judge_train_policy,
    shown=[{"seed": 277347, "steps": 30, "init": 670, "draws": 4, "gamma": 0.95, "lr": 0.02,
            "batch_episodes": 2, "max_episodes": 12, "success_streak": 3},
           {"seed": 649415, "steps": 31, "init": 503, "draws": 2, "gamma": 0.95, "lr": 0.02,
            "batch_episodes": 3, "max_episodes": 12, "success_streak": 4}],
    hidden=hidden_train_policy, references=("train_policy", "train"), seconds=60.0,
    passed="train_policy: batches of seeded episodes, one update after each, stopping at the "
           "streak or the episode limit, as sbrlib's train_policy.")


# --- the improved network, handed in -----------------------------------------------------------
#: the file Chapter 5 saves its improved network to, beside the notebook
IMPROVED_FILE = "improved_net.pt"
#: the chapter's evaluation episodes of the harder robot (none of them trained on)
EVAL_SEEDS = range(200, 220)
#: of a case's 20 harder episodes, how many the handed-in network must balance
AT_LEAST = 12


declare_saved_network(
    name="improved_net", chapter=CHAPTER, file=IMPROVED_FILE, harder=True, at_least=AT_LEAST,
    shown_seeds=EVAL_SEEDS, hint="train it with your train_policy until its streak, and save it.")


# --- the optional challenge --------------------------------------------------------------------
#: the most training episodes the challenge's settings may take to reach the stopping rule, and
#: the most they may ask for (their ``max_episodes``)
FEWER_EPISODES = 1200
#: of a case's 20 harder episodes, how many the network they train must balance
FEWER_AT_LEAST = 18
#: the stopping rule, the chapter's (``reinforce.Config``'s): this many balanced in a row
STREAK = 10
#: the most episodes grading plays side by side for one gradient step
MOST_BATCH = 64


def limit_fewer_episodes(config) -> str | None:
    """Why grading does not train these settings (see :func:`train_fewer_episodes`), or None."""
    if config.success_streak != STREAK:
        return (f"keep the chapter's stopping rule, success_streak={STREAK} balanced episodes "
                f"in a row (got {config.success_streak!r})")
    if config.max_episodes > FEWER_EPISODES:
        return (f"set max_episodes to at most {FEWER_EPISODES}: the challenge is to reach the "
                f"rule within them (got {config.max_episodes})")
    if config.batch_episodes > MOST_BATCH:
        return (f"batch_episodes is at most {MOST_BATCH} here, the most grading plays side by "
                f"side (got {config.batch_episodes})")
    return None


def train_fewer_episodes(config):
    """sbrlib's REINFORCE with ``config`` as the chapter's training: on the harder robot's
    features, from the shipped imitation network. Returns (the improved network, its training
    episodes, whether it reached its stopping rule)."""
    from sbrlib.course.maintainer.registry import HARDER_FEATURES
    from sbrlib.course.maintainer.shipped import MODELS
    from sbrlib.learners import reinforce
    from sbrlib.policies.networks import Net

    net = Net.from_checkpoint(MODELS / "imitation.pt")
    _, log = reinforce.train(HARDER_FEATURES.make, config, net=net)
    return net, log.episodes, log.solved


def _fewer(used: int, reached: bool, balanced: float, episodes: int) -> str:
    rule = "reached" if reached else "did not reach"
    return (f"from the imitation network, the training {rule} its stopping rule in {used} "
            f"episodes, and the network balances {balanced} of {episodes} harder episodes (the "
            f"target: the rule within {FEWER_EPISODES} episodes, at least {FEWER_AT_LEAST} "
            "balanced)")


declare_trained_settings(
    name="fewer_episodes_config", chapter=CHAPTER, kind="sbrlib.learners.reinforce.Config",
    limits=limit_fewer_episodes, train=train_fewer_episodes,
    score=functools.partial(balanced_episodes, harder=True), at_least=FEWER_AT_LEAST,
    most_used=FEWER_EPISODES, measured=_fewer, shown_seeds=EVAL_SEEDS,
    hint="the chapter's settings take small careful steps; which settings make each step "
         "count for more, without making the training unstable?")


# --- concept questions ---------------------------------------------------------------------------
declare_concept(
    name="baseline_changes_the_noise", chapter=CHAPTER,
    question="What does subtracting the baseline B_t from g_t change in the REINFORCE update?",
    choices=[
        ("Only the noise of the estimate, not its expected direction.", True,
         "E over a ~ pi of grad log pi(a | s) is 0, so anything that does not depend on the "
         "action can be subtracted without moving the expected gradient; it shrinks the spread "
         "of the steps. (The batch's own mean includes the episode itself, a small bias the "
         "chapter states.)"),
        ("It removes a bias: without a baseline the gradient points the wrong way.", False,
         "Without a baseline the estimate is unbiased too, only much noisier: every advantage "
         "of the robot's positive returns is positive."),
        ("It makes every advantage positive.", False,
         "The opposite: about half the steps get a negative advantage, the worse-than-usual "
         "ones, whose actions become less probable."),
    ])

declare_concept(
    name="zero_spread_batch", chapter=CHAPTER,
    question=("A batch's episodes all balance, and all its advantages are 0. What must the "
              "update do before dividing by their standard deviation?"),
    choices=[
        ("Leave them as they are: a spread of 0 is not divided by.", True,
         "0 / 0 is NaN, and one NaN advantage turns every weight NaN; with all advantages 0 the "
         "step changes nothing, which is right for a batch with nothing to prefer."),
        ("Divide anyway: torch handles it.", False,
         "torch gives NaN for 0 / 0, and the check's case of two episodes alike shows the "
         "weights turning NaN."),
        ("Add 1 to every advantage first.", False,
         "That would make every action of the batch more probable: a push no return asked "
         "for."),
    ])

declare_concept(
    name="sampled_actions", chapter=CHAPTER,
    question="Why must REINFORCE sample its actions from pi instead of taking the most probable?",
    choices=[
        ("The update is an estimate of the return's gradient only for actions drawn from pi.",
         True,
         "The derivation's expectation E over a ~ pi turns into the sum over the steps only when "
         "a_t is a draw from pi; the greedy action is not, so its sum estimates nothing."),
        ("Greedy actions take longer to compute.", False,
         "An argmax is no slower than a draw; the reason is what the update means."),
        ("Sampled episodes are always longer.", False,
         "Sampling adds random commands; it makes no episode longer, and the chapter's "
         "comparison does not say which of its changes matters."),
    ])
