"""The gymnasium face of the ball chase: check_env, spaces, rewards by hand, shaping, catches,
truncation, the relative view, seeding, bad input."""

import copy
import math
import pickle

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from sbrlib.envs.omni import BallChaseEnv, RelativeObservation, relative_view
from sbrlib.registration import BALL_CHASE_ID as ENV_ID
from sbrlib.worlds.omni import ACTIONS

FORWARD, BACK, STILL, SPIN = 11, 15, 13, 26
SPEED = 2 / math.sqrt(3)  # m/s, FORWARD and BACK


def make(**kwargs):
    return gymnasium.make(ENV_ID, **kwargs)


def start(env, pose=(0.0, 0.0, 0.0), ball=(1.5, 0.0), velocity=None):
    options = {"robot_pose": pose, "ball_position": ball}
    if velocity is not None:
        options["ball_velocity"] = velocity
    return env.reset(seed=0, options=options)


@pytest.mark.parametrize("kwargs", [{}, {"moving_ball": True}, {"observation": "relative"},
                                    {"observation": "position"},
                                    {"moving_ball": True, "shaping": True,
                                     "observation": "relative"}, {"shaping": True}])
def test_registered_env_passes_the_gymnasium_checker(kwargs):
    env = make(render_mode="rgb_array", **kwargs)
    check_env(env.unwrapped, skip_render_check=False)
    assert env.spec.max_episode_steps == 1000


def test_spaces_and_types():
    env = make()
    assert env.action_space == gymnasium.spaces.Discrete(27)
    assert env.observation_space.shape == (7,) and env.observation_space.dtype == np.float32
    np.testing.assert_allclose(env.observation_space.high, [2, 2, math.pi, 2, 2, 0.7, 0.7],
                               rtol=1e-6)
    observation, info = env.reset(seed=0)
    assert env.observation_space.contains(observation) and info == {}
    observation, reward, terminated, truncated, info = env.step(STILL)
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert reward == -0.01 and info == {"is_success": False}
    relative = make(observation="relative")
    assert relative.observation_space.shape == (4,)
    np.testing.assert_allclose(relative.observation_space.high, [4 * math.sqrt(2)] * 2 + [0.7] * 2,
                               rtol=1e-6)


def test_actions_are_the_reports_wheel_speeds():
    env = make()
    start(env, pose=(-1.0, 0.0, 0.0), ball=(1.5, 1.5))
    observation, *_ = env.step(FORWARD)
    assert observation[0] == pytest.approx(-1.0 + 0.1 * SPEED, abs=1e-6)
    assert ACTIONS[FORWARD] == (0.0, -0.5, 0.5) and ACTIONS[BACK] == (0.0, 0.5, -0.5)


def test_catch_pays_10_terminates_and_sets_info_caught_once():
    # 0.5 m ahead, caught at 0.2 m: on the third step (test_omni works out why)
    env = make()
    start(env, ball=(0.5, 0.0))
    results = [env.step(FORWARD) for _ in range(3)]
    assert [r[1] for r in results] == [-0.01, -0.01, 10.0]
    assert [r[2] for r in results] == [False, False, True]
    assert [r[4]["is_success"] for r in results] == [False, False, True]
    assert not any(r[3] for r in results)


def test_standing_still_is_cut_off_after_1000_steps_with_return_minus_10():
    env = make()
    start(env)
    rewards, truncated, steps = [], False, 0
    while not truncated:
        _, reward, terminated, truncated, _ = env.step(STILL)
        assert not terminated
        rewards.append(reward)
        steps += 1
    assert steps == 1000 and math.fsum(rewards) == pytest.approx(-10.0, abs=1e-9)
    # gymnasium's TimeLimit stops it: the env itself runs on, as gymnasium's CartPole does
    unwrapped = BallChaseEnv()
    start(unwrapped)
    assert not any(unwrapped.step(STILL)[3] for _ in range(1100))


