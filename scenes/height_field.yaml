# Height fields: a 16-bit PNG terrain (models/terrain.png, smooth) with water, and one from a
# function of x and y; both are the unit square scaled up.
include: [common/studio.yaml]
camera: { position: [0, -7, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 45 }
objects:
  - height_field: { image: models/terrain.png, smooth: true, water_level: 0.2 }
    material: green
    transform: [ { translate: [-0.5, -0.5, 0] }, { scale: [2.6, 2.6, 0.9] }, { translate: [-1.5, 0, 0] } ]
  - height_field:
      function: "0.15 * sin(12 * x) * cos(9 * y) + 0.2"
      resolution: [200, 200]
    material: gold
    transform: [ { translate: [-0.5, -0.5, 0] }, { scale: [2.4, 2.4, 1.5] }, { translate: [1.5, 0, 0] } ]
