#!/usr/bin/env python3
"""External checks of frethand's animation exporters, run by CTest.

  check_exports.py bvh-blender|gltf-blender --frethand BIN --tab TAB --workdir DIR
      plays TAB to .csv and to .bvh (Mixamo names) or .glb (Unity names) with --hands left,
      imports the file with Debian's Blender in background mode and checks bone count, frame
      count, frame rate and the wrist/fingertip positions Blender computes against the CSV's (the
      fretboard frame); for the GLB also the hand mesh: a child of the armature with an armature
      modifier and vertex groups named after its bones, deformed by Blender between two frames
      and round the fingertip pads (one pad radius from each fingertip joint). Then the same with
      play's default, both hands (--picking pick): both hands' bones, the picking hand's wrist,
      pads and (BVH) plectrum tip where the CSV's picking columns put them; the GLB's second
      skinned mesh and the plectrum object under the picking hand's wrist.
      Exit 77 (skip) only when blender is absent or its Python has no numpy.
  check_exports.py gltf-validator --frethand BIN --tab TAB --workdir DIR --validator validate.mjs
      plays TAB to .gltf (+ .bin) and .glb, both hands (the default) and --hands left, and runs
      the Khronos glTF-Validator: zero errors.
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP = 77
# Our joints and their index into the CSV: the wrist (pose values 0..2) and fingertips.
FINGERS = ["index", "middle", "ring", "little"]
PAD_RADIUS = 0.007  # HandSkeleton's default fingertip pad (the mesh's fingertip radius)


def play(frethand, tab, out, *extra):
    subprocess.run([frethand, "play", tab, "-o", out, *extra], check=True)


# The picking hand's pads in the CSV (r_<joint>_x ..).
PICKING_PADS = ["thumb_tip", "index_tip", "middle_tip", "ring_tip"]


def joint_names(naming):
    """Names of the joints the CSV has positions for, in engine_skeleton.hpp's tables."""
    if naming == "mixamo":
        return "LeftHand", ["LeftHandIndex4", "LeftHandMiddle4", "LeftHandRing4", "LeftHandPinky4"]
    return "LeftHand", ["LeftIndexTip", "LeftMiddleTip", "LeftRingTip", "LeftLittleTip"]  # unity


# The picking hand's forearm (engine_skeleton.hpp kForearmNames) and its length (picking_hand.hpp
# kForearmLength), from the elbow to the wrist.
FOREARM_NAMES = {"frethand": "forearm_r", "unity": "RightLowerArm", "ue5": "lowerarm_r",
                 "mixamo": "RightForeArm"}
FOREARM_LENGTH = 0.26


def picking_joint_names(naming):
    """The picking hand's wrist and the pads of PICKING_PADS, engine_skeleton.hpp's names."""
    if naming == "mixamo":
        return "RightHand", ["RightHandThumb4", "RightHandIndex4", "RightHandMiddle4",
                             "RightHandRing4"]
    return "RightHand", ["RightThumbTip", "RightIndexTip", "RightMiddleTip", "RightRingTip"]


def blender_env():
    """The environment for Blender: this interpreter's folder first on PATH.

    A Blender built against the system's Python (Debian's) finds its Python home by looking for
    python3.X on PATH. Where PATH starts with another interpreter of that version (a pyenv or
    venv one, as under a pyenv shim), Blender takes that one's standard library and
    site-packages, which may lack numpy. CTest runs this script with an interpreter that has
    numpy (tests/export/CMakeLists.txt); Blender is pointed at the same one.
    """
    env = dict(os.environ)
    here = os.path.dirname(sys.executable)
    env["PATH"] = here + os.pathsep + env.get("PATH", "")
    return env


def blender_lacks_numpy(blender, env):
    """None if Blender's Python imports numpy, else what it says (with its sys.prefix)."""
    probe = ("import sys\ntry:\n    import numpy\nexcept ImportError as e:\n"
             "    print(f'FRETHAND_PROBE {e} (Blender Python prefix {sys.prefix})')\n")
    r = subprocess.run([blender, "-b", "--factory-startup", "--python-expr", probe],
                       env=env, capture_output=True, text=True)
    for line in r.stdout.splitlines():
        if line.startswith("FRETHAND_PROBE "):
            return line[len("FRETHAND_PROBE "):]
    return None


