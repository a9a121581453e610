# Soft shadows from a rectangle area light: the lucent half of a pair with area_light.pov
# (docs/povray-comparison.md, "Soft shadows"). A floor, a sphere and a box under a 2 x 2 light
# of 16 x 16 samples; ambient 0.1; linear output.
camera: { position: [0, -8, 4], look_at: [0, 0, 0.6], up: [0, 0, 1], fov: 40 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - rectangle: { center: [-1.5, -1, 4], size: [2, 2], normal: [0, 0, 1], width_axis: [1, 0, 0], samples: 16, color: [0.9, 0.9, 0.9] }
materials:
  floor: { color: [0.8, 0.8, 0.8] }
  red: { color: [0.85, 0.25, 0.2] }
  blue: { color: [0.25, 0.4, 0.85] }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - sphere: { center: [-0.6, 0.2, 0.8], radius: 0.8 }
    material: red
  - box: { min: [0.7, -0.3, 0], max: [1.7, 0.7, 1.2] }
    material: blue
