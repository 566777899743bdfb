#!/usr/bin/env python3
"""Compares `frethand notes FILE --as-written --json` with alphaTab (dump.mjs) on every tab file of
a group: the notes in written order, each bar once (compare_played.py checks the played order).

Same note count, same (string, fret) and sounding pitch each, onset and duration within 1 ms,
same finger where alphaTab has one. Notes are matched in (track, onset, string, fret, pitch)
order. A MusicXML part without a TAB staff is compared by its pitches (string 0, fret 0), read
unplaced. frethand's dead notes
are dropped before comparing: alphaTab's dump skips them (docs/reader_differences.md).

usage: compare.py --frethand BIN --group {musicxml,alphatex,gp} FILE_OR_DIR...
Exit 0 all equal, 1 a difference or a FILE_OR_DIR that does not exist, 77 skipped (node or
node_modules missing: run `npm ci` here).
"""
import argparse
import pathlib
import shutil
import sys
import tempfile

from oracle import GROUPS, as_alphatab_reads, files_of, not_ready, run_json

HERE = pathlib.Path(__file__).resolve().parent
TOLERANCE_S = 1e-3
# Files whose fingers differ on purpose (docs/reader_differences.md): not compared there.
FINGERS_DIFFER = {
    "32a-Notations.xml": "several <fingering> or <pluck> on a note: frethand reads the first, alphaTab the last",
}


def key(n):
    return (n["track"], round(n["onset"], 6), n["string"], n["fret"], n["pitch"])


def compare(ours, theirs, fingers=True):
    """Returns a list of differences (strings)."""
    diffs = []
    mine = sorted((n for n in ours["notes"] if "dead_note" not in n["techniques"]), key=key)
    ref = sorted(theirs["notes"], key=key)
    if len(mine) != len(ref):
        diffs.append(f"note count {len(mine)} (frethand) vs {len(ref)} (alphaTab)")
    for i, (a, b) in enumerate(zip(mine, ref)):
        where = f"note {i} (alphaTab: track {b['track']} string {b['string']} fret {b['fret']} at {b['onset']:.4f}s)"
        if (a["track"], a["string"], a["fret"]) != (b["track"], b["string"], b["fret"]):
            diffs.append(f"{where}: frethand has track {a['track']} string {a['string']} fret {a['fret']} at {a['onset']:.4f}s")
        if a["pitch"] != b["pitch"]:
            diffs.append(f"{where}: pitch {a['pitch']} vs {b['pitch']}")
        if abs(a["onset"] - b["onset"]) > TOLERANCE_S:
            diffs.append(f"{where}: onset {a['onset']:.6f} vs {b['onset']:.6f}")
        if abs(a["duration"] - b["duration"]) > TOLERANCE_S:
            diffs.append(f"{where}: duration {a['duration']:.6f} vs {b['duration']:.6f}")
        if fingers and b["finger"] is not None and a["finger"] != b["finger"]:
            diffs.append(f"{where}: finger {a['finger']} vs {b['finger']}")
        # The right hand's marks (absent from our JSON where not written).
        if fingers and a.get("right_finger") != b["right_finger"]:
            diffs.append(f"{where}: right-hand finger {a.get('right_finger')} vs {b['right_finger']}")
        if a.get("pick_stroke", "none") != b["pick_stroke"]:
            diffs.append(f"{where}: pick stroke {a.get('pick_stroke', 'none')} vs {b['pick_stroke']}")
        if len(diffs) > 12:
            diffs.append("...")
            break
    if ref and theirs["tuning"] and ours["tuning"] != theirs["tuning"]:
        diffs.append(f"tuning {ours['tuning']} vs {theirs['tuning']}")
    if abs(ours["tempo_bpm"] - theirs["tempo_bpm"]) > 1e-6:
        diffs.append(f"tempo {ours['tempo_bpm']} vs {theirs['tempo_bpm']}")
    return diffs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frethand", required=True)
    ap.add_argument("--group", required=True, choices=sorted(GROUPS))
    ap.add_argument("paths", nargs="+")
    args = ap.parse_args()
    code = not_ready(HERE, args.paths)
    if code is not None:
        return code
    node = shutil.which("node")
    files = files_of(args.paths, GROUPS[args.group])
    if not files:
        print("no files to compare")
        return 1
    failed = 0
    tmp = tempfile.TemporaryDirectory()
    for f in files:
        f = as_alphatab_reads(f, tmp.name)
        theirs, warn = run_json([node, str(HERE / "dump.mjs"), str(f)])
        if theirs is None:
            print(f"FAIL {f}: alphaTab could not read it: {warn}")
            failed += 1
            continue
        ours, err = run_json([args.frethand, "notes", str(f), "--as-written", "--json", "--unplaced"])
        if ours is None:
            print(f"FAIL {f}: frethand: {err}")
            failed += 1
            continue
        diffs = compare(ours, theirs, fingers=f.name not in FINGERS_DIFFER)
        n = len(theirs["notes"])
        fingered = sum(x["finger"] is not None for x in theirs["notes"])
        if diffs:
            failed += 1
            print(f"FAIL {f} ({n} notes):")
            for d in diffs:
                print("    " + d)
        else:
            print(f"ok   {f}: {n} notes, {fingered} fingered")
    print(f"{len(files) - failed}/{len(files)} files agree with alphaTab")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
