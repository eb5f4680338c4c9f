# Run inside Blender:
#   blender -b --factory-startup --python-exit-code 1 --python tests/gltf_blender_import.py -- \
#     FILE.glb BONES KEYS FPS MIN_TRAVEL MAX_TRAVEL MESH(0|1)
# Imports a written glTF walk with Blender's own importer and checks: one armature of BONES
# bones; the action anyrig added ("walk") spans KEYS keys at FPS; the root bone travels between
# MIN_TRAVEL and MAX_TRAVEL metres from the first key to the last; with MESH, a skinned mesh
# whose vertices move relative to the root between two frames (the skin deforms it).
import sys

import bpy
import numpy

# Blender 3.4's glTF add-on uses numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path, bones, keys, fps = args[0], int(args[1]), int(args[2]), int(args[3])
min_travel, max_travel, want_mesh = float(args[4]), float(args[5]), args[6] == "1"
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps, scene.render.fps_base = fps, 1.0  # so that every key lands on a frame
bpy.ops.import_scene.gltf(filepath=path)
problems = []
armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
if len(armatures) != 1:
    raise SystemExit(f"{path}: expected one armature, got {len(armatures)}")
arm = armatures[0]
walks = [a for a in bpy.data.actions if a.name.startswith("walk")]
if not walks:
    raise SystemExit(f"{path}: no action named walk among {[a.name for a in bpy.data.actions]}")
action = walks[-1]
if arm.animation_data is None:
    arm.animation_data_create()
for track in list(arm.animation_data.nla_tracks):  # play the walk alone
    arm.animation_data.nla_tracks.remove(track)
arm.animation_data.action = action
first, last = (int(round(f)) for f in action.frame_range)
root = [b for b in arm.pose.bones if b.parent is None][0]


def root_at(frame):
    scene.frame_set(frame)
    return arm.matrix_world @ root.head


def mesh_at(frame):
    scene.frame_set(frame)
    graph = bpy.context.evaluated_depsgraph_get()
    out = []
    for o in bpy.data.objects:
        if o.type == "MESH" and any(m.type == "ARMATURE" for m in o.modifiers):
            ev = o.evaluated_get(graph)
            out += [ev.matrix_world @ v.co for v in ev.data.vertices]
    return out


travel = (root_at(last) - root_at(first)).length
print(f"{path}: {len(arm.data.bones)} bones, action {action.name} frames {first}..{last}, root travel {travel:.3f} m")
if len(arm.data.bones) != bones:
    problems.append(f"{len(arm.data.bones)} bones, expected {bones}")
if last - first + 1 != keys:
    problems.append(f"frames {first}..{last}: {last - first + 1} keys, expected {keys}")
if not (min_travel <= travel <= max_travel):
    problems.append(f"root travels {travel:.3f} m, expected {min_travel}..{max_travel}")
if want_mesh:  # relative to the root, so that the travel alone does not count
    a, moved = mesh_at(first), 0.0
    for mid in (first + k * (last - first) // 7 for k in (1, 2, 3)):  # not whole cycles apart
        b = mesh_at(mid)
        shift = root_at(mid) - root_at(first)
        moved = max([moved] + [(q - p - shift).length for p, q in zip(a, b)])
    print(f"{path}: {len(a)} skinned vertices, the most moved {moved:.3f} m relative to the root within the walk's first 3/7")
    if not a:
        problems.append("no skinned mesh")
    elif moved < 0.02:
        problems.append(f"the mesh does not deform (vertices move {moved:.4f} m at most)")
if problems:
    raise SystemExit(f"{path}: " + "; ".join(problems))
print("BLENDER GLTF IMPORT OK")
