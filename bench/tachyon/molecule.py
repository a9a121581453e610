#!/usr/bin/env python3
"""Writes a VMD-style Tachyon scene of a ball-and-stick model: atoms as spheres, bonds as
FCylinders, every object with its own inline Texture as VMD's export writes them.

    molecule.py OUT.dat [--atoms N] [--seed S] [--size W H] [--flat]

With the default 12 atoms it is scenes/molecule.dat's benzene; with --atoms N it is N atoms on a
jittered cubic lattice (seeded), each bonded to its +x neighbour (about one bond per atom), framed
by the camera: the 1,000,000-atom benchmark of docs/performance.md. --flat writes ambient-only
textures (silhouette tests)."""
import argparse, math, random

HEADER = """# 
# Molecular graphics exported from VMD 1.9.4 (written by bench/tachyon/molecule.py)
# http://www.ks.uiuc.edu/Research/vmd/
# 
# Requires Tachyon version 0.99.0 or newer
# 
Begin_Scene
Resolution {w} {h}
Shader_Mode Medium
  Trans_VMD
  Fog_VMD
End_Shader_Mode
Camera
  Zoom {zoom}
  Aspectratio 1
  Antialiasing 0
  Raydepth 50
  Center  {cx} {cy} {cz}
  Viewdir 0 0 1
  Updir   0 1 0
End_Camera
Directional_Light Direction 0.1 -0.1 1 Color 1 1 1
Directional_Light Direction -1 -2 -0.5 Color 1 1 1

Background 0 0 0
"""

def texture(color, flat):
    material = "Ambient 1 Diffuse 0 Specular 0 Opacity 1" if flat else "Ambient 0 Diffuse 0.65 Specular 0 Opacity 1"
    return (f"Texture\n  {material}\n  Phong Plastic {0 if flat else 0.5} Phong_size 40 "
            f"Color {color[0]:g} {color[1]:g} {color[2]:g} TexFunc 0\n\n")

def sphere(out, c, r, color, flat):
    out.write(f"Sphere \n  Center {c[0]:.4f} {c[1]:.4f} {c[2]:.4f} \n   Rad {r:g} \n")
    out.write(texture(color, flat))

def cylinder(out, a, b, r, color, flat):
    out.write(f"FCylinder\n  Base {a[0]:.4f} {a[1]:.4f} {a[2]:.4f}\n  Apex {b[0]:.4f} {b[1]:.4f} {b[2]:.4f}\n  Rad {r:g}\n")
    out.write(texture(color, flat))

CARBON, HYDROGEN = (0.25, 0.75, 0.75), (1, 1, 1)

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--atoms", type=int, default=0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--size", type=int, nargs=2, default=[256, 192])
    ap.add_argument("--flat", action="store_true")
    a = ap.parse_args()
    w, h = a.size
    with open(a.out, "w") as out:
        if a.atoms == 0:
            out.write(HEADER.format(w=w, h=h, zoom=1, cx=0, cy=0, cz=-2.5))
            atoms = []
            for k in range(6):
                t = math.radians(60 * k + 15)
                atoms.append(((0.42 * math.cos(t), 0.42 * math.sin(t), 0.1 * math.sin(2 * t)), 0.12, CARBON))
                atoms.append(((0.75 * math.cos(t), 0.75 * math.sin(t), 0.18 * math.sin(2 * t)), 0.08, HYDROGEN))
            for k in range(6):
                c, hy, nxt = atoms[2 * k], atoms[2 * k + 1], atoms[(2 * k + 2) % 12]
                cylinder(out, c[0], nxt[0], 0.04, CARBON, a.flat)
                cylinder(out, c[0], hy[0], 0.03, HYDROGEN, a.flat)
            for p, r, color in atoms:
                sphere(out, p, r, color, a.flat)
        else:
            rng = random.Random(a.seed)
            n = round(a.atoms ** (1 / 3))
            while n ** 3 < a.atoms:
                n += 1
            side = 1.5 * n
            out.write(HEADER.format(w=w, h=h, zoom=0.5, cx=side / 2, cy=side / 2, cz=-1.2 * side))
            palette = [CARBON, HYDROGEN, (1, 0, 0), (0, 0, 1), (1, 1, 0)]
            points = []
            for i in range(a.atoms):
                x, y, z = i % n, (i // n) % n, i // (n * n)
                points.append((1.5 * x + rng.uniform(-0.2, 0.2), 1.5 * y + rng.uniform(-0.2, 0.2), 1.5 * z + rng.uniform(-0.2, 0.2)))
            for i, p in enumerate(points):
                color = palette[i % 5]
                sphere(out, p, 0.4, color, a.flat)
                if (i % n) + 1 < n and i + 1 < a.atoms:
                    cylinder(out, p, points[i + 1], 0.15, color, a.flat)
        out.write("End_Scene \n")

if __name__ == "__main__":
    main()
