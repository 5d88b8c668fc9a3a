"""What a chapter hands in as a file, judged as data: what the student trains is scored.

A chapter saves what the student trained in a file beside the notebook: a robot's network with
:func:`save_network` (an ``sbrlib.Net`` checkpoint, weights alone), a Q table with ``numpy.save``,
a CartPole-v1 network with its ``save``. Its exercise (one with ``Exercise.file``, declared by
:func:`declare_handed_in`) reads that file's bytes in the notebook's kernel
(:func:`call_saved_file`, the probe's call in grading) and judges them elsewhere, in the student's
kernel for the notebook's check and in grading's own process: a reader turns the bytes into
sbrlib's own policy (a checkpoint by ``torch.load(weights_only=True)`` into sbrlib's ``Net`` or
``QNet``, a table by ``numpy.load(allow_pickle=False)``), so that no code of the student's runs,
and the exercise then scores that policy on episodes: the notebook's, or in grading episodes drawn
from :data:`sbrlib.core.seeds.GRADING`. torch and the networks are imported by the functions that
use them, so that importing the checks (every chapter does) loads no torch.
"""

from __future__ import annotations

import base64
import binascii
import dataclasses
import functools
import importlib
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sbrlib.core.episode import evaluate
from sbrlib.course.student.checks.compare import (
    GRADING_EPISODES,
    each_case,
    expect_nothing,
    grading_episodes,
)
from sbrlib.course.student.checks.exercise import Exercise, declare
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.sensing import Features
from sbrlib.registration import ROBOT_ID

if TYPE_CHECKING:
    import torch

    from sbrlib.policies.networks import MLP

#: the largest file a chapter may hand in, in bytes (the course's are some 30 kB)
MOST_BYTES = 2_000_000


def save_network(net: torch.nn.Module, path) -> Path:
    """Save ``net`` (a ``Net``, or a ``StudentNet``: see :meth:`~sbrlib.policies.networks.Net.
    of_module`) to ``path`` as weights alone, in sbrlib's checkpoint form; returns the path.

    Raises:
        ValueError: the network is not one that such a file can hold, or does not map the
            robot's features to one log-probability per motor command.
    """
    from sbrlib.policies.networks import Net

    copy = Net.of_module(net)
    if (copy.in_size, copy.out_size) != (Features.size, len(MOTOR_COMMANDS)):
        raise ValueError(f"the network maps {copy.in_size} inputs to {copy.out_size} outputs; "
                         f"the robot's policy needs {Features.size} to {len(MOTOR_COMMANDS)}")
    copy.save(path)
    return Path(path)


def call_saved_file(file, case):
    """The saved file, as data: ``{"bytes": base64 text}``, or ``{"too_large": size}`` beyond
    ``case["most"]`` bytes; where there is none, NotImplementedError (not written yet)."""
    import base64
    import os

    if not os.path.isfile(file):
        raise NotImplementedError(f"no file {file} has been saved")
    size = os.path.getsize(file)
    if size > case["most"]:
        return {"too_large": size}
    with open(file, "rb") as saved:
        return {"bytes": base64.b64encode(saved.read(case["most"])).decode("ascii")}


def saved_bytes(got, file: str) -> bytes | str:
    """The bytes that :func:`call_saved_file`'s answer holds, or what is wrong, in a sentence."""
    if not isinstance(got, dict):
        return f"the check could not read the file {file} ({got!r})"[:300]
    if "too_large" in got:
        return (f"{file} holds {got['too_large']} bytes, more than the {MOST_BYTES} a file of "
                "this chapter needs: save it as the cell above does")
    try:
        return base64.b64decode(str(got.get("bytes")), validate=True)
    except binascii.Error:
        return f"the check could not read the file {file}"


def network_reader(kind: str, in_size: int, out_size: int) -> Callable[[bytes, str], MLP]:
    """``read(data, file)``: the network of ``kind`` (``"Net"`` or ``"QNet"``, from
    :mod:`sbrlib.policies.networks`) with ``in_size`` inputs and ``out_size`` outputs that a
    checkpoint's bytes hold, loaded with ``torch.load(weights_only=True)``; a ValueError whose
    message names ``file`` (not where it was unpacked) for anything else."""
    def read(data: bytes, file: str) -> MLP:
        from sbrlib.policies import networks

        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / Path(file).name
            path.write_bytes(data)
            try:
                return getattr(networks, kind).from_checkpoint(path, in_size, out_size)
            except ValueError as error:
                raise ValueError(str(error).replace(f"{path}: ", "")) from None
    return read


def read_robot_network(data: bytes, file: str):
    """The robot's policy network (features in, a log-probability per motor command out) in a
    checkpoint's bytes (see :func:`network_reader`)."""
    return network_reader("Net", Features.size, len(MOTOR_COMMANDS))(data, file)


