#!/usr/bin/env python3
"""Writes scenes/gltf-instancing.gltf: a small glTF 2.0 scene made here (no external assets).

One cube mesh placed by three nodes (instancing: one copy of the triangles), a floor quad with a
checker base-colour texture (a 4 x 4 PNG in a data URI), metallic-roughness materials (a rough
red dielectric, a gold metal, a half-transmissive glassy one), a perspective camera and two
KHR_lights_punctual lights (a point and a directional). The buffer is a base64 data URI, so the
file stands alone. Run from the repository root: python3 scenes/models/make_gltf_example.py
"""

import base64
import json
import math
import struct
import zlib
from pathlib import Path


def cube():
    """24 vertices (4 per face, so normals are per face), 36 indices, counter-clockwise outside."""
    positions, normals, uvs, indices = [], [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = [0.0, 0.0, 0.0]
            n[axis] = sign
            # Two tangent axes in an order that makes (u x v) point along n.
            u_axis, v_axis = (axis + 1) % 3, (axis + 2) % 3
            base = len(positions)
            for (a, b) in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis] = 0.5 * sign
                p[u_axis] = 0.5 * a * sign
                p[v_axis] = 0.5 * b
                positions.append(p)
                normals.append(n)
                uvs.append([(a + 1) / 2, (1 - b) / 2])
            indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return positions, normals, uvs, indices


def floor():
    positions = [[-4, 0, -4], [4, 0, -4], [4, 0, 4], [-4, 0, 4]]
    normals = [[0, 1, 0]] * 4
    uvs = [[0, 0], [4, 0], [4, 4], [0, 4]]
    indices = [0, 2, 1, 0, 3, 2]
    return positions, normals, uvs, indices


def checker_png():
    """A 4 x 4 RGB PNG: light and dark grey squares."""
    rows = b""
    for y in range(4):
        row = b"\x00"
        for x in range(4):
            row += bytes([200, 200, 200] if (x + y) % 2 == 0 else [60, 60, 70])
        rows += row

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", 4, 4, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


def main():
    blob = bytearray()
    views, accessors = [], []

    def add(values, fmt, kind, component, target, bounds=False):
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        for v in values:
            blob.extend(struct.pack("<" + fmt, *(v if isinstance(v, list) else [v])))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset, "target": target})
        accessor = {"bufferView": len(views) - 1, "componentType": component, "count": len(values), "type": kind}
        if bounds:
            accessor["min"] = [min(v[i] for v in values) for i in range(3)]
            accessor["max"] = [max(v[i] for v in values) for i in range(3)]
        accessors.append(accessor)
        return len(accessors) - 1

    meshes = []
    for name, (positions, normals, uvs, indices), material in (("cube", cube(), None), ("floor", floor(), 3)):
        attributes = {
            "POSITION": add(positions, "fff", "VEC3", 5126, 34962, bounds=True),
            "NORMAL": add(normals, "fff", "VEC3", 5126, 34962),
            "TEXCOORD_0": add(uvs, "ff", "VEC2", 5126, 34962),
        }
        primitive = {"attributes": attributes, "indices": add(indices, "H", "SCALAR", 5123, 34963), "mode": 4}
        if material is not None:
            primitive["material"] = material
        meshes.append({"name": name, "primitives": [primitive]})

    png = checker_png()
    while len(blob) % 4:
        blob.append(0)
    image_offset = len(blob)
    blob.extend(png)
    views.append({"buffer": 0, "byteOffset": image_offset, "byteLength": len(png)})

    # The cube mesh is shared; each cube node overrides nothing, so one material per mesh: the
    # three cubes get theirs from three single-primitive meshes that reuse the same accessors.
    cube_primitive = meshes[0]["primitives"][0]
    meshes = [
        {"name": "red cube", "primitives": [dict(cube_primitive, material=0)]},
        meshes[1],
        {"name": "gold cube", "primitives": [dict(cube_primitive, material=1)]},
        {"name": "glass cube", "primitives": [dict(cube_primitive, material=2)]},
    ]
    nodes = [
        {"name": "floor", "mesh": 1},
        # The red cube mesh placed twice (instancing) and the others once.
        {"name": "red A", "mesh": 0, "translation": [-1.6, 0.5, 0]},
        {"name": "red B", "mesh": 0, "translation": [2.6, 0.5, -2.2], "rotation": [0, math.sin(0.4), 0, math.cos(0.4)]},
        {"name": "gold", "mesh": 2, "translation": [0, 0.75, 0.6], "scale": [1.5, 1.5, 1.5]},
        {"name": "glass", "mesh": 3, "translation": [1.6, 0.5, 0]},
        {"name": "camera", "camera": 0, "translation": [0, 3.2, 6.5],
         "rotation": [-math.sin(0.22), 0, 0, math.cos(0.22)]},
        {"name": "lamp", "translation": [2, 4, 3], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        # Shining down -z tilted 0.9 rad toward the floor.
        {"name": "sun", "rotation": [-math.sin(0.45), 0, 0, math.cos(0.45)],
         "extensions": {"KHR_lights_punctual": {"light": 1}}},
    ]
    document = {
        "asset": {"version": "2.0", "generator": "lucent scenes/models/make_gltf_example.py"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_transmission"],
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [
            {"name": "red plastic", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.08, 1], "metallicFactor": 0, "roughnessFactor": 0.5}},
            {"name": "gold", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.77, 0.34, 1], "metallicFactor": 1, "roughnessFactor": 0.3}},
            {"name": "frosted", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.9, 1.0, 1], "metallicFactor": 0, "roughnessFactor": 0.2},
             "extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.8}}},
            {"name": "checker floor", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0, "roughnessFactor": 0.8}},
        ],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"bufferView": len(views) - 1, "mimeType": "image/png"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1, 0.95, 0.9], "intensity": 25},
            {"type": "directional", "color": [0.9, 0.95, 1], "intensity": 1.5},
        ]}},
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    out = Path(__file__).resolve().parent.parent / "gltf-instancing.gltf"
    out.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {out} ({out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
