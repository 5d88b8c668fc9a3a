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
import functools
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sbrlib.core import seeds
from sbrlib.core.episode import evaluate
from sbrlib.course.student.checks.exercise import Exercise, declare
from sbrlib.envs.actions import MOTOR_COMMANDS
from sbrlib.envs.sensing import Features
from sbrlib.registration import ROBOT_ID

if TYPE_CHECKING:
    import torch

    from sbrlib.policies.networks import MLP

#: the largest file a chapter may hand in, in bytes (the course's are some 30 kB)
MOST_BYTES = 2_000_000
#: how many episodes grading scores a handed-in file on
GRADING_EPISODES = 20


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
        shown = "; ".join(measured(scored(got["bytes"], tuple(case["seeds"])),
                                   len(case["seeds"]))
                          for case, got in zip(cases, answers, strict=True))
        return f"{name}: the {thing} in {file} {shown} ({word} {needed})."

    def hidden(rng: np.random.Generator) -> list[dict]:
        return [{"seeds": seeds.drawn(rng, seeds.GRADING, episodes), "most": MOST_BYTES}]

    return declare(name=name, chapter=chapter, file=file, call=call_saved_file,
                   expect=lambda case: {word.replace(" ", "_"): bound}, judge=judge,
                   shown=[{"seeds": list(shown_seeds), "most": MOST_BYTES}], hidden=hidden,
                   references=(), passed=passed, seconds=10.0, made_by=made_by,
                   challenge=challenge)


def declare_saved_network(*, name: str, chapter: str, file: str, harder: bool, at_least: int,
                          shown_seeds, hint: str, most_parameters: int | None = None,
                          made_by: str | None = None, challenge: bool = False) -> Exercise:
    """Declare the exercise (or the chapter's optional ``challenge``) that scores the robot's
    network ``chapter`` saves to ``file``: played greedily (``NetworkPolicy``) on the robot,
    ``harder`` or not, it passes when it balances at least ``at_least`` of a case's 20 episodes
    (see :func:`declare_handed_in`), and, with ``most_parameters``, when it has at most that
    many parameters (weights and biases); a larger one is refused unplayed."""
    robot = "harder" if harder else "normal"

    def balanced(net, episodes) -> int:
        from sbrlib.policies.network_policies import NetworkPolicy

        return evaluate(NetworkPolicy(net), ROBOT_ID, episodes, harder=harder).success_count

    def read(data: bytes, file: str):
        net = read_robot_network(data, file)
        size = sum(parameter.numel() for parameter in net.parameters())
        if most_parameters is not None and size > most_parameters:
            raise ValueError(f"it has {size} parameters, more than the {most_parameters} "
                             "allowed")
        return net

    small = "" if most_parameters is None else f" of at most {most_parameters} parameters"
    return declare_handed_in(
        name=name, chapter=chapter, file=file, read=read, score=balanced,
        at_least=at_least, measured=lambda count, episodes: (
            f"balances {count} of {episodes} {robot} episodes"),
        needed=f"{at_least} must stay up for all 800 steps", shown_seeds=shown_seeds,
        thing=f"network{small}", hint=hint, made_by=made_by, challenge=challenge)


def declare_trained_settings(*, name: str, chapter: str, call, read, score, at_least: float,
                             most_used: int, measured: Callable[[dict, float, int], str],
                             shown_seeds, thing: str, hint: str,
                             refuse: Callable[[dict], str | None] = lambda got: None
                             ) -> Exercise:
    """Declare a chapter's optional challenge on the settings of one of sbrlib's learners:
    ``name()``, the student's function, returns the learner's ``Config``, and ``call(name,
    case)`` trains with it in the notebook's kernel (the check's, or grading's probe), returning
    ``{"bytes": the trained network's checkpoint, base64, "used": the episodes or environment
    steps the training took, "reached": whether it reached its stopping rule, where it has
    one, ...}``, or ``{"refused": why}`` for what is no such ``Config``.
    The network is then judged as a handed-in file's is (:func:`declare_handed_in`), here or in
    grading's process: read as data by ``read(data, thing)``, played on the case's episodes by
    ``score(policy, seeds)``.

    Args:
        at_least: the challenge is met when the score is at least this ...
        most_used: ... the training used at most this many episodes or steps (and reached its
            stopping rule, where it has one) ...
        refuse: ... and ``refuse(got)``, what else is wrong with the answer, is None.
        measured: ``measured(got, score, episodes)``, what the training and the score say.
        shown_seeds: the episodes of the notebook's check; grading scores
            :data:`GRADING_EPISODES` drawn from :data:`sbrlib.core.seeds.GRADING`.
        thing: what was trained ("network").
        hint: ends the line of settings that miss the target.
    """
    @functools.lru_cache(maxsize=16)
    def scored(saved: str, episodes: tuple[int, ...]) -> float | str:
        policy = read_handed_in({"bytes": saved}, f"the {thing} {name}() trained", read, thing)
        return policy if isinstance(policy, str) else score(policy, list(episodes))

    def judge(got, expected, case) -> str | None:
        if not isinstance(got, dict) or not ("refused" in got or "bytes" in got):
            return f"the check could not read what {name}() trained ({got!r})"[:300]
        why = got.get("refused") or refuse(got)
        if why:
            return str(why)
        found = scored(got["bytes"], tuple(case["seeds"]))
        if isinstance(found, str):
            return found
        used = got.get("used")
        if (found < at_least or not isinstance(used, int) or used > most_used
                or not got.get("reached", True)):
            return f"{measured(got, found, len(case['seeds']))}. Hint: {hint}"
        return None

    def passed(cases, answers) -> str:
        return f"{name}: " + "; ".join(
            measured(got, scored(got["bytes"], tuple(case["seeds"])), len(case["seeds"]))
            for case, got in zip(cases, answers, strict=True)) + "."

    def hidden(rng: np.random.Generator) -> list[dict]:
        return [{"seeds": seeds.drawn(rng, seeds.GRADING, GRADING_EPISODES)}]

    return declare(name=name, chapter=chapter, call=call, expect=lambda case: None, judge=judge,
                   shown=[{"seeds": list(shown_seeds)}], hidden=hidden, references=(),
                   passed=passed, seconds=120.0, challenge=True)
