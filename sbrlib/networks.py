"""The policy network: a small MLP that scores every motor command of the discrete action set."""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn


class Net(nn.Module):
    """An MLP with ReLU hidden layers and a log-softmax output.

    Args:
        in_size: number of input features.
        out_size: number of discrete actions.
        hidden_size: width of each hidden layer.
        hidden_layers: number of hidden layers (at least 1).

    ``forward`` maps features of shape (batch, in_size) to log-probabilities of shape
    (batch, out_size); ``exp`` of a row sums to 1.
    """

    def __init__(self, in_size: int, out_size: int, hidden_size: int = 64, hidden_layers: int = 2):
        super().__init__()
        for name, value, least in (("in_size", in_size, 1), ("out_size", out_size, 2),
                                   ("hidden_size", hidden_size, 1),
                                   ("hidden_layers", hidden_layers, 1)):
            if not isinstance(value, int) or value < least:
                raise ValueError(f"{name} must be an integer >= {least}, got {value!r}")
        widths = [in_size] + [hidden_size] * hidden_layers
        layers: list[nn.Module] = []
        for width_in, width_out in zip(widths[:-1], widths[1:], strict=True):
            layers += [nn.Linear(width_in, width_out), nn.ReLU()]
        layers += [nn.Linear(hidden_size, out_size), nn.LogSoftmax(dim=-1)]
        self.layers = nn.Sequential(*layers)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.layers(features)

    def same_weights(self, other: Net) -> bool:
        """True if ``other`` has exactly this network's layers and weights (bit for bit)."""
        mine, theirs = self.state_dict(), other.state_dict()
        return mine.keys() == theirs.keys() and all(
            mine[k].shape == theirs[k].shape and torch.equal(mine[k], theirs[k]) for k in mine)

    def save(self, path) -> None:
        """Write the state dict to ``path`` (parent folders are created)."""
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        torch.save(self.state_dict(), path)

    def load(self, path) -> Net:
        """Load a state dict written by :meth:`save` into this network; returns self.

        Raises:
            FileNotFoundError: no file at ``path``.
            ValueError: the checkpoint's layers do not have this network's shapes.
        """
        state = _read_state_dict(path)
        mine = self.state_dict()
        if state.keys() != mine.keys():
            raise ValueError(f"{path}: checkpoint has layers {sorted(state)}, this network has "
                             f"{sorted(mine)}; build the Net with the checkpoint's sizes "
                             "(Net.from_checkpoint does that)")
        for key, tensor in state.items():
            if tensor.shape != mine[key].shape:
                raise ValueError(f"{path}: checkpoint layer {key} has shape "
                                 f"{tuple(tensor.shape)}, this network's has "
                                 f"{tuple(mine[key].shape)}")
        self.load_state_dict(state)
        return self

    @classmethod
    def from_checkpoint(cls, path) -> Net:
        """A network with the sizes of the checkpoint at ``path``, its weights loaded."""
        state = _read_state_dict(path)
        weights = [state[k] for k in sorted(state, key=_layer_order) if k.endswith("weight")]
        if len(weights) < 2:
            raise ValueError(f"{path}: not a Net checkpoint (needs at least two linear layers)")
        net = cls(in_size=weights[0].shape[1], out_size=weights[-1].shape[0],
                  hidden_size=weights[0].shape[0], hidden_layers=len(weights) - 1)
        return net.load(path)


def _layer_order(key: str) -> int:
    return int(key.split(".")[1])


def _read_state_dict(path) -> dict[str, torch.Tensor]:
    if not Path(path).is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    state = torch.load(path, map_location="cpu", weights_only=True)
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise ValueError(f"{path}: not a state dict of tensors")
    return state
