"""Property-based tests of the public entry points' boundaries (hypothesis).

Every entry point is fed generated input, good and bad: actions, observations, reset seeds and
options, constructor arguments, hyperparameters, checkpoint and table files. Only the documented
errors may escape (``ValueError`` or ``TypeError``), and after any refused call the object
behaves exactly like an untouched twin: its next steps, choices or weights are the twin's.

The examples per test come from the hypothesis profile (``tests/conftest.py``): ``ci`` for the
unit suite, ``long`` for ``benchmarks/bad_input.py``, which prints how many inputs each test took.
"""

from __future__ import annotations

import copy
import dataclasses
import io
import json
import math
import os
import tempfile
from pathlib import Path

import gymnasium
import numpy as np
import pytest
import torch
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import sbrlib
from sbrlib.course.instructor.grading import grade as grading
from sbrlib.course.student import checks
from sbrlib.course.student.checks import STRICT_VARIABLE
from sbrlib.envs.omni import BallChaseEnv
from sbrlib.envs.robot import SelfBalancingRobotDiscreteEnv, SelfBalancingRobotEnv
from sbrlib.learners import dqn, imitation, qlearning, reinforce
from sbrlib.policies.networks import Net, QNet
from sbrlib.policies.tables import TablePolicy

MODELS = Path(sbrlib.__file__).parent / "models"
REFUSED = (ValueError, TypeError)

# --- what a careless caller passes -----------------------------------------------------------
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(), st.integers(-3, 30),
    st.integers(2**1024, 2**1100).map(lambda n: n * (-1) ** (n % 2)),  # beyond any float
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-100, 100),
    st.text(max_size=4), st.sampled_from(["0.01", "yes", "no", "features", "rgb_array"]),
    st.binary(max_size=4), st.complex_numbers(max_magnitude=10))
arrays = hnp.arrays(dtype=st.sampled_from([np.float32, np.float64, np.int64, np.uint8, np.bool_]),
                    shape=hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=4))
anything = st.one_of(scalars, arrays, st.lists(scalars, max_size=4),
                     st.tuples(scalars, scalars, scalars),
                     st.dictionaries(st.text(max_size=3), scalars, max_size=2))


def _same_steps(env, twin, actions) -> None:
    """``env`` and ``twin`` give equal results for ``actions`` (resetting both when one ends)."""
    for action in actions:
        ours, theirs = env.step(action), twin.step(action)
        assert np.array_equal(ours[0], theirs[0]) and ours[1:4] == theirs[1:4]
        if ours[2] or ours[3]:
            assert np.array_equal(env.reset()[0], twin.reset()[0])


def _twins(make, seed: int, warm_up):
    env, twin = make(), make()
    env.reset(seed=seed)
    twin.reset(seed=seed)
    _same_steps(env, twin, warm_up)
    return env, twin


ENVS = {
    "robot": (lambda: gymnasium.make("sbrlib/SelfBalancingRobot-v0", harder=True),
              [np.array([3.0], np.float32)] * 3),
    "robot-discrete": (lambda: gymnasium.make("sbrlib/SelfBalancingRobotDiscrete-v0",
                                              observation="features"), [11, 12, 10]),
    "ballchase": (lambda: gymnasium.make("sbrlib/BallChase-v0", moving_ball=True,
                                         shaping=True), [11, 5, 13]),
}


# --- envs -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ENVS)
@given(action=st.one_of(anything, st.integers(-5, 30), st.floats(-1e6, 1e6),
                        hnp.arrays(np.float32, (1,)), hnp.arrays(np.int64, (1,))),
       seed=st.integers(0, 3))
def test_an_env_refuses_a_bad_action_and_steps_on_as_before(name, action, seed):
    make, valid = ENVS[name]
    env, twin = _twins(make, seed, valid)
    try:
        result = env.step(action)
    except REFUSED:
        _same_steps(env, twin, valid)  # the refused action changed nothing
        return
    twin_result = twin.step(action)  # accepted: the twin takes it too, and they agree
    assert np.array_equal(result[0], twin_result[0]) and result[1:4] == twin_result[1:4]
    assert np.isfinite(result[0]).all() and math.isfinite(result[1])


@pytest.mark.parametrize("name", ENVS)
@given(seed=st.one_of(anything, st.integers(-3, 3), st.integers(0, 3).map(np.int64)),
       options=st.one_of(anything, st.dictionaries(
           st.sampled_from(["tilt", "robot_pose", "ball_position", "ball_velocity", "other"]),
           st.one_of(anything, st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
                     st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-4, 4))),
           max_size=3)))
