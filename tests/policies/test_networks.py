"""Net: shapes, log-probabilities, and checkpoints that fail loudly when they do not fit."""

import math

import pytest
import torch

from sbrlib.policies.networks import Net, QNet, read_checkpoint


def test_outputs_are_log_probabilities():
    torch.manual_seed(0)
    net = Net(4, 21, hidden_size=16)
    out = net(torch.randn(5, 4))
    assert out.shape == (5, 21)
    torch.testing.assert_close(out.exp().sum(dim=1), torch.ones(5))


def test_layer_structure_and_parameter_count():
    net = Net(4, 21, hidden_size=16, hidden_layers=2)
    kinds = [type(m).__name__ for m in net.layers]
    assert kinds == ["Linear", "ReLU", "Linear", "ReLU", "Linear", "LogSoftmax"]
    # (4*16 + 16) + (16*16 + 16) + (16*21 + 21) worked out by hand
    assert sum(p.numel() for p in net.parameters()) == 80 + 272 + 357


def test_untrained_net_is_near_uniform():
    # a fresh net's NLL is close to ln(number of actions): the start of every loss curve
    torch.manual_seed(0)
    net = Net(4, 21)
    loss = torch.nn.NLLLoss()(net(torch.randn(256, 4)), torch.randint(0, 21, (256,)))
    assert abs(loss.item() - math.log(21)) < 0.3


def test_save_load_round_trip(tmp_path):
    torch.manual_seed(0)
    net = Net(4, 7, hidden_size=8)
    path = tmp_path / "sub" / "net.pt"
    net.save(path)
    other = Net(4, 7, hidden_size=8).load(path)
    x = torch.randn(3, 4)
    torch.testing.assert_close(net(x), other(x))
    rebuilt = Net.from_checkpoint(path)
    torch.testing.assert_close(net(x), rebuilt(x))
    assert len(rebuilt.layers) == len(net.layers)


def test_same_weights_compares_every_weight_bit_for_bit():
    torch.manual_seed(0)
    a = Net(4, 23, hidden_size=8)
    b = Net(4, 23, hidden_size=8)
    b.load_state_dict(a.state_dict())
    assert a.same_weights(b)
    with torch.no_grad():
        b.layers[0].bias[0] += 1e-3  # one weight changed
    assert not a.same_weights(b)
    assert not a.same_weights(Net(4, 23, hidden_size=9))


