"""The one way the test helpers rewrite a BVH file as text: every line of the hierarchy through
`header(line)` (a line back), the MOTION line, frame count and frame time as they are, and each
frame's values through `frame(values)` (the values back, as text)."""


def rewrite(src, dst, header, frame):
    lines = open(src).read().split("\n")
    motion = next(i for i, l in enumerate(lines) if l.strip() == "MOTION")
    out = [header(line) for line in lines[:motion]]
    out += lines[motion:motion + 3]
    out += [" ".join(frame(line.split())) for line in lines[motion + 3:] if line.split()]
    open(dst, "w").write("\n".join(out) + "\n")


def indent_of(line):
    return line[: len(line) - len(line.lstrip())]
