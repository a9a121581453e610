#!/usr/bin/env python3
"""Writes scenes/models/color-torus.ply: a torus (48 x 24 quads, binary little endian) whose
vertex colours run through the hues around the ring, with vertex normals. Run from anywhere;
the file is committed, so only rerun it to change the model."""
import colorsys
import math
import struct
from pathlib import Path

MAJOR, MINOR, AROUND, ACROSS = 1.0, 0.38, 48, 24


def main():
    vertices, faces = [], []
    for i in range(AROUND):
        phi = 2 * math.pi * i / AROUND
        r, g, b = colorsys.hsv_to_rgb(i / AROUND, 0.85, 0.95)
        for j in range(ACROSS):
            theta = 2 * math.pi * j / ACROSS
            normal = (math.cos(theta) * math.cos(phi), math.cos(theta) * math.sin(phi), math.sin(theta))
            ring = MAJOR + MINOR * math.cos(theta)
            position = (ring * math.cos(phi), ring * math.sin(phi), MINOR * math.sin(theta))
            vertices.append((*position, *normal, round(r * 255), round(g * 255), round(b * 255)))
    for i in range(AROUND):
        for j in range(ACROSS):
            a = i * ACROSS + j
            b = ((i + 1) % AROUND) * ACROSS + j
            c = ((i + 1) % AROUND) * ACROSS + (j + 1) % ACROSS
            d = i * ACROSS + (j + 1) % ACROSS
            faces.append((a, b, c, d))
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment lucent example: a torus with vertex colours\n"
        f"element vertex {len(vertices)}\n"
        + "".join(f"property float {p}\n" for p in ("x", "y", "z", "nx", "ny", "nz"))
        + "".join(f"property uchar {p}\n" for p in ("red", "green", "blue"))
        + f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    out = bytearray(header.encode())
    for v in vertices:
        out += struct.pack("<6f3B", *v)
    for f in faces:
        out += struct.pack("<B4i", 4, *f)
    Path(__file__).with_name("color-torus.ply").write_bytes(out)


if __name__ == "__main__":
    main()