def test_an_env_refuses_a_bad_reset_and_its_episode_goes_on(name, seed, options):
    make, valid = ENVS[name]
    env, twin = _twins(make, 7, valid)
    try:
        observation, _ = env.reset(seed=seed, options=options)
    except REFUSED:
        _same_steps(env, twin, valid)  # the episode it was in goes on unchanged ...
        assert np.array_equal(env.reset()[0], twin.reset()[0])  # ... and its generator too
        return
    assert env.observation_space.contains(observation) or name == "robot"  # (features unbounded)
    twin.reset(seed=seed, options=options)
    _same_steps(env, twin, valid)


_GOOD = {"harder": (True, False), "observation": ("sensors", "features", "absolute",
                                                  "relative", "position"),
         "render_mode": (None, "rgb_array"), "moving_ball": (True, False),
         "shaping": (True, False)}


def _taken(kwargs, observations) -> bool:
    """True if every argument is one an env must take."""
    return all(any(type(value) is type(good) and value == good for good in _GOOD[name])
               and (name != "observation" or value in observations)
               for name, value in kwargs.items())


@given(kwargs=st.dictionaries(st.sampled_from(["harder", "observation", "render_mode"]),
                              st.one_of(anything, st.sampled_from(["sensors", "features"])),
                              max_size=3))
def test_robot_envs_refuse_bad_arguments_and_take_good_ones(kwargs):
    for kind in (SelfBalancingRobotEnv, SelfBalancingRobotDiscreteEnv):
        try:
            env = kind(**kwargs)
        except REFUSED:
            assert not _taken(kwargs, ("sensors", "features"))
            continue
        env.reset(seed=0)
        assert env.render() is None or env.render().shape == (200, 400, 3)


@given(kwargs=st.dictionaries(st.sampled_from(["moving_ball", "shaping", "observation",
                                               "render_mode", "params"]),
                              st.one_of(anything, st.sampled_from(["absolute", "relative"])),
                              max_size=3))
def test_the_ball_chase_refuses_bad_arguments_and_takes_good_ones(kwargs):
    try:
        env = BallChaseEnv(**kwargs)
    except REFUSED:
        assert "params" in kwargs or not _taken(kwargs, ("absolute", "relative", "position"))
        return
    observation, _ = env.reset(seed=0)
    assert env.observation_space.contains(observation)


@given(action=st.one_of(anything, st.integers(), st.floats()), seed=st.one_of(anything,
                                                                            st.integers(0, 5)))
def test_the_homework_robot_refuses_bad_input_and_changes_nothing(action, seed):
    try:
        robot = sbrlib.CartPole(seed=seed)
    except REFUSED:
        robot = sbrlib.CartPole(seed=1)
    twin = copy.deepcopy(robot)
    robot.reset(), twin.reset()
    try:
        robot.step(action)
    except REFUSED:
        pass
    else:
        twin.step(action)
    for _ in range(3):
        assert np.array_equal(robot.step(1.5)[0], twin.step(1.5)[0])
    robot.rendering = action if not isinstance(action, bool | np.bool_) else "yes"
    with pytest.raises(REFUSED):
        robot.step(1.5)  # a bad flag is refused before the step is taken
    robot.rendering = False
    assert np.array_equal(robot.step(1.5)[0], twin.step(1.5)[0])
    robot.rendering = action if not isinstance(action, bool | np.bool_) else "yes"
    with pytest.raises(REFUSED):
        robot.reset()


# --- policies and what they load ------------------------------------------------------------
@given(observation=st.one_of(anything, hnp.arrays(np.float32, (4,)), hnp.arrays(np.float64, (7,))))
def test_greedy_and_table_policies_refuse_what_they_cannot_read(observation):
    for policy in (sbrlib.load_policy("robot-dqn"), sbrlib.load_policy("ballchase-moving"),
                   sbrlib.load_policy("ballchase-network")):
        try:
            action = policy(observation)
        except REFUSED:
            continue
        assert type(action) is int
        assert np.isfinite(np.asarray(observation, dtype=float)).all()


@given(observation=st.one_of(anything, hnp.arrays(np.float64, (3,))))
def test_a_network_policy_refuses_a_bad_reading_and_keeps_its_memory(observation):
    policy, twin = sbrlib.load_policy("imitation"), sbrlib.load_policy("imitation")
    for reading in ([11.0, 10.5, 1.0], [11.2, 10.2, 2.0]):
        assert policy(np.array(reading)) == twin(np.array(reading))
    try:
        command = policy(observation)
    except REFUSED:
        assert policy(np.array([11.5, 10.0, 3.0])) == twin(np.array([11.5, 10.0, 3.0]))
        return
    assert math.isfinite(command)


