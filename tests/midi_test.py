#!/usr/bin/env python3
"""The MIDI reader against files whose content is known without reading them back:

1. the committed fixtures of tests/fixtures/io/midi are what make_midi.py writes now;
2. every good fixture: `frethand notes FILE --json` gives make_midi.py's notes (pitch and track
   exactly, onset and duration within 1 ms, each at string 0 fret 0 with a pitch), the default
   track and every other track with notes (--track N);
3. every malformed fixture: exit 2 and the one line "FILE: offset N: message" make_midi.py names;
4. tabs written as MIDI: `frethand notes TAB --json` written by make_midi.write_midi() (a
   conductor track with tempo changes, one MIDI track per tab track) reads back with the same
   pitches, onsets and durations within 1 ms, track by track;
5. tabs given with --play: their MIDI file, its strings and frets placed from the pitches
   (assign_strings), is performed by the shipped model with IK (`frethand eval MIDI --json`) with
   F1 >= 0.95, or, for a tab the model itself plays below 0.97, within 0.02 of the tab's F1.

usage: midi_test.py --frethand BIN --fixtures DIR [--play TAB]... TAB...
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

TOLERANCE_S = 1e-3


def notes_of(frethand, path, *extra):
    """The notes as the reader gives them: --unplaced, no string assignment."""
    r = subprocess.run([frethand, "notes", str(path), "--json", "--unplaced", *extra],
                       capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise RuntimeError(f"frethand notes {path} {' '.join(extra)}: exit {r.returncode}: "
                           f"{r.stderr.strip()}")
    return json.loads(r.stdout)


def order(notes):
    return sorted(notes, key=lambda n: (n["track"], round(n["onset"], 6), n["pitch"]))


def compare(ours, want, where):
    """Differences between frethand's notes and the expected ones (pitch, onset, duration)."""
    diffs = []
    mine, ref = order(ours), order(want)
    if len(mine) != len(ref):
        return [f"{where}: {len(mine)} notes, want {len(ref)}"]
    for i, (a, b) in enumerate(zip(mine, ref)):
        if (a["pitch"], a["track"]) != (b["pitch"], b["track"]):
            diffs.append(f"{where}: note {i}: pitch {a['pitch']} track {a['track']}, want "
                         f"{b['pitch']} track {b['track']}")
        for key in ("onset", "duration"):
            if abs(a[key] - b[key]) > TOLERANCE_S:
                diffs.append(f"{where}: note {i} (pitch {b['pitch']}): {key} {a[key]:.6f}, want "
                             f"{b[key]:.6f}")
    return diffs[:12]


def check_fixtures(frethand, folder, make_midi, failures):
    for name, song in make_midi.SONGS.items():
        data, default, others = song()
        path = folder / name
        if path.read_bytes() != data:
            failures.append(f"{path}: differs from what make_midi.py writes (run it)")
            continue
        doc = notes_of(frethand, path)
        failures += compare(doc["notes"], default, name)
        for n in doc["notes"]:
            if (n["string"], n["fret"]) != (0, 0):
                failures.append(f"{name}: a MIDI note on string {n['string']} fret {n['fret']}")
        for t, want in others.items():
            failures += compare(notes_of(frethand, path, "--track", str(t))["notes"], want,
                                f"{name} --track {t}")
    for name, (data, error) in make_midi.MALFORMED.items():
        path = folder / "malformed" / name
        if path.read_bytes() != data:
            failures.append(f"{path}: differs from what make_midi.py writes (run it)")
            continue
        r = subprocess.run([frethand, "notes", str(path), "--json", "--unplaced"],
                           capture_output=True, text=True, timeout=60)
        if r.returncode != 2 or r.stdout or r.stderr != f"{path}: {error}\n":
            failures.append(f"{name}: exit {r.returncode}, stderr {r.stderr!r}, want "
                            f"'{path}: {error}'")
    return len(make_midi.SONGS) + len(make_midi.MALFORMED)


MIN_PLAYED_F1 = 0.95


def played_f1(frethand, path, failures):
    """F1 of the shipped model with IK (`frethand eval`), None after a failure."""
    r = subprocess.run([frethand, "eval", str(path), "--json"], capture_output=True, text=True,
                       timeout=600)
    if r.returncode != 0:
        failures.append(f"frethand eval {path.name}: exit {r.returncode}: {r.stderr.strip()}")
        return None
    return json.loads(r.stdout.strip().splitlines()[-1])["f1"]


def check_midi_played(frethand, tab, midi, failures):
    """The MIDI file, its strings placed from the pitches, plays as well as the bar asks: F1 >=
    0.95, and no more than 0.02 below the tab's own F1 where the tab plays below 0.97."""
    f1_tab, f1_midi = played_f1(frethand, tab, failures), played_f1(frethand, midi, failures)
    if f1_tab is None or f1_midi is None:
        return
    floor = min(MIN_PLAYED_F1, f1_tab - 0.02)
    print(f"{midi.name}: F1 {f1_midi:.4f} with IK (the shipped model; the tab: {f1_tab:.4f})")
    if not f1_midi >= floor:
        failures.append(f"{midi.name}: F1 {f1_midi:.4f} < {floor:.4f}")


def check_tab_as_midi(frethand, tab, make_midi, tmp, failures, play=False):
    doc = notes_of(frethand, tab)
    tracks = [[] for _ in range(max(1, len(doc["track_tunings"])))]
    for n in doc["notes"]:
        tracks[n["track"]].append(n)
    midi = pathlib.Path(tmp) / (tab.name + ".mid")
    midi.write_bytes(make_midi.write_midi(tracks))
    checked = 0
    for t, notes in enumerate(tracks):
        if not notes:
            continue
        # A unison written on two strings at one time is one pitch-only note in MIDI.
        longest = {}
        for n in notes:
            key = (n["pitch"], round(n["onset"], 6))
            if key not in longest or n["duration"] > longest[key]["duration"]:
                longest[key] = n
        want = [dict(n, track=t + 1) for n in longest.values()]  # MIDI track 0: the tempo map
        failures += compare(notes_of(frethand, midi, "--track", str(t + 1))["notes"], want,
                            f"{tab.name} as MIDI, track {t}")
        checked += len(want)
    if play:
        check_midi_played(frethand, tab, midi, failures)
    return checked


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frethand", required=True)
    ap.add_argument("--fixtures", required=True, type=pathlib.Path)
    ap.add_argument("--play", action="append", default=[], type=pathlib.Path,
                    help="also perform this tab's MIDI file and check its F1")
    ap.add_argument("tabs", nargs="*", type=pathlib.Path)
    args = ap.parse_args()
    sys.path.insert(0, str(args.fixtures))
    sys.dont_write_bytecode = True  # no __pycache__ in the source tree
    import make_midi

    failures = []
    files = check_fixtures(args.frethand, args.fixtures, make_midi, failures)
    with tempfile.TemporaryDirectory() as tmp:
        notes = sum(check_tab_as_midi(args.frethand, tab, make_midi, tmp, failures)
                    for tab in args.tabs)
        notes += sum(check_tab_as_midi(args.frethand, tab, make_midi, tmp, failures, play=True)
                     for tab in args.play)
    for line in failures[:40]:
        print("FAIL", line)
    print(f"{files} MIDI fixtures, {len(args.tabs) + len(args.play)} tabs as MIDI ({notes} notes), "
          f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
