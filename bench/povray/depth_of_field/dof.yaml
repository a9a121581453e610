# Depth of field pair with dof.pov (docs/povray-comparison.md, "Depth of field"): three flat white
# spheres at distances 4, 8 and 16 on black, focused on the middle one. lucent's `aperture` is
# the lens radius; POV-Ray's `aperture` 0.4 gives the same blur extent as a radius of 0.1 (see the doc).
camera:
  position: [0, -8, 0]
  look_at: [0, 0, 0]
  up: [0, 0, 1]
  fov: 40
  aperture: 0.1
  focus_distance: 8
image: { width: 320, height: 240, spp: 256, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - sphere: { center: [-1.2, -4, 0], radius: 0.35 }
  - sphere: { center: [0, 0, 0], radius: 0.7 }
  - sphere: { center: [3.5, 8, 0], radius: 1.4 }
