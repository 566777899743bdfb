"""Synthetic takes for training (paper §5.1 with our procedural teacher in place of capture).

`generate` writes the repertoire of tabgen.py as ASCII tabs, performs each with
`frethand play TAB -o TAKE.csv` (the procedural performer: fingering planner + IK, 60 fps) and
keeps per take: poses [T, 31], fingertips [T, 4, 3] (C++ FK), goal fret per string [T, 6] and the
teacher's contacts [T, 6]. Goal features [T, 12] are computed from the goal frets with the twin of
fretboard.hpp / goals.hpp (kinematics.py).
"""

import json
import os
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import kinematics, tabgen

DEFAULT_CLI = os.path.join("build", "bin", "frethand")


def _play(cli, tab_path, csv_path, tempo):
    subprocess.run([cli, "play", tab_path, "--performer", "procedural", "--tempo", str(tempo), "-o", csv_path], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def read_play_csv(path):
    """`frethand play` CSV -> dict of arrays (columns: time, 31 pose, 4x3 tips, 6 goal, 6
    contact frets)."""
    a = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
    if a.shape[1] != 1 + 31 + 12 + 12:
        raise ValueError(f"{path}: expected 56 columns, got {a.shape[1]}")
    return {"poses": a[:, 1:32], "tips": a[:, 32:44].reshape(-1, 4, 3),
            "goal_frets": a[:, 44:50].astype(np.int64), "contacts": a[:, 50:56].astype(np.int64)}


def generate(out_dir, seed, counts, cli=DEFAULT_CLI, workers=2):
    """Writes out_dir/tabs/*.txt, out_dir/takes/*.npz and out_dir/index.json. Built in a
    private folder renamed into place at the end, so two trainings started together on the
    same out_dir never read a half-written set."""
    if not os.path.exists(cli):
        raise FileNotFoundError(f"{cli}: build the frethand CLI first "
                                "(cmake --build build --target frethand_cli)")
    takes = tabgen.repertoire(seed, counts)
    final, out_dir = out_dir, f"{out_dir}.partial-{os.getpid()}"
    os.makedirs(os.path.join(out_dir, "tabs"), exist_ok=True)
    os.makedirs(os.path.join(out_dir, "takes"), exist_ok=True)

    def one(take):
        name, split, text, tempo = take
        tab = os.path.join(out_dir, "tabs", name + ".txt")
        csv = os.path.join(out_dir, "takes", name + ".csv")
        with open(tab, "w") as f:
            f.write(text)
        _play(cli, tab, csv, tempo)
        arrays = read_play_csv(csv)
        os.remove(csv)
        np.savez(os.path.join(out_dir, "takes", name + ".npz"), **arrays)
        return {"name": name, "split": split, "tempo": tempo, "frames": len(arrays["poses"])}

    with ThreadPoolExecutor(workers) as pool:
        index = list(pool.map(one, takes))
    with open(os.path.join(out_dir, "index.json"), "w") as f:
        json.dump({"seed": seed, "counts": counts, "takes": index}, f, indent=1)
    if os.path.exists(os.path.join(final, "index.json")):
        shutil.rmtree(out_dir)  # the other training finished first: same seed, same takes
    else:
        os.replace(out_dir, final)
    return index


class Take:
    def __init__(self, name, split, arrays, board=None):
        self.name, self.split = name, split
        self.poses = arrays["poses"]
        self.tips = arrays["tips"]
        self.goal_frets = arrays["goal_frets"]
        self.contacts = arrays["contacts"]
        self.goals = (board or kinematics.Fretboard()).goal_features(self.goal_frets)

    def __len__(self):
        return len(self.poses)


def load(data_dir, splits=("train", "validation", "test")):
    """{split: [Take]} in index order."""
    with open(os.path.join(data_dir, "index.json")) as f:
        index = json.load(f)["takes"]
    out = {s: [] for s in splits}
    for t in index:
        if t["split"] in out:
            with np.load(os.path.join(data_dir, "takes", t["name"] + ".npz")) as z:
                out[t["split"]].append(Take(t["name"], t["split"], dict(z)))
    return out