def read_handed_in(got, file: str, read, thing: str):
    """What ``read(data, file)`` makes of the bytes :func:`call_saved_file`'s answer holds, or
    what is wrong with the file, in a sentence: too large, damaged, or not a ``thing`` that
    ``read`` accepts."""
    data = saved_bytes(got, file)
    if isinstance(data, str):
        return data
    try:
        return read(data, file)
    except ValueError as error:
        return f"{file} is not a {thing} sbrlib can load: {error}"


def declare_handed_in(*, name: str, chapter: str, file: str, read, score,
                      at_least: float | None = None, at_most: float | None = None,
                      measured: Callable[[float, int], str], needed: str, shown_seeds,
                      thing: str, hint: str, episodes: int = GRADING_EPISODES,
                      made_by: str | None = None, challenge: bool = False) -> Exercise:
    """Declare the exercise (or, with ``challenge``, the chapter's optional challenge) that
    scores the file ``chapter`` saves to ``file``.

    Args:
        read: ``read(data, file)``, the policy a file's bytes hold (sbrlib's own object, built
            from data alone); a ValueError says what is wrong with them.
        score: ``score(policy, seeds)``, a number: the policy played on one episode per seed.
        at_least, at_most: the exercise passes when the score is at least ``at_least`` (or at
            most ``at_most``: one of the two is given).
        measured: ``measured(score, episodes)``, what the score says ("balances 14 of 20 harder
            episodes").
        needed: what the bound asks, after "at least" or "at most" ("16 must stay up for all
            800 steps").
        shown_seeds: the episodes of the notebook's check; grading scores ``episodes`` drawn
            from :data:`sbrlib.core.seeds.GRADING`.
        thing: what the file holds ("network", "Q table").
        hint: ends the line of a file whose score misses the bound.
        episodes: how many episodes grading scores the file on.
        made_by: the student's function whose result the notebook saves (see
            :attr:`Exercise.made_by`).

    Raises:
        ValueError: neither bound is given, or both.
    """
    if (at_least is None) == (at_most is None):
        raise ValueError(f"{name}: give at_least or at_most, one of them")
    bound, word = (at_least, "at least") if at_most is None else (at_most, "at most")

    def meets(found: float) -> bool:
        return found >= bound if at_most is None else found <= bound

    @functools.lru_cache(maxsize=16)
    def scored(saved: str, episodes: tuple[int, ...]) -> float | str:
        policy = read_handed_in({"bytes": saved}, file, read, thing)
        return policy if isinstance(policy, str) else score(policy, list(episodes))

    def judge(got, expected, case) -> str | None:
        if not isinstance(got, dict) or "bytes" not in got:
            data = saved_bytes(got, file)
            return data if isinstance(data, str) else f"the check could not read {file}"
        found = scored(got["bytes"], tuple(case["seeds"]))
        if isinstance(found, str):
            return found
        if not meets(found):
            return (f"the {thing} in {file} {measured(found, len(case['seeds']))}; {word} "
                    f"{needed}. Hint: {hint}")
        return None

    def passed(cases, answers) -> str:
        shown = each_case(lambda case, got: measured(scored(got["bytes"], tuple(case["seeds"])),
                                                     len(case["seeds"])), cases, answers)
        return f"{name}: the {thing} in {file} {shown} ({word} {needed})."

    def hidden(rng: np.random.Generator) -> list[dict]:
        return [{**case, "most": MOST_BYTES} for case in grading_episodes(rng, episodes)]

    return declare(name=name, chapter=chapter, file=file, call=call_saved_file,
                   expect=lambda case: {word.replace(" ", "_"): bound}, judge=judge,
                   shown=[{"seeds": list(shown_seeds), "most": MOST_BYTES}], hidden=hidden,
                   references=(), passed=passed, seconds=10.0, made_by=made_by,
                   challenge=challenge)


def balanced_episodes(net, episodes, harder: bool) -> int:
    """How many of the robot's seeded ``episodes`` (harder or not) the robot's network ``net``,
    played greedily (``NetworkPolicy``), balances for all 800 steps."""
    from sbrlib.policies.network_policies import NetworkPolicy

    return evaluate(NetworkPolicy(net), ROBOT_ID, episodes, harder=harder).success_count


def declare_saved_network(*, name: str, chapter: str, file: str, harder: bool, at_least: int,
                          shown_seeds, hint: str, most_parameters: int | None = None,
                          made_by: str | None = None, challenge: bool = False) -> Exercise:
    """Declare the exercise (or the chapter's optional ``challenge``) that scores the robot's
    network ``chapter`` saves to ``file``: played greedily (``NetworkPolicy``) on the robot,
    ``harder`` or not, it passes when it balances at least ``at_least`` of a case's 20 episodes
    (see :func:`declare_handed_in`), and, with ``most_parameters``, when it has at most that
    many parameters (weights and biases); a larger one is refused unplayed."""
    robot = "harder" if harder else "normal"

    def read(data: bytes, file: str):
        net = read_robot_network(data, file)
        size = sum(parameter.numel() for parameter in net.parameters())
        if most_parameters is not None and size > most_parameters:
            raise ValueError(f"it has {size} parameters, more than the {most_parameters} "
                             "allowed")
        return net

    small = "" if most_parameters is None else f" of at most {most_parameters} parameters"
    return declare_handed_in(
        name=name, chapter=chapter, file=file, read=read,
        score=functools.partial(balanced_episodes, harder=harder),
        at_least=at_least, measured=lambda count, episodes: (
            f"balances {count} of {episodes} {robot} episodes"),
        needed=f"{at_least} must stay up for all 800 steps", shown_seeds=shown_seeds,
        thing=f"network{small}", hint=hint, made_by=made_by, challenge=challenge)


