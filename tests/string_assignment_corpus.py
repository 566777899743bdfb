#!/usr/bin/env python3
"""String assignment measured on tabs that carry both pitch and tab: every note is placed again
from its pitch (`--reassign`) and compared with the file's own (string, fret).

Per file: the share of notes that get the file's (string, fret) (dead notes and harmonics keep
their tab and are not counted), notes dropped, chords with two notes on one string, the notes
the fingering planner cannot finger (`frethand eval --json`: unplayable_notes, per track), and
F1 after IK of the performer (`frethand eval --json`) on the file as written and as re-assigned.

Passes when the pooled share is at least --min-agreement (0.80), every re-assigned file is
playable (no two notes of a chord on one string, nothing the planner cannot finger, nothing
dropped that the file could play) and no F1 lies more than --max-f1-change (0.02) below the
file's (a re-assigned tab that is easier to play may score higher).

usage: string_assignment_corpus.py --frethand BIN [--performer neural|procedural] FILE_OR_DIR...
Exit 0 pass, 1 fail, 77 skipped (no corpus).
"""
import argparse
import json
import pathlib
import subprocess
import sys

SUFFIXES = {".gp3", ".gp4", ".gp5", ".gpx", ".gp", ".xml", ".musicxml", ".mxl", ".atex"}
SAME_ONSET_S = 1e-3


def run_json(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    return json.loads(r.stdout), r.stderr


def placed_again(note):
    return not ({"dead_note", "harmonic"} & set(note["techniques"]))


def key(n):
    return (n["track"], round(n["onset"], 6), n["pitch"])


def agreement(ours, theirs):
    """(notes compared, notes on the file's own string and fret)."""
    pool = {}
    for n in ours:
        pool.setdefault(key(n), []).append((n["string"], n["fret"]))
    compared = agreed = 0
    for n in theirs:
        if not placed_again(n):
            continue
        compared += 1
        places = pool.get(key(n), [])
        if (n["string"], n["fret"]) in places:
            places.remove((n["string"], n["fret"]))
            agreed += 1
        elif places:
            places.pop(0)  # a unison: the other note of the pair takes the other place
    return compared, agreed


def string_collisions(notes):
    """Chords (one track, one onset) with two notes on one string."""
    collisions = 0
    by_track = {}
    for n in sorted(notes, key=lambda n: (n["track"], n["onset"])):
        by_track.setdefault(n["track"], []).append(n)
    for group in by_track.values():
        start, strings = None, set()
        for n in group:
            if start is None or n["onset"] - start > SAME_ONSET_S:
                start, strings = n["onset"], set()
            if n["string"] in strings:
                collisions += 1
            strings.add(n["string"])
    return collisions


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frethand", required=True)
    ap.add_argument("--performer", default="neural", choices=["neural", "procedural"])
    ap.add_argument("--min-agreement", type=float, default=0.80)
    ap.add_argument("--max-f1-change", type=float, default=0.02)
    ap.add_argument("paths", nargs="+", type=pathlib.Path)
    args = ap.parse_args()
    missing = [str(p) for p in args.paths if not p.exists()]
    if missing:
        print("FAIL: no such file or folder: " + ", ".join(missing))
        return 1
    files = []
    for p in args.paths:
        files += sorted(f for f in p.rglob("*") if f.suffix.lower() in SUFFIXES) if p.is_dir() else [p]

    failures = []
    total_compared = total_agreed = 0
    print(f"{'file':46} {'agree':>11} {'share':>6} {'drop':>4} {'F1 file':>8} {'F1 re':>7}")
    for f in files:
        notes = [args.frethand, "notes", str(f), "--as-written", "--json"]
        theirs, _ = run_json(notes + ["--unplaced"])
        tabbed = [n for n in theirs["notes"] if n["string"] > 0 and n["pitch"] >= 0]
        if not tabbed:
            continue  # pitch only (MusicXML without TAB): nothing to compare with
        ours, _ = run_json(notes + ["--reassign"])
        compared, agreed = agreement(ours["notes"], tabbed)
        dropped = len(theirs["notes"]) - len(ours["notes"])
        evaluate = [args.frethand, "eval", str(f), "--json", "--performer", args.performer]
        before, _ = run_json(evaluate)
        after, _ = run_json(evaluate + ["--reassign"])
        total_compared += compared
        total_agreed += agreed
        name = str(f.relative_to(f.parents[1]) if len(f.parents) > 1 else f)
        print(f"{name:46} {agreed:>5}/{compared:<5} {agreed / max(compared, 1):6.3f} "
              f"{dropped:4} {before['f1']:8.4f} {after['f1']:7.4f}")
        collisions = string_collisions(ours["notes"])
        if collisions:
            failures.append(f"{name}: {collisions} notes on a string another note of the chord has")
        if after["unplayable_notes"] > before["unplayable_notes"] or (
                after["unplayable_notes"] and dropped == 0):
            failures.append(f"{name}: {after['unplayable_notes']} notes the planner cannot finger "
                            f"(the file: {before['unplayable_notes']})")
        if dropped and before["unplayable_notes"] == 0 and string_collisions(theirs["notes"]) == 0:
            failures.append(f"{name}: {dropped} notes dropped that the file plays")
        if after["f1"] < before["f1"] - args.max_f1_change:
            failures.append(f"{name}: F1 {after['f1']:.4f} re-assigned, {before['f1']:.4f} as "
                            f"written (more than {args.max_f1_change} lower)")
    if total_compared == 0:
        print("FAIL: no file with tabbed notes")
        return 1
    share = total_agreed / total_compared
    print(f"pooled: {total_agreed}/{total_compared} notes on the file's own string and fret "
          f"({share:.3f}; at least {args.min_agreement} wanted)")
    if share < args.min_agreement:
        failures.append(f"pooled agreement {share:.3f} < {args.min_agreement}")
    for line in failures:
        print("FAIL", line)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
