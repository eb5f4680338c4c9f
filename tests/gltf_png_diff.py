#!/usr/bin/env python3
"""gltf_png_diff.py A.png B.png MIN_SHARE [TOP BOTTOM]: the share of pixels that differ between
two PNG screenshots of the same size (8-bit RGB or RGBA, as Chromium writes them; decoded here
with zlib alone), in the rows from TOP to the height less BOTTOM (leaving out a page's text
lines); exits 1 unless it is at least MIN_SHARE. Prints the share."""
import struct
import sys
import zlib


def pixels(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace:
                raise SystemExit(f"{path}: PNG of depth {depth}, colour type {colour}: not read here")
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride = zlib.decompress(idat), width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b, c = prev[i], prev[i - channels] if i >= channels else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, channels, rows


wa, ha, ca, a = pixels(sys.argv[1])
wb, hb, cb, b = pixels(sys.argv[2])
if (wa, ha) != (wb, hb):
    raise SystemExit(f"sizes differ: {wa}x{ha} and {wb}x{hb}")
top = int(sys.argv[4]) if len(sys.argv) > 4 else 0
bottom = ha - (int(sys.argv[5]) if len(sys.argv) > 5 else 0)
differ = sum(1 for y in range(top, bottom) for x in range(wa) if a[y][x * ca:x * ca + 3] != b[y][x * cb:x * cb + 3])
share = differ / (wa * (bottom - top))
print(f"{share:.4f} of the pixels differ ({differ} of {wa * (bottom - top)}, rows {top} to {bottom})")
sys.exit(0 if share >= float(sys.argv[3]) else 1)
