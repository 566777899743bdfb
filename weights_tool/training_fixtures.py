"""Fixtures that keep the Python twins equal to the C++ library (tests/weights_tool_test.cpp):

* tests/fixtures/weights_tool/twins.fhm: poses, their fingertips from the torch FK twin
  (float64), goal frets, planner fingers and hand positions and the goal features of both
  encodings, contacts and the F1 of the Python metric twin;
* tests/fixtures/weights_tool/roundtrip_<model>.fhm: recorded inputs of the shipped models
  (weights_tool/models/*.fhm) from an autoregressive run on a test take, and PyTorch's outputs.

    /usr/bin/python3 -m weights_tool fixtures --only training [--data TAKES] [--cli FRETHAND]
"""

import os
import shutil

import numpy as np
import torch

from . import data as datamod
from . import inspect_model
from . import kinematics as kin
from . import model_file as mf
from . import network as netmod
from . import train as trainmod

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
OUT = os.path.join(ROOT, "tests", "fixtures", "weights_tool")


def twin_poses(rng, cli):
    """Teacher poses from one performed take (many contacts), the same with joint noise (contacts
    made and missed), and random poses anywhere inside the clamp limits."""
    tmp = os.path.join(OUT, "tmp_takes")
    shutil.rmtree(tmp, ignore_errors=True)
    datamod.ensure_takes(tmp, {"scale": 0.6, "seed": 99, "kind": "random", "capture": False,
                               "variants": "original"}, cli, progress=False)
    take = datamod.load(tmp, ("train",))["train"][0]
    shutil.rmtree(tmp)
    os.remove(tmp + ".lock")
    teacher = take.poses[::6]
    goals = take.goal_frets[::6]
    fingers = np.concatenate([take.goal_fingers[::6]] * 2 + [rng.integers(0, 5, (200, 6))])
    position = np.concatenate([take.hand_position[::6]] * 2 + [rng.integers(0, 20, 200)])
    noisy = teacher + rng.normal(0.0, 0.03, teacher.shape)
    lower, upper = (x.numpy() for x in kin.cpp_table2_limits())
    random = rng.uniform(lower, upper, (200, 31))
    poses = np.concatenate([teacher, noisy, random])
    goal_frets = np.concatenate([goals, goals, rng.integers(0, 13, (200, 6)) *
                                 (rng.random((200, 6)) < 0.3)])
    return poses.astype(np.float32).astype(np.float64), goal_frets, fingers, position


def twins(cli):
    rng = np.random.default_rng(6)
    poses, goal_frets, fingers, position = twin_poses(rng, cli)
    tips = kin.fingertips(torch.tensor(poses)).numpy()
    contacts = kin.detect_contacts(tips)
    acc = kin.NoteAccuracy()
    acc.add(goal_frets, contacts)
    tensors = {
        "poses": poses, "tips": tips, "goal_frets": goal_frets.astype(np.float32),
        "goal_features": kin.Fretboard().goal_features(goal_frets),
        "goal_fingers": fingers.astype(np.float32), "hand_position": position.astype(np.float32),
        "finger_goal_features": kin.Fretboard().finger_goal_features(goal_frets, fingers, position),
        "contacts": contacts.astype(np.float32),
        "accuracy": np.array([acc.precision(), acc.recall(), acc.f1(), acc.micro_f1()]),
    }
    mf.write(os.path.join(OUT, "twins.fhm"),
             {k: torch.tensor(np.asarray(v), dtype=torch.float32) for k, v in tensors.items()})
    print(f"twins.fhm: {len(poses)} poses, {int((contacts > 0).sum())} contacts, "
          f"F1 {acc.f1():.4f}")


def network_from_file(path):
    """A torch Network holding exactly the tensors of a model file."""
    arch, tensors, _ = inspect_model.read(path)
    net = netmod.Network(netmod.Arch(**dict(zip(netmod.ARCH_FIELDS, arch))))
    net.load_state_dict({k: torch.tensor(v) for k, v in tensors.items()})
    return net.eval()


def roundtrip(model_name, data_dir, frames=24):
    path = os.path.join(HERE, "models", model_name + ".fhm")
    net = network_from_file(path)
    a = net.arch
    take = datamod.load(data_dir, ("test",))["test"][0]
    tt = trainmod.TakeTensors(take, a.n_goal_frames, max(a.n_motion_frames, 1), a.goal_encoding)
    _, (poses,) = trainmod.autoregressive(net, [tt], max_frames=400)
    # The history the run produced, as the network saw it, at `frames` evenly spaced frames.
    hist = tt.gt_hist.clone()
    p = torch.tensor(poses, dtype=torch.float32)
    hist[tt.n_motion:tt.n_motion + len(p)] = torch.cat([p, kin.fingertips(p).reshape(-1, 12)], 1)
    idx = torch.linspace(0, len(p) - 1, frames).long()
    g, tips, wrist, fingers = tt.inputs(idx, hist, a.n_goal_frames)
    with torch.no_grad():
        expected = net(g, tips, wrist, fingers) if a.variant == netmod.BASELINE else net(g)
    io = {"goals": g, "expected": expected}
    if a.variant == netmod.BASELINE:
        io.update(tips=tips, wrist=wrist, fingers=fingers)
    mf.write(os.path.join(OUT, f"roundtrip_{model_name}.fhm"), io)
    print(f"roundtrip_{model_name}.fhm: {frames} frames of test take {take.name}")


def main(data_dir=None, cli=None):
    torch.set_num_threads(1)
    os.makedirs(OUT, exist_ok=True)
    twins(cli or datamod.DEFAULT_CLI)
    data_dir = data_dir or os.path.join(ROOT, "build", "weights_tool", "data")
    for name in ("baseline", "notes_only"):
        if os.path.exists(os.path.join(HERE, "models", name + ".fhm")):
            roundtrip(name, data_dir)
