# Planes: the floor and a mirror wall behind (infinite planes are kept out of the BVH).
include: [common/studio.yaml]
objects:
  - plane: { normal: [0, -1, 0], distance: -3 }
    material: mirror
  - sphere: { center: [0, 0, 0.8], radius: 0.8 }
    material: red
