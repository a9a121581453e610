#!/usr/bin/env python3
"""Compare lucent and POV-Ray silhouettes: the table part of bench/povray/compare.sh.

usage: masks.py DIR NAME...   (DIR holds NAME.lucent.png and NAME.povray.png)

A pixel is in a mask when it differs from the background (black). For every pixel in one mask
but not the other, its distance is the Euclidean distance in pixels to the nearest pixel of the
other mask (the one that lacks it): 1 means the other silhouette's edge is right beside it, so the
two disagree only on which side of the edge that pixel centre falls. A larger distance is a real
shape difference. Exit status 1 when any pair has one (or the orientation check fails).
"""
import sys

import numpy as np
from PIL import Image

EDGE = 2.0  # a differing pixel farther than this from the other mask is a shape difference
W, H = 320, 240


def mask(path):
    a = np.asarray(Image.open(path).convert("RGB"))
    if a.shape[:2] != (H, W):
        raise SystemExit(f"{path}: {a.shape[1]}x{a.shape[0]}, expected {W}x{H}")
    return a.any(axis=2)


def boundary(m):
    """Pixels of m with a 4-neighbour outside m (the only candidates for the nearest pixel of m)."""
    p = np.pad(m, 1, constant_values=False)
    inner = p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
    return m & ~inner


def distances(points, m):
    """For each (y, x) in points, the distance to the nearest pixel of mask m (inf if m is
    empty)."""
    if len(points) == 0:
        return np.zeros(0)
    b = np.argwhere(boundary(m)).astype(np.float64)
    if len(b) == 0:
        return np.full(len(points), np.inf)
    out = np.empty(len(points))
    pts = points.astype(np.float64)
    for i in range(0, len(pts), 512):
        d = pts[i:i + 512, None, :] - b[None, :, :]
        out[i:i + 512] = np.sqrt((d * d).sum(axis=2).min(axis=1))
    return out


def centroid(m):
    ys, xs = np.nonzero(m)
    return (xs.mean(), ys.mean()) if len(xs) else (np.nan, np.nan)


def orientation(m):
    """axes.yaml: the sphere at +x projects 247.9 px from the left edge (pixel column 247), at mid
    height; the box at +z spans rows 38 to 66 at mid width. Their mirror images must be empty."""
    checks = [((119, 247), True, "sphere (+x) on the right"),
              ((119, 72), False, "nothing on the left"),
              ((45, 159), True, "box (+z) at the top"),
              ((194, 159), False, "nothing at the bottom")]
    return [(what, bool(m[y, x]) == want) for (y, x), want, what in checks]


def main():
    out, names = sys.argv[1], sys.argv[2:]
    bad = []
    rows = []
    for name in names:
        lu = mask(f"{out}/{name}.lucent.png")
        pv = mask(f"{out}/{name}.povray.png")
        only_l = np.argwhere(lu & ~pv)
        only_p = np.argwhere(pv & ~lu)
        d = np.concatenate([distances(only_l, pv), distances(only_p, lu)])
        ndiff = len(d)
        dmax = d.max() if ndiff else 0.0
        (lx, ly), (px, py) = centroid(lu), centroid(pv)
        verdict = "same" if ndiff == 0 else ("edge" if dmax <= EDGE else "SHAPE")
        if verdict == "SHAPE":
            bad.append(name)
        rows.append((name, int(lu.sum()), int(pv.sum()), ndiff, len(only_l), len(only_p),
                     ndiff / max(int(pv.sum()), 1), dmax, lx - px, ly - py, verdict))
        if name == "axes":
            for m, who in ((lu, "lucent"), (pv, "povray")):
                for what, ok in orientation(m):
                    if not ok:
                        bad.append(f"orientation ({who}: {what})")
                        print(f"ORIENTATION FAIL: {who}: {what}", file=sys.stderr)

    print("| object | lucent px | POV-Ray px | differ | lucent only | POV-Ray only "
          "| differ / POV-Ray mask | max dist | centroid dx, dy | verdict |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for (name, nl, npv, nd, nlo, npo, frac, dmax, dx, dy, verdict) in rows:
        print(f"| {name} | {nl} | {npv} | {nd} | {nlo} | {npo} | {100 * frac:.2f}% | {dmax:.2f} "
              f"| {dx:+.3f}, {dy:+.3f} | {verdict} |")
    if "axes" in names:
        failed = any(b.startswith("orientation") for b in bad)
        print("\norientation (axes): " + ("FAIL" if failed else "ok in both (+x right, +z up)"))
    if bad:
        print("\nshape differences: " + ", ".join(bad))
        return 1
    print(f"\nall silhouettes agree to within {EDGE:g} px of an edge")
    return 0


if __name__ == "__main__":
    sys.exit(main())
