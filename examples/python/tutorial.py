"""lucent from Python: a molecule-like scene built from numpy arrays.

A double helix of "atoms" (spheres) joined by "bonds" (cylinders), the way a molecular viewer
would hand its coordinates over: no scene file, no loop over atoms in Python. Run it with

    python examples/python/tutorial.py [OUTPUT.png] [--width 640]

and it writes the image (default: helix.png) and prints what it rendered.
"""

import argparse
import time

import numpy as np

import lucent

# 1. The scene's camera, lights, floor and named materials, in the structure of lucent's YAML
#    format (docs/scene-format.md): anything a scene file can say, a dict can say.
scene = lucent.Scene.from_dict(
    {
        "camera": {"position": [0, -22, 9], "look_at": [0, 0, 4.6], "up": [0, 0, 1], "fov": 36},
        "image": {"width": 640, "height": 480, "spp": 4, "background": [0.05, 0.06, 0.09],
                  "encoding": "srgb"},
        "lights": [
            {"point": {"position": [8, -10, 14], "color": [0.8, 0.8, 0.8]}},
            {"point": {"position": [-10, -6, 6], "color": [0.3, 0.3, 0.4]}},
            {"ambient": {"color": [0.08, 0.08, 0.08]}},
        ],
        "materials": {
            # Atoms take their colour per sphere from the array below; this is the rest.
            "atom": {"diffuse": 0.8, "specular": 0.5, "shininess": 40},
            "bond": {"color": [0.75, 0.75, 0.75], "diffuse": 0.7, "specular": 0.3},
            "floor": {"color": [0.35, 0.35, 0.4], "reflection": 0.25},
        },
        "objects": [{"plane": {"normal": [0, 0, 1]}, "material": "floor"}],
    }
)

# 2. Atom positions: two strands of a helix, 72 atoms each.
steps = 72
turn = np.linspace(0, 4 * np.pi, steps)
height = np.linspace(0.8, 9, steps)
radius = 2.2
strand_a = np.stack([radius * np.cos(turn), radius * np.sin(turn), height], axis=1)
strand_b = np.stack([radius * np.cos(turn + np.pi), radius * np.sin(turn + np.pi), height], axis=1)
atoms = np.concatenate([strand_a, strand_b])

# Element colours: carbon grey, oxygen red, nitrogen blue, in a repeating pattern.
palette = np.array([[0.35, 0.35, 0.35], [0.85, 0.12, 0.1], [0.15, 0.3, 0.9]])
elements = np.arange(len(atoms)) % 3
colors = palette[elements]
radii = np.where(elements == 0, 0.32, 0.26)

# 3. Bonds: each atom to the next along its strand, and a rung across every fourth step.
along_a = np.arange(steps - 1)
along = np.concatenate([along_a, along_a + steps])
rungs = np.arange(0, steps, 4)
bond_start = np.concatenate([atoms[along], strand_a[rungs]])
bond_end = np.concatenate([atoms[along + 1], strand_b[rungs]])

scene.add_spheres(atoms, radii, colors=colors, material="atom")
scene.add_cylinders(bond_start, bond_end, 0.08, material="bond")

# 4. A triangle mesh from arrays too: a pedestal under the helix (an 8-sided prism).
sides = 8
angle = np.arange(sides) * 2 * np.pi / sides
ring = np.stack([3.2 * np.cos(angle), 3.2 * np.sin(angle), np.zeros(sides)], axis=1)
vertices = np.concatenate([ring, ring + [0, 0, 0.4], [[0, 0, 0.4]]])
top_centre = 2 * sides
faces = []
for i in range(sides):
    j = (i + 1) % sides
    faces += [[i, j, sides + j], [i, sides + j, sides + i], [sides + i, sides + j, top_centre]]
scene.add_mesh(vertices, np.array(faces), color=[0.6, 0.5, 0.35], smooth=False)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", nargs="?", default="helix.png")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--spp", type=int, default=None)
    args = parser.parse_args()

    start = time.perf_counter()
    # 5. Render: a float32 (H, W, 3) linear image, plus AOVs on request. Ctrl-C stops it.
    image, aovs = scene.render(width=args.width, spp=args.spp, aovs=["depth", "id"])
    seconds = time.perf_counter() - start

    # 6. Write it with the scene's own output settings (sRGB here), as `lucent render` would.
    scene.write_image(args.output, image)
    hit = aovs["id"] >= 0
    print(f"{scene!r}")
    print(f"rendered {image.shape[1]} x {image.shape[0]} in {seconds:.2f} s -> {args.output}")
    print(f"objects cover {hit.mean():.0%} of the image; nearest hit {aovs['depth'][hit].min():.2f}")


if __name__ == "__main__":
    main()
