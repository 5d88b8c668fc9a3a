"""The homework's CartPole: its API, rendering into frames, and flags that must be real bools."""

import sys

import numpy as np
import pytest

import sbrlib
from sbrlib.envs.homework import CartPole


def test_an_uncontrolled_episode_through_the_homework_api():
    sbr = CartPole(seed=1)
    sbr.reset()
    rewards, done = [], False
    while not done:
        _, done, reward = sbr.step(0.0)
        rewards.append(reward)
    assert rewards[-1] == 0.0 and all(r == 1.0 for r in rewards[:-1]) and len(rewards) < 200
    with pytest.raises(RuntimeError, match=r"reset\(\)"):
        sbr.step(0.0)


def test_cartpole_records_every_second_frame_when_rendering():
    sbr = CartPole(rendering=True, seed=0)
    sbr.reset()
    for _ in range(6):
        sbr.step(0.0)
    assert len(sbr.frames) == 4  # the start, then steps 2, 4 and 6
    assert sbr.frames[0].shape == (200, 400, 3) and sbr.frames[0].dtype == np.uint8
    sbr.rendering = False
    sbr.reset()
    assert sbr.frames == []


def test_cartpole_harder_takes_effect_at_reset():
    sbr = CartPole(seed=0)
    sbr.harder = True
    sbr.reset()
    assert sbr.robot.harder
    np.testing.assert_array_equal(CartPole(seed=9).reset(), CartPole().reset(seed=9))


def test_flags_and_actions_must_be_what_they_say():
    sbr = CartPole(seed=0)
    sbr.harder = "no"  # truthy: it would build the harder robot
    with pytest.raises(ValueError, match="harder must be True or False, got 'no'"):
        sbr.reset()
    sbr.harder = False
    sbr.reset()
    with pytest.raises(ValueError, match="action must be a number"):
        sbr.step(True)
    with pytest.raises(ValueError, match="rendering must be True or False"):
        CartPole(rendering=1)


def test_cartpole_is_the_homeworks_name_for_the_homework_robot():
    from sbrlib.envs.homework import HomeworkRobot

    assert CartPole is HomeworkRobot and sbrlib.CartPole is sbrlib.HomeworkRobot


def test_bad_seeds_are_refused_in_the_courses_words():
    for bad in (-1, "1", 1.5):
        with pytest.raises(ValueError, match="seed must be an integer >= 0"):
            CartPole(seed=bad)
        with pytest.raises(ValueError, match="seed must be an integer >= 0"):
            CartPole().reset(seed=bad)


def test_rendering_without_ipython_keeps_the_frames_and_the_last_step(monkeypatch):
    monkeypatch.setitem(sys.modules, "IPython", None)  # import IPython now raises ImportError
    sbr = CartPole(seed=1, rendering=True)
    sbr.reset()
    done = False
    while not done:
        _, done, reward = sbr.step(0.0)
    assert reward == 0.0 and len(sbr.frames) > 1  # the last step returned, frames kept


def test_the_gif_shown_at_the_end_says_how_the_episode_ended(monkeypatch):
    from sbrlib.envs import homework
    from sbrlib.policies.pid import Pid

    shown = []
    monkeypatch.setattr(homework, "_display_inline", lambda frames, alt: shown.append(alt))
    sbr = CartPole(seed=1, rendering=True)
    sbr.reset()
    done = False
    while not done:  # no motor: the robot falls
        _, done, _ = sbr.step(0.0)
    assert shown == [f"An animation of the robot falling over after {sbr.robot.steps} steps."]
    sbr.harder, expert = True, Pid()
    observation, done = sbr.reset(), False
    while not done:  # the expert keeps it up until the episode's 800 steps
        observation, done, _ = sbr.step(expert(observation))
    assert shown[1] == "An animation of the harder robot balancing for all 800 steps."
