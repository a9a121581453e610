# Depth of field: a thin-lens camera (aperture radius 0.12) focused on the middle sphere; the
# near and far rows blur. 36 stratified samples per pixel give 36 stratified lens positions.
include: [common/studio.yaml]
camera:
  position: [0.5, -7, 1.6]
  look_at: [0, 0, 0.6]
  up: [0, 0, 1]
  fov: 40
  aperture: 0.12
  focus_distance: 7.1
image: { width: 320, height: 240, spp: 36, max_depth: 5, background: [0.6, 0.72, 0.88] }
objects:
  - sphere: { center: [-1.2, -3, 0.5], radius: 0.5 }
    material: red
  - sphere: { center: [0, 0, 0.6], radius: 0.6 }
    material: gold
  - sphere: { center: [1.5, 4, 0.8], radius: 0.8 }
    material: blue
  - box: { min: [-3.5, 6, 0], max: [-1.5, 6.5, 2.5] }
    material: green
