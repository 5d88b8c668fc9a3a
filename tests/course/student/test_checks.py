"""Exercise checkers: a correct answer passes, a typical wrong one fails with the hint."""

import math
import subprocess
import sys

import numpy as np
import pytest
import torch
from torch import nn

from sbrlib import MOTOR_COMMANDS, Features, Net, SpeedMemory, checks, nearest_action
from sbrlib.core import seeds
from sbrlib.core.episode import Episode
from sbrlib.course.student.checks import EXERCISES, STRICT_VARIABLE, CheckFailed
from sbrlib.course.student.checks.answers import answer
from sbrlib.course.student.checks.compare import short
from sbrlib.course.student.checks.exercise import verdict
from sbrlib.course.student.checks.pid_expert import TUNING_SEEDS, expect_student_pid
from sbrlib.learners import dqn, qlearning, reinforce
from sbrlib.learners.imitation import LabelledStates, collect, fit
from sbrlib.policies.network_policies import NetworkPolicy
from sbrlib.policies.pid import Pid
from sbrlib.worlds.gridworld import GridWorld


@pytest.fixture
def as_a_student(monkeypatch):
    monkeypatch.delenv(STRICT_VARIABLE)


def _words(capsys) -> str:
    """What the checks printed, its lines joined again by single spaces (a check shows its line
    broken into lines that fit, shown_text)."""
    return " ".join(capsys.readouterr().out.split())


def _stub(states, maze):
    raise NotImplementedError("Exercise: write this part, then run the check below.")


def _all_zero(states, maze):
    return [0.0] * (len(states) - 1)


def _indexes_too_far(states, maze):
    rewards = []
    for step in range(len(states)):
        rewards.append(-1.0 if states[step + 1] != maze.goal else 0.0)
    return rewards


def test_a_student_sees_one_line_for_an_exercise_not_written(as_a_student, capsys):
    checks.check("run_rewards", _stub)  # returns, raising nothing
    shown = capsys.readouterr().out.splitlines()
    assert shown == ["○ run_rewards is not written yet; the chapter goes on with sbrlib's "
                     "reference. Write it", "  in the cell above, run that cell, then this check."]


def test_a_student_sees_a_wrong_answer_and_its_hint(as_a_student, capsys):
    checks.check("run_rewards", _all_zero)
    shown = capsys.readouterr().out
    assert shown.startswith("✗ run_rewards: for states [4, 0, 0, 1")
    assert "Hint: r_t is paid for the step from s_t to s_(t+1)" in shown


def test_an_error_in_the_students_code_shows_their_line_and_none_of_sbrlibs(as_a_student,
                                                                            capsys):
    checks.check("run_rewards", _indexes_too_far)
    shown = capsys.readouterr().out
    assert shown.startswith("✗ run_rewards raised IndexError: list index out of range\n"
                            # the input it raised on, the first shown case's 11 states in full
                            "    on the check's case states = [4, 0, 0, 1, 1, 1, 2, 6, 7, 7, 3]\n"
                            "    in _indexes_too_far, line")
    assert "states[step + 1]" in shown  # the failing line of the student's function
    assert "sbrlib" not in shown and "Traceback" not in shown


def test_a_return_value_the_check_cannot_use_is_wrong_not_an_error_of_the_student(
        as_a_student, capsys):
    checks.check("run_rewards", lambda states, maze: 5)  # len(5) fails inside the check
    shown = _words(capsys)
    assert shown.startswith("✗ run_rewards: the check could not use what it returned "
                            "(TypeError: object of type 'int' has no len())")


def test_an_error_on_a_later_case_names_that_case_s_input(as_a_student, capsys):
    def run_returns(rewards, gamma):  # right, but refuses gamma = 0 (the fourth case)
        return [sum(gamma ** k * r for k, r in enumerate(rewards[t:]))
                for t in range(len(rewards))] if gamma else 1 / gamma

    checks.check("run_returns", run_returns)
    shown = capsys.readouterr().out.splitlines()
    assert shown[:2] == ["✗ run_returns raised ZeroDivisionError: float division by zero",
                         "    on the check's case rewards = [4.0, -1.0], gamma = 0.0"]


def test_a_shown_line_fits_the_notebook_and_breaks_no_number(as_a_student, capsys):
    reversed_returns = lambda rewards, gamma: _reference_returns(rewards, gamma)[::-1]  # noqa: E731
    checks.check("run_returns", reversed_returns)
    shown = capsys.readouterr().out.splitlines()
    with pytest.raises(CheckFailed) as failed, pytest.MonkeyPatch.context() as patch:
        patch.setenv(STRICT_VARIABLE, checks.STRICT)
        checks.check("run_returns", reversed_returns)
    message = str(failed.value)  # the line, unbroken: about 400 characters
    assert len(message) > 3 * checks.LINE_WIDTH and "\n" not in message
    assert 3 < len(shown) and max(len(line) for line in shown) <= checks.LINE_WIDTH == 88
    assert " ".join(shown).split() == message.split()  # every number whole, in order
    assert shown[1].startswith("  ")  # a continuation is indented


def test_shown_text_breaks_lines_at_spaces_only():
    numbers = ", ".join(f"-{k}.125" for k in range(30))  # 258 characters
    # four numbers a line: "  -10.125, -11.125, -12.125, -13.125," is 37 characters, a fifth
    # would make it 46 (and 41 with one digit), more than 40
    assert checks.shown_text(f"x [{numbers}]", width=40).splitlines() == [
        "x [-0.125, -1.125, -2.125, -3.125,", *(
            "  " + ", ".join(f"-{k}.125" for k in range(first, first + 4)) + ","
            for first in range(4, 28, 4)), "  -28.125, -29.125]"]
    assert checks.shown_text("a\n    in f, line 3: " + "y" * 50, width=30) == (
        "a\n    in f, line 3:\n      " + "y" * 50)  # a word too long stays whole
    assert checks.shown_text("short, as it was\nHint: two lines") == (
        "short, as it was\nHint: two lines")


def test_short_writes_a_case_with_long_lists_cut_at_every_depth():
    assert short({"rewards": [1.0, 2.0], "gamma": 0.5}) == "rewards = [1.0, 2.0], gamma = 0.5"
    assert short([[0.5, -1.0]] * 11) == "[[0.5, -1.0], [0.5, -1.0], [0.5, -1.0]] ... (11 in all)"
    assert short({"seeds": list(range(12)), "name": "a"}, most=12) == (
        "seeds = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11], name = 'a'")
    assert short({"seeds": list(range(13))}, most=12) == "seeds = [0, 1, 2] ... (13 in all)"


def _exits(states, maze):
    raise SystemExit(2)


