# Spheres: a red one, a mirror and a glass one.
include: [common/studio.yaml]
objects:
  - sphere: { center: [-1.6, 0, 0.8], radius: 0.8 }
    material: red
  - sphere: { center: [0.4, 0.8, 1], radius: 1 }
    material: mirror
  - sphere: { center: [1.7, -1, 0.6], radius: 0.6 }
    material: glass
