# Fog over a colonnade of cylinders receding from the eye: exponential fog (a hit at distance t
# keeps exp(-t / 6) of its colour) blending into a grey equal to the background. For VMD-style
# linear depth cueing write `fog: { linear: { color: [..], start: 4, end: 20 } }`.
include: [common/studio.yaml]
camera: { position: [0, -8, 1.8], look_at: [0, 0, 1], up: [0, 0, 1], fov: 50 }
image:
  width: 320
  height: 240
  spp: 4
  background: [0.7, 0.72, 0.75]
  fog: { exponential: { color: [0.7, 0.72, 0.75], distance: 8 } }
definitions:
  pair:
    - cylinder: { base: [-1.8, 0, 0], top: [-1.8, 0, 2.5], radius: 0.3 }
      material: red
    - cylinder: { base: [1.8, 0, 0], top: [1.8, 0, 2.5], radius: 0.3 }
      material: blue
objects:
  - instance: pair
  - instance: pair
    transform: [{ translate: [0, 3, 0] }]
  - instance: pair
    transform: [{ translate: [0, 6, 0] }]
  - instance: pair
    transform: [{ translate: [0, 9, 0] }]
  - instance: pair
    transform: [{ translate: [0, 12, 0] }]
  - instance: pair
    transform: [{ translate: [0, 15, 0] }]
  - instance: pair
    transform: [{ translate: [0, 18, 0] }]
