"""Training of the fretting-hand network (paper §5.3-5.4) on synthetic takes.

    /usr/bin/python3 -m weights_tool train CONFIG.json [--device cuda]
    torchrun --standalone --nproc_per_node=N -m weights_tool train CONFIG.json   (distributed.py)

Config keys (see weights_tool/configs/*.json): arch (network.Arch fields), data {dir, cli, takes
{scale, seed, kind?, max_takes?, capture?, variants?} (the fixed set: validation, test, the
normalisation and the first training round), fresh? {seed, scale?, reuse} (fresh training
rounds, data.FreshRounds)}, out, epochs, batch, lr, weight_decay, grad_clip, dropout_encoder,
dropout_rnn, eps_start, eps_decay (per epoch), eps_floor, loss_weights (L1..L5, optionally L6
and L7, the contact and jerk losses below), contact_margin (m, default 0.001), ema (decay of an
exponential moving average of the weights that validation, the checkpoints and the export use;
default none), max_steps (optional cap, smoke runs), max_train_seconds (stop after the epoch
that passes it), val_max_frames / eval_max_frames (first frames of each take scored per epoch /
at the end), val_max_takes (validation takes scored per epoch), takes_per_epoch, lanes,
init_from (a checkpoint whose weights start this run), seed.

Fresh data: with `fresh`, every training take is used for at most `reuse` shuffled passes; after
each pass the takes that have had theirs are replaced by as many takes of the next round of new
takes (prepared in the background while the current one is drawn from; TrainingStream), so no
frame is seen more than `reuse` times and about 1/reuse of the pool is new every pass; without it
the fixed set's training takes cycle for the whole run.

Scheduled sampling (§5.4): batches are consecutive frames of takes in order (`lanes` takes side
by side, see lane_batches), the takes' order shuffled per pass. For each batch, with probability
eps the history (wrist, fingers, fingertips of the previous frames) is the ground truth, else the
model's own previous outputs. The previous outputs come from a per-take buffer holding the latest
clamped prediction of every frame (this pass's for frames of earlier batches, the previous
pass's inside the current batch; ground truth before any prediction in the first round, and the
model's own autoregressive rollout when a fresh take enters, see prime_history), so a batch of
512 frames is one parallel forward pass instead of 512 sequential ones. Validation is fully
autoregressive: frame by frame, every take from its first pose, history = previous clamped
outputs, F1 of metrics.hpp via kinematics.py.
"""

import copy
import csv
import json
import math
import os
import random
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict

import numpy as np
import torch

from . import data as datamod
from . import distributed
from . import kinematics as kin
from . import network as netmod
from .constants import CPP, N_FINGERS, N_STRINGS, POSE_SIZE, TIP_COORDS, WRIST_DOFS

# Parts of the pose (hand.hpp): wrist position, wrist rotation (x3 = both), thumb and fingers (x4).
POSITION = slice(CPP["pose"]["wrist_position"], CPP["pose"]["wrist_position"] + 3)
ROTATION = slice(CPP["pose"]["wrist_rotation"], CPP["pose"]["wrist_rotation"] + 3)
WRIST, FINGERS = slice(0, WRIST_DOFS), slice(WRIST_DOFS, POSE_SIZE)
# A history row: the pose, then the fingertips (x2) of FK of that pose.
TIPS = slice(POSE_SIZE, POSE_SIZE + TIP_COORDS)


def _stats(x, floor):
    """Mean and std over frames, std floored: the teacher holds some DOFs still (thumb, MCP
    twist), and the file format needs std > 0."""
    x = np.concatenate([a.reshape(-1, a.shape[-1]) for a in x])
    return (torch.tensor(x.mean(0), dtype=torch.float32),
            torch.tensor(np.maximum(x.std(0), floor), dtype=torch.float32))


