#!/usr/bin/env python3
"""Write the scenes of the height field timing (docs/performance.md, "Height fields").

usage: make_scenes.py [OUT_DIR] [SIZE]     (default /tmp/lucent-hf-bench, 4096)
       make_scenes.py --terrain FILE SIZE   (only the PNG; scenes/models/terrain.png is
                                             `--terrain scenes/models/terrain.png 256`)

OUT_DIR gets:
- terrain.png: a SIZE x SIZE 16-bit grayscale PNG of fractal terrain (octaves of seeded value
  noise, numpy only, about 20 s for 4096^2 on an idle machine), heights over the full 16-bit
  range;
- height_field.yaml: that image as a height field, smooth, 10 x 10 x 1.5, seen obliquely so the
  whole 512 x 512 frame is terrain or sky;
- spheres.yaml: 3,000 seeded random spheres filling a cube, with the same lights, material and
  image settings, framed so that the cube of spheres fills the view (about 90% of the eye rays
  hit a sphere; 76% hit the terrain).
Both scenes: one point light (shadow rays), a diffuse material, 512 x 512, spp 1.
"""
import os
import sys

import numpy as np
from PIL import Image


def terrain(size, seed=7):
    """A size x size uint16 array of fractal terrain: octaves of value noise (lattice values from
    a seeded generator, smoothstep blending), each half the amplitude and twice the frequency of
    the one before, from 4 periods across up to one period per 16 samples (8 octaves at 4096, 4
    at 256), stretched to the full 16-bit range. Row 0 is the image's top."""
    rng = np.random.default_rng(seed)
    u = np.linspace(0.0, 1.0, size, dtype=np.float32)
    x, y = np.meshgrid(u, u)
    height = np.zeros((size, size), dtype=np.float32)
    amplitude, frequency = 0.5, 4
    octaves = max(1, int(np.log2(size / 16)) - 1)
    for _ in range(octaves):
        lattice = rng.random((frequency + 2, frequency + 2), dtype=np.float32)
        fx, fy = x * frequency, y * frequency
        ix = np.minimum(fx.astype(np.int32), frequency)
        iy = np.minimum(fy.astype(np.int32), frequency)
        sx, sy = fx - ix, fy - iy
        sx, sy = sx * sx * (3 - 2 * sx), sy * sy * (3 - 2 * sy)
        a = lattice[iy, ix] + (lattice[iy, ix + 1] - lattice[iy, ix]) * sx
        b = lattice[iy + 1, ix] + (lattice[iy + 1, ix + 1] - lattice[iy + 1, ix]) * sx
        height += amplitude * (a + (b - a) * sy)
        amplitude *= 0.5
        frequency *= 2
        del lattice, fx, fy, ix, iy, sx, sy, a, b
    height -= height.min()
    height /= height.max()
    return (height * 65535.0 + 0.5).astype(np.uint16)


if len(sys.argv) == 4 and sys.argv[1] == "--terrain":
    Image.fromarray(terrain(int(sys.argv[3]))).save(sys.argv[2])
    sys.exit(0)

out = sys.argv[1] if len(sys.argv) > 1 else "/tmp/lucent-hf-bench"
size = int(sys.argv[2]) if len(sys.argv) > 2 else 4096
os.makedirs(out, exist_ok=True)
Image.fromarray(terrain(size)).save(os.path.join(out, "terrain.png"))
rng = np.random.default_rng(8)

common = """image: { width: 512, height: 512, spp: 1, background: [0.5, 0.7, 1.0] }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - point: { position: [20, -30, 40], color: [0.9, 0.9, 0.9] }
materials:
  ground: { color: [0.6, 0.55, 0.4], diffuse: 0.9 }
"""
with open(os.path.join(out, "height_field.yaml"), "w") as f:
    f.write(f"# A {size} x {size} height field from terrain.png (make_scenes.py).\n")
    f.write("camera: { position: [0, -7, 4], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 50 }\n")
    f.write(common)
    f.write("objects:\n")
    f.write("  - height_field: { image: terrain.png, smooth: true }\n")
    f.write("    material: ground\n")
    f.write("    transform: [ { translate: [-0.5, -0.5, 0] }, { scale: [10, 10, 1.5] } ]\n")

count = 3000
centres = rng.uniform(-2.0, 2.0, (count, 3))
radius = 1.0 / count ** (1 / 3)
with open(os.path.join(out, "spheres.yaml"), "w") as f:
    f.write(f"# {count} random spheres in [-2, 2]^3 (make_scenes.py).\n")
    f.write("camera: { position: [0, -9, 1], look_at: [0, 0, 0], up: [0, 0, 1], fov: 26 }\n")
    f.write(common)
    f.write("objects:\n")
    for c in centres:
        f.write(f"  - sphere: {{ center: [{c[0]:.5f}, {c[1]:.5f}, {c[2]:.5f}], radius: {radius:.5f} }}\n")
        f.write("    material: ground\n")
print(f"wrote {out}/terrain.png ({size} x {size}, 16-bit), height_field.yaml, spheres.yaml")
