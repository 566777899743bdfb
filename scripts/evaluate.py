#!/usr/bin/python3
"""Writes docs/evaluation.md: frethand against the paper's Tables 3, 4 and 5 (§6.2 metric).

Table 3 protocol: the held-out test takes of the training data (`frethand takes` folder of the
model cards, split "test": every kind of the repertoire, chords and arpeggios included), each
performed from its score.notes.json by Baseline and Notes Only, before and after IK, and by the
procedural teacher; pooled and per kind. Table 4 protocol: major scales in E G B Eb Gb Bb (never trained on), eighth notes, at
80, 100 and 120 BPM, from examples/tabs/scales/*.musicxml. Table 5 protocol (§6.3 ablation): the
validation takes before IK, Notes Only, the Baseline trained without scheduled sampling, the
Baseline.

Realism tables for both protocols (include/frethand/eval/realism.hpp: hover, position shifts,
filtered wrist jerk) beside a real guitarist's numbers, measured with the same definitions.

Every number comes from `frethand eval FILE ... --json` (include/frethand/eval/metrics.hpp,
realism.hpp). Usage: /usr/bin/python3 scripts/evaluate.py [--cli build/bin/frethand] [--data DIR] [--models DIR] [--out FILE]
"""

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = os.path.join(ROOT, "weights_tool", "models")
PAPER_TABLE3 = {"Baseline": 0.273, "Baseline+IK": 0.523, "Notes Only": 0.377, "Notes Only+IK": 0.554}
PAPER_TABLE5 = {"Notes Only": 0.371, "Baseline, no SS": 0.227, "Baseline": 0.280}
PAPER_TABLE4 = {  # +IK, 80/100/120 BPM
    "Baseline+IK": {80: 0.532, 100: 0.525, 120: 0.501},
    "Notes Only+IK": {80: 0.579, 100: 0.569, 120: 0.570},
}
# The real guitarist: the realism reference implementation's statistics of a public motion capture
# (Xu & Wang, SIGGRAPH Asia 2024 guitar dataset: a 19 s fretting take with position shifts and
# bends, markers in the neck frame, 60 fps). The capture is not part of this repository.
REAL_GUITARIST = {"hover_median": 3.0, "hover_p90": 7.9, "fingers": (3.2, 1.6, 1.4, 5.7),
                  "shift_s": 0.27, "shift_peak": 0.436, "jerk_f": 28.3}
KEYS = ("E", "G", "B", "Eb", "Gb", "Bb")
TEMPOS = (80, 100, 120)
FPS = 60.0  # `frethand eval`'s default frame rate, which every run here uses

sys.path.insert(0, ROOT)
from weights_tool import kinematics  # noqa: E402  (the metric's Python twin)


def barre_credited(goals, fingers, contacts):
    """Contacts with a barre's strings credited: where one finger holds goals on several strings
    at one fret and its tip presses one of them, the others count as pressed too (the metric
    itself only sees fingertips)."""
    credited = contacts.copy()
    for k in range(len(goals)):
        for f in range(1, 5):
            held = [s for s in range(goals.shape[1]) if goals[k, s] > 0 and fingers[k, s] == f]
            if len(held) > 1 and len({goals[k, s] for s in held}) == 1 and \
                    any(contacts[k, s] == goals[k, s] for s in held):
                credited[k, held] = goals[k, held]
    return credited


