#!/usr/bin/env python3
"""`frethand tab` written back: every file is written as MusicXML, alphaTex and ASCII tab, and the
written files are read again.

1. Our own readers read all three back with the notes `frethand notes FILE --json` gives: string,
   fret, sounding pitch (so the capo is written: frets count from it), onset and duration within
   1 ms per track (tracks counted from 0, as the writers write
   only tracks with notes); for ASCII tab (one track, durations by its rule that a note lasts
   until the next onset) the first track's string, fret and onset, and the duration of every
   note that lasts until the next onset in its block. Where the writer warns that it moved
   notes onto written values (a note too short to write) or cannot hold the tempo changes
   (ASCII tab), the notes in order.
2. alphaTab (dump.mjs) reads our MusicXML and alphaTex as our readers do (compare.py's rules:
   string, fret, onset and duration within 1 ms, fingers, tuning and tempo; dead notes left out,
   as alphaTab's dump leaves them out).

Files whose notes have only a pitch (MIDI, MusicXML without TAB) are placed on strings first, as
`frethand tab` does; the comparison is with those placed notes.

usage: tab_roundtrip.py --frethand BIN FILE_OR_DIR...
Exit 0 all agree, 1 a difference or a FILE_OR_DIR that does not exist, 77 skipped (node or
node_modules missing: run `npm ci` here).
"""
import argparse
import bisect
import pathlib
import shutil
import subprocess
import sys
import tempfile

from compare import compare
from oracle import ALL_SUFFIXES, files_of, not_ready, run_json

HERE = pathlib.Path(__file__).resolve().parent
TOLERANCE_S = 1e-3
SUFFIXES = ALL_SUFFIXES - {".gpif"} | {".mid", ".midi", ".txt", ".json"}


def run(cmd):
    """(None, stderr) when cmd succeeds, else (what it printed, "")."""
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if r.returncode == 0:
        return None, r.stderr
    return r.stderr.strip() or f"exit {r.returncode}", ""


def key(n):
    return (n["track"], round(n["onset"], 6), n["string"], n["fret"])


def same_notes(ours, back, durations=True, onsets=True, ascii=False):
    """Differences between the notes written and the notes read back (without onsets: in the
    same order; ascii: a dead note is an x, fret 0)."""
    a, b = sorted(ours, key=key), sorted(back, key=key)
    if len(a) != len(b):
        return [f"{len(b)} notes read back, {len(a)} written"]
    diffs = []
    for i, (x, y) in enumerate(zip(a, b)):
        where = f"note {i} (track {x['track']} string {x['string']} fret {x['fret']} at {x['onset']:.4f}s)"
        fret = x["fret"] if not (ascii and "dead_note" in x["techniques"]) else 0  # ASCII x
        if (x["track"], x["string"], fret) != (y["track"], y["string"], y["fret"]):
            diffs.append(f"{where}: read back as track {y['track']} string {y['string']} fret {y['fret']}")
        elif x["pitch"] != y["pitch"] and fret == x["fret"]:  # the capo is written too
            diffs.append(f"{where}: pitch {y['pitch']} read back, {x['pitch']} written")
        if onsets and abs(x["onset"] - y["onset"]) > TOLERANCE_S:
            diffs.append(f"{where}: onset {y['onset']:.6f}")
        if durations and abs(x["duration"] - y["duration"]) > TOLERANCE_S:
            diffs.append(f"{where}: duration {y['duration']:.6f}, written {x['duration']:.6f}")
        if len(diffs) > 12:
            return diffs + ["..."]
    return diffs


