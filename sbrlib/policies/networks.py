"""Small MLPs and their checkpoints: the policy network ``Net`` of the homework, and ``QNet``, the
Q-network of DQN (:mod:`sbrlib.learners.dqn`).

A network maps inputs of shape (batch, in_size), or one input of shape (in_size,), through
``hidden_layers`` ReLU layers of width ``hidden_size`` to ``out_size`` outputs. Checkpoints are
state dicts written by :meth:`MLP.save`; reading one refuses, with a ``ValueError`` that names the
file and what is wrong, anything that is not a complete checkpoint of finite weights of the
expected sizes, before a single weight is changed.

Seeding, the course's one way: ``Net(..., seed=s)`` draws its first weights inside
``seeded_weights(s)``, from torch's generator seeded with ``s``, and leaves the global generator as
it was; any other module is built the same way inside ``with seeded_weights(s):``. Without a seed
the weights come from the global generator, as for any torch module. Random draws during
training come from a ``torch.Generator`` of their own.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import torch
from torch import nn
from torch.nn import functional

from sbrlib.core.validation import require_count, require_number

_KEY = re.compile(r"layers\.(\d+)\.(weight|bias)")


@contextmanager
def seeded_weights(seed: int) -> Iterator[None]:
    """Inside, torch's global generator is seeded with ``seed`` (an integer >= 0); after, it is
    as it was before, so building a network here changes no other draw.

    Raises:
        ValueError: a seed that is not an integer >= 0.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(require_count("seed", seed, least=0))
        yield


