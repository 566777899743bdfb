#!/usr/bin/env python3
"""Contracts of the `frethand` CLI that other code relies on, one check per CTest:

constants        `frethand constants --json` prints exactly weights_tool/cpp_constants.json (the
                 file weights_tool/constants.py reads), and docs/model_format.md §3 lists the
                 architecture fields in the table's order;
network_failure  a model whose output is not finite (every weight finite, so the file loads:
                 decoder.bias and norm.out_std hold 3e38 and overflow float32) stops `frethand
                 eval` and `frethand play` with exit 2 and one line on stderr naming the model,
                 the frame and the reason;
played_length    a song with repeated sections (tests/fixtures/io/played/repeats.atex: 9 bars
                 written, 23 played) is performed and evaluated by `frethand play` and
                 `frethand eval` for its whole played length, and for the written one with
                 --as-written; `frethand notes` lists the bars played;
takes_options    `frethand takes --split S --variants LIST` writes only that split's takes and
                 only those augmentations (index.json and the folders agree), and --no-capture
                 writes no capture_* arrays (header: capture_fps 0, capture and cleanup null),
                 poses equal to truth_poses;
live             `frethand live`: a scale's notes as lines on standard input give the CSV of
                 `--from` the same file (each note fed the synthesizer's lead before its onset),
                 with the goals of `frethand play -o OUT.csv` frame for frame and its fingers on
                 most frames; the same notes as pitch-only lines (TIME pPITCH DURATION), and the
                 scale written as a MIDI file (--from FILE.mid, --realtime), press on every frame
                 only strings and frets that sound a pitch sounding then, and something on the
                 frames that sound a pitch no open string has; a
                 bad line stops it with exit 2 and `stdin: line N:`; --realtime paces the frames
                 to the clock; -o OUT.bvh writes a BVH; with --capo 2, a pitch line that the
                 capo's open string sounds presses nothing, and a string/fret line counts its
                 fret from the capo (fret 3 is pressed at fret 5);
capo             a capo-2 alphaTex tab (frets from the capo) is played with the goals of the same
                 music written without capo at frets from the nut, frame for frame (its fret 3
                 pressed at fret 5, an open string under the capo no goal), the same fingertips,
                 and `frethand eval` gives the same F1 within 0.01.

usage: cli_contract_test.py CHECK --frethand BIN --root SOURCE_DIR
"""
import argparse
import json
import pathlib
import re
import struct
import csv
import io
import subprocess
import sys
import tempfile
import time
import zlib


def doc_field_names(text):
    """Field names of the §3 table: the second column, 'a, b' for two fields, first word each."""
    section = text.split("## 3.")[1].split("\n## ")[0]
    names = []
    for row in re.findall(r"^\| [0-9, ]+ \| ([^|]+) \|", section, re.M):
        names += [part.split()[0] for part in row.split(", ")]
    return names


def check_constants(frethand, root, failures):
    printed = subprocess.run([frethand, "constants", "--json"], check=True, capture_output=True,
                             text=True).stdout
    copy = root / "weights_tool" / "cpp_constants.json"
    if printed != copy.read_text():
        failures.append(f"{copy} is stale: regenerate it with `{frethand} constants --json > "
                        f"{copy}`")
    table = [f["name"] for f in json.loads(printed)["model_file"]["architecture_fields"]]
    documented = doc_field_names((root / "docs" / "model_format.md").read_text())
    if documented != table:
        failures.append(f"docs/model_format.md §3 lists {documented}, the table {table}")
    sys.path.insert(0, str(root))
    from weights_tool import constants  # reads the committed copy, without torch
    if constants.POSE_SIZE != json.loads(printed)["pose"]["size"]:
        failures.append("weights_tool.constants does not read the copy")


