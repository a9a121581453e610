#!/usr/bin/env python3
"""Writes bench/path/million.ply (not committed: 25 MB; rerun this script to make it): a bumpy
terrain of 1,000,000 triangles (a 707 x 707 grid of quads, binary little endian PLY, seeded sums
of sines, so the file is the same on every run), the mesh of bench/path/million.yaml, the
1M-triangle scene of the path tracer's bounce-ray measurement (docs/performance.md)."""
import math
import struct
from pathlib import Path

N = 707  # quads per side: 2 * 707^2 = 999,698 triangles


def height(x, y):
    return (0.25 * math.sin(3.1 * x + 0.4) * math.cos(2.3 * y)
            + 0.08 * math.sin(17.0 * x + 5.0 * y) + 0.03 * math.cos(41.0 * y - 13.0 * x))


def main():
    out = bytearray()
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment lucent bench: a bumpy terrain\n"
        f"element vertex {(N + 1) ** 2}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {N * N}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    out += header.encode()
    pack = struct.Struct("<3f").pack
    for i in range(N + 1):
        x = -2.0 + 4.0 * i / N
        for j in range(N + 1):
            y = -2.0 + 4.0 * j / N
            out += pack(x, y, height(x, y))
    quad = struct.Struct("<B4i").pack
    for i in range(N):
        for j in range(N):
            a = i * (N + 1) + j
            out += quad(4, a, a + N + 1, a + N + 2, a + 1)
    Path(__file__).with_name("million.ply").write_bytes(out)


if __name__ == "__main__":
    main()
