#!/usr/bin/python3
"""The accuracy cost of half-precision weights in memory (`--weights f16`, ModelOptions::weights)
against fp32, on the rows of scripts/evaluate.py: the Table 4 scales (E G B Eb Gb Bb at 80, 100,
120 BPM) and the held-out test takes, Baseline and Notes Only, before and after IK.

Per row: F1 with fp32 and fp16 weights (frame-weighted over the row's files, `frethand eval
--json`), and the largest pose difference between the two over every frame of every file
(`frethand play -o CSV`): wrist position in mm, joint angles in rad.
Usage: /usr/bin/python3 scripts/weights_precision.py [--cli build/bin/frethand] [--data DIR]
"""

import argparse
import csv
import json
import os
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor

import evaluate

WRIST_POSITION = slice(1, 4)  # CSV columns after time: wrist x, y, z (m)
ANGLES = slice(4, 32)         # wrist rotation and every finger joint (rad)


def play(cli, tab, tempo, args, out):
    cmd = [cli, "play", tab, "-o", out] + (["--tempo", str(tempo)] if tempo else []) + args
    subprocess.run(cmd, check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.reader(f))[1:]
    return [[float(v) for v in r[:32]] for r in rows]


def compare(cli, tab, tempo, args, workdir):
    """F1 and frames for fp32 and fp16 weights, and the largest pose differences."""
    out = {}
    poses = {}
    for w in ("f32", "f16"):
        run_args = args + ["--weights", w]
        out[w] = evaluate.evaluate(cli, tab, tempo, run_args)
        name = f"{abs(hash((tab, tempo, tuple(args))))}_{w}.csv"
        poses[w] = play(cli, tab, tempo, run_args, os.path.join(workdir, name))
    a, b = poses["f32"], poses["f16"]
    assert len(a) == len(b), tab
    out["wrist_mm"] = max((abs(x - y) * 1000 for ra, rb in zip(a, b)
                           for x, y in zip(ra[WRIST_POSITION], rb[WRIST_POSITION])), default=0.0)
    out["angle_rad"] = max((abs(x - y) for ra, rb in zip(a, b)
                            for x, y in zip(ra[ANGLES], rb[ANGLES])), default=0.0)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=os.path.join(evaluate.ROOT, "build", "bin", "frethand"))
    ap.add_argument("--data", default=os.path.join(evaluate.ROOT, "build", "weights_tool", "data"))
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    with open(os.path.join(a.data, "index.json")) as f:
        takes = [t for t in json.load(f)["takes"] if t["split"] == "test"]
    configs = [c for c in evaluate.configs() if c[0] in
               ("Baseline", "Baseline+IK", "Notes Only", "Notes Only+IK")]
    jobs = []
    for name, args in configs:
        for tempo in evaluate.TEMPOS:
            for key in evaluate.KEYS:
                tab = os.path.join(evaluate.ROOT, "examples", "tabs", "scales", f"{key}_major.musicxml")
                jobs.append((f"Table 4, {tempo} BPM", name, tab, tempo, args))
        for t in takes:
            jobs.append(("test takes", name, os.path.join(a.data, t["path"], "score.notes.json"),
                         None, args))
    with tempfile.TemporaryDirectory() as workdir, ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(lambda j: compare(a.cli, j[2], j[3], j[4], workdir), jobs))
    rows = {}
    for (protocol, name, *_), r in zip(jobs, results):
        rows.setdefault((protocol, name), []).append(r)
    print("| protocol | performer | F1 fp32 | F1 fp16 | ΔF1 | max Δ wrist (mm) | max Δ angle (rad) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    worst = 0.0
    for (protocol, name), rs in rows.items():
        f1 = {w: evaluate.pooled([r[w] for r in rs])["f1"] for w in ("f32", "f16")}
        worst = max(worst, abs(f1["f16"] - f1["f32"]))
        print(f"| {protocol} | {name} | {f1['f32']:.4f} | {f1['f16']:.4f} | "
              f"{f1['f16'] - f1['f32']:+.4f} | {max(r['wrist_mm'] for r in rs):.3f} | "
              f"{max(r['angle_rad'] for r in rs):.4f} |")
    print(f"\nlargest |ΔF1| {worst:.4f} over {len(jobs)} files x 2")


if __name__ == "__main__":
    main()