def test_report_shaping_for_a_fixed_ball_by_hand():
    # chain: catch 10; else -0.01 if the action changed (not on step 1); else +0.1 if closer;
    # else -0.01
    env = make(shaping=True)
    start(env, ball=(1.5, 0.0))
    rewards = [env.step(a)[1] for a in (FORWARD, FORWARD, BACK, BACK, STILL, STILL, FORWARD,
                                        FORWARD)]
    assert rewards == [0.1, 0.1, -0.01, -0.01, -0.01, -0.01, -0.01, 0.1]


def test_report_shaping_for_a_moving_ball_by_hand():
    # the ball rolls away along +x, so the line to it stays +x: the speed towards it is the
    # robot's x speed, 1.1547 m/s driving forward, 0 standing still; +0.1 when it rises
    env = make(moving_ball=True, shaping=True)
    start(env, ball=(1.0, 0.0), velocity=(0.5, 0.0))
    rewards = [env.step(a)[1] for a in (FORWARD, FORWARD, STILL, STILL, FORWARD)]
    assert rewards == [0.1, -0.01, -0.01, -0.01, 0.1]


def test_without_shaping_every_step_costs_0_01():
    env = make(moving_ball=True)
    start(env, ball=(1.0, 0.0), velocity=(0.5, 0.0))
    assert [env.step(a)[1] for a in (FORWARD, BACK, STILL, SPIN)] == [-0.01] * 4


def test_relative_observation_by_hand():
    # robot facing +y; the ball 1 m to its right (+x in the world), rolling along +y (ahead)
    env = make(observation="relative", moving_ball=True)
    observation, _ = start(env, pose=(0.0, 0.0, math.pi / 2), ball=(1.0, 0.0), velocity=(0.0, 0.5))
    np.testing.assert_allclose(observation, [0.0, -1.0, 0.5, 0.0], atol=1e-6)
    absolute, _ = start(make(moving_ball=True), pose=(0.0, 0.0, math.pi / 2), ball=(1.0, 0.0),
                        velocity=(0.0, 0.5))
    np.testing.assert_allclose(relative_view(absolute), observation, atol=1e-6)


def test_same_seed_same_episode():
    def rollout(env, seed):
        rng = np.random.default_rng(0)
        observations = [env.reset(seed=seed)[0]]
        for _ in range(100):
            observation, _, terminated, truncated, _ = env.step(int(rng.integers(27)))
            observations.append(observation)
            if terminated or truncated:
                break
        return np.array(observations)

    env = make(moving_ball=True)
    first = rollout(env, 3)
    np.testing.assert_array_equal(first, rollout(env, 3))
    np.testing.assert_array_equal(first, rollout(make(moving_ball=True), 3))
    assert not np.array_equal(first, rollout(env, 4))


@pytest.mark.parametrize("action", [27, -1, 3.0, "3", None, np.array([1.0]), np.array([1, 2]),
                                    True])
def test_invalid_actions_raise_and_change_nothing(action):
    env = make()
    start(env)
    arena = env.unwrapped.arena
    before, steps = arena.observation(), arena.steps
    with pytest.raises(ValueError, match=r"integer in \[0, 26\]"):
        env.step(action)
    np.testing.assert_array_equal(arena.observation(), before)
    assert arena.steps == steps


def test_numpy_integers_and_one_element_arrays_are_actions():
    plain, numpy = make(), make()
    start(plain)
    start(numpy)
    for action in (np.int64(FORWARD), np.array(FORWARD), np.array([FORWARD])):
        np.testing.assert_array_equal(numpy.step(action)[0], plain.step(FORWARD)[0])


@pytest.mark.parametrize("kwargs, message", [
    ({"moving_ball": "yes"}, "moving_ball must be True or False"),
    ({"moving_ball": 1}, "moving_ball must be True or False"),
    ({"shaping": "no"}, "shaping must be True or False"),
    ({"observation": "egocentric"}, "observation must be one of"),
])
def test_bad_keyword_arguments_raise(kwargs, message):
    with pytest.raises(ValueError, match=message):
        make(**kwargs)


def test_only_rgb_array_rendering():
    # (gymnasium.make would wrap "human" in its pygame HumanRendering before the env sees it)
    with pytest.raises(ValueError, match=r"render_mode must be one of \(None, 'rgb_array'\)"):
        BallChaseEnv(render_mode="human")


