#!/usr/bin/env python3
"""Data-parallel training (weights_tool/distributed.py).

Trains the tiny DDP config for a few steps twice: once as one process
(`python3 -m weights_tool train`) and once as two (`torchrun --standalone --nproc_per_node=2 -m
weights_tool train`, run as `python3 -m torch.distributed.run`, which is what the torchrun script
is). Checks that both end with the same weights (the two ranks split every global batch's lanes,
so they must take the same steps as one process on the whole batch) and, through a probe that
records every file each rank opens for writing, that only rank 0 writes checkpoints and curves.

    ddp_test.py --cli build/bin/frethand --work DIR
"""

import argparse
import builtins
import json
import os
import runpy
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(ROOT, "weights_tool", "configs", "tiny_ddp.json")


def probe(log_path, module, argv):
    """Runs `python3 -m module argv` recording the paths this process opens for writing (and
    those torch.save writes, which its C++ side opens itself)."""
    import torch

    written = []
    real_open, real_save = builtins.open, torch.save

    def recording_open(file, mode="r", *args, **kwargs):
        if any(c in mode for c in "wax+"):
            written.append(os.path.abspath(os.fspath(file)))
        return real_open(file, mode, *args, **kwargs)

    def recording_save(obj, f, *args, **kwargs):
        if isinstance(f, (str, os.PathLike)):
            written.append(os.path.abspath(os.fspath(f)))
        return real_save(obj, f, *args, **kwargs)

    builtins.open, torch.save = recording_open, recording_save
    sys.argv = [module] + argv
    sys.path.insert(0, os.getcwd())  # as `python3 -m` has it
    try:
        runpy.run_module(module, run_name="__main__")
    except SystemExit as e:
        if e.code:
            raise
    finally:
        builtins.open, torch.save = real_open, real_save
        with real_open(f"{log_path}.rank{os.environ.get('RANK', '0')}", "w") as f:
            json.dump(written, f)


def final_weights(out):
    import torch
    return torch.load(os.path.join(out, "last.pt"), map_location="cpu")["state_dict"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    data = os.path.join(a.work, "data")
    train = lambda out: ["train", CONFIG, "--out", out, "--data", data, "--cli", a.cli]
    one, two = os.path.join(a.work, "one"), os.path.join(a.work, "two")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    subprocess.run([sys.executable, "-m", "weights_tool"] + train(one), cwd=ROOT, env=env,
                   check=True)
    log = os.path.join(a.work, "writes")
    subprocess.run([sys.executable, "-m", "torch.distributed.run", "--standalone",
                    "--nproc_per_node=2", "--redirects", "1", "--tee", "1", os.path.abspath(__file__), "--probe", log,
                    "weights_tool"] + train(two), cwd=ROOT, env=env, check=True)

    failures = []
    with open(os.path.join(two, "summary.json")) as f:
        summary = json.load(f)
    if summary["processes"] != 2:
        failures.append(f"the torchrun run reports {summary['processes']} processes, not 2")
    with open(os.path.join(one, "summary.json")) as f:
        if json.load(f)["steps"] != summary["steps"]:
            failures.append("one and two processes ran different numbers of steps")
    w1, w2 = final_weights(one), final_weights(two)
    worst = max(float((w1[k] - w2[k]).abs().max()) for k in w1)
    scale = max(float(w1[k].abs().max()) for k in w1)
    print(f"{summary['steps']} steps; largest weight difference 1 vs 2 processes: {worst:.3g} "
          f"(largest weight {scale:.3g})")
    if not worst <= 1e-4:
        failures.append(f"weights differ by {worst} between 1 and 2 processes")
    for rank in (0, 1):
        with open(f"{log}.rank{rank}") as f:
            written = [p for p in json.load(f) if p.startswith(os.path.abspath(two))]
        names = sorted({os.path.basename(p) for p in written})
        print(f"rank {rank} wrote in the output folder: {names}")
        if rank == 0 and not {"best.pt", "last.pt", "curves.csv", "summary.json"} <= set(names):
            failures.append(f"rank 0 did not write the checkpoints, curves and summary: {names}")
        if rank == 1 and names:
            failures.append(f"rank 1 wrote {names}")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--probe":
        probe(sys.argv[2], sys.argv[3], sys.argv[4:])
    else:
        sys.exit(main())
