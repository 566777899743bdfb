#!/usr/bin/env python3
"""External checks of frethand's animation exporters (issue 7), run by CTest.

  check_exports.py bvh  --frethand BIN --tab TAB --workdir DIR
      plays TAB to .csv and .bvh, imports the .bvh with Debian's Blender (background mode) and
      checks bone count, frame count, frame rate and the fingertip/wrist positions Blender
      computes against the CSV's (the fretboard frame). Exit 77 (skip) only when blender is absent.
  check_exports.py gltf --frethand BIN --tab TAB --workdir DIR --validator validate.mjs
      plays TAB to .gltf (+ .bin) and .glb and runs the Khronos glTF-Validator: zero errors.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP = 77
# Our joints and their index into the CSV: the wrist (pose values 0..2) and fingertips.
FINGERS = ["index", "middle", "ring", "little"]
MIXAMO_TIPS = ["LeftHandIndex4", "LeftHandMiddle4", "LeftHandRing4", "LeftHandPinky4"]


def play(frethand, tab, out, *extra):
    subprocess.run([frethand, "play", tab, "-o", out, *extra], check=True)


def check_bvh(args):
    blender = shutil.which("blender")
    if blender is None:
        print("SKIP: blender not found (Debian package 'blender'); the BVH import test needs it")
        return SKIP
    csv_path = os.path.join(args.workdir, "take.csv")
    bvh_path = os.path.join(args.workdir, "take.bvh")
    json_path = os.path.join(args.workdir, "take_blender.json")
    play(args.frethand, args.tab, csv_path)
    play(args.frethand, args.tab, bvh_path, "--skeleton", "mixamo")
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    subprocess.run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                    os.path.join(HERE, "blender_bvh.py"), "--", bvh_path, json_path], check=True,
                   stdout=subprocess.DEVNULL)
    with open(json_path) as f:
        got = json.load(f)
    failures = []
    # neck + wrist + 4 thumb + 16 finger joints; End Sites are bone tails, not bones.
    if got["bones"] != 22:
        failures.append(f"Blender made {got['bones']} bones, expected 22")
    if got["keyframe_counts"] != [len(rows)]:
        failures.append(f"keyframes per curve {got['keyframe_counts']}, expected {len(rows)}")
    if got["frame_range"] != [1.0, float(len(rows))]:
        failures.append(f"action frame range {got['frame_range']}, expected [1, {len(rows)}]")
    if abs(got["fps"] - 60.0) > 1e-6:
        failures.append(f"scene fps {got['fps']}, expected 60")
    # Blender (X, Y, Z) = BVH (x, -z, y) and BVH = fretboard (x, y, -z): Blender = (x, z, y).
    worst = 0.0
    for frame, heads in got["heads"].items():
        row = rows[int(frame)]
        want = {"LeftHand": [float(row[k]) for k in ("wrist_x", "wrist_y", "wrist_z")]}
        for name, finger in zip(MIXAMO_TIPS, FINGERS):
            want[name] = [float(row[f"{finger}_tip_{a}"]) for a in "xyz"]
        for name, (x, y, z) in want.items():
            bx, by, bz = heads[name]
            worst = max(worst, abs(bx - x), abs(by - z), abs(bz - y))
    print(f"{len(rows)} frames, {got['bones']} bones; largest Blender-vs-CSV joint difference "
          f"{worst * 1000:.4f} mm")
    if worst > 1e-4:  # BVH keeps 6 decimals of metres and degrees
        failures.append(f"Blender's joint positions differ from frethand's by {worst} m")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


def check_gltf(args):
    node = shutil.which("node")
    if node is None:
        print("SKIP: node not found; the glTF validation needs Node.js and `npm ci` in tests/gltf")
        return SKIP
    files = []
    for name, extra in (("take.gltf", []), ("take_ue5.glb", ["--skeleton", "ue5"])):
        files.append(os.path.join(args.workdir, name))
        play(args.frethand, args.tab, files[-1], *extra)
    return subprocess.run([node, args.validator, *files]).returncode


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("check", choices=["bvh", "gltf"])
    p.add_argument("--frethand", required=True)
    p.add_argument("--tab", required=True)
    p.add_argument("--workdir", required=True)
    p.add_argument("--validator")
    args = p.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    return check_bvh(args) if args.check == "bvh" else check_gltf(args)


if __name__ == "__main__":
    sys.exit(main())
