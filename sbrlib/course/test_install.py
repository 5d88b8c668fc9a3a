"""Install check, like the homework's test_install.py: ``python -m sbrlib.course.test_install``.

Prints the versions of the course packages, then runs one short episode of the expert on the
simulated robot and draws a frame of it. Exits with status 1 if a package is missing or the
episode fails.
"""

from __future__ import annotations

import sys
from importlib.metadata import PackageNotFoundError, version

PACKAGES = ["sbrlib", "numpy", "pymunk", "gymnasium", "torch", "pillow", "imageio", "matplotlib",
            "ipywidgets", "tqdm", "pandas", "jupyter-book", "jupyterlab"]


def main() -> int:
    """Print versions and run a 100-step episode; returns the exit status."""
    missing = []
    print(f"python       {sys.version.split()[0]}")
    for name in PACKAGES:
        try:
            print(f"{name:<12} {version(name)}")
        except PackageNotFoundError:
            print(f"{name:<12} MISSING")
            missing.append(name)
    if missing:
        print(f"missing packages: {', '.join(missing)}; run `make setup` or "
              "`pip install -r requirements.txt`")
        return 1

    from sbrlib.drawing.robot import draw_frame
    from sbrlib.envs.homework import CartPole
    from sbrlib.policies.pid import Pid

    robot, pid = CartPole(seed=0), Pid()
    observation = robot.reset()
    for _ in range(100):
        observation, done, _ = robot.step(pid(observation))
        if done:
            print("the expert dropped the robot within 100 steps: the simulator is broken")
            return 1
    draw_frame(robot.robot)
    print(f"one episode: 100 steps balanced, observation {observation.round(2).tolist()}; "
          "all good")
    return 0


if __name__ == "__main__":
    sys.exit(main())