class MLP(nn.Module):
    """in_size -> hidden_layers x (Linear, ReLU) of hidden_size -> Linear to out_size.

    Subclasses may append an output module without weights (``output``, e.g. a log-softmax).
    ``seed`` (an integer >= 0, or None) seeds the first weights; see the module docstring.

    Raises:
        ValueError: a size that is not a positive integer (out_size at least 2), or a bad seed.
    """

    output: type[nn.Module] | None = None

    def __init__(self, in_size: int, out_size: int, hidden_size: int = 64, hidden_layers: int = 2,
                 *, seed: int | None = None):
        super().__init__()
        self.in_size = require_count("in_size", in_size)
        self.out_size = require_count("out_size", out_size, least=2)
        self.hidden_size = require_count("hidden_size", hidden_size)
        self.hidden_layers = require_count("hidden_layers", hidden_layers)
        if seed is None:
            self.layers = self._new_layers()
        else:
            with seeded_weights(seed):
                self.layers = self._new_layers()
        self._linears = tuple(layer for layer in self.layers if isinstance(layer, nn.Linear))
        self._outputs = tuple(self.layers)[2 * self.hidden_layers + 1:]  # after the last Linear

    def _new_layers(self) -> nn.Sequential:
        """The layers, their first weights drawn from torch's global generator."""
        widths = [self.in_size] + [self.hidden_size] * self.hidden_layers
        layers: list[nn.Module] = []
        for width_in, width_out in zip(widths[:-1], widths[1:], strict=True):
            layers += [nn.Linear(width_in, width_out), nn.ReLU()]
        layers.append(nn.Linear(self.hidden_size, self.out_size))
        if self.output is not None:
            layers.append(self.output(dim=-1))
        return nn.Sequential(*layers)

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        """``self.layers(inputs)``, the same numbers, its arithmetic written out: nn.Module's
        call machinery (hooks, which these layers do not have) and attribute lookup (so the
        weights are read from the layers' parameter dicts) would take 60% more time for the
        few rows a policy acts on."""
        *hidden, last = self._linears
        for linear in hidden:
            weights = linear._parameters
            inputs = torch.relu(functional.linear(inputs, weights["weight"], weights["bias"]))
        weights = last._parameters
        outputs = functional.linear(inputs, weights["weight"], weights["bias"])
        for module in self._outputs:  # the output module, if any (weightless)
            outputs = module.forward(outputs)
        return outputs

    def same_weights(self, other: MLP) -> bool:
        """True if ``other`` has exactly this network's layers and weights (bit for bit)."""
        mine, theirs = self.state_dict(), other.state_dict()
        return mine.keys() == theirs.keys() and all(
            mine[k].shape == theirs[k].shape and torch.equal(mine[k], theirs[k]) for k in mine)

    def save(self, path) -> None:
        """Write the state dict to ``path`` (parent folders are created)."""
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        torch.save(self.state_dict(), path)

    def load(self, path) -> MLP:
        """Load a checkpoint written by :meth:`save` into this network; returns self.

        Raises:
            FileNotFoundError: no file at ``path``.
            ValueError: not a readable checkpoint of this network's layers and shapes, or a
                weight that is NaN or infinite (nothing is loaded).
        """
        return self._load_state(read_checkpoint(path), path)

    def _load_state(self, state: dict[str, torch.Tensor], path) -> MLP:
        """Load ``state`` (read from ``path``) after checking its layers and shapes."""
        mine = self.state_dict()
        if state.keys() != mine.keys():
            raise ValueError(f"{path}: checkpoint has layers {sorted(state)}, this network has "
                             f"{sorted(mine)}; build the network with the checkpoint's sizes "
                             f"({type(self).__name__}.from_checkpoint does that)")
        for key, tensor in state.items():
            if tensor.shape != mine[key].shape:
                raise ValueError(f"{path}: checkpoint layer {key} has shape "
                                 f"{tuple(tensor.shape)}, this network's has "
                                 f"{tuple(mine[key].shape)}")
        self.load_state_dict(state)
        return self

    @classmethod
    def from_checkpoint(cls, path, in_size: int | None = None,
                        out_size: int | None = None) -> MLP:
        """A network with the sizes of the checkpoint at ``path``, its weights loaded.

        ``in_size`` and ``out_size``, if given, are the sizes the caller needs.

        Raises:
            FileNotFoundError: no file at ``path``.
            ValueError: see :meth:`load`; also layers that do not chain into an MLP, or sizes
                other than the ones asked for.
        """
        state = read_checkpoint(path)
        indices = sorted({int(_KEY.fullmatch(key).group(1)) for key in state})
        weights = [state[f"layers.{i}.weight"] for i in indices if f"layers.{i}.weight" in state]
        if len(weights) < 2 or any(w.ndim != 2 for w in weights):
            raise ValueError(f"{path}: not an MLP checkpoint (needs at least two linear layers)")
        hidden = {w.shape[0] for w in weights[:-1]}
        if len(hidden) != 1 or any(a.shape[0] != b.shape[1] for a, b in
                                   zip(weights[:-1], weights[1:], strict=True)):
            raise ValueError(f"{path}: the layers' shapes {[tuple(w.shape) for w in weights]} do "
                             "not chain into equal-width hidden layers")
        net = cls(in_size=weights[0].shape[1], out_size=weights[-1].shape[0],
                  hidden_size=weights[0].shape[0], hidden_layers=len(weights) - 1)
        for name, wanted, found in (("inputs", in_size, net.in_size),
                                    ("outputs", out_size, net.out_size)):
            if wanted is not None and wanted != found:
                raise ValueError(f"{path}: the checkpoint's network has {found} {name}, "
                                 f"{wanted} are needed here")
        return net._load_state(state, path)  # the file read once


