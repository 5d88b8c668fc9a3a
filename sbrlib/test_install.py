"""Install check: ``python -m sbrlib.test_install``.

Lists every package that sbrlib declares (``pyproject.toml``) with the version found, and names
each one that is missing or outside its range; then the optional groups (``lab``, ``book``,
``test``, ``sb3``) that are incomplete, with the pip command that completes them. With every
required package in place it makes each registered env and takes a step in it, plays one
held-out episode of each shipped policy on the env it is scored on, balances the robot with the
PID expert for 100 steps and encodes the frames as a GIF.

Exits with status 0 and a last line "all good", or 1 when a required package is missing or of
the wrong version, or an episode fails; an incomplete optional group does not fail the check.
"""

from __future__ import annotations

import sys
from importlib.metadata import PackageNotFoundError, metadata, requires, version

REQUIRED = ""  # the group of the requirements of no extra


def declared() -> dict[str, list]:
    """sbrlib's declared requirements (``packaging`` Requirements without their markers), by
    group: ``REQUIRED``, then each extra by its name."""
    from packaging.requirements import Requirement

    extras = metadata("sbrlib").get_all("Provides-Extra") or []
    groups: dict[str, list] = {REQUIRED: [], **{extra: [] for extra in extras}}
    for line in requires("sbrlib") or []:
        requirement = Requirement(line)
        if requirement.name == "sbrlib":  # an extra that includes another
            continue
        group = next((extra for extra in extras if requirement.marker is not None
                      and requirement.marker.evaluate({"extra": extra})), REQUIRED)
        requirement.marker = None
        groups[group].append(requirement)
    return groups


def problems(requirements) -> list[str]:
    """Each requirement that is not installed, or installed at a version outside its range, as
    ``"name: MISSING"`` or ``"name: 1.0 (needs >=2)"``."""
    found = []
    for requirement in requirements:
        try:
            installed = version(requirement.name)
        except PackageNotFoundError:
            found.append(f"{requirement.name}: MISSING")
            continue
        if not requirement.specifier.contains(installed, prereleases=True):
            found.append(f"{requirement.name}: {installed} (needs {requirement.specifier})")
    return found


def report_packages() -> bool:
    """Print the versions and what is missing; True if every required package is in place."""
    try:
        groups = declared()
    except ImportError:  # packaging itself is missing
        print("packaging: MISSING (reinstall sbrlib, which requires it)")
        return False
    print(f"{'python':<18} {sys.version.split()[0]}")
    print(f"{'sbrlib':<18} {version('sbrlib')}")
    for requirement in groups[REQUIRED]:
        try:
            print(f"{requirement.name:<18} {version(requirement.name)}")
        except PackageNotFoundError:
            print(f"{requirement.name:<18} MISSING")
    for extra in [group for group in groups if group != REQUIRED]:
        incomplete = problems(groups[extra])
        print(f"optional [{extra}]: " + (f"incomplete ({'; '.join(incomplete)}); "
                                         f'pip install "sbrlib[{extra}]"' if incomplete
                                         else "complete"))
    missing = problems(groups[REQUIRED])
    if missing:
        print(f"required packages missing or of the wrong version: {'; '.join(missing)}; "
              "reinstall sbrlib (pip install sbrlib-*.whl) or run `make setup`")
    return not missing


def play_episodes() -> bool:
    """Every registered env, one episode of each shipped policy, the expert and a GIF; True if
    all ran."""
    import gymnasium
    import numpy as np

    import sbrlib  # noqa: F401 (registers the envs)
    from sbrlib.core.episode import evaluate
    from sbrlib.course.maintainer.registry import RECIPES
    from sbrlib.course.student.models import load_policy
    from sbrlib.drawing.gif import gif_bytes
    from sbrlib.drawing.robot import draw_robot
    from sbrlib.envs.homework import CartPole
    from sbrlib.policies.pid import Pid

    for env_id in sorted(i for i in gymnasium.registry if i.startswith("sbrlib/")):
        env = gymnasium.make(env_id)
        env.reset(seed=0)
        env.step(env.action_space.sample())
        env.close()
        print(f"env {env_id}: made, reset and stepped")
    for name, recipe in RECIPES.items():
        result = evaluate(load_policy(name), recipe.scored_on.env_id, recipe.held_out[:1],
                          **recipe.scored_on.kwargs)
        print(f"policy {name}: one episode on {recipe.scored_on.env_id}, "
              f"{int(result.lengths[0])} steps, reward {float(result.total_rewards[0]):g}")
    robot, pid = CartPole(seed=0), Pid()
    observation, frames = robot.reset(), [draw_robot(robot.robot)]
    for _ in range(100):
        observation, done, _ = robot.step(pid(observation))
        frames.append(draw_robot(robot.robot))
        if done:
            print("the expert dropped the robot within 100 steps: the simulator is broken")
            return False
    print(f"the expert: 100 steps balanced, observation {np.round(observation, 2).tolist()}; "
          f"their GIF: {len(gif_bytes(frames)) // 1000} kB")
    return True


def main() -> int:
    """Print the report and play the episodes; returns the exit status."""
    if not report_packages() or not play_episodes():
        return 1
    print("all good")
    return 0


if __name__ == "__main__":
    sys.exit(main())
