# CSG union: a sphere, a box and a torus, each with its own transform, the union
# rotated and moved as a whole.
#
# Silhouette pair with csg_union.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - union:
      - sphere: { center: [0, 0, 0.6], radius: 0.7 }
      - box: { min: [-1.2, -0.4, -0.3], max: [1.2, 0.4, 0.3] }
        transform: [ { rotate: [0, 0, 30] } ]
      - torus: { major_radius: 0.9, minor_radius: 0.18 }
        transform: [ { rotate: [60, 0, 0] }, { translate: [0, 0, 0.4] } ]
    transform: [ { rotate: [10, -15, 20] }, { translate: [0.2, 0, 0.2] } ]