def ascii_notes(ours, back, timed):
    """Differences for ASCII tab: the first track's notes by string, fret and onset (of two at
    one onset on one string the higher fret, as the format holds one); durations where the note
    lasts until the next onset and that onset is in the same staff block. Not `timed` (the
    writer warned that tempo changes or times are not written): string and fret in order."""
    first = min((n["track"] for n in ours), default=0)
    highest = {}
    for n in ours:
        if n["track"] == first:
            at = (round(n["onset"], 6), n["string"])
            if at not in highest or n["fret"] > highest[at]["fret"]:
                highest[at] = dict(n, track=0)
    mine = list(highest.values())
    diffs = same_notes(mine, back, durations=False, onsets=timed, ascii=True)
    if diffs or not timed:
        return diffs
    onsets = sorted({round(n["onset"], 6) for n in back})
    block = {round(n["onset"], 6): n["bar"] for n in back}
    for x, y in zip(sorted(mine, key=key), sorted(back, key=key)):
        k = bisect.bisect_right(onsets, round(y["onset"], 6) + 1e-6)
        if k == len(onsets) or block[onsets[k]] != y["bar"]:
            continue
        if abs(x["onset"] + x["duration"] - onsets[k]) <= TOLERANCE_S and \
                abs(y["duration"] - x["duration"]) > TOLERANCE_S:
            diffs.append(f"string {x['string']} fret {x['fret']} at {x['onset']:.4f}s: duration "
                         f"{y['duration']:.6f}, written {x['duration']:.6f}")
    return diffs[:13]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frethand", required=True)
    ap.add_argument("paths", nargs="+")
    args = ap.parse_args()
    code = not_ready(HERE, args.paths)
    if code is not None:
        return code
    node = shutil.which("node")
    files = [f for f in files_of(args.paths, SUFFIXES) if not f.name.startswith("make_")]
    if not files:
        print("no files to write")
        return 1
    failed = 0
    tmp = pathlib.Path(tempfile.mkdtemp())
    for f in files:
        ours, err = run_json([args.frethand, "notes", str(f), "--json"])
        if ours is None:
            continue  # a file the readers refuse is the readers' tests' business
        # The writers write the tracks that have notes, counted from 0.
        index = {t: i for i, t in enumerate(sorted({n["track"] for n in ours["notes"]}))}
        ours["notes"] = [dict(n, track=index[n["track"]]) for n in ours["notes"]]
        problems = []
        for ext in ("musicxml", "atex", "txt"):
            out = tmp / f"{f.stem}.{ext}"
            err, warnings = run([args.frethand, "tab", str(f), "-o", str(out)])
            if err is not None:
                problems.append(f"{ext}: frethand tab: {err}")
                continue
            back, err = run_json([args.frethand, "notes", str(out), "--as-written", "--json"])
            if back is None:
                problems.append(f"{ext}: frethand reads it back: {err}")
                continue
            # Where the writer says it moved notes onto written values, the order of the notes.
            exact = "moved" not in warnings
            timed = exact and "one tempo" not in warnings and "between the columns" not in warnings
            diffs = ascii_notes(ours["notes"], back["notes"], timed) if ext == "txt" else \
                same_notes(ours["notes"], back["notes"], durations=exact, onsets=exact)
            problems += [f"{ext}, read back by frethand: {d}" for d in diffs]
            if ext == "txt":
                continue
            theirs, err = run_json([node, str(HERE / "dump.mjs"), str(out)])
            if theirs is None:
                problems.append(f"{ext}: alphaTab cannot read it: {err}")
                continue
            # alphaTab reads the written file as we do; its MusicXML importer takes an x notehead
            # for a plain note, not a dead one.
            if ext == "musicxml":
                back["notes"] = [dict(n, techniques=[t for t in n["techniques"] if t != "dead_note"])
                                 for n in back["notes"]]
            problems += [f"{ext}, read by alphaTab: {d}" for d in compare(back, theirs)]
        failed += bool(problems)
        print(f"{'FAIL' if problems else 'ok  '} {f}: {len(ours['notes'])} notes" +
              "".join("\n    " + p for p in problems))
    shutil.rmtree(tmp)
    print(f"{len(files) - failed}/{len(files)} files written and read back with the same notes")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
