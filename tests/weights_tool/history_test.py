#!/usr/bin/env python3
"""Scheduled-sampling history of fresh rounds (weights_tool/train.py, prime_history).

A fresh round's takes arrive with ground truth in their scheduled-sampling buffers. The training
stream hands each new round to prime_history before its first pass, which must replace the
buffers with the model's own autoregressive rollout (the history the model makes), keep the
N_m frames of the initial pose in front, and leave the first round alone. Checked on the tiny
config's takes (`frethand takes`) with an untrained Baseline.

    history_test.py --cli build/bin/frethand --work DIR
"""

import argparse
import json
import os
import random
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, ROOT)

import torch  # noqa: E402

from weights_tool import data as datamod  # noqa: E402
from weights_tool import network as netmod  # noqa: E402
from weights_tool import train  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    with open(os.path.join(ROOT, "weights_tool", "configs", "tiny.json")) as f:
        cfg = json.load(f)
    torch.set_num_threads(1)
    torch.manual_seed(3)
    data = os.path.join(a.work, "data")
    datamod.ensure_takes(data, cfg["data"]["takes"], a.cli, progress=False)
    takes = datamod.load(data)
    arch = netmod.Arch(**cfg["arch"])
    net = netmod.Network(arch)
    train.set_normalisation(net, takes["train"])
    tensors = lambda ts: [train.TakeTensors(t, arch.n_goal_frames, arch.n_motion_frames,
                                            arch.goal_encoding) for t in ts]
    first, fresh = tensors(takes["train"]), tensors(takes["validation"])
    primed = []

    def on_new_round(ts):
        primed.append(ts)
        train.prime_history(net, ts)

    stream = train.TrainingStream(first, random.Random(1), reuse=1, next_round=lambda r: fresh,
                                  on_new_round=on_new_round)
    failures = []
    stream.take_order(len(first))  # the first round's pass
    if primed:
        failures.append("the first round was primed")
    if any(not torch.equal(t.pred_hist, t.gt_hist) for t in first):
        failures.append("the first round's buffers are not the ground truth")
    order = stream.take_order(1)  # the next round starts
    if primed != [fresh] or order[0] not in fresh:
        failures.append("the new round was not handed to on_new_round before its first pass")
    expected, _ = train.rollout(net, fresh)
    n_motion = arch.n_motion_frames
    worst, changed = 0.0, 0
    for i, t in enumerate(fresh):
        if not torch.equal(t.pred_hist[:n_motion], t.gt_hist[:n_motion]):
            failures.append(f"take {i}: the initial pose in front of the history changed")
        poses = t.pred_hist[n_motion:, :expected.shape[2]]
        worst = max(worst, float((poses - expected[i, :t.n]).abs().max()))
        changed += int(not torch.allclose(t.pred_hist, t.gt_hist))
    print(f"{len(fresh)} fresh takes primed, {changed} differ from the ground truth; largest "
          f"difference from the rollout {worst:.3g}")
    if worst > 1e-6:
        failures.append(f"the buffers differ from the autoregressive rollout by {worst}")
    if changed != len(fresh):
        failures.append(f"only {changed} of {len(fresh)} buffers left the ground truth")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
