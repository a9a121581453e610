# Infinite cones, clipped: a funnel cut by a box and a horn cut by a sphere.
include: [common/studio.yaml]
objects:
  - infinite_cone: { half_angle: 25 }
    clip: { box: { min: [-2, -2, 0], max: [2, 2, 1.6] } }
    material: gold
    transform: [ { translate: [-1.5, 0, 0] } ]
  - infinite_cone: { apex: [0, 0, 0], axis: [0, 0, -1], half_angle: 35 }
    clip: { sphere: { center: [0, 0, -1], radius: 1 } }
    material: green
    transform: [ { translate: [1.5, 0, 1.9] } ]