def test_unknown_reset_option_raises():
    with pytest.raises(ValueError, match="unknown reset options"):
        make().reset(seed=0, options={"ball": (0, 0)})


def test_render_gives_a_top_view_frame():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (308, 308, 3) and frame.dtype == np.uint8
    plain = make()
    plain.reset(seed=0)
    assert plain.render() is None


def test_the_position_observation_is_the_robots_x_y_only():
    env, full = make(observation="position"), make()
    assert env.observation_space.shape == (2,)
    observation, _ = env.reset(seed=3)
    np.testing.assert_array_equal(observation, full.reset(seed=3)[0][:2])


def test_report_figures_of_two_hand_made_episodes():
    from sbrlib.core.episode import Evaluation
    from sbrlib.envs.omni import REPORT_TESTS, report_figures

    # a catch with rewards 1 and 2, a miss with -1: totals 3 and -1, mean 1, population std 2;
    # one catch; 1.5 steps on average
    scores = Evaluation(seeds=np.array([0, 1]), total_rewards=np.array([3.0, -1.0]),
                        lengths=np.array([2, 1]), successes=np.array([True, False]))
    assert report_figures(scores) == {"mean": 1.0, "std": 2.0, "max": 3.0, "worst": -1.0,
                                      "caught of 50": 1, "mean steps": 1.5}
    assert REPORT_TESTS["Q1"].keys() == report_figures(scores).keys()


def test_a_fixed_ball_takes_no_velocity_and_a_refused_reset_changes_nothing():
    env = make()
    env.reset(seed=1)
    env.step(FORWARD)
    twin = copy.deepcopy(env)
    for options, message in (({"ball_velocity": (0.3, 0.0)}, "a fixed ball does not move"),
                             ({"ball_speed": 0.3}, r"unknown reset options \['ball_speed'\]"),
                             ({"robot_pose": (9.0, 0.0, 0.0)}, "inside the walls")):
        with pytest.raises(ValueError, match=message):
            env.reset(seed=2, options=options)
    for _ in range(5):
        assert np.array_equal(env.step(FORWARD)[0], twin.step(FORWARD)[0])


@pytest.mark.parametrize("limit", [None, 1200])
def test_the_time_limit_is_gymnasiums_registered_1000_or_the_one_asked_for(limit):
    env = make(**({} if limit is None else {"max_episode_steps": limit}))
    env.reset(seed=0)
    steps, truncated, info = 0, False, {}
    while not truncated:
        _, _, terminated, truncated, info = env.step(STILL)  # a still robot never catches
        steps += 1
        assert not terminated
    assert steps == (limit or 1000) and info["is_success"] is False


def test_render_and_step_before_reset_say_so():
    with pytest.raises(RuntimeError, match=r"call reset\(\) before render\(\)"):
        BallChaseEnv(render_mode="rgb_array").render()
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        BallChaseEnv().step(STILL)


@pytest.mark.parametrize("copy_of", [copy.deepcopy, lambda e: pickle.loads(pickle.dumps(e))])
def test_the_env_copies_mid_episode_and_steps_on_exactly_as_the_original(copy_of):
    env = make(moving_ball=True, shaping=True)
    env.reset(seed=3)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(300)]
    for action in actions[:40]:
        env.step(action)
    twin = copy_of(env)
    for action in actions[40:]:
        ours, theirs = env.step(action), twin.step(action)
        assert np.array_equal(ours[0], theirs[0]) and ours[1:4] == theirs[1:4]
        if ours[2] or ours[3]:
            assert np.array_equal(env.reset()[0], twin.reset()[0])


def test_the_relative_wrapper_sees_what_the_relative_observation_sees(assert_same_steps):
    direct = make(moving_ball=True, observation="relative")
    wrapped = RelativeObservation(make(moving_ball=True))
    assert wrapped.observation_space == direct.observation_space
    assert_same_steps(direct, wrapped, actions=27)
    with pytest.raises(ValueError, match="wraps a ball chase of the 'absolute' observation"):
        RelativeObservation(direct)
