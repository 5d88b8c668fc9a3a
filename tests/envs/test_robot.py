"""The gymnasium face of the robot: registration, check_env, types, termination, seeding."""

import copy
import pickle

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sbrlib  # noqa: F401  (registers the env)
from sbrlib.core.episode import run_env_episode
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.robot import FeaturesObservation, SelfBalancingRobotEnv
from sbrlib.envs.robot_episode import run_episode
from sbrlib.envs.sensing import Features
from sbrlib.policies.pid import Pid
from sbrlib.registration import DISCRETE_ROBOT_ID as DISCRETE_ENV_ID
from sbrlib.registration import ROBOT_ID as ENV_ID


# Two advisories are by design: the homework's action range is [-70, 70], and an encoder counts
# without bound.
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space:UserWarning")
@pytest.mark.filterwarnings("ignore:.*Box observation space m.*infinity:UserWarning")
@pytest.mark.parametrize("env_id", [ENV_ID, DISCRETE_ENV_ID])
@pytest.mark.parametrize("observation", ["sensors", "features"])
@pytest.mark.parametrize("harder", [False, True])
def test_registered_env_passes_the_gymnasium_checker(env_id, observation, harder):
    env = gymnasium.make(env_id, harder=harder, observation=observation, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    assert env.spec.max_episode_steps == 800


def test_step_types_and_spaces():
    env = gymnasium.make(ENV_ID)
    observation, info = env.reset(seed=0)
    assert observation.dtype == np.float64 and observation.shape == (3,) and info == {}
    assert env.observation_space.contains(observation)
    observation, reward, terminated, truncated, _ = env.step(np.array([5.0], dtype=np.float32))
    assert type(terminated) is bool and type(truncated) is bool and type(reward) is float
    assert reward == 1.0 and not terminated and not truncated


def test_falling_terminates_with_zero_reward():
    env = gymnasium.make(ENV_ID)
    env.reset(seed=1)
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated):
        _, reward, terminated, truncated, _ = env.step(np.zeros(1, dtype=np.float32))
        steps += 1
    assert terminated and not truncated and reward == 0.0 and steps < 200


def test_the_unwrapped_env_has_no_step_limit_of_its_own():
    # gymnasium's TimeLimit ends the episodes (as for its CartPole): made directly, the env
    # runs past the homework robot's 800 steps while the expert keeps it up
    env, expert = SelfBalancingRobotEnv(), Pid()
    observation, _ = env.reset(seed=0)
    for _ in range(900):
        observation, _, terminated, truncated, info = env.step([expert(observation)])
        assert not (terminated or truncated) and info["is_success"]


def test_same_seed_same_episode_and_matches_the_shared_robot():
    def rollout(env, seed):
        rng = np.random.default_rng(0)
        observations = [env.reset(seed=seed)[0]]
        for _ in range(50):
            observation, _, terminated, truncated, _ = env.step(
                rng.uniform(-70, 70, size=1).astype(np.float32))
            observations.append(observation)
            if terminated or truncated:
                break
        return np.array(observations)

    env = gymnasium.make(ENV_ID, harder=True)
    first = rollout(env, 3)
    np.testing.assert_array_equal(first, rollout(env, 3))
    np.testing.assert_array_equal(first, rollout(gymnasium.make(ENV_ID, harder=True), 3))
    assert not np.array_equal(first, rollout(env, 4))


def test_nan_action_raises_and_render_gives_a_frame():
    env = gymnasium.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    before = env.unwrapped.robot.observation()
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan], dtype=np.float32))
    np.testing.assert_array_equal(before, env.unwrapped.robot.observation())
    frame = env.render()
    assert frame.shape == (200, 400, 3) and frame.dtype == np.uint8
    with pytest.raises(ValueError, match="render_mode"):
        SelfBalancingRobotEnv(render_mode="human")


def test_discrete_actions_are_the_motor_commands():
    # the same seeded episode driven by index k and by the command MOTOR_COMMANDS[k]
    discrete, continuous = gymnasium.make(DISCRETE_ENV_ID), gymnasium.make(ENV_ID)
    assert discrete.action_space.n == len(MOTOR_COMMANDS) == 23
    discrete.reset(seed=5)
    continuous.reset(seed=5)
    for k in (12, 15, 8, 22, 0):
        a = discrete.step(k)
        b = continuous.step(np.array([MOTOR_COMMANDS[k]]))  # float64: no rounding
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]


