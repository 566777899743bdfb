"""Synthetic takes for training (paper §5.1 with our procedural teacher in place of capture).

All takes come from `frethand takes` (docs/take_format.md): the C++ repertoire
(include/frethand/data/repertoire.hpp) with its content-based splits, performed by the procedural
teacher and, unless `"capture": false`, put through capture noise and the paper's clean-up
(§4.2). `load` turns a take folder into Take objects.

The fixed data set (config `data.takes`, one seed) gives the validation and test takes, the
normalisation statistics and the first training round. Fresh training rounds (`data.fresh`) are
the repertoire's training split at other seeds: random kinds get new content, every kind new
tempos (FreshRounds). Rounds are cached on disk, so two trainings started together, or a rerun,
generate each round once.
"""

import fcntl
import json
import os
import shutil
import subprocess

import numpy as np

from . import kinematics

DEFAULT_CLI = os.path.join("build", "bin", "frethand")


def _require_cli(cli):
    if not os.path.exists(cli):
        raise FileNotFoundError(f"{cli}: build the frethand CLI first "
                                "(cmake --build build --target frethand_cli)")


def takes_command(cli, out_dir, options, seed=None, split=None):
    """The `frethand takes` command line of a config's takes options {scale, seed, kind?,
    max_takes?, capture? (default true), variants? (default all four)}."""
    cmd = [cli, "takes", "--out", out_dir, "--scale", str(options["scale"]),
           "--seed", str(options["seed"] if seed is None else seed)]
    if options.get("kind"):
        cmd += ["--kind", options["kind"]]
    if options.get("max_takes"):
        cmd += ["--max-takes", str(options["max_takes"])]
    if not options.get("capture", True):
        cmd.append("--no-capture")
    if options.get("variants"):
        cmd += ["--variants", options["variants"]]
    if split:
        cmd += ["--split", split]
    return cmd


def ensure_takes(out_dir, options, cli=DEFAULT_CLI, seed=None, split=None, progress=True):
    """`frethand takes` into out_dir unless it holds a finished set. A lock file serialises
    concurrent callers (two trainings, or the ranks of one), so one generates and the others
    wait and load; the set is written to a private folder renamed into place at the end, so
    nobody ever loads a half-written set. progress: `frethand takes` prints a line per take on
    stderr (else its messages are kept for the error of a failed run)."""
    if os.path.exists(os.path.join(out_dir, "index.json")):
        return out_dir
    _require_cli(cli)
    os.makedirs(os.path.dirname(os.path.abspath(out_dir)), exist_ok=True)
    with open(out_dir + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not os.path.exists(os.path.join(out_dir, "index.json")):
            partial = f"{out_dir}.partial-{os.getpid()}"
            shutil.rmtree(partial, ignore_errors=True)
            cmd = takes_command(cli, partial, options, seed, split)
            run = subprocess.run(cmd, stdout=subprocess.DEVNULL,
                                 stderr=None if progress else subprocess.PIPE, text=True)
            if run.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)} failed ({run.returncode}): "
                                   f"{(run.stderr or '').strip()[-2000:]}")
            shutil.rmtree(out_dir, ignore_errors=True)
            os.replace(partial, out_dir)
    return out_dir


class FreshRounds:
    """Training rounds r = 1, 2, ...: the training split of `frethand takes` at seed
    fresh.seed + r with the fixed set's take options (scale: fresh.scale if given), cached under
    cache_dir/round_<r> (ensure_takes: generated once, whoever asks first)."""

    def __init__(self, cache_dir, takes_options, fresh, cli):
        self.cache_dir, self.cli = cache_dir, cli
        self.options = dict(takes_options, scale=fresh.get("scale", takes_options["scale"]))
        self.seed = fresh["seed"]

    def path(self, r):
        return os.path.join(self.cache_dir, f"round_{r:04d}")

    def load(self, r):
        path = ensure_takes(self.path(r), self.options, self.cli, self.seed + r, "train",
                            progress=False)
        return load(path, ("train",))["train"]


class Take:
    def __init__(self, name, split, arrays, board=None):
        self.name, self.split = name, split
        self.poses = arrays["poses"]
        self.tips = arrays["tips"]
        self.goal_frets = arrays["goal_frets"]
        self.contacts = arrays["contacts"]
        self.board = board or kinematics.Fretboard()
        self.goals = self.board.goal_features(self.goal_frets)  # string encoding (L5, metric)
        # Who the planner gives each goal (data written before the finger encoding has none).
        self.goal_fingers = arrays.get("goal_fingers")
        self.hand_position = arrays.get("hand_position")

    def goal_inputs(self, encoding):
        """[T, goal_features] network goal inputs of the encoding (network.STRINGS/FINGERS)."""
        if encoding == 0:
            return self.goals
        if self.goal_fingers is None:
            raise ValueError(f"take {self.name}: no goal fingers (data from before the finger "
                             "goal encoding; delete the data folder to regenerate it)")
        return self.board.finger_goal_features(self.goal_frets, self.goal_fingers,
                                               self.hand_position)

    def __len__(self):
        return len(self.poses)


def _load_take_dir(path):
    """One take variant written by `frethand takes` (docs/take_format.md) as Take arrays."""
    arrays = {"poses": np.load(os.path.join(path, "poses.npy")).astype(np.float64),
              "tips": np.load(os.path.join(path, "fingertips.npy")).astype(np.float64),
              "goal_frets": np.load(os.path.join(path, "goal_frets.npy")).astype(np.int64),
              "contacts": np.load(os.path.join(path, "labels.npy")).astype(np.int64)}
    # Folders written before the finger goal encoding have no planner fingers (Take.goal_inputs
    # says so if a config asks for that encoding).
    if os.path.exists(os.path.join(path, "goal_fingers.npy")):
        for name in ("goal_fingers", "hand_position"):
            arrays[name] = np.load(os.path.join(path, name + ".npy")).astype(np.int64)
    return arrays, np.load(os.path.join(path, "goals.npy"))


def load(data_dir, splits=("train", "validation", "test")):
    """{split: [Take]} in index order from a `frethand takes` folder; the goal features the C++
    wrote are checked against kinematics.py's."""
    with open(os.path.join(data_dir, "index.json")) as f:
        index = json.load(f)
    if index.get("format") != "frethand-takes":
        raise ValueError(f"{data_dir}/index.json: not written by `frethand takes` (delete the "
                         "folder to regenerate it)")
    out = {s: [] for s in splits}
    for t in index["takes"]:
        if t["split"] not in out:
            continue
        arrays, cpp_goals = _load_take_dir(os.path.join(data_dir, t["path"]))
        take = Take(t["name"], t["split"], arrays)
        worst = float(np.max(np.abs(take.goals - cpp_goals), initial=0.0))
        if worst > 1e-6:  # float32 storage; the twins agree far closer
            raise ValueError(f"{t['path']}: goal features differ from kinematics.py by {worst}")
        out[t["split"]].append(take)
    return out