def call_settings(settings, case):
    """``settings()``, the learner's ``Config`` that the student's function returns, as data:
    ``{"kind": its class's module and name, "fields": {field: value}}``, or ``{"refused": why}``
    for what is no dataclass. The kernel only describes the settings: what they train is
    trained where they are judged (:func:`declare_trained_settings`)."""
    import dataclasses  # the probe runs this function from its source alone

    config = settings()
    if not dataclasses.is_dataclass(config) or isinstance(config, type):
        return {"refused": f"{getattr(settings, '__name__', 'it')}() must return a learner's "
                           f"Config, got {type(config).__name__}"}
    return {"kind": f"{type(config).__module__}.{type(config).__qualname__}",
            "fields": {field.name: getattr(config, field.name)
                       for field in dataclasses.fields(config)}}


def declare_trained_settings(*, name: str, chapter: str, kind: str, limits, train, score,
                             at_least: float, most_used: int,
                             measured: Callable[[int, bool, float, int], str], shown_seeds,
                             hint: str) -> Exercise:
    """Declare a chapter's optional challenge on the settings of one of sbrlib's learners:
    ``name()``, the student's function, returns the learner's ``Config``, which the notebook's
    kernel hands over as data (:func:`call_settings`). Where it is judged (the notebook's
    check, or grading's own process) the settings are rebuilt as a ``Config`` and trained by
    sbrlib there, so that what the kernel says of a training takes no part; then the network
    is played on the case's episodes.

    Args:
        kind: the ``Config``'s class, as ``"module.Name"`` (imported where it is judged).
        limits: ``limits(config)``, why grading does not train these settings (more than the
            challenge allows, or more than it can afford), or None.
        train: ``train(config)``, sbrlib's training with them: (the trained network, the
            episodes or environment steps it took, whether it reached its stopping rule; True
            for a learner without one).
        score: ``score(network, seeds)``, a number: the network played on one episode a seed.
        at_least, most_used: the challenge is met when the score is at least ``at_least``, the
            training took at most ``most_used`` episodes or steps and reached its rule.
        measured: ``measured(used, reached, score, episodes)``, what the training and the score
            say, the target beside them.
        shown_seeds: the episodes of the notebook's check; grading scores
            :data:`GRADING_EPISODES` drawn from :data:`sbrlib.core.seeds.GRADING`.
        hint: ends the line of settings that miss the target.
    """
    module, class_name = kind.rsplit(".", 1)
    trained = functools.lru_cache(maxsize=8)(train)

    @functools.lru_cache(maxsize=16)
    def scored(config, episodes: tuple[int, ...]) -> tuple[int, bool, float]:
        network, used, reached = trained(config)
        return used, reached, score(network, list(episodes))

    def settings(got):
        """The ``Config`` an answer describes, rebuilt here, or what is wrong with it."""
        if not isinstance(got, dict) or not ("refused" in got or "fields" in got):
            return f"the check could not read the settings {name}() returned ({got!r})"[:300]
        if "refused" in got:
            return str(got["refused"])
        if got.get("kind") != kind:
            return f"{name}() must return a {class_name} of {module}, got a {got.get('kind')}"
        config_class = getattr(importlib.import_module(module), class_name)
        fields = got["fields"]
        if not isinstance(fields, dict) or set(fields) != {
                field.name for field in dataclasses.fields(config_class)}:
            return f"the settings {name}() returned are not a {class_name}'s fields"
        if not all(value is None or isinstance(value, bool | int | float | str)
                   for value in fields.values()):
            return f"a {class_name}'s settings here are numbers, flags and names"
        try:
            config = config_class(**fields)
        except (TypeError, ValueError) as error:
            return f"{class_name}: {error}"[:300]
        return limits(config) or config

    def judge(got, expected, case) -> str | None:
        config = settings(got)
        if isinstance(config, str):
            return config
        used, reached, found = scored(config, tuple(case["seeds"]))
        if not (found >= at_least and used <= most_used and reached):
            return f"{measured(used, reached, found, len(case['seeds']))}. Hint: {hint}"
        return None

    def passed(cases, answers) -> str:
        return f"{name}: " + each_case(lambda case, got: measured(
            *scored(settings(got), tuple(case["seeds"])), len(case["seeds"])),
            cases, answers) + "."

    return declare(name=name, chapter=chapter, call=call_settings, expect=expect_nothing,
                   judge=judge, shown=[{"seeds": list(shown_seeds)}], hidden=grading_episodes,
                   references=(), passed=passed, challenge=True)

