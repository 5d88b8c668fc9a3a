"""What a chapter hands in as a file: networks saved as weights alone and read back as sbrlib's
Net without the student's code, a Q table read as data; every way a file can be wrong named;
Chapter 4's network scored on the robot, Chapter 5's on the harder robot, Chapter 6's table on
the fixed ball; the challenges' files, Chapter 4's small network and Chapter 6's moving-ball
table."""

import base64
import shutil

import numpy as np
import pytest
import torch

from sbrlib import checks
from sbrlib.course.instructor.grading.grade import MAX_REPORT
from sbrlib.course.maintainer.registry import MODELS, RECIPES
from sbrlib.course.student.checks import EXERCISES, CheckFailed
from sbrlib.course.student.checks.answers import answer
from sbrlib.course.student.checks.deep_rl_cartpole import DQN_FILE, REINFORCE_FILE
from sbrlib.course.student.checks.exercise import verdict
from sbrlib.course.student.checks.handed_in import (
    MOST_BYTES,
    call_saved_file,
    declare_handed_in,
    read_handed_in,
    read_robot_network,
    save_network,
)
from sbrlib.course.student.checks.imitation_learning import IMITATION_FILE, SMALL_FILE
from sbrlib.course.student.checks.policy_improvement import IMPROVED_FILE
from sbrlib.course.student.checks.q_learning import MOVING_TABLE_FILE, TABLE_FILE
from sbrlib.policies.networks import Net
from sbrlib.policies.tables import TablePolicy


