#!/usr/bin/env python3
"""The `frethand notes` contract on good and bad input.

Good files: exit 0 and one JSON document of the documented shape, which read back (as
FILE.notes.json, and as FILE.json for the detection by content) prints the same JSON again. Bad files (every corpus and
fixture file cut at 16 points, with bytes flipped, plus hand-made garbage): exit 0 or 2, never
anything else (a crash, a sanitizer abort, a hang); on 2, stdout is empty and stderr is exactly
one line "FILE:LINE:COL: message" (text formats) or "FILE: offset N: message" (binary ones).

usage: io_cli_test.py --frethand BIN FOLDER...   (every tab file under each FOLDER; CTest runs
it on tests/fixtures/io and, apart, on the shared corpus)
"""
import argparse
import json
import pathlib
import random
import re
import subprocess
import sys
import tempfile

TEXT = {".xml", ".musicxml", ".atex", ".jams", ".json", ".tab", ".txt"}
BINARY = {".gp3", ".gp4", ".gp5", ".gpx", ".gp", ".mxl", ".zip", ".mid", ".midi"}
KEYS = {"string", "fret", "pitch", "onset", "duration", "finger", "track", "bar", "techniques"}
OPTIONAL_KEYS = {"right_finger", "pick_stroke"}  # written only where a note has the mark


def run(frethand, path, *extra):
    return subprocess.run([frethand, "notes", str(path), "--json", *extra], capture_output=True,
                          text=True, errors="replace", timeout=60)


def check_round_trip(frethand, path, json_text, tmp, failures):
    for name in (f"{path.name}.notes.json", f"{path.name}.json"):
        copy = pathlib.Path(tmp) / name
        copy.write_text(json_text)
        for extra in ((), ("--as-written",)):
            r = run(frethand, copy, *extra)
            if r.returncode != 0 or r.stdout != json_text:
                failures.append(f"{path}: read back as {name} {' '.join(extra)}: exit "
                                f"{r.returncode}, {'same' if r.stdout == json_text else 'other'} "
                                f"JSON: {r.stderr.strip()}")


def check_good(frethand, path, tmp, failures):
    r = run(frethand, path)
    if r.returncode != 0:
        failures.append(f"{path}: exit {r.returncode}: {r.stderr.strip()}")
        return
    check_round_trip(frethand, path, r.stdout, tmp, failures)
    doc = json.loads(r.stdout)
    if set(doc) - {"track_capos"} != {"tuning", "track_tunings", "tempo_bpm", "played_bars", "notes"} or any(not KEYS <= set(n) <= KEYS | OPTIONAL_KEYS for n in doc["notes"]):
        failures.append(f"{path}: JSON keys differ from the documented shape")
    for n in doc["notes"]:
        if n["finger"] is not None and n["finger"] not in range(5):
            failures.append(f"{path}: finger {n['finger']}")
        if n.get("right_finger", 0) not in range(5):
            failures.append(f"{path}: right_finger {n['right_finger']}")
        if n.get("pick_stroke", "down") not in ("down", "up"):
            failures.append(f"{path}: pick_stroke {n['pick_stroke']}")
        # string 0: a pitch-only note (MIDI, MusicXML without TAB), not on a string yet.
        pitch_only = n["string"] == 0 and n["fret"] == 0 and 0 <= n["pitch"] <= 127
        if (not pitch_only and not 1 <= n["string"] <= len(doc["tuning"])) or n["duration"] < 0:
            failures.append(f"{path}: bad note {n}")
        tuning = (doc["track_tunings"][n["track"]] if doc["track_tunings"]
                  and doc["track_tunings"][n["track"]] else doc["tuning"])
        capos = doc.get("track_capos", [])
        capo = capos[n["track"]] if n["track"] < len(capos) else 0
        if not pitch_only and n["pitch"] != tuning[n["string"] - 1] + capo + n["fret"]:
            failures.append(f"{path}: pitch {n['pitch']} is not the tuning's for {n}")