def test_sys_exit_in_the_students_code_stops_nothing(as_a_student, capsys):
    checks.check("run_rewards", _exits)
    assert capsys.readouterr().out.startswith("✗ run_rewards raised SystemExit: 2\n"
                                              "    on the check's case states = [4, 0, 0, 1")


def test_is_written_falls_back_on_any_error_of_the_students_code(capsys):
    assert not checks.is_written(_stub, [0, 1], None)
    assert capsys.readouterr().out == ""
    assert not checks.is_written(_indexes_too_far, [0, 1], GridWorld.homework_maze())
    assert capsys.readouterr().out == ("_indexes_too_far raised IndexError: list index out of "
                                       "range; the cells below use sbrlib's reference instead\n")
    assert checks.is_written(_all_zero, [0, 1], None)


def test_a_right_answer_passes_for_a_student_too(as_a_student, capsys):
    checks.check("run_rewards", lambda states, maze: [0.0 if s == maze.goal else -1.0
                                                   for s in states[1:]])
    assert capsys.readouterr().out.startswith("✓ run_rewards")


def test_under_strict_an_unwritten_exercise_fails():
    with pytest.raises(CheckFailed, match="run_rewards raises NotImplementedError"):
        checks.check("run_rewards", _stub)


def test_under_strict_a_wrong_answer_fails_with_its_hint():
    with pytest.raises(CheckFailed, match="Hint: r_t is paid"):
        checks.check("run_rewards", _all_zero)


# --- Chapter 3 ------------------------------------------------------------------------------
def test_pd_law_checker_accepts_the_law_and_explains_a_flipped_sign():
    def pd_law(observation, speed, kp, kd):
        error = observation[0] - observation[1]
        return kp * error + kd * speed(error)

    checks.check("pd_law", pd_law)
    with pytest.raises(AssertionError, match="sign is flipped"):
        checks.check("pd_law", lambda o, speed, kp, kd: -pd_law(o, speed, kp, kd))
    with pytest.raises(AssertionError, match="D term is missing"):
        checks.check("pd_law", lambda o, speed, kp, kd: kp * (o[0] - o[1]))


def _pid_class(sign=1.0, integral=True, times_dt=True, this_step=True, encoder=True, clamp=True,
               reset=True):
    """A student's StudentPid, right or with one typical mistake."""

    class StudentPid:
        def __init__(self, kp, ki, kd, ke):
            self.gains, self.speed, self.integral = (kp, ki, kd, ke), SpeedMemory(), 0.0

        def reset(self):
            if reset:
                self.speed.reset()
                self.integral = 0.0

        def __call__(self, observation):
            kp, ki, kd, ke = self.gains
            error, before = observation[0] - observation[1], self.integral
            self.integral += error * (0.02 if times_dt else 1.0)
            command = sign * (kp * error + kd * self.speed(error)
                              + (ki * (self.integral if this_step else before) if integral else 0)
                              + (ke * observation[2] if encoder else 0))
            return min(max(command, -70.0), 70.0) if clamp else command

    return StudentPid


def test_the_pid_reference_is_the_law_worked_out_by_hand():
    # gains (20, 100, 1, 0.05), dt 0.02 s: e = 1.0, sum 0.02, rate 0 -> 20 + 2 = 22; then
    # e = 1.4, sum 0.048, rate 20, encoder 30 -> 28 + 4.8 + 20 + 1.5 = 54.3; then e = 2.4, sum
    # 0.096, rate 50, encoder 80 -> 111.6, clamped to 70
    first = expect_student_pid(EXERCISES["StudentPid"].shown[0])[0]
    assert first[:3] == pytest.approx([22.0, 54.3, 70.0])


