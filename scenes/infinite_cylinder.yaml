# Infinite cylinders, clipped: a tube cut by a box, and one cut by two half-spaces.
include: [common/studio.yaml]
objects:
  - infinite_cylinder: { radius: 0.6 }
    clip: { box: { min: [-1, -1, 0], max: [1, 1, 1.5] } }
    material: red
    transform: [ { translate: [-1.5, 0, 0] } ]
  - infinite_cylinder: { axis: [1, 0, 0.3], radius: 0.4 }
    clip: [ { plane: { normal: [1, 0, 0], distance: 1 } }, { plane: { normal: [-1, 0, 0], distance: 1 } } ]
    material: blue
    transform: [ { translate: [1.5, 0, 0.9] } ]