def check_blender(args, ext, naming, bones, both_hands):
    """Blender imports the export; its bone count, frames and joint positions match the CSV."""
    blender = shutil.which("blender")
    if blender is None:
        print("SKIPPED: blender not found (apt-get install blender); the import test needs it")
        return SKIP
    env = blender_env()
    missing = blender_lacks_numpy(blender, env)
    if missing:
        print(f"SKIPPED: Blender's Python cannot import numpy, which its glTF importer and "
              f"blender_import.py need: {missing}")
        return SKIP
    stem = "take_both" if both_hands else "take"
    hands = ["--picking", "pick"] if both_hands else ["--hands", "left"]  # both: the default
    csv_path = os.path.join(args.workdir, stem + ".csv")
    anim_path = os.path.join(args.workdir, stem + ext)
    json_path = os.path.join(args.workdir, stem + "_blender.json")
    play(args.frethand, args.tab, csv_path, *hands)
    play(args.frethand, args.tab, anim_path, "--skeleton", naming, *hands)
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    subprocess.run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                    os.path.join(HERE, "blender_import.py"), "--", anim_path, json_path],
                   check=True, stdout=subprocess.DEVNULL, env=env)
    with open(json_path) as f:
        got = json.load(f)
    failures = []
    if got["bones"] != bones:
        failures.append(f"Blender made {got['bones']} bones, expected {bones}")
    if got["frames"] != len(rows) or max(got["keyframe_counts"]) != len(rows):
        failures.append(f"{got['frames']} frames, keyframes per curve {got['keyframe_counts']}; "
                        f"expected {len(rows)}")
    if abs(got["fps"] - 60.0) > 1e-6:
        failures.append(f"scene fps {got['fps']}, expected 60")
    # Blender (X, Y, Z) = export (x, -z, y) and export = fretboard (x, y, -z): = (x, z, y).
    wrist, tips = joint_names(naming)
    worst = forearm_error = 0.0
    for frame, heads in got["heads"].items():
        row = rows[int(frame)]
        want = {wrist: [float(row[k]) for k in ("wrist_x", "wrist_y", "wrist_z")]}
        for name, finger in zip(tips, FINGERS):
            want[name] = [float(row[f"{finger}_tip_{a}"]) for a in "xyz"]
        got_at = dict(heads)
        if both_hands:
            # The picking hand's pose is in the picking frame (z negated); its pads in the
            # fretboard frame; the BVH plectrum bone's tail is its End Site, the tip.
            right_wrist, right_tips = picking_joint_names(naming)
            x, y, z = (float(row[f"r_wrist_{a}"]) for a in "xyz")
            want[right_wrist] = [x, y, -z]
            for name, pad in zip(right_tips, PICKING_PADS):
                want[name] = [float(row[f"r_{pad}_{a}"]) for a in "xyz"]
            if ext == ".bvh":
                want["plectrum_tip"] = [float(row[f"plectrum_tip_{a}"]) for a in "xyz"]
                got_at["plectrum_tip"] = got["tails"][frame]["plectrum"]
            # The forearm's head on the elbow; as long as ours, head to the wrist's head and
            # (BVH: its bone ends at its one child) head to tail.
            forearm = FOREARM_NAMES[naming]
            want[forearm] = [float(row[f"r_elbow_{a}"]) for a in "xyz"]
            lengths = [math.dist(heads[forearm], heads[right_wrist])]
            if ext == ".bvh":
                lengths.append(math.dist(heads[forearm], got["tails"][frame][forearm]))
            forearm_error = max([forearm_error] + [abs(d - FOREARM_LENGTH) for d in lengths])
        for name, (x, y, z) in want.items():
            bx, by, bz = got_at[name]
            worst = max(worst, abs(bx - x), abs(by - z), abs(bz - y))
    print(f"{ext}{' (both hands)' if both_hands else ''}: {got['frames']} frames, {got['bones']} "
          f"bones; largest Blender-vs-CSV joint difference {worst * 1000:.4f} mm")
    if worst > 1e-4:  # BVH keeps 6 decimals of metres and degrees, the CSV 7 digits
        failures.append(f"Blender's joint positions differ from frethand's by {worst} m")
    if both_hands:
        print(f"forearm {FOREARM_NAMES[naming]}: Blender's length differs from "
              f"{FOREARM_LENGTH} m by {forearm_error * 1000:.4f} mm at most")
        if forearm_error > 1e-4:
            failures.append(f"Blender's forearm length differs from ours by {forearm_error} m")
    if ext == ".glb":
        failures += check_blender_mesh(got, tips)
        if both_hands:
            failures += check_blender_picking_hand(got, naming)
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


