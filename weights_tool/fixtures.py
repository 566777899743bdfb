"""Writes the PyTorch parity fixtures for the C++ neural runtime (tests/nn_*.cpp) and the
benchmark's reference models (bench/models/).

    /usr/bin/python3 -m weights_tool.fixtures            # both
    /usr/bin/python3 -m weights_tool.fixtures --only tests

Every fixture is a frethand model file (docs/model_format.md): layer fixtures are tensor
containers holding the weights under PyTorch's names plus the input and PyTorch's output;
network fixtures are a real network file plus a container with inputs and outputs.
Deterministic: fixed seeds, one thread, float32.
"""

import argparse
import os

import torch
from torch import nn

from weights_tool import model_file as mf
from weights_tool import network as netmod

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def _named(module, prefix=""):
    return {prefix + k: v.detach().clone() for k, v in module.state_dict().items()}


def activations(out):
    x = torch.linspace(-12.0, 12.0, 4801)
    tensors = {"x": x, "relu": torch.relu(x), "elu": nn.functional.elu(x), "tanh": torch.tanh(x),
               "sigmoid": torch.sigmoid(x)}
    mf.write(os.path.join(out, "activations.fhm"), tensors)


def dense(out):
    layer = nn.Linear(37, 19)
    x = torch.randn(5, 37)
    tensors = _named(layer)
    tensors.update(x=x, y=layer(x))
    mf.write(os.path.join(out, "dense.fhm"), tensors)


def recurrent(out, cls, name, inputs=7, hidden=11, steps=9, batch=3):
    rnn = cls(inputs, hidden, num_layers=3, batch_first=True)
    x = torch.randn(batch, steps, inputs)
    y, state = rnn(x)
    tensors = _named(rnn)
    tensors.update(x=x, y=y)
    if cls is nn.LSTM:
        tensors.update(h_n=state[0], c_n=state[1])
    else:
        tensors.update(h_n=state)
    mf.write(os.path.join(out, name + ".fhm"), tensors)


def rdb(out):
    block = netmod.ResidualDenseBlock(24, 3, 8, nn.ELU())
    x = torch.randn(4, 24)
    tensors = _named(block)
    tensors.update(x=x, y=block(x))
    mf.write(os.path.join(out, "rdb.fhm"), tensors)


def random_network(arch, scale_stats=True):
    net = netmod.Network(arch).eval()
    a = net.arch
    if scale_stats:  # non-trivial normalisation so that the C++ side must apply it
        for name, buf in net.norm.named_buffers():
            if name.endswith("_mean"):
                buf.copy_(0.1 * torch.randn_like(buf))
            else:
                buf.copy_(0.5 + torch.rand_like(buf))
    return net, a


def random_inputs(a, batch):
    goals = torch.randn(batch, a.n_goal_frames, a.goal_features) * 0.3
    goals[goals.abs() < 0.3] = 0.0  # sparse, as real goal features are
    if a.variant == netmod.NOTES_ONLY:
        return {"goals": goals}
    return {"goals": goals, "tips": torch.randn(batch, a.tip_features) * 0.1,
            "wrist": torch.randn(batch, a.n_motion_frames, a.wrist_features),
            "fingers": torch.randn(batch, a.n_motion_frames, a.finger_features)}


def network_fixture(out, name, arch, dtypes=(mf.FP32,), batch=4):
    net, a = random_network(arch)
    inputs = random_inputs(a, batch)
    with torch.no_grad():
        reference = net(**inputs)
        for dtype in dtypes:
            suffix = {mf.FP32: "", mf.FP16: "_fp16", mf.BF16: "_bf16"}[dtype]
            mf.write_network(os.path.join(out, f"network_{name}{suffix}.fhm"), net, dtype)
            # PyTorch's output with the weights exactly as stored: the C++ runtime must match it
            # to 1e-5; "reference" (full fp32 weights) shows the storage error itself.
            stored = netmod.Network(a).eval()
            stored.load_state_dict({k: (v if k.startswith(("norm.", "limits.")) else
                                        mf.stored_values(v, dtype))
                                    for k, v in net.state_dict().items()})
            io = dict(inputs)
            io.update(expected=stored(**inputs), reference=reference)
            mf.write(os.path.join(out, f"network_{name}{suffix}_io.fhm"), io)


SMALL = dict(n_goal_frames=4, n_motion_frames=5, goal_width1=20, goal_width2=10, tip_width1=8,
             tip_width2=6, rnn_layers=3, wrist_hidden=6, wrist_width=7, finger_hidden=9,
             finger_width=11, rdb_blocks=2, rdb_layers=2, rdb_growth=5)


def tests(out):
    os.makedirs(out, exist_ok=True)
    torch.manual_seed(5)
    activations(out)
    dense(out)
    recurrent(out, nn.GRU, "gru")
    recurrent(out, nn.LSTM, "lstm")
    # widths of the reference finger branch and wider: other SIMD register blockings
    recurrent(out, nn.GRU, "gru_h25", inputs=25, hidden=25, steps=6, batch=2)
    recurrent(out, nn.GRU, "gru_h40", inputs=6, hidden=40, steps=4, batch=2)
    rdb(out)
    network_fixture(out, "gru", netmod.Arch(activation=netmod.ELU, **SMALL),
                    dtypes=(mf.FP32, mf.FP16, mf.BF16))
    network_fixture(out, "lstm", netmod.Arch(cell=netmod.LSTM, activation=netmod.TANH, **SMALL))
    network_fixture(out, "notes_only",
                    netmod.Arch(variant=netmod.NOTES_ONLY, activation=netmod.SIGMOID, **SMALL))


def bench(out):
    """Benchmark models (docs in bench/README.md): the reference configuration (default Arch,
    random weights) as a model file for the layer benchmarks, and the shipped models
    (weights_tool/models) as TorchScript for the libtorch comparison of the frame benchmarks."""
    from .training_fixtures import network_from_file
    os.makedirs(out, exist_ok=True)
    torch.manual_seed(7)
    for name, arch in (("baseline", netmod.Arch()),
                       ("notes_only", netmod.Arch(variant=netmod.NOTES_ONLY))):
        net, a = random_network(arch, scale_stats=False)
        mf.write_network(os.path.join(out, f"reference_{name}.fhm"), net)
        print(f"reference {name}: {netmod.multiply_adds(a)} multiply-adds per frame, "
              f"{sum(p.numel() for p in net.parameters())} parameters")
        shipped = network_from_file(os.path.join(ROOT, "weights_tool", "models", f"{name}.fhm"))
        example = tuple(random_inputs(shipped.arch, 1).values())
        torch.jit.trace(shipped, example).save(os.path.join(out, f"shipped_{name}.pt"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=("tests", "bench"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.only in (None, "tests"):
        tests(os.path.join(ROOT, "tests", "fixtures", "nn"))
    if args.only in (None, "bench"):
        bench(os.path.join(ROOT, "bench", "models"))


if __name__ == "__main__":
    main()
