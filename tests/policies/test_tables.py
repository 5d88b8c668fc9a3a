"""The greedy policy of a Q table, and its file."""

import numpy as np
import pytest

from sbrlib.policies.discretisers import ReportFourStates
from sbrlib.policies.tables import TablePolicy


def obs(ball):
    """BallChase-v0's absolute observation: the robot at the origin facing +x, a still ball."""
    return np.array([0.0, 0.0, 0.0, *ball, 0.0, 0.0], dtype=np.float32)


def test_table_policy_is_greedy_first_on_ties_and_round_trips(tmp_path):
    d = ReportFourStates()
    q = np.zeros((4, 27))
    q[0, 11] = 1.0
    q[2, [5, 7]] = 2.0
    policy = TablePolicy(q, d)
    assert policy(obs(ball=(1.0, 0.0))) == 11
    assert policy(obs(ball=(0.0, 1.0))) == 5
    assert policy(obs(ball=(-1.0, 0.0))) == 0
    policy.save(tmp_path / "t.npz", episodes=3)
    loaded = TablePolicy.load(tmp_path / "t.npz")
    np.testing.assert_array_equal(loaded.q, q)
    assert loaded.discretiser.spec() == d.spec() and loaded.metadata == {"episodes": 3}
    with pytest.raises(ValueError, match="shape"):
        TablePolicy(np.zeros((5, 27)), d)
    with pytest.raises(FileNotFoundError):
        TablePolicy.load(tmp_path / "missing.npz")
