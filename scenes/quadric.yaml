# Quadrics, clipped to finite pieces: a hyperboloid of one sheet, a paraboloid bowl and
# a hyperbolic paraboloid (saddle).
include: [common/studio.yaml]
objects:
  - quadric: { coefficients: [1, 1, -1, 0, 0, 0, 0, 0, 0, -0.1] }
    clip: { box: { min: [-1, -1, -0.9], max: [1, 1, 0.9] } }
    material: red
    transform: [ { translate: [-2, 0, 0.9] } ]
  - quadric: { coefficients: [1, 1, 0, 0, 0, 0, 0, 0, -1, 0] }
    clip: { sphere: { radius: 1.2 } }
    material: gold
    transform: [ { translate: [0, 0.6, 0.1] } ]
  - quadric: { coefficients: [1, -1, 0, 0, 0, 0, 0, 0, -1, 0] }
    clip: { box: { min: [-0.7, -0.7, -1], max: [0.7, 0.7, 1] } }
    material: blue
    transform: [ { translate: [2, 0, 1] } ]
