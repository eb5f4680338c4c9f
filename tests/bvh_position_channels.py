#!/usr/bin/env python3
"""Rewrites a BVH file so that every joint has six channels, positions first, as Blender's BVH
exporter writes them: each joint's position channels hold its OFFSET in every frame (the same
rig and motion, read as anyrig and Blender read BVH). Used by gltf_clients.sh to check that the
preview page draws such a rig at its own size.
Usage: bvh_position_channels.py IN.bvh OUT.bvh"""
import sys

src, dst = sys.argv[1], sys.argv[2]
lines = open(src).read().split("\n")
motion = next(i for i, l in enumerate(lines) if l.strip() == "MOTION")
out, joints, offset = [], [], None  # joints: (old channel count, offset or None when it has positions)
for line in lines[:motion]:
    t = line.split()
    if t and t[0] == "OFFSET":
        offset = t[1:4]
    if t and t[0] == "CHANNELS":
        names = t[2:]
        rotations = [n for n in names if n.endswith("rotation")]
        has_positions = len(rotations) < len(names)
        joints.append((names, None if has_positions else offset))
        indent = line[: len(line) - len(line.lstrip())]
        out.append(indent + "CHANNELS " + str(3 + len(rotations)) + " " +
                   " ".join(names if has_positions else ["Xposition", "Yposition", "Zposition"] + rotations))
        continue
    out.append(line)
out += lines[motion:motion + 3]
for line in lines[motion + 3:]:
    values = line.split()
    if not values:
        continue
    row, k = [], 0
    for names, add in joints:
        if add is not None:
            row += add
        row += values[k:k + len(names)]
        k += len(names)
    out.append(" ".join(row))
open(dst, "w").write("\n".join(out) + "\n")
