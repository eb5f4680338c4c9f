# Run inside Blender:
#   blender -b --factory-startup --python-exit-code 1 --python tests/gltf_blender_character.py -- RIG.bvh OUT.glb [--no-animation]
# Makes a test character the way an artist's tool would: Blender's own BVH importer reads the rig
# (bones along the bones, so the glTF nodes carry rest rotations), a box around every bone is
# skinned to it (a vertex group per bone, an Armature modifier), and Blender's own glTF exporter
# writes the GLB (with the BVH's motion as an animation unless --no-animation).
import builtins
import sys

import bpy
import bmesh
import numpy

# Blender 3.4's BVH importer opens files with mode 'rU', which Python 3.11 refuses: map it.
_open = builtins.open


def _open_compat(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_compat
# Blender 3.4's glTF add-on uses numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
rig, out = args[0], args[1]
animate = "--no-animation" not in args
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=rig, global_scale=0.0564, update_scene_fps=True, update_scene_duration=True)
arm = [o for o in bpy.data.objects if o.type == "ARMATURE"][0]
if not animate:
    arm.animation_data_clear()

mesh = bpy.data.meshes.new("Body")
body = bpy.data.objects.new("Body", mesh)
bpy.context.scene.collection.objects.link(body)
bm = bmesh.new()
groups = {}
for bone in arm.data.bones:
    head, tail = arm.matrix_world @ bone.head_local, arm.matrix_world @ bone.tail_local
    r = max(0.015, 0.12 * (tail - head).length)
    made = bmesh.ops.create_cube(bm, size=1.0)["verts"]
    axis = (tail - head)
    for v in made:  # a box from head to tail, r wide
        v.co = head + axis * (v.co.z + 0.5) + type(axis)((v.co.x * 2 * r, v.co.y * 2 * r, 0)) if axis.length > 0 else head
    groups[bone.name] = [v.index for v in made]
    bm.verts.index_update()
    groups[bone.name] = [v.index for v in made]
bm.to_mesh(mesh)
bm.free()
for name, verts in groups.items():
    g = body.vertex_groups.new(name=name)
    g.add(verts, 1.0, "REPLACE")
body.parent = arm
mod = body.modifiers.new("Armature", "ARMATURE")
mod.object = arm
bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_animations=animate, export_skins=True)
print("CHARACTER OK", out, len(arm.data.bones), "bones")
