# Runs inside Blender: imports a BVH or glTF/GLB with Blender's own importer and writes what it
# built as JSON (bones, keyframes, world positions of the bone heads and tails at three frames,
# and for a glTF the skinned hand meshes: the fretting hand's parent, vertex groups and vertices
# as Blender deforms them, and where the plectrum object is parented).
# usage: blender -b --factory-startup --python-exit-code 1 --python blender_import.py -- IN OUT.json
import builtins
import json
import sys

import numpy

# Two quirks of Debian 12's Blender 3.4 (docs/architecture.md §6): its BVH importer opens files
# with mode 'rU', which Python 3.11 rejects, and its glTF importer uses numpy.bool, gone in
# numpy 1.24.
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_without_u
if "bool" not in vars(numpy):
    numpy.bool = bool

import bpy  # noqa: E402

path, out_path = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
if path.endswith(".bvh"):
    # axis_forward/axis_up as Blender's defaults, spelled out: Blender (X, Y, Z) = BVH (x, -z, y).
    bpy.ops.import_anim.bvh(filepath=path, axis_forward="-Z", axis_up="Y", global_scale=1.0,
                            frame_start=1, use_fps_scale=False, update_scene_fps=True,
                            update_scene_duration=True, rotate_mode="NATIVE")
    first_frame = 1
else:
    # glTF is y-up: Blender (X, Y, Z) = glTF (x, -z, y). Keys land at time * scene fps.
    scene.render.fps, scene.render.fps_base = 60, 1.0
    bpy.ops.import_scene.gltf(filepath=path)
    first_frame = 0
arm = next(o for o in scene.objects if o.type == "ARMATURE")
action = arm.animation_data.action
keys = sorted({len(c.keyframe_points) for c in action.fcurves})
frames = int(round(action.frame_range[1] - action.frame_range[0])) + 1
# The skinned hand: the armature's child mesh that it deforms (the neck's static meshes and the
# markers are its children too, undeformed).
# The fretting hand's ("hand_mesh") first.
skinned = sorted((o for o in scene.objects if o.type == "MESH" and o.parent == arm
                  and any(m.type == "ARMATURE" and m.object == arm for m in o.modifiers)),
                 key=lambda o: o.name != "hand_mesh")


def deformed_vertices(obj):
    """World positions of obj's vertices after its modifiers (the armature's deformation)."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    co = numpy.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    evaluated.to_mesh_clear()
    m = numpy.array(evaluated.matrix_world)
    return co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]


heads, tails, deformed = {}, {}, {}
for f in (0, frames // 2, frames - 1):
    scene.frame_set(first_frame + f)
    heads[f] = {pb.name: list(arm.matrix_world @ pb.head) for pb in arm.pose.bones}
    tails[f] = {pb.name: list(arm.matrix_world @ pb.tail) for pb in arm.pose.bones}
    if skinned:
        deformed[f] = deformed_vertices(skinned[0])
out = {"bones": len(arm.data.bones), "bone_names": [b.name for b in arm.data.bones],
       "keyframe_counts": keys, "frames": frames,
       "fps": scene.render.fps / scene.render.fps_base, "heads": heads, "tails": tails,
       "skinned_meshes": [o.name for o in skinned]}
plectrum = scene.objects.get("plectrum")
if plectrum is not None:
    out["plectrum_object"] = {"parent": plectrum.parent.name if plectrum.parent else "",
                              "parent_bone": plectrum.parent_bone}
if skinned:
    mesh = skinned[0]
    first, middle = deformed[0], deformed[frames // 2]
    # For every bone with a parent, at the middle frame: how far from its head the nearest
    # deformed vertex lies among those its parent bone moves most (a fingertip's: the distal
    # phalanx, round the pad).
    names = [g.name for g in mesh.vertex_groups]
    strongest = numpy.array([names[max(v.groups, key=lambda g: g.weight).group] if v.groups
                             else "" for v in mesh.data.vertices])
    nearest = {}
    for bone in arm.data.bones:
        own = middle[strongest == bone.parent.name] if bone.parent else middle[:0]
        if len(own):
            head = numpy.array(heads[frames // 2][bone.name])
            nearest[bone.name] = float(numpy.min(numpy.linalg.norm(own - head, axis=1)))
    out["mesh"] = {"name": mesh.name, "parent": mesh.parent.name, "vertices": len(first),
                   "vertex_groups": [g.name for g in mesh.vertex_groups],
                   "armature_modifiers": [m.object.name for m in mesh.modifiers
                                          if m.type == "ARMATURE" and m.object],
                   "largest_move": float(numpy.max(numpy.linalg.norm(middle - first, axis=1))),
                   "nearest_vertex": nearest}
json.dump(out, _open(out_path, "w"))
