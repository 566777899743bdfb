# Runs inside Blender: imports a BVH with Blender's own importer and writes what it built as JSON.
# usage: blender -b --factory-startup --python-exit-code 1 --python blender_bvh.py -- IN.bvh OUT.json
import builtins
import json
import sys

import bpy

# Blender 3.4's importer opens the file with mode 'rU', which Python 3.11 rejects (DESIGN §6).
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_without_u

bvh_path, out_path = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
# axis_forward/axis_up as Blender's defaults, spelled out: Blender (X, Y, Z) = BVH (x, -z, y).
bpy.ops.import_anim.bvh(filepath=bvh_path, axis_forward="-Z", axis_up="Y", global_scale=1.0,
                        frame_start=1, use_fps_scale=False, update_scene_fps=True,
                        update_scene_duration=True, rotate_mode="NATIVE")
arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
action = arm.animation_data.action
keys = {len(c.keyframe_points) for c in action.fcurves}
scene = bpy.context.scene
frames = int(max(keys))
heads = {}
for f in (0, frames // 2, frames - 1):
    scene.frame_set(1 + f)
    heads[f] = {pb.name: list(arm.matrix_world @ pb.head) for pb in arm.pose.bones}
json.dump({"bones": len(arm.data.bones), "bone_names": [b.name for b in arm.data.bones],
           "keyframe_counts": sorted(keys), "frame_range": list(action.frame_range),
           "fps": scene.render.fps / scene.render.fps_base, "heads": heads},
          _open(out_path, "w"))
