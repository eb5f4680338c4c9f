#!/usr/bin/env python3
"""Rewrites a BVH file as a game engine's export might hand it over: its root joint
named "root" (Unreal's ground bone; a name three.js binds to the animation's own root object,
not to the bone) and every length times FACTOR (OFFSETs and position channels; the caller's
factor to centimetres). The same rig and motion. Used by gltf_clients.sh to check that the
preview page walks such a rig, from glTF and from BVH, the same distance.
Usage: bvh_root_cm.py IN.bvh OUT.bvh FACTOR"""
import sys

from bvh_text import indent_of, rewrite

src, dst, factor = sys.argv[1], sys.argv[2], float(sys.argv[3])
channels, named = [], [False]  # per frame value: whether it is a position


def header(line):
    t = line.split()
    if t and t[0] == "ROOT" and not named[0]:
        named[0] = True
        return indent_of(line) + "ROOT root"
    if t and t[0] == "OFFSET":
        return indent_of(line) + "OFFSET " + " ".join(repr(factor * float(v)) for v in t[1:4])
    if t and t[0] == "CHANNELS":
        channels.extend(n.endswith("position") for n in t[2:])
    return line


rewrite(src, dst, header, lambda values: [repr(factor * float(v)) if p else v for v, p in zip(values, channels)])
