# Antialiasing: a fine checker of thin boxes and a tilted bar, rendered with 16 stratified samples
# per pixel under a Mitchell-Netravali filter (radius 2). Try `--filter box`, `--filter gaussian`,
# or POV-Ray's adaptive method: `--adaptive 0.05 --adaptive-depth 3` (see docs/scene-format.md).
include: [common/studio.yaml]
camera: { position: [0, -6, 3], look_at: [0, 2, 0], up: [0, 0, 1], fov: 45 }
image:
  width: 320
  height: 240
  spp: 16
  filter: { kind: mitchell, radius: 2 }
  background: [0.6, 0.72, 0.88]
definitions:
  bar:
    - box: { min: [-4, -0.08, 0], max: [4, 0.08, 0.05] }
      material: red
objects:
  - instance: bar
    transform: [{ translate: [0, 0.001, 0] }]
  - instance: bar
    transform: [{ translate: [0, 1, 0] }]
  - instance: bar
    transform: [{ translate: [0, 2, 0] }]
  - instance: bar
    transform: [{ translate: [0, 3, 0] }]
  - instance: bar
    transform: [{ translate: [0, 4, 0] }]
  - instance: bar
    transform: [{ translate: [0, 6, 0] }]
  - instance: bar
    transform: [{ translate: [0, 8, 0] }]
  - box: { min: [-0.06, -2, 0], max: [0.06, 10, 1.2] }
    material: blue
    transform: [{ rotate: [0, 0, 25] }]
  - sphere: { center: [1.8, -1, 0.7], radius: 0.7 }
    material: gold
