"""The robot's recorded episode: falls, frames, success, seeds shared with the homework's robot
and the env, and how steadily a policy balances."""

import gymnasium
import numpy as np
import pytest

import sbrlib  # noqa: F401  (registers the env)
from sbrlib.envs.homework import HomeworkRobot
from sbrlib.envs.robot_episode import run_episode, steadiness
from sbrlib.policies.pid import Pid
from sbrlib.worlds.robot import Robot


def still(observation):
    return 0.0


def test_run_episode_records_a_fall():
    episode = run_episode(still, seed=2, render=True)
    assert not episode.balanced and episode.steps < 200
    assert episode.observations.shape == (episode.steps + 1, 3)
    assert episode.tilts.shape == episode.positions.shape == episode.times.shape
    assert abs(episode.tilts[-1]) > 30.0 and np.all(episode.actions == 0.0)
    assert len(episode.frames) == 1 + (episode.steps + 1) // 2
    assert episode.terminated and episode.rewards.tolist() == [1.0] * (episode.steps - 1) + [0.0]


def test_a_seed_is_one_episode_for_the_recorder_the_homework_robot_and_the_gym_env():
    # the harder robot, whose noise and payload come from the seed too, driven by the imitation
    # network (its features remember the readings): every reading equal, to the bit
    from sbrlib.core.episode import run_env_episode
    from sbrlib.course.student.models import load_policy

    policy = load_policy("imitation")
    recorded = run_episode(policy, harder=True, seed=11)
    env = gymnasium.make("sbrlib/SelfBalancingRobot-v0", harder=True)
    played = run_env_episode(policy, env, seed=11)
    np.testing.assert_array_equal(played.observations, recorded.observations)
    assert played.terminated == recorded.terminated and recorded.steps > 10
    homework = HomeworkRobot(harder=True)
    policy.reset()
    observations = [homework.reset(seed=11)]
    done = False
    while not done:
        observation, done, _ = homework.step(policy(observations[-1]))
        observations.append(observation)
    np.testing.assert_array_equal(np.array(observations), recorded.observations)


def test_a_recorded_episode_succeeds_when_the_robot_balances():
    full = run_episode(Pid(), seed=1)
    assert full.balanced and full.success and full.steps == 800
    assert not run_episode(still, seed=1).success


def test_a_policy_that_answers_a_bool_is_refused():
    with pytest.raises(ValueError, match="action must be a number"):
        run_episode(lambda observation: True)


def _steadiness_by_hand(policy, seed, harder):
    """The episode's mean absolute tilt in degrees, whether it balanced, and the mean absolute
    change of the policy's command from step to step, stepping the world itself."""
    robot = Robot(harder)
    observation, tilts = robot.reset(np.random.default_rng(seed)), [abs(robot.tilt)]
    policy.reset()
    changes, last = [], None
    while not robot.done:
        command = float(policy(observation))
        if last is not None:
            changes.append(abs(command - last))
        last = command
        observation, _ = robot.step(command)
        tilts.append(abs(robot.tilt))
    return np.degrees(np.mean(tilts)), not robot.fallen, np.mean(changes)


@pytest.mark.parametrize("harder", [False, True])
def test_steadiness_counts_the_balanced_episodes_and_averages_their_tilt(harder):
    by_hand = [_steadiness_by_hand(Pid(), seed, harder) for seed in (3, 4, 5)]
    found = steadiness(Pid(), [3, 4, 5], harder=harder)
    assert (found.balanced, found.episodes) == (sum(up for _, up, _ in by_hand), 3) == (3, 3)
    assert found.mean_abs_tilt == pytest.approx(np.mean([t for t, _, _ in by_hand]), rel=1e-12)
    assert found.mean_command_change == pytest.approx(np.mean([c for _, _, c in by_hand]),
                                                      rel=1e-12)


def test_steadiness_of_a_fall_counts_its_steps_up_to_the_fall():
    found = steadiness(still, [2])
    episode = run_episode(still, seed=2)
    assert found.balanced == 0
    assert found.mean_abs_tilt == pytest.approx(np.abs(episode.tilts).mean())
    assert found.mean_abs_tilt > 10.0  # it fell past 30 degrees


@pytest.mark.parametrize("seeds", [[], [-1], [1.5], [True]])
def test_steadiness_refuses_seeds_that_are_not_episodes(seeds):
    with pytest.raises(ValueError, match="seed"):
        steadiness(Pid(), seeds)
