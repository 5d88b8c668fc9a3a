"""The models the course ships, as a chapter loads them.

:func:`load_policy` builds a callable policy from a file in ``sbrlib/models/``:

- ``"imitation"``: Chapter 4's DAgger network, a
  :class:`~sbrlib.policies.network_policies.NetworkPolicy` on the robot's sensor readings;
- ``"cloning"``: Chapter 4's behaviour-cloning network (Chapter 5 compares it), a
  ``NetworkPolicy`` too;
- ``"improved"``: Chapter 5's network, the imitation network improved by REINFORCE on the harder
  robot, a ``NetworkPolicy`` too;
- ``"ballchase-fixed"``, ``"ballchase-moving"``: Chapter 6's Q tables for ``sbrlib/BallChase-v0``
  with ``moving_ball`` False / True, each a :class:`~sbrlib.policies.tables.TablePolicy`,
  ``policy(observation) -> action index`` on the env's default ("absolute") observation;
- ``"ballchase-network"``: Chapter 6's policy network for the moving ball, trained by REINFORCE
  on ``observation="relative"`` (the ball seen from the robot), a
  :class:`~sbrlib.policies.network_policies.GreedyPolicy` that takes the default observation;
- ``"cartpole-reinforce"`` and ``"cartpole-dqn"``: Chapter 7's CartPole-v1 networks (REINFORCE,
  DQN), and ``"robot-dqn"``: Chapter 7's DQN on ``sbrlib/SelfBalancingRobotDiscrete-v0`` made with
  ``observation="features"``; each a ``GreedyPolicy`` on its env's observation returning an
  action index (0 or 1 on CartPole-v1).

How each is trained, read and judged is its recipe in :mod:`sbrlib.course.maintainer.registry`.
"""

from __future__ import annotations

from sbrlib.course.maintainer.registry import RECIPES


def load_policy(name: str):
    """The shipped policy called ``name`` (see the module docstring).

    Raises:
        ValueError: an unknown name (the message lists the known ones), or a shipped file that
            is damaged (retrain it with ``make models``).
    """
    if not isinstance(name, str) or name not in RECIPES:
        raise ValueError(f"unknown policy {name!r}; choose one of {sorted(RECIPES)}")
    return RECIPES[name].load()