def set_normalisation(net, takes):
    n = net.norm
    n.goal_mean, n.goal_std = _stats([t.goal_inputs(net.arch.goal_encoding) for t in takes], 1e-3)
    if net.arch.variant == netmod.BASELINE:
        n.tip_mean, n.tip_std = _stats([t.tips.reshape(len(t), -1) for t in takes], 1e-3)
        n.wrist_mean, n.wrist_std = _stats([t.poses[:, WRIST] for t in takes], 1e-3)
        n.finger_mean, n.finger_std = _stats([t.poses[:, FINGERS] for t in takes], 1e-3)
    n.out_mean, n.out_std = _stats([t.poses for t in takes], 1e-3)
    lower, upper = kin.cpp_table2_limits()
    net.limits.lower, net.limits.upper = lower.float(), upper.float()


class TakeTensors:
    """One take as float32 tensors, padded so that windows are plain index arithmetic:
    goals get N_g zero frames after the end; history arrays get N_m copies of frame 0 before
    the start (the paper's inference start: an initial pose repeated N_m frames)."""

    def __init__(self, take, n_goal, n_motion, encoding=netmod.STRINGS):
        f = lambda a: torch.tensor(a, dtype=torch.float32)
        self.n = len(take)
        self.n_motion = n_motion
        goals = take.goal_inputs(encoding)
        after = np.zeros((n_goal, goals.shape[1]))  # no goals after the take
        if encoding == netmod.FINGERS:
            hand = 3 * N_FINGERS  # ... and the hand where it was (goals.hpp GoalTrack)
            after[:, hand] = goals[-1, hand]
        self.goals = torch.cat([f(goals), f(after)])
        self.poses = f(take.poses)
        self.tips = f(take.tips.reshape(self.n, TIP_COORDS))
        self.goal_xz = f(take.goals.reshape(self.n, N_STRINGS, 2))
        self.goal_on = torch.tensor(take.goal_frets > 0)
        self.goal_frets = take.goal_frets
        self.gt_hist = self._pad(self.poses, self.tips)
        self.pred_hist = self.gt_hist.clone()  # scheduled-sampling buffer (poses | tips)

    def _pad(self, poses, tips):
        h = torch.cat([poses, tips], 1)
        return torch.cat([h[:1].expand(self.n_motion, -1), h])

    def inputs(self, idx, hist, n_goal):
        """Network inputs for frames idx (LongTensor) with history array hist [N_m + T, pose +
        tips]."""
        g = self.goals[idx[:, None] + torch.arange(n_goal)]
        h = hist[idx[:, None] + torch.arange(self.n_motion)]  # frames t-N_m .. t-1
        return g, h[:, -1, TIPS], h[:, :, WRIST], h[:, :, FINGERS]


# Height of the fingertip joint (the pad centre) when its pad presses a string onto the fret:
# the pressed string's top (fretboard.hpp pressed_height) plus the pad radius (hand.hpp).
PRESSED_TIP_HEIGHT = (kin.Fretboard.fret_height + kin.Fretboard.string_diameter +
                      kin.Skeleton().pad_radius)


def goal_sums(tips, goal_xz, goal_on):
    """L5 (§5.3): absolute differences between each fingertip and each valid goal, the nearest
    fingertip's summed over x, y, z, averaged over the valid goals of the batch (returned as the
    sum and the number of valid goals). A goal is the
    point of the board to press (goals.hpp, x and z) raised to PRESSED_TIP_HEIGHT, so the loss
    also asks the nearest finger to come down onto the string."""
    goal = torch.stack([goal_xz[..., 0], torch.full_like(goal_xz[..., 0], PRESSED_TIP_HEIGHT),
                        goal_xz[..., 1]], -1)
    d = (tips[:, None, :, :] - goal[:, :, None, :]).abs().sum(-1)  # [B, 6 goals, 4 fingers]
    nearest = d.min(-1).values
    on = goal_on.float()
    return (nearest * on).sum(), on.sum()


# Height of the metric's contact threshold for the pad bottom (metrics.hpp): the unpressed
# string's top plus 2 mm.
CONTACT_PAD_BOTTOM = kin.Fretboard.string_height + CPP["contact"]["contact_threshold"]


