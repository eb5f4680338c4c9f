# Run inside Blender:
#   blender -b --python-exit-code 1 --python tests/blender_import.py -- FILE.bvh BONES FRAMES MIN_TRAVEL [MAX_TRAVEL]
# Imports a generated BVH with Blender's own importer and checks the bone count, the frame range
# and that the root travels at least MIN_TRAVEL (and at most MAX_TRAVEL, for an in-place walk;
# in the file's units) between the first and the last frame.
import builtins
import sys

import bpy

# Blender 3.4's BVH importer opens files with mode 'rU', which Python 3.11 refuses: map it.
_open = builtins.open


def _open_compat(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_compat

args = sys.argv[sys.argv.index("--") + 1:]
path, bones, frames, min_travel = args[:4]
max_travel = float(args[4]) if len(args) > 4 else float("inf")
mover = args[5] if len(args) > 5 else ""  # the joint that carries the travel (generate's travel_joint)
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
if len(armatures) != 1:
    raise SystemExit(f"{path}: expected one armature, got {len(armatures)}")
arm = armatures[0]
action = arm.animation_data.action
first, last = (int(round(f)) for f in action.frame_range)
scene = bpy.context.scene
root = arm.pose.bones[mover] if mover else arm.pose.bones[0]
scene.frame_set(first)
start = arm.matrix_world @ root.head
scene.frame_set(last)
end = arm.matrix_world @ root.head
travel = (end - start).length
print(f"{path}: {len(arm.data.bones)} bones, frames {first}..{last}, root travel {travel:.3f}")
problems = []
if len(arm.data.bones) != int(bones):
    problems.append(f"{len(arm.data.bones)} bones, expected {bones}")
if (first, last) != (1, int(frames)):
    problems.append(f"frames {first}..{last}, expected 1..{frames}")
if travel < float(min_travel):
    problems.append(f"root travels {travel:.3f}, expected at least {min_travel}")
if travel > max_travel:
    problems.append(f"root travels {travel:.3f}, expected at most {max_travel} (in place)")
if problems:
    raise SystemExit(f"{path}: " + "; ".join(problems))
print("BLENDER IMPORT OK")
