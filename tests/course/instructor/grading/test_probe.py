"""Grading's last cell: every exercise's call, run from its source alone, gives the answers that
judge the reference solutions right on grading's hidden cases."""

from __future__ import annotations

import ast
import dataclasses
import json
import shutil

import nbformat
import numpy as np
import pytest

from sbrlib.course.contract import PASSED, SOLUTION_TAG
from sbrlib.course.instructor.grading.grade import hidden_cases
from sbrlib.course.instructor.grading.probe import probe_source
from sbrlib.course.maintainer.registry import MODELS, RECIPES
from sbrlib.course.student.checks import EXERCISES, exercises_of
from sbrlib.course.student.checks.deep_rl_cartpole import DQN_FILE, REINFORCE_FILE
from sbrlib.course.student.checks.exercise import verdict
from sbrlib.course.student.checks.q_learning import TABLE_FILE
from sbrlib.policies.tables import TablePolicy

from .made import CHAPTERS

#: the names a chapter's cells give the student's functions once they are written, which a
#: later solution calls (Chapter 4's dagger_round collects and trains with them, Chapter 5's update
#: and loop take the baseline, play and update with them, Chapter 6's loop explores and updates
#: with them, Chapter 7's DQN loss takes its targets with one)
CHOSEN = {"collector": "collect_expert_data", "trainer": "train_network",
          "episode_player": "play_episode", "baseline_of": "batch_baseline",
          "improver": "improve_policy", "updater": "q_update", "explorer": "epsilon_greedy",
          "loss_of": "reinforce_loss", "target_of": "td_target"}


def _solutions(chapter: str) -> dict:
    """The names the chapter's solution cells define, with what the chapter's cells import
    before them (their import statements alone)."""
    namespace = {}
    nb = nbformat.read(CHAPTERS[chapter], as_version=4)
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        if SOLUTION_TAG in cell.metadata.get("tags", []):
            exec(cell.source, namespace)
            continue
        imports = [node for node in ast.parse(cell.source).body
                   if isinstance(node, ast.Import | ast.ImportFrom)]
        exec(compile(ast.Module(imports, type_ignores=[]), chapter, "exec"), namespace)
    for name, written in CHOSEN.items():
        if written in namespace:
            namespace[name] = namespace[written]
    return namespace


def _probe(source: str, namespace: dict) -> str:
    """What the probe cell's last line gives, run in ``namespace`` as a kernel would."""
    *body, last = source.splitlines()
    exec("\n".join(body), namespace)
    return eval(last, namespace)


#: the shipped model that stands for what a chapter trains and saves, by its file
SAVED = {"imitation_net.pt": "imitation", "improved_net.pt": "improved",
         TABLE_FILE: "ballchase-fixed", REINFORCE_FILE: "cartpole-reinforce",
         DQN_FILE: "cartpole-dqn"}


def _hand_in(file: str) -> None:
    """Save in the working folder, as the chapter would, the shipped model that stands for it."""
    shipped = MODELS / RECIPES[SAVED[file]].file
    if file == TABLE_FILE:  # the chapter saves its table alone, np.save's file
        np.save(file, TablePolicy.load(shipped).q)
    else:
        shutil.copy(shipped, file)


@pytest.mark.parametrize("chapter", sorted({e.chapter for e in EXERCISES.values()}))
@pytest.mark.parametrize("seed", [0, 7])
def test_the_reference_solutions_pass_every_hidden_case_through_the_probe(chapter, seed,
                                                                          tmp_path, monkeypatch):
    # a challenge's file has no shipped model to stand for it: test_handed_in scores the files
    # such a reference makes, and the book's strict build the chapter's own
    exercises = tuple(e for e in exercises_of(chapter) if e.file is None or e.file in SAVED)
    monkeypatch.chdir(tmp_path)  # the notebook's folder, where it saved its networks
    for exercise in exercises:
        if exercise.file is not None:
            _hand_in(exercise.file)
    cases = hidden_cases(seed, exercises)
    answers = json.loads(_probe(probe_source(exercises, cases), _solutions(chapter)))
    for exercise in exercises:
        found = verdict(exercise, cases[exercise.name], answers[exercise.name])
        assert found.result == PASSED, found.message


def test_the_probe_uses_none_of_the_kernels_sbrlib(monkeypatch):
    from sbrlib.course.student.checks import answers as kernel_answers
    from sbrlib.course.student.checks import discounted_rewards

    exercises = exercises_of("01_discounted_rewards")
    cases = hidden_cases(1, exercises)
    monkeypatch.setattr(kernel_answers, "answer", lambda *a: {"value": "forged"})
    monkeypatch.setattr(discounted_rewards, "call_run_rewards", lambda *a: "forged")
    found = json.loads(_probe(probe_source(exercises, cases), {}))
    assert {a["raised"] for answers in found.values() for a in answers} == {"NotImplementedError"}


def test_calls_that_take_too_long_stop_at_the_exercises_time():
    slow = dataclasses.replace(EXERCISES["run_returns"], seconds=0.5)
    namespace = {}
    exec("def run_returns(rewards, gamma):\n"
         "    while len(rewards) > 5:\n"
         "        pass\n"
         "    return [0.0] * len(rewards)", namespace)
    cases = {"run_returns": [{"rewards": [1.0], "gamma": 0.5},
                             {"rewards": [1.0] * 9, "gamma": 0.5},
                             {"rewards": [1.0], "gamma": 0.5}]}
    found = json.loads(_probe(probe_source((slow,), cases), namespace))["run_returns"]
    assert found[0] == {"value": [0.0]}
    assert [a.get("raised") for a in found[1:]] == ["TimeoutError", "TimeoutError"]
