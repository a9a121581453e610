# Boxes: one axis-aligned, one rotated by a transform, one stretched and tilted.
include: [common/studio.yaml]
objects:
  - box: { min: [-2.4, -0.5, 0], max: [-1.4, 0.5, 1] }
    material: red
  - box: { min: [-0.5, -0.5, 0], max: [0.5, 0.5, 1] }
    material: blue
    transform: [ { rotate: [0, 0, 35] } ]
  - box: { min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5] }
    material: gold
    transform: [ { scale: [1.2, 0.6, 0.6] }, { rotate: [30, 20, 10] }, { translate: [1.9, 0, 0.9] } ]