def test_student_pid_checker_accepts_the_class_and_names_each_mistake():
    checks.check("StudentPid", _pid_class())
    for mistake, hint in (({"sign": -1.0}, "sign is flipped"),
                          ({"integral": False}, "I term is missing"),
                          ({"times_dt": False}, "adds error \\* dt each step"),
                          ({"this_step": False}, "include this step's error"),
                          ({"encoder": False}, "encoder term is missing"),
                          ({"clamp": False}, "not clamped"),
                          ({"reset": False}, "reset\\(\\) must clear")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("StudentPid", _pid_class(**mistake))


def test_student_pid_hidden_cases_tell_a_right_class_from_a_wrong_one():
    exercise = EXERCISES["StudentPid"]
    cases = exercise.hidden(np.random.default_rng(3))
    for pid_class, result in ((_pid_class(), "passed"), (_pid_class(reset=False), "wrong"),
                              (_pid_class(clamp=False), "wrong")):
        found = [answer(exercise.call, pid_class, case) for case in cases]
        assert verdict(exercise, cases, found).result == result


def _gains(kp=20.0, ki=100.0, kd=1.0, ke=0.05):
    return lambda: {"kp": kp, "ki": ki, "kd": kd, "ke": ke}


def test_harder_gains_steadier_than_the_expert_pass_and_the_expert_s_own_do_not():
    checks.check("harder_gains", _gains(kd=0.25))
    with pytest.raises(CheckFailed, match="mean \\|tilt\\| of 0.2.*which term passes"):
        checks.check("harder_gains", _gains())  # the expert's own gains
    with pytest.raises(CheckFailed, match="balances 0 of 20 harder episodes"):
        checks.check("harder_gains", _gains(kp=10, ki=50, kd=0))
    for bad in ({"kp": 20}, {"kp": 20, "ki": 100, "kd": 1, "ke": float("nan")}, [20, 100, 1, 0]):
        with pytest.raises(CheckFailed, match="harder_gains\\(\\) must return|finite number"):
            checks.check("harder_gains", lambda bad=bad: bad)


def test_harder_gains_are_scored_in_grading_on_episodes_never_tuned_on():
    exercise = EXERCISES["harder_gains"]
    (case,) = exercise.hidden(np.random.default_rng(11))
    assert len(case["seeds"]) == 20 and all(seed in seeds.GRADING for seed in case["seeds"])
    assert not set(case["seeds"]) & set(TUNING_SEEDS)
    assert case != exercise.hidden(np.random.default_rng(12))[0]
    for gains, result in ((_gains(kd=0.25), "passed"), (_gains(), "wrong")):
        found = [answer(exercise.call, gains, case)]
        assert verdict(exercise, [case], found).result == result


# --- Chapter 4: the network ------------------------------------------------------------------
class _GoodNet(nn.Module):
    def __init__(self, in_size, out_size, hidden_size):
        super().__init__()
        self.hidden = nn.Linear(in_size, hidden_size)
        self.out = nn.Linear(hidden_size, out_size)

    def hidden_features(self, x):
        return torch.relu(self.hidden(x))

    def forward(self, x):
        return torch.log_softmax(self.out(self.hidden_features(x)), dim=-1)


class _SoftmaxNet(_GoodNet):
    def forward(self, x):
        return torch.softmax(self.out(self.hidden_features(x)), dim=-1)


class _LinearNet(_GoodNet):
    def forward(self, x):
        return torch.log_softmax(self.out(self.hidden(x)), dim=-1)


class _BatchDimNet(_GoodNet):
    def forward(self, x):
        return torch.log_softmax(self.out(self.hidden_features(x)), dim=0)


class _WrongWidthNet(nn.Module):
    def __init__(self, in_size, out_size, hidden_size):
        super().__init__()
        self.layers = nn.Sequential(nn.Linear(in_size, 64), nn.ReLU(), nn.Linear(64, out_size),
                                    nn.LogSoftmax(dim=-1))

    def forward(self, x):
        return self.layers(x)


@pytest.mark.parametrize("net_class", [_GoodNet, Net])
def test_check_student_net_passes_a_correct_network(net_class, capsys):
    checks.check("StudentNet", net_class)
    assert capsys.readouterr().out.startswith("✓")


@pytest.mark.parametrize(("net_class", "hint"), [
    (_SoftmaxNet, "log-probabilities"),
    (_LinearNet, "no ReLU"),
    (_BatchDimNet, "dim=0"),
    (_WrongWidthNet, "hidden_size = 32"),
])
def test_check_student_net_names_the_mistake(net_class, hint):
    with pytest.raises(AssertionError, match=hint):
        checks.check("StudentNet", net_class)


# --- Chapter 4: nearest_action ---------------------------------------------------------------
def _nearest_command_not_index(actions, desired_action):
    actions = np.asarray(actions, dtype=float)
    return float(actions[np.argmin(np.abs(actions - desired_action))])


def _last_on_ties(actions, desired_action):
    distances = np.abs(np.asarray(actions, dtype=float) - desired_action)
    if distances.size == 0 or math.isnan(desired_action):
        raise ValueError("bad input")
    return int(len(distances) - 1 - np.argmin(distances[::-1]))


def _no_nan_check(actions, desired_action):
    actions = np.asarray(actions, dtype=float)
    if actions.size == 0:
        raise ValueError("no actions")
    return int(np.argmin(np.abs(actions - desired_action)))


def _plain_loop(actions, desired_action):
    if len(actions) == 0 or desired_action != desired_action:
        raise ValueError("bad input")
    best = 0
    for i, action in enumerate(actions):
        if abs(action - desired_action) < abs(actions[best] - desired_action):
            best = i
    return best


@pytest.mark.parametrize("function", [nearest_action, _plain_loop])
def test_check_nearest_action_passes_a_correct_answer(function, capsys):
    checks.check("nearest_action", function)
    assert capsys.readouterr().out.startswith("✓")


@pytest.mark.parametrize(("function", "hint"), [
    (_nearest_command_not_index, "return the index"),
    (_last_on_ties, "first index wins"),
    (_no_nan_check, "NaN"),
])
def test_check_nearest_action_names_the_mistake(function, hint):
    with pytest.raises(AssertionError, match=hint):
        checks.check("nearest_action", function)


# --- Chapter 1 -------------------------------------------------------------------------------
def _reference_rewards(states, maze):
    return [0.0 if s == maze.goal else -1.0 for s in states[1:]]


def _reference_returns(rewards, gamma):
    g, out = 0.0, []
    for r in reversed(rewards):
        g = r + gamma * g
        out.insert(0, g)
    return out


def test_check_run_rewards_passes_a_correct_answer(capsys):
    checks.check("run_rewards", _reference_rewards)
    assert capsys.readouterr().out.startswith("✓ run_rewards")


@pytest.mark.parametrize("function, hint", [
    (lambda states, maze: [-1.0] * (len(states) - 1), "0 when s_\\(t\\+1\\)"),   # no goal bonus
    (lambda states, maze: [-1.0] * len(states), "one reward per step"),         # one too many
    (lambda states, maze: None, "forget `return`"),
])
def test_check_run_rewards_names_the_mistake(function, hint):
    with pytest.raises(AssertionError, match=hint):
        checks.check("run_rewards", function)


def test_check_run_returns_passes_a_correct_answer(capsys):
    checks.check("run_returns", _reference_returns)
    assert "agrees with sbrlib.discounted_returns" in capsys.readouterr().out


def test_check_run_returns_names_the_mistake():
    with pytest.raises(AssertionError, match="work backwards") as raised:  # no discount
        checks.check("run_returns", lambda rewards, gamma: [sum(rewards[t:])
                                                            for t in range(len(rewards))])
    assert "reverse" not in str(raised.value)


@pytest.mark.parametrize("function, said", [
    (lambda rewards, gamma: _reference_returns(rewards, gamma)[::-1],
     # the first case, worked out by hand: g_9 = 0, g_8 = -1, g_7 = -1 + 0.9 * -1 = -1.9, ...
     "got [0.0, -1.0, -1.9, -2.71, -3.439, -4.0951, -4.6856, -5.217, -5.6953, -6.1258]. These "
     "are the right returns in reverse order, g_(T-1) first, as a backward loop finds them. "
     "Hint: reverse the list before you return it (a_list[::-1]), or insert each return at "
     "the front."),
    (lambda rewards, gamma: reversed(_reference_returns(rewards, gamma)),
     "run_returns returned a list_reverseiterator object. Hint: reversed() gives an iterator, "
     "not a list: return list(reversed(...)), or the list's [::-1]."),
    (lambda rewards, gamma: _reference_returns(rewards, gamma).reverse(),
     "A list's reverse() reverses it in place and returns None"),
])
def test_check_run_returns_recognises_a_reversed_answer(function, said):
    with pytest.raises(AssertionError) as raised:
        checks.check("run_returns", function)
    assert said in str(raised.value)
    assert "work backwards" not in str(raised.value)


# --- Chapter 4: collecting the expert's data ---------------------------------------------------
def _collector(after_step=False, learner_labels=False, expert_drives=False, no_reset=False,
               one_seed=False, past_the_end=False):
    """A student's collect_expert_data, right or with one typical mistake."""

    def collect_expert_data(expert, env, episodes, seed, learner=None):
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
                labels.append(nearest_action(MOTOR_COMMANDS,
                                             driven if learner_labels else command))
                observation, _, terminated, truncated, _ = env.step(driven)
                if after_step:
                    rows.append(features(observation))
                done = terminated if past_the_end else terminated or truncated
        return LabelledStates(np.array(rows, dtype=np.float32), np.array(labels))

    return collect_expert_data


def test_collect_checker_accepts_the_loop_and_names_each_mistake():
    checks.check("collect_expert_data", _collector())
    for mistake, hint in (({"after_step": True}, "before env.step"),
                          ({"learner_labels": True}, "with the expert's command, also when"),
                          ({"expert_drives": True}, "When a learner is given it drives"),
                          ({"no_reset": True}, "Reset the expert and the Features"),
                          ({"one_seed": True}, "seed=seed \\+ i"),
                          ({"past_the_end": True}, "env.step after the episode ended")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("collect_expert_data", _collector(**mistake))


def test_collect_hidden_cases_are_short_episodes_of_grading_s_seeds():
    exercise = EXERCISES["collect_expert_data"]
    cases = exercise.hidden(np.random.default_rng(2))
    assert [case["learner"] is None for case in cases] == [True, False, False]
    assert all(case["seed"] in seeds.GRADING and 20 <= case["steps"] <= 60 for case in cases)
    for collector, result in ((_collector(), "passed"), (_collector(no_reset=True), "wrong")):
        found = [answer(exercise.call, collector, case) for case in cases]
        assert verdict(exercise, cases, found).result == result


# --- Chapter 4: the training loop -------------------------------------------------------------
def _trainer(no_stop=False, stops_early=False, plain=False, summed=False, no_step=False):
    """A student's train_network, right or with one typical mistake."""

    def train_network(net, data, config, seed=0):
        generator = torch.Generator().manual_seed(seed)
        x, y = torch.from_numpy(data.features), torch.from_numpy(data.labels)
        optimizer = torch.optim.Adam(net.parameters(), lr=config.lr)
        loss_fn = nn.CrossEntropyLoss(label_smoothing=0.0 if plain else config.label_smoothing)
        losses = []
        for epoch in range(config.max_epochs):
            order, total = torch.randperm(len(y), generator=generator), 0.0
            for start in range(0, len(y), config.batch_size):
                batch = order[start:start + config.batch_size]
                loss = loss_fn(net(x[batch]), y[batch])
                optimizer.zero_grad()
                loss.backward()
                if not no_step:
                    optimizer.step()
                total += loss.item() * (1 if summed else len(batch))
            losses.append(total if summed else total / len(y))
            if (stops_early and epoch == 1) or (losses[-1] < config.loss_threshold
                                                and not no_stop):
                break
        return losses

    return train_network


def test_the_training_loop_checker_accepts_the_loop_and_names_each_mistake():
    checks.check("train_network", _trainer())
    for mistake, hint in (({"no_stop": True}, "but training went on"),
                          ({"stops_early": True}, "above the threshold"),
                          ({"plain": True}, "the least a label-smoothed loss can be"),
                          ({"summed": True}, "not their sum"),
                          ({"no_step": True}, "optimizer.step\\(\\)")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("train_network", _trainer(**mistake))


def test_the_training_loop_s_hidden_cases_tell_a_right_loop_from_a_wrong_one():
    exercise = EXERCISES["train_network"]
    cases = exercise.hidden(np.random.default_rng(6))
    assert [case["label_smoothing"] >= 0.3 for case in cases] == [True, False, False]
    for trainer, result in ((_trainer(), "passed"), (_trainer(plain=True), "wrong"),
                            (_trainer(no_stop=True), "wrong")):
        found = [answer(exercise.call, trainer, case) for case in cases]
        assert verdict(exercise, cases, found).result == result


# --- Chapter 4: a DAgger round ------------------------------------------------------------------
def _round(expert_drives=False, replaces=False, one_seed=False, no_refit=False, new_only=False):
    """A student's dagger_round, right or with one typical mistake."""

    def dagger_round(net, data, env, config, k):
        seed = config.seed + (0 if one_seed else 1000 * k)
        learner = None if expert_drives else NetworkPolicy(net)
        new = collect(Pid(), env, config.dagger_episodes, seed, learner)
        grown = new if replaces else data + new
        if not no_refit:
            fit(net, new if new_only else grown, config, seed=seed)
        return grown

    return dagger_round


def test_the_dagger_round_checker_accepts_the_round_and_names_each_mistake():
    checks.check("dagger_round", _round())
    for mistake, hint in (({"expert_drives": True}, "the learner drives"),
                          ({"replaces": True}, "Aggregate"),
                          ({"one_seed": True}, "config.seed \\+ 1000 \\* k"),
                          ({"no_refit": True}, "refit the network on all the data"),
                          ({"new_only": True}, "on the round's new states alone")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("dagger_round", _round(**mistake))


# --- Chapter 5: the homework's REINFORCE loop, in four steps -----------------------------------
def _player(after=False, undiscounted=False, greedy=False, short=False):
    """A student's play_episode, right or with one typical mistake."""

    def play_episode(net, env, seed, gamma, choose):
        state, _ = env.reset(seed=seed)
        steps, done = [], False
        while not done:
            with torch.no_grad():
                log_probabilities = net(torch.as_tensor(state)[None])[0]
            action = int(log_probabilities.argmax()) if greedy else choose(log_probabilities)
            next_state, r, terminated, truncated, _ = env.step(action)
            steps.append((next_state if after else state, action, r))
            state, done = next_state, terminated or truncated
        steps = steps[:-1] if short else steps
        rewards = [r for _, _, r in steps]
        returns = ([sum(rewards[t:]) for t in range(len(rewards))] if undiscounted else
                   _reference_returns(rewards, gamma))
        return [(g, s, a, r) for g, (s, a, r) in zip(returns, steps, strict=True)]

    return play_episode


def test_the_episode_checker_accepts_the_loop_and_names_each_mistake():
    checks.check("play_episode", _player())
    for mistake, hint in (({"after": True}, "s_t is the state after step t"),
                          ({"undiscounted": True}, "plain sum"),
                          ({"greedy": True}, "choose was never called"),
                          ({"short": True}, "one short")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("play_episode", _player(**mistake))


def _baseline(all_episodes=False, one_number=False):
    """A student's batch_baseline: the mean g_t over the episodes longer than t."""

    def batch_baseline(batch):
        longest = max(len(episode) for episode in batch)
        means = []
        for t in range(longest):
            returns = [episode[t][0] for episode in batch if t < len(episode)]
            means.append(sum(returns) / (len(batch) if all_episodes else len(returns)))
        return [sum(g for e in batch for g, *_ in e) / sum(map(len, batch))] if one_number \
            else means

    return batch_baseline


def test_the_baseline_checker_works_the_mean_out_by_hand():
    # episodes of 3, 1 and 2 steps: B_0 = (2.71 + 1 + 1.9) / 3 = 1.87, B_1 = (1.9 + 1) / 2 =
    # 1.45, B_2 = 1 (only the first is still running)
    batch = [[(g, None, 0, 1.0) for g in returns] for returns in ([2.71, 1.9, 1.0], [1.0],
                                                                   [1.9, 1.0])]
    np.testing.assert_allclose(reinforce.batch_baseline(batch), [1.87, 1.45, 1.0])
    checks.check("batch_baseline", _baseline())
    with pytest.raises(CheckFailed, match="divides by all 3 episodes"):
        checks.check("batch_baseline", _baseline(all_episodes=True))
    with pytest.raises(CheckFailed, match="one number per step"):
        checks.check("batch_baseline", _baseline(one_number=True))


def _improver(sign=-1.0, baseline=True, normalise=True, clip=True, zero_grad=True,
              over_n_minus_1=False, guard=True):
    """A student's improve_policy, written out, right or with one typical mistake."""

    def improve_policy(net, optimizer, batch):
        means = _baseline()(batch)
        advantages = np.array([g - (means[t] if baseline else 0.0) for episode in batch
                               for t, (g, _, _, _) in enumerate(episode)])
        spread = advantages.std(ddof=1 if over_n_minus_1 else 0)
        if normalise and (spread > 0 or not guard):
            with np.errstate(invalid="ignore", divide="ignore"):
                advantages = advantages / spread
        states = torch.as_tensor(np.array([s for e in batch for _, s, _, _ in e]))
        actions = torch.as_tensor([a for e in batch for _, _, a, _ in e])
        chosen = net(states).gather(1, actions[:, None])[:, 0]
        loss = sign * (torch.as_tensor(advantages, dtype=torch.float32) * chosen).mean()
        if zero_grad:
            optimizer.zero_grad()
        loss.backward()
        if clip:
            torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
        optimizer.step()
        return loss.item()

    return improve_policy


def test_the_update_checker_accepts_the_update_and_names_each_mistake():
    checks.check("improve_policy", _improver())
    for mistake, hint in (({"sign": 1.0}, "goes the wrong way"),
                          ({"baseline": False}, "leaves the baseline out"),
                          ({"normalise": False}, "standard deviation"),
                          ({"clip": False}, "not clipped"),
                          ({"zero_grad": False}, "zero_grad"),
                          ({"over_n_minus_1": True}, "over N - 1"),
                          ({"guard": False}, "divide by it only if it is not 0")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("improve_policy", _improver(**mistake))


def test_the_homework_s_update_is_reinforce_step_on_the_same_episodes():
    # the same batch as tuples and as Episodes: the same weights after one step each
    rng = np.random.default_rng(0)
    batch = []
    for steps in (5, 9, 2):
        rewards = [1.0] * (steps - 1) + [0.0]
        states = rng.normal(0, 1, (steps, 4)).astype(np.float32)
        batch.append(list(zip(_reference_returns(rewards, 0.9), states,
                              rng.integers(0, 23, steps).tolist(), rewards, strict=True)))
    episodes = [Episode(observations=np.array([s for _, s, _, _ in e] + [e[-1][1]]),
                        actions=np.array([a for _, _, a, _ in e]),
                        rewards=np.array([r for *_, r in e]), terminated=True) for e in batch]
    tuples, steps = Net(4, 23, 8, 1, seed=2), Net(4, 23, 8, 1, seed=2)
    reinforce.improve_policy(tuples, torch.optim.SGD(tuples.parameters(), lr=0.1), batch)
    reinforce.reinforce_step(steps, torch.optim.SGD(steps.parameters(), lr=0.1), episodes, 0.9)
    for mine, theirs in zip(tuples.parameters(), steps.parameters(), strict=True):
        torch.testing.assert_close(mine, theirs)


def _policy_trainer(no_streak=False, same_seeds=False, no_update=False, new_optimizers=False):
    """A student's train_policy, right or with one typical mistake."""

    def train_policy(net, env, config, choose):
        optimizer = torch.optim.Adam(net.parameters(), lr=config.lr)
        lengths, streak = [], 0
        while len(lengths) < config.max_episodes and (no_streak or
                                                      streak < config.success_streak):
            first = config.seed + (0 if same_seeds else len(lengths))
            batch = [reinforce.play_episode(net, env, first + i, config.gamma, choose)
                     for i in range(config.batch_episodes)]
            for episode in batch:
                lengths.append(len(episode))
                streak = streak + 1 if episode[-1][3] == 1.0 else 0
            if new_optimizers:
                optimizer = torch.optim.Adam(net.parameters(), lr=config.lr)
            if streak < config.success_streak and not no_update:
                reinforce.improve_policy(net, optimizer, batch)
        return lengths

    return train_policy


def test_the_loop_checker_accepts_the_loop_and_names_each_mistake():
    checks.check("train_policy", _policy_trainer())
    for mistake, hint in (({"no_streak": True}, "the streak was reached after"),
                          ({"same_seeds": True}, "config.seed \\+ i|expected"),
                          ({"no_update": True}, "improve_policy step")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("train_policy", _policy_trainer(**mistake))


# --- Chapter 6: kinematics and the Q-learning update --------------------------------------------
def _good_body_velocity(u):
    s, length = 2.0, 0.12
    return np.array([s * (u[2] - u[1]) / math.sqrt(3), s * (2 * u[0] - u[1] - u[2]) / 3,
                     s * (u[0] + u[1] + u[2]) / (3 * length)])


def test_body_velocity_checker_passes_a_correct_answer(capsys):
    checks.check("body_velocity", _good_body_velocity)
    assert capsys.readouterr().out.startswith("✓")


@pytest.mark.parametrize("wrong, hint", [
    (lambda u: -_good_body_velocity(u), "sign is flipped"),
    (lambda u: _good_body_velocity(u)[[1, 0, 2]], "swapped"),
    (lambda u: _good_body_velocity(u) * [1, 1, 0.12], "omega is off by a factor 0.12"),
    (lambda u: _good_body_velocity(u) / 2, "wheel-speed scale"),
    (lambda u: None, "forget `return`"),
])
def test_body_velocity_checker_hints(wrong, hint):
    with pytest.raises(AssertionError, match=hint):
        checks.check("body_velocity", wrong)


def _good_q_update(q, s, a, r, s2, terminated, alpha, gamma):
    target = r if terminated else r + gamma * q[s2].max()
    q[s, a] += alpha * (target - q[s, a])


def test_q_update_checker_passes_a_correct_answer(capsys):
    checks.check("q_update", _good_q_update)
    assert capsys.readouterr().out.startswith("✓")


def _no_terminal(q, s, a, r, s2, terminated, alpha, gamma):
    q[s, a] += alpha * (r + gamma * q[s2].max() - q[s, a])


def _sarsa_like(q, s, a, r, s2, terminated, alpha, gamma):
    target = r if terminated else r + gamma * q[s2, a]
    q[s, a] += alpha * (target - q[s, a])


def _no_alpha(q, s, a, r, s2, terminated, alpha, gamma):
    q[s, a] = r if terminated else r + gamma * q[s2].max()


def _returns_a_copy(q, s, a, r, s2, terminated, alpha, gamma):
    q = q.copy()
    _good_q_update(q, s, a, r, s2, terminated, alpha, gamma)
    return q


@pytest.mark.parametrize("wrong, hint", [
    (_no_terminal, "nothing follows"), (_sarsa_like, "best next action"),
    (_no_alpha, "step alpha of the way"), (_returns_a_copy, "in place"),
])
def test_q_update_checker_hints(wrong, hint):
    with pytest.raises(AssertionError, match=hint):
        checks.check("q_update", wrong)


# --- Chapter 6: the report's Q-learning loop, in steps -------------------------------------------
def _explorer(reversed_epsilon=False, last_of_ties=False, random_first=False):
    """A student's epsilon_greedy, right or with one typical mistake."""

    def epsilon_greedy(q_row, epsilon, rng):
        if random_first:  # the random action drawn every time, before u
            random_action = int(rng.integers(len(q_row)))
            return random_action if rng.random() < epsilon else int(np.argmax(q_row))
        explore = rng.random() > epsilon if reversed_epsilon else rng.random() < epsilon
        if explore:
            return int(rng.integers(len(q_row)))
        if last_of_ties:
            return len(q_row) - 1 - int(np.argmax(q_row[::-1]))
        return int(np.argmax(q_row))

    return epsilon_greedy


def test_the_exploration_checker_accepts_the_draw_and_names_each_mistake():
    checks.check("epsilon_greedy", _explorer())
    for mistake, hint in (({"reversed_epsilon": True}, "every action is the greedy one"),
                          ({"last_of_ties": True}, "take the first, as np.argmax does"),
                          ({"random_first": True}, "draw u = rng.random\\(\\) first")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("epsilon_greedy", _explorer(**mistake))


def test_an_epsilon_greedy_draw_worked_out_by_hand():
    # default_rng(0).random() is 0.637 and its next integers(3) is 1: epsilon 0.7 explores,
    # epsilon 0.5 does not; so the first action is 1 at 0.7 and the greedy 2 at 0.5
    rng = np.random.default_rng(0)
    assert round(float(rng.random()), 3) == 0.637 and int(rng.integers(3)) == 1
    cases = [{"q_row": [0.0, 1.0, 5.0], "epsilon": epsilon, "seed": 0, "draws": 1}
             for epsilon in (0.7, 0.5)]
    assert [EXERCISES["epsilon_greedy"].expect(case) for case in cases] == [[1], [2]]


def _table_trainer(truncated_is_terminal=False, no_decay=False, unseeded=False):
    """A student's train_table, right or with one typical mistake."""

    def train_table(env, config):
        states = config.discretiser
        q = np.zeros((states.n_states, env.action_space.n))
        rng = np.random.default_rng(config.seed)
        epsilon, lengths = config.epsilon_start, []
        for i in range(config.episodes):
            state = states(env.reset(seed=None if unseeded and i else config.seed + i)[0])
            terminated, truncated, steps = False, False, 0
            while not (terminated or truncated):
                action = qlearning.epsilon_greedy(q[state], epsilon, rng)
                observation, reward, terminated, truncated, _ = env.step(action)
                next_state = states(observation)
                ended = terminated or (truncated and truncated_is_terminal)
                qlearning.q_update(q, state, action, reward, next_state, ended, config.lr,
                                   config.gamma)
                state, steps = next_state, steps + 1
            lengths.append(steps)
            if not no_decay:
                epsilon = max(config.epsilon_decay * epsilon, config.epsilon_min)
        return q, lengths

    return train_table


def test_the_q_learning_loop_checker_accepts_the_loop_and_names_each_mistake():
    checks.check("train_table", _table_trainer())
    for mistake, hint in (({"truncated_is_terminal": True}, "truncated, is not terminal"),
                          ({"no_decay": True}, "an epsilon that never decays"),
                          ({"unseeded": True}, "config.seed \\+ i|differs")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("train_table", _table_trainer(**mistake))


def _regression_loop(summed=False, broadcast=False, new_optimizers=False):
    """A student's train_regressor, right or with one typical mistake."""

    def train_regressor(net, inputs, targets, epochs, batch, lr, generator):
        optimizer, losses = torch.optim.Adam(net.parameters(), lr=lr), []
        for _ in range(epochs):
            if new_optimizers:
                optimizer = torch.optim.Adam(net.parameters(), lr=lr)
            order, total = torch.randperm(len(inputs), generator=generator), 0.0
            for start in range(0, len(order), batch):
                rows = order[start:start + batch]
                predicted = net(inputs[rows]) if broadcast else net(inputs[rows])[:, 0]
                squared = (predicted - targets[rows]) ** 2
                loss = squared.sum() if summed else squared.mean()
                optimizer.zero_grad()
                loss.backward()
                optimizer.step()
                total += float(loss.detach()) * (1 if summed else len(rows))
            losses.append(total / len(order))
        return losses

    return train_regressor


def test_the_regression_loop_checker_accepts_the_loop_and_names_each_mistake():
    checks.check("train_regressor", _regression_loop())
    for mistake in ({"summed": True}, {"broadcast": True}, {"new_optimizers": True}):
        with pytest.raises(CheckFailed, match="torch.randperm\\(len\\(inputs\\)"):
            checks.check("train_regressor", _regression_loop(**mistake))


# --- Chapter 7 -------------------------------------------------------------------------------
def _action_values_by_hand(rewards, gamma):
    # the lecture's recursion, written out: V(A_i) = r_i + gamma V(A_(i+1)), from the last step
    values, future = [], 0.0
    for reward in reversed(rewards):
        future = reward + gamma * future
        values.append(future)
    return values[::-1]


def test_check_action_values_passes_the_recursion_and_catches_forward_sums(capsys):
    checks.check("action_values", _action_values_by_hand)
    assert capsys.readouterr().out.startswith("✓ action_values")
    with pytest.raises(AssertionError, match="work backwards"):
        checks.check("action_values", lambda rewards, gamma: np.cumsum(rewards))


@pytest.mark.parametrize(("function", "hint"), [
    (lambda r, q, t, g: r + g * q.max(dim=1).values, "no future"),
    (lambda r, q, t, g: r + g * (1 - t) * q.mean(dim=1), "not the average"),
    (lambda r, q, t, g: r + (1 - t) * q.max(dim=1).values, "multiply by gamma"),
    (lambda r, q, t, g: r[:, None] + g * (1 - t[:, None]) * q, "one target per transition"),
    (lambda r, q, t, g: None, "forget `return`"),
])
def test_check_td_target_names_the_mistake(function, hint):
    with pytest.raises(AssertionError, match=hint):
        checks.check("td_target", function)


def test_check_td_target_passes_a_torch_and_a_numpy_answer(capsys):
    checks.check("td_target", lambda r, q, t, g: r + g * (1 - t) * q.max(dim=1).values)
    assert capsys.readouterr().out.startswith("✓ td_target")
    checks.check("td_target", lambda r, q, t, g: (r + g * (1 - t) * q.max(dim=1).values).numpy())


# --- Chapter 7: the lecture's REINFORCE loss, DQN's minibatch and loss -------------------------
def _reinforce_loss(flipped=False, summed=False, probabilities=False):
    """A student's reinforce_loss, right or with one typical mistake."""

    def reinforce_loss(log_probabilities, actions, weights):
        taken = log_probabilities.gather(1, actions[:, None])[:, 0]
        taken = taken.exp() if probabilities else taken
        weighted = weights * taken
        loss = weighted.sum() if summed else weighted.mean()
        return loss if flipped else -loss

    return reinforce_loss


def test_the_reinforce_loss_checker_accepts_the_loss_and_names_each_mistake():
    checks.check("reinforce_loss", _reinforce_loss())
    for mistake, hint in (({"flipped": True}, "The sign is flipped"),
                          ({"summed": True}, "mean over the steps, not the sum"),
                          ({"probabilities": True}, "not the probabilities")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("reinforce_loss", _reinforce_loss(**mistake))
    with pytest.raises(CheckFailed, match="not a float, not a detached tensor"):
        checks.check("reinforce_loss", lambda lp, a, w: _reinforce_loss()(lp, a, w).item())


def test_the_lecture_s_loss_worked_out_by_hand():
    # two steps of two actions, log pi = log 0.5 for both: -(1 * log 0.5 + 3 * log 0.5) / 2
    case = {"scores": [[0.0, 0.0], [2.0, 2.0]], "actions": [0, 1], "weights": [1.0, 3.0]}
    expected = EXERCISES["reinforce_loss"].expect(case)
    assert expected["loss"] == pytest.approx(2 * math.log(2), rel=1e-6)


def _sampler(capacity=False, separate_draws=False):
    """A student's sample_batch, right or with one typical mistake."""

    def sample_batch(buffer, batch_size, rng):
        filled = buffer.capacity if capacity else len(buffer)
        fields = (buffer.observations, buffer.actions, buffer.rewards, buffer.next_observations,
                  buffer.terminated)
        rows = rng.integers(0, filled, size=batch_size)
        return dqn.Batch(*(torch.from_numpy(
            field[rng.integers(0, filled, size=batch_size) if separate_draws else rows])
            for field in fields))

    return sample_batch


def test_the_minibatch_checker_accepts_the_draw_and_names_each_mistake():
    checks.check("sample_batch", _sampler())
    for mistake, hint in (({"capacity": True}, "only len\\(buffer\\) rows are filled"),
                          ({"separate_draws": True}, "must come from the same row")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("sample_batch", _sampler(**mistake))


def _dqn_loss(squared=False, own_targets=False, into_target=False, best=False):
    """A student's dqn_loss, right or with one typical mistake."""

    def dqn_loss(q_net, target_net, batch, gamma):
        source = q_net if own_targets else target_net
        next_q = source(batch.next_observations)
        targets = dqn.td_target(batch.rewards, next_q if into_target else next_q.detach(),
                                batch.terminated, gamma)
        q = q_net(batch.observations)
        taken = q.max(dim=1).values if best else q.gather(1, batch.actions[:, None])[:, 0]
        return (torch.nn.functional.mse_loss if squared else
                torch.nn.functional.smooth_l1_loss)(taken, targets)

    return dqn_loss


def test_the_dqn_loss_checker_accepts_the_loss_and_names_each_mistake():
    checks.check("dqn_loss", _dqn_loss())
    for mistake, hint in (({"squared": True}, "the Huber loss"),
                          ({"own_targets": True}, "come from target_net, not from q_net"),
                          ({"into_target": True}, "reaches the target network"),
                          ({"best": True}, "the value of the action taken")):
        with pytest.raises(CheckFailed, match=hint):
            checks.check("dqn_loss", _dqn_loss(**mistake))


# --- every chapter: grading's hidden cases --------------------------------------------------------
@pytest.mark.parametrize(("name", "right", "wrong"), [
    ("play_episode", _player(), _player(after=True)),
    ("batch_baseline", _baseline(), _baseline(all_episodes=True)),
    ("improve_policy", _improver(), _improver(clip=False)),
    ("improve_policy", _improver(), _improver(guard=False)),
    ("train_policy", _policy_trainer(), _policy_trainer(no_update=True)),
    ("train_policy", _policy_trainer(), _policy_trainer(new_optimizers=True)),
    ("epsilon_greedy", _explorer(), _explorer(reversed_epsilon=True)),
    ("epsilon_greedy", _explorer(), _explorer(last_of_ties=True)),
    ("train_table", _table_trainer(),
     _table_trainer(truncated_is_terminal=True)),
    ("train_table", _table_trainer(),
     _table_trainer(no_decay=True)),
    ("train_regressor", _regression_loop(), _regression_loop(new_optimizers=True)),
    ("reinforce_loss", _reinforce_loss(), _reinforce_loss(summed=True)),
    ("sample_batch", _sampler(), _sampler(capacity=True)),
    ("dqn_loss", _dqn_loss(), _dqn_loss(squared=True)),
    ("dqn_loss", _dqn_loss(), _dqn_loss(own_targets=True)),
])
def test_grading_s_hidden_cases_tell_a_right_step_from_a_wrong_one(name, right, wrong):
    exercise = EXERCISES[name]
    for seed in range(3):  # grading runs of three seeds
        cases = exercise.hidden(np.random.default_rng(seed))
        for function, result in ((right, "passed"), (wrong, "wrong")):
            found = [answer(exercise.call, function, case) for case in cases]
            assert verdict(exercise, cases, found).result == result, (seed, result)


def test_later_cells_use_the_students_code_only_where_it_passes_its_check(capsys):
    assert checks.passes("run_rewards", lambda states, maze: [
        0.0 if s == maze.goal else -1.0 for s in states[1:]])
    assert not checks.passes("run_rewards", _stub)  # not written: nothing to say
    assert capsys.readouterr().out == ""
    assert not checks.passes("run_rewards", _all_zero)  # runs, but wrong: one line says so
    assert capsys.readouterr().out == ("run_rewards does not pass its check yet; the cells below "
                                       "use sbrlib's reference\n")
    with pytest.raises(ValueError, match="no exercise is called 'nope'"):
        checks.passes("nope", _stub)


def test_a_shown_result_is_read_back_from_its_output_and_nothing_else():
    output = {"output_type": "display_data", "data": {"text/plain": "✗ run_rewards: Hint: ..."},
              "metadata": {"sbrlib": {"exercise": "run_rewards", "result": "wrong"}}}
    assert checks.shown_result(output) == checks.CheckResult("run_rewards", "wrong",
                                                             "✗ run_rewards: Hint: ...")
    for junk in ({"metadata": {"sbrlib": "x"}}, {"metadata": "x"}, {"output_type": "stream"},
                 {"metadata": {"sbrlib": {"exercise": ["x"], "result": {}}}}):
        assert checks.shown_result(junk) is None


def test_a_check_given_something_else_than_the_function_says_so(as_a_student, capsys):
    checks.check("run_rewards", [0.0, -1.0])  # what the function returns, not the function
    shown = _words(capsys)
    assert shown.startswith("✗ run_rewards: the check takes your run_rewards itself (a function "
                            "or class, not its result), got [0.0, -1.0] (list)")


def test_importing_the_checks_loads_no_torch():
    # every chapter imports them; one that trains no network should not wait a second for torch
    shown = subprocess.run([sys.executable, "-c", "import sys\nfrom sbrlib import checks\n"
                            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'torch'))"],
                           capture_output=True, text=True, check=True).stdout
    assert shown.strip() == "[]"


# --- the chapters' optional challenges --------------------------------------------------------
def _graded(name: str, function, seeds_of_grading=range(3)) -> list[str]:
    """The results of ``function`` on the shown cases and on three grading runs' hidden ones."""
    exercise = EXERCISES[name]
    runs = [exercise.shown] + [exercise.hidden(np.random.default_rng(s)) for s in seeds_of_grading]
    return [verdict(exercise, cases, [answer(exercise.call, function, c) for c in cases]).result
            for cases in runs]


def test_a_challenge_not_taken_says_so_and_stops_nothing(as_a_student, capsys):
    checks.check("state_values", lambda maze, gamma: _stub(None, maze))
    assert capsys.readouterr().out.startswith("○ state_values: the optional challenge is not "
                                              "taken; nothing in the chapter needs it.")


def test_a_chapter_has_one_challenge_at_most():
    from sbrlib.course.student.checks.exercise import declare

    first = EXERCISES["state_values"]
    with pytest.raises(ValueError, match="has a challenge already, 'state_values'"):
        declare(**{**first.__dict__, "name": "second_challenge"})
    assert "second_challenge" not in EXERCISES
    assert checks.challenge_of("01_discounted_rewards") is first and first.challenge


def _value_iteration(maze, gamma, sweeps=None, goal_value=0.0):
    """Value iteration by hand: every open state's best one-step reward plus the discounted
    value where it leads, until no value moves by 1e-12 (or for ``sweeps`` sweeps)."""
    values = np.zeros(maze.n_states)
    values[maze.goal] = goal_value
    done = 0
    while sweeps is None or done < sweeps:
        new = values.copy()
        for s in range(maze.n_states):
            if maze.is_open(s) and s != maze.goal:
                new[s] = max(maze.reward(maze.move(s, a)) + gamma * values[maze.move(s, a)]
                             for a in (1, 2, 3, 4))
        done += 1
        if np.max(np.abs(new - values)) < 1e-12:
            return new
        values = new
    return values


def test_state_values_by_hand_meet_the_challenge_and_fifty_sweeps_do_not(as_a_student, capsys):
    assert _graded("state_values", _value_iteration) == ["passed"] * 4
    maze = GridWorld.homework_maze()
    # a state d steps from the goal is worth -(1 + gamma + ... + gamma^(d-2)): the start, 4 away
    assert _value_iteration(maze, 0.9)[maze.start] == pytest.approx(-(1 + 0.9 + 0.81))
    checks.check("state_values", lambda maze, gamma: _value_iteration(maze, gamma, sweeps=50))
    shown = _words(capsys)  # where the goal is walled off, 50 sweeps fall short
    assert "['..OG', 'RO.O', 'OO.O', '....'] with gamma = 0.9," in shown
    assert "the target at most 1e-06" in shown
    checks.check("state_values", lambda maze, gamma: _value_iteration(maze, gamma, goal_value=-1))
    assert "V(3) should be 0.000000, yours is -1.000000" in _words(capsys)
    checks.check("state_values", lambda maze, gamma: [0.0])  # one value, not one a state
    assert "could not use what it returned (IndexError" in _words(capsys)
    exercise = EXERCISES["state_values"]  # a kernel's answer of one value, not one an open state
    assert "the answer holds 1 values for the maze's 12 open states" in verdict(
        exercise, exercise.shown[:1], [{"value": [0.0]}]).message


def test_fireproof_rewards_keep_every_slippery_run_out_of_the_fire(as_a_student, capsys):
    assert _graded("fireproof_rewards", lambda: {"fire_reward": -20.0}) == ["passed"] * 4
    checks.check("fireproof_rewards", lambda: {"fire_reward": -10.0})  # the chapter's design
    shown = _words(capsys)
    assert "6 of 1000 runs enter the fire, 1000 reach the goal" in shown
    checks.check("fireproof_rewards", lambda: {"step_reward": 0.1, "fire_reward": -20.0})
    assert "0 reach the goal" in _words(capsys)
    checks.check("fireproof_rewards", lambda: {"fire": -20})
    assert "unknown keys ['fire']" in _words(capsys)


def test_gentle_gains_jerk_the_motor_less_and_the_exercise_s_steady_ones_do_not(as_a_student,
                                                                                  capsys):
    assert _graded("gentle_gains", _gains(kp=15, kd=0)) == ["passed"] * 4
    checks.check("gentle_gains", _gains(kd=0.25))  # steady enough for the exercise, not gentle
    shown = _words(capsys)
    assert "mean |tilt| 0.193 degrees, the command changing by 11.5 motor units" in shown
    checks.check("gentle_gains", _gains(kp=5, kd=0))  # gentle, but it lets the robot lean
    assert "mean |tilt| 0.370 degrees, the command changing by 1.6" in _words(capsys)
