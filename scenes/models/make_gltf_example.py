#!/usr/bin/env python3
"""Writes scenes/gltf-instancing.gltf, scenes/gltf-normal-map.gltf and scenes/gltf-cutouts.gltf:
small glTF 2.0 scenes made here (no external assets).

One cube mesh placed by three nodes (instancing: one copy of the triangles), a floor quad with a
checker base-colour texture (a 4 x 4 PNG in a data URI), metallic-roughness materials (a rough
red dielectric, a gold metal, a half-transmissive glassy one), a perspective camera and two
KHR_lights_punctual lights (a point and a directional). The buffer is a base64 data URI, so the
file stands alone.

gltf-normal-map.gltf: a floor whose normal map (a 32 x 32 PNG of domes, tiled 4 times by
KHR_texture_transform) raises smooth bumps on a flat quad, and a
cube with per-vertex colours (COLOR_0, normalised bytes) and the same normal map at scale 0.7
(tangents computed from its uvs: it has no TANGENT attribute).

gltf-cutouts.gltf: alpha coverage. A leaf quad cut out by a MASK checker (an 8 x 8 RGBA PNG of
2 x 2-texel blocks) casts a checkered shadow from a low sun, and a quad whose COLOR_0 alpha
ramps from 0 at its left edge to 1 at its right (MASK, cutoff 0.5) keeps its right half; a
glowing panel at the back whose emissiveTexture is orange on its left half and cyan on its right
lights the floor in two colours (light-sampled by the path tracer).

Run from the repository root: python3 scenes/models/make_gltf_example.py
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


def png(width, height, pixel):
    """An RGB PNG whose pixel (x, y) (y down) is pixel(x, y), three bytes."""
    rows = b""
    for y in range(height):
        rows += b"\x00" + b"".join(bytes(pixel(x, y)) for x in range(width))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


def dome_normal(x, y, size=32):
    """Tangent-space normal of a smooth bump centred in the tile, h = exp(-4 r²) with r in
    tile halves: x right, y up the image (glTF's convention)."""
    c = (size - 1) / 2
    X, Y = (x - c) / c, (c - y) / c
    h = math.exp(-4 * (X * X + Y * Y))
    # n ∝ (-dh/dX, -dh/dY, 1), the slope scaled to look like a low dome.
    n = (8 * X * h * 0.18, 8 * Y * h * 0.18, 1.0)
    length = math.sqrt(sum(v * v for v in n))
    return [round((v / length + 1) / 2 * 255) for v in n]


def normal_map_scene():
    blob = bytearray()
    views, accessors = [], []

    def add(values, fmt, kind, component, target=None, bounds=False):
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        for v in values:
            blob.extend(struct.pack("<" + fmt, *(v if isinstance(v, list) else [v])))
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset}
        if target:
            view["target"] = target
        views.append(view)
        accessor = {"bufferView": len(views) - 1, "componentType": component, "count": len(values), "type": kind}
        if component == 5121:
            accessor["normalized"] = True
        if bounds:
            accessor["min"] = [min(v[i] for v in values) for i in range(3)]
            accessor["max"] = [max(v[i] for v in values) for i in range(3)]
        accessors.append(accessor)
        return len(accessors) - 1

    positions, normals, uvs, indices = floor()
    uvs = [[u / 4, v / 4] for u, v in uvs]
    floor_primitive = {"attributes": {
        "POSITION": add(positions, "fff", "VEC3", 5126, 34962, bounds=True),
        "NORMAL": add(normals, "fff", "VEC3", 5126, 34962),
        "TEXCOORD_0": add(uvs, "ff", "VEC2", 5126, 34962),
    }, "indices": add(indices, "H", "SCALAR", 5123, 34963), "material": 0}
    positions, normals, uvs, indices = cube()
    # COLOR_0 as normalised bytes: a colour per face.
    face_colors = [[230, 90, 60, 255], [60, 160, 230, 255], [240, 200, 60, 255], [90, 200, 110, 255],
                   [200, 120, 220, 255], [230, 230, 230, 255]]
    colors = [face_colors[i // 4] for i in range(24)]
    cube_primitive = {"attributes": {
        "POSITION": add(positions, "fff", "VEC3", 5126, 34962, bounds=True),
        "NORMAL": add(normals, "fff", "VEC3", 5126, 34962),
        "TEXCOORD_0": add(uvs, "ff", "VEC2", 5126, 34962),
        "COLOR_0": add(colors, "BBBB", "VEC4", 5121, 34962),
    }, "indices": add(indices, "H", "SCALAR", 5123, 34963), "material": 1}
    image = png(32, 32, dome_normal)
    while len(blob) % 4:
        blob.append(0)
    offset = len(blob)
    blob.extend(image)
    views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(image)})
    document = {
        "asset": {"version": "2.0", "generator": "lucent scenes/models/make_gltf_example.py"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_texture_transform"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "floor", "mesh": 0},
            {"name": "cube", "mesh": 1, "translation": [0, 0.8, 0], "scale": [1.4, 1.4, 1.4],
             "rotation": [0, math.sin(0.35), 0, math.cos(0.35)]},
            {"name": "camera", "camera": 0, "translation": [0, 2.6, 5.0],
             "rotation": [-math.sin(0.2), 0, 0, math.cos(0.2)]},
            # A sun from the left and behind, 50 degrees up, across the bumps.
            {"name": "sun", "rotation": [-0.45894, -0.336556, -0.0, 0.8222555],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "meshes": [{"name": "floor", "primitives": [floor_primitive]}, {"name": "cube", "primitives": [cube_primitive]}],
        "materials": [
            {"name": "bumpy floor", "pbrMetallicRoughness": {"baseColorFactor": [0.75, 0.72, 0.68, 1], "metallicFactor": 0, "roughnessFactor": 0.6},
             "normalTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"scale": [4, 4]}}}},
            {"name": "painted cube", "pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0.4},
             "normalTexture": {"index": 0, "scale": 0.7}},
        ],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"wrapS": 10497, "wrapT": 10497}],
        "images": [{"bufferView": len(views) - 1, "mimeType": "image/png"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.75, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "color": [1, 0.96, 0.9], "intensity": 3}]}},
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    out = Path(__file__).resolve().parent.parent / "gltf-normal-map.gltf"
    out.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {out} ({out.stat().st_size} bytes)")


