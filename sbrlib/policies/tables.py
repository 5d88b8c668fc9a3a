"""Table policies: the greedy policy of a Q table over a discretiser's states, and its file.

A :class:`TablePolicy` takes the action with the largest Q value in the discretised state
(:mod:`sbrlib.policies.discretisers`); it is what tabular Q-learning
(:mod:`sbrlib.learners.qlearning`) returns and what ``sbrlib.load_policy("ballchase-fixed")``
loads.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from sbrlib.policies.discretisers import from_spec


class TablePolicy:
    """``policy(observation) -> action index``: the greedy action of a Q table,
    ``argmax_a Q[discretiser(observation), a]`` (the first on ties).

    Args:
        q: float array (n_states, n_actions).
        discretiser: observation -> state index, with ``n_states`` rows of ``q``.
    """

    def __init__(self, q, discretiser):
        q = np.asarray(q, dtype=float)
        if q.ndim != 2 or q.shape[0] != discretiser.n_states:
            raise ValueError(f"the Q table must have shape (n_states = {discretiser.n_states}, "
                             f"n_actions), got {q.shape}")
        self.q, self.discretiser = q, discretiser

    def __call__(self, observation) -> int:
        return int(np.argmax(self.q[self.discretiser(observation)]))

    def save(self, path, **metadata) -> None:
        """Write the table, the discretiser's spec and any JSON-able ``metadata`` to ``path``
        (.npz)."""
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, q=self.q, spec=json.dumps(self.discretiser.spec()),
                            metadata=json.dumps(metadata))

    @classmethod
    def load(cls, path) -> TablePolicy:
        """A policy saved by :meth:`save`; its ``metadata`` dict is kept as an attribute."""
        if not Path(path).is_file():
            raise FileNotFoundError(f"no Q table at {path}")
        with np.load(path, allow_pickle=False) as data:
            if not {"q", "spec"} <= set(data.files):
                raise ValueError(f"{path}: not a saved TablePolicy (needs q and spec)")
            policy = cls(data["q"], from_spec(json.loads(str(data["spec"]))))
            policy.metadata = json.loads(str(data["metadata"])) if "metadata" in data.files \
                else {}
        return policy