def check_capo(frethand, path, failures):
    """--capo 3 --reassign places every note again from its pitch with frets counted from the
    capo (as the file's own capo is written): track_capos [3], each pitch its string's open pitch
    + 3 + fret, the same pitches at the same onsets as the file's (less those below the capo's
    lowest string, each a warning)."""
    before, after = run(frethand, path), run(frethand, path, "--capo", "3", "--reassign")
    if before.returncode or after.returncode:
        failures.append(f"{path} --capo 3 --reassign: exit {after.returncode}: {after.stderr.strip()}")
        return
    old, new = json.loads(before.stdout), json.loads(after.stdout)
    tuning = new["tuning"]
    pitches = lambda doc: sorted((round(n["onset"], 6), n["pitch"]) for n in doc["notes"]
                                 if n["pitch"] >= min(tuning) + 3)
    below = len(old["notes"]) - len(pitches(old))
    if new.get("track_capos") != [3] or pitches(old) != pitches(new) or \
            after.stderr.count("is dropped") != below:
        failures.append(f"{path} --capo 3 --reassign: track_capos {new.get('track_capos')}, "
                        f"{'same' if pitches(old) == pitches(new) else 'other'} pitches, "
                        f"{after.stderr.count('is dropped')} dropped of {below} below the capo")
    for n in new["notes"]:
        if n["fret"] < 0 or n["pitch"] != tuning[n["string"] - 1] + 3 + n["fret"]:
            failures.append(f"{path} --capo 3 --reassign: {n} is not fret {n['fret']} from the capo")
            break


def check_bad(frethand, path, shown, suffix, failures):
    r = run(frethand, path)
    if r.returncode == 0:
        return
    lines = r.stderr.splitlines()
    pattern = (rf"^{re.escape(str(path))}:\d+:\d+: \S" if suffix in TEXT
               else rf"^{re.escape(str(path))}: offset \d+: \S")
    if r.returncode != 2:
        failures.append(f"{shown}: exit {r.returncode} (want 0 or 2): {r.stderr[-300:]}")
    elif r.stdout or len(lines) != 1 or not re.match(pattern, lines[0]):
        failures.append(f"{shown}: error output is not one '{pattern}' line: {r.stderr[:300]!r}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frethand", required=True)
    ap.add_argument("folders", nargs="+", type=pathlib.Path)
    args = ap.parse_args()
    for root in args.folders:
        if not root.is_dir():
            print(f"FAIL: {root} is not a folder")
            return 1
    files = [f for root in args.folders
             for f in sorted(root.rglob("*")) if f.is_file() and f.suffix.lower() in TEXT | BINARY
             and "no_tab" not in f.name and "mismatch" not in f.name and f.suffix != ".zip"
             and "malformed" not in f.parts]
    if not files:
        print(f"FAIL: no tab files under {', '.join(map(str, args.folders))}")
        return 1
    failures = []
    rng = random.Random(3)
    checked = 0
    with tempfile.TemporaryDirectory() as tmp:
        capo_files = [f for f in files if f.stem == "capo"]
        for f in capo_files:
            check_capo(args.frethand, f, failures)
        for f in files:
            check_good(args.frethand, f, tmp, failures)
            data = f.read_bytes()
            suffix = f.suffix.lower()
            variants = [data[: len(data) * k // 16] for k in range(16)]
            for _ in range(8):
                b = bytearray(data)
                for _ in range(1 + len(b) // 500):
                    b[rng.randrange(len(b))] = rng.randrange(256)
                variants.append(bytes(b))
            for i, v in enumerate(variants):
                bad = pathlib.Path(tmp) / f"{f.stem}_{i}{f.suffix}"
                bad.write_bytes(v)
                check_bad(args.frethand, bad, f"{f.name} variant {i}", suffix, failures)
                checked += 1
        # Garbage with each extension, an empty file, a folder, a missing file.
        for suffix in sorted(TEXT | BINARY):
            bad = pathlib.Path(tmp) / f"garbage{suffix}"
            bad.write_bytes(bytes(rng.randrange(256) for _ in range(300)))
            check_bad(args.frethand, bad, bad.name, suffix, failures)
            checked += 1
        for bad, suffix in ((pathlib.Path(tmp) / "empty.gp5", ".gp5"), (pathlib.Path(tmp), ".gp"),
                            (pathlib.Path(tmp) / "missing.gp5", ".gp5")):
            if bad.name == "empty.gp5":
                bad.write_bytes(b"")
            r = run(args.frethand, bad)
            if r.returncode != 2 or len(r.stderr.splitlines()) != 1:
                failures.append(f"{bad}: exit {r.returncode}, stderr {r.stderr!r}")
            checked += 1
        r = run(args.frethand, files[0], "--track", "99")
        if r.returncode != 2 or "--track 99 does not exist" not in r.stderr:
            failures.append(f"--track 99: exit {r.returncode}, stderr {r.stderr!r}")
    for line in failures[:40]:
        print("FAIL", line)
    print(f"{len(files)} good files ({len(capo_files)} placed again with --capo 3), {checked} bad "
          f"inputs, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