def teacher_limits(data, takes):
    """Per kind of test take, from the teacher's own motion in the take folders (the motion the
    networks learn): F1, F1 with barres credited, and the share of scored frames in which goals
    are held and no fingertip touches a string (the hand between positions)."""
    out = {}
    for t in takes:
        d = os.path.join(data, t["path"])
        goals = np.load(os.path.join(d, "goal_frets.npy")).astype(np.int64)
        fingers = np.load(os.path.join(d, "goal_fingers.npy")).astype(np.int64)
        contacts = kinematics.detect_contacts(np.load(os.path.join(d, "fingertips.npy")))
        plain, credited = kinematics.NoteAccuracy(), kinematics.NoteAccuracy()
        plain.add(goals, contacts)
        credited.add(goals, barre_credited(goals, fingers, contacts))
        between = int(((goals > 0).any(1) & ~(contacts > 0).any(1)).sum())
        for kind in (t["kind"], "all"):
            row = out.setdefault(kind, [0.0, 0.0, 0, 0])
            row[0] += plain.sum_f1
            row[1] += credited.sum_f1
            row[2] += between
            row[3] += plain.frames
    return {k: (f1 / n, cf1 / n, between / n) for k, (f1, cf1, between, n) in out.items()}


def configs(models=MODELS):
    base = os.path.join(models, "baseline.fhm")
    notes = os.path.join(models, "notes_only.fhm")
    return [
        ("Baseline", ["--performer", "neural", "--model", base, "--no-ik"]),
        ("Baseline+IK", ["--performer", "neural", "--model", base]),
        ("Notes Only", ["--performer", "neural", "--model", notes, "--no-ik"]),
        ("Notes Only+IK", ["--performer", "neural", "--model", notes]),
    ] + [
        # Without the synthesizer's centred average of the shown wrist
        # (SynthesizerOptions::wrist_smoothing): the wrist of the network and the IK refinement,
        # as the paper's runtime shows it.
        (f"{name}{suffix}, own wrist",
         ["--performer", "neural", "--model", model, "--wrist-smoothing", "0"] + ik)
        for name, model in (("Baseline", base), ("Notes Only", notes))
        for suffix, ik in (("", ["--no-ik"]), ("+IK", []))
    ] + [("Procedural", ["--performer", "procedural"])]


def ablation_configs(models=MODELS):
    """Table 5 protocol (§6.3), before IK: the three runs of weights_tool/models/ablation/ (one
    repertoire, one recipe): Notes Only (trained with scheduled sampling), the Baseline's network
    trained without it (configs/baseline_no_ss.json), the Baseline."""
    model = lambda name: ["--performer", "neural", "--model", os.path.join(models, "ablation", name),
                          "--no-ik"]
    return [("Notes Only", model("notes_only.fhm")),
            ("Baseline, no SS", model("baseline_no_ss.fhm")),
            ("Baseline", model("baseline.fhm"))]


def evaluate(cli, tab, tempo, args):
    cmd = [cli, "eval", tab, "--json"] + (["--tempo", str(tempo)] if tempo else []) + args
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def pooled(results):
    """Frame-weighted means over several files (the per-frame averages of each file, weighted by
    its frame count), worst-case violations and penetration."""
    frames = sum(r["frames"] for r in results)
    mean = lambda key: sum(r[key] * r["frames"] for r in results) / frames
    return {"f1": mean("f1"), "precision": mean("precision"), "recall": mean("recall"),
            "frames": frames, "violations": sum(r["joint_limit_violations"] for r in results),
            "penetration": max(r["max_penetration_mm"] for r in results),
            "jerk": mean("wrist_jerk")}


def pooled_realism(results):
    """Per-take realism statistics pooled like pooled(): hover and jerk frame-weighted, the shift
    medians weighted by each take's shift count, shifts summed and per minute of take."""
    frames = sum(r["frames"] for r in results)
    real = [(r["frames"], r["realism"]) for r in results]
    mean = lambda key: sum(n * m[key] for n, m in real) / frames
    shifts = sum(m["shifts"] for _, m in real)
    by_shift = lambda key: sum(m["shifts"] * m[key] for _, m in real) / shifts if shifts else None
    return {"hover_median": mean("hover_median_mm"), "hover_p90": mean("hover_p90_mm"),
            "fingers": [sum(n * m["hover_median_finger_mm"][f] for n, m in real) / frames for f in range(4)],
            "shifts": shifts, "shifts_per_min": shifts / (frames / FPS / 60.0),
            "shift_s": by_shift("shift_median_s"), "shift_peak": by_shift("shift_peak_speed_m_s"),
            "jerk_f": mean("wrist_jerk_filtered"),
            "jerk": sum(r["frames"] * r["wrist_jerk"] for r in results) / frames,
            "unfiltered": sum(not m["filtered"] for _, m in real)}


