# Cylinders: capped, open (NFF-style, showing the inside) and lying on its side.
include: [common/studio.yaml]
objects:
  - cylinder: { base: [-2, 0, 0], top: [-2, 0, 1.6], radius: 0.5 }
    material: red
  - cylinder: { base: [0, 0.5, 0], top: [0, 0.5, 1.2], radius: 0.6, open: true }
    material: blue
  - cylinder: { base: [1.2, -0.8, 0.4], top: [2.6, 0.2, 0.4], radius: 0.4 }
    material: gold
