# Tori: flat on the floor, standing up, and a thin ring seen through the hole.
include: [common/studio.yaml]
objects:
  - torus: { center: [-1.8, 0, 0.3], major_radius: 0.8, minor_radius: 0.3 }
    material: gold
  - torus: { center: [0.5, 0.5, 1.1], axis: [0, 1, 0], major_radius: 0.8, minor_radius: 0.25 }
    material: red
  - torus: { center: [2.2, -0.5, 0.7], axis: [1, -1, 0.5], major_radius: 0.6, minor_radius: 0.06 }
    material: blue
