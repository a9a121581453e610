# Clipping: a sphere cut by a half-space shows its inside; a box cut by a sphere.
include: [common/studio.yaml]
objects:
  - sphere: { center: [-1.3, 0, 1], radius: 1 }
    clip: { plane: { normal: [-0.3, -1, 0.6], distance: -1.2 } }
    material: red
  - box: { min: [-0.8, -0.8, -0.8], max: [0.8, 0.8, 0.8] }
    clip: { sphere: { radius: 1.05 } }
    material: gold
    transform: [ { rotate: [0, 0, 30] }, { translate: [1.4, 0, 0.8] } ]