def _mutated(data: bytes, draw) -> bytes:
    data = bytearray(data)
    for _ in range(draw(st.integers(1, 8))):
        kind = draw(st.sampled_from(["flip", "cut", "insert"]))
        if kind == "flip" and data:
            data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
        elif kind == "cut":
            data = data[:draw(st.integers(0, len(data)))]
        else:
            at = draw(st.integers(0, len(data)))
            data[at:at] = draw(st.binary(min_size=1, max_size=16))
    return bytes(data)


@given(data=st.data())
def test_damaged_checkpoints_are_refused_with_a_value_error(data):
    source = (MODELS / data.draw(st.sampled_from(["imitation.pt", "robot-dqn.pt"]))).read_bytes()
    damaged = (_mutated(source, data.draw) if data.draw(st.booleans())
               else data.draw(st.binary(max_size=64)))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "net.pt"
        path.write_bytes(damaged)
        for kind in (Net, QNet):
            try:
                net = kind.from_checkpoint(path)
            except ValueError:
                continue
            # what loads is a whole MLP of finite weights
            assert all(torch.isfinite(p).all() for p in net.parameters())


@given(state=st.dictionaries(
    st.one_of(st.sampled_from(["layers.0.weight", "layers.0.bias", "layers.2.weight",
                               "layers.2.bias"]), st.text(max_size=12)),
    st.one_of(hnp.arrays(st.sampled_from([np.float32, np.float64]),
                         hnp.array_shapes(min_dims=0, max_dims=3, max_side=4),
                         elements=st.floats(allow_nan=True, allow_infinity=True, width=32)
                         | st.just(1.0)).map(lambda a: torch.from_numpy(np.asarray(a))),
              hnp.arrays(np.int64, hnp.array_shapes(max_dims=2, max_side=4))
              .map(lambda a: torch.from_numpy(np.asarray(a))),
              scalars.filter(lambda v: v is None or isinstance(v, int | float | str))),
    max_size=5))
def test_checkpoints_of_any_state_are_refused_unless_whole_and_finite(state):
    net = Net(3, 2, 4, 1, seed=0)
    before = copy.deepcopy(net.state_dict())
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "net.pt"
        torch.save(state, path)
        try:
            loaded = Net.from_checkpoint(path)
        except ValueError:
            pass
        else:
            assert all(torch.isfinite(p).all() for p in loaded.parameters())
        try:
            net.load(path)
        except ValueError:  # nothing was loaded
            assert all(torch.equal(before[k], v) for k, v in net.state_dict().items())


@given(data=st.data())
def test_damaged_or_odd_q_tables_are_refused_with_a_value_error(data):
    source = (MODELS / "ballchase_fixed.npz").read_bytes()
    choice = data.draw(st.sampled_from(["mutated", "bytes", "crafted"]))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "table.npz"
        if choice == "mutated":
            path.write_bytes(_mutated(source, data.draw))
        elif choice == "bytes":
            path.write_bytes(data.draw(st.binary(max_size=64)))
        else:
            q = data.draw(hnp.arrays(np.float64, hnp.array_shapes(max_dims=3, max_side=5),
                                     elements=st.floats(allow_nan=True, allow_infinity=True)))
            spec = data.draw(st.one_of(
                st.just({"kind": "BallQuadrant"}), st.just({"kind": "Grid"}),
                st.dictionaries(st.sampled_from(["kind", "bearings", "as_printed"]), scalars
                                .filter(lambda v: not isinstance(v, bytes | complex)),
                                max_size=3), scalars.filter(lambda v: not isinstance(
                                    v, bytes | complex))))
            buffer = io.BytesIO()
            np.savez(buffer, q=q, spec=json.dumps(spec), metadata=data.draw(
                st.sampled_from(["{}", "[]", "{", '{"a": 1}'])))
            path.write_bytes(buffer.getvalue())
        try:
            policy = TablePolicy.load(path)
        except ValueError:
            return
        assert np.isfinite(policy.q).all()
        assert isinstance(policy.metadata, dict)


# --- learners -------------------------------------------------------------------------------
def _config_fields(config_class, names):
    return st.dictionaries(st.sampled_from(names), st.one_of(anything, st.integers(-2, 5000),
                                                              st.floats(-1, 2)), max_size=3)


