"""Finding a class's submissions, and telling what each file holds."""

from __future__ import annotations

import nbformat

from sbrlib.course.instructor.grading.submissions import (
    chapter_of,
    course_chapters,
    find_submissions,
    read_notebook,
)

from .made import CHAPTER, small, student


def test_files_named_by_student_and_folders_per_student(tmp_path):
    chapters = course_chapters()
    for name in ("ann/01_discounted_rewards.ipynb", "ann/03_pid_expert (updated).ipynb",
                 "ann/03_pid_expert.ipynb", "ann/2024_04_Imitation_Learning (1).ipynb",
                 "ben_02_reward_design.ipynb", "cho-02_reward_design copy.ipynb",
                 "notes.ipynb", "ann/imitation_agent.gif", "__MACOSX/._01_discounted_rewards.ipynb",
                 "ann/.ipynb_checkpoints/01_discounted_rewards-checkpoint.ipynb"):
        (tmp_path / name).parent.mkdir(exist_ok=True)
        (tmp_path / name).write_text("")
    found = find_submissions(tmp_path, chapters)
    assert {key: [p.name for p in paths] for key, paths in found.by_chapter.items()} == {
        ("ann", "01_discounted_rewards"): ["01_discounted_rewards.ipynb"],
        # the student's own first, an update after it (not graded)
        ("ann", "03_pid_expert"): ["03_pid_expert.ipynb", "03_pid_expert (updated).ipynb"],
        ("ann", "04_imitation_learning"): ["2024_04_Imitation_Learning (1).ipynb"],
        ("ben", "02_reward_design"): ["ben_02_reward_design.ipynb"],
        ("cho", "02_reward_design"): ["cho-02_reward_design copy.ipynb"],
    }
    assert [(student, path.name) for student, path in found.unnamed] == [
        ("notes", "notes.ipynb")]


def test_the_chapters_exercises_are_their_declarations():
    chapters = course_chapters()
    assert list(chapters) == ["01_discounted_rewards", "02_reward_design", "03_pid_expert",
                              "04_imitation_learning", "05_policy_improvement", "06_q_learning",
                              "07_deep_rl_cartpole"]
    assert chapters[CHAPTER].exercises == ("run_rewards", "run_returns")  # the challenge apart
    assert chapters[CHAPTER].challenge == "state_values"
    assert [chapter.challenge for chapter in chapters.values()] == [
        "state_values", "fireproof_rewards", "gentle_gains", "small_imitation_net",
        "fewer_episodes_config", "moving_table", "fewer_steps_config"]  # one a chapter
    assert chapters["04_imitation_learning"].exercises == (
        "StudentNet", "nearest_action", "collect_expert_data", "train_network", "dagger_round",
        "imitation_net")
    assert chapters["04_imitation_learning"].questions == 4


def test_a_notebook_is_known_by_its_recorded_chapter_or_its_title(tmp_path):
    chapters = course_chapters()
    assert chapter_of(small("x = 1"), chapters) == CHAPTER
    untitled = student()
    untitled.metadata.pop("sbrlib")
    assert chapter_of(untitled, chapters) == CHAPTER  # by its title
    untitled.cells = untitled.cells[1:]
    assert chapter_of(untitled, chapters) is None
    for text, why in (("", "not a notebook: empty file"),
                      ('{"cells": [', "not a notebook: broken JSON"),
                      ('{"cells": 3}', "not a notebook: ")):
        (tmp_path / "x.ipynb").write_text(text)
        assert read_notebook(tmp_path / "x.ipynb")[1].startswith(why)
    nbformat.write(small("x = 1"), tmp_path / "x.ipynb")
    assert read_notebook(tmp_path / "x.ipynb")[1] == ""
