#!/usr/bin/env python3
"""Writes scenes/gltf-tinted-tiles.gltf: what `lucent convert` writes as the native normal_map,
texture `transform` and `product` keys, in one small glTF 2.0 file (no external assets).

A floor whose checker base-colour texture (a 4 x 4 PNG) is turned, scaled and shifted by
KHR_texture_transform and multiplied by COLOR_0 (warm at the back, cool at the front: glTF's
COLOR_0 times a base colour texture), with a normal map of domes (a 32 x 32 PNG, tiled and turned
by its own KHR_texture_transform, scale 0.8) on the mesh's given TANGENT attribute; and a cube
whose COLOR_0 face colours multiply a non-white baseColorFactor. A perspective camera and a low
sun (KHR_lights_punctual). The helpers are make_gltf_example.py's.

Run from the repository root: python3 scenes/models/make_gltf_tiles.py
"""

import base64
import json
import math
import struct
from pathlib import Path

from make_gltf_example import checker_png, cube, dome_normal, floor, png


def main():
    blob = bytearray()
    views, accessors = [], []

    def add(values, fmt, kind, component, bounds=False):
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        for v in values:
            blob.extend(struct.pack("<" + fmt, *(v if isinstance(v, list) else [v])))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset})
        accessor = {"bufferView": len(views) - 1, "componentType": component, "count": len(values), "type": kind}
        if component == 5121:
            accessor["normalized"] = True
        if bounds:
            accessor["min"] = [min(v[i] for v in values) for i in range(3)]
            accessor["max"] = [max(v[i] for v in values) for i in range(3)]
        accessors.append(accessor)
        return len(accessors) - 1

    def image(data):
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        blob.extend(data)
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data)})
        return {"bufferView": len(views) - 1, "mimeType": "image/png"}

    positions, normals, uvs, indices = floor()
    uvs = [[u / 4, v / 4] for u, v in uvs]
    # Corners at z = -4 (the back) warm, at z = 4 (the front) cool.
    tint = [[1.0, 0.75, 0.5, 1.0], [1.0, 0.85, 0.55, 1.0], [0.55, 0.75, 1.0, 1.0], [0.5, 0.65, 0.95, 1.0]]
    floor_primitive = {"attributes": {
        "POSITION": add(positions, "fff", "VEC3", 5126, bounds=True),
        "NORMAL": add(normals, "fff", "VEC3", 5126),
        "TEXCOORD_0": add(uvs, "ff", "VEC2", 5126),
        "TANGENT": add([[1.0, 0.0, 0.0, 1.0]] * 4, "ffff", "VEC4", 5126),
        "COLOR_0": add(tint, "ffff", "VEC4", 5126),
    }, "indices": add(indices, "H", "SCALAR", 5123), "material": 0}
    positions, normals, uvs, indices = cube()
    face_colors = [[230, 90, 60, 255], [60, 160, 230, 255], [240, 200, 60, 255], [90, 200, 110, 255],
                   [200, 120, 220, 255], [230, 230, 230, 255]]
    cube_primitive = {"attributes": {
        "POSITION": add(positions, "fff", "VEC3", 5126, bounds=True),
        "NORMAL": add(normals, "fff", "VEC3", 5126),
        "COLOR_0": add([face_colors[i // 4] for i in range(24)], "BBBB", "VEC4", 5121),
    }, "indices": add(indices, "H", "SCALAR", 5123), "material": 1}
    images = [image(checker_png()), image(png(32, 32, dome_normal))]
    document = {
        "asset": {"version": "2.0", "generator": "lucent scenes/models/make_gltf_tiles.py"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_texture_transform"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "floor", "mesh": 0},
            {"name": "cube", "mesh": 1, "translation": [0.3, 0.6, 0.5],
             "rotation": [0, math.sin(-0.3), 0, math.cos(-0.3)]},
            {"name": "camera", "camera": 0, "translation": [0, 2.6, 5.0],
             "rotation": [-math.sin(0.2), 0, 0, math.cos(0.2)]},
            {"name": "sun", "rotation": [-0.45894, -0.336556, -0.0, 0.8222555],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "meshes": [{"name": "floor", "primitives": [floor_primitive]}, {"name": "cube", "primitives": [cube_primitive]}],
        "materials": [
            {"name": "tinted tiles",
             "pbrMetallicRoughness": {
                 "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {
                     "offset": [0.1, 0.05], "rotation": 0.5, "scale": [3, 3]}}},
                 "metallicFactor": 0, "roughnessFactor": 0.5},
             "normalTexture": {"index": 1, "scale": 0.8, "extensions": {"KHR_texture_transform": {
                 "rotation": 0.5, "scale": [6, 6]}}}},
            {"name": "tinted cube", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.8, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.35}},
        ],
        "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}],
        "samplers": [{"wrapS": 10497, "wrapT": 10497}],
        "images": images,
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.75, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "color": [1, 0.96, 0.9], "intensity": 3}]}},
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    out = Path(__file__).resolve().parent.parent / "gltf-tinted-tiles.gltf"
    out.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {out} ({out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
