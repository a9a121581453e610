# Discs: a full disc, a ring (inner radius) and a tilted disc.
include: [common/studio.yaml]
objects:
  - disc: { center: [-1.8, 0, 0.01], radius: 0.9 }
    material: red
  - disc: { center: [0.4, 0.6, 1.1], normal: [0, -1, 0.3], radius: 1, inner_radius: 0.6 }
    material: gold
  - disc: { center: [2, -0.6, 0.7], normal: [1, -1, 1], radius: 0.6 }
    material: blue