def check_blender_mesh(got, tips):
    """The skinned hand as Blender built and deformed it."""
    mesh = got.get("mesh")
    if mesh is None:
        return ["Blender made no mesh parented to the armature"]
    failures = []
    bones = set(got["bone_names"])
    groups = set(mesh["vertex_groups"])
    # 16 joints carry weights (the tips move with their DIP and IP joints).
    if not groups <= bones or len(groups) < 16:
        failures.append(f"vertex groups {sorted(groups)} are not >= 16 of the bones {sorted(bones)}")
    if not mesh["armature_modifiers"]:
        failures.append("the mesh has no armature modifier")
    if mesh["largest_move"] < 0.005:
        failures.append(f"the deformed mesh moved {mesh['largest_move']} m between two frames")
    off = {name: mesh["nearest_vertex"][name] for name in tips}
    if any(abs(d - PAD_RADIUS) > 0.001 for d in off.values()):
        failures.append(f"nearest deformed vertex to the fingertip joints {off}, expected the "
                        f"pad radius {PAD_RADIUS} m")
    print(f"mesh: {mesh['vertices']} vertices, {len(groups)} vertex groups, moved up to "
          f"{mesh['largest_move'] * 1000:.1f} mm between frames; fingertip pads "
          + ", ".join(f"{d * 1000:.2f}" for d in off.values()) + " mm from their joints")
    return failures


def check_blender_picking_hand(got, naming):
    """The GLB's picking hand as Blender built it: its own skinned mesh, the plectrum on it."""
    failures = []
    if len(got["skinned_meshes"]) != 2:
        failures.append(f"skinned meshes {got['skinned_meshes']}, expected the two hands'")
    right_wrist, _ = picking_joint_names(naming)
    plectrum = got.get("plectrum_object")
    if plectrum is None or plectrum["parent_bone"] != right_wrist:
        failures.append(f"the plectrum object is parented to {plectrum}, expected the bone "
                        f"{right_wrist}")
    print(f"skinned meshes {got['skinned_meshes']}; plectrum on {plectrum}")
    return failures


def check_gltf(args):
    node = shutil.which("node")
    if node is None:
        print("SKIPPED: node not found; the glTF validation needs Node.js (apt-get install nodejs) "
              "and `npm ci` in tests/gltf")
        return SKIP
    files = []
    # Every --skeleton naming, .gltf and .glb: the mesh and its skin must be clean in each.
    for name, extra in (("take.gltf", []), ("take_left.glb", ["--hands", "left"]),
                        ("take_unity.glb", ["--skeleton", "unity"]),
                        ("take_ue5.glb", ["--skeleton", "ue5"]),
                        ("take_mixamo.gltf", ["--skeleton", "mixamo"]),
                        ("take_both.glb", ["--hands", "both", "--picking", "pick"]),
                        ("take_both_fingers_ue5.gltf",
                         ["--hands", "both", "--picking", "fingers", "--skeleton", "ue5"])):
        files.append(os.path.join(args.workdir, name))
        play(args.frethand, args.tab, files[-1], *extra)
    return subprocess.run([node, args.validator, *files]).returncode


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("check", choices=["bvh-blender", "gltf-blender", "gltf-validator"])
    p.add_argument("--frethand", required=True)
    p.add_argument("--tab", required=True)
    p.add_argument("--workdir", required=True)
    p.add_argument("--validator")
    args = p.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    # One hand, then both; the exit status is the worse of the two.
    # neck + wrist + 4 thumb + 16 finger joints (+ the other hand, its plectrum and forearm)
    if args.check == "bvh-blender":
        return max(check_blender(args, ".bvh", "mixamo", 22, False),
                   check_blender(args, ".bvh", "mixamo", 22 + 21 + 1 + 1, True))
    if args.check == "gltf-blender":  # the neck becomes the armature object, not a bone
        return max(check_blender(args, ".glb", "unity", 21, False),
                   check_blender(args, ".glb", "unity", 21 + 21 + 1, True))
    return check_gltf(args)


if __name__ == "__main__":
    sys.exit(main())
