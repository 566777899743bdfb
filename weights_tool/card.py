"""Model card (markdown) of a finished training run: data, config, epochs, wall time, machine,
autoregressive F1 before IK, multiply-adds per frame, and the command that reproduces it."""

import csv
import json
import os
import platform

import torch


def _cpu():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def cfg_out(config_path):
    with open(config_path) as f:
        return json.load(f)["out"]


def curve_stability(run_dir, best_epoch):
    """Per-epoch validation F1 of the run: the shipped (best) epoch's, and the lowest and last of
    the last quarter of the epochs (a falling curve there means the run overfits)."""
    with open(os.path.join(run_dir, "curves.csv")) as f:
        f1 = [float(r["val_f1"]) for r in csv.DictReader(f)]
    quarter = f1[len(f1) - max(1, len(f1) // 4):]
    return (f"- per-epoch validation F1: {f1[best_epoch]:.3f} at the shipped epoch {best_epoch}; "
            f"over the last quarter of the run (epochs {len(f1) - len(quarter)}-{len(f1) - 1}) "
            f"between {min(quarter):.3f} and {max(quarter):.3f}, {quarter[-1]:.3f} at the end "
            f"(the largest fall from the best there: {max(quarter) - min(quarter):.3f})")


def write(run_dir, model_path, name, config_path, out_path, notes="", first_stages=()):
    """first_stages: configs trained before config_path (whose run it continues, init_from)."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    cfg = s["config"]
    r = s["before_ik"]
    fmt = lambda m: (f"F1 **{m['f1']:.3f}** (P {m['precision']:.3f}, R {m['recall']:.3f}, "
                     f"micro F1 {m['micro_f1']:.3f})")
    takes, fresh = cfg["data"]["takes"], cfg["data"].get("fresh")
    source = ("performed by the procedural teacher, no capture noise or clean-up"
              if not takes.get("capture", True) else
              "performed by the procedural teacher, through capture noise and the clean-up of §4.2")
    fresh_text = (f" Fresh training rounds: the training split at seeds {fresh['seed']} + r, each "
                  f"take used for at most {fresh['reuse']} passes, after each pass the takes that had "
                  f"theirs replaced by new ones; "
                  f"{s['rounds_used']} rounds, {s['unique_train_frames']} distinct training "
                  f"frames, so no frame was seen more than {fresh['reuse']} times."
                  if fresh else "")
    lines = [
        f"# Model card: {name}",
        "",
        f"File: `weights_tool/models/{os.path.basename(model_path)}` "
        f"({os.path.getsize(model_path)} bytes, frethand model format v1, fp32). "
        f"Curves: `weights_tool/models/{name}_curves.csv`, `weights_tool/models/{name}_curves.png`.",
        "",
        "## Results (held-out takes, autoregressive: history = the model's own clamped outputs, "
        "start = the take's first pose repeated N_m frames; F1 of metrics.hpp via its Python twin)",
        "",
        f"- validation, before IK: {fmt(r['validation'])}",
        f"- test, before IK: {fmt(r['test'])}",
        "- after IK: not measured here (the IK post-process of paper §5.5 is not part of this "
        "tool's evaluation).",
        f"- best epoch by validation F1: {s['best_epoch']} of {s['epochs_run']} run "
        f"({s['steps']} optimiser steps); per-epoch validation scored "
        f"{cfg.get('val_max_takes') or 'all'} evenly spaced validation takes, first "
        f"{cfg.get('val_max_frames') or 'all'} frames each; the numbers above score every "
        f"validation and test take, first {cfg.get('eval_max_frames') or 'all'} frames each "
        f"({(cfg.get('eval_max_frames') or 0) / 60:.0f} s at 60 fps).",
        curve_stability(run_dir, s["best_epoch"]),
        "",
        "## Network",
        "",
        f"- {s['parameters']} parameters, {s['multiply_adds_per_frame']} multiply-adds per frame "
        "(network.multiply_adds: dense and RNN products)",
        f"- architecture: `{json.dumps(cfg['arch'])}` over the defaults of `network.Arch`",
        "",
        "## Data",
        "",
        f"Synthetic takes of `frethand takes` (include/frethand/data/repertoire.hpp, "
        f"docs/take_format.md): `{json.dumps(takes)}`, {source}. Splits by content (scale keys; "
        "variant v of every other kind -> validation if v % 7 == 1, test if 2). Fixed set: "
        f"train {s['train_frames']}, validation {s['validation_frames']}, test "
        f"{s['test_frames']} frames at 60 fps.{fresh_text}",
        "",
        "## Training",
        "",
        f"- wall time {s['wall_seconds'] / 60:.1f} min (data loading {s['data_seconds']:.0f} s, "
        "then training, per-epoch validation and the final evaluation)",
        f"- machine: {_cpu()}, {os.cpu_count()} cores shared with other jobs (this model had one "
        f"thread: torch.set_num_threads(1), OpenBLAS); torch {torch.__version__}",
        f"- config `{config_path}`:",
        "",
        "```json",
        json.dumps({k: v for k, v in cfg.items() if k not in ("out", "data")}, indent=1),
        "```",
        "",
        "## Reproduce (from scratch, data generation included)",
        "",
        "```sh",
        "cmake -S . -B build && cmake --build build -j2 --target frethand_cli",
        *[f"/usr/bin/python3 -m weights_tool train {c}" for c in first_stages],
        f"/usr/bin/python3 -m weights_tool train {config_path}",
        f"/usr/bin/python3 -m weights_tool export {cfg_out(config_path)}/best.pt "
        f"-o weights_tool/models/{name}.fhm",
        "```",
        "",
    ]
    if notes:
        lines += ["## Notes", "", notes, ""]
    with open(out_path, "w") as f:
        f.write("\n".join(lines))
