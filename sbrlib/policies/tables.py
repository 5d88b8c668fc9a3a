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

from sbrlib.core.validation import require_finite
from sbrlib.policies.discretisers import from_spec


class TablePolicy:
    """``policy(observation) -> action index``: the greedy action of a Q table,
    ``argmax_a Q[discretiser(observation), a]`` (the first on ties).

    Args:
        q: finite float array (n_states, n_actions).
        discretiser: observation -> state index, with ``n_states`` rows of ``q``.

    Raises:
        ValueError: a table of another shape, or one holding NaN or infinity (whose argmax
            would be an arbitrary action); (when called) an observation the discretiser refuses.
    """

    def __init__(self, q, discretiser):
        n_states = getattr(discretiser, "n_states", None)
        if not callable(discretiser) or not isinstance(n_states, int):
            raise ValueError(f"the discretiser must be a callable with an int n_states, got "
                             f"{discretiser!r}")
        self.q = require_finite("the Q table", q, (n_states, None))
        if self.q.shape[1] < 1:
            raise ValueError("the Q table needs at least one action (column)")
        self.discretiser = discretiser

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
        """A policy saved by :meth:`save`; its ``metadata`` dict is kept as an attribute.

        Raises:
            FileNotFoundError: no file at ``path``.
            ValueError: anything but a complete table written by :meth:`save`: an empty,
                truncated or damaged file, another kind of file, a spec no discretiser takes, a
                table of the wrong shape or with NaN or infinite values (the message says which).
        """
        if not Path(path).is_file():
            raise FileNotFoundError(f"no Q table at {path}")
        try:
            with np.load(path, allow_pickle=False) as data:
                if not {"q", "spec"} <= set(data.files):
                    raise ValueError("not a saved TablePolicy (needs q and spec)")
                q, spec = data["q"], json.loads(str(data["spec"]))
                metadata = json.loads(str(data["metadata"])) if "metadata" in data.files else {}
            if not isinstance(metadata, dict):
                raise ValueError(f"its metadata is not a dict: {metadata!r}"[:200])
            policy = cls(q, from_spec(spec))
        except Exception as error:  # numpy, zipfile, zlib and json each fail their own way
            raise ValueError(f"{path}: cannot read this Q table, the file is empty, truncated, "
                             f"damaged or not one written by TablePolicy.save "
                             f"({type(error).__name__}: {error}); retrain it (see the README's "
                             "`make models`)") from None
        policy.metadata = metadata
        return policy