@pytest.mark.parametrize("bad", [23, -1, 2.0, "3", True, np.array([1, 2])])
def test_discrete_env_refuses_other_actions_and_changes_nothing(bad):
    env = gymnasium.make(DISCRETE_ENV_ID)
    env.reset(seed=0)
    before = env.unwrapped.robot.observation()
    with pytest.raises(ValueError, match=r"integer in \[0, 22\] \(an index into MOTOR_COMMANDS\)"):
        env.step(bad)
    np.testing.assert_array_equal(before, env.unwrapped.robot.observation())


def test_features_observation_is_what_the_network_policies_see():
    # the env's features of a seeded PID episode equal Features applied to run_episode's sensors
    episode = run_episode(Pid(), harder=True, seed=2)
    env = gymnasium.make(ENV_ID, harder=True, observation="features")
    features = Features()
    observation, _ = env.reset(seed=2)
    expert = Pid()
    for sensors in episode.observations[:50]:
        np.testing.assert_array_equal(observation, features(sensors))
        observation, *_ = env.step(np.array([expert(sensors)]))
    env.reset(seed=2)  # a reset forgets the integral and the rate
    np.testing.assert_array_equal(env.reset(seed=2)[0], Features()(episode.observations[0]))


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"harder": "no"}, "harder must be True or False"),
    ({"harder": 1}, "harder must be True or False"),
    ({"observation": "pixels"}, "observation must be one of"),
])
def test_bad_kwargs_are_refused(kwargs, message):
    for env_id in (ENV_ID, DISCRETE_ENV_ID):
        with pytest.raises(ValueError, match=message):
            gymnasium.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id", [ENV_ID, DISCRETE_ENV_ID])
def test_both_envs_keep_their_defaults(env_id):
    env = gymnasium.make(env_id)
    assert env.unwrapped.observation == "sensors" and env.unwrapped.harder is False
    assert env.observation_space.shape == (3,)
    assert gymnasium.make(env_id, observation="features").observation_space.shape == (4,)


def test_discrete_actions_may_be_numpy_integers_or_one_element_arrays():
    discrete, continuous = gymnasium.make(DISCRETE_ENV_ID), gymnasium.make(ENV_ID)
    discrete.reset(seed=6)
    continuous.reset(seed=6)
    for action in (np.int64(7), np.array([19]), np.uint8(11), np.array(3)):
        a = discrete.step(action)
        b = continuous.step(np.array([MOTOR_COMMANDS[int(np.asarray(action).reshape(-1)[0])]]))
        np.testing.assert_array_equal(a[0], b[0])
    assert discrete.unwrapped.robot.last_action == MOTOR_COMMANDS[3]


@pytest.mark.parametrize("bad", [1.5, None, np.array([1.0]), np.array([[2]])])
def test_discrete_env_refuses_these_too(bad):
    env = gymnasium.make(DISCRETE_ENV_ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"integer in \[0, 22\] \(an index into MOTOR_COMMANDS\)"):
        env.step(bad)


def test_features_observation_is_worked_out_from_the_sensors():
    """error = (left - right) / 3 cm, integral = sum(error_cm * 0.02) / 0.5, rate = the error's
    change over 20 ms / 30 cm/s (0 at reset), encoder / 1000 deg."""
    sensors = gymnasium.make(DISCRETE_ENV_ID)
    features = gymnasium.make(DISCRETE_ENV_ID, observation="features")
    raw, got = [sensors.reset(seed=2)[0]], [features.reset(seed=2)[0]]
    for index in [14, 14, 8, 11]:
        raw.append(sensors.step(index)[0])
        got.append(features.step(index)[0])
    raw, got = np.array(raw, dtype=float), np.array(got)
    error = raw[:, 0] - raw[:, 1]
    want = np.stack([error / 3.0, np.cumsum(error * 0.02) / 0.5,
                     np.concatenate([[0.0], np.diff(error) / 0.02]) / 30.0, raw[:, 2] / 1000],
                    axis=1)
    np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-6)
    assert got.dtype == np.float32
    np.testing.assert_array_equal(features.reset(seed=2)[0], got[0])  # reset clears the memory


def test_discrete_env_is_seeded_like_the_robot():
    env = gymnasium.make(DISCRETE_ENV_ID, harder=True, observation="features")

    def rollout(seed):
        observations, done, i = [env.reset(seed=seed)[0]], False, 0
        while not done:
            observation, _, terminated, truncated, _ = env.step(10 + i % 3)
            observations.append(observation)
            done, i = terminated or truncated, i + 1
        return np.array(observations)

    first = rollout(9)
    np.testing.assert_array_equal(first, rollout(9))
    assert not np.array_equal(first[:2], rollout(10)[:2])


