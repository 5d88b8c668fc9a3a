"""The expert: the PID law term by term, and balancing seeded robots."""

import math

import numpy as np
import pytest

from sbrlib.core.episode import evaluate
from sbrlib.policies.pid import Pid

ROBOT = "sbrlib/SelfBalancingRobot-v0"


def test_pid_law_term_by_term():
    # errors 1 then 3 (cm): P = kp * 3, I = ki * (1 + 3) * dt, D = kd * (3 - 1) / dt, E = ke * enc
    pid = Pid(kp=2.0, ki=5.0, kd=0.1, ke=0.5, dt=0.02)
    pid(np.array([12.0, 11.0, 0.0]))
    command = pid(np.array([12.0, 9.0, 4.0]))
    assert command == pytest.approx(2.0 * 3 + 5.0 * 4 * 0.02 + 0.1 * 2 / 0.02 + 0.5 * 4)
    pid.reset()
    assert pid(np.array([12.0, 11.0, 0.0])) == pytest.approx(2.0 * 1 + 5.0 * 0.02)


def test_pid_command_is_clamped_and_bad_input_is_refused():
    assert Pid()(np.array([40.0, 0.0, 0.0])) == 70.0
    assert Pid()(np.array([0.0, 40.0, 0.0])) == -70.0
    with pytest.raises(ValueError, match="3 finite numbers"):
        Pid()(np.array([1.0, math.nan, 0.0]))
    with pytest.raises(ValueError, match="kp"):
        Pid(kp=math.inf)
    with pytest.raises(ValueError, match="ki must be a real number"):
        Pid(ki="100")


def test_pid_balances_normal_robots_and_p_alone_does_not():
    assert evaluate(Pid(), ROBOT, range(5)).success_count == 5
    assert evaluate(Pid(ki=0.0, kd=0.0, ke=0.0), ROBOT, range(5)).success_count == 0


def test_expert_copes_with_the_harder_robot():
    assert evaluate(Pid(), ROBOT, range(10), harder=True).success_count == 10
