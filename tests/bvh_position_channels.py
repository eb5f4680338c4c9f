#!/usr/bin/env python3
"""Rewrites a BVH file so that every joint has six channels, positions first, as Blender's BVH
exporter writes them: each joint's position channels hold its OFFSET in every frame (the same
rig and motion, read as anyrig and Blender read BVH). Used by gltf_clients.sh to check that the
preview page draws such a rig at its own size.
Usage: bvh_position_channels.py IN.bvh OUT.bvh"""
import sys

from bvh_text import indent_of, rewrite

src, dst = sys.argv[1], sys.argv[2]
joints, offset = [], [None]  # joints: (old channel names, offset or None when it has positions)


def header(line):
    t = line.split()
    if t and t[0] == "OFFSET":
        offset[0] = t[1:4]
    if t and t[0] == "CHANNELS":
        names = t[2:]
        rotations = [n for n in names if n.endswith("rotation")]
        has_positions = len(rotations) < len(names)
        joints.append((names, None if has_positions else offset[0]))
        return indent_of(line) + "CHANNELS " + str(3 + len(rotations)) + " " + \
            " ".join(names if has_positions else ["Xposition", "Yposition", "Zposition"] + rotations)
    return line


def frame(values):
    row, k = [], 0
    for names, add in joints:
        if add is not None:
            row += add
        row += values[k:k + len(names)]
        k += len(names)
    return row


rewrite(src, dst, header, frame)
