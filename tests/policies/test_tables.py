"""The greedy policy of a Q table, and its file."""

import numpy as np
import pytest

from sbrlib.policies.discretisers import BallQuadrant
from sbrlib.policies.tables import TablePolicy


def obs(ball):
    """BallChase-v0's absolute observation: the robot at the origin facing +x, a still ball."""
    return np.array([0.0, 0.0, 0.0, *ball, 0.0, 0.0], dtype=np.float32)


def test_table_policy_is_greedy_first_on_ties_and_round_trips(tmp_path):
    d = BallQuadrant()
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


def test_a_table_of_nan_or_a_damaged_file_is_refused(tmp_path):
    d = BallQuadrant()
    q = np.zeros((4, 27))
    q[1, 3] = np.nan  # argmax of a NaN row is action 0 whatever the table says
    with pytest.raises(ValueError, match="the Q table must be finite"):
        TablePolicy(q, d)
    path = tmp_path / "t.npz"
    TablePolicy(np.zeros((4, 27)), d).save(path)
    whole = path.read_bytes()
    middle = len(whole) // 2  # inside the compressed table: its CRC no longer matches
    for damaged in (b"", whole[:100], whole[:middle] + b"\xff" * 16 + whole[middle + 16:],
                    b"PK\x03\x04junk"):
        path.write_bytes(damaged)
        with pytest.raises(ValueError, match="cannot read this Q table"):
            TablePolicy.load(path)
    np.savez(path, q=q, spec='{"kind": "BallQuadrant"}')
    with pytest.raises(ValueError, match="must be finite"):
        TablePolicy.load(path)
    np.savez(path, q=np.zeros((4, 27)), spec='{"kind": "BallQuadrant", "sides": 5}')
    with pytest.raises(ValueError, match="cannot be made from"):
        TablePolicy.load(path)


def test_a_nan_observation_is_refused():
    policy = TablePolicy(np.zeros((4, 27)), BallQuadrant())
    with pytest.raises(ValueError, match="7 finite numbers"):
        policy(np.array([0.0, 0.0, np.nan, 1.0, 0.0, 0.0, 0.0]))
