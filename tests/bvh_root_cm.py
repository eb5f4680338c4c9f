#!/usr/bin/env python3
"""Rewrites a BVH file in metres as a game engine's export might hand it over: its root joint
named "root" (Unreal's ground bone; a name three.js binds to the animation's own root object,
not to the bone) and every length times FACTOR (OFFSETs and position channels; the caller's
factor to centimetres). The same rig and motion. Used by gltf_clients.sh to check that the
preview page walks such a rig, from glTF and from BVH, the same distance.
Usage: bvh_root_cm.py IN.bvh OUT.bvh FACTOR"""
import sys

src, dst, factor = sys.argv[1], sys.argv[2], float(sys.argv[3])
lines = open(src).read().split("\n")
motion = next(i for i, l in enumerate(lines) if l.strip() == "MOTION")
out, channels, named = [], [], False
for line in lines[:motion]:
    t = line.split()
    indent = line[: len(line) - len(line.lstrip())]
    if t and t[0] == "ROOT" and not named:
        out.append(indent + "ROOT root")
        named = True
        continue
    if t and t[0] == "OFFSET":
        out.append(indent + "OFFSET " + " ".join(repr(factor * float(v)) for v in t[1:4]))
        continue
    if t and t[0] == "CHANNELS":
        channels += [n.endswith("position") for n in t[2:]]
    out.append(line)
out += lines[motion:motion + 3]
for line in lines[motion + 3:]:
    values = line.split()
    if not values:
        continue
    out.append(" ".join(repr(factor * float(v)) if p else v for v, p in zip(values, channels)))
open(dst, "w").write("\n".join(out) + "\n")
