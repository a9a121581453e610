# Transforms: non-uniform scales make ellipsoids and tilted boxes; a raw matrix shears.
include: [common/studio.yaml]
objects:
  - sphere: { radius: 1 }
    material: red
    transform: [ { scale: [0.5, 0.5, 1] }, { translate: [-2, 0, 1] } ]
  - sphere: { radius: 1 }
    material: blue
    transform: [ { scale: [1, 0.4, 0.4] }, { rotate: { axis: [0, 1, 0], angle: -30 } }, { translate: [0, 0, 1] } ]
  - box: { min: [-0.5, -0.5, 0], max: [0.5, 0.5, 1] }
    material: gold
    transform: [ { matrix: [[1, 0, 0.6, 2], [0, 1, 0, 0], [0, 0, 1.4, 0], [0, 0, 0, 1]] } ]