def test_missing_checkpoint(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint at"):
        Net(4, 7).load(tmp_path / "nothing.pt")


def test_checkpoint_of_another_shape_names_the_layer(tmp_path):
    Net(4, 7, hidden_size=8).save(tmp_path / "net.pt")
    with pytest.raises(ValueError, match=r"layers.0.weight has shape \(8, 4\).*\(8, 3\)"):
        Net(3, 7, hidden_size=8).load(tmp_path / "net.pt")
    with pytest.raises(ValueError, match="checkpoint has layers"):
        Net(4, 7, hidden_size=8, hidden_layers=3).load(tmp_path / "net.pt")


def test_a_file_that_is_not_a_state_dict(tmp_path):
    torch.save([1, 2, 3], tmp_path / "list.pt")
    with pytest.raises(ValueError, match="not a state dict"):
        Net(4, 7).load(tmp_path / "list.pt")


def test_log_probabilities_at_a_temperature():
    # logits (0, ln 2) -> p = (1/3, 2/3); at temperature 2: softmax(0, ln 2 / 2) = 1/(1+sqrt 2)...
    net = Net(1, 2, hidden_size=1, hidden_layers=1)
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
        net.layers[-2].bias[1] = math.log(2)
    x = torch.zeros(1, 1)
    torch.testing.assert_close(net.log_probabilities(x).exp(), torch.tensor([[1 / 3, 2 / 3]]))
    warm = net.log_probabilities(x, temperature=2.0).exp()
    torch.testing.assert_close(warm, torch.tensor([[1, math.sqrt(2)]]) / (1 + math.sqrt(2)))
    assert net.in_size == 1 and net.out_size == 2
    with pytest.raises(ValueError, match="temperature"):
        net.log_probabilities(x, temperature=0.0)


@pytest.fixture
def checkpoint(tmp_path):
    torch.manual_seed(0)
    path = tmp_path / "net.pt"
    Net(4, 7, hidden_size=8).save(path)
    return path


@pytest.mark.parametrize("damage", ["empty", "truncated", "garbage"])
def test_a_damaged_file_is_named_and_loads_nothing(checkpoint, damage):
    data = checkpoint.read_bytes()
    checkpoint.write_bytes({"empty": b"", "truncated": data[:len(data) // 2],
                            "garbage": b"not a checkpoint at all"}[damage])
    net = Net(4, 7, hidden_size=8)
    before = {k: v.clone() for k, v in net.state_dict().items()}
    for load in (Net.from_checkpoint, net.load):
        with pytest.raises(ValueError, match=f"{checkpoint.name}: cannot read this checkpoint"):
            load(checkpoint)
    assert all(torch.equal(before[k], v) for k, v in net.state_dict().items())


def test_extra_or_odd_keys_are_refused(checkpoint):
    state = torch.load(checkpoint, weights_only=True)
    torch.save(state | {"layers.9.weight": torch.zeros(3, 3)}, checkpoint)
    with pytest.raises(ValueError, match="do not chain|checkpoint has layers"):
        Net.from_checkpoint(checkpoint)
    torch.save(state | {"extra": torch.zeros(1)}, checkpoint)
    with pytest.raises(ValueError, match=r"keys \['extra'\] are not layers"):
        Net.from_checkpoint(checkpoint)


def test_wrong_sizes_are_found_at_load_time(checkpoint):
    with pytest.raises(ValueError, match="has 4 inputs, 3 are needed"):
        Net.from_checkpoint(checkpoint, in_size=3)
    with pytest.raises(ValueError, match="has 7 outputs, 23 are needed"):
        Net.from_checkpoint(checkpoint, out_size=23)
    assert Net.from_checkpoint(checkpoint, in_size=4, out_size=7).out_size == 7


def test_nan_weights_are_refused(checkpoint):
    state = torch.load(checkpoint, weights_only=True)
    torch.save({k: torch.full_like(v, math.nan) for k, v in state.items()}, checkpoint)
    with pytest.raises(ValueError, match="NaN, infinite or non-float"):
        read_checkpoint(checkpoint)


@pytest.mark.parametrize("kwargs", [{"in_size": 0}, {"out_size": 1}, {"hidden_size": 2.5}])
def test_bad_sizes(kwargs):
    sizes = {"in_size": 4, "out_size": 7, "hidden_size": 8} | kwargs
    with pytest.raises(ValueError, match="must be an integer"):
        Net(**sizes)


def test_qnet_outputs_plain_q_values_and_round_trips(tmp_path):
    from sbrlib.policies.networks import QNet

    torch.manual_seed(0)
    net = QNet(4, 2, hidden_size=8, hidden_layers=2)
    assert [type(m).__name__ for m in net.layers] == ["Linear", "ReLU", "Linear", "ReLU",
                                                      "Linear"]
    assert net.in_size == 4 and net.out_size == 2
    with torch.no_grad():
        net.layers[-1].bias.fill_(100.0)  # Q-values are any numbers: no softmax squashes them
    assert net(torch.randn(3, 4)).min() > 50
    net.save(tmp_path / "q.pt")
    rebuilt = QNet.from_checkpoint(tmp_path / "q.pt", in_size=4, out_size=2)
    assert isinstance(rebuilt, QNet) and rebuilt.same_weights(net)
    with pytest.raises(ValueError, match="has 2 outputs, 3 are needed"):
        QNet.from_checkpoint(tmp_path / "q.pt", out_size=3)


def test_seeded_weights_are_the_seeds_and_leave_the_global_generator_alone():
    from sbrlib.policies.networks import seeded_weights

    torch.manual_seed(123)
    before = torch.random.get_rng_state()
    with seeded_weights(4):
        inside = torch.rand(3)
    assert torch.equal(torch.random.get_rng_state(), before)
    torch.manual_seed(4)
    assert torch.equal(inside, torch.rand(3))  # the draws of a generator seeded with 4
    torch.manual_seed(4)
    by_hand = Net(4, 3, 8, 1)
    assert Net(4, 3, 8, 1, seed=4).same_weights(by_hand)
    assert not Net(4, 3, 8, 1, seed=5).same_weights(by_hand)
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        Net(4, 3, seed=-1)


@pytest.mark.parametrize("net", [Net(4, 23, 32, 2, seed=0), Net(4, 2, 4, 1, seed=1),
                                 QNet(4, 2, 64, 2, seed=2)], ids=["net", "small net", "qnet"])
def test_the_written_out_forward_is_the_layers_bit_for_bit(net):
    generator = torch.Generator().manual_seed(0)
    with torch.no_grad():
        for rows in (1, 3, 16, 100):
            inputs = torch.randn(rows, 4, generator=generator)
            assert torch.equal(net(inputs), net.layers(inputs))
            assert torch.equal(net(inputs[0]), net.layers(inputs[0]))  # one input, (4,)
    # and gradients flow through it as through the layers
    inputs = torch.randn(5, 4, generator=generator)
    net(inputs).sum().backward()
    mine = [p.grad.clone() for p in net.parameters()]
    net.zero_grad()
    net.layers(inputs).sum().backward()
    assert all(torch.equal(a, p.grad) for a, p in zip(mine, net.parameters(), strict=True))


class _ThreeLayers(torch.nn.Module):
    """A student's network: its own layer names, ReLUs between, a log-softmax out."""

    def __init__(self, activation=torch.relu, hidden_out=None):
        super().__init__()
        self.first, self.second = torch.nn.Linear(4, 8), torch.nn.Linear(8, hidden_out or 8)
        self.out = torch.nn.Linear(hidden_out or 8, 5)
        self.activation = activation

    def forward(self, x):
        x = self.activation(self.second(self.activation(self.first(x))))
        return torch.log_softmax(self.out(x), dim=-1)


def test_a_net_of_a_module_has_its_weights_and_its_outputs(tmp_path):
    torch.manual_seed(3)
    module = _ThreeLayers()
    copy = Net.of_module(module)
    assert (copy.in_size, copy.out_size, copy.hidden_size, copy.hidden_layers) == (4, 5, 8, 2)
    assert torch.equal(copy.layers[2].weight, module.second.weight)  # (Linear, ReLU, Linear ...)
    inputs = torch.randn(7, 4)
    torch.testing.assert_close(copy(inputs), module(inputs))
    copy.save(tmp_path / "student.pt")
    assert Net.from_checkpoint(tmp_path / "student.pt").same_weights(copy)
    net = Net(4, 5, 16, 3, seed=2)
    assert Net.of_module(net).same_weights(net)


@pytest.mark.parametrize("module, message", [
    (_ThreeLayers(activation=torch.tanh), "outputs differ"),
    (_ThreeLayers(hidden_out=6), "do not chain into equal-width"),
    (torch.nn.Linear(4, 5), "do not chain"),
])
def test_a_module_that_computes_something_else_is_refused(module, message):
    with pytest.raises(ValueError, match=message):
        Net.of_module(module)
