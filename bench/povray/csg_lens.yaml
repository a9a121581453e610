# CSG intersection: a lens, the intersection of two spheres, nearly edge-on.
#
# Silhouette pair with csg_lens.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - intersection:
      - sphere: { center: [0, 0, -0.9], radius: 1.3 }
      - sphere: { center: [0, 0, 0.9], radius: 1.3 }
    transform: [ { rotate: [0, 70, 20] }, { translate: [0, 0, 0.3] } ]