def realism_rows(label, p):
    fmt = lambda v, spec: "—" if v is None else format(v, spec)
    return (f"| {label} | {p['hover_median']:.1f} | {p['hover_p90']:.1f} | "
            f"{' / '.join(f'{v:.1f}' for v in p['fingers'])} | "
            f"{fmt(p.get('shifts'), 'd')} | {fmt(p.get('shifts_per_min'), '.1f')} | "
            f"{fmt(p['shift_s'], '.2f')} | {fmt(p['shift_peak'], '.2f')} | {p['jerk_f']:.1f} | "
            f"{fmt(p.get('jerk'), '.1f')} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "bin", "frethand"))
    ap.add_argument("--data", default=os.path.join(ROOT, "build", "weights_tool", "data"))
    ap.add_argument("--scales", default=os.path.join(ROOT, "examples", "tabs", "scales"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "evaluation.md"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--models", default=MODELS, help="folder holding baseline.fhm and notes_only.fhm")
    a = ap.parse_args()

    with open(os.path.join(a.data, "index.json")) as f:
        index = json.load(f)["takes"]
    takes = [t for t in index if t["split"] == "test"]
    validation = [t for t in index if t["split"] == "validation"]
    jobs = []
    for name, args in configs(a.models):
        for t in takes:
            jobs.append(("t3", name, t["kind"], os.path.join(a.data, t["path"], "score.notes.json"), None, args))
        for key in KEYS:
            for tempo in TEMPOS:
                jobs.append(("t4", name, tempo, os.path.join(a.scales, f"{key}_major.musicxml"), tempo, args))
    for name, args in ablation_configs(a.models):
        for t in validation:
            jobs.append(("t5", name, None, os.path.join(a.data, t["path"], "score.notes.json"), None, args))
    with ThreadPoolExecutor(a.workers) as pool:
        results = list(pool.map(lambda j: evaluate(a.cli, j[3], j[4], j[5]), jobs))
    table3, table4, table5, by_kind = {}, {}, {}, {}
    for (protocol, name, tag, *_), r in zip(jobs, results):
        if protocol == "t5":
            table5.setdefault(name, []).append(r)
        elif protocol == "t3":
            table3.setdefault(name, []).append(r)
            by_kind.setdefault((name, tag), []).append(r)
        else:
            table4.setdefault((name, tag), []).append(r)
    kinds = sorted({t["kind"] for t in takes})

    lines = ["# Evaluation against the paper (Tables 3, 4 and 5)", "",
             f"Written by `scripts/evaluate.py` on {datetime.date.today()} ({platform.processor() or platform.machine()}),",
             "from `frethand eval --json` (the §6.2 metric, `include/frethand/eval/metrics.hpp`). F1, P, R are",
             "per-frame averages, pooled over files weighted by frames; violations are summed; penetration",
             "is the worst frame. Paper numbers are from its Tables 3, 4 and 5 (its own capture data).", "",
             f"## Table 3 protocol: {len(takes)} held-out test takes", "",
             "| performer | F1 | P | R | frames | limit violations | max penetration (mm) | wrist jerk (m/s³) | paper F1 |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, _ in configs(a.models):
        p = pooled(table3[name])
        paper = PAPER_TABLE3.get(name)
        lines.append(f"| {name} | {p['f1']:.3f} | {p['precision']:.3f} | {p['recall']:.3f} | {p['frames']} | "
                     f"{p['violations']} | {p['penetration']:.2f} | {p['jerk']:.1f} | "
                     f"{paper if paper is not None else '—'} |")
    lines += ["", "F1 per kind of test take (frame-weighted over the kind's takes):", "",
              "| performer | " + " | ".join(kinds) + " |", "| --- |" + " --- |" * len(kinds)]
    for name, _ in configs(a.models):
        lines.append(f"| {name} | " + " | ".join(f"{pooled(by_kind[(name, k)])['f1']:.3f}" for k in kinds) + " |")
    limits = teacher_limits(a.data, takes)
    lines += ["", "What limits F1 on these takes: the teacher's own motion in the take folders (what the networks",
              "learn from), scored by the metric's Python twin (`weights_tool/kinematics.py`). A barre presses",
              "several strings with one finger, but the metric only sees fingertips; a position shift leaves",
              "the held notes before the next ones begin (shifts take at least 0.18 s, as a guitarist's do), so",
              "their last frames have goals and no contact. A performer that moves like the teacher scores",
              "about the teacher's F1, IK included.", "",
              "| | " + " | ".join(kinds + ["all"]) + " |", "| --- |" + " --- |" * (len(kinds) + 1)]
    for label, i, spec in (("teacher F1", 0, ".3f"), ("teacher F1, barres credited", 1, ".3f"),
                           ("frames with goals and no contact", 2, ".1%")):
        lines.append(f"| {label} | " + " | ".join(format(limits[k][i], spec) for k in kinds + ["all"]) + " |")
    lines += ["", "## Table 4 protocol: major scales E G B Eb Gb Bb, eighth notes", "",
              "| performer | BPM | F1 | P | R | limit violations | max penetration (mm) | paper F1 (+IK) |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, _ in configs(a.models):
        for tempo in TEMPOS:
            p = pooled(table4[(name, tempo)])
            paper = PAPER_TABLE4.get(name, {}).get(tempo)
            lines.append(f"| {name} | {tempo} | {p['f1']:.3f} | {p['precision']:.3f} | {p['recall']:.3f} | "
                         f"{p['violations']} | {p['penetration']:.2f} | {paper if paper is not None else '—'} |")
    lines += ["", f"## Table 5 protocol: ablation on the {len(validation)} validation takes, before IK", "",
              "As the paper's §6.3: Notes Only (goal features only, trained with scheduled sampling), the",
              "Baseline's network trained on all features without scheduled sampling (its history always the",
              "teacher's poses: `weights_tool/configs/baseline_no_ss.json`), and the Baseline (all features",
              "and scheduled sampling): three runs on today's repertoire with one recipe, in",
              "`weights_tool/models/ablation/` (its README: configs, times, curves). They are not the shipped",
              "models (the shipped Baseline predates this repertoire; its card). Wrist jerk is the shown",
              "wrist's.", "",
              "| model | F1 | P | R | filtered wrist jerk (m/s³) | raw wrist jerk (m/s³) | paper F1 |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, _ in ablation_configs(a.models):
        p, q = pooled(table5[name]), pooled_realism(table5[name])
        lines.append(f"| {name} | {p['f1']:.3f} | {p['precision']:.3f} | {p['recall']:.3f} | "
                     f"{q['jerk_f']:.1f} | {q['jerk']:.1f} | {PAPER_TABLE5[name]} |")
    header = ["| performer | hover median (mm) | hover p90 (mm) | per-finger median I / M / R / L (mm) | "
              "shifts | shifts / min | shift median duration (s) | median peak wrist speed (m/s) | "
              "filtered wrist jerk (m/s³) | raw wrist jerk (m/s³) |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    real = realism_rows("real guitarist (Xu & Wang 2024, one 19 s take)", REAL_GUITARIST)
    lines += ["", "## Realism", "",
              "Hover, position shifts and filtered wrist jerk (`include/frethand/eval/realism.hpp`), from the",
              "`realism` object of the same `frethand eval --json` runs as the tables above:",
              "",
              "- hover: per finger (index..little), its pad-centre height above its own 2nd-percentile height",
              "  in the take; median and 90th percentile over the frames, then the mean of the four fingers;",
              "- shift: a run of wrist steps faster than 100 mm/s (runs at most 2 frames apart merged) that",
              "  moves the wrist >= 20 mm from its first to its last frame; duration = steps / 60 fps, peak =",
              "  its fastest step;",
              "- filtered wrist jerk: the wrist through a 4th-order 10 Hz Butterworth low-pass forward and",
              "  backward (as scipy.signal.filtfilt), then third differences; mean magnitude. Raw wrist jerk",
              "  is the same without the filter (`wrist_jerk` of the tables above).",
              "",
              "Each take is measured on its own; takes are pooled like the tables above, weighted by frames",
              "(shift medians weighted by each take's shift count, shifts summed). A dash: no shift at all.",
              "The real guitarist's numbers are the realism reference implementation's (the same definitions",
              "in Python, which `tests/realism_reference_test.py` checks `frethand eval` against) on a public",
              "motion capture: the Xu & Wang SIGGRAPH Asia 2024 guitar dataset, a 19 s fretting take with",
              "position shifts and bends, 60 fps, markers in the neck frame; per-finger hover medians",
              "3.2 / 1.6 / 1.4 / 5.7 mm. The capture is not in this repository, so that row cannot be rerun",
              "here; its shift count was not reported.",
              "",
              f"### Table 3 protocol: {len(takes)} held-out test takes", ""] + header
    for name, _ in configs(a.models):
        lines.append(realism_rows(name, pooled_realism(table3[name])))
    lines += [real, "", "### Table 4 protocol: major scales E G B Eb Gb Bb at 80, 100, 120 BPM", ""]
    lines += [header[0].replace("| performer |", "| performer | BPM |"),
              header[1].replace("| --- |", "| --- | --- |", 1)]
    for name, _ in configs(a.models):
        for tempo in TEMPOS:
            lines.append(realism_rows(f"{name} | {tempo}", pooled_realism(table4[(name, tempo)])))
    lines.append(realism_rows("real guitarist (Xu & Wang 2024, one 19 s take) | —", REAL_GUITARIST))
    rel = lambda path: os.path.relpath(path, ROOT)
    lines += ["", "Commands: every synthetic number above is pooled from `frethand eval FILE --json` runs,",
              "FILE a test take's score (`DATA/test/TAKE/score.notes.json`) or a scale",
              "(`examples/tabs/scales/KEY_major.musicxml --tempo BPM`), with the row's performer options:", ""]
    lines += [f"- {name}: `{' '.join(rel(x) if os.path.isabs(x) else x for x in args)}`" for name, args in configs(a.models)]
    lines += ["", "Table 5 rows: FILE a validation take's score (`DATA/validation/TAKE/score.notes.json`), with", ""]
    lines += [f"- {name}: `{' '.join(rel(x) if os.path.isabs(x) else x for x in args)}`" for name, args in ablation_configs(a.models)]
    unfiltered = sum(pooled_realism(rs)["unfiltered"] for rs in list(table3.values()) + list(table4.values()))
    if unfiltered:
        lines += ["", f"{unfiltered} takes were too short to filter (filtered jerk 0 for them)."]
    lines += ["", "Reproduce: `scripts/build.sh`, then the model cards' fixed take set (written by",
              "`/usr/bin/python3 -m weights_tool train weights_tool/configs/baseline.json` into its `data.dir`,",
              "or without training by `build/bin/frethand takes --out DIR` with that config's `data.takes`",
              "options: `--scale 1 --seed 2026 --no-capture --variants original,reverse`),",
              f"then `/usr/bin/python3 scripts/evaluate.py --data DIR`. This file: `--data {os.path.relpath(a.data, ROOT)}`,",
              f"`--cli {os.path.relpath(a.cli, ROOT)}`.", ""]
    with open(a.out, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