@pytest.mark.parametrize("config_class", [reinforce.Config, dqn.Config, qlearning.Config,
                                          imitation.Config],
                         ids=["reinforce", "dqn", "qlearning", "imitation"])
@given(data=st.data())
def test_every_learners_config_refuses_bad_settings(config_class, data):
    names = [f for f in config_class.__dataclass_fields__ if f != "discretiser"]
    settings = data.draw(_config_fields(config_class, names))
    try:
        config = config_class(**settings)
    except REFUSED:
        return
    for name, value in settings.items():  # what it took is what it keeps (never a NaN)
        assert getattr(config, name) == value


_EPISODE = sbrlib.Episode(observations=np.zeros((4, 4), np.float32) + [[0.1], [0.2], [0.3], [0.4]],
                          actions=np.array([1, 0, 2]), rewards=np.array([1.0, 1.0, 0.0]),
                          terminated=True)


@given(gamma=st.one_of(anything, st.floats(0, 1)), normalise=st.one_of(anything, st.booleans()),
       temperature=st.one_of(anything, st.floats(-1, 3)),
       max_grad_norm=st.one_of(anything, st.floats(-1, 3)),
       baseline=st.one_of(anything, st.sampled_from(["batch_mean", "mean", None])),
       episode=st.sampled_from(["good", "nan-reward", "bad-action", "short", "not-an-episode"]))
def test_a_reinforce_step_refuses_bad_settings_and_changes_no_weight(
        gamma, normalise, temperature, max_grad_norm, baseline, episode):
    episodes = {
        "good": _EPISODE,
        "nan-reward": dataclasses.replace(_EPISODE, rewards=np.array([1.0, np.nan, 0.0])),
        "bad-action": dataclasses.replace(_EPISODE, actions=np.array([1, 0, 9])),
        "short": dataclasses.replace(_EPISODE, observations=_EPISODE.observations[:2]),
        "not-an-episode": {"observations": _EPISODE.observations},
    }[episode]
    net = Net(4, 3, 8, 1, seed=0)
    optimizer = torch.optim.Adam(net.parameters(), lr=0.01)
    before = copy.deepcopy(net.state_dict())
    try:
        loss = reinforce.reinforce_step(net, optimizer, [episodes], gamma, baseline=baseline,
                                        normalise=normalise, temperature=temperature,
                                        max_grad_norm=max_grad_norm)
    except REFUSED:
        assert all(torch.equal(before[k], v) for k, v in net.state_dict().items())
        assert not optimizer.state  # Adam took no step
        return
    assert episode == "good" and math.isfinite(loss)
    assert all(torch.isfinite(p).all() for p in net.parameters())


# --- the course's tools ---------------------------------------------------------------------
def _raises(*args, **kwargs):
    raise ZeroDivisionError("a student's mistake")


# what a student hands a check: anything, the class of anything, or a function returning anything
answers = st.one_of(anything, st.sampled_from([int, object, list, _raises, print, exit]),
                    st.builds(lambda value: (lambda *args, **kwargs: value), anything))


@given(answer=answers)
def test_a_check_reports_whatever_it_is_given_and_never_raises(answer):
    strict = os.environ.pop(STRICT_VARIABLE, None)
    try:
        for name in checks.EXERCISES:
            checks.check(name, answer)  # a report, never an exception
    finally:
        if strict is not None:
            os.environ[STRICT_VARIABLE] = strict


@given(name=anything, seeds=st.one_of(anything, st.lists(st.integers(-2, 3), max_size=3)))
def test_load_policy_and_evaluate_refuse_bad_names_and_seeds(name, seeds):
    with pytest.raises(ValueError):
        sbrlib.load_policy(name)
    try:
        scores = sbrlib.evaluate(lambda observation: 0, "CartPole-v1", seeds)
    except REFUSED:
        return
    assert len(scores.lengths) == len(seeds) and all(s >= 0 for s in seeds)


@given(time_limit=st.one_of(anything, st.floats(-5, 5)), jobs=st.one_of(anything,
                                                                        st.integers(-2, 3)),
       where=st.sampled_from(["missing", "file", "folder"]))
def test_the_grading_command_refuses_bad_arguments(time_limit, jobs, where):
    with tempfile.TemporaryDirectory() as folder:
        submissions = Path(folder) / "class"
        if where == "folder":
            submissions.mkdir()
        elif where == "file":
            submissions.write_text("not a folder")
        try:
            checked = grading.checked_arguments(submissions, Path(folder) / "grades.csv",
                                                time_limit, jobs)
        except REFUSED:
            return
        assert where == "folder" and checked[2] > 0 and checked[3] >= 1