def png_rgba(width, height, pixel):
    """An RGBA PNG whose pixel (x, y) (y down) is pixel(x, y), four bytes."""
    rows = b""
    for y in range(height):
        rows += b"\x00" + b"".join(bytes(pixel(x, y)) for x in range(width))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


def quad(size, flat=False):
    """The square [-size, size]² in the x-y plane facing +z, uvs upright (v down the image); with
    `flat`, laid in the x-z plane facing +y (the image's top toward -z)."""
    corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    if flat:
        positions = [[size * x, 0.0, -size * y] for x, y in corners]
        normals = [[0.0, 1.0, 0.0]] * 4
    else:
        positions = [[size * x, size * y, 0.0] for x, y in corners]
        normals = [[0.0, 0.0, 1.0]] * 4
    uvs = [[(x + 1) / 2, (1 - y) / 2] for x, y in corners]
    return positions, normals, uvs, [0, 1, 2, 0, 2, 3]


def cutout_scene():
    blob = bytearray()
    views, accessors = [], []

    def add(values, fmt, kind, component, target=None, bounds=False):
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        for v in values:
            blob.extend(struct.pack("<" + fmt, *(v if isinstance(v, list) else [v])))
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset}
        if target:
            view["target"] = target
        views.append(view)
        accessor = {"bufferView": len(views) - 1, "componentType": component, "count": len(values), "type": kind}
        if bounds:
            accessor["min"] = [min(v[i] for v in values) for i in range(3)]
            accessor["max"] = [max(v[i] for v in values) for i in range(3)]
        accessors.append(accessor)
        return len(accessors) - 1

    def primitive(mesh, material, colors=None):
        positions, normals, uvs, indices = mesh
        attributes = {
            "POSITION": add(positions, "fff", "VEC3", 5126, 34962, bounds=True),
            "NORMAL": add(normals, "fff", "VEC3", 5126, 34962),
            "TEXCOORD_0": add(uvs, "ff", "VEC2", 5126, 34962),
        }
        if colors:
            attributes["COLOR_0"] = add(colors, "ffff", "VEC4", 5126, 34962)
        return {"attributes": attributes, "indices": add(indices, "H", "SCALAR", 5123, 34963), "material": material}

    floor_mesh = primitive(quad(3.0, flat=True), 0)
    leaf_mesh = primitive(quad(0.8, flat=True), 1)
    # Alpha (x + 1) / 2 at the corners (x = -1, 1, 1, -1): the cutoff keeps x >= 0.
    ramp = [[0.9, 0.8, 0.3, a] for a in (0.0, 1.0, 1.0, 0.0)]
    ramp_mesh = primitive(quad(0.6), 2, ramp)
    panel_mesh = primitive(quad(0.5), 3)
    image = png_rgba(8, 8, lambda x, y: [70, 170, 60, 0 if (x // 2 + y // 2) % 2 else 255])
    glow = png_rgba(2, 1, lambda x, y: [255, 140, 30, 255] if x == 0 else [40, 200, 255, 255])
    image_views = []
    for data in (image, glow):
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        blob.extend(data)
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data)})
        image_views.append(len(views) - 1)
    document = {
        "asset": {"version": "2.0", "generator": "lucent scenes/models/make_gltf_example.py"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3, 4, 5]}],
        "nodes": [
            # Meshes authored in place (translations only), so `lucent convert` keeps every bit.
            {"name": "floor", "mesh": 0},
            {"name": "leaf", "mesh": 1, "translation": [-0.9, 1.0, 0]},
            {"name": "ramp", "mesh": 2, "translation": [1.1, 0.7, 0.3]},
            {"name": "camera", "camera": 0, "translation": [0, 3.0, 4.6],
             "rotation": [-math.sin(0.28), 0, 0, math.cos(0.28)]},
            # A sun high in front, shining down and back.
            {"name": "sun", "rotation": [-math.sin(0.6), 0, 0, math.cos(0.6)],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "panel", "mesh": 3, "translation": [0.2, 0.6, -1.6]},
        ],
        "meshes": [{"name": "floor", "primitives": [floor_mesh]}, {"name": "leaf", "primitives": [leaf_mesh]},
                   {"name": "ramp", "primitives": [ramp_mesh]}, {"name": "panel", "primitives": [panel_mesh]}],
        "materials": [
            {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.75, 0.72, 0.68, 1], "metallicFactor": 0, "roughnessFactor": 0.8}},
            {"name": "checker leaf", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0, "roughnessFactor": 0.7},
             "alphaMode": "MASK", "doubleSided": True},
            {"name": "vertex alpha", "pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0.5},
             "alphaMode": "MASK", "doubleSided": True},
            {"name": "glowing panel", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
             "emissiveFactor": [1, 1, 1], "emissiveTexture": {"index": 1},
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 6}}},
        ],
        "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "wrapS": 33071, "wrapT": 33071}],
        "images": [{"bufferView": v, "mimeType": "image/png"} for v in image_views],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.75, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "color": [1, 0.97, 0.92], "intensity": 3}]}},
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    out = Path(__file__).resolve().parent.parent / "gltf-cutouts.gltf"
    out.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {out} ({out.stat().st_size} bytes)")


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
    normal_map_scene()
    cutout_scene()