def contact_sums(tips, truth_tips, margin):
    """L6 (ours, not the paper's): the note metric only asks on which side of the contact
    threshold each fingertip's pad is. Where the teacher's pad is at least `margin` below it
    (pressing) or above it (free), the prediction pays, linearly, for every metre it lies on the
    wrong side of that margin; fingers crossing the threshold in the teacher pay nothing. The
    MSE losses alone leave the fingertips a few mm off, which is enough to hover over a string
    (weights_tool/README.md). Summed over rows and fingers."""
    r = kin.Skeleton().pad_radius
    pred = tips[..., 1] - r
    truth = truth_tips.reshape(-1, N_FINGERS, 3)[..., 1] - r
    pressing = (truth <= CONTACT_PAD_BOTTOM - margin).float()
    free = (truth >= CONTACT_PAD_BOTTOM + margin).float()
    relu = torch.nn.functional.relu
    return (pressing * relu(pred - (CONTACT_PAD_BOTTOM - margin)) +
            free * relu((CONTACT_PAD_BOTTOM + margin) - pred)).sum()


# Frame rate of every take (docs/take_format.md): finite differences become time derivatives.
FPS = 60.0
N_TERMS = 7


def jerk_sums(wrist, truth_wrist, lane):
    """L7 (ours; the paper's conclusion names an energy term as the fix for its jitter): third
    differences of the predicted wrist position in m/s³, minus the teacher's, squared and summed
    over the rows that are four consecutive frames of one lane. Charging the difference, not the
    jerk itself, leaves the teacher's own shifts alone and removes only the frame-to-frame jitter
    the network adds. The fingertips are left out: their jerk is dominated by the instant of
    each press and lift, which the network cannot time to the frame, and charging it pulled
    every fingertip away from its goal in a pilot. Returns (sum, count)."""
    d3 = lambda x: (x[3:] - 3 * x[2:-1] + 3 * x[1:-2] - x[:-3]) * FPS ** 3
    same = (lane[3:] == lane[:-3]).to(wrist.dtype)[:, None]
    err = (d3(wrist) - d3(truth_wrist)) * same
    return (err ** 2).sum(), same.sum() * wrist.shape[1]


def loss_terms(pred, truth, truth_tips, goal_xz, goal_on, lane, margin=0.001):
    """Sums and counts [N_TERMS] of L1..L7 over the rows of a batch; term = sum / count. Kept
    apart so that data-parallel ranks can add both before dividing (distributed.py)."""
    tips = kin.fingertips(pred)
    rows = pred.shape[0]
    sq = lambda a, b: ((a - b) ** 2).sum()
    goal, goal_count = goal_sums(tips, goal_xz, goal_on)
    truth_tips = truth_tips.reshape(rows, N_FINGERS, 3)
    jerk, jerk_count = jerk_sums(pred[:, POSITION], truth[:, POSITION], lane)
    sums = torch.stack([
        sq(pred[:, FINGERS], truth[:, FINGERS]),    # L1 finger rotations
        sq(pred[:, ROTATION], truth[:, ROTATION]),  # L2 wrist rotation
        sq(pred[:, POSITION], truth[:, POSITION]),  # L3 wrist position
        sq(tips, truth_tips),                       # L4 IK loss
        goal,                                       # L5 goal loss
        contact_sums(tips, truth_tips, margin),     # L6 contact side (ours)
        jerk,                                       # L7 jerk (ours)
    ])
    counts = torch.tensor([rows * (POSE_SIZE - WRIST_DOFS), rows * 3, rows * 3, rows * TIP_COORDS,
                           0.0, rows * N_FINGERS, 0.0], dtype=pred.dtype, device=pred.device)
    counts[4], counts[6] = goal_count, jerk_count
    return sums, counts


def clamp(net, pose):
    return torch.maximum(torch.minimum(pose, net.limits.upper), net.limits.lower)


