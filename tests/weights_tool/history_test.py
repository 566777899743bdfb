#!/usr/bin/env python3
"""Fresh rounds in training (weights_tool/train.py: TrainingStream, prime_history).

A fresh round's takes arrive with ground truth in their scheduled-sampling buffers. The training
stream hands fresh takes to prime_history before their first pass, which must replace the
buffers with the model's own autoregressive rollout (the history the model makes), keep the
N_m frames of the initial pose in front, and leave the first round alone. With `reuse` R the
stream renews its pool gradually: the pool keeps its size, no take is handed out more than R
times, every pass after the first brings in about 1/R of the pool, and rounds are drawn in
order. Checked on the tiny config's takes (`frethand takes`) with an untrained Baseline.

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


class FakeTake:
    def __init__(self, name):
        self.name, self.n = name, 10


def gradual_renewal(pool=12, reuse=4, passes=20):
    """The pool's renewal on stand-in takes: rounds of `pool` named takes."""
    failures = []
    rounds = lambda r: [FakeTake(f"r{r}t{i}") for i in range(pool)]
    key = lambda name: (int(name[1:name.index("t")]), int(name[name.index("t") + 1:]))
    stream = train.TrainingStream(rounds(0), random.Random(5), reuse=reuse, next_round=rounds)
    uses, seen = {}, []
    for p in range(passes):
        order = stream.take_order(pool)  # one pass: the pool is `pool` takes
        if len({t.name for t in order}) != pool:
            failures.append(f"pass {p}: {len({t.name for t in order})} distinct of {pool} takes")
        new = [t.name for t in order if t.name not in uses]
        if p > 0 and not (pool // reuse <= len(new) <= -(-pool // reuse)):
            failures.append(f"pass {p}: {len(new)} new takes, expected about {pool / reuse}")
        if p > 0:
            seen += sorted(new, key=key)  # a pass hands its takes out shuffled
        for t in order:
            uses[t.name] = uses.get(t.name, 0) + 1
    worst = max(uses.values())
    in_order = seen == sorted(seen, key=key)
    print(f"renewal: {len(uses)} takes over {passes} passes, at most {worst} uses each, "
          f"{stream.round} fresh rounds drawn")
    if worst > reuse:
        failures.append(f"a take was used {worst} times (reuse {reuse})")
    if not in_order:
        failures.append("fresh takes did not enter in round order")
    if stream.unique_frames != 10 * len(uses):
        failures.append(f"unique_frames {stream.unique_frames} for {len(uses)} takes of 10 frames")
    return failures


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
    first, fresh = tensors(takes["train"]), tensors(takes["train"])  # new buffers, same size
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
    failures += gradual_renewal()
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