def overflowing(model):
    """The bytes of `model` with decoder.bias and norm.out_std set to 3e38 (fp32 tensors)."""
    b = bytearray(model)
    table, count = struct.unpack_from("<II", b, 24)
    payload = struct.unpack_from("<Q", b, 32)[0]
    for i in range(count):
        e = table + 96 * i
        if b[e:e + 48].rstrip(b"\0").decode() in ("decoder.bias", "norm.out_std"):
            dtype = struct.unpack_from("<I", b, e + 48)[0]
            offset, nbytes = struct.unpack_from("<QQ", b, e + 72)
            assert dtype == 0, "fp32 tensors expected"
            for k in range(nbytes // 4):
                struct.pack_into("<f", b, payload + offset + 4 * k, 3e38)
    struct.pack_into("<I", b, 56, zlib.crc32(bytes(b[payload:])))  # payload checksum
    return bytes(b)


def check_network_failure(frethand, root, failures):
    tab = root / "examples" / "tabs" / "demo.txt"
    with tempfile.TemporaryDirectory() as tmp:
        broken = pathlib.Path(tmp) / "broken.fhm"
        model = root / "weights_tool" / "models" / "baseline.fhm"
        broken.write_bytes(overflowing(model.read_bytes()))
        for cmd in (["eval", str(tab), "--json"], ["play", str(tab), "-o", f"{tmp}/out.csv"]):
            r = subprocess.run([frethand, *cmd, "--model", str(broken)], capture_output=True,
                               text=True, timeout=120)
            want = (f"{broken}: the network failed at frame 0 (0.000 s): "
                    "the network's output is not finite")
            if r.returncode != 2 or r.stderr.splitlines() != [want] or r.stdout:
                failures.append(f"frethand {cmd[0]}: exit {r.returncode}, "
                                f"stdout {r.stdout[:200]!r}, stderr {r.stderr[:300]!r}")


def check_played_length(frethand, root, failures):
    tab = root / "tests" / "fixtures" / "io" / "played" / "repeats.atex"
    fps, tail, bar_s = 60, 0.5, 4 * 0.6  # 4/4 at 100 BPM; the procedural performer's tail
    for extra, bars in (([], 23), (["--as-written"], 9)):
        want = int(-(-round((bars * bar_s + tail) * fps * 1e6) // 1e6))  # ceil, as frame_count
        r = subprocess.run([frethand, "eval", str(tab), "--performer", "procedural", "--json", *extra],
                           capture_output=True, text=True, timeout=300)
        frames = json.loads(r.stdout)["frames"] if r.returncode == 0 else None
        if frames is None or abs(frames - want) > 1:
            failures.append(f"frethand eval {extra}: {frames} frames, want {want} ({r.stderr[:200]})")
        with tempfile.TemporaryDirectory() as tmp:
            out = pathlib.Path(tmp) / "take.csv"
            r = subprocess.run([frethand, "play", str(tab), "--performer", "procedural", "-o", str(out),
                                *extra], capture_output=True, text=True, timeout=300)
            rows = len(out.read_text().splitlines()) - 1 if r.returncode == 0 else None
            if rows is None or abs(rows - want) > 1:
                failures.append(f"frethand play {extra}: {rows} frames, want {want} ({r.stderr[:200]})")
        notes = json.loads(subprocess.run([frethand, "notes", str(tab), "--json", *extra], check=True,
                                          capture_output=True, text=True).stdout)
        played = notes["played_bars"] or sorted({n["bar"] for n in notes["notes"]})
        if len(played) != bars:
            failures.append(f"frethand notes {extra}: bars {played}, want {bars} bars")


def check_takes_options(frethand, root, failures):
    import numpy as np
    with tempfile.TemporaryDirectory() as tmp:
        for split, extra in (("validation", ["--no-capture"]), ("test", [])):
            out = pathlib.Path(tmp) / split
            r = subprocess.run([frethand, "takes", "--out", str(out), "--scale", "0.05",
                                "--kind", "melody", "--split", split,
                                "--variants", "original,reverse", *extra],
                               capture_output=True, text=True, timeout=300)
            if r.returncode != 0:
                failures.append(f"frethand takes {extra}: exit {r.returncode}: {r.stderr[-300:]}")
                continue
            takes = json.loads((out / "index.json").read_text())["takes"]
            if not takes or {t["split"] for t in takes} != {split}:
                failures.append(f"--split {split}: index.json splits {[t['split'] for t in takes]}")
            if sorted({t["augmentation"] for t in takes}) != ["original", "reverse"]:
                failures.append(f"--variants: augmentations {[t['augmentation'] for t in takes]}")
            if sorted(p.name for p in out.iterdir()) != ["index.json", split]:
                failures.append(f"--split {split}: {sorted(p.name for p in out.iterdir())}")
            captures = sorted(p.name for p in out.glob("*/*/capture_*.npy"))
            for t in takes:
                h = json.loads((out / t["path"] / "header.json").read_text())
                captured = h["capture_fps"] > 0
                if extra and (captured or h["capture"] is not None or h["cleanup"] is not None):
                    failures.append(f"--no-capture: {t['name']} header has capture fields")
                if extra and not np.array_equal(np.load(out / t["path"] / "poses.npy"),
                                                np.load(out / t["path"] / "truth_poses.npy")):
                    failures.append(f"--no-capture: {t['name']} poses differ from truth_poses")
                if not extra and captured != (t["augmentation"] == "original"):
                    failures.append(f"capture: {t['name']} capture_fps {h['capture_fps']}")
            if bool(extra) == bool(captures):
                failures.append(f"{extra}: capture arrays {captures[:4]}")
    r = subprocess.run([frethand, "takes", "--out", "unused", "--variants", "original,twice"],
                       capture_output=True, text=True)
    if r.returncode != 1 or "bad argument" not in r.stderr:
        failures.append(f"--variants with an unknown name: exit {r.returncode}")


def check_live(frethand, root, failures):
    tab = root / "examples" / "tabs" / "scales" / "G_major.musicxml"
    notes = json.loads(subprocess.run([frethand, "notes", str(tab), "--json"], check=True,
                                      capture_output=True, text=True).stdout)["notes"]
    lines = "".join(f"{n['onset']!r} {n['string']} {n['fret']} {n['duration']!r}\n" for n in notes)
    live = lambda args, stdin="": subprocess.run([frethand, "live", *args], input=stdin,
                                                 capture_output=True, text=True, timeout=300)
    from_file, from_stdin = live(["--from", str(tab)]), live([], lines)
    # Both hands by default; the fretting hand's columns are the same from a file and from
    # standard input, and --hands left writes those alone. The picking hand also reads the
    # file's tempo (its beats: pick directions), so at the 120 BPM standard input assumes the
    # whole output is the same.
    left_only = live(["--hands", "left"], lines)
    is_picking = lambda column: column.startswith(("r_", "plectrum_"))

    def columns(out, keep):
        rows = list(csv.reader(io.StringIO(out)))
        kept = [i for i, c in enumerate(rows[0] if rows else []) if keep(c)]
        return [[r[i] for i in kept] for r in rows]

    fretting = lambda out: columns(out, lambda c: not is_picking(c))
    picking = lambda out: columns(out, is_picking)[0]
    if from_file.returncode or from_stdin.returncode or left_only.returncode \
            or fretting(from_file.stdout) != fretting(from_stdin.stdout) \
            or fretting(from_stdin.stdout) != columns(left_only.stdout, lambda c: True):
        failures.append(f"live --from, standard input and --hands left: other fretting hands, "
                        f"exit {from_file.returncode}, {from_stdin.returncode}, "
                        f"{left_only.returncode}, {from_stdin.stderr[:300]!r}")
    # pose, four pads, the plectrum tip, the elbow and the forearm's contact
    if len(picking(from_stdin.stdout)) != 31 + 12 + 3 + 6 or picking(left_only.stdout) \
            or "picking hand: pick" not in from_stdin.stderr:
        failures.append(f"live: picking columns {picking(from_stdin.stdout)[:5]}... by default, "
                        f"{picking(left_only.stdout)} with --hands left; {from_stdin.stderr!r}")
    with tempfile.TemporaryDirectory() as tmp:
        at_120 = pathlib.Path(tmp) / "scale.notes.json"
        score = json.loads(subprocess.run([frethand, "notes", str(tab), "--json"], check=True,
                                          capture_output=True, text=True).stdout)
        at_120.write_text(json.dumps({**score, "tempo_bpm": 120}))
        if live(["--from", str(at_120)]).stdout != from_stdin.stdout:
            failures.append("live --from a 120 BPM file and its notes on standard input differ")
        # live's BVH has play's skeleton: both hands, the picking wrist under its forearm.
        bvh = {name: pathlib.Path(tmp) / f"{name}.bvh" for name in ("live", "play")}
        live(["--from", str(tab), "-o", str(bvh["live"])])
        subprocess.run([frethand, "play", str(tab), "-o", str(bvh["play"])], capture_output=True,
                       timeout=300)
        hierarchy = {k: p.read_text().split("MOTION")[0] if p.exists() else "" for k, p in bvh.items()}
        if hierarchy["live"] != hierarchy["play"] or "JOINT forearm_r" not in hierarchy["live"]:
            failures.append("live -o OUT.bvh: another skeleton than play's, or no forearm")
    with tempfile.TemporaryDirectory() as tmp:
        played = pathlib.Path(tmp) / "play.csv"
        subprocess.run([frethand, "play", str(tab), "-o", str(played)], check=True,
                       capture_output=True, timeout=300)
        whole = list(csv.DictReader(played.open()))
        bvh = pathlib.Path(tmp) / "live.bvh"
        r = live(["-o", str(bvh)], lines)
        text = bvh.read_text() if bvh.exists() else ""
        if r.returncode or not text.startswith("HIERARCHY") or "JOINT wrist_r" not in text \
                or "JOINT plectrum" not in text:
            failures.append(f"live -o OUT.bvh: exit {r.returncode}, both hands "
                            f"{'JOINT wrist_r' in text}, {r.stderr[:300]!r}")
    rows = list(csv.DictReader(io.StringIO(from_file.stdout)))
    goals = [f"goal_s{s}" for s in range(1, 7)]
    fingers = [f"goal_finger_s{s}" for s in range(1, 7)] + ["hand_position"]
    if len(rows) != len(whole) or any(a[g] != b[g] for a, b in zip(rows, whole) for g in goals):
        failures.append(f"live: {len(rows)} frames, play {len(whole)}, or other goals")
    fingered = [(a, b) for a, b in zip(rows, whole) if any(b[g] != "0" for g in goals)]
    same = sum(all(a[c] == b[c] for c in fingers) for a, b in fingered)
    if not fingered or same < 0.9 * len(fingered):  # measured: every frame
        failures.append(f"live: the fingers of play on {same} of {len(fingered)} frames")
    # Pitch-only lines: every frame's goals sound pitches sounding then (standard tuning).
    tuning = [64, 59, 55, 50, 45, 40]
    pitch_lines = "".join(f"{n['onset']!r} p{n['pitch']} {n['duration']!r}\n" for n in notes)

    def check_pitch_frames(what, out):
        frames = list(csv.DictReader(io.StringIO(out)))
        wrong = pressing = note_frames = 0
        for row in frames:
            t = float(row["time"])
            sounding = {n["pitch"] for n in notes if n["onset"] <= t < n["onset"] + n["duration"]}
            pressed = {tuning[s - 1] + int(row[f"goal_s{s}"]) for s in range(1, 7)
                       if row[f"goal_s{s}"] != "0"}
            wrong += not pressed <= sounding
            if sounding - set(tuning):  # a pitch no open string sounds: something is pressed
                note_frames += 1
                pressing += bool(pressed)
        if len(frames) != len(whole) or wrong or pressing < 0.95 * note_frames:
            failures.append(f"live {what}: {len(frames)} frames (play {len(whole)}), {wrong} "
                            f"pressing other pitches, {pressing} of {note_frames} pressing")

    r = live([], pitch_lines)
    if r.returncode:
        failures.append(f"live with pitch lines: exit {r.returncode}, {r.stderr[:300]!r}")
    check_pitch_frames("with pitch lines", r.stdout)
    sys.path.insert(0, str(root / "tests" / "fixtures" / "io" / "midi"))
    import make_midi
    with tempfile.TemporaryDirectory() as tmp:
        mid = pathlib.Path(tmp) / "scale.mid"
        mid.write_bytes(make_midi.write_midi([notes], tempos=((0, 500000),)))
        start = time.monotonic()
        r = live(["--from", str(mid), "--realtime"])
        seconds = time.monotonic() - start
        end = max(n["onset"] + n["duration"] for n in notes)
        if r.returncode or seconds < end:
            failures.append(f"live --from FILE.mid --realtime: exit {r.returncode} after "
                            f"{seconds:.1f} s of {end:.1f}, {r.stderr[:300]!r}")
        check_pitch_frames("--from FILE.mid --realtime", r.stdout)
    for text, line, what in (("0.5 2 5 0.4\n1.0 p200 0.4\n", 2, "PITCH 'p200'"),
                             ("0.5 E1 0.4\n", 1, "outside this guitar's range E2..E6"),
                             ("0.5 7 5 0.4\n", 1, "STRING '7'"), ("0.5 2 5\n", 1, "PITCH '2'"),
                             ("0.5 2 5 0.4 1\n", 1, "5 fields")):
        r = live([], text)
        err = r.stderr.splitlines()
        if r.returncode != 2 or len(err) != 1 or not err[0].startswith(f"stdin: line {line}: ") \
                or what not in err[0]:
            failures.append(f"live with {text!r}: exit {r.returncode}, stderr {r.stderr[:300]!r}")
    # --capo 2: F#2 is the low string open under the capo, no goal; "6 3" is pressed at fret 5.
    for text, want in (("0.5 p42 0.5\n", "0"), ("0.5 6 0 0.5\n", "0"), ("0.5 6 3 0.5\n", "5")):
        r = live(["--capo", "2"], text)
        rows = list(csv.DictReader(io.StringIO(r.stdout)))
        during = [row for row in rows if 0.55 <= float(row["time"]) < 0.95]
        if r.returncode or not during or any(row["goal_s6"] != want or
                                             any(row[g] != "0" for g in goals[:5]) for row in during):
            failures.append(f"live --capo 2 with {text!r}: exit {r.returncode}, goals on the low "
                            f"string {sorted({row['goal_s6'] for row in during})} (want {want})")
    start = time.monotonic()
    r = live(["--realtime"], "0.1 2 5 0.2\n")  # frames to 0.3 s + the 0.5 s tail: 49
    seconds = time.monotonic() - start
    frames = len(r.stdout.splitlines()) - 1
    if r.returncode or frames != 49 or seconds < 0.75:
        failures.append(f"live --realtime: exit {r.returncode}, {frames} frames in {seconds:.2f} s")


def check_capo(frethand, root, failures):
    # The same notes twice: from the capo at 2 (0.6 the open low string under it, F#2) and from
    # the nut, where that note is a rest (it is no fretting goal).
    body = {"capo": "\\capo 2\n  :4 3.3 5.2 0.6 3.3 | (2.4 3.3).2 5.2 7.1",
            "nut": ":4 5.3 7.2 r 5.3 | (4.4 5.3).2 7.2 9.1"}
    with tempfile.TemporaryDirectory() as tmp:
        csvs, f1 = {}, {}
        for name, notes in body.items():
            tab = pathlib.Path(tmp) / f"{name}.atex"
            tab.write_text(f'\\title "{name}"\n\\tempo 90\n\\track "Guitar"\n  \\staff {{tabs}}\n  {notes}\n')
            out = pathlib.Path(tmp) / f"{name}.csv"
            # The fretting hand alone: the picking hand plucks the open low string only where
            # the capo's version has it.
            r = subprocess.run([frethand, "play", str(tab), "--hands", "left", "-o", str(out)],
                               capture_output=True, text=True, timeout=300)
            if r.returncode:
                failures.append(f"play {name}: exit {r.returncode}, {r.stderr[:300]!r}")
                return
            csvs[name] = list(csv.DictReader(out.open()))
            r = subprocess.run([frethand, "eval", str(tab), "--json"], capture_output=True,
                               text=True, timeout=300)
            f1[name] = json.loads(r.stdout)["f1"] if r.returncode == 0 else None
    capo, nut = csvs["capo"], csvs["nut"]
    goals = [f"goal_s{s}" for s in range(1, 7)]
    tips = [c for c in nut[0] if c.endswith(("_tip_x", "_tip_y", "_tip_z"))]
    pressed = {(g, row[g]) for row in capo for g in goals if row[g] != "0"}
    if len(capo) != len(nut) or any(a[c] != b[c] for a, b in zip(capo, nut) for c in goals + tips):
        failures.append(f"capo: {len(capo)} frames, without capo {len(nut)}, or other goals or "
                        f"fingertips")
    if ("goal_s3", "5") not in pressed or any(g == "goal_s6" for g, _ in pressed):
        failures.append(f"capo: the goals pressed {sorted(pressed)} (fret 3 on string 3 at fret 5, "
                        f"nothing on the open low string)")
    if None in f1.values() or abs(f1["capo"] - f1["nut"]) > 0.01:
        failures.append(f"capo: eval F1 {f1['capo']} with the capo, {f1['nut']} without")
    print(f"capo: {len(capo)} frames, F1 {f1['capo']} with the capo, {f1['nut']} from the nut")


def check_hands(frethand, root, failures):
    """play writes both hands by default (CSV picking columns, BVH and glTF picking joints and
    plectrum); --hands left the fretting hand alone; --hands both is the default spelled out."""
    tab = root / "examples" / "tabs" / "demo.txt"
    with tempfile.TemporaryDirectory() as tmp:
        def play(name, *args):
            out = pathlib.Path(tmp) / name
            r = subprocess.run([frethand, "play", str(tab), "--performer", "procedural",
                                "--picking", "pick", *args, "-o", str(out)],
                               capture_output=True, text=True, timeout=300)
            if r.returncode:
                failures.append(f"play {' '.join(args)} -o {name}: exit {r.returncode}, "
                                f"{r.stderr[:300]!r}")
                return ""
            return out.read_bytes().decode("latin-1")

        header = lambda text: text.split("\n", 1)[0].split(",")
        default, left, both = play("a.csv"), play("l.csv", "--hands", "left"), \
            play("b.csv", "--hands", "both")
        picking = [c for c in header(default) if c.startswith(("r_", "plectrum_"))]
        if len(picking) != 31 + 12 + 3 + 3 + 3 or default != both:
            failures.append(f"play's default CSV: {len(picking)} picking-hand columns, "
                            f"same as --hands both: {default == both}")
        if any(c.startswith(("r_", "plectrum_")) for c in header(left)) \
                or header(left) != header(default)[:len(header(left))]:
            failures.append(f"play --hands left: columns {header(left)[-5:]}")
        for ext in (".bvh", ".gltf"):
            default, left = play("a" + ext), play("l" + ext, "--hands", "left")
            for name, text, want in (("default", default, True), ("--hands left", left, False)):
                if ("wrist_r" in text) != want or ("plectrum" in text) != want \
                        or "index_tip" not in text:
                    failures.append(f"play {name} -o OUT{ext}: picking hand "
                                    f"{'wrist_r' in text}, plectrum {'plectrum' in text}")
    r = subprocess.run([frethand, "play", "--help"], capture_output=True, text=True)
    if "both hands (default)" not in r.stdout:
        failures.append("play --help does not say both hands are the default")


CHECKS = {"capo": check_capo, "live": check_live, "hands": check_hands, "constants": check_constants, "network_failure": check_network_failure,
          "played_length": check_played_length, "takes_options": check_takes_options}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("check", choices=sorted(CHECKS))
    ap.add_argument("--frethand", required=True)
    ap.add_argument("--root", required=True)
    a = ap.parse_args()
    failures = []
    CHECKS[a.check](a.frethand, pathlib.Path(a.root), failures)
    for f in failures:
        print("FAIL", f)
    print(f"{a.check}: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