@torch.no_grad()
def rollout(net, takes, max_frames=None):
    """Runs every take frame by frame from its first pose (history = own clamped outputs),
    all takes side by side, in eval mode. Returns (the clamped poses [takes, frames, pose],
    the frames scored per take)."""
    net.eval()
    a = net.arch
    device = net.limits.lower.device
    lengths = [min(t.n, max_frames or t.n) for t in takes]
    steps = max(lengths)
    hist = torch.stack([t.gt_hist[:t.n_motion] for t in takes]).to(device)
    out = torch.zeros(len(takes), steps, POSE_SIZE, device=device)
    for k in range(steps):
        # A take that has ended repeats its last frame; those outputs are dropped by the callers.
        goals = torch.stack([t.goals[min(k, t.n - 1):min(k, t.n - 1) + a.n_goal_frames]
                             for t in takes]).to(device)
        if a.variant == netmod.BASELINE:
            y = net(goals, hist[:, -1, TIPS], hist[:, :, WRIST], hist[:, :, FINGERS])
        else:
            y = net(goals)
        y = clamp(net, y)
        out[:, k] = y
        if a.variant == netmod.BASELINE:
            new = torch.cat([y, kin.fingertips(y).reshape(-1, TIP_COORDS)], 1)
            hist = torch.cat([hist[:, 1:], new[:, None]], 1)
    net.train()
    return out, lengths


def autoregressive(net, takes, max_frames=None):
    """The autoregressive rollout of every take, scored. Returns (NoteAccuracy, [poses per
    take])."""
    out, lengths = rollout(net, takes, max_frames)
    acc = kin.NoteAccuracy()
    poses = []
    for i, t in enumerate(takes):
        p = out[i, :lengths[i]].double().cpu()
        acc.add(t.goal_frets[:lengths[i]], kin.detect_contacts(kin.fingertips(p).numpy()))
        poses.append(p.numpy())
    return acc, poses


@torch.no_grad()
def prime_history(net, takes):
    """Fills fresh takes' scheduled-sampling buffers with the model's own autoregressive
    rollout, so that their first pass already sees the history the model makes. Left at ground
    truth, the first pass is teacher forcing at eps = eps_floor, and in pilots every new round
    undid what closed-loop training had learnt (validation F1 0.60 -> 0.42)."""
    out, _ = rollout(net, takes)
    for i, t in enumerate(takes):
        y = out[i, :t.n].cpu()
        t.pred_hist[t.n_motion:] = torch.cat([y, kin.fingertips(y).reshape(-1, TIP_COORDS)], 1)


