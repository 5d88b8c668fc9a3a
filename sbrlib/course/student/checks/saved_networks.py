"""Networks a chapter hands in, judged as files: what the student trains is scored.

A chapter saves its trained network with :func:`save_network`, as an ``sbrlib.Net`` checkpoint:
weights alone, in a file beside the notebook. Its exercise (one with ``Exercise.file``, declared by
:func:`declare_saved_network`) reads that file's bytes in the notebook's kernel
(:func:`call_saved_network`, the probe's call in grading) and judges them elsewhere, in the
student's kernel for the notebook's check and in grading's own process: :func:`read_saved_network`
loads them with ``torch.load(weights_only=True)`` into sbrlib's own ``Net``, so that no code of the
student's runs, and the exercise then plays that network on the robot's episodes. torch and the
networks are imported by the functions that use them, so that importing the checks (every chapter
does) loads no torch.
"""

from __future__ import annotations

import base64
import binascii
import functools
import tempfile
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

    from sbrlib.policies.networks import Net

#: the largest file a chapter's network may be, in bytes (the course's are some 30 kB)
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


def call_saved_network(file, case):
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


def read_saved_network(got, file: str) -> Net | str:
    """The ``Net`` that :func:`call_saved_network`'s answer holds, or what is wrong with the
    file, in a sentence: too large, damaged, or not the robot's network."""
    if not isinstance(got, dict):
        return f"the check could not read the file {file} ({got!r})"
    if "too_large" in got:
        return (f"{file} holds {got['too_large']} bytes, more than the {MOST_BYTES} a network "
                "of this chapter needs: save it with save_network")
    try:
        data = base64.b64decode(str(got.get("bytes")), validate=True)
    except binascii.Error:
        return f"the check could not read the file {file}"
    try:
        net = _network(data, file)
    except ValueError as error:
        return f"{file} is not a network sbrlib can load: {error}"
    return net


def _network(data: bytes, file: str) -> Net:
    """The robot's Net in a checkpoint's bytes (refused with a ValueError that names ``file``)."""
    from sbrlib.policies.networks import Net

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / Path(file).name
        path.write_bytes(data)
        try:
            return Net.from_checkpoint(path, Features.size, len(MOTOR_COMMANDS))
        except ValueError as error:
            raise ValueError(str(error).replace(f"{path}: ", "")) from None


def declare_saved_network(*, name: str, chapter: str, file: str, harder: bool, at_least: int,
                          shown_seeds, hint: str) -> Exercise:
    """Declare the exercise that scores the network ``chapter`` saves to ``file``: played greedily
    (``NetworkPolicy``) on the robot, ``harder`` or not, it passes when it balances at least
    ``at_least`` of a case's 20 episodes, the notebook's ``shown_seeds`` or, in grading, 20
    drawn from :data:`sbrlib.core.seeds.GRADING`. ``hint`` ends the line of a network that
    balances too few."""
    robot = "harder" if harder else "normal"

    @functools.lru_cache(maxsize=16)
    def balanced(saved: str, episodes: tuple[int, ...]) -> int | str:
        from sbrlib.policies.network_policies import NetworkPolicy

        net = read_saved_network({"bytes": saved}, file)
        if isinstance(net, str):
            return net
        return evaluate(NetworkPolicy(net), ROBOT_ID, episodes, harder=harder).success_count

    def judge(got, expected, case) -> str | None:
        if not isinstance(got, dict) or "bytes" not in got:
            return read_saved_network(got, file)
        count = balanced(got["bytes"], tuple(case["seeds"]))
        if isinstance(count, str):
            return count
        if count < expected["at_least"]:
            return (f"the network in {file} balances {count} of {len(case['seeds'])} {robot} "
                    f"episodes; at least {expected['at_least']} must stay up for all 800 steps. "
                    f"Hint: {hint}")
        return None

    def passed(cases, answers) -> str:
        shown = ", ".join(f"{balanced(got['bytes'], tuple(case['seeds']))} of "
                          f"{len(case['seeds'])}" for case, got in zip(cases, answers, strict=True))
        return (f"{name}: the network in {file} balances {shown} {robot} episodes (at least "
                f"{at_least} of 20 must).")

    def hidden(rng: np.random.Generator) -> list[dict]:
        return [{"seeds": seeds.drawn(rng, seeds.GRADING, 20), "most": MOST_BYTES}]

    return declare(name=name, chapter=chapter, file=file, call=call_saved_network,
                   expect=lambda case: {"at_least": at_least}, judge=judge,
                   shown=[{"seeds": list(shown_seeds), "most": MOST_BYTES}], hidden=hidden,
                   references=(), passed=passed, seconds=10.0)