class _StudentNet(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.hidden1, self.hidden2 = torch.nn.Linear(4, 16), torch.nn.Linear(16, 16)
        self.output = torch.nn.Linear(16, 23)

    def forward(self, x):
        x = torch.relu(self.hidden2(torch.relu(self.hidden1(x))))
        return torch.log_softmax(self.output(x), dim=-1)


def _read(got, file: str):
    """The robot's network in a handed-in file's answer, or what is wrong with the file."""
    return read_handed_in(got, file, read_robot_network, "network")


def _answer(path) -> dict:
    return call_saved_file(str(path), {"most": MOST_BYTES})


def test_a_saved_student_network_reads_back_as_its_weights_in_a_net(tmp_path):
    torch.manual_seed(0)
    student = _StudentNet()
    path = save_network(student, tmp_path / "net.pt")
    got = _answer(path)
    assert base64.b64decode(got["bytes"]) == path.read_bytes()
    net = _read(got, "net.pt")
    inputs = torch.randn(9, 4)
    torch.testing.assert_close(net(inputs), student(inputs))


def test_a_network_of_other_sizes_is_not_saved(tmp_path):
    with pytest.raises(ValueError, match="maps 4 inputs to 5 outputs"):
        save_network(Net(4, 5), tmp_path / "net.pt")
    assert not (tmp_path / "net.pt").exists()


def test_every_wrong_file_is_named(tmp_path):
    with pytest.raises(NotImplementedError, match="no file .*net.pt has been saved"):
        _answer(tmp_path / "net.pt")
    (tmp_path / "big.pt").write_bytes(b"x" * (MOST_BYTES + 1))
    assert _answer(tmp_path / "big.pt") == {"too_large": MOST_BYTES + 1}
    assert "more than the 2000000" in _read(_answer(tmp_path / "big.pt"), "big.pt")
    (tmp_path / "cut.pt").write_bytes(save_network(Net(4, 23), tmp_path / "whole.pt")
                                      .read_bytes()[:500])
    found = _read(_answer(tmp_path / "cut.pt"), "cut.pt")
    assert found.startswith("cut.pt is not a network sbrlib can load")
    assert str(tmp_path) not in found
    Net(4, 5).save(tmp_path / "other.pt")
    assert "5 outputs" in _read(_answer(tmp_path / "other.pt"), "other.pt")
    assert "could not read" in _read({"bytes": "not base64!"}, "net.pt")


def test_a_pickle_that_runs_code_is_refused_unrun(tmp_path):
    class Payload:
        def __reduce__(self):
            return (shutil.rmtree, (str(tmp_path / "victim"),))

    (tmp_path / "victim").mkdir()
    torch.save({"layers.0.weight": Payload()}, tmp_path / "evil.pt")
    assert "is not a network sbrlib can load" in _read(
        _answer(tmp_path / "evil.pt"), "evil.pt")
    assert (tmp_path / "victim").is_dir()


@pytest.fixture
def in_a_workspace(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_chapter_4s_network_passes_when_it_balances_and_fails_with_its_count(in_a_workspace):
    shutil.copy(MODELS / RECIPES["imitation"].file, IMITATION_FILE)
    checks.check("imitation_net")
    Net(4, 23, seed=0).save(IMITATION_FILE)  # untrained: it balances none
    with pytest.raises(CheckFailed, match="balances 0 of 20 normal episodes; at least 16"):
        checks.check("imitation_net")
    (in_a_workspace / IMITATION_FILE).unlink()
    with pytest.raises(CheckFailed, match="under SBRLIB_CHECKS=strict every exercise is written"):
        checks.check("imitation_net")


def test_a_student_who_has_trained_no_network_of_their_own_sees_it_is_not_saved_yet(
        in_a_workspace, monkeypatch, capsys):
    monkeypatch.delenv("SBRLIB_CHECKS")
    checks.check("imitation_net")
    assert " ".join(capsys.readouterr().out.split()) == (  # the words, as wrapped to be shown
        "○ imitation_net: no imitation_net.pt is saved yet; the cell above saves it once your own "
        "network is trained, and this check then scores it.")


def test_grading_scores_chapter_4s_network_on_episodes_of_its_own(in_a_workspace):
    exercise = EXERCISES["imitation_net"]
    shutil.copy(MODELS / RECIPES["imitation"].file, IMITATION_FILE)
    cases = exercise.hidden(np.random.default_rng(4))
    assert cases != exercise.hidden(np.random.default_rng(5))
    assert not set(cases[0]["seeds"]) & set(exercise.shown[0]["seeds"])
    found = [answer(exercise.call, exercise.file, case) for case in cases]
    assert verdict(exercise, cases, found).result == "passed"


def test_the_largest_file_a_chapter_may_save_fits_in_grading_s_report():
    assert len(base64.b64encode(b"x" * MOST_BYTES)) < MAX_REPORT / 2


def test_chapter_5s_network_passes_on_the_harder_robot_and_the_imitation_network_does_not(
        in_a_workspace):
    shutil.copy(MODELS / RECIPES["improved"].file, IMPROVED_FILE)
    checks.check("improved_net")
    shutil.copy(MODELS / RECIPES["imitation"].file, IMPROVED_FILE)  # not improved: it falls
    with pytest.raises(CheckFailed, match="of 20 harder episodes; at least 12"):
        checks.check("improved_net")


def test_grading_scores_chapter_5s_network_on_harder_episodes_of_its_own(in_a_workspace):
    exercise = EXERCISES["improved_net"]
    shutil.copy(MODELS / RECIPES["improved"].file, IMPROVED_FILE)
    cases = exercise.hidden(np.random.default_rng(4))
    assert not set(cases[0]["seeds"]) & set(exercise.shown[0]["seeds"])
    found = [answer(exercise.call, exercise.file, case) for case in cases]
    assert verdict(exercise, cases, found).result == "passed"


def _shipped_table() -> np.ndarray:
    return TablePolicy.load(MODELS / RECIPES["ballchase-fixed"].file).q


def test_chapter_6s_table_passes_when_it_catches_and_fails_with_its_count(in_a_workspace):
    np.save(TABLE_FILE, _shipped_table())
    checks.check("ball_table")
    np.save(TABLE_FILE, np.zeros((24, 27)))  # untrained: it spins on the spot, catching nothing
    with pytest.raises(CheckFailed, match="catches the fixed ball in 0 of 20 episodes; at least "
                                          "18 catches"):
        checks.check("ball_table")


def test_a_table_that_is_not_the_chapter_s_is_named_and_a_pickle_is_refused_unrun(
        in_a_workspace):
    np.save(TABLE_FILE, np.zeros((4, 27)))
    with pytest.raises(CheckFailed, match="24 states x 27 actions is needed, it holds shape "
                                          "\\(4, 27\\)"):
        checks.check("ball_table")
    (in_a_workspace / "victim").mkdir()

    class Payload:
        def __reduce__(self):
            return (shutil.rmtree, (str(in_a_workspace / "victim"),))

    np.save(TABLE_FILE, np.array([Payload()], dtype=object), allow_pickle=True)
    with pytest.raises(CheckFailed, match="is not a Q table sbrlib can load: not a table saved "
                                          "by np.save"):
        checks.check("ball_table")
    assert (in_a_workspace / "victim").is_dir()
    (in_a_workspace / TABLE_FILE).write_bytes(b"\x93NUMPY damaged")
    with pytest.raises(CheckFailed, match="is not a Q table sbrlib can load"):
        checks.check("ball_table")


def test_grading_scores_chapter_6s_table_on_episodes_of_its_own(in_a_workspace):
    exercise = EXERCISES["ball_table"]
    np.save(TABLE_FILE, _shipped_table())
    cases = exercise.hidden(np.random.default_rng(4))
    assert not set(cases[0]["seeds"]) & set(exercise.shown[0]["seeds"])
    found = [answer(exercise.call, exercise.file, case) for case in cases]
    assert verdict(exercise, cases, found).result == "passed"


@pytest.mark.parametrize(("name", "file", "shipped"), [
    ("cartpole_reinforce", REINFORCE_FILE, "cartpole-reinforce"),
    ("cartpole_dqn", DQN_FILE, "cartpole-dqn")])
def test_chapter_7s_networks_pass_when_they_balance_the_pole_and_fail_with_their_mean(
        name, file, shipped, in_a_workspace):
    shutil.copy(MODELS / RECIPES[shipped].file, file)
    checks.check(name)
    Net(4, 2, 8, 1, seed=0).save(file)  # untrained: the pole falls within some tens of steps
    with pytest.raises(CheckFailed, match="keeps the pole up for a mean of [0-9.]+ steps over "
                                          "20 episodes; at least a mean of"):
        checks.check(name)
    Net(4, 23).save(file)  # the robot's network, not CartPole's
    with pytest.raises(CheckFailed, match="is not a network sbrlib can load: .*23 outputs, 2 "
                                          "are needed"):
        checks.check(name)


# --- the challenges' files -----------------------------------------------------------------------
def test_a_file_is_scored_against_one_bound(in_a_workspace):
    with pytest.raises(ValueError, match="give at_least or at_most, one of them"):
        declare_handed_in(name="two_bounds", chapter="x", file="x.npy", read=None, score=None,
                          at_least=1, at_most=2, measured=None, needed="", shown_seeds=(),
                          thing="", hint="")
    assert "two_bounds" not in EXERCISES


def test_chapter_4s_small_network_is_refused_unplayed_when_too_large(in_a_workspace):
    shutil.copy(MODELS / RECIPES["imitation"].file, SMALL_FILE)  # 1975 parameters
    with pytest.raises(CheckFailed, match="is not a network of at most 200 parameters sbrlib can "
                                          "load: it has 1975 parameters, more than the 200"):
        checks.check("small_imitation_net")
    Net(4, 23, 4, 2, seed=0).save(SMALL_FILE)  # 4 * 4 + 4 + 4 * 4 + 4 + 4 * 23 + 23 = 155
    with pytest.raises(CheckFailed, match="balances 0 of 20 normal episodes; at least 18"):
        checks.check("small_imitation_net")  # small enough, but untrained


def _moving_table(**changes) -> np.ndarray:
    import dataclasses

    from sbrlib.learners import qlearning

    recipe = RECIPES["ballchase-moving"]
    config = dataclasses.replace(recipe.config, **changes)
    policy, _ = qlearning.train(recipe.trained_on.make, config, progress=False)
    return policy.q


def test_chapter_6s_moving_table_passes_when_it_catches_sooner_than_the_chapter_s(
        in_a_workspace):
    np.save(MOVING_TABLE_FILE, _moving_table(gamma=0.95))
    checks.check("moving_table")
    exercise = EXERCISES["moving_table"]
    for seed in range(3):  # three grading runs, 500 episodes of their own each
        cases = exercise.hidden(np.random.default_rng(seed))
        assert len(cases[0]["seeds"]) == 500
        assert not set(cases[0]["seeds"]) & set(exercise.shown[0]["seeds"])
        found = [answer(exercise.call, exercise.file, case) for case in cases]
        assert verdict(exercise, cases, found).result == "passed"
    np.save(MOVING_TABLE_FILE, TablePolicy.load(MODELS / RECIPES["ballchase-moving"].file).q)
    with pytest.raises(CheckFailed, match="catches the moving ball in 2[3-9].[0-9] steps on "
                                          "average over 500 episodes; at most 22 steps"):
        checks.check("moving_table")  # the chapter's shipped table: slower


# --- the challenges on a learner's settings -------------------------------------------------------
def _verdicts(name: str, settings, grading_seed: int = 4) -> list[str]:
    """The check's verdict on ``settings`` (a function returning a Config), and grading's on
    hidden cases of its own: the lines shown."""
    exercise = EXERCISES[name]
    runs = [exercise.shown, exercise.hidden(np.random.default_rng(grading_seed))]
    assert not set(runs[1][0]["seeds"]) & set(runs[0][0]["seeds"])
    return [verdict(exercise, cases, [answer(exercise.call, settings, c) for c in cases]).message
            for cases in runs]


def _forged(name: str, value) -> str:
    """The verdict on an answer a kernel made up, ``value``, on the shown case."""
    exercise = EXERCISES[name]
    return verdict(exercise, exercise.shown, [{"value": value}]).message


def test_chapter_5s_settings_reach_the_rule_in_fewer_episodes_and_the_chapter_s_do_not():
    import dataclasses

    from sbrlib.course.student.checks.policy_improvement import STREAK
    from sbrlib.learners import reinforce

    assert STREAK == reinforce.Config().success_streak  # the chapter's rule, CONFIG's

    faster = lambda: reinforce.Config(lr=3e-3, temperature=1.5, max_episodes=1200)  # noqa: E731
    shown, graded = _verdicts("fewer_episodes_config", faster)
    # torch's sums differ by processor: the outcome is promised, not the episode count
    assert shown.startswith("✓ fewer_episodes_config: from the imitation network, the training "
                            "reached its stopping rule in ")
    assert graded.startswith("✓")
    cut_short = lambda: reinforce.Config(max_episodes=32)  # noqa: E731 - the rule out of reach
    assert "did not reach its stopping rule in 32 episodes" in _verdicts(
        "fewer_episodes_config", cut_short)[0]
    for settings, refused in (
            (reinforce.Config(success_streak=1, max_episodes=16),
             "keep the chapter's stopping rule, success_streak=10"),
            (reinforce.Config(), "set max_episodes to at most 1200"),  # the chapter's 4000
            (reinforce.Config(max_episodes=1200, batch_episodes=1000),
             "batch_episodes is at most 64 here")):
        assert refused in _verdicts("fewer_episodes_config", lambda s=settings: s)[0]
    assert "must return a learner's Config, got dict" in _verdicts(
        "fewer_episodes_config", lambda: {"lr": 3e-3})[0]
    fields = dataclasses.asdict(faster())
    for value, refused in (  # what a hostile kernel may answer in the settings' place
            ({"kind": "sbrlib.learners.dqn.Config", "fields": fields},
             "must return a Config of sbrlib.learners.reinforce, got a sbrlib.learners.dqn"),
            ({"kind": "sbrlib.learners.reinforce.Config", "fields": {**fields, "x": 1}},
             "are not a Config's fields"),
            ({"kind": "sbrlib.learners.reinforce.Config", "fields": {**fields, "lr": [3e-3]}},
             "settings here are numbers, flags and names"),
            ({"kind": "sbrlib.learners.reinforce.Config", "fields": {**fields, "lr": -1.0}},
             "Config: lr"),
            ([1, 2], "could not read the settings")):
        assert refused in _forged("fewer_episodes_config", value)


def test_chapter_7s_settings_solve_cartpole_in_fewer_steps_and_a_short_plain_run_does_not():
    import dataclasses

    from sbrlib.learners import dqn

    chapter = dataclasses.replace(dqn.Config(), total_timesteps=8000, exploration_fraction=1.0,
                                  stop_total_reward=None)  # the chapter's full DQN
    faster = dataclasses.replace(
        chapter, total_timesteps=5000, stop_total_reward=500.0, train_frequency=64,
        gradient_steps=64, target_network_frequency=64, lr=1e-3, eval_frequency=64)
    shown, graded = _verdicts("fewer_steps_config", lambda: faster)
    assert shown.startswith("✓ fewer_steps_config: the DQN trained for ") and graded[0] == "✓"
    # what the kernel says besides the settings takes no part: the run is grading's own
    forged = {**answer(EXERCISES["fewer_steps_config"].call, lambda: faster,
                       {})["value"], "used": 1, "bytes": "AAAA"}
    assert _forged("fewer_steps_config", forged) == shown
    short = dataclasses.replace(chapter, total_timesteps=2000)
    assert "the DQN trained for 2000 environment steps, and its network keeps the pole up " \
        "for a mean of" in _verdicts("fewer_steps_config", lambda: short)[0]
    for settings, refused in (
            (chapter, "set total_timesteps to at most 5000"),
            (dataclasses.replace(faster, train_frequency=1, gradient_steps=100),
             "these settings ask for 400000 gradient steps; grading trains at most 20000"),
            (dataclasses.replace(faster, eval_frequency=1),
             "ask for 50000 validation episodes")):
        assert refused in _verdicts("fewer_steps_config", lambda s=settings: s)[0]