def lane_batches(order, batch, lanes):
    """Batches of `batch` frames from `lanes` takes side by side: each lane walks its take in
    frame order, batch // lanes frames per batch, then takes the next take of `order` (a list of
    TakeTensors). Every batch thus holds consecutive frames of several takes (no discontinuity
    inside a lane, §5.4) instead of 512 frames of one hand position, which makes each step's
    gradient far less one-sided. Yields [(take, frame indices)]."""
    chunk = max(1, batch // lanes)
    queue, active = list(order), [None] * lanes
    while True:
        parts = []
        for lane in range(lanes):
            while active[lane] is None or active[lane][1] >= active[lane][0].n:
                active[lane] = [queue.pop(0), 0] if queue else None
                if active[lane] is None:
                    break
            if active[lane] is None:
                continue
            take, start = active[lane]
            end = min(start + chunk, take.n)
            parts.append((take, torch.arange(start, end)))
            active[lane][1] = end
        if not parts:
            return
        yield parts


class TrainingStream:
    """The training takes in the order the epochs use them: shuffled passes over a pool of takes.
    With `reuse`, the pool is renewed gradually: after every pass the takes that have had
    `reuse` passes leave and as many takes of the next fresh round (`next_round(r)`, prepared in
    a background thread while the current round is drawn from) take their place, handed to
    `on_new_round` (if given) before their first pass. The first round's takes leave in `reuse`
    slices of random takes, so from the first pass on about 1/reuse of the pool is new each pass:
    no take is used more than `reuse` times, and what the network sees drifts instead of
    changing at once (replacing the whole pool at a round's end cost the Baseline 0.2 of
    validation F1 for several epochs in a pilot)."""

    def __init__(self, first_round, rng, reuse=None, next_round=None, on_new_round=None):
        self.rng, self.reuse, self.next_round = rng, reuse, next_round
        self.on_new_round = on_new_round
        n = len(first_round)
        slots = list(range(n))
        rng.shuffle(slots)
        # [take, passes left]; the first round's staggered from 1 to reuse.
        self.pool = [[t, -(-(slot + 1) * reuse // n) if reuse else None]
                     for t, slot in zip(first_round, slots)]
        self.incoming = []
        self.round, self.passes, self.pending = 0, 0, []
        self.unique_frames = sum(t.n for t in first_round)
        self.wait_seconds = 0.0
        self._pool = ThreadPoolExecutor(1) if next_round else None
        self._next = self._pool.submit(next_round, 1) if next_round else None

    def _draw(self, count):
        """The next `count` takes of the fresh rounds, loading rounds as they run out."""
        drawn = []
        while len(drawn) < count:
            if not self.incoming:
                t0 = time.time()
                self.incoming = list(self._next.result())
                self.wait_seconds += time.time() - t0
                self.round += 1
                self._next = self._pool.submit(self.next_round, self.round + 1)
            drawn.append(self.incoming.pop(0))
        self.unique_frames += sum(t.n for t in drawn)
        return drawn

    def _refill(self):
        if self.reuse and self.passes > 0:
            for entry in self.pool:
                entry[1] -= 1
            staying = [e for e in self.pool if e[1] > 0]
            entering = self._draw(len(self.pool) - len(staying))
            if entering and self.on_new_round:
                self.on_new_round(entering)
            self.pool = staying + [[t, self.reuse] for t in entering]
        self.pending = [t for t, _ in self.pool]
        self.rng.shuffle(self.pending)
        self.passes += 1

    def take_order(self, count):
        order = []
        while len(order) < count:
            if not self.pending:
                self._refill()
            order.append(self.pending.pop())
        return order


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ep = [r["epoch"] for r in rows]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for key in ["loss"] + [f"L{i + 1}" for i in range(N_TERMS)]:
        ax1.semilogy(ep, [max(r[key], 1e-12) for r in rows], label=key)
    ax1.set_xlabel("epoch")
    ax1.set_title("training loss (weighted terms, epoch mean)")
    ax1.legend(fontsize=7)
    ax2.plot(ep, [r["val_f1"] for r in rows], label="validation F1 (autoregressive)")
    ax2.plot(ep, [r["eps"] for r in rows], "--", label="scheduled-sampling eps")
    ax2.set_xlabel("epoch")
    ax2.set_ylim(0, 1)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def load_config(path, out=None, data_dir=None, cli=None):
    """Paths in a config are relative to the repository root (the working directory of
    `python3 -m weights_tool`); out, data_dir and cli override the config's."""
    with open(path) as f:
        cfg = json.load(f)
    cfg["out"] = os.path.abspath(out or cfg["out"])
    cfg["data"]["dir"] = os.path.abspath(data_dir or cfg["data"]["dir"])
    if cli:
        cfg["data"]["cli"] = cli
    return cfg


def _batch(parts, gt, n_goal, device):
    """Network inputs and targets of a batch's lanes, on the training device; `lane` numbers
    the runs of consecutive frames (the jerk loss works inside each)."""
    cols = [[] for _ in range(9)]
    for j, (t, idx) in enumerate(parts):
        hist = t.gt_hist if gt else t.pred_hist
        for c, v in zip(cols, t.inputs(idx, hist, n_goal) +
                        (t.poses[idx], t.tips[idx], t.goal_xz[idx], t.goal_on[idx],
                         torch.full((len(idx),), j))):
            c.append(v)
    return [torch.cat(c).to(device) for c in cols]


def _store_predictions(ranks, net, pred, parts, n_motion):
    """Clamp (only after the loss, §5.4) and write every rank's predictions of this batch into
    the takes' scheduled-sampling buffers, the history of later batches."""
    with torch.no_grad():
        y = clamp(net, pred.detach())
        hist = torch.cat([y, kin.fingertips(y).reshape(-1, TIP_COORDS)], 1)
        per_rank = [sum(len(idx) for _, idx in parts[q::ranks.world]) for q in range(ranks.world)]
        for q, block in enumerate(ranks.gather_rows(hist, per_rank)):
            block, at = block.cpu(), 0
            for t, idx in parts[q::ranks.world]:
                t.pred_hist[idx + n_motion] = block[at:at + len(idx)]
                at += len(idx)


def train(config_path, out=None, data_dir=None, cli=None, device="cpu"):
    cfg = load_config(config_path, out, data_dir, cli)
    torch.set_num_threads(1)
    ranks = distributed.Ranks(device)
    torch.manual_seed(cfg.get("seed", 0))
    rng = random.Random(cfg.get("seed", 0))
    out = cfg["out"]
    if ranks.main:
        os.makedirs(out, exist_ok=True)
    t_start = time.time()

    d = cfg["data"]
    cli = d.get("cli", datamod.DEFAULT_CLI)
    datamod.ensure_takes(d["dir"], d["takes"], cli)
    takes = datamod.load(d["dir"])
    t_data = time.time() - t_start

    arch = netmod.Arch(**cfg["arch"])
    net = netmod.Network(arch, cfg.get("dropout_encoder", 0.0), cfg.get("dropout_rnn", 0.0))
    a = net.arch
    baseline = a.variant == netmod.BASELINE
    set_normalisation(net, takes["train"])
    if cfg.get("init_from"):
        # Continue an earlier run (its weights; fresh optimiser moments, this config's eps).
        net.load_state_dict(torch.load(os.path.abspath(cfg["init_from"]))["state_dict"])
    net.to(ranks.device)
    model = ranks.wrap(net)
    n_motion = max(a.n_motion_frames, 1)
    tensors = lambda ts: [TakeTensors(t, a.n_goal_frames, n_motion, a.goal_encoding) for t in ts]
    tt = {s: tensors(v) for s, v in takes.items()}
    # Whether the Baseline's history is ever its own output (scheduled sampling, §5.4); without
    # it (eps_floor 1: the Table 5 ablation) every batch reads the teacher's history.
    sampled = baseline and cfg.get("eps_floor", 0.05) < 1.0
    fresh = d.get("fresh")
    if fresh:
        rounds = datamod.FreshRounds(os.path.join(d["dir"], f"fresh_seed{fresh['seed']}"),
                                     d["takes"], fresh, cli)
        stream = TrainingStream(tt["train"], rng, fresh["reuse"],
                                lambda r: tensors(rounds.load(r)),
                                (lambda ts: prime_history(net, ts)) if sampled else None)
    else:
        stream = TrainingStream(tt["train"], rng)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.get("lr", 1e-4),
                            weight_decay=cfg.get("weight_decay", 1e-3))
    weights = list(cfg.get("loss_weights", [1, 1, 1, 1, 1]))
    weights = torch.tensor(weights + [0.0] * (N_TERMS - len(weights)), dtype=torch.float32,
                           device=ranks.device)
    margin = cfg.get("contact_margin", 0.001)
    # Validation, checkpoints and export use the moving average of the weights when `ema` is
    # set: single-step weights swing the fingertips across the contact threshold from one
    # epoch to the next (per-epoch validation F1 0.08..0.71 in a pilot).
    ema = copy.deepcopy(net) if cfg.get("ema") else net
    best_f1, rows, step = -1.0, [], 0
    max_steps = cfg.get("max_steps")
    val_frames = cfg.get("val_max_frames")
    per_epoch = cfg.get("takes_per_epoch") or len(tt["train"])
    # Per-epoch validation on every k-th validation take (val_max_takes of them, default all).
    k = max(1, -(-len(tt["validation"]) // (cfg.get("val_max_takes") or len(tt["validation"]))))
    val_takes = tt["validation"][::k]
    summary = {"config": cfg, "train_frames": sum(t.n for t in tt["train"]),
               "validation_frames": sum(t.n for t in tt["validation"]),
               "test_frames": sum(t.n for t in tt["test"]),
               "parameters": sum(p.numel() for p in net.parameters()),
               "multiply_adds_per_frame": netmod.multiply_adds(a), "data_seconds": t_data,
               "processes": ranks.world, "device": str(ranks.device)}
    if ranks.main:
        print(json.dumps({k: v for k, v in summary.items() if k != "config"}), flush=True)

    for epoch in range(cfg["epochs"]):
        t0 = time.time()
        eps = max(cfg.get("eps_floor", 0.05), cfg.get("eps_start", 1.0) - epoch * cfg["eps_decay"])
        # An epoch is `takes_per_epoch` takes of the stream (default: one pass), so that on a
        # slow machine eps can decay and validation can run over more, shorter epochs.
        order = stream.take_order(per_epoch)
        sums, n_batches = torch.zeros(N_TERMS), 0
        for parts in lane_batches(order, cfg.get("batch", 512), cfg.get("lanes", 8)):
            if len(parts) < ranks.world:
                continue  # an epoch's last lanes: every rank needs rows for the gradient
            gt = not baseline or rng.random() < eps  # one draw per batch (§5.4)
            mine = ranks.share(parts)
            g, tips, wrist, fingers, poses, true_tips, goal_xz, goal_on, lane = _batch(
                mine, gt, a.n_goal_frames, ranks.device)
            pred = model(g, tips, wrist, fingers) if baseline else model(g)
            term_sums, counts = loss_terms(pred, poses, true_tips, goal_xz, goal_on, lane, margin)
            total = ranks.sum(torch.cat([term_sums.detach(), counts]))
            # DDP averages the ranks' gradients, hence the factor: N ranks' steps equal one
            # process's step on the whole batch.
            loss = (weights * term_sums / total[N_TERMS:].clamp(min=1.0)).sum() * ranks.world
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), cfg.get("grad_clip", 10.0))
            opt.step()
            if ema is not net:
                with torch.no_grad():
                    for pe, p in zip(ema.parameters(), net.parameters()):
                        pe.mul_(cfg["ema"]).add_(p, alpha=1.0 - cfg["ema"])
            if sampled:
                _store_predictions(ranks, net, pred, parts, n_motion)
            sums += (weights * total[:N_TERMS] / total[N_TERMS:].clamp(min=1.0)).cpu()
            n_batches += 1
            step += 1
            if max_steps and step >= max_steps:
                break
        t_train = time.time() - t0
        if ranks.main:
            acc, _ = autoregressive(ema, val_takes, val_frames)
            mean = (sums / max(n_batches, 1)).tolist()
            row = {"epoch": epoch, "eps": eps, "loss": sum(mean), "steps": step,
                   **{f"L{i + 1}": v for i, v in enumerate(mean)},
                   "val_f1": acc.f1(), "val_precision": acc.precision(),
                   "val_recall": acc.recall(), "val_micro_f1": acc.micro_f1(),
                   "round": stream.round, "unique_train_frames": stream.unique_frames,
                   "data_wait_s": stream.wait_seconds, "train_s": t_train,
                   "val_s": time.time() - t0 - t_train, "elapsed_s": time.time() - t_start}
            rows.append(row)
            if acc.f1() > best_f1:
                best_f1 = acc.f1()
                torch.save({"arch": asdict(a), "state_dict": ema.state_dict(), "epoch": epoch,
                            "val_f1": best_f1}, os.path.join(out, "best.pt"))
            torch.save({"arch": asdict(a), "state_dict": ema.state_dict(), "epoch": epoch},
                       os.path.join(out, "last.pt"))
            with open(os.path.join(out, "curves.csv"), "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)
            plot(rows, os.path.join(out, "curves.png"))
            print(json.dumps({k: (round(v, 6) if isinstance(v, float) else v)
                              for k, v in row.items()}), flush=True)
        if max_steps and step >= max_steps:
            break
        if ranks.agree(time.time() - t_start > cfg.get("max_train_seconds", math.inf)):
            if ranks.main:
                print(f"stopping after epoch {epoch}: max_train_seconds reached", flush=True)
            break

    if not ranks.main:
        ranks.barrier()  # rank 0 evaluates and writes the summary
        ranks.close()
        return None
    best = torch.load(os.path.join(out, "best.pt"), map_location=ranks.device)
    net.load_state_dict(best["state_dict"])
    result = {}
    for split in ("validation", "test"):
        acc, _ = autoregressive(net, tt[split], cfg.get("eval_max_frames"))
        result[split] = {"f1": acc.f1(), "precision": acc.precision(), "recall": acc.recall(),
                         "micro_f1": acc.micro_f1()}
    summary.update(best_epoch=best["epoch"], epochs_run=len(rows), steps=step,
                   wall_seconds=time.time() - t_start, before_ik=result,
                   rounds_used=stream.round + 1, unique_train_frames=stream.unique_frames,
                   data_wait_seconds=stream.wait_seconds,
                   max_passes_per_take=stream.reuse or "unbounded (no fresh rounds)")
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps({"best_epoch": best["epoch"], "before_ik": result,
                      "wall_seconds": summary["wall_seconds"]}), flush=True)
    ranks.barrier()
    ranks.close()
    return summary


def checkpoint_network(path, activation=None):
    """A Network from a training checkpoint ({arch, state_dict}) or, with arch inferred from the
    tensor shapes, from a plain state_dict (activation: ReLU unless given)."""
    obj = torch.load(path, map_location="cpu")
    if isinstance(obj, dict) and "state_dict" in obj:
        arch, sd = netmod.Arch(**obj["arch"]), obj["state_dict"]
    else:
        sd = obj
        arch = infer_arch(sd)
        if activation is not None:
            arch.activation = activation
    net = netmod.Network(arch)
    net.load_state_dict(sd)
    return net.eval()


def infer_arch(sd):
    """Architecture of a plain state_dict from its tensor shapes (activation is not stored in
    the weights: ReLU, the reference configuration, unless the caller says otherwise)."""
    def shape(name):
        return tuple(sd[name].shape)

    a = netmod.Arch()
    a.goal_features = shape("norm.goal_mean")[0]
    # 13 features per frame only exist in the finger encoding (goals.hpp)
    a.goal_encoding = netmod.FINGERS if a.goal_features == 13 else netmod.STRINGS
    a.goal_width1, n_in = shape("goal.0.weight")
    a.n_goal_frames = n_in // a.goal_features
    a.goal_width2 = shape("goal.1.weight")[0]
    a.variant = netmod.BASELINE if "tip.0.weight" in sd else netmod.NOTES_ONLY
    if a.variant == netmod.BASELINE:
        a.tip_width1, a.tip_width2 = shape("tip.0.weight")[0], shape("tip.1.weight")[0]
        a.rnn_layers = sum(1 for k in sd if k.startswith("wrist.rnn.weight_ih_l"))
        gates_h = shape("wrist.rnn.weight_hh_l0")
        a.wrist_hidden = gates_h[1]
        a.cell = netmod.GRU if gates_h[0] == 3 * gates_h[1] else netmod.LSTM
        a.wrist_width, flat = shape("wrist.fc.weight")
        a.n_motion_frames = flat // a.wrist_hidden
        a.finger_hidden = shape("finger.rnn.weight_hh_l0")[1]
        a.finger_width = shape("finger.fc.weight")[0]
    a.rdb_blocks = sum(1 for k in sd if k.startswith("rdb.") and k.endswith(".fuse.weight"))
    if a.rdb_blocks:
        a.rdb_layers = sum(1 for k in sd if k.startswith("rdb.0.layers.") and k.endswith("weight"))
        a.rdb_growth = shape("rdb.0.layers.0.weight")[0]
    return a
