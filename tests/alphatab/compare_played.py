#!/usr/bin/env python3
"""Compares the played order of `frethand notes FILE --json` with alphaTab's MIDI generator.

alphaTab plays each file through its MidiFileGenerator (midi_dump.mjs), which resolves repeats,
alternate endings and jumps; frethand unrolls the bar table (plan/played_order.hpp). Per stringed
track, the multisets of (onset, MIDI pitch) must agree, onsets within 5 ms, and the bars must be
played in the same order. Our pitch is Note::pitch (the track's tuning of the note's string plus
its fret; a MusicXML part without TAB: its sounding pitch).

Which files: the FILE_OR_DIR arguments given with --fixtures are compared whatever they hold (our
own files for each construct; *.gpif is zipped into a .gp as Content/score.gpif); those given with
--corpus only where alphaTab plays bars in another order than written (the corpus files with
repeats or jumps): the MIDI of the others holds generated notes (trills, tremolo picking) that are
not tab notes.

usage: compare_played.py --frethand BIN [--fixtures PATH...] [--corpus PATH...]
Exit 0 all agree, 1 a difference or a PATH that does not exist, 77 skipped (node or node_modules
missing: run `npm ci` here).
"""
import argparse
import pathlib
import shutil
import sys
import tempfile

from oracle import ALL_SUFFIXES, as_alphatab_reads, files_of, not_ready, run_json

HERE = pathlib.Path(__file__).resolve().parent
TOLERANCE_S = 5e-3


def ours_by_track(ours):
    tracks = {}
    for n in ours["notes"]:
        tracks.setdefault(str(n["track"]), []).append((n["onset"], n["pitch"]))
    return tracks


def match(mine, ref):
    """Differences between two lists of (onset, key): each reference note needs its own note of
    ours with that key within the tolerance."""
    diffs = []
    free = sorted(mine)
    for onset, key in sorted(ref):
        hit = next((i for i, (t, k) in enumerate(free) if k == key and abs(t - onset) <= TOLERANCE_S), None)
        if hit is None:
            diffs.append(f"alphaTab plays key {key} at {onset:.4f}s, frethand does not")
        else:
            free.pop(hit)
        if len(diffs) > 8:
            return diffs + ["..."]
    for t, k in free[:8]:
        diffs.append(f"frethand plays key {k} at {t:.4f}s, alphaTab does not")
    return diffs


def compare(ours, theirs):
    diffs = []
    mine = ours_by_track(ours)
    for track in sorted(set(mine) | set(theirs["tracks"])):
        a, b = mine.get(track, []), theirs["tracks"].get(track, [])
        if len(a) != len(b):
            diffs.append(f"track {track}: {len(a)} notes (frethand) vs {len(b)} (alphaTab)")
        diffs += [f"track {track}: {d}" for d in match(a, [tuple(x) for x in b])]
    bars = ours["played_bars"] or list(range(len(theirs["bars"])))
    if bars != theirs["bars"]:
        diffs.append(f"bars played {bars} (frethand) vs {theirs['bars']} (alphaTab)")
    return diffs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frethand", required=True)
    ap.add_argument("--fixtures", nargs="*", default=[])
    ap.add_argument("--corpus", nargs="*", default=[])
    args = ap.parse_args()
    code = not_ready(HERE, args.fixtures + args.corpus)
    if code is not None:
        return code
    node = shutil.which("node")
    jobs = [(f, True) for f in files_of(args.fixtures, ALL_SUFFIXES)] + [(f, False) for f in files_of(args.corpus, ALL_SUFFIXES)]
    if not jobs:
        print("no files to compare")
        return 1
    failed = compared = agreed = notes = 0
    with tempfile.TemporaryDirectory() as tmp:
        for f, always in jobs:
            source = as_alphatab_reads(f, tmp)
            theirs, warn = run_json([node, str(HERE / "midi_dump.mjs"), str(source)])
            if theirs is None:
                print(f"FAIL {f}: alphaTab could not play it: {warn}")
                failed += 1
                continue
            if not always and theirs["bars"] == list(range(len(theirs["bars"]))):
                continue  # played as written: nothing to unroll
            ours, err = run_json([args.frethand, "notes", str(source), "--json", "--unplaced"])
            if ours is None:
                print(f"FAIL {f}: frethand: {err}")
                failed += 1
                continue
            compared += 1
            diffs = compare(ours, theirs)
            n = sum(len(v) for v in theirs["tracks"].values())
            notes += n
            if diffs:
                failed += 1
                print(f"FAIL {f} ({n} notes, bars {theirs['bars']}):")
                for d in diffs:
                    print("    " + d)
            else:
                agreed += 1
                print(f"ok   {f}: {n} notes as played, {len(theirs['bars'])} bars played")
    print(f"{agreed}/{compared} files ({notes} alphaTab notes) play like alphaTab; "
          f"{len(jobs) - compared - (failed - (compared - agreed))} corpus files play as written")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
