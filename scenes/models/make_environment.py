#!/usr/bin/env python3
"""Writes scenes/models/sky.hdr: a small equirectangular environment for scenes/environment.yaml.

Radiance RGBE, uncompressed scanlines, 256 x 128, linear. Above the horizon a blue sky that
brightens towards the horizon, with a sun (radiance 40) 30 degrees up and 45 degrees right of the
image centre; below it a grey-green checkered ground, so reflections show which way is which.
Run from the repository root: python3 scenes/models/make_environment.py
"""
import math
import os

WIDTH, HEIGHT = 256, 128


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes((0, 0, 0, 0))
    mantissa, exponent = math.frexp(m)
    scale = mantissa * 256.0 / m
    return bytes((int(r * scale), int(g * scale), int(b * scale), exponent + 128))


def radiance(u, v):
    longitude = (u - 0.5) * 2 * math.pi  # 0 at the image centre, positive to the right
    elevation = (0.5 - v) * math.pi
    if elevation >= 0:
        t = math.sin(elevation)
        sky = [0.45 - 0.35 * t, 0.55 - 0.3 * t, 0.8 - 0.1 * t]
        sun_lon, sun_el = math.radians(45), math.radians(30)
        cos_angle = (math.cos(elevation) * math.cos(sun_el) * math.cos(longitude - sun_lon)
                     + math.sin(elevation) * math.sin(sun_el))
        if cos_angle > math.cos(math.radians(4)):
            return [40.0, 36.0, 30.0]
        return sky
    cell = (int(math.floor(longitude / (math.pi / 16))) + int(math.floor(elevation / (math.pi / 32)))) % 2
    return [0.25, 0.3, 0.2] if cell else [0.1, 0.12, 0.08]


def main():
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sky.hdr")
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(b"-Y %d +X %d\n" % (HEIGHT, WIDTH))
        for y in range(HEIGHT):
            for x in range(WIDTH):
                f.write(rgbe(*radiance((x + 0.5) / WIDTH, (y + 0.5) / HEIGHT)))
    print("wrote", path)


if __name__ == "__main__":
    main()