class Net(MLP):
    """The homework's policy network: an MLP ending in a log-softmax.

    ``forward`` maps features of shape (batch, in_size) to log-probabilities of shape
    (batch, out_size) over the discrete actions; ``exp`` of a row sums to 1.

    Args:
        in_size: number of input features.
        out_size: number of discrete actions (at least 2).
        hidden_size: width of each hidden layer.
        hidden_layers: number of hidden layers (at least 1).
    """

    output = nn.LogSoftmax

    def log_probabilities(self, inputs: torch.Tensor, temperature: float = 1.0) -> torch.Tensor:
        """log pi(. | s) at a sampling temperature: log_softmax(log p_net / temperature), shape
        (..., out_size). Temperature 1 is the network's own distribution.

        Raises:
            ValueError: temperature is not a positive number.
        """
        temperature = require_number("temperature", temperature, 0.0, include_low=False)
        scores = self(inputs) if temperature == 1.0 else self(inputs) / temperature  # (exact)
        return torch.log_softmax(scores, dim=-1)


    @classmethod
    def of_module(cls, module: nn.Module) -> Net:
        """A Net with the weights of ``module``, any torch module that computes what a Net does:
        its ``nn.Linear`` layers, in the order it defines them, with a ReLU after each but the
        last and a log-softmax out (the homework's ``Net``, a student's ``StudentNet``). The
        copy's checkpoint (:meth:`save`) then holds the module's weights alone, readable without
        its code.

        Raises:
            ValueError: the module's linear layers do not chain into equal-width hidden layers,
                or its outputs differ from the copy's on random inputs (it computes something
                else: another activation, a layer used twice, ...).
        """
        linears = [layer for layer in module.modules() if isinstance(layer, nn.Linear)]
        shapes = [tuple(layer.weight.shape) for layer in linears]
        if len(linears) < 2 or any(layer.bias is None for layer in linears) or \
                len({rows for rows, _ in shapes[:-1]}) != 1 or \
                any(a[0] != b[1] for a, b in zip(shapes[:-1], shapes[1:], strict=True)):
            raise ValueError(f"the network's linear layers (out, in) {shapes} do not chain into "
                             "equal-width hidden layers with biases")
        copy = cls(shapes[0][1], shapes[-1][0], shapes[0][0], len(linears) - 1)
        with torch.no_grad():
            for mine, theirs in zip(copy._linears, linears, strict=True):
                mine.weight.copy_(theirs.weight)
                mine.bias.copy_(theirs.bias)
            inputs = torch.randn(256, copy.in_size, generator=torch.Generator().manual_seed(0))
            gap = float((copy(inputs) - module(inputs)).abs().max())
        if not gap <= 1e-4:
            raise ValueError(f"the network's outputs differ from those of its linear layers with "
                             f"ReLUs between and a log-softmax out, by up to {gap:.3g}: it must "
                             "compute exactly that to be saved as weights alone")
        return copy


class QNet(MLP):
    """DQN's Q-network: an MLP with a plain linear output, one estimated return Q(s, a) per action.

    ``forward`` maps observations of shape (batch, in_size) to Q-values of shape
    (batch, out_size). A Q-value is any real number (CartPole-v1's discounted returns approach
    1 / (1 - gamma) = 100 for gamma = 0.99), so it passes through no softmax. Same arguments as
    :class:`Net`; its checkpoints have the same keys, so what a file holds is said by the model
    that ships it (:mod:`sbrlib.course.maintainer.shipped`).
    """


def read_checkpoint(path) -> dict[str, torch.Tensor]:
    """The state dict at ``path``: keys ``layers.<i>.weight|bias``, finite float tensors.

    Raises:
        FileNotFoundError: no file at ``path``.
        ValueError: the file is empty, truncated or not a checkpoint; a key of another form; a
            weight that is not a finite float.
    """
    if not Path(path).is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as error:  # torch's unpickler of damaged bytes fails in many ways
        raise ValueError(f"{path}: cannot read this checkpoint, the file is empty, truncated or "
                         f"not a torch checkpoint ({type(error).__name__}: {error}); retrain it "
                         "(see the README's `make models`)") from None
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise ValueError(f"{path}: not a state dict of tensors")
    odd = sorted(key for key in state if not _KEY.fullmatch(str(key)))
    if odd:
        raise ValueError(f"{path}: keys {odd[:3]} are not layers.<index>.weight or .bias; "
                         "this is not a checkpoint written by sbrlib")
    for key, tensor in state.items():
        if not tensor.is_floating_point() or not bool(torch.isfinite(tensor).all()):
            raise ValueError(f"{path}: layer {key} holds NaN, infinite or non-float weights")
    return state