@pytest.mark.filterwarnings("ignore:.*not in the possible render_modes:UserWarning")
@pytest.mark.parametrize("env_id", [ENV_ID, DISCRETE_ENV_ID])
def test_a_bad_render_mode_is_refused_through_make(env_id):
    with pytest.raises(ValueError, match=r"render_mode must be one of \(None, 'rgb_array'\)"):
        gymnasium.make(env_id, render_mode="video")


def test_info_says_success_at_the_end_of_a_balanced_episode_only():
    from sbrlib.policies.pid import Pid

    env = gymnasium.make("sbrlib/SelfBalancingRobot-v0")
    for policy, balances in ((Pid(), True), (lambda observation: 0.0, False)):
        observation, _ = env.reset(seed=4)
        infos, terminated, truncated = [], False, False
        while not (terminated or truncated):
            observation, _, terminated, truncated, info = env.step(policy(observation))
            infos.append(info["is_success"])
        # True while the robot is up, so at the end exactly when it balanced
        assert infos == [True] * (len(infos) - 1) + [balances]
        assert truncated is balances and terminated is not balances


def test_a_reset_may_fix_the_tilt_and_refuses_anything_else_changing_nothing():
    env = gymnasium.make(ENV_ID)
    env.reset(seed=0, options={"tilt": 0.1})
    assert env.unwrapped.robot.tilt == pytest.approx(0.1, abs=1e-12)
    env.step(np.array([0.0], np.float32))
    twin = copy.deepcopy(env)
    for seed, options, message in ((-1, None, "seed must be an integer >= 0"),
                                   ("1", None, "seed must be an integer >= 0"),
                                   (None, {"tilted": 0.1}, r"unknown reset options \['tilted'\]"),
                                   (None, {"tilt": 1.0}, r"tilt \(radians\) must be a finite"),
                                   (None, [("tilt", 0.1)], "options must be a dict or None")):
        with pytest.raises(ValueError, match=message):
            env.reset(seed=seed, options=options)
    for _ in range(5):  # the episode goes on as in the untouched copy
        ours, theirs = (e.step(np.array([5.0], np.float32)) for e in (env, twin))
        assert np.array_equal(ours[0], theirs[0])


@pytest.mark.parametrize("limit", [None, 1000, 30])
def test_the_time_limit_is_gymnasiums_registered_800_or_the_one_asked_for(limit):
    env = gymnasium.make(ENV_ID, **({} if limit is None else {"max_episode_steps": limit}))
    expert = Pid()
    episode = run_env_episode(expert, env, seed=0)
    assert episode.steps == (limit or 800) and not episode.terminated and episode.success


def test_render_before_reset_says_so():
    with pytest.raises(RuntimeError, match=r"call reset\(\) before render\(\)"):
        SelfBalancingRobotEnv(render_mode="rgb_array").render()


@pytest.mark.parametrize("env_id", [ENV_ID, DISCRETE_ENV_ID])
@pytest.mark.parametrize("copy_of", [copy.deepcopy, lambda e: pickle.loads(pickle.dumps(e))])
def test_an_env_copies_mid_episode_and_steps_on_exactly_as_the_original(env_id, copy_of):
    # 300 steps of the expert first (the robot up, so the copy replays a long episode), then
    # random actions until it falls and beyond
    env, expert = gymnasium.make(env_id, harder=True), Pid()
    observation, _ = env.reset(seed=5)
    for _ in range(300):
        command = expert(observation)
        action = ([command] if env_id == ENV_ID else
                  int(np.abs(MOTOR_COMMANDS - command).argmin()))
        observation, _, terminated, _, _ = env.step(action)
        assert not terminated
    twin = copy_of(env)
    env.action_space.seed(0)
    for action in [env.action_space.sample() for _ in range(200)]:
        ours, theirs = env.step(action), twin.step(action)
        assert np.array_equal(ours[0], theirs[0]) and ours[1:4] == theirs[1:4]
        if ours[2] or ours[3]:
            assert np.array_equal(env.reset()[0], twin.reset()[0])  # the generator came too


def test_the_features_wrapper_sees_what_the_features_observation_sees(assert_same_steps):
    direct = gymnasium.make(DISCRETE_ENV_ID, harder=True, observation="features")
    wrapped = FeaturesObservation(gymnasium.make(DISCRETE_ENV_ID, harder=True))
    assert wrapped.observation_space == direct.observation_space
    assert_same_steps(direct, wrapped, actions=23)
    with pytest.raises(ValueError, match="wraps a robot env of the 'sensors' observation"):
        FeaturesObservation(direct)
